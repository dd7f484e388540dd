//! Writing to the terminal: JSON documents, readable summaries, the progress spinner.

use std::io::{self, IsTerminal, Write};
use std::time::Duration;

use anyhow::Context;
use fcgrasp::closure::Certificate;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

/// Writes `text` to stdout (an error, not a panic, when stdout is closed).
pub fn print(text: &str) -> anyhow::Result<()> {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .context("cannot write to stdout")
}

/// One JSON document on one line.
pub fn json_line<T: Serialize>(value: &T) -> anyhow::Result<String> {
    let mut s = serde_json::to_string(value).context("cannot serialise the result")?;
    s.push('\n');
    Ok(s)
}

/// Prints one JSON document on one line.
pub fn print_json<T: Serialize>(value: &T) -> anyhow::Result<()> {
    print(&json_line(value)?)
}

/// `(x, y, z)` with 6 significant decimals.
pub fn v3(v: [f64; 3]) -> String {
    format!("({}, {}, {})", num(v[0]), num(v[1]), num(v[2]))
}

/// A number for people: up to 6 significant digits.
pub fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).clamp(0, 10) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

/// A list of numbers for people.
pub fn nums(v: &[f64]) -> String {
    v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
}

/// A grasp as `i, j, k`.
pub fn grasp(g: &[usize]) -> String {
    g.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// One line describing a grasp's quality and the settings it was measured with.
pub fn quality(q: &fcgrasp::QualityReport) -> String {
    let settings = match (q.friction, q.cone_sides) {
        (Some(mu), Some(m)) => format!("mu {}, {m} cone sides, ", num(mu)),
        _ => "frictionless, ".to_owned(),
    };
    format!(
        "epsilon_l1 {}, epsilon_linf {}, min singular value {}, isotropy {} ({settings}torque scale {})",
        num(q.epsilon_l1),
        num(q.epsilon_linf),
        num(q.min_singular_value),
        num(q.isotropy),
        num(q.torque_scale)
    )
}

/// One line describing a certificate.
pub fn certificate(c: &Certificate) -> String {
    match c {
        Certificate::FormClosure { alpha, residual } => {
            let min = alpha.iter().copied().fold(f64::INFINITY, f64::min);
            format!(
                "form-closure: {} coefficients alpha > 0 (smallest {}) with ||W alpha|| = {}",
                alpha.len(),
                num(min),
                num(*residual)
            )
        }
        Certificate::NotFormClosure { direction, max_dot } => format!(
            "not form-closure: every wrench w has e.w <= {} for e = ({})",
            num(*max_dot),
            nums(direction)
        ),
    }
}

/// A spinner with the elapsed time on stderr, hidden when stderr is not a terminal or
/// when `quiet`.
#[derive(Debug)]
pub struct Spinner(ProgressBar);

impl Spinner {
    /// Starts the spinner with `message`.
    pub fn start(message: &str, quiet: bool) -> Spinner {
        let bar = if quiet || !io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
                bar.set_style(style);
            }
            bar.enable_steady_tick(Duration::from_millis(120));
            bar
        };
        bar.set_message(message.to_owned());
        Spinner(bar)
    }

    /// Removes the spinner.
    pub fn finish(self) {
        self.0.finish_and_clear();
    }
}

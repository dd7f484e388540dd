//! The HTML viewer of `fcgrasp plan --html`, opened in a real headless browser.
//!
//! Each test writes a page, loads it with `chromium --headless --dump-dom`, and reads the
//! report the page writes into `#render-status` after drawing (pixels drawn, coloured
//! pixels, errors caught) plus the browser's console log on stderr, which must be empty.
//!
//! The browser is `$FCGRASP_CHROMIUM`, or the first of `chromium`, `chromium-browser`,
//! `google-chrome`, `google-chrome-stable` on `PATH`. Without one the tests say so and
//! pass, except when `CI` is set: then they fail, so CI cannot skip them silently
//! (`apt-get install -y chromium` on Debian).
#![allow(clippy::unwrap_used, clippy::expect_used)]

// The CLI crate is a binary, so the rendering module is compiled into this test directly.
#[allow(dead_code, unused_imports)]
#[path = "../src/render/mod.rs"]
mod render;

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fcgrasp::geometry::generators::fibonacci_sphere;
use render::{write_html, Contact, Convergence, Scene, Trajectory};

/// A hang guard, not a speed bound: a browser that never exits fails the test after this
/// (a loaded machine takes seconds, not minutes).
const BROWSER_TIMEOUT: Duration = Duration::from_secs(600);

const CANDIDATES: [&str; 4] = [
    "chromium",
    "chromium-browser",
    "google-chrome",
    "google-chrome-stable",
];

fn find_browser() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FCGRASP_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| CANDIDATES.iter().map(move |name| dir.join(name)))
        .find(|p| p.is_file())
}

/// The browser, or `None` (with a message) when there is none and `CI` is not set.
fn browser(test: &str) -> Option<PathBuf> {
    match find_browser() {
        Some(b) => Some(b),
        None if std::env::var_os("CI").is_some_and(|v| !v.is_empty()) => panic!(
            "{test}: CI is set but no chromium was found (install it with \
             `apt-get install -y chromium`, or set FCGRASP_CHROMIUM)"
        ),
        None => {
            // Straight to stderr, past the test harness's capture, so the skip is seen.
            writeln!(
                std::io::stderr(),
                "SKIPPED {test}: no headless browser found (looked for $FCGRASP_CHROMIUM and \
                 {CANDIDATES:?} on PATH); install one with `apt-get install -y chromium`"
            )
            .ok();
            None
        }
    }
}

/// What the browser left: the page's report and its console log.
#[derive(Debug)]
struct Rendered {
    dom: String,
    report: Report,
    console: Vec<String>,
}

/// The page's `#render-status` line.
#[derive(Debug, Default)]
struct Report {
    status: String,
    pixels: usize,
    coloured: usize,
    errors: usize,
    interaction: String,
    messages: Vec<String>,
}

fn parse_report(dom: &str) -> Report {
    let start = dom
        .find("id=\"render-status\"")
        .unwrap_or_else(|| panic!("no #render-status in the DOM:\n{dom}"));
    let rest = &dom[start..];
    let text = &rest[rest.find('>').unwrap() + 1..rest.find("</output>").unwrap()];
    let text = text
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&");
    let mut lines = text.lines();
    let mut report = Report::default();
    for field in lines.next().unwrap_or("").split_whitespace() {
        let (key, value) = field.split_once('=').unwrap_or((field, ""));
        match key {
            "status" => report.status = value.into(),
            "pixels" => report.pixels = value.parse().unwrap(),
            "coloured" => report.coloured = value.parse().unwrap(),
            "errors" => report.errors = value.parse().unwrap(),
            "interaction" => report.interaction = value.into(),
            _ => {}
        }
    }
    report.messages = lines.map(str::to_owned).collect();
    report
}

/// Loads `page` (with URL fragment `fragment`) in a fresh headless browser profile.
fn render(browser: &Path, page: &Path, fragment: &str) -> Rendered {
    let work = tempfile::tempdir().unwrap();
    let page = page.canonicalize().unwrap();
    let shown = page.to_str().unwrap();
    assert!(
        shown
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-".contains(c)),
        "the page's path {shown} would need URL escaping"
    );
    let url = format!("file://{shown}{fragment}");
    let out_path = work.path().join("dom.html");
    let err_path = work.path().join("stderr.txt");
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1000,900",
        ])
        .arg(format!(
            "--user-data-dir={}",
            work.path().join("profile").display()
        ))
        .arg("--dump-dom")
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(File::create(&out_path).unwrap())
        .stderr(File::create(&err_path).unwrap())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", browser.display()));
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > BROWSER_TIMEOUT {
            child.kill().ok();
            child.wait().ok();
            panic!("the browser took over {BROWSER_TIMEOUT:?} on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let dom = std::fs::read_to_string(&out_path).unwrap();
    let stderr = std::fs::read_to_string(&err_path).unwrap();
    assert!(
        status.success(),
        "browser failed ({status}) on {url}:\n{stderr}"
    );
    let console = stderr
        .lines()
        .filter(|l| l.contains("CONSOLE"))
        .map(str::to_owned)
        .collect();
    let report = parse_report(&dom);
    Rendered {
        dom,
        report,
        console,
    }
}

/// A sphere with `contacts` contacts (cones `cone`), short trajectories and, optionally,
/// a hand.
fn scene(title: &str, contacts: usize, cone: Option<(f64, usize)>, hand: bool) -> Scene {
    let points = fibonacci_sphere(600);
    let picks: Vec<usize> = (0..contacts).map(|f| (50 + 83 * f) % 580).collect();
    Scene {
        normals: points.clone(),
        contacts: picks
            .iter()
            .map(|&i| Contact {
                position: points[i],
                normal: points[i],
                cone,
            })
            .collect(),
        trajectories: picks
            .iter()
            .enumerate()
            .map(|(f, &i)| Trajectory {
                finger: f,
                path: (0..4).map(|k| points[i + 3 * k]).collect(),
            })
            .collect(),
        fingers: if hand {
            picks
                .iter()
                .map(|&i| {
                    let p = points[i];
                    (0..3)
                        .map(|k| p.map(|x| x * (1.6 - 0.3 * k as f64)))
                        .collect()
                })
                .collect()
        } else {
            Vec::new()
        },
        finger_radius: if hand {
            vec![0.05; contacts]
        } else {
            Vec::new()
        },
        points,
        title: title.into(),
    }
}

fn convergence() -> Convergence {
    let po: Vec<f64> = (0..12).map(|k| 1.0 / (1.0 + k as f64)).collect();
    Convergence {
        po_minus_pq: po.iter().map(|&v| Some(v - 0.3)).collect(),
        po,
        local_minima: vec![5],
        title: "Convergence".into(),
        epsilon: vec![],
        objective: "epsilon-l1".into(),
    }
}

/// Writes the page of `scene`, renders it with `fragment`, and checks that it drew
/// without any error and at least `min_pixels` / `min_coloured` pixels (`max_coloured`
/// bounds the coloured ones from above).
fn check(
    test: &str,
    scene: &Scene,
    conv: &Convergence,
    fragment: &str,
    min_pixels: usize,
    coloured: std::ops::RangeInclusive<usize>,
) -> Option<Rendered> {
    let browser = browser(test)?;
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("viewer.html");
    write_html(&page, scene, conv).unwrap();
    let r = render(&browser, &page, fragment);
    let rep = &r.report;
    eprintln!("{test}: {rep:?}");
    assert_eq!(rep.status, "ok", "{test}: {rep:?}");
    assert_eq!(rep.errors, 0, "{test}: {rep:?}");
    assert!(rep.messages.is_empty(), "{test}: {rep:?}");
    assert!(
        r.console.is_empty(),
        "{test}: console output {:?}",
        r.console
    );
    assert!(rep.pixels >= min_pixels, "{test}: blank canvas? {rep:?}");
    assert!(coloured.contains(&rep.coloured), "{test}: {rep:?}");
    Some(r)
}

#[test]
fn grasp_with_cones_and_a_hand_renders_without_errors() {
    // A title that would break out of a <script> if the JSON were not escaped.
    let title = "Sphere </script><script>throw new Error('injected')</script> & co";
    let s = scene(title, 3, Some((0.5, 8)), true);
    let Some(r) = check("cones", &s, &convergence(), "", 2_000, 500..=usize::MAX) else {
        return;
    };
    assert_eq!(r.report.interaction, "skipped");
    // The title arrives as text, the legend has a line per finger, the plot is inline.
    let h1 = concat!(
        "<h1>Sphere &lt;/script&gt;&lt;script&gt;",
        "throw new Error('injected')&lt;/script&gt; &amp; co</h1>"
    );
    assert!(r.dom.contains(h1));
    assert_eq!(r.dom.matches("class=\"swatch\"").count(), 3);
    let plot = &r.dom[r.dom.find("id=\"convergence\"").unwrap()..];
    assert!(plot.contains("<svg") && plot.contains("<polyline"));
}

#[test]
fn dragging_and_the_wheel_change_the_view() {
    let s = scene("drag", 3, Some((0.3, 6)), false);
    let Some(r) = check(
        "drag",
        &s,
        &convergence(),
        "#selftest",
        2_000,
        300..=usize::MAX,
    ) else {
        return;
    };
    assert_eq!(r.report.interaction, "changed", "{:?}", r.report);
}

#[test]
fn frictionless_arrows_and_a_bare_object_render() {
    let s = scene("arrows", 7, None, false);
    check(
        "arrows",
        &s,
        &Convergence::default(),
        "",
        2_000,
        300..=usize::MAX,
    );
    // Only grey points: pixels drawn, none coloured.
    let bare = Scene {
        points: fibonacci_sphere(600),
        title: "bare".into(),
        ..Scene::default()
    };
    check("bare", &bare, &Convergence::default(), "", 1_000, 0..=0);
}

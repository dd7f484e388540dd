//! Log-log plots of medians against N with their spreads, as SVG text (plotters' SVG
//! backend: text stays `<text>`, so no font files are read).

use anyhow::bail;
use plotters::prelude::*;

/// The plots' size in pixels.
const PLOT_SIZE: (u32, u32) = (800, 520);

/// A series to plot: a label, a colour and `(x, median, low, high)` points.
pub(super) type Series = (String, RGBColor, Vec<(f64, f64, f64, f64)>);

fn plot_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plotting: {e}")
}

/// Tick labels: powers of ten as `1e3`, whole numbers below 10^4 as they are, anything
/// else with three significant figures.
fn log_tick(v: f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() < 1e-9 {
        format!("1e{}", e.round() as i64)
    } else if (v - v.round()).abs() < 1e-9 && v.abs() < 1e4 {
        format!("{v:.0}")
    } else {
        let decimals = (2.0 - e.floor()).clamp(0.0, 12.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// Where a plot's legend goes, and whether its series are shifted sideways.
#[derive(Debug, Clone)]
pub(super) struct Layout {
    /// Where the legend goes.
    pub(super) legend: SeriesLabelPosition,
    /// Shift series `k` by a factor `DODGE^(k - (len - 1) / 2)` in N so overlapping
    /// series stay visible.
    pub(super) dodge: bool,
}

/// The sideways shift factor of [`Layout::dodge`].
const DODGE: f64 = 1.06;

/// A log-log plot of medians (lines and dots) with spreads (vertical bars), as SVG text.
pub(super) fn log_log_svg(
    title: &str,
    y_desc: &str,
    series: &[Series],
    layout: Layout,
) -> anyhow::Result<String> {
    let values = series.iter().flat_map(|s| s.2.iter()).filter(|p| p.1 > 0.0);
    let (mut xlo, mut xhi, mut ylo, mut yhi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, m, lo, hi) in values {
        xlo = xlo.min(x);
        xhi = xhi.max(x);
        for v in [m, lo, hi] {
            if v > 0.0 && v.is_finite() {
                ylo = ylo.min(v);
                yhi = yhi.max(v);
            }
        }
    }
    if !(xlo.is_finite() && ylo.is_finite()) {
        bail!("nothing positive to plot in {title}");
    }
    let (xlo, xhi) = (xlo / 1.5, xhi * 1.5);
    let centre = (series.len() as f64 - 1.0) / 2.0;
    // Headroom above the data for the legend.
    let (ylo, yhi) = (ylo / 2.0, yhi * 8.0);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, PLOT_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((xlo..xhi).log_scale(), (ylo..yhi).log_scale())
            .map_err(plot_err)?;
        let tick = |v: &f64| log_tick(*v);
        chart
            .configure_mesh()
            .x_desc("N (points)")
            .y_desc(y_desc)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .max_light_lines(1)
            .draw()
            .map_err(plot_err)?;
        for (k, (label, colour, pts)) in series.iter().enumerate() {
            let shift = if layout.dodge {
                DODGE.powf(k as f64 - centre)
            } else {
                1.0
            };
            // Medians of 0 are not drawn; bars reaching 0 end at the bottom edge.
            let pts: Vec<(f64, f64, f64, f64)> = pts
                .iter()
                .filter(|p| p.1 > 0.0)
                .map(|&(x, m, lo, hi)| (x * shift, m, if lo > 0.0 { lo } else { ylo }, hi))
                .collect();
            let colour = *colour;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    colour.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(
                    pts.iter()
                        .map(|p| Circle::new((p.0, p.1), 4, colour.filled())),
                )
                .map_err(plot_err)?;
            chart
                .draw_series(pts.iter().map(|p| {
                    PathElement::new(vec![(p.0, p.2), (p.0, p.3)], colour.stroke_width(1))
                }))
                .map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .position(layout.legend.clone())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks() {
        assert_eq!(log_tick(1000.0), "1e3");
        assert_eq!(log_tick(1e-4), "1e-4");
        assert_eq!(log_tick(0.25), "0.250");
        assert_eq!(log_tick(7.0), "7");
        assert_eq!(log_tick(30.0), "30");
        assert_eq!(log_tick(2.5), "2.50");
        assert_eq!(log_tick(0.003), "0.00300");
    }
}

//! The SVG plots (plotters' SVG backend: text stays `<text>`, so no font files are read).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    camera, dot, drawn_points, extent, finger_colour, glyph, Convergence, RenderError, Scene, View,
    GLYPH_FRACTION, VIEWS,
};

/// The convergence plot's size in pixels.
const CONVERGENCE_SIZE: (u32, u32) = (800, 500);
/// A view's size in pixels.
const VIEW_SIZE: (u32, u32) = (700, 700);
/// The fraction of the drawing area's half-width that the scene's radius fills.
const VIEW_FILL: f64 = 0.92;

const PO_COLOUR: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const PO_PQ_COLOUR: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const MINIMUM_COLOUR: RGBColor = RGBColor(0x70, 0x70, 0x70);
const POINT_FRONT: RGBColor = RGBColor(0x78, 0x78, 0x78);
const POINT_BACK: RGBColor = RGBColor(0xcd, 0xcd, 0xcd);
const POINT_PLAIN: RGBColor = RGBColor(0x96, 0x96, 0x96);
const HAND_COLOUR: RGBColor = RGBColor(0x3c, 0x3c, 0x3c);

fn plot_err(e: impl std::fmt::Display) -> RenderError {
    RenderError::Plot(e.to_string())
}

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

fn write_file(path: &Path, text: &str) -> Result<(), RenderError> {
    std::fs::write(path, text).map_err(|source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `convergence.svg` and `view_front.svg`, `view_top.svg`, `view_iso.svg` into
/// `dir` (created when missing) and returns their paths in that order.
///
/// The output depends only on the input: the same scene gives the same bytes.
pub fn write_plots(
    dir: &Path,
    scene: &Scene,
    convergence: &Convergence,
) -> Result<Vec<PathBuf>, RenderError> {
    scene.validate()?;
    convergence.validate()?;
    std::fs::create_dir_all(dir).map_err(|source| RenderError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(1 + VIEWS.len());
    let path = dir.join("convergence.svg");
    write_file(&path, &convergence_svg(convergence)?)?;
    written.push(path);
    if !convergence.epsilon.is_empty() {
        let path = dir.join("quality.svg");
        write_file(&path, &quality_svg(convergence)?)?;
        written.push(path);
    }
    for view in &VIEWS {
        let path = dir.join(format!("view_{}.svg", view.name));
        write_file(&path, &view_svg(scene, view)?)?;
        written.push(path);
    }
    Ok(written)
}

/// The epsilon of each grasp along the epsilon search's path, against the move, as an SVG
/// document.
pub fn quality_svg(conv: &Convergence) -> Result<String, RenderError> {
    conv.validate()?;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, CONVERGENCE_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let last = i32::try_from(conv.epsilon.len().saturating_sub(1))
            .unwrap_or(i32::MAX)
            .max(1);
        let hi = conv.epsilon.iter().copied().fold(0.0f64, f64::max);
        let hi = if hi > 0.0 { 1.05 * hi } else { 1.0 };
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: {}", conv.title, conv.objective),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0..last, 0.0..hi)
            .map_err(plot_err)?;
        let y_label = |v: &f64| tick_label(*v, hi);
        chart
            .configure_mesh()
            .x_desc("move (0: the first form-closure grasp)")
            .y_desc(conv.objective.as_str())
            .max_light_lines(4)
            .y_label_formatter(&y_label)
            .draw()
            .map_err(plot_err)?;
        let step = |k: usize| i32::try_from(k).unwrap_or(i32::MAX);
        chart
            .draw_series(LineSeries::new(
                conv.epsilon.iter().enumerate().map(|(k, &v)| (step(k), v)),
                PO_COLOUR.stroke_width(2),
            ))
            .map_err(plot_err)?;
        chart
            .draw_series(
                conv.epsilon
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| Circle::new((step(k), v), 3, PO_COLOUR.filled())),
            )
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(buf)
}

/// The convergence plot as an SVG document (see the module docs of `render`).
pub fn convergence_svg(conv: &Convergence) -> Result<String, RenderError> {
    conv.validate()?;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, CONVERGENCE_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let n = conv.po.len();
        let last = i32::try_from(n.saturating_sub(1))
            .unwrap_or(i32::MAX)
            .max(1);
        let values = conv
            .po
            .iter()
            .copied()
            .chain(conv.po_minus_pq.iter().flatten().copied())
            .chain([0.0]);
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
        let (lo, hi) = (lo - pad, hi + pad);

        let mut chart = ChartBuilder::on(&root)
            .caption(&conv.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0..last, lo..hi)
            .map_err(plot_err)?;
        let y_label = |v: &f64| tick_label(*v, hi - lo);
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc("distance")
            .max_light_lines(4)
            .y_label_formatter(&y_label)
            .draw()
            .map_err(plot_err)?;

        let step = |k: usize| i32::try_from(k).unwrap_or(i32::MAX);
        if !conv.local_minima.is_empty() {
            chart
                .draw_series(
                    conv.local_minima.iter().map(|&k| {
                        PathElement::new(vec![(step(k), lo), (step(k), hi)], MINIMUM_COLOUR)
                    }),
                )
                .map_err(plot_err)?
                .label("local minimum")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x + 10, y - 8), (x + 10, y + 8)], MINIMUM_COLOUR)
                });
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(0, 0.0), (last, 0.0)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(plot_err)?;
        chart
            .draw_series(LineSeries::new(
                conv.po.iter().enumerate().map(|(k, &v)| (step(k), v)),
                PO_COLOUR.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label("||PO||")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], PO_COLOUR.stroke_width(2))
            });
        // ||PO|| - ||PQ||, one polyline per run of finite values.
        let mut runs: Vec<Vec<(i32, f64)>> = Vec::new();
        let mut open = false;
        for (k, v) in conv.po_minus_pq.iter().enumerate() {
            match (v, open) {
                (Some(v), true) => {
                    if let Some(run) = runs.last_mut() {
                        run.push((step(k), *v));
                    }
                }
                (Some(v), false) => runs.push(vec![(step(k), *v)]),
                (None, _) => {}
            }
            open = v.is_some();
        }
        for (r, run) in runs.into_iter().enumerate() {
            let single = (run.len() == 1).then(|| run.clone());
            let series = chart
                .draw_series(LineSeries::new(run, PO_PQ_COLOUR.stroke_width(2)))
                .map_err(plot_err)?;
            if r == 0 {
                series.label("||PO|| - ||PQ||").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], PO_PQ_COLOUR.stroke_width(2))
                });
            }
            // A lone value has no line; mark it.
            if let Some(points) = single {
                chart
                    .draw_series(
                        points
                            .into_iter()
                            .map(|p| Circle::new(p, 3, PO_PQ_COLOUR.filled())),
                    )
                    .map_err(plot_err)?;
            }
        }
        chart
            .draw_series(conv.local_minima.iter().filter_map(|&k| {
                conv.po
                    .get(k)
                    .map(|&v| Circle::new((step(k), v), 5, MINIMUM_COLOUR.filled()))
            }))
            .map_err(plot_err)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(plot_err)?;
        if n == 0 {
            let (w, h) = root.dim_in_pixel();
            let at = (
                i32::try_from(w / 2).unwrap_or(0) - 80,
                i32::try_from(h / 2).unwrap_or(0),
            );
            root.draw(&Text::new(
                "no trace recorded",
                at,
                ("sans-serif", 18).into_font(),
            ))
            .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(buf)
}

/// A y tick's label: enough decimals for a tenth of `span`, and never `-0.0`.
fn tick_label(v: f64, span: f64) -> String {
    let decimals = (-(0.1 * span).log10().floor()).clamp(0.0, 12.0);
    // `decimals` is a whole number in 0..=12.
    let text = format!("{v:.*}", decimals as usize);
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

/// Projects object-frame points to pixels of one view.
struct Projector {
    centre: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    toward: [f64; 3],
    scale: f64,
    origin: (f64, f64),
}

impl Projector {
    fn new(scene: &Scene, view: &View, size: (u32, u32), reach: f64) -> Self {
        let (centre, _) = extent(scene);
        let (right, up, toward) = camera(view);
        let (w, h) = (f64::from(size.0), f64::from(size.1));
        Projector {
            centre,
            right,
            up,
            toward,
            scale: VIEW_FILL * 0.5 * w.min(h) / reach,
            origin: (0.5 * w, 0.5 * h),
        }
    }

    fn rel(&self, p: [f64; 3]) -> [f64; 3] {
        [
            p[0] - self.centre[0],
            p[1] - self.centre[1],
            p[2] - self.centre[2],
        ]
    }

    /// Subpixel screen position (y down).
    fn screen(&self, p: [f64; 3]) -> (f64, f64) {
        let d = self.rel(p);
        (
            self.origin.0 + self.scale * dot(d, self.right),
            self.origin.1 - self.scale * dot(d, self.up),
        )
    }

    fn px(&self, p: [f64; 3]) -> (i32, i32) {
        round(self.screen(p))
    }

    /// Larger is nearer the viewer.
    fn depth(&self, p: [f64; 3]) -> f64 {
        dot(self.rel(p), self.toward)
    }

    fn faces_viewer(&self, n: [f64; 3]) -> bool {
        dot(n, self.toward) >= 0.0
    }
}

fn round((x, y): (f64, f64)) -> (i32, i32) {
    // Screen coordinates of a validated scene are bounded by the view size.
    (x.round() as i32, y.round() as i32)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// One orthographic view of the scene as an SVG document (see the module docs).
pub fn view_svg(scene: &Scene, view: &View) -> Result<String, RenderError> {
    scene.validate()?;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, VIEW_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let caption = format!("{} ({} view)", scene.title, view.name);
        let body = root
            .titled(&caption, ("sans-serif", 20))
            .map_err(plot_err)?;
        let (_, radius) = extent(scene);
        let reach = radius * (1.0 + GLYPH_FRACTION);
        let proj = Projector::new(scene, view, body.dim_in_pixel(), reach);
        draw_points(&body, scene, &proj)?;
        draw_overlays(&body, scene, &proj, GLYPH_FRACTION * radius)?;
        draw_legend(&body, scene)?;
        draw_triad(&body, &proj)?;
        root.present().map_err(plot_err)?;
    }
    Ok(buf)
}

fn draw_points(area: &Area, scene: &Scene, proj: &Projector) -> Result<(), RenderError> {
    let mut order: Vec<(f64, usize)> = drawn_points(scene)
        .filter_map(|i| scene.points.get(i).map(|&p| (proj.depth(p), i)))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (_, i) in order {
        let Some(&p) = scene.points.get(i) else {
            continue;
        };
        let colour = match scene.normals.get(i) {
            Some(&n) if proj.faces_viewer(n) => POINT_FRONT,
            Some(_) => POINT_BACK,
            None => POINT_PLAIN,
        };
        area.draw(&Circle::new(proj.px(p), 1, colour.filled()))
            .map_err(plot_err)?;
    }
    Ok(())
}

fn draw_overlays(
    area: &Area,
    scene: &Scene,
    proj: &Projector,
    length: f64,
) -> Result<(), RenderError> {
    for t in &scene.trajectories {
        let colour = rgb(finger_colour(t.finger));
        let path: Vec<(i32, i32)> = t.path.iter().map(|&p| proj.px(p)).collect();
        if path.len() > 1 {
            area.draw(&PathElement::new(path.clone(), colour.stroke_width(2)))
                .map_err(plot_err)?;
        }
        if let Some(&start) = path.first() {
            area.draw(&Circle::new(start, 3, colour.stroke_width(1)))
                .map_err(plot_err)?;
        }
    }
    for (f, finger) in scene.fingers.iter().enumerate() {
        let path: Vec<(i32, i32)> = finger.iter().map(|&p| proj.px(p)).collect();
        // Capsules of the link radius: a stroke as wide as the capsule, round joints.
        let radius = scene.finger_radius.get(f).copied().unwrap_or(0.0) * proj.scale;
        let width = (2.0 * radius).round().max(3.0) as u32;
        let style = HAND_COLOUR.mix(if radius > 1.5 { 0.45 } else { 1.0 });
        if path.len() > 1 {
            area.draw(&PathElement::new(path.clone(), style.stroke_width(width)))
                .map_err(plot_err)?;
        }
        for &q in &path {
            let r = (radius.round() as i32).max(3);
            area.draw(&Circle::new(q, r, style.filled()))
                .map_err(plot_err)?;
        }
    }
    for (f, c) in scene.contacts.iter().enumerate() {
        let colour = rgb(finger_colour(f));
        let g = glyph(c, length);
        let apex = proj.screen(g.apex);
        if let Some(tail) = g.tail {
            let tail = proj.screen(tail);
            area.draw(&PathElement::new(
                vec![round(tail), round(apex)],
                colour.stroke_width(2),
            ))
            .map_err(plot_err)?;
            let (dx, dy) = (apex.0 - tail.0, apex.1 - tail.1);
            let len = (dx * dx + dy * dy).sqrt();
            // An arrow seen end-on (under a pixel long) gets no head.
            if len >= 1.0 {
                let (ux, uy) = (dx / len, dy / len);
                let head = (0.3 * len).min(12.0);
                let back = (apex.0 - head * ux, apex.1 - head * uy);
                let wing = 0.5 * head;
                let left = round((back.0 - wing * uy, back.1 + wing * ux));
                let right = round((back.0 + wing * uy, back.1 - wing * ux));
                area.draw(&PathElement::new(
                    vec![left, round(apex), right],
                    colour.stroke_width(2),
                ))
                .map_err(plot_err)?;
            }
        }
        if !g.rim.is_empty() {
            let rim: Vec<(i32, i32)> = g.rim.iter().map(|&q| proj.px(q)).collect();
            for &q in &rim {
                area.draw(&PathElement::new(
                    vec![round(apex), q],
                    colour.stroke_width(1),
                ))
                .map_err(plot_err)?;
            }
            let mut closed = rim.clone();
            closed.extend(rim.first().copied());
            area.draw(&PathElement::new(closed, colour.stroke_width(1)))
                .map_err(plot_err)?;
        }
    }
    for (f, c) in scene.contacts.iter().enumerate() {
        let colour = rgb(finger_colour(f));
        let at = proj.px(c.position);
        if proj.faces_viewer(c.normal) {
            area.draw(&Circle::new(at, 6, colour.filled()))
                .map_err(plot_err)?;
            area.draw(&Circle::new(at, 6, BLACK.stroke_width(1)))
                .map_err(plot_err)?;
        } else {
            area.draw(&Circle::new(at, 6, WHITE.filled()))
                .map_err(plot_err)?;
            area.draw(&Circle::new(at, 6, colour.stroke_width(2)))
                .map_err(plot_err)?;
        }
    }
    Ok(())
}

/// One line per finger (colour and index) in the top-left corner.
fn draw_legend(area: &Area, scene: &Scene) -> Result<(), RenderError> {
    let fingers = scene.contacts.len().max(
        scene
            .trajectories
            .iter()
            .map(|t| t.finger + 1)
            .max()
            .unwrap_or(0),
    );
    let font = ("sans-serif", 13).into_font();
    for f in 0..fingers {
        let y = 12 + 18 * i32::try_from(f).unwrap_or(i32::MAX / 32);
        let colour = rgb(finger_colour(f));
        area.draw(&Rectangle::new([(10, y - 5), (22, y + 5)], colour.filled()))
            .map_err(plot_err)?;
        area.draw(&Text::new(format!("finger {f}"), (28, y - 7), font.clone()))
            .map_err(plot_err)?;
    }
    Ok(())
}

/// The object frame's axes in the bottom-left corner.
fn draw_triad(area: &Area, proj: &Projector) -> Result<(), RenderError> {
    const ARM: f64 = 30.0;
    let (_, h) = area.dim_in_pixel();
    let o = (45.0, f64::from(h) - 45.0);
    let font = ("sans-serif", 13).into_font();
    for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let (sx, sy) = (dot(e, proj.right), -dot(e, proj.up));
        let tip = (o.0 + ARM * sx, o.1 + ARM * sy);
        area.draw(&PathElement::new(
            vec![round(o), round(tip)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
        // Labels sit beyond the tip; an axis pointing at the viewer is labelled beside
        // the origin.
        let label = if sx.abs() + sy.abs() > 0.1 {
            (tip.0 + 6.0 * sx - 4.0, tip.1 + 6.0 * sy - 7.0)
        } else {
            (o.0 + 6.0, o.1 + 2.0)
        };
        area.draw(&Text::new(name, round(label), font.clone()))
            .map_err(plot_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_have_enough_decimals_and_no_negative_zero() {
        for (v, span, expected) in [
            (-1e-17, 1.6, "0.0"),
            (0.3, 1.6, "0.3"),
            (-0.4, 1.6, "-0.4"),
            (12.0, 50.0, "12"),
            (0.012, 0.05, "0.012"),
            (-0.0, 0.05, "0.000"),
        ] {
            assert_eq!(tick_label(v, span), expected, "{v} over {span}");
        }
    }
}

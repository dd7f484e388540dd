//! The self-contained HTML viewer: one file, inline CSS and JavaScript, the scene as JSON.

use std::path::Path;

use serde_json::{json, Value};

use super::plot::{convergence_svg, quality_svg};
use super::{drawn_points, extent, finger_colour, glyph, Convergence, RenderError, Scene};
use super::{GLYPH_FRACTION, VIEWS};

/// The viewer's script (hand-written, no library).
const VIEWER_JS: &str = include_str!("viewer.js");

/// Runs before anything else, so that the viewer's report lists every uncaught error and
/// every `console.error`.
const ERROR_CAPTURE_JS: &str = "window.fcgraspErrors = [];\n\
window.addEventListener('error', function (e) { window.fcgraspErrors.push(String(e.message)); });\n\
(function () { var original = console.error; console.error = function () {\n\
  window.fcgraspErrors.push(Array.prototype.join.call(arguments, ' '));\n\
  original.apply(console, arguments); }; })();\n";

const CSS: &str = "body { font-family: sans-serif; margin: 1em auto; max-width: 1200px; \
padding: 0 1em; color: #222; }\n\
h1 { font-size: 1.3em; } h2 { font-size: 1.1em; }\n\
#stage { width: 100%; } #view { border: 1px solid #ccc; cursor: grab; display: block; }\n\
#controls { margin: 0.5em 0; } #controls label { margin-right: 1em; }\n\
#views button { margin-right: 0.4em; }\n\
#legend span { margin-right: 1.2em; white-space: nowrap; }\n\
.swatch { display: inline-block; width: 0.9em; height: 0.9em; margin-right: 0.3em; \
vertical-align: middle; }\n\
.help { color: #666; font-size: 0.9em; }\n\
#convergence svg { max-width: 100%; height: auto; }\n";

/// `&`, `<`, `>`, `"` and `'` as HTML entities.
fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// JSON that is safe inside `<script>`: `<`, `>`, `&`, U+2028 and U+2029 as `\uXXXX`
/// escapes (they can only occur inside JSON strings, where the escape means the same), so
/// no `</script>` or `<!--` can appear.
fn json_for_script(value: &Value) -> Result<String, RenderError> {
    let text = serde_json::to_string(value)?;
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    Ok(out)
}

fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The scene as the viewer reads it: glyphs precomputed, points flattened.
fn scene_json(scene: &Scene) -> Value {
    let (centre, radius) = extent(scene);
    let length = GLYPH_FRACTION * radius;
    let idx: Vec<usize> = drawn_points(scene).collect();
    let flat = |v: &[[f64; 3]]| -> Vec<f64> {
        idx.iter()
            .filter_map(|&i| v.get(i))
            .flat_map(|p| p.iter().copied())
            .collect()
    };
    let contacts: Vec<Value> = scene
        .contacts
        .iter()
        .enumerate()
        .map(|(f, c)| {
            let g = glyph(c, length);
            json!({
                "position": c.position,
                "normal": c.normal,
                "tail": g.tail,
                "rim": g.rim,
                "colour": hex(finger_colour(f)),
            })
        })
        .collect();
    let trajectories: Vec<Value> = scene
        .trajectories
        .iter()
        .map(
            |t| json!({"finger": t.finger, "colour": hex(finger_colour(t.finger)), "path": t.path}),
        )
        .collect();
    let views: Vec<Value> = VIEWS
        .iter()
        .map(|v| json!({"name": v.name, "azimuth": v.azimuth, "elevation": v.elevation}))
        .collect();
    json!({
        "title": scene.title,
        "centre": centre,
        "radius": radius,
        "glyphLength": length,
        "points": flat(&scene.points),
        "normals": flat(&scene.normals),
        "contacts": contacts,
        "trajectories": trajectories,
        "fingers": scene.fingers,
        "fingerRadius": scene.finger_radius,
        "views": views,
    })
}

/// The viewer page for `scene` and `convergence` (see the module docs of `render`).
pub fn render_html(scene: &Scene, convergence: &Convergence) -> Result<String, RenderError> {
    scene.validate()?;
    let svg = convergence_svg(convergence)?;
    let data = json_for_script(&scene_json(scene))?;
    let title = escape_html(&scene.title);
    let mut page = String::with_capacity(data.len() + svg.len() + VIEWER_JS.len() + 4096);
    page.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    page.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    page.push_str(&format!("<title>{title}</title>\n<style>\n{CSS}</style>\n"));
    page.push_str(&format!(
        "<script>\n{ERROR_CAPTURE_JS}</script>\n</head>\n<body>\n"
    ));
    page.push_str(&format!("<h1>{title}</h1>\n"));
    page.push_str(
        "<div id=\"controls\">\
         <label><input type=\"checkbox\" id=\"layer-points\"> points</label>\
         <label><input type=\"checkbox\" id=\"layer-forces\"> forces and cones</label>\
         <label><input type=\"checkbox\" id=\"layer-trajectories\"> trajectories</label>\
         <label><input type=\"checkbox\" id=\"layer-hand\"> hand</label>\
         <span id=\"views\">view: </span></div>\n",
    );
    page.push_str(
        "<div id=\"stage\"><canvas id=\"view\" width=\"900\" height=\"600\" \
         aria-label=\"3-D view of the object and the grasp\"></canvas></div>\n",
    );
    page.push_str(
        "<p class=\"help\">Drag to rotate, wheel to zoom, double-click to go back to the \
         isometric view. Contacts are filled where their normal faces you, hollow where it \
         faces away; forces are drawn where they are applied.</p>\n",
    );
    page.push_str("<div id=\"legend\"></div>\n<h2>Convergence</h2>\n");
    page.push_str(&format!("<div id=\"convergence\">\n{svg}</div>\n"));
    if !convergence.epsilon.is_empty() {
        let q = quality_svg(convergence)?;
        page.push_str(&format!(
            "<h2>Quality</h2>\n<div id=\"quality\">\n{q}</div>\n"
        ));
    }
    page.push_str("<output id=\"render-status\" hidden>pending</output>\n");
    page.push_str(&format!(
        "<script id=\"scene-data\" type=\"application/json\">{data}</script>\n"
    ));
    page.push_str(&format!(
        "<script>\n{VIEWER_JS}</script>\n</body>\n</html>\n"
    ));
    Ok(page)
}

/// Writes the viewer page to `path` (its folder must exist).
pub fn write_html(
    path: &Path,
    scene: &Scene,
    convergence: &Convergence,
) -> Result<(), RenderError> {
    let page = render_html(scene, convergence)?;
    std::fs::write(path, page).map_err(|source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_json_cannot_close_the_script() {
        let v = json!({"title": "</script><!-- & \u{2028}"});
        let s = json_for_script(&v).unwrap();
        assert!(!s.contains('<') && !s.contains('>') && !s.contains('&'));
        let back: Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back, v);
        assert!(!VIEWER_JS.contains("</script") && !ERROR_CAPTURE_JS.contains("</script"));
        assert_eq!(
            escape_html("<a href='x'>&\""),
            "&lt;a href=&#39;x&#39;&gt;&amp;&quot;"
        );
    }
}

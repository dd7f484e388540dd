//! The SVG plots of `fcgrasp plan --plot`: well-formed, deterministic, every series there.
#![allow(clippy::unwrap_used, clippy::expect_used)]

// The CLI crate is a binary, so the rendering module is compiled into this test directly.
#[allow(dead_code, unused_imports)]
#[path = "../src/render/mod.rs"]
mod render;

use fcgrasp::geometry::generators::fibonacci_sphere;
use render::plot::{convergence_svg, view_svg};
use render::{write_plots, Contact, Convergence, RenderError, Scene, Trajectory, VIEWS};

/// `n` points spread evenly over the unit sphere (a Fibonacci lattice) with their normals.
fn sphere(n: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let points = fibonacci_sphere(n);
    (points.clone(), points)
}

const POINTS: usize = 400;

/// A sphere with three contacts (cones `(0.5, 8)` or frictionless), a trajectory of five
/// steps per finger and, optionally, a three-joint hand.
fn scene(cone: Option<(f64, usize)>, hand: bool) -> Scene {
    let (points, normals) = sphere(POINTS);
    let picks = [10, 200, 390];
    let contacts = picks
        .iter()
        .map(|&i| Contact {
            position: points[i],
            normal: normals[i],
            cone,
        })
        .collect();
    let trajectories = picks
        .iter()
        .enumerate()
        .map(|(f, &i)| Trajectory {
            finger: f,
            path: (0..5)
                .map(|k| points[(i + 4 * POINTS - 7 * (4 - k)) % POINTS])
                .collect(),
        })
        .collect();
    let fingers = if hand {
        picks
            .iter()
            .map(|&i| {
                let tip = points[i];
                (0..4)
                    .map(|k| {
                        let s = 1.0 + 0.3 * (3 - k) as f64;
                        [tip[0] * s, tip[1] * s, tip[2] * s - 0.1 * (3 - k) as f64]
                    })
                    .collect()
            })
            .collect()
    } else {
        Vec::new()
    };
    Scene {
        points,
        normals,
        contacts,
        trajectories,
        finger_radius: vec![0.08; fingers.len()],
        fingers,
        title: "Sphere & <friends>".into(),
    }
}

/// Ten steps: `||PO||` falls to a local minimum at step 4, rises, falls again; `||PQ||`
/// is unbounded at step 2; the last grasp is form-closure.
fn convergence() -> Convergence {
    let po = vec![1.0, 0.8, 0.6, 0.5, 0.45, 0.7, 0.5, 0.3, 0.2, 0.1];
    let po_minus_pq = po
        .iter()
        .enumerate()
        .map(|(k, &v)| (k != 2).then_some(v - 0.05 * k as f64 - 0.2))
        .collect();
    Convergence {
        po,
        po_minus_pq,
        local_minima: vec![4],
        title: "Convergence".into(),
        epsilon: vec![],
        objective: "epsilon-l1".into(),
    }
}

/// One element of a parsed document.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

fn check_text(text: &str) -> Result<(), String> {
    let mut rest = text;
    while let Some(i) = rest.find('&') {
        let tail = &rest[i..];
        let end = tail.find(';').ok_or("unterminated entity")?;
        let entity = &tail[1..end];
        let known = ["amp", "lt", "gt", "quot", "apos"].contains(&entity)
            || (entity.starts_with('#') && entity[1..].chars().all(|c| c.is_ascii_digit()));
        if !known {
            return Err(format!("unknown entity &{entity};"));
        }
        rest = &tail[end..];
    }
    Ok(())
}

fn is_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == ':' || c == '_')
}

/// Every element of an XML document in document order, or why it is not well-formed
/// (tags balanced and named, attributes quoted and unique, entities known, one root).
fn parse(doc: &str) -> Result<Vec<Element>, String> {
    let mut out = Vec::new();
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    let mut rest = doc;
    while let Some(open) = rest.find('<') {
        let text = &rest[..open];
        if stack.is_empty() && !text.trim().is_empty() {
            return Err(format!("text outside the root: {text:?}"));
        }
        check_text(text)?;
        let after = &rest[open..];
        let close = after.find('>').ok_or("unterminated tag")?;
        let tag = &after[1..close];
        rest = &after[close + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let top = stack.pop().ok_or("close tag without open")?;
            if top != name.trim() {
                return Err(format!("</{name}> closes <{top}>"));
            }
            continue;
        }
        let (body, selfclosing) = match tag.strip_suffix('/') {
            Some(b) => (b, true),
            None => (tag, false),
        };
        let name_end = body.find(char::is_whitespace).unwrap_or(body.len());
        let name = &body[..name_end];
        if !is_name(name) {
            return Err(format!("bad tag name {name:?}"));
        }
        let mut attrs: Vec<(String, String)> = Vec::new();
        let mut a = body[name_end..].trim_start();
        while !a.is_empty() {
            let eq = a
                .find('=')
                .ok_or_else(|| format!("attribute without value in <{name}>"))?;
            let key = a[..eq].trim();
            if !is_name(key) || attrs.iter().any(|(k, _)| k == key) {
                return Err(format!("bad or repeated attribute {key:?} in <{name}>"));
            }
            let v = a[eq + 1..].trim_start();
            let quote = v.chars().next().filter(|&q| q == '"' || q == '\'');
            let quote = quote.ok_or_else(|| format!("unquoted attribute {key} in <{name}>"))?;
            let end = v[1..].find(quote).ok_or("unterminated attribute")?;
            let value = &v[1..1 + end];
            if value.contains('<') {
                return Err(format!("'<' in attribute {key}"));
            }
            check_text(value)?;
            attrs.push((key.to_owned(), value.to_owned()));
            a = v[end + 2..].trim_start();
        }
        if stack.is_empty() {
            roots += 1;
        }
        if !selfclosing {
            stack.push(name.to_owned());
        }
        out.push(Element {
            name: name.to_owned(),
            attrs,
        });
    }
    if !rest.trim().is_empty() {
        return Err("text after the root".into());
    }
    if !stack.is_empty() || roots != 1 {
        return Err(format!("unclosed {stack:?} or {roots} roots"));
    }
    Ok(out)
}

/// The number of `name` elements whose attributes include every `(key, value)` of `with`.
fn count(elements: &[Element], name: &str, with: &[(&str, &str)]) -> usize {
    elements
        .iter()
        .filter(|e| e.name == name && with.iter().all(|&(k, v)| e.attr(k) == Some(v)))
        .count()
}

/// `(name, with, n)`: `n` elements `name` carry every attribute `(key, value)` of `with`.
type Expect<'a> = (&'a str, Vec<(&'a str, &'a str)>, usize);

/// Parses `svg`, checks the root, and checks each expected count.
fn check(svg: &str, expected: &[Expect]) {
    let elements = parse(svg).unwrap_or_else(|e| panic!("not well-formed: {e}"));
    assert_eq!(elements[0].name, "svg");
    assert_eq!(
        elements[0].attr("xmlns"),
        Some("http://www.w3.org/2000/svg")
    );
    for (name, with, n) in expected {
        assert_eq!(count(&elements, name, with), *n, "<{name}> with {with:?}");
    }
}

const PO: &str = "#1F77B4";
const PO_PQ: &str = "#D62728";
const MINIMUM: &str = "#707070";

#[test]
fn writes_four_well_formed_deterministic_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plots");
    let s = scene(Some((0.5, 8)), true);
    let c = convergence();
    let paths = write_plots(&out, &s, &c).unwrap();
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap().to_owned())
        .collect();
    assert_eq!(
        names,
        [
            "convergence.svg",
            "view_front.svg",
            "view_top.svg",
            "view_iso.svg"
        ]
    );
    let first: Vec<Vec<u8>> = paths.iter().map(|p| std::fs::read(p).unwrap()).collect();
    for bytes in &first {
        parse(std::str::from_utf8(bytes).unwrap()).unwrap();
    }
    // Byte for byte the same on a second run, and no font file is needed for the text.
    let again = write_plots(&out, &s, &c).unwrap();
    for (p, bytes) in again.iter().zip(&first) {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{}", p.display());
    }
    let text = std::str::from_utf8(&first[1]).unwrap();
    assert!(text.contains("Sphere &amp; &lt;friends&gt; (front view)"));
}

/// With an improvement path, `quality.svg` follows `convergence.svg`: one line through
/// one marker per grasp of the path.
#[test]
fn the_quality_plot_draws_the_improvement_path() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(Some((0.5, 8)), true);
    let mut c = convergence();
    c.epsilon = vec![0.002, 0.01, 0.03, 0.031];
    let paths = write_plots(dir.path(), &s, &c).unwrap();
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap().to_owned())
        .collect();
    assert_eq!(&names[..2], ["convergence.svg", "quality.svg"]);
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    check(
        &svg,
        &[
            ("polyline", vec![("stroke", PO)], 1),
            ("circle", vec![("fill", PO)], 4),
        ],
    );
    c.epsilon = vec![f64::NAN];
    assert!(write_plots(dir.path(), &s, &c).is_err());
}

#[test]
fn convergence_plot_has_both_curves_the_zero_line_and_the_minima() {
    let c = convergence();
    let svg = convergence_svg(&c).unwrap();
    check(
        &svg,
        &[
            // The curve and its legend sample.
            ("polyline", vec![("stroke", PO)], 2),
            // Two runs (the gap at step 2) and the legend sample.
            ("polyline", vec![("stroke", PO_PQ)], 3),
            // One vertical line per minimum and the legend sample; one marker each.
            ("polyline", vec![("stroke", MINIMUM)], 2),
            ("circle", vec![("fill", MINIMUM)], 1),
        ],
    );
    for label in [
        "iteration",
        "distance",
        "||PO||",
        "||PO|| - ||PQ||",
        "local minimum",
    ] {
        assert!(svg.contains(&format!(">\n{label}\n<")), "label {label}");
    }
    // The dashed zero line: black dashes along one row of pixels.
    let elements = parse(&svg).unwrap();
    let dashes: Vec<&Element> = elements
        .iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == Some("#000000"))
        .filter(|e| {
            let ys: Vec<&str> = e
                .attr("points")
                .unwrap()
                .split_whitespace()
                .map(|p| p.split(',').nth(1).unwrap())
                .collect();
            ys.len() == 2 && ys[0] == ys[1]
        })
        .collect();
    assert!(dashes.len() > 10, "{} dashes", dashes.len());

    // Two minima, no gap, one value only, and no trace at all.
    let mut two = convergence();
    two.local_minima = vec![4, 8];
    two.po_minus_pq = two.po.iter().map(|&v| Some(v - 0.3)).collect();
    check(
        &convergence_svg(&two).unwrap(),
        &[
            ("polyline", vec![("stroke", PO_PQ)], 2),
            ("polyline", vec![("stroke", MINIMUM)], 3),
            ("circle", vec![("fill", MINIMUM)], 2),
        ],
    );
    let one = Convergence {
        po: vec![0.5],
        po_minus_pq: vec![Some(-0.1)],
        local_minima: vec![],
        title: "one".into(),
        epsilon: vec![],
        objective: "epsilon-l1".into(),
    };
    check(
        &convergence_svg(&one).unwrap(),
        &[
            ("circle", vec![("fill", PO_PQ)], 1),
            ("polyline", vec![("stroke", MINIMUM)], 0),
        ],
    );
    let empty = convergence_svg(&Convergence::default()).unwrap();
    check(&empty, &[("polyline", vec![("stroke", PO_PQ)], 0)]);
    assert!(empty.contains("no trace recorded"));
}

const FRONT: &str = "#787878";
const BACK: &str = "#CDCDCD";
const HAND: &str = "#3C3C3C";
const FINGERS: [&str; 3] = ["#1F77B4", "#D62728", "#2CA02C"];

#[test]
fn views_draw_points_contacts_cones_trajectories_and_the_hand() {
    let s = scene(Some((0.5, 8)), true);
    for view in &VIEWS {
        let svg = view_svg(&s, view).unwrap();
        let elements = parse(&svg).unwrap();
        let front = count(&elements, "circle", &[("fill", FRONT)]);
        let back = count(&elements, "circle", &[("fill", BACK)]);
        assert_eq!(front + back, POINTS, "{}", view.name);
        // On a sphere about half the points face any viewer.
        assert!(front.abs_diff(back) < POINTS / 10, "{front} / {back}");
        let mut expected: Vec<Expect> = vec![
            ("polyline", vec![("stroke", HAND)], 3),
            ("circle", vec![("fill", HAND)], 12),
            ("circle", vec![("r", "6")], 6),
        ];
        for colour in FINGERS {
            // The trajectory.
            expected.push((
                "polyline",
                vec![("stroke", colour), ("stroke-width", "2")],
                1,
            ));
            // Eight cone edges and the rim.
            expected.push((
                "polyline",
                vec![("stroke", colour), ("stroke-width", "1")],
                9,
            ));
            // The trajectory's start, and the legend's swatch.
            expected.push(("circle", vec![("r", "3"), ("stroke", colour)], 1));
            expected.push(("rect", vec![("fill", colour)], 1));
        }
        check(&svg, &expected);
        assert!(svg.contains(&format!("({} view)", view.name)));
        // The links are capsules of their radius (0.08 on a unit sphere): strokes wider
        // than the 3 px of a bare line.
        for e in elements
            .iter()
            .filter(|e| e.name == "polyline" && e.attr("stroke") == Some(HAND))
        {
            let w: f64 = e.attr("stroke-width").unwrap().parse().unwrap();
            assert!(w > 3.0, "{w}");
        }
    }
}

#[test]
fn frictionless_contacts_get_arrows_and_no_hand_draws_no_hand() {
    let s = scene(None, false);
    let svg = view_svg(&s, &VIEWS[0]).unwrap();
    let mut expected: Vec<Expect> = vec![
        ("polyline", vec![("stroke", HAND)], 0),
        ("circle", vec![("fill", HAND)], 0),
    ];
    for colour in FINGERS {
        // The trajectory, the arrow's shaft and its head; no cone.
        expected.push((
            "polyline",
            vec![("stroke", colour), ("stroke-width", "2")],
            3,
        ));
        expected.push((
            "polyline",
            vec![("stroke", colour), ("stroke-width", "1")],
            0,
        ));
    }
    check(&svg, &expected);

    // Without normals every point is one grey; thinning keeps big clouds bounded.
    let mut plain = scene(None, false);
    plain.normals.clear();
    let svg = view_svg(&plain, &VIEWS[2]).unwrap();
    check(&svg, &[("circle", vec![("fill", "#969696")], POINTS)]);
    let (points, normals) = sphere(render::MAX_DRAWN_POINTS * 2 + 1);
    let big = Scene {
        points,
        normals,
        ..Scene::default()
    };
    let svg = view_svg(&big, &VIEWS[0]).unwrap();
    let dots = count(&parse(&svg).unwrap(), "circle", &[("r", "1")]);
    assert_eq!(dots, render::MAX_DRAWN_POINTS * 2 / 3 + 1);
}

/// `write_plots` rejects `scene` or `conv` with an `InvalidInput` error naming `needle`.
fn check_invalid(scene: &Scene, conv: &Convergence, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    match write_plots(dir.path(), scene, conv) {
        Err(RenderError::InvalidInput(m)) => assert!(m.contains(needle), "{m}"),
        other => panic!("expected InvalidInput({needle}), got {other:?}"),
    }
}

#[test]
fn inconsistent_input_is_an_error() {
    let good = scene(Some((0.5, 8)), false);
    let c = convergence();
    let mut s = good.clone();
    s.normals.pop();
    check_invalid(&s, &c, "normals for");
    let mut s = good.clone();
    s.points[3][1] = f64::NAN;
    check_invalid(&s, &c, "point 3");
    let mut s = good.clone();
    s.contacts[1].cone = Some((0.0, 8));
    check_invalid(&s, &c, "contact 1");
    let mut s = good.clone();
    s.contacts[0].cone = Some((0.5, 2));
    check_invalid(&s, &c, "contact 0");
    let mut s = good.clone();
    s.trajectories[0].path[0][0] = f64::INFINITY;
    check_invalid(&s, &c, "trajectory");
    let mut k = convergence();
    k.po_minus_pq.pop();
    check_invalid(&good, &k, "values of");
    let mut k = convergence();
    k.local_minima.push(10);
    check_invalid(&good, &k, "step 10");
    let mut k = convergence();
    k.po[0] = f64::NAN;
    check_invalid(&good, &k, "not finite");

    // A folder that cannot be made is an I/O error with its path.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    match write_plots(&file.join("sub"), &good, &c) {
        Err(RenderError::Io { path, .. }) => assert_eq!(path, file.join("sub")),
        other => panic!("expected Io, got {other:?}"),
    }
}

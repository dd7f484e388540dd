//! Integration tests: every subcommand through the real binary.
//!
//! One helper runs `fcgrasp` and returns (exit code, stdout, stderr); the tests are tables
//! of arguments and what must come back. Objects are the small built-ins or tiny files
//! written to a temporary directory, so the whole file runs in seconds in a debug build.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use fcgrasp::geometry::generators::fibonacci_sphere;
use serde_json::Value;

/// Runs the binary with `args`; returns (exit code, stdout, stderr).
fn fcgrasp(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fcgrasp"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        String::from_utf8(out.stderr).expect("stderr is UTF-8"),
    )
}

/// Panics when `child` has already exited (it was to keep running until `what`), so a wait
/// for its output ends without a clock bound.
fn assert_running(child: &mut std::process::Child, what: &str) {
    if let Some(status) = child.try_wait().unwrap() {
        panic!("the batch exited ({status}) {what}");
    }
}

/// Runs with `args`, expects `code`, and parses stdout as one JSON document.
fn json_with_code(args: &[&str], code: i32) -> Value {
    let (c, out, err) = fcgrasp(args);
    assert_eq!(c, code, "fcgrasp {args:?}: exit {c}, stderr: {err}");
    assert_eq!(out.lines().count(), 1, "one JSON line for {args:?}: {out}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// Runs with `args`, expects success and one JSON document.
fn json(args: &[&str]) -> Value {
    json_with_code(args, 0)
}

/// Expects exit `code`, one `error: ...` line on stderr containing `needle`, no stdout.
fn check_error(args: &[&str], code: i32, needle: &str) {
    let (c, out, err) = fcgrasp(args);
    assert_eq!(c, code, "fcgrasp {args:?}: exit {c}, stderr: {err}");
    assert!(out.is_empty(), "fcgrasp {args:?} printed {out}");
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error: "),
        "fcgrasp {args:?}: stderr {err}"
    );
    assert!(
        err.contains(needle),
        "fcgrasp {args:?}: stderr {err:?} lacks {needle:?}"
    );
    assert!(
        !err.contains("panicked"),
        "fcgrasp {args:?} panicked: {err}"
    );
    assert!(!err.contains("RUST_BACKTRACE"), "fcgrasp {args:?}: {err}");
}

/// 14 points on the ellipsoid x^2 + y^2/0.49 + z^2/0.25 = 1 (drawn once, uniformly in
/// angle, seed 0): no 7-finger frictionless form-closure grasp exists.
const ELLIPSOID_NONE: &str = "\
0.478928 -0.497180 0.257954 0.314192 -0.665645 0.676905
-0.769225 0.293506 -0.241083 -0.560950 0.436809 -0.703230
-0.979296 -0.048644 -0.095066 -0.928055 -0.094078 -0.360366
0.193778 -0.629108 -0.196687 0.127637 -0.845673 -0.518215
-0.975356 0.101125 0.083382 -0.927795 0.196315 0.317264
0.837879 -0.382043 0.004687 0.731976 -0.681134 0.016378
-0.170737 0.589459 0.255804 -0.107484 0.757312 0.644147
-0.637777 -0.410711 -0.249494 -0.439557 -0.577679 -0.687806
0.219421 -0.097818 0.482785 0.112305 -0.102175 0.988407
0.219486 -0.386509 0.402166 0.121596 -0.436995 0.891207
-0.327694 0.577797 0.229832 -0.214083 0.770358 0.600597
0.748246 -0.386415 0.183984 0.569974 -0.600716 0.560597
-0.592669 0.073366 -0.399299 -0.346554 0.087551 -0.933935
-0.892874 0.274337 0.110887 -0.780879 0.489645 0.387913
";

/// 14 points on the same ellipsoid (seed 2): form-closure grasps exist, and the tree
/// needs several nodes to find one.
const ELLIPSOID_SOME: &str = "\
0.427888 -0.084912 0.447827 0.231311 -0.093678 0.968359
0.522565 0.135737 -0.415128 0.296457 0.157153 -0.942028
0.451163 -0.530212 0.235970 0.299756 -0.718933 0.627121
-0.446244 -0.565927 -0.191864 -0.306334 -0.792845 -0.526837
-0.768353 -0.422331 0.106802 -0.624091 -0.700074 0.346997
-0.637199 -0.249625 -0.341617 -0.400383 -0.320105 -0.858619
-0.885818 0.288604 -0.106468 -0.773074 0.514023 -0.371669
-0.024230 -0.099063 0.494820 -0.012178 -0.101606 0.994750
0.946161 -0.217983 0.044177 0.892307 -0.419543 0.166650
-0.833427 0.210641 -0.231759 -0.632039 0.326003 -0.703029
0.318463 0.051191 -0.472555 0.165892 0.054420 -0.984641
-0.909186 0.142705 -0.181535 -0.757993 0.242803 -0.605386
-0.452942 0.297683 0.391789 -0.260199 0.348996 0.900276
-0.979683 -0.111944 0.060510 -0.946850 -0.220801 0.233929
";

/// Two points on each face of the cube [-1, 1]^3 (12 points, normals the face normals).
fn cube12() -> String {
    let faces: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
        ([1., 0., 0.], [0., 1., 0.], [0., 0., 1.]),
        ([-1., 0., 0.], [0., 1., 0.], [0., 0., 1.]),
        ([0., 1., 0.], [1., 0., 0.], [0., 0., 1.]),
        ([0., -1., 0.], [1., 0., 0.], [0., 0., 1.]),
        ([0., 0., 1.], [1., 0., 0.], [0., 1., 0.]),
        ([0., 0., -1.], [1., 0., 0.], [0., 1., 0.]),
    ];
    let mut s = String::from("# two points on each face of a cube\n");
    for (n, a, b) in faces {
        for (u, v) in [(0.5, 0.2), (-0.4, -0.3)] {
            let p: Vec<f64> = (0..3).map(|i| n[i] + u * a[i] + v * b[i]).collect();
            s.push_str(&format!(
                "{} {} {} {} {} {}\n",
                p[0], p[1], p[2], n[0], n[1], n[2]
            ));
        }
    }
    s
}

/// 16 points on a cap whose normals all point up within 25 degrees: with mu = 0.3 every
/// finger pushes down, so nothing is form-closure.
fn cap16() -> String {
    let mut s = String::new();
    for i in 0..4 {
        for j in 0..4 {
            let (x, y) = ((i as f64 - 1.5) * 0.3, (j as f64 - 1.5) * 0.3);
            let z = 1.0 - 0.1 * (x * x + y * y);
            let n = [0.2 * x, 0.2 * y, 1.0];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            s.push_str(&format!(
                "{x} {y} {z} {} {} {}\n",
                n[0] / l,
                n[1] / l,
                n[2] / l
            ));
        }
    }
    s
}

/// A temporary directory holding the test objects.
struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn new() -> Files {
        let files = Files {
            dir: tempfile::tempdir().unwrap(),
        };
        files.write("none.txt", ELLIPSOID_NONE);
        files.write("some.txt", ELLIPSOID_SOME);
        files.write("cube.txt", &cube12());
        files.write("cap.txt", &cap16());
        files
    }

    fn write(&self, name: &str, text: &str) -> String {
        let p = self.dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).to_str().unwrap().to_owned()
    }
}

/// stdout with the timings cut out (the only fields that vary): `elapsed_seconds`, and the
/// `seconds` of the improvement path's steps.
fn without_elapsed(s: &str) -> String {
    let mut s = s.to_owned();
    for key in ["\"elapsed_seconds\":", "\"seconds\":"] {
        let mut out = String::new();
        let mut rest = s.as_str();
        while let Some(i) = rest.find(key) {
            out.push_str(&rest[..i + key.len()]);
            rest = &rest[i + key.len()..];
            let end = rest.find([',', '}']).unwrap_or(rest.len());
            rest = &rest[end..];
        }
        out.push_str(rest);
        s = out;
    }
    s
}

/// A plan's JSON with its timings nulled (see [`without_elapsed`]).
fn null_timings(v: &mut Value) {
    v["elapsed_seconds"] = Value::Null;
    if let Some(path) = v
        .get_mut("improvement")
        .and_then(|i| i.get_mut("path"))
        .and_then(Value::as_array_mut)
    {
        for step in path {
            step["seconds"] = Value::Null;
        }
    }
}

fn grasp_of(v: &Value) -> Vec<usize> {
    v["grasp"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

#[test]
fn every_help_text_shows_an_example() {
    for sub in [
        "inspect",
        "inspect-hand",
        "generate",
        "check",
        "plan",
        "exhaustive",
        "batch",
    ] {
        let (code, out, _) = fcgrasp(&[sub, "--help"]);
        assert_eq!(code, 0, "{sub} --help");
        assert!(out.contains("Examples:"), "{sub} --help: {out}");
        assert!(
            out.contains(&format!("fcgrasp {sub} ")),
            "{sub} --help: {out}"
        );
    }
    let (code, out, _) = fcgrasp(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("Exit codes"));
}

#[test]
fn inspect_reports_the_object() {
    let v = json(&["inspect", "builtin:sphere", "--json"]);
    assert_eq!(v["points"], 800);
    assert_eq!(v["degree"]["min"], 4);
    assert_eq!(v["degree"]["max"], 4);
    assert_eq!(v["degree"]["mean"], 4.0);
    assert_eq!(v["center_of_mass"], serde_json::json!([0.0, 0.0, 0.0]));
    assert!((v["radius"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    assert!(v.get("positions").is_none());
    assert!(v["closed"].is_boolean());

    let (code, out, _) = fcgrasp(&["inspect", "builtin:patch"]);
    assert_eq!(code, 0);
    assert!(out.contains("points          1066"), "{out}");

    let f = Files::new();
    let v = json(&["inspect", &f.path("cube.txt"), "--points", "--json"]);
    assert_eq!(v["points"], 12);
    assert_eq!(v["format"], "text");
    assert_eq!(v["faces"], 0);
    assert_eq!(v["positions"].as_array().unwrap().len(), 12);
    assert_eq!(v["normals"][0], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(v["positions"][1], serde_json::json!([1.0, -0.4, -0.3]));
    // A point cloud gets knn:4 by default; knn:K changes it.
    assert!(v["degree"]["min"].as_u64().unwrap() >= 4);
    let v = json(&[
        "inspect",
        &f.path("cube.txt"),
        "--neighbors",
        "knn:6",
        "--json",
    ]);
    assert!(v["degree"]["min"].as_u64().unwrap() >= 6);
}

#[test]
fn inspect_centre_of_mass_choices() {
    let f = Files::new();
    let cube = f.path("cube.txt");
    let com = |args: &[&str]| -> Vec<f64> {
        let mut a = vec!["inspect", cube.as_str(), "--json"];
        a.extend_from_slice(args);
        json(&a)["center_of_mass"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    assert_eq!(com(&[]), [0.0, 0.0, 0.0]);
    assert_eq!(com(&["--com", "1,2,-3"]), [1.0, 2.0, -3.0]);
    assert_eq!(com(&["--com", "-1,0,0"]), [-1.0, 0.0, 0.0]);
    // The offsets (0.5, 0.2) and (-0.4, -0.3) on every face leave a mean of
    // (0.4, 0, -0.4) / 12.
    let mean = com(&["--com", "points"]);
    for (got, want) in mean.iter().zip([0.4 / 12.0, 0.0, -0.4 / 12.0]) {
        assert!((got - want).abs() < 1e-12, "{mean:?}");
    }
    // A point cloud bounds no solid.
    check_error(&["inspect", &cube, "--com", "mesh"], 2, "not closed");
    // The positions are relative to the centre of mass used.
    let v = json(&["inspect", &cube, "--com", "1,0,0", "--points", "--json"]);
    assert_eq!(v["positions"][0], serde_json::json!([0.0, 0.5, 0.2]));
}

#[test]
fn generate_writes_what_builtin_loads() {
    let f = Files::new();
    let out = f.path("sphere.ply");
    let (code, text, err) = fcgrasp(&["generate", "sphere", "--out", &out]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("800 points"), "{text}");
    let from_file = json(&["inspect", &out, "--json"]);
    let builtin = json(&["inspect", "builtin:sphere", "--json"]);
    for key in [
        "points",
        "faces",
        "degree",
        "edges",
        "closed",
        "center_of_mass",
    ] {
        assert_eq!(from_file[key], builtin[key], "{key}");
    }
    assert_eq!(from_file["format"], "ply");
    // Same indices, same verdicts.
    let args = ["--grasp", "162,464,394", "--friction", "0.5", "--json"];
    let mut a = vec!["check", out.as_str()];
    a.extend_from_slice(&args);
    let mut b = vec!["check", "builtin:sphere"];
    b.extend_from_slice(&args);
    assert_eq!(json(&a)["form_closure"], json(&b)["form_closure"]);
    // Seeds change the grid's phase.
    let v = json(&[
        "generate",
        "revolved",
        "--out",
        &f.path("r.ply"),
        "--seed",
        "4",
        "--json",
    ]);
    assert_eq!(v["points"], 5130);
    check_error(
        &["generate", "sphere", "--out", "/nonexistent-dir/x.ply"],
        2,
        "x.ply",
    );
    let (code, _, err) = fcgrasp(&["generate", "teapot", "--out", &f.path("t.ply")]);
    assert_eq!(code, 2);
    assert!(err.contains("teapot"), "{err}");
}

#[test]
fn check_prints_the_verdict_and_certificate() {
    // A 3-finger frictional grasp on the sphere that the tree finds (seed 0).
    let v = json(&[
        "check",
        "builtin:sphere",
        "--grasp",
        "162,464,394",
        "--friction",
        "0.5",
        "--json",
    ]);
    assert_eq!(v["form_closure"], true);
    assert_eq!(v["rank"], 6);
    assert!(v["pq"].as_f64().unwrap() > v["po"].as_f64().unwrap());
    assert_eq!(v["facet"].as_array().unwrap().len(), 6);
    assert_eq!(v["separating_hyperplane"].as_array().unwrap().len(), 6);
    assert_eq!(v["certificate"]["kind"], "form_closure");
    let alpha = v["certificate"]["alpha"].as_array().unwrap();
    assert_eq!(alpha.len(), 3 * 8, "8 cone sides by default");
    assert!(alpha.iter().all(|a| a.as_f64().unwrap() > 0.0));

    // Frictionless contacts on a sphere never resist torques: rank < 6.
    let v = json(&[
        "check",
        "builtin:sphere",
        "--grasp",
        "0,100,200,300,400,500,600",
        "--json",
    ]);
    assert_eq!(v["form_closure"], false);
    assert!(v["rank"].as_u64().unwrap() < 6);
    assert_eq!(v["certificate"]["kind"], "not_form_closure");
    assert!(v["certificate"]["max_dot"].as_f64().unwrap() <= 1e-6);

    // --cone-sides changes the number of wrenches.
    let v = json(&[
        "check",
        "builtin:sphere",
        "--grasp",
        "162,464,394",
        "--friction",
        "0.5",
        "--cone-sides",
        "12",
        "--json",
    ]);
    assert_eq!(v["certificate"]["alpha"].as_array().unwrap().len(), 36);

    // The readable summary names every field.
    let (code, out, _) = fcgrasp(&[
        "check",
        "builtin:sphere",
        "--grasp",
        "162,464,394",
        "--friction",
        "0.5",
    ]);
    assert_eq!(code, 0);
    for field in [
        "form_closure",
        "po",
        "pq",
        "rank",
        "facet",
        "separating_hyperplane",
        "certificate",
    ] {
        assert!(out.contains(field), "{field}: {out}");
    }
}

#[test]
fn check_answers_the_same_with_every_backend() {
    let f = Files::new();
    let some = f.path("some.txt");
    for grasp in ["0,1,2,3,4,9,12", "0,1,2,3,4,5,6"] {
        let verdicts: Vec<Value> = ["builtin", "minilp", "microlp", "clarabel"]
            .iter()
            .map(|lp| {
                json(&["check", &some, "--grasp", grasp, "--lp", lp, "--json"])["form_closure"]
                    .clone()
            })
            .collect();
        assert!(
            verdicts.iter().all(|v| *v == verdicts[0]),
            "{grasp}: {verdicts:?}"
        );
    }
    let v = json(&["check", &some, "--grasp", "0,1,2,3,4,9,12", "--json"]);
    assert_eq!(
        v["form_closure"], true,
        "the exhaustive search's first grasp"
    );
}

#[test]
fn check_grasps_file_prints_one_line_per_grasp_in_order() {
    let f = Files::new();
    let file = f.write(
        "grasps.csv",
        "# grasps on the sphere\n162,464,394\n\n0, 1, 2\n 162 , 394 , 464 \n",
    );
    let (code, out, err) = fcgrasp(&[
        "check",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--grasps",
        &file,
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(grasp_of(&lines[0]), [162, 464, 394]);
    assert_eq!(grasp_of(&lines[1]), [0, 1, 2]);
    assert_eq!(grasp_of(&lines[2]), [162, 394, 464]);
    assert_eq!(lines[0]["form_closure"], true);
    assert_eq!(lines[2]["form_closure"], true);
    // Each line is what --grasp prints.
    let single = json(&[
        "check",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--grasp",
        "0,1,2",
        "--json",
    ]);
    assert_eq!(lines[1], single);

    // A bad line anywhere: nothing is printed, the error names the line.
    let bad = f.write("bad.csv", "162,464,394\n1,2,x\n");
    check_error(
        &[
            "check",
            "builtin:sphere",
            "--friction",
            "0.5",
            "--grasps",
            &bad,
        ],
        2,
        "line 2",
    );
    let bad = f.write("bad2.csv", "162,464,394\n1,2,3\n4,4,5\n");
    check_error(
        &[
            "check",
            "builtin:sphere",
            "--friction",
            "0.5",
            "--grasps",
            &bad,
        ],
        2,
        "line 3",
    );
    let bad = f.write("bad3.csv", "1,2,800\n");
    check_error(
        &[
            "check",
            "builtin:sphere",
            "--friction",
            "0.5",
            "--grasps",
            &bad,
        ],
        2,
        "out of range",
    );
    check_error(
        &[
            "check",
            "builtin:sphere",
            "--grasps",
            &f.path("missing.csv"),
        ],
        2,
        "missing.csv",
    );
}

/// `plan` on an object: (arguments after OBJECT, status, exit code).
fn check_plan(object: &str, args: &[&str], status: &str, code: i32) -> Value {
    let mut a = vec!["plan", object, "--json"];
    a.extend_from_slice(args);
    let v = json_with_code(&a, code);
    assert_eq!(v["status"], status, "plan {object} {args:?}: {v}");
    v
}

#[test]
fn plan_answers() {
    let f = Files::new();
    let (none, some, cube, cap) = (
        f.path("none.txt"),
        f.path("some.txt"),
        f.path("cube.txt"),
        f.path("cap.txt"),
    );
    let cases: &[(&str, &[&str], &str, i32)] = &[
        ("builtin:sphere", &["--friction", "0.5"], "form_closure", 0),
        ("builtin:revolved", &[], "form_closure", 0),
        // Every normal of a sphere meets its centre: no frictionless grasp.
        ("builtin:sphere", &[], "no_solution", 0),
        // Thesis Example 2.
        ("builtin:patch", &[], "no_solution", 0),
        ("builtin:sphere", &["--fingers", "6"], "no_solution", 0),
        (
            "builtin:sphere",
            &["--friction", "0.5", "--fingers", "2"],
            "no_solution",
            0,
        ),
        (&none, &[], "no_solution", 0),
        (&some, &[], "form_closure", 0),
        (&cube, &["--friction", "0.5"], "form_closure", 0),
        (&cap, &["--friction", "0.3"], "no_solution", 0),
        (
            "builtin:sphere",
            &["--friction", "0.5", "--method", "local"],
            "form_closure",
            0,
        ),
        ("builtin:sphere", &["--method", "local"], "local_minimum", 0),
        (
            "builtin:sphere",
            &["--method", "local", "--max-iterations", "0"],
            "budget_exhausted",
            3,
        ),
        (
            "builtin:patch",
            &["--method", "tree", "--max-nodes", "0"],
            "budget_exhausted",
            3,
        ),
        // The portfolio's root union test proves it before any node search.
        ("builtin:patch", &["--max-nodes", "0"], "no_solution", 0),
        (
            "builtin:sphere",
            &[
                "--friction",
                "0.3",
                "--method",
                "local",
                "--heuristic",
                "po-pq",
                "--local-optimal",
                "--neighborhood",
                "graph",
            ],
            "form_closure",
            0,
        ),
    ];
    for (object, args, status, code) in cases {
        check_plan(object, args, status, *code);
    }
}

#[test]
fn plan_json_has_every_field() {
    let v = check_plan(
        "builtin:sphere",
        &["--friction", "0.5", "--seed", "3"],
        "form_closure",
        0,
    );
    for key in [
        "status",
        "grasp",
        "contacts",
        "center_of_mass",
        "iterations",
        "fc_tests",
        "local_minima",
        "nodes_expanded",
        "max_depth",
        "trace",
        "certificate",
        "quality",
        "objective",
        "improvement",
        "elapsed_seconds",
        "method",
        "found_by",
    ] {
        assert!(v.get(key).is_some(), "{key} missing: {v}");
    }
    assert_eq!(v["method"], "portfolio");
    let by_tree = v["found_by"] == "tree";
    assert!(
        by_tree || v["found_by"] == "sampling" || v["found_by"] == "local",
        "{v}"
    );
    assert!(v.get("trace_omitted").is_none(), "a short trace is not cut");
    assert!(v.get("joint_angles").is_none(), "no hand, no joint angles");
    let grasp = grasp_of(&v);
    assert_eq!(grasp.len(), 3);
    let contacts = v["contacts"].as_array().unwrap();
    for (c, g) in contacts.iter().zip(&grasp) {
        assert_eq!(c["index"].as_u64().unwrap() as usize, *g);
        let n: Vec<f64> = c["normal"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!((n.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
        // On the unit sphere the position is the normal.
        let p: Vec<f64> = c["position"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(p.iter().zip(&n).all(|(a, b)| (a - b).abs() < 1e-6));
    }
    assert_eq!(v["certificate"]["kind"], "form_closure");
    let trace = v["trace"].as_array().unwrap();
    let last = trace.last().unwrap();
    assert_eq!(last["form_closure"], true);
    // The trace ends at the first form-closure grasp, where the epsilon search starts; its
    // path ends at the plan's grasp, every step raising the epsilon.
    let path = v["improvement"]["path"].as_array().unwrap();
    assert_eq!(grasp_of(last), grasp_of(&path[0]));
    assert_eq!(grasp_of(path.last().unwrap()), grasp);
    for w in path.windows(2) {
        assert!(w[1]["epsilon"].as_f64().unwrap() > w[0]["epsilon"].as_f64().unwrap());
    }
    assert_eq!(
        path.last().unwrap()["epsilon"].as_f64().unwrap(),
        v["quality"]["epsilon_l1"].as_f64().unwrap()
    );
    assert_eq!(v["objective"], "epsilon-l1");
    assert_eq!(v["improvement"]["status"], "local_optimum");
    for step in trace {
        for key in ["iteration", "grasp", "po", "pq", "form_closure"] {
            assert!(step.get(key).is_some(), "{key} missing in {step}");
        }
        // Tree steps name their node; local-search and sampled steps have none.
        assert_eq!(step.get("node").is_some(), by_tree, "{step}");
    }
    // The check of the planned grasp agrees.
    let g = grasp
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let c = json(&[
        "check",
        "builtin:sphere",
        "--grasp",
        &g,
        "--friction",
        "0.5",
        "--json",
    ]);
    assert_eq!(c["form_closure"], true);

    // Local method (the thesis's single start): iterations in the trace count up from 0.
    let v = check_plan(
        "builtin:revolved",
        &[
            "--method",
            "local",
            "--neighborhood",
            "graph",
            "--seed",
            "1",
            "--probes",
            "0",
        ],
        "form_closure",
        0,
    );
    let trace = v["trace"].as_array().unwrap();
    for (i, step) in trace.iter().enumerate() {
        assert_eq!(step["iteration"].as_u64().unwrap() as usize, i);
        assert!(step.get("node").is_none());
    }
    assert_eq!(v["iterations"].as_u64().unwrap() as usize, trace.len() - 1);
    assert_eq!(v["nodes_expanded"], 0);
    let v = check_plan(
        "builtin:revolved",
        &["--method", "local", "--no-trace"],
        "form_closure",
        0,
    );
    assert!(v["trace"].as_array().unwrap().is_empty());

    // no_solution: the reason, no grasp.
    let v = check_plan("builtin:sphere", &["--fingers", "5"], "no_solution", 0);
    assert!(v["reason"].as_str().unwrap().contains("at least 7"), "{v}");
    assert!(v["grasp"].is_null());
    assert!(v["certificate"].is_null());
    assert_eq!(v["nodes_expanded"], 0, "answered without searching");
}

#[test]
fn plan_min_epsilon_finds_a_grasp_above_the_floor_or_proves_none() {
    let base = ["plan", "builtin:sphere", "--friction", "0.5", "--json"];
    let default = json(&base);
    let best = default["quality"]["epsilon_l1"].as_f64().unwrap();
    assert!(default.get("min_epsilon").is_none());
    // Below the default plan's epsilon: a grasp that reaches the floor.
    let floor = format!("{}", 0.9 * best);
    let v = json(&[&base[..], &["--min-epsilon", &floor]].concat());
    assert_eq!(v["status"], "form_closure", "{v}");
    assert_eq!(v["min_epsilon"].as_f64().unwrap(), 0.9 * best);
    assert!(
        v["quality"]["epsilon_l1"].as_f64().unwrap() >= 0.9 * best,
        "{v}"
    );
    // Out of reach (every wrench of a unit-normal grasp is within about 1.2 of the
    // origin): a proof, not a failure.
    let v = json(&[&base[..], &["--min-epsilon", "10", "--method", "tree"]].concat());
    assert_eq!(v["status"], "no_solution", "{v}");
    let reason = v["reason"].as_str().unwrap();
    assert!(reason.contains("epsilon_l1 >= 10"), "{reason}");
    assert!(v.get("grasp").is_none_or(Value::is_null), "{v}");
    // The text summary states the floor.
    let (code, out, err) = fcgrasp(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--min-epsilon",
        &floor,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("min epsilon     epsilon_l1 >= "), "{out}");
    // Settings it cannot honour are refused.
    for (args, needle) in [
        (&["--min-epsilon", "0"][..], "positive"),
        (&["--min-epsilon", "-1"][..], "positive"),
        (&["--min-epsilon", "inf"][..], "positive"),
        (&["--min-epsilon", "x"][..], "min-epsilon"),
        (
            &["--min-epsilon", "0.01", "--method", "local"][..],
            "complete method",
        ),
        (
            &["--min-epsilon", "0.01", "--objective", "epsilon-linf"][..],
            "epsilon-l1",
        ),
    ] {
        let all = [&["plan", "builtin:sphere", "--friction", "0.5"][..], args].concat();
        check_error(&all, 2, needle);
    }
}

#[test]
fn plan_improve_restarts_lists_each_restart() {
    let args = [
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--seed",
        "2",
        "--no-trace",
        "--json",
    ];
    let alone = json(&args);
    assert!(alone["improvement"].get("restarts").is_none());
    let v = json(&[&args[..], &["--improve-restarts", "3"]].concat());
    let i = &v["improvement"];
    let restarts = i["restarts"].as_array().unwrap();
    assert_eq!(restarts.len(), 3);
    for r in restarts {
        assert_eq!(r["status"], "form_closure", "{r}");
        for key in ["seed", "first_epsilon", "epsilon", "seconds"] {
            assert!(r.get(key).is_some(), "{key} missing in {r}");
        }
    }
    let kept = i["from_restart"].as_u64().unwrap() as usize;
    let eps = v["quality"]["epsilon_l1"].as_f64().unwrap();
    assert_eq!(restarts[kept - 1]["epsilon"].as_f64().unwrap(), eps);
    assert!(eps >= alone["quality"]["epsilon_l1"].as_f64().unwrap());
    // The text output: the same command without `--no-trace --json`.
    let (code, out, err) = fcgrasp(&[&args[..6], &["--improve-restarts", "3"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("restarts        3 (final epsilons "), "{out}");
    assert!(out.contains(&format!("kept restart {kept}'s")), "{out}");
    check_error(
        &["plan", "builtin:sphere", "--improve-restarts", "-1"],
        2,
        "improve-restarts",
    );
}

#[test]
fn plan_budgets() {
    let v = check_plan(
        "builtin:airfoil",
        &["--neighborhood", "graph", "--max-nodes", "5", "--no-trace"],
        "budget_exhausted",
        3,
    );
    assert_eq!(v["budget"], "nodes");
    assert_eq!(v["nodes_expanded"], 5);
    // A limit shorter than loading the object: out of time before the first node.
    let v = check_plan(
        "builtin:airfoil",
        &["--time-limit", "0.000001", "--no-trace"],
        "budget_exhausted",
        3,
    );
    assert_eq!(v["budget"], "time");
    assert_eq!(v["nodes_expanded"], 0);
    assert!(v["reason"].as_str().unwrap().contains("time limit"));
    // A tiny positive limit is a limit, not "none" (it rounded to zero once).
    for method in ["portfolio", "tree", "local"] {
        let v = check_plan(
            "builtin:airfoil",
            &["--method", method, "--time-limit", "1e-10", "--no-trace"],
            "budget_exhausted",
            3,
        );
        assert_eq!(v["budget"], "time", "{method}");
    }
    let v = check_plan(
        "builtin:airfoil",
        &[
            "--method",
            "local",
            "--time-limit",
            "0.000001",
            "--no-trace",
        ],
        "budget_exhausted",
        3,
    );
    assert_eq!(v["budget"], "time");
    assert_eq!(v["iterations"], 0);
    // The readable summary says why too.
    let (code, out, _) = fcgrasp(&[
        "plan",
        "builtin:patch",
        "--method",
        "tree",
        "--max-nodes",
        "0",
    ]);
    assert_eq!(code, 3);
    assert!(
        out.contains("budget_exhausted") && out.contains("node limit"),
        "{out}"
    );
}

#[test]
fn plan_with_the_yaskawa_hand_reports_joint_angles() {
    // Thesis Examples 8 and 9: the bulb, mu = 0.3, five Yaskawa fingers.
    let v = check_plan(
        "builtin:bulb",
        &["--friction", "0.3", "--hand", "yaskawa", "--no-trace"],
        "form_closure",
        0,
    );
    assert_eq!(v["fingers"], 5);
    let angles = v["joint_angles"].as_array().unwrap();
    assert_eq!(angles.len(), 5);
    let pi = std::f64::consts::PI;
    for q in angles {
        let q: Vec<f64> = q
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(q.len(), 3);
        // The thesis's joint limits.
        assert!(q[0].abs() <= pi / 4.0 + 1e-9, "{q:?}");
        assert!(q[1].abs() <= pi / 2.0 + 1e-9, "{q:?}");
        assert!((-5.0 * pi / 6.0 - 1e-9..=1e-9).contains(&q[2]), "{q:?}");
    }
    let (code, out, _) = fcgrasp(&[
        "plan",
        "builtin:bulb",
        "--friction",
        "0.3",
        "--hand",
        "yaskawa",
        "--no-trace",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("joints (rad)"), "{out}");
    assert!(out.contains("collision-free, clearance 1"), "{out}");
    // The hand's placement: the palm, and per finger its base, joints and fingertip point,
    // the fingertip point the contact plus the 5 mm fingertip radius along the normal.
    let hand = &v["hand"];
    assert_eq!(hand["collisions"], true);
    assert_eq!(hand["clearance"], 1.0);
    assert_eq!(
        hand["palm"]["translation"],
        serde_json::json!([0.0, 0.0, -80.0])
    );
    assert_eq!(
        hand["palm"]["quaternion"],
        serde_json::json!([1.0, 0.0, 0.0, 0.0])
    );
    let lines = hand["link_points"].as_array().unwrap();
    assert_eq!(lines.len(), 5);
    for (line, c) in lines.iter().zip(v["contacts"].as_array().unwrap()) {
        let line = line.as_array().unwrap();
        assert_eq!(line.len(), 5, "base, three joints, fingertip");
        let tip: Vec<f64> = line[4]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for k in 0..3 {
            let want = c["position"][k].as_f64().unwrap() + 5.0 * c["normal"][k].as_f64().unwrap();
            assert!((tip[k] - want).abs() < 1e-6, "{tip:?}");
        }
    }
}

#[test]
fn hand_collision_and_palm_flags() {
    let base = [
        "builtin:bulb",
        "--friction",
        "0.3",
        "--hand",
        "yaskawa",
        "--no-trace",
    ];
    let with = |extra: &[&str]| {
        let mut a: Vec<&str> = vec!["plan"];
        a.extend(base);
        a.extend(extra);
        a.push("--json");
        json(&a)
    };
    // The thesis's filter: the fingertip point on the contact, nothing else checked.
    let v = with(&["--no-collisions"]);
    assert_eq!(v["hand"]["collisions"], false);
    assert!(v["hand"]["clearance"].is_null());
    assert_eq!(v["status"], "form_closure");
    // A given palm pose is the plan's palm.
    let v = with(&["--palm-pose", "0,0,-80,1,0,0,0", "--clearance", "0.5"]);
    assert_eq!(
        v["hand"]["palm"]["translation"],
        serde_json::json!([0.0, 0.0, -80.0])
    );
    assert_eq!(v["hand"]["clearance"], 0.5);
    assert_eq!(v["palm_poses"]["tried"], 1);
    // Two poses: the hand's own and one sampled; the better one is kept.
    let v = with(&["--palm-poses", "2"]);
    assert_eq!(v["palm_poses"]["tried"], 2);
    assert!(v["palm_poses"]["chosen"].as_u64().unwrap() < 2);
    // Bad values are usage errors.
    for (extra, needle) in [
        (&["--clearance", "-1"][..], "--clearance"),
        (&["--palm-pose", "0,0,-80,0,0,0,0"][..], "quaternion"),
        (&["--palm-pose", "0,0,-80"][..], "seven numbers"),
        (&["--palm-poses", "0"][..], "--palm-poses"),
        (
            &["--no-collisions", "--clearance", "1"][..],
            "cannot be used with",
        ),
        (
            &["--palm-offset", "80", "--palm-poses", "2"][..],
            "cannot be used with",
        ),
    ] {
        let mut a: Vec<&str> = vec!["plan"];
        a.extend(base);
        a.extend(extra);
        let (code, _, err) = fcgrasp(&a);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
    }
    let (code, _, err) = fcgrasp(&[
        "plan",
        "builtin:bulb",
        "--friction",
        "0.3",
        "--palm-poses",
        "2",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("need --hand"), "{err}");
    // exhaustive tests one palm pose.
    let (code, _, err) = fcgrasp(&[
        "exhaustive",
        "builtin:bulb",
        "--friction",
        "0.3",
        "--hand",
        "yaskawa",
        "--palm-poses",
        "2",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("exhaustive tests one palm pose"), "{err}");
}

#[test]
fn exhaustive_agrees_with_the_tree() {
    let f = Files::new();
    let cases: &[(&str, &[&str], &str)] = &[
        ("none.txt", &[], "no_solution"),
        ("some.txt", &[], "form_closure"),
        ("cube.txt", &[], "no_solution"),
        ("cube.txt", &["--friction", "0.5"], "form_closure"),
        ("cap.txt", &["--friction", "0.3"], "no_solution"),
    ];
    for (name, args, status) in cases {
        let path = f.path(name);
        let mut a = vec!["exhaustive", path.as_str(), "--json"];
        a.extend_from_slice(args);
        let e = json(&a);
        assert_eq!(e["status"], *status, "exhaustive {name} {args:?}: {e}");
        let p = check_plan(&path, args, status, 0);
        if *status == "form_closure" {
            // Both grasps check out.
            for g in [grasp_of(&e), grasp_of(&p)] {
                let g = g.iter().map(usize::to_string).collect::<Vec<_>>().join(",");
                let mut c = vec!["check", path.as_str(), "--grasp", &g, "--json"];
                c.extend_from_slice(args);
                assert_eq!(json(&c)["form_closure"], true, "{name} {g}");
            }
            assert_eq!(e["certificate"]["kind"], "form_closure");
        } else {
            assert!(e["grasp"].is_null());
            assert_eq!(e["grasps_tested"], e["search_space"]);
        }
    }
    // C(14, 7) = 3432 grasps; --count-all counts every form-closure one.
    let v = json(&["exhaustive", &f.path("some.txt"), "--count-all", "--json"]);
    assert_eq!(v["search_space"], 3432);
    assert_eq!(v["grasps_tested"], 3432);
    assert!(v["form_closure_count"].as_u64().unwrap() >= 1);
    let v = json(&["exhaustive", &f.path("none.txt"), "--count-all", "--json"]);
    assert_eq!(v["form_closure_count"], 0);
    // Too many grasps to enumerate is refused, not attempted.
    check_error(&["exhaustive", "builtin:sphere"], 2, "--max-grasps");
    check_error(
        &["exhaustive", &f.path("some.txt"), "--max-grasps", "100"],
        2,
        "3432",
    );
    let (code, out, _) = fcgrasp(&["exhaustive", &f.path("some.txt")]);
    assert_eq!(code, 0);
    assert!(
        out.contains("form_closure") && out.contains("grasps tested"),
        "{out}"
    );
}

#[test]
fn inspect_hand_describes_the_yaskawa_hand() {
    let v = json(&["inspect-hand", "yaskawa", "--samples", "2000", "--json"]);
    let fingers = v["fingers"].as_array().unwrap();
    assert_eq!(fingers.len(), 5);
    for f in fingers {
        assert_eq!(f["dof"], 3);
        assert_eq!(f["limits"].as_array().unwrap().len(), 3);
        assert_eq!(f["workspace"]["count"], 2000);
    }
    let (code, out, _) = fcgrasp(&["inspect-hand", "yaskawa", "--samples", "500"]);
    assert_eq!(code, 0);
    assert!(out.contains("finger 4"), "{out}");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/hands/yaskawa.toml");
    if file.exists() {
        let w = json(&[
            "inspect-hand",
            file.to_str().unwrap(),
            "--samples",
            "2000",
            "--json",
        ]);
        assert_eq!(w["fingers"].as_array().unwrap().len(), 5);
    }
    check_error(&["inspect-hand", "nohand"], 2, "nohand");
    check_error(&["inspect-hand", "/nonexistent/hand.toml"], 2, "hand.toml");
}

#[test]
fn bad_input_is_a_clear_error_with_exit_code_2() {
    let f = Files::new();
    let empty = f.write("empty.ply", "");
    let garbage = f.write("garbage.stl", "\u{1}\u{2}not a mesh at all\u{7f}");
    let huge = f.write(
        "huge.ply",
        "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n",
    );
    let nan = f.write("nan.txt", "0 0 0 0 0 1\nnan 0 0 0 0 1\n");
    let zero_normal = f.write("zero.txt", "0 0 0 0 0 1\n1 0 0 0 0 0\n");
    let sphere = "builtin:sphere";
    let cases: &[(&[&str], &str)] = &[
        // Grasps.
        (
            &["check", sphere, "--grasp", "0,1,800", "--friction", "0.5"],
            "out of range",
        ),
        (
            &["check", sphere, "--grasp", "0,1,1", "--friction", "0.5"],
            "repeated",
        ),
        (&["check", sphere, "--grasp", "0,1,x"], "invalid value"),
        (&["check", sphere], "--grasp"),
        // Friction and cones.
        (&["plan", sphere, "--friction", "0"], "friction"),
        (&["plan", sphere, "--friction", "-0.5"], "friction"),
        (&["plan", sphere, "--friction", "NaN"], "friction"),
        (&["plan", sphere, "--friction", "inf"], "friction"),
        (
            &["plan", sphere, "--friction", "0.5", "--cone-sides", "2"],
            "sides",
        ),
        (&["plan", sphere, "--cone-sides", "4"], "--friction"),
        (&["plan", sphere, "--torque-scale", "0"], "torque-scale"),
        // Seeds and budgets that do not parse.
        (&["plan", sphere, "--seed", "abc"], "--seed"),
        (&["plan", sphere, "--seed", "-1"], "--seed"),
        (&["plan", sphere, "--max-nodes", "many"], "--max-nodes"),
        (
            &["plan", sphere, "--max-iterations", "1.5"],
            "--max-iterations",
        ),
        (&["plan", sphere, "--time-limit", "-3"], "--time-limit"),
        (&["plan", sphere, "--time-limit", "soon"], "--time-limit"),
        // Beyond the largest limit: said so, not "expected >= 0".
        (
            &["plan", sphere, "--time-limit", "1e18"],
            "largest time limit",
        ),
        (&["plan", sphere, "--threads", "0"], "--threads"),
        (&["plan", sphere, "--starts", "0"], "--starts"),
        // Fingers.
        (&["plan", sphere, "--fingers", "0"], "at least one finger"),
        (
            &[
                "plan",
                &f.path("cube.txt"),
                "--fingers",
                "13",
                "--friction",
                "0.5",
            ],
            "12 points",
        ),
        (
            &["plan", &f.path("cube.txt"), "--fingers", "13"],
            "12 points",
        ),
        (
            &["exhaustive", &f.path("cube.txt"), "--fingers", "13"],
            "12 points",
        ),
        (
            &[
                "plan",
                "builtin:bulb",
                "--friction",
                "0.3",
                "--hand",
                "yaskawa",
                "--fingers",
                "6",
            ],
            "5 fingers",
        ),
        (&["plan", sphere, "--hand", "robot.xml"], "robot.xml"),
        (&["plan", sphere, "--palm-offset", "5"], "--hand"),
        (
            &["plan", sphere, "--hand", "yaskawa", "--units", "furlong"],
            "furlong",
        ),
        // Choices.
        (&["plan", sphere, "--method", "random"], "--method"),
        (&["plan", sphere, "--heuristic", "best"], "--heuristic"),
        (&["plan", sphere, "--neighborhood", "all"], "--neighborhood"),
        (&["plan", sphere, "--lp", "cplex"], "cplex"),
        // Objects.
        (&["plan", "builtin:teapot"], "teapot"),
        (&["inspect", "/nonexistent/object.ply"], "object.ply"),
        (&["inspect", &empty], "empty"),
        (&["inspect", &garbage], "garbage.stl"),
        (&["inspect", &huge], "huge.ply"),
        (&["inspect", &nan], "non-finite"),
        (&["inspect", &zero_normal], "normal"),
        (&["inspect", sphere, "--com", "1,2"], "--com"),
        (&["inspect", sphere, "--neighbors", "knn:0"], "--neighbors"),
        (
            &["inspect", &f.path("cube.txt"), "--neighbors", "faces"],
            "faces",
        ),
        (
            &["inspect", &f.path("cube.txt"), "--resample", "100"],
            "resampl",
        ),
        // Usage.
        (&["plan"], "OBJECT"),
        (&["frobnicate"], "frobnicate"),
    ];
    for (args, needle) in cases {
        check_error(args, 2, needle);
    }
    if !cfg!(feature = "highs") {
        check_error(&["plan", sphere, "--lp", "highs"], 2, "not compiled in");
    }
}

#[test]
fn same_seed_same_json_across_runs_and_threads() {
    let f = Files::new();
    let some = f.path("some.txt");
    let cases: &[&[&str]] = &[
        // Several tree nodes, frictionless and frictional.
        &["plan", &some, "--seed", "2"],
        &[
            "plan",
            "builtin:airfoil",
            "--friction",
            "0.2",
            "--cone-sides",
            "4",
            "--neighborhood",
            "graph",
        ],
        &["plan", "builtin:bulb", "--neighborhood", "graph"],
        // Multi-start local search, candidates evaluated in parallel.
        &[
            "plan",
            "builtin:revolved",
            "--method",
            "local",
            "--starts",
            "4",
            "--seed",
            "5",
        ],
        &[
            "plan",
            "builtin:sphere",
            "--friction",
            "0.3",
            "--method",
            "local",
            "--heuristic",
            "po-pq",
            "--starts",
            "3",
        ],
        &["exhaustive", &some, "--count-all"],
    ];
    for case in cases {
        let mut reference: Option<String> = None;
        for threads in ["1", "2", "4", "4"] {
            let mut a = case.to_vec();
            a.extend_from_slice(&["--json", "--threads", threads]);
            let (code, out, err) = fcgrasp(&a);
            assert_eq!(code, 0, "{a:?}: {err}");
            let out = without_elapsed(&out);
            match &reference {
                None => reference = Some(out),
                Some(r) => assert_eq!(&out, r, "{a:?} differs"),
            }
        }
    }
}

#[test]
fn batch_results_do_not_depend_on_jobs() {
    let f = Files::new();
    let manifest = f.write(
        "det.jsonl",
        "{\"object\": \"builtin:airfoil\", \"friction\": 0.2, \"cone_sides\": 4, \"seed\": 1}\n\
         {\"object\": \"builtin:bulb\", \"neighborhood\": \"graph\"}\n\
         {\"object\": \"builtin:revolved\", \"method\": \"local\", \"starts\": 3, \"seed\": 4}\n\
         {\"object\": \"builtin:patch\"}\n",
    );
    let mut reference: Option<Vec<String>> = None;
    for jobs in ["1", "3", "2"] {
        let out = f.path(&format!("det-{jobs}.jsonl"));
        let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out, "--jobs", jobs]);
        assert_eq!(code, 0, "{err}");
        // Lines are appended as entries finish; compare them by entry.
        let mut lines: Vec<String> = std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .map(without_elapsed)
            .collect();
        lines.sort();
        assert_eq!(lines.len(), 4);
        match &reference {
            None => reference = Some(lines),
            Some(r) => assert_eq!(&lines, r, "--jobs {jobs} differs"),
        }
    }
}

/// The result lines of a batch output file.
fn result_lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Resuming keys results on the entry's content: an edited line is planned again (its stale
/// result was kept), a reformatted one is not.
#[test]
fn batch_resume_notices_edited_entries() {
    let f = Files::new();
    let first = "{\"object\": \"builtin:sphere\", \"friction\": 0.5, \"no_trace\": true}\n\
                 {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"seed\": 1, \"no_trace\": true}\n";
    let manifest = f.write("m.jsonl", first);
    let out = f.path("r.jsonl");
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let before = result_lines(Path::new(&out));
    assert_eq!(before.len(), 2);
    assert!(before
        .iter()
        .all(|l| l["input_hash"].as_str().is_some_and(|h| h.len() == 16)));
    // Line 1 reformatted (fields reordered, spacing), line 2 edited (another seed).
    let second = "{\"no_trace\":true,\"friction\":0.5,\"object\":\"builtin:sphere\"}\n\
                  {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"seed\": 7, \"no_trace\": true}\n";
    std::fs::write(&manifest, second).unwrap();
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("1 entries changed"), "{err}");
    assert!(
        err.contains("1 planned") && err.contains("1 already done"),
        "{err}"
    );
    let after = result_lines(Path::new(&out));
    assert_eq!(after.len(), 3);
    assert_eq!(after[2]["entry"], 2);
    assert_eq!(after[2]["plan"]["seed"], 7);
    assert_ne!(after[2]["input_hash"], before[1]["input_hash"]);
    // Now every entry is done.
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("0 planned") && !err.contains("changed"),
        "{err}"
    );
}

/// `fcgrasp batch MANIFEST --out OUT --quiet` running in the background, stderr piped.
fn spawn_batch(manifest: &str, out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_fcgrasp"))
        .args(["batch", manifest, "--out", out.to_str().unwrap(), "--quiet"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends SIGINT to `child`.
fn sigint(child: &std::process::Child) {
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// SIGINT ends a search that has no time limit (`"time_limit": 0`; three SIGINTs were
/// ignored and only SIGKILL stopped it), exit 130, and the cut entry is not written.
#[test]
fn batch_sigint_cancels_an_unlimited_search() {
    let f = Files::new();
    // The tree alone on the airfoil at seed 2 searches millions of nodes without an answer.
    let manifest = f.write(
        "slow.jsonl",
        "{\"object\": \"builtin:airfoil\", \"seed\": 2, \"method\": \"tree\", \"time_limit\": 0, \"no_trace\": true}\n",
    );
    let out = PathBuf::from(f.path("slow-results.jsonl"));
    let mut child = spawn_batch(&manifest, &out);
    // The results file is opened after the SIGINT handler is installed: once it exists,
    // the signal reaches the handler (and the search has started or is about to).
    while !out.exists() {
        assert_running(&mut child, "before creating its results file");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    sigint(&child);
    // The exit code proves the signal ended it: the search alone would run to its end and
    // exit 0 (no clock bound, which a loaded machine could stretch).
    let code = child.wait().unwrap().code();
    assert_eq!(code, Some(130));
    assert!(result_lines(&out).is_empty(), "the cut entry was written");
}

/// `batch` never writes into a file that is not its own: `--out` naming the manifest, a
/// non-result file, a device, or a results file another batch holds are refused with exit 2
/// and left byte for byte as they were.
#[test]
fn batch_refuses_foreign_outputs() {
    let f = Files::new();
    // No final newline: the old repair cut the manifest's last line before refusing.
    let text =
        "{\"object\": \"builtin:sphere\", \"friction\": 0.5}\n{\"object\": \"builtin:patch\"}";
    let manifest = f.write("m.jsonl", text);
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &manifest]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is the manifest"), "{err}");
    assert_eq!(std::fs::read_to_string(&manifest).unwrap(), text);
    // The same file under another name.
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &f.path("./m.jsonl")]);
    assert_eq!(code, 2, "{err}");
    let notes = f.write("notes.txt", "my notes\nmore notes");
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &notes]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a result line"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&notes).unwrap(),
        "my notes\nmore notes"
    );
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", "/dev/full"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a regular file"), "{err}");
    // A second batch on a results file that one holds.
    let out = f.path("held.jsonl");
    let held = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&out)
        .unwrap();
    fs4::FileExt::try_lock(&held).unwrap();
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("another fcgrasp batch"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "");
    fs4::FileExt::unlock(&held).unwrap();
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(result_lines(Path::new(&out)).len(), 2);
}

/// Endless inputs are refused after a bounded read (they grew past 4 GB).
#[test]
fn endless_inputs_are_bounded() {
    let (code, out, err) = fcgrasp(&["check", "builtin:sphere", "--grasps", "/dev/zero"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty() && err.contains("larger than"), "{err}");
}

/// Output options of `plan` are refused in a manifest, all alike (`json` was refused while
/// `plot` and `html` were silently ignored).
#[test]
fn batch_refuses_output_options() {
    let f = Files::new();
    let manifest = f.write(
        "manifest.jsonl",
        "{\"object\": \"builtin:sphere\", \"friction\": 0.5, \"json\": true}\n\
         {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"quiet\": true}\n\
         {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"plot\": \"dir\"}\n\
         {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"html\": \"v.html\"}\n\
         {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"method\": \"portfolio\", \"trace\": \"full\"}\n",
    );
    let out = PathBuf::from(f.path("results.jsonl"));
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let lines = result_lines(&out);
    assert_eq!(lines.len(), 5);
    for (e, key) in [(1u64, "json"), (2, "quiet"), (3, "plot"), (4, "html")] {
        let line = lines.iter().find(|l| l["entry"] == e).unwrap();
        let msg = line["error"].as_str().unwrap_or_default();
        assert!(
            msg.contains(key) && msg.contains("not a plan setting"),
            "{line}"
        );
    }
    let last = lines.iter().find(|l| l["entry"] == 5).unwrap();
    assert_eq!(last["plan"]["method"], "portfolio", "{last}");
    assert_eq!(last["plan"]["status"], "form_closure", "{last}");
    assert!(!std::path::Path::new(&f.path("dir")).exists());
}

#[test]
fn batch_runs_resumes_and_shards() {
    let f = Files::new();
    let manifest = f.write(
        "manifest.jsonl",
        &format!(
            "# three plans and two broken entries\n\
             {{\"object\": \"builtin:sphere\", \"friction\": 0.5, \"seed\": 3, \"no_trace\": true}}\n\
             {{\"object\": \"builtin:patch\", \"time_limit\": 10}}\n\
             \n\
             {{\"object\": \"builtin:sphere\", \"friction\": -1}}\n\
             not json\n\
             {{\"object\": {:?}, \"method\": \"local\", \"neighborhood\": \"graph\", \"local_optimal\": false, \"objective\": \"first\"}}\n\
             {{\"object\": \"builtin:sphere\", \"friction\": 0.5, \"min_epsilon\": 10, \"no_trace\": true}}\n",
            f.path("some.txt")
        ),
    );
    let out = PathBuf::from(f.path("results.jsonl"));
    let out_s = out.to_str().unwrap();
    let (code, stdout, err) = fcgrasp(&["batch", &manifest, "--out", out_s]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.is_empty());
    let lines = result_lines(&out);
    assert_eq!(lines.len(), 6);
    let by_entry = |e: u64| lines.iter().find(|l| l["entry"] == e).unwrap().clone();
    assert_eq!(by_entry(2)["plan"]["status"], "form_closure");
    assert_eq!(by_entry(2)["object"], "builtin:sphere");
    assert_eq!(by_entry(3)["plan"]["status"], "no_solution");
    assert!(by_entry(5)["error"].as_str().unwrap().contains("friction"));
    assert!(by_entry(6)["error"].as_str().unwrap().contains("JSON"));
    assert_eq!(by_entry(7)["plan"]["method"], "local");
    // A manifest entry takes the objective like any flag.
    assert_eq!(by_entry(7)["plan"]["objective"], "first");
    assert!(by_entry(7)["plan"].get("improvement").is_none());
    assert_eq!(by_entry(2)["plan"]["objective"], "epsilon-l1");
    // And the quality floor.
    assert_eq!(by_entry(8)["plan"]["status"], "no_solution");
    assert_eq!(by_entry(8)["plan"]["min_epsilon"], 10.0);
    assert_eq!(
        by_entry(2)["plan"]["improvement"]["status"],
        "local_optimum"
    );
    // The plan in a result line is what `plan --json` prints.
    let direct = json(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--seed",
        "3",
        "--no-trace",
        "--json",
    ]);
    let mut a = by_entry(2)["plan"].clone();
    let mut b = direct;
    null_timings(&mut a);
    null_timings(&mut b);
    assert_eq!(a, b);

    // A rerun skips what is done.
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", out_s]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(result_lines(&out).len(), 6);

    // An interrupted write (a partial last line) is cut off and the entry redone.
    let text = std::fs::read_to_string(&out).unwrap();
    let mut kept: Vec<&str> = text.lines().collect();
    let dropped = kept.pop().unwrap();
    let partial = format!("{}\n{}", kept.join("\n"), &dropped[..dropped.len() / 2]);
    std::fs::write(&out, partial).unwrap();
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", out_s, "--jobs", "2"]);
    assert_eq!(code, 0, "{err}");
    let lines = result_lines(&out);
    assert_eq!(lines.len(), 6);
    let mut entries: Vec<u64> = lines.iter().map(|l| l["entry"].as_u64().unwrap()).collect();
    entries.sort_unstable();
    assert_eq!(entries, [2, 3, 5, 6, 7, 8]);

    // Shards split the entries by position and cover them all.
    let mut all = Vec::new();
    for k in 0..3 {
        let shard_out = f.path(&format!("shard{k}.jsonl"));
        let (code, _, err) = fcgrasp(&[
            "batch",
            &manifest,
            "--out",
            &shard_out,
            "--shard",
            &format!("{k}/3"),
        ]);
        assert_eq!(code, 0, "{err}");
        all.extend(
            result_lines(Path::new(&shard_out))
                .iter()
                .map(|l| l["entry"].as_u64().unwrap()),
        );
    }
    all.sort_unstable();
    assert_eq!(all, [2, 3, 5, 6, 7, 8]);

    check_error(
        &["batch", &manifest, "--out", out_s, "--shard", "3/3"],
        2,
        "--shard",
    );
    check_error(
        &["batch", &f.path("nothing.jsonl"), "--out", out_s],
        2,
        "nothing.jsonl",
    );
    let foreign = f.write("foreign.jsonl", "{\"something\": 1}\n");
    check_error(&["batch", &manifest, "--out", &foreign], 2, "foreign.jsonl");
}

#[test]
fn batch_sigint_stops_after_the_current_entry_and_resumes() {
    let f = Files::new();
    // Entries slow enough (resampling builds a kNN graph) that the signal lands mid-run.
    let entries = 10;
    let line = "{\"object\": \"builtin:airfoil\", \"resample\": 12000, \"friction\": 0.5, \"no_trace\": true}\n";
    let manifest = f.write("slow.jsonl", &line.repeat(entries));
    let out = PathBuf::from(f.path("slow-results.jsonl"));
    let mut child = spawn_batch(&manifest, &out);
    // Wait for the first result line, then interrupt.
    while std::fs::read_to_string(&out).map_or(0, |t| t.lines().count()) == 0 {
        assert_running(&mut child, "before its first result line");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    sigint(&child);
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let partial = result_lines(&out);
    assert!(
        !partial.is_empty() && partial.len() < entries,
        "{} of {entries} lines",
        partial.len()
    );
    // A rerun resumes: every entry exactly once, every line whole.
    let (code, _, err) = fcgrasp(&[
        "batch",
        &manifest,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let all = result_lines(&out);
    assert_eq!(all.len(), entries);
    let mut seen: Vec<u64> = all.iter().map(|l| l["entry"].as_u64().unwrap()).collect();
    seen.sort_unstable();
    seen.dedup();
    assert_eq!(seen.len(), entries);
}

/// 20 000 copies of one point (real scans repeat points): the knn:4 graph stays O(N K)
/// (it grew quadratically: 10 s and 3.7 GB, then an abort), and the plan is a proof.
#[test]
fn coincident_points_are_cheap() {
    let f = Files::new();
    let dup = f.write("dup.txt", &"0.5 0.5 0.5 0 0 1\n".repeat(20_000));
    let v = json(&["inspect", &dup, "--json"]);
    assert_eq!(v["points"], 20_000);
    assert!(v["edges"].as_u64().unwrap() <= 4 * 20_000, "{v}");
    let v = check_plan(&dup, &["--friction", "0.5", "--no-trace"], "no_solution", 0);
    assert_eq!(v["nodes_expanded"], 0, "the root's union test proves it");
}

/// Picture paths that cannot be written are bad input found before planning (exit 2, no
/// stdout); `--plot` says what it wrote; a closed stdout pipe ends the run quietly.
#[test]
fn plan_output_paths_and_pipes() {
    let f = Files::new();
    let file = f.write("existing.txt", "keep me\n");
    let (code, out, err) = fcgrasp(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--plot",
        &file,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        out.is_empty() && err.contains("not a directory"),
        "{out} {err}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me\n");
    let nowhere = f.path("no/such/dir/view.html");
    let (code, out, err) = fcgrasp(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--html",
        &nowhere,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        out.is_empty() && err.contains("does not exist"),
        "{out} {err}"
    );
    let (code, out, err) = fcgrasp(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--html",
        &f.path(""),
    ]);
    assert_eq!(code, 2, "{out} {err}");
    let dir = f.path("plots");
    let (code, out, err) = fcgrasp(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.5",
        "--plot",
        &dir,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("form_closure"));
    assert!(
        err.contains(
            "wrote convergence.svg, quality.svg, view_front.svg, view_top.svg, view_iso.svg into"
        ),
        "{err}"
    );
    // `| head`: the reader is gone before the answer is printed.
    let mut child = Command::new(env!("CARGO_BIN_EXE_fcgrasp"))
        .args(["plan", "builtin:revolved", "--json", "--trace", "full"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}

#[test]
fn plan_writes_plots_and_the_viewer() {
    let f = Files::new();
    let dir = f.path("pictures");
    let html = f.path("view.html");
    let (code, _, err) = fcgrasp(&[
        "plan",
        "builtin:sphere",
        "--friction",
        "0.3",
        "--cone-sides",
        "6",
        "--fingers",
        "5",
        "--neighborhood",
        "graph",
        "--plot",
        &dir,
        "--html",
        &html,
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    for name in [
        "convergence.svg",
        "quality.svg",
        "view_front.svg",
        "view_top.svg",
        "view_iso.svg",
    ] {
        let text = std::fs::read_to_string(Path::new(&dir).join(name)).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{name}"
        );
    }
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<canvas"));
    // Self-contained: no address but the SVG namespace name.
    let outside = page.replace("http://www.w3.org/2000/svg", "");
    assert!(
        !outside.contains("http://") && !outside.contains("https://"),
        "the viewer refers to the network"
    );
}

#[test]
fn example_manifest_shards_cover_every_entry() {
    let f = Files::new();
    let manifest = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/batch/example.jsonl"
    );
    let mut all = Vec::new();
    for k in 0..2 {
        let out = PathBuf::from(f.path(&format!("shard-{k}.jsonl")));
        let shard = format!("{k}/2");
        let (code, _, err) = fcgrasp(&[
            "batch",
            manifest,
            "--out",
            out.to_str().unwrap(),
            "--shard",
            &shard,
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        all.extend(result_lines(&out));
    }
    let mut entries: Vec<u64> = all.iter().map(|l| l["entry"].as_u64().unwrap()).collect();
    entries.sort_unstable();
    assert_eq!(
        entries,
        (1..=6).collect::<Vec<u64>>(),
        "every entry exactly once"
    );
    for l in &all {
        let status = l["plan"]["status"]
            .as_str()
            .unwrap_or_else(|| panic!("entry failed: {l}"));
        assert!(["form_closure", "no_solution"].contains(&status), "{l}");
    }
}

/// A point cloud's inverted or inconsistent normals are refused (exit 2, the way out named),
/// and `--normals` says what to do instead: `flip` and `reorient` plan on outward normals,
/// `trust` takes them as given.
#[test]
fn suspect_cloud_normals_are_refused_unless_told() {
    let f = Files::new();
    let (mut inverted, mut half) = (String::new(), String::new());
    for (i, [x, y, z]) in fibonacci_sphere(300).into_iter().enumerate() {
        inverted.push_str(&format!("{x} {y} {z} {} {} {}\n", -x, -y, -z));
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        half.push_str(&format!("{x} {y} {z} {} {} {}\n", s * x, s * y, s * z));
    }
    let inverted = f.write("inverted.txt", &inverted);
    let half = f.write("half.txt", &half);
    check_error(
        &["plan", &inverted, "--friction", "0.5"],
        2,
        "normals look inward",
    );
    check_error(
        &["plan", &half, "--friction", "0.5"],
        2,
        "normals look inconsistent",
    );
    check_error(
        &["plan", &half, "--friction", "0.5"],
        2,
        "--normals reorient",
    );
    for (file, policy) in [
        (&inverted, "flip"),
        (&inverted, "reorient"),
        (&half, "reorient"),
    ] {
        check_plan(
            file,
            &["--friction", "0.5", "--no-trace", "--normals", policy],
            "form_closure",
            0,
        );
    }
    json(&["inspect", &half, "--json", "--normals", "trust"]);
}

/// Every contact of plan `v` has a normal pointing out of the ellipsoid with half-axes
/// (40, 30, 20) about the origin.
fn assert_outward_on_ellipsoid(v: &Value) {
    for c in v["contacts"].as_array().unwrap() {
        let p: Vec<f64> = (0..3).map(|k| c["position"][k].as_f64().unwrap()).collect();
        let nrm: Vec<f64> = (0..3).map(|k| c["normal"][k].as_f64().unwrap()).collect();
        let grad = [p[0] / 1600.0, p[1] / 900.0, p[2] / 400.0];
        assert!(
            grad.iter().zip(&nrm).map(|(a, b)| a * b).sum::<f64>() > 0.0,
            "{c}"
        );
    }
}

/// A three-column cloud (points without normals) plans in one command with `--normals
/// estimate`; without it the message says so.
#[test]
fn a_cloud_without_normals_plans_with_estimated_normals() {
    let f = Files::new();
    let mut text = String::from("# x y z\n");
    for [x, y, z] in fibonacci_sphere(500) {
        text.push_str(&format!("{} {} {}\n", 40.0 * x, 30.0 * y, 20.0 * z));
    }
    let cloud = f.write("cloud.txt", &text);
    check_error(
        &["plan", &cloud, "--friction", "0.5"],
        2,
        "--normals estimate",
    );
    let v = check_plan(
        &cloud,
        &["--friction", "0.5", "--no-trace", "--normals", "estimate"],
        "form_closure",
        0,
    );
    // Every contact's estimated normal points out of the ellipsoid.
    assert_outward_on_ellipsoid(&v);
    check_plan(
        &cloud,
        &["--friction", "0.5", "--no-trace", "--normals", "estimate:8"],
        "form_closure",
        0,
    );
    check_error(
        &["plan", &cloud, "--normals", "estimate:2"],
        2,
        "estimate:K",
    );
    let mixed = f.write("mixed.txt", "0 0 0\n1 0 0 1 0 0\n");
    check_error(&["inspect", &mixed], 2, "three numbers");
}

/// `--view FILE@X,Y,Z` merges another view: two opposite views of an ellipsoid, each seen
/// from its own side, plan with estimated normals that all point out; a view without its
/// viewpoint, or without OBJECT's, is refused.
#[test]
fn views_merge_into_one_cloud() {
    let f = Files::new();
    let (mut top, mut bottom) = (String::new(), String::new());
    for [x, y, z] in fibonacci_sphere(1200) {
        let row = format!("{} {} {}\n", 40.0 * x, 30.0 * y, 20.0 * z);
        if z >= -0.1 {
            top.push_str(&row);
        }
        if z <= 0.1 {
            bottom.push_str(&row);
        }
    }
    let top = f.write("top.xyz", &top);
    let bottom = f.write("bottom.xyz", &bottom);
    let below = format!("{bottom}@0,0,-500");
    let merged = [
        "--normals",
        "estimate",
        "--com",
        "0,0,0",
        "--viewpoint",
        "0,0,500",
        "--view",
        below.as_str(),
    ];
    let mut args = vec!["--friction", "0.5", "--no-trace"];
    args.extend(merged);
    let v = check_plan(&top, &args, "form_closure", 0);
    assert_outward_on_ellipsoid(&v);
    let mut inspect = vec!["inspect", top.as_str()];
    inspect.extend(merged);
    let (code, out, err) = fcgrasp(&inspect);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("views           2 merged ("), "{out}");
    inspect.push("--json");
    let v = json(&inspect);
    assert_eq!(v["views"].as_array().unwrap().len(), 2);
    check_error(
        &[
            "inspect",
            &top,
            "--normals",
            "estimate",
            "--viewpoint",
            "0,0,500",
            "--view",
            &bottom,
        ],
        2,
        "FILE@X,Y,Z",
    );
    check_error(
        &["inspect", &top, "--normals", "estimate", "--view", &below],
        2,
        "--view needs --viewpoint",
    );
    check_error(
        &[
            "inspect",
            "builtin:sphere",
            "--viewpoint",
            "0,0,500",
            "--view",
            &below,
        ],
        2,
        "OBJECT must be a file",
    );
}

/// `--viewpoint` turns every normal toward the sensor: a single view (the upper half of a
/// sphere, seen from above) with estimated normals faces up; a bad viewpoint is refused.
#[test]
fn a_viewpoint_orients_a_single_view() {
    let f = Files::new();
    let mut text = String::new();
    for [x, y, z] in fibonacci_sphere(800) {
        if z >= 0.2 {
            text.push_str(&format!("{} {} {}\n", 50.0 * x, 50.0 * y, 50.0 * z));
        }
    }
    let view = f.write("view.txt", &text);
    let v = json(&[
        "inspect",
        &view,
        "--json",
        "--points",
        "--normals",
        "estimate",
        "--viewpoint",
        "0,0,500",
    ]);
    let normals = v["normals"].as_array().unwrap();
    assert!(normals.len() > 100);
    for (p, m) in v["positions"].as_array().unwrap().iter().zip(normals) {
        let toward: f64 = (0..3)
            .map(|k| {
                let s = [0.0, 0.0, 500.0][k] - p[k].as_f64().unwrap();
                s * m[k].as_f64().unwrap()
            })
            .sum();
        assert!(toward >= 0.0, "{p} {m}");
    }
    let c = &v["normal_confidence"];
    assert!(
        c["min"].as_f64().unwrap() > 0.9,
        "a smooth cap is locally planar: {c}"
    );
    assert!(c["median"].as_f64().unwrap() <= 1.0);
    let (code, out, err) = fcgrasp(&["inspect", &view, "--normals", "estimate"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("normals         estimated, planarity min"),
        "{out}"
    );
    check_error(&["inspect", &view, "--viewpoint", "0,0"], 2, "X,Y,Z");
    check_error(&["inspect", &view, "--viewpoint", "0,nan,1"], 2, "finite");
    check_error(
        &[
            "inspect",
            &view,
            "--normals",
            "estimate",
            "--viewpoint",
            "file",
        ],
        2,
        "states no viewpoint",
    );
    // One view seen from afar cannot close without friction (docs/pointclouds.md): every
    // inward force pushes away from the camera. The plan proves it; with friction and
    // contacts near the rim it may close.
    let v = check_plan(
        &view,
        &[
            "--normals",
            "estimate",
            "--viewpoint",
            "0,0,100000",
            "--no-trace",
        ],
        "no_solution",
        0,
    );
    assert!(v["reason"].as_str().is_some(), "{v}");
    // The same view as an ascii PCD whose VIEWPOINT is the sensor: `--viewpoint file`.
    let rows: Vec<&str> = text.lines().collect();
    let pcd = format!(
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n\
         WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 500 1 0 0 0\nPOINTS {n}\nDATA ascii\n{}\n",
        rows.join("\n"),
        n = rows.len()
    );
    let pcd = f.write("view.pcd", &pcd);
    let v = json(&[
        "inspect",
        &pcd,
        "--json",
        "--points",
        "--normals",
        "estimate",
        "--viewpoint",
        "file",
    ]);
    assert_eq!(v["format"], "pcd");
    for (p, m) in v["positions"]
        .as_array()
        .unwrap()
        .iter()
        .zip(v["normals"].as_array().unwrap())
    {
        let toward: f64 = (0..3)
            .map(|k| ([0.0, 0.0, 500.0][k] - p[k].as_f64().unwrap()) * m[k].as_f64().unwrap())
            .sum();
        assert!(toward >= 0.0, "{p} {m}");
    }
}

/// Entries of one file share its parsed mesh (the batch's cache), yet each is the plan
/// `plan --json` gives with its own options: other seeds, resampling and centre of mass.
#[test]
fn batch_entries_of_one_file_plan_as_plan_does() {
    let f = Files::new();
    let object = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/objects/airfoil.ply");
    let file = f.path("airfoil.ply");
    std::fs::copy(&object, &file).unwrap();
    let runs: [&[&str]; 3] = [
        &["--friction", "0.5", "--seed", "1"],
        &["--friction", "0.5", "--seed", "2", "--resample", "400"],
        &["--friction", "0.3", "--com", "points", "--fingers", "4"],
    ];
    let manifest = f.write(
        "one-file.jsonl",
        &format!(
            "{{\"object\": {0:?}, \"friction\": 0.5, \"seed\": 1, \"no_trace\": true}}\n\
             {{\"object\": {0:?}, \"friction\": 0.5, \"seed\": 2, \"resample\": 400, \"no_trace\": true}}\n\
             {{\"object\": {0:?}, \"friction\": 0.3, \"com\": \"points\", \"fingers\": 4, \"no_trace\": true}}\n",
            file
        ),
    );
    let out = f.path("one-file-out.jsonl");
    let (code, _, err) = fcgrasp(&["batch", &manifest, "--out", &out]);
    assert_eq!(code, 0, "{err}");
    let lines = result_lines(Path::new(&out));
    assert_eq!(lines.len(), 3);
    for (line, extra) in lines.iter().zip(runs) {
        let mut args = vec!["plan", file.as_str()];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--no-trace", "--json"]);
        let mut direct = json(&args);
        let mut planned = line["plan"].clone();
        assert!(planned.is_object(), "{line}");
        null_timings(&mut planned);
        null_timings(&mut direct);
        assert_eq!(planned, direct, "{extra:?}");
    }
}

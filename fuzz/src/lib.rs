//! The fuzz harnesses, shared by the cargo-fuzz targets in `fuzz_targets/` and by the
//! bounded property tests of `crates/fcgrasp/tests/robustness.rs` (which include this file
//! as a module), so both run exactly the same code.
//!
//! Each harness returns normally for every input that fcgrasp handles correctly (a typed
//! error or a valid answer) and panics on a violated invariant, which is what libFuzzer and
//! proptest report.
//!
//! - [`read`]: bytes to a reader ([`fcgrasp::geometry::io::read_mesh_bytes`], one format or
//!   sniffing), then a valid mesh through the loader with the CLI's neighbour choices.
//! - [`plan_args`]: bytes as whitespace-separated `--flag value` pairs, parsed as the CLI
//!   parses them into a [`Planner`] on a tiny object with tight budgets, then planned; every
//!   form-closure answer must pass [`fcgrasp::closure::verify`].
#![allow(dead_code)]

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use fcgrasp::closure::{verify, ClosureOptions};
use fcgrasp::geometry::io::read_mesh_bytes;
use fcgrasp::geometry::{from_mesh, Format, LoadOptions, Mesh, NeighborChoice, PointSet, Resample};
use fcgrasp::search::{HeuristicKind, Neighborhood};
use fcgrasp::wrench::{ContactModel, TorqueScale, WrenchTable};
use fcgrasp::{Method, ObjectSource, Plan, PlanStatus, Planner};

/// The most tokens [`plan_args`] reads (the rest are ignored).
pub const MAX_TOKENS: usize = 40;
/// The most fingers [`plan_args`] asks for (more only repeats the "too many" path).
pub const MAX_FINGERS: usize = 9;
/// The node budget of every [`plan_args`] plan (`--max-nodes` may only lower it).
pub const MAX_NODES: usize = 5;
/// The move budget per local search (`--max-iterations` may only lower it).
pub const MAX_ITERATIONS: usize = 40;
/// The most starts per search.
pub const MAX_STARTS: usize = 3;
/// The time limit of every plan, in seconds (`--time-limit` may only lower it).
pub const MAX_SECONDS: f64 = 0.25;

/// Reads `bytes` as `format` (`None`: sniff). A mesh that reads must validate, and must
/// load (or fail with a typed error) with the automatic, `knn:3` and resampled
/// neighbour choices; a loaded set is never empty.
pub fn read(bytes: &[u8], format: Option<Format>) {
    let Ok(file) = read_mesh_bytes(bytes, format, Path::new("fuzz")) else {
        return;
    };
    assert!(file.mesh.validate().is_ok(), "a mesh that reads validates");
    if let Some(f) = format {
        assert_eq!(file.format, f, "the requested format is the one read");
    }
    for options in [
        LoadOptions::default(),
        LoadOptions {
            neighbors: NeighborChoice::Knn(3),
            ..LoadOptions::default()
        },
        LoadOptions {
            neighbors: NeighborChoice::Knn(3),
            resample: Some(Resample {
                points: 16,
                seed: 0,
            }),
            ..LoadOptions::default()
        },
    ] {
        if let Ok(loaded) = from_mesh(file.mesh.clone(), &options) {
            assert!(!loaded.set.is_empty(), "a loaded set is never empty");
            assert_eq!(loaded.set.neighbors().len(), loaded.set.len());
        }
    }
}

/// What [`plan_args`] made of its input.
#[derive(Debug)]
pub enum Outcome {
    /// A flag or value was refused while parsing (the CLI's usage error, exit code 2).
    Rejected(String),
    /// The planner refused the settings or failed.
    Error(fcgrasp::Error),
    /// A plan.
    Plan(Box<Plan>),
}

/// Positions and normals of a small object.
pub type Contacts = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// The small synthetic objects [`plan_args`] knows by name (positions, outward normals).
pub fn synthetic(name: &str) -> Option<Contacts> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let points: Vec<[f64; 3]> = match name {
        "tetra" => vec![
            [1.0, 1.0, 1.0],
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ],
        "octa" => vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ],
        "cube" => (0..8)
            .map(|i| {
                let s = |b: usize| if i & b == 0 { -1.0 } else { 1.0 };
                [s(1), s(2), s(4)]
            })
            .collect(),
        "icosa" => {
            let mut v = Vec::new();
            for a in [-1.0, 1.0] {
                for b in [-phi, phi] {
                    v.push([0.0, a, b]);
                    v.push([a, b, 0.0]);
                    v.push([b, 0.0, a]);
                }
            }
            v
        }
        // Coplanar: a 3 x 3 grid in z = 0 with normals tilted out of the plane.
        "flat" => (0..9)
            .map(|i| [(i % 3) as f64 - 1.0, (i / 3) as f64 - 1.0, 0.0])
            .collect(),
        _ => return None,
    };
    let normals = if name == "flat" {
        points.iter().map(|p| [p[0], p[1], 1.0]).collect()
    } else {
        points.clone()
    };
    Some((points, normals))
}

/// The parsed settings of [`plan_args`].
#[derive(Debug, Clone)]
struct Args {
    object: String,
    scale: f64,
    neighbors: NeighborChoice,
    friction: Option<f64>,
    cone_sides: Option<usize>,
    fingers: Option<usize>,
    method: Method,
    heuristic: HeuristicKind,
    neighborhood: Neighborhood,
    seed: u64,
    starts: usize,
    max_iterations: usize,
    max_nodes: usize,
    time_limit: Duration,
    torque_scale: TorqueScale,
    local_optimal: bool,
}

fn value<T: FromStr>(flag: &str, v: &str) -> Result<T, String> {
    v.parse()
        .map_err(|_| format!("invalid value {v:?} for {flag}"))
}

fn parse_args(text: &str) -> Result<Args, String> {
    let mut a = Args {
        object: "icosa".into(),
        scale: 1.0,
        neighbors: NeighborChoice::Knn(3),
        friction: None,
        cone_sides: None,
        fingers: None,
        method: Method::Tree,
        heuristic: HeuristicKind::Po,
        neighborhood: Neighborhood::default(),
        seed: 0,
        starts: 1,
        max_iterations: MAX_ITERATIONS,
        max_nodes: MAX_NODES,
        time_limit: Duration::from_secs_f64(MAX_SECONDS),
        torque_scale: TorqueScale::Auto,
        local_optimal: false,
    };
    let mut tokens = text.split_whitespace().take(MAX_TOKENS);
    while let Some(flag) = tokens.next() {
        let Some(v) = tokens.next() else {
            return Err(format!("{flag} needs a value"));
        };
        match flag {
            "--object" => a.object = v.to_owned(),
            "--scale" => a.scale = value(flag, v)?,
            "--neighbors" => {
                a.neighbors = NeighborChoice::from_str(v).map_err(|e| e.to_string())?;
            }
            "--friction" => a.friction = Some(value(flag, v)?),
            "--cone-sides" => a.cone_sides = Some(value(flag, v)?),
            "--fingers" => a.fingers = Some(value::<usize>(flag, v)?.min(MAX_FINGERS)),
            "--method" => a.method = Method::from_str(v).map_err(|e| e.to_string())?,
            "--heuristic" => a.heuristic = HeuristicKind::from_str(v)?,
            "--neighborhood" => a.neighborhood = Neighborhood::from_str(v)?,
            "--seed" => a.seed = value(flag, v)?,
            "--starts" => a.starts = value::<usize>(flag, v)?.min(MAX_STARTS),
            "--max-iterations" => {
                a.max_iterations = value::<usize>(flag, v)?.min(MAX_ITERATIONS);
            }
            "--max-nodes" => a.max_nodes = value::<usize>(flag, v)?.min(MAX_NODES),
            "--time-limit" => {
                let s: f64 = value(flag, v)?;
                let d = Duration::try_from_secs_f64(s)
                    .map_err(|e| format!("invalid value {v:?} for {flag}: {e}"))?;
                a.time_limit = d.min(Duration::from_secs_f64(MAX_SECONDS));
            }
            "--torque-scale" => a.torque_scale = TorqueScale::Fixed(value(flag, v)?),
            "--local-optimal" => a.local_optimal = value(flag, v)?,
            other => return Err(format!("unexpected argument {other:?}")),
        }
    }
    Ok(a)
}

/// Builds the object of `args`: a synthetic set scaled by `--scale`, or an
/// [`ObjectSource`] (only `builtin:NAME`; paths are refused so fuzzing never reads files).
fn object(a: &Args) -> Result<PointSet, Outcome> {
    let options = LoadOptions {
        neighbors: a.neighbors,
        ..LoadOptions::default()
    };
    let mesh = if let Some((p, n)) = synthetic(&a.object) {
        Mesh {
            positions: p
                .iter()
                .map(|q| [q[0] * a.scale, q[1] * a.scale, q[2] * a.scale])
                .collect(),
            normals: Some(n),
            faces: Vec::new(),
        }
    } else {
        let source = ObjectSource::from_str(&a.object).map_err(Outcome::Error)?;
        if !matches!(source, ObjectSource::Builtin(_)) {
            return Err(Outcome::Rejected(format!("unknown object {:?}", a.object)));
        }
        return source
            .load(&options, a.seed)
            .map(|l| l.set)
            .map_err(Outcome::Error);
    };
    from_mesh(mesh, &options)
        .map(|l| l.set)
        .map_err(|e| Outcome::Error(e.into()))
}

/// Parses `bytes` (lossy UTF-8) as `--flag value` pairs, builds the planner through the
/// umbrella crate's public API and plans. Panics when a plan breaks an invariant: a grasp
/// with the wrong length, an index out of range or repeated, a form-closure verdict whose
/// certificate fails [`verify`], a status without its reason or budget, a plan that does
/// not serialise, or an error that blames fcgrasp (not the input) for bad settings.
pub fn plan_args(bytes: &[u8]) -> Outcome {
    let text = String::from_utf8_lossy(bytes);
    let a = match parse_args(&text) {
        Ok(a) => a,
        Err(e) => return Outcome::Rejected(e),
    };
    let model = match (a.friction, a.cone_sides) {
        (None, None) => ContactModel::Frictionless,
        (mu, sides) => match ContactModel::frictional(mu.unwrap_or(0.5), sides.unwrap_or(8)) {
            Ok(m) => m,
            Err(e) => return checked_error(e.into()),
        },
    };
    let set = match object(&a) {
        Ok(s) => s,
        Err(Outcome::Error(e)) => return checked_error(e),
        Err(other) => return other,
    };
    let planner = Planner::new(set.clone())
        .contact_model(model)
        .fingers(a.fingers)
        .method(a.method)
        .heuristic(a.heuristic)
        .neighborhood(a.neighborhood)
        .local_optimal(a.local_optimal)
        .seed(a.seed)
        .starts(a.starts)
        .max_iterations(a.max_iterations)
        .max_nodes(Some(a.max_nodes))
        .time_limit(Some(a.time_limit))
        .torque_scale(a.torque_scale)
        .threads(Some(1))
        .record_trace(false);
    let plan = match planner.plan() {
        Ok(p) => p,
        Err(e) => return checked_error(e),
    };
    check_plan(&set, model, a.torque_scale, &plan);
    Outcome::Plan(Box::new(plan))
}

fn checked_error(e: fcgrasp::Error) -> Outcome {
    assert!(!e.to_string().is_empty(), "errors have a message");
    assert!(e.is_input_error(), "bad settings are input errors: {e}");
    Outcome::Error(e)
}

/// The invariants of a plan on `set` with this model and torque scale.
pub fn check_plan(set: &PointSet, model: ContactModel, scale: TorqueScale, plan: &Plan) {
    assert_eq!(plan.points, set.len());
    if let Some(g) = &plan.grasp {
        assert_eq!(g.len(), plan.fingers, "one point per finger");
        for (f, &p) in g.iter().enumerate() {
            assert!(p < set.len(), "point {p} in range");
            assert!(!g[..f].contains(&p), "point {p} not repeated");
        }
        assert_eq!(plan.contacts.len(), g.len());
    }
    match plan.status {
        PlanStatus::FormClosure => {
            let grasp = plan
                .grasp
                .as_ref()
                .expect("a form-closure plan has a grasp");
            let verdict = plan.verdict.as_ref().expect("and a verdict");
            assert!(verdict.form_closure);
            let table = WrenchTable::new(set, model, scale).expect("the planner built it");
            let mut wrenches = Vec::new();
            table.gather(grasp, &mut wrenches);
            if let Err(e) = verify(&wrenches, verdict, &ClosureOptions::default().tolerances) {
                panic!("form-closure certificate of {grasp:?} fails verify: {e}");
            }
        }
        PlanStatus::NoSolution => assert!(plan.reason.is_some(), "no_solution says why"),
        PlanStatus::BudgetExhausted => {
            assert!(
                plan.budget.is_some() && plan.reason.is_some(),
                "which budget, why"
            );
        }
        PlanStatus::LocalMinimum => assert!(plan.grasp.is_some()),
    }
    let json = serde_json::to_string(plan).expect("a plan serialises");
    assert!(json.starts_with('{'));
}

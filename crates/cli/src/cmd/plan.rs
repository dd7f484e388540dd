//! `fcgrasp plan`.

use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Duration;

use fcgrasp::search::{HeuristicKind, Neighborhood, Objective};
use fcgrasp::{Method, Plan, PlanStatus, Planner};

use crate::args::{parse_time_limit, HandArgs, ModelArgs, ObjectArgs, RunArgs};
use crate::exit::{self, bad};
use crate::output::{self, num, v3, Spinner};
use crate::render;

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp plan builtin:revolved --json\n  \
    fcgrasp plan builtin:airfoil --friction 0.5 --cone-sides 8 --fingers 4\n  \
    fcgrasp plan builtin:sphere --method local --heuristic po-pq --friction 0.3 --local-optimal\n  \
    fcgrasp plan builtin:bulb --friction 0.3 --hand yaskawa --json\n\n\
    Exit codes: 0 form_closure, local_minimum or no_solution; 3 budget_exhausted; 2 bad \
    input; 1 internal failure.";

/// The default `--time-limit`, in seconds.
pub const DEFAULT_TIME_LIMIT: &str = "60";

/// What to search for and how.
#[derive(Debug, clap::Args)]
pub struct SearchArgs {
    /// Fingers (default: 7 frictionless, 3 with friction; with a hand, its finger count).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub fingers: Option<usize>,

    /// portfolio: random sampling, restarted local search and the tree interleaved at fixed
    /// shares of the work, as complete as the tree without its heavy tail; tree: the
    /// thesis's complete tree alone (a grasp, or a proof that none exists); local: the local
    /// search alone (a grasp or a local minimum).
    #[arg(long, value_name = "portfolio|tree|local", default_value = "portfolio")]
    pub method: Method,

    /// The local search's index: po (||PO||, no LP per candidate) or po-pq
    /// (||PO|| - ||PQ||, one closure test per candidate).
    #[arg(long, value_name = "po|po-pq", default_value = "po")]
    pub heuristic: HeuristicKind,

    /// The local search's moves: graph (to a neighbouring point), cell (to any point of
    /// the finger's cell) or auto (cell for po, graph for po-pq, whose cell steps cost one
    /// LP per candidate). Default: auto.
    #[arg(long, value_name = "graph|cell|auto")]
    pub neighborhood: Option<Neighborhood>,

    /// Keep improving past form-closure while the index decreases, never leaving
    /// form-closure.
    #[arg(long)]
    pub local_optimal: bool,

    /// What to optimise once a form-closure grasp is found: epsilon-l1 (the Ferrari-Canny
    /// epsilon; the first form-closure grasp is improved by single-finger moves until none
    /// increases it, within the time limit), epsilon-linf, or first (the thesis's first
    /// form-closure grasp, as found).
    #[arg(
        long,
        value_name = "first|epsilon-l1|epsilon-linf",
        default_value = "epsilon-l1"
    )]
    pub objective: Objective,

    /// A grasp counts only when its epsilon_l1 (in the quality convention, as the plan's
    /// quality reports it) is at least X: the answer is such a grasp, or no_solution with
    /// the proof that none exists. For --method portfolio or tree, with --objective
    /// epsilon-l1 or first.
    #[arg(long, value_name = "X", value_parser = parse_min_epsilon, allow_negative_numbers = true)]
    pub min_epsilon: Option<f64>,

    /// The epsilon search's moves: graph (a finger to a neighbouring point), cell (to any
    /// point it may take; slower, often a higher epsilon) or auto (graph, then the rest of
    /// the cell when no neighbour improves).
    #[arg(long, value_name = "graph|cell|auto", default_value = "auto")]
    pub improve_neighborhood: Neighborhood,

    /// After the epsilon search, run the whole search again from K other seeds (each with
    /// its own epsilon search) while the time limit allows, and keep the grasp with the
    /// highest epsilon.
    #[arg(long, value_name = "K", default_value_t = 0, value_parser = clap::value_parser!(u64).range(0..=1_000_000), allow_negative_numbers = true)]
    pub improve_restarts: u64,

    /// Local-search starts: per tree node, or in all with --method local.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1_000_000), allow_negative_numbers = true)]
    pub starts: u64,

    /// Random grasps closure-tested before the local search (the tree's root, or every
    /// start with --method local): a form-closure probe is the answer at once, otherwise
    /// the best one starts the search. 0 runs the thesis's algorithm.
    #[arg(long, value_name = "K", default_value_t = fcgrasp::tree::ROOT_PROBES as u64, value_parser = clap::value_parser!(u64).range(0..=1_000_000), allow_negative_numbers = true)]
    pub probes: u64,

    /// The most moves of one local search.
    #[arg(long, value_name = "K", default_value_t = fcgrasp::DEFAULT_MAX_ITERATIONS, allow_negative_numbers = true)]
    pub max_iterations: usize,

    /// The most tree nodes searched (default: no limit).
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub max_nodes: Option<usize>,

    /// The wall-time budget in seconds; 0 means no limit.
    #[arg(long, value_name = "SECONDS", default_value = DEFAULT_TIME_LIMIT, value_parser = parse_time_limit, allow_negative_numbers = true)]
    pub time_limit: Duration,

    /// Leave the trace out of the answer.
    #[arg(long)]
    pub no_trace: bool,

    /// capped: keep the trace's first and last 200 steps (the JSON's trace_omitted counts
    /// the rest); full: every step (a long tree search's can take gigabytes).
    #[arg(long, value_name = "capped|full", default_value = "capped")]
    pub trace: TraceMode,
}

/// `--min-epsilon`: a positive finite number.
fn parse_min_epsilon(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
        Ok(x) => Err(format!("{x} is not a positive finite epsilon")),
        Err(e) => Err(format!("{s:?}: {e}")),
    }
}

/// How much of the trace `plan` keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TraceMode {
    /// The first and last [`fcgrasp::DEFAULT_TRACE_CAP`] / 2 steps.
    Capped,
    /// Every step.
    Full,
}

/// `fcgrasp plan OBJECT`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub object: ObjectArgs,

    #[command(flatten)]
    pub model: ModelArgs,

    #[command(flatten)]
    pub search: SearchArgs,

    #[command(flatten)]
    pub hand: HandArgs,

    #[command(flatten)]
    pub run: RunArgs,

    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,

    /// Write SVG pictures into DIR: convergence.svg (||PO|| and ||PO|| - ||PQ|| against the
    /// iteration, local minima marked), quality.svg (the epsilon along the improvement
    /// path) and view_front/top/iso.svg (the object, the contacts with their forces or
    /// friction cones, the fingers' trajectories).
    #[arg(long, value_name = "DIR")]
    pub plot: Option<std::path::PathBuf>,

    /// Write one self-contained HTML viewer (rotate with the mouse, zoom with the wheel).
    #[arg(long, value_name = "FILE")]
    pub html: Option<std::path::PathBuf>,
}

/// The planner these flags describe, for the loaded object.
pub fn planner(a: &Args, set: fcgrasp::geometry::PointSet) -> anyhow::Result<Planner> {
    build(&a.model, &a.search, &a.hand, &a.run, a.object.seed, set)
}

/// `plan`'s settings without OBJECT and its loading flags: what the Python package's
/// `Object.plan(**settings)` parses (the words are its keyword arguments as flags), so that
/// it takes the values `plan` takes and refuses the others with `plan`'s messages.
#[derive(Debug, clap::Parser)]
#[command(name = "plan", no_binary_name = true, disable_help_flag = true)]
pub struct Settings {
    #[command(flatten)]
    pub model: ModelArgs,

    #[command(flatten)]
    pub search: SearchArgs,

    #[command(flatten)]
    pub hand: HandArgs,

    #[command(flatten)]
    pub run: RunArgs,

    /// The seed of the searches' random choices (an object is loaded with its own).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0,
        allow_negative_numbers = true
    )]
    pub seed: u64,
}

impl Settings {
    /// The planner these settings describe, for `set`.
    pub fn planner(&self, set: fcgrasp::geometry::PointSet) -> anyhow::Result<Planner> {
        build(
            &self.model,
            &self.search,
            &self.hand,
            &self.run,
            self.seed,
            set,
        )
    }
}

fn build(
    model: &ModelArgs,
    s: &SearchArgs,
    hand: &HandArgs,
    run: &RunArgs,
    seed: u64,
    set: fcgrasp::geometry::PointSet,
) -> anyhow::Result<Planner> {
    let mut p = model
        .planner(set)?
        .fingers(s.fingers)
        .method(s.method)
        .heuristic(s.heuristic)
        .local_optimal(s.local_optimal)
        .objective(s.objective)
        .improve_neighborhood(s.improve_neighborhood)
        .min_epsilon(s.min_epsilon)
        .improve_restarts(s.improve_restarts as usize)
        .starts(s.starts as usize)
        .probes(s.probes as usize)
        .max_iterations(s.max_iterations)
        .max_nodes(s.max_nodes)
        .time_limit((!s.time_limit.is_zero()).then_some(s.time_limit))
        .record_trace(!s.no_trace)
        .trace_cap(match s.trace {
            TraceMode::Capped => Some(fcgrasp::DEFAULT_TRACE_CAP),
            TraceMode::Full => None,
        })
        .seed(seed)
        .threads(run.threads());
    if let Some(n) = s.neighborhood {
        p = p.neighborhood(n);
    }
    if let Some(h) = hand.load()? {
        p = p
            .hand_with(h, hand.filter_options()?)
            .palm_placement(hand.palm_placement()?);
    }
    Ok(p)
}

/// The object's solid for the hand's collision checks, when a hand is given and
/// collisions are checked ([`fcgrasp::ObjectSource::collision_solid`]).
pub fn collision_solid(
    hand: &HandArgs,
    source: &fcgrasp::ObjectSource,
    loaded: &fcgrasp::geometry::Loaded,
    seed: u64,
) -> anyhow::Result<Option<std::sync::Arc<fcgrasp::kinematics::Solid>>> {
    if hand.hand.is_none() || hand.options.no_collisions {
        return Ok(None);
    }
    Ok(source
        .collision_solid(loaded, seed)
        .map_err(|e| bad(format!("cannot use {source} for collision checks: {e}")))?
        .map(std::sync::Arc::new))
}

/// The radius a finger's links are drawn with (see [`render::Scene::finger_radius`]).
fn drawing_radius(f: &fcgrasp::kinematics::Finger) -> f64 {
    use fcgrasp::kinematics::Geometry;
    f.body()
        .colliders
        .iter()
        .map(|c| match c.geometry {
            Geometry::Segment { radius, .. }
            | Geometry::Capsule { radius, .. }
            | Geometry::Cylinder { radius, .. }
            | Geometry::Sphere { radius } => radius,
            Geometry::Box { size } => size.iter().copied().fold(f64::INFINITY, f64::min) / 2.0,
            Geometry::Hull { .. } => 0.0,
        })
        .fold(0.0, f64::max)
}

/// The exit code of a plan: 3 when the budget ran out, else 0.
pub fn exit_code(plan: &Plan) -> ExitCode {
    if plan.status == PlanStatus::BudgetExhausted {
        ExitCode::from(exit::BUDGET_EXHAUSTED)
    } else {
        exit::ok()
    }
}

/// Checks, before planning, that the picture outputs can be written: `--plot DIR` is (or
/// becomes) a directory, and `--html FILE` is not a directory and lies in one. A path that
/// cannot be used is bad input (exit 2) found before any work, and nothing is truncated.
fn check_outputs(a: &Args) -> anyhow::Result<()> {
    if let Some(dir) = &a.plot {
        if dir.exists() && !dir.is_dir() {
            return Err(bad(format!(
                "--plot {}: exists and is not a directory",
                dir.display()
            )));
        }
        std::fs::create_dir_all(dir).map_err(|e| {
            bad(format!(
                "--plot {}: cannot create the directory: {e}",
                dir.display()
            ))
        })?;
    }
    if let Some(file) = &a.html {
        if file.is_dir() {
            return Err(bad(format!("--html {}: is a directory", file.display())));
        }
        let parent = file
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."));
        if !parent.is_dir() {
            return Err(bad(format!(
                "--html {}: the directory {} does not exist",
                file.display(),
                parent.display()
            )));
        }
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    check_outputs(a)?;
    let (source, loaded) = a.object.load()?;
    let set = loaded.set.clone();
    let solid = collision_solid(&a.hand, &source, &loaded, a.object.seed)?;
    let planner = planner(a, loaded.set)?.collision_solid(solid);
    let spinner = Spinner::start("planning", a.run.quiet);
    let plan = planner.plan();
    spinner.finish();
    let plan = plan?;
    // The answer first: a picture that cannot be written loses nothing already printed.
    if a.json {
        output::print_json(&plan)?;
    } else {
        output::print(&text(&plan))?;
    }
    if a.plot.is_some() || a.html.is_some() {
        let (scene, convergence) = pictures(a, &source.to_string(), &set, &plan)?;
        if let Some(dir) = &a.plot {
            let written = render::write_plots(dir, &scene, &convergence)
                .map_err(|e| bad(format!("--plot: {e}")))?;
            if !a.run.quiet {
                let names: Vec<String> = written
                    .iter()
                    .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                    .collect();
                eprintln!("wrote {} into {}", names.join(", "), dir.display());
            }
        }
        if let Some(file) = &a.html {
            render::write_html(file, &scene, &convergence)
                .map_err(|e| bad(format!("--html: {e}")))?;
            if !a.run.quiet {
                eprintln!("wrote {}", file.display());
            }
        }
    }
    Ok(exit_code(&plan))
}

/// The pictures' inputs: the object, the contacts, one trajectory per finger and node
/// search, the fingers of the hand, and the convergence series.
fn pictures(
    a: &Args,
    name: &str,
    set: &fcgrasp::geometry::PointSet,
    plan: &Plan,
) -> anyhow::Result<(render::Scene, render::Convergence)> {
    use fcgrasp::wrench::ContactModel;
    let cone = match a.model.contact_model()? {
        ContactModel::Frictional { mu, cone_sides } => Some((mu, cone_sides)),
        ContactModel::Frictionless => None,
    };
    let contacts = plan
        .contacts
        .iter()
        .map(|c| render::Contact {
            position: c.position,
            normal: c.normal,
            cone,
        })
        .collect();
    // A new group of paths whenever the trace moves to another tree node, so the jump
    // between node searches is not drawn through the object.
    let mut trajectories: Vec<render::Trajectory> = Vec::new();
    let mut group_start = 0;
    let mut node = None;
    for t in &plan.trace {
        if t.node != node || trajectories.is_empty() {
            node = t.node;
            group_start = trajectories.len();
            for finger in 0..t.grasp.len() {
                trajectories.push(render::Trajectory {
                    finger,
                    path: Vec::new(),
                });
            }
        }
        for (f, &p) in t.grasp.iter().enumerate() {
            let Some(traj) = trajectories.get_mut(group_start + f) else {
                continue;
            };
            let q = set.position(p);
            if traj.path.last() != Some(&q) {
                traj.path.push(q);
            }
        }
    }
    // The epsilon search's moves continue the trajectories from the first form-closure
    // grasp, where the trace ends.
    if let Some(i) = &plan.improvement {
        for s in i.path.iter().skip(1) {
            for (f, &p) in s.grasp.iter().enumerate() {
                let Some(traj) = trajectories.get_mut(group_start + f) else {
                    continue;
                };
                let q = set.position(p);
                if traj.path.last() != Some(&q) {
                    traj.path.push(q);
                }
            }
        }
    }
    let fingers: Vec<Vec<[f64; 3]>> = plan
        .hand
        .as_ref()
        .map(|h| h.link_points.clone())
        .unwrap_or_default();
    // Each finger drawn as capsules of its links' radius (the largest round shape's, else
    // half a box's smallest side), in the object's units.
    let finger_radius: Vec<f64> = match a.hand.load()? {
        Some(h) => {
            let h = match a
                .hand
                .options
                .units
                .as_deref()
                .and_then(fcgrasp::kinematics::LengthUnit::from_symbol)
            {
                Some(u) => h.in_units(u),
                None => h,
            };
            h.fingers().iter().map(drawing_radius).collect()
        }
        None => Vec::new(),
    };
    let mut local_minima: Vec<usize> = plan
        .trace
        .iter()
        .enumerate()
        .filter(|(_, t)| t.local_minimum == Some(true))
        .map(|(k, _)| k)
        .collect();
    if plan.status == PlanStatus::LocalMinimum && !plan.trace.is_empty() {
        local_minima.push(plan.trace.len() - 1);
    }
    let convergence = render::Convergence {
        po: plan.trace.iter().map(|t| t.po).collect(),
        po_minus_pq: plan.trace.iter().map(|t| t.pq.map(|q| t.po - q)).collect(),
        local_minima,
        title: format!("{name}: convergence"),
        epsilon: plan
            .improvement
            .iter()
            .flat_map(|i| i.path.iter().map(|s| s.epsilon))
            .collect(),
        objective: plan.objective.to_owned(),
    };
    let scene = render::Scene {
        points: set.positions().to_vec(),
        normals: set.normals().to_vec(),
        contacts,
        trajectories,
        fingers,
        finger_radius,
        title: name.to_string(),
    };
    Ok((scene, convergence))
}

/// The readable summary of a plan.
pub fn text(p: &Plan) -> String {
    let mut s = String::new();
    let status = serde_json::to_value(p.status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default();
    let _ = writeln!(s, "status          {status}");
    if let Some(r) = &p.reason {
        let _ = writeln!(s, "reason          {r}");
    }
    let _ = writeln!(
        s,
        "search          {} with {} fingers on {} points, seed {}{}",
        p.method,
        p.fingers,
        p.points,
        p.seed,
        p.found_by
            .map_or(String::new(), |m| format!(", answered by {m}"))
    );
    if let Some(g) = &p.grasp {
        let _ = writeln!(s, "grasp           {}", output::grasp(g));
        for (f, c) in p.contacts.iter().enumerate() {
            let _ = writeln!(
                s,
                "  finger {f}: point {} at {} normal {}",
                c.index,
                v3(c.position),
                v3(c.normal)
            );
        }
    }
    if let Some(angles) = &p.joint_angles {
        for (f, q) in angles.iter().enumerate() {
            let _ = writeln!(s, "  finger {f} joints (rad): {}", output::nums(q));
        }
    }
    if let Some(h) = &p.hand {
        let checks = match h.clearance {
            Some(c) if h.palm_clear => format!(
                "collision-free, clearance {}, fingertip radius {}",
                num(c),
                output::nums(&h.tip_radius)
            ),
            Some(c) => format!(
                "the palm is within the clearance {} of the object: no finger may touch it",
                num(c)
            ),
            None => "collisions not checked".to_owned(),
        };
        let _ = writeln!(
            s,
            "hand            palm at {} quaternion {}; {checks}",
            v3(h.palm.translation),
            output::nums(&h.palm.quaternion)
        );
        if let Some(r) = &p.palm_poses {
            let _ = writeln!(
                s,
                "palm poses      {} tried, {} with a form-closure grasp, pose {} kept ({} closure tests in all)",
                r.tried, r.form_closure, r.chosen, r.fc_tests
            );
        }
    }
    let _ = writeln!(s, "center of mass  {}", v3(p.center_of_mass));
    let _ = writeln!(
        s,
        "work            {} iterations, {} closure tests, {} local minima, {} nodes, depth {}",
        p.iterations, p.fc_tests, p.local_minima, p.nodes_expanded, p.max_depth
    );
    if let Some(c) = &p.certificate {
        let _ = writeln!(s, "certificate     {}", output::certificate(c));
    }
    if let Some(x) = p.min_epsilon {
        let _ = writeln!(s, "min epsilon     epsilon_l1 >= {}", num(x));
    }
    if let Some(q) = &p.quality {
        let _ = writeln!(s, "quality         {}", output::quality(q));
    }
    if let Some(i) = &p.improvement {
        if let (Some(first), Some(last)) = (i.path.first(), i.path.last()) {
            let _ = writeln!(
                s,
                "improvement     {} {} -> {} in {} moves ({} epsilons, {}), first grasp {}",
                p.objective,
                num(first.epsilon),
                num(last.epsilon),
                i.moves,
                i.evaluations,
                i.status.replace('_', " "),
                output::grasp(&first.grasp)
            );
        }
        if !i.restarts.is_empty() {
            let eps: Vec<String> = i
                .restarts
                .iter()
                .map(|r| r.epsilon.map_or_else(|| "none".to_owned(), num))
                .collect();
            let kept = match i.from_restart {
                0 => "the first search's".to_owned(),
                k => format!("restart {k}'s"),
            };
            let _ = writeln!(
                s,
                "restarts        {} (final epsilons {}), kept {kept}",
                i.restarts.len(),
                eps.join(", ")
            );
        }
    }
    let _ = writeln!(s, "elapsed         {} s", num(p.elapsed_seconds));
    s
}

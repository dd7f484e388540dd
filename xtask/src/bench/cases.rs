//! The Rust measurements of sections 2 to 5: local-search steps, the thesis's examples,
//! planning against random sampling, and the tree against exhaustive search.

use std::time::Instant;

use anyhow::Context;
use fcgrasp_closure::ClosureTester;
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::Builtin;
use fcgrasp_search::{
    AllowedSets, HeuristicKind, LocalSearch, Neighborhood, NoFilter, Par, Problem, SearchOptions,
};
use fcgrasp_tree::{
    exhaustive, ExhaustiveOptions, Outcome, TreeOptions, TreeProblem, TreeSearch, ROOT_PROBES,
};
use fcgrasp_wrench::{ContactModel, WrenchTable};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::common::{
    frictional, met, object, outcome_name, random_grasp, table, FIXTURE_SEED, TREE_TIME_LIMIT,
};
use super::{fmt_ratio, fmt_time, median_u, Dist, Mode, Section, Table};

/// Issue 5's target for each example's median time, in seconds.
const EXAMPLE_TARGET: f64 = 2e-3;

/// Issue 5's target for the no-solution proof on `patch`, in seconds.
const PATCH_TARGET: f64 = 50e-3;

/// Issue 4's target for the parallel speed-up of case (b) on 2 cores.
const PAR_TARGET: f64 = 1.5;

/// Issue 20's target for the same case.
const PAR_TARGET_WARM: f64 = 1.7;

/// The sequential time per step of case (b) with the cell neighbourhood when issue 20 was
/// filed (its text), in seconds.
const CELL_STEP_BEFORE: f64 = 33.8e-3;

/// Issue 20's target for that step: at least this many times faster.
const CELL_STEP_SPEEDUP: f64 = 5.0;

/// Issue 20's target for Example 7 revised with the cell neighbourhood, in seconds.
const EXAMPLE7_CELL_TARGET: f64 = 5e-3;

/// Random sampling gives up after this many grasps.
const SAMPLING_CAP: u64 = 2_000_000;

/// Per-step time of the local search: total search time over total moves, per batch of
/// seeded searches.
#[allow(clippy::too_many_arguments)]
fn step_time(
    batches: usize,
    set: &PointSet,
    table: &WrenchTable,
    fingers: usize,
    h: HeuristicKind,
    options: &SearchOptions,
    seeds: u64,
    pool: &rayon::ThreadPool,
) -> anyhow::Result<(Dist, Dist, usize)> {
    let allowed = AllowedSets::all(set.len(), fingers);
    let problem = Problem {
        set,
        table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    let par_options = SearchOptions {
        par: Par::Rayon,
        ..*options
    };
    let mut seq_search = LocalSearch::new(Builtin, options.closure);
    let mut par_search = LocalSearch::new(Builtin, options.closure);
    let (mut seq, mut par) = (Vec::new(), Vec::new());
    let mut moves = 0;
    // Warm-up: one search each (scratch allocation).
    seq_search.run(&problem, &h, options, 0)?;
    pool.install(|| par_search.run(&problem, &h, &par_options, 0))?;
    // One batch: the time per move over `seeds` searches.
    let batch = |search: &mut LocalSearch<Builtin>, o: &SearchOptions| {
        let mut time = 0.0;
        let mut it = 0usize;
        for seed in 0..seeds {
            let t = Instant::now();
            let r = search.run(&problem, &h, o, seed)?;
            time += t.elapsed().as_secs_f64();
            it += r.iterations;
        }
        anyhow::Ok((time, it))
    };
    // Sequential and parallel batches alternate, so that a change in the machine's load
    // during the case falls on both.
    for _ in 0..batches {
        let (time, it) = batch(&mut seq_search, options)?;
        moves = it;
        if it > 0 {
            seq.push(time / it as f64);
        }
        let (time, it) = pool.install(|| batch(&mut par_search, &par_options))?;
        if it > 0 {
            par.push(time / it as f64);
        }
    }
    let seq = Dist::of(seq).context("no search made a move")?;
    let par = Dist::of(par).context("no search made a move")?;
    Ok((seq, par, moves))
}

/// A local-search timing case: label, object, table, fingers, heuristic, neighbourhood,
/// move cap, seeds per batch.
type StepCase<'a> = (
    String,
    &'a PointSet,
    &'a WrenchTable,
    usize,
    HeuristicKind,
    Neighborhood,
    usize,
    u64,
);

/// 2. Local-search step time, sequential against a 2-thread rayon pool.
pub fn local_search(mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: local search steps");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .context("building a 2-thread rayon pool")?;
    let revolved = object("revolved")?;
    let airfoil = object("airfoil")?;
    let t_rev = table(&revolved, ContactModel::Frictionless)?;
    let t_air = table(&airfoil, frictional(0.2)?)?;
    // (b) with the cell neighbourhood tests thousands of candidates per step; a few steps
    // give its per-step time.
    let b_cap = if mode.quick { 3 } else { 10 };
    let cases: Vec<StepCase<'_>> = vec![
        (
            "a: ‖PO‖, revolved, 7 frictionless".into(),
            &revolved,
            &t_rev,
            7,
            HeuristicKind::Po,
            Neighborhood::Graph,
            10_000,
            8,
        ),
        (
            "a: ‖PO‖, revolved, 7 frictionless".into(),
            &revolved,
            &t_rev,
            7,
            HeuristicKind::Po,
            Neighborhood::Cell,
            10_000,
            8,
        ),
        (
            "b: ‖PO‖ - ‖PQ‖, airfoil, 5 x 20, mu 0.2".into(),
            &airfoil,
            &t_air,
            5,
            HeuristicKind::PoMinusPq,
            Neighborhood::Graph,
            10_000,
            2,
        ),
        (
            "b: ‖PO‖ - ‖PQ‖, airfoil, 5 x 20, mu 0.2".into(),
            &airfoil,
            &t_air,
            5,
            HeuristicKind::PoMinusPq,
            Neighborhood::Cell,
            b_cap,
            1,
        ),
    ];
    let mut tbl = Table::new(&[
        "case",
        "neighbourhood",
        "points",
        "moves per batch",
        "sequential per step",
        "rayon (2 threads) per step",
        "speed-up",
    ]);
    // The costly cell-neighbourhood po-pq case (about half a second per step) uses
    // few batches.
    let few_batches = if mode.quick { 3 } else { 7 };
    let mut par_note = String::new();
    for (label, set, table, fingers, h, hood, cap, seeds) in cases {
        let options = SearchOptions {
            neighborhood: hood,
            record_trace: false,
            max_iterations: cap,
            ..SearchOptions::default()
        };
        let m = if cap < 100 {
            few_batches
        } else {
            mode.batches()
        };
        let (seq, par, moves) = step_time(m, set, table, fingers, h, &options, seeds, &pool)?;
        if h == HeuristicKind::PoMinusPq && hood == Neighborhood::Cell {
            let r = seq.median / par.median;
            let step_target = CELL_STEP_BEFORE / CELL_STEP_SPEEDUP;
            par_note = format!(
                "Targets for (b) with the cell neighbourhood, parallel against sequential on \
                 2 cores: at least {PAR_TARGET} times faster (issue 4; {}), at least \
                 {PAR_TARGET_WARM} (issue 20; {}); measured {r:.3}. Sequential, at least \
                 {CELL_STEP_SPEEDUP} times faster than the {} per step issue 20 measured, \
                 so at most {}: measured {}, {:.1} times faster ({}).",
                met(r >= PAR_TARGET),
                met(r >= PAR_TARGET_WARM),
                fmt_time(CELL_STEP_BEFORE),
                fmt_time(step_target),
                fmt_time(seq.median),
                CELL_STEP_BEFORE / seq.median,
                met(seq.median <= step_target)
            );
        }
        tbl.row(vec![
            label,
            hood.name().to_string(),
            set.len().to_string(),
            moves.to_string(),
            seq.show(),
            par.show(),
            fmt_ratio(seq.median, par.median),
        ]);
    }
    let mut s = Section::new("2. Local search: time per step, sequential against parallel");
    s.para(&format!(
        "Total search time over total moves for a batch of seeded searches from random \
         initial grasps (`LocalSearch::run`, no trace); the rayon runs use `Par::Rayon` \
         inside a 2-thread pool, their batches alternating with the sequential ones. \
         `Par::Rayon` only splits a step of at least \
         `PAR_MIN_WORK` = {} `||PO||` evaluations, or with closure tests a step of at \
         least `PAR_MIN_TESTS` = {} tests (the bounds that rank them; the branch and \
         bound's batches of {} tests run on one thread, and its rounds of bound updates \
         split from 1024 updates), so small steps run sequentially either way. The cell-neighbourhood po-pq case stops after \
         {b_cap} moves per search. Speed-up = sequential / rayon.",
        fcgrasp_search::local::PAR_MIN_WORK,
        fcgrasp_search::local::PAR_MIN_TESTS,
        fcgrasp_search::local::BOUND_BATCH,
    ));
    s.table(&tbl);
    s.para(&par_note);
    Ok(s)
}

/// One of the thesis's examples.
struct Example {
    label: &'static str,
    object: &'static str,
    model: ContactModel,
    fingers: usize,
    heuristic: HeuristicKind,
    local_optimal: bool,
    seed: u64,
    thesis_iterations: usize,
}

fn thesis_examples() -> anyhow::Result<Vec<Example>> {
    let fl = ContactModel::Frictionless;
    let e = |label, object, model, fingers, heuristic, local_optimal, seed, thesis_iterations| {
        Example {
            label,
            object,
            model,
            fingers,
            heuristic,
            local_optimal,
            seed,
            thesis_iterations,
        }
    };
    Ok(vec![
        e("1", "revolved", fl, 7, HeuristicKind::Po, false, 0, 84),
        e(
            "2 (no solution)",
            "patch",
            fl,
            7,
            HeuristicKind::Po,
            false,
            0,
            311,
        ),
        e("3", "airfoil", fl, 7, HeuristicKind::Po, false, 0, 68),
        e("4", "airfoil", fl, 7, HeuristicKind::Po, false, 1, 171),
        e(
            "5",
            "airfoil",
            frictional(0.2)?,
            4,
            HeuristicKind::Po,
            false,
            0,
            71,
        ),
        e(
            "6",
            "airfoil",
            frictional(0.2)?,
            3,
            HeuristicKind::Po,
            false,
            0,
            43,
        ),
        e(
            "7",
            "sphere",
            frictional(0.3)?,
            5,
            HeuristicKind::PoMinusPq,
            false,
            0,
            23,
        ),
        e(
            "7 revised",
            "sphere",
            frictional(0.3)?,
            5,
            HeuristicKind::PoMinusPq,
            true,
            0,
            77,
        ),
    ])
}

/// 3. The thesis's examples 1-7 on the fixture objects.
pub fn examples(mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: thesis examples");
    let reps = if mode.quick { 5 } else { 21 };
    let mut tbl = Table::new(&[
        "example",
        "object",
        "fingers, model",
        "heuristic",
        "seed",
        "neighbourhood",
        "default",
        "outcome",
        "iterations (thesis)",
        "local minima",
        "nodes",
        "time",
    ]);
    let mut over = Vec::new();
    let mut over_other = Vec::new();
    let mut example7_cell = None;
    for ex in thesis_examples()? {
        let set = object(ex.object)?;
        let t = table(&set, ex.model)?;
        let default_hood = SearchOptions::default().neighborhood.resolve(&ex.heuristic);
        for hood in [Neighborhood::Cell, Neighborhood::Graph] {
            let is_default = hood == default_hood;
            // The thesis's tree: no random probes at the root (`root_probes` 0), so every
            // example runs the thesis's local search and refinement.
            let mut options = TreeOptions {
                time_limit: Some(TREE_TIME_LIMIT),
                root_probes: 0,
                ..TreeOptions::default()
            };
            options.search.neighborhood = hood;
            options.search.local_optimal = ex.local_optimal;
            let mut tree = TreeSearch::new(Builtin);
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..reps {
                let t0 = Instant::now();
                let r = tree.run(
                    &TreeProblem {
                        set: &set,
                        table: &t,
                        fingers: ex.fingers,
                        filter: &NoFilter,
                        heuristic: &ex.heuristic,
                        min_epsilon: None,
                    },
                    &options,
                    ex.seed,
                )?;
                times.push(t0.elapsed().as_secs_f64());
                last = Some(r);
            }
            let r = last.context("no repetitions")?;
            let d = Dist::of(times).context("no times")?;
            let target = if ex.object == "patch" {
                PATCH_TARGET
            } else {
                EXAMPLE_TARGET
            };
            if ex.label == "7 revised" && hood == Neighborhood::Cell {
                example7_cell = Some(d.median);
            }
            if d.median > target {
                let item = format!("{} ({}, {})", ex.label, hood.name(), fmt_time(d.median));
                if is_default {
                    over.push(item);
                } else {
                    over_other.push(item);
                }
            }
            tbl.row(vec![
                ex.label.into(),
                ex.object.into(),
                match ex.model {
                    ContactModel::Frictionless => format!("{} frictionless", ex.fingers),
                    ContactModel::Frictional { mu, cone_sides } => {
                        format!("{} x {cone_sides}, mu {mu}", ex.fingers)
                    }
                    #[allow(unreachable_patterns)]
                    _ => format!("{}", ex.fingers),
                },
                format!(
                    "{}{}",
                    match ex.heuristic {
                        HeuristicKind::Po => "po",
                        HeuristicKind::PoMinusPq => "po-pq",
                    },
                    if ex.local_optimal {
                        ", local_optimal"
                    } else {
                        ""
                    }
                ),
                ex.seed.to_string(),
                hood.name().into(),
                if is_default { "yes" } else { "" }.into(),
                outcome_name(&r.outcome),
                format!("{} ({})", r.stats.iterations, ex.thesis_iterations),
                r.stats.local_minima.to_string(),
                r.stats.nodes_expanded.to_string(),
                d.show(),
            ]);
        }
    }
    let mut s = Section::new("3. The thesis's Examples 1-7");
    s.para(&format!(
        "The thesis's tree (`TreeSearch::run` with `TreeOptions::default()` but \
         `root_probes: 0`, so no random probes before the root's local search, and \
         `SearchOptions::default()`: one start per node, union pruning on, a trace \
         recorded, and a {}-s safety time limit) on the fixture objects (generator seed \
         {FIXTURE_SEED}), built-in LP backend, one thread, once with each neighbourhood. \
         The default neighbourhood (`Neighborhood::Auto`, column `default`) is `cell` for \
         the `po` heuristic and `graph` for `po-pq`. Time is the median (p10-p90) over \
         {reps} repetitions of the whole search. `nodes` counts node searches. Our objects \
         are reconstructions of the thesis's, and the local search is not the thesis's \
         code, so the iteration counts are not expected to match the thesis's (in \
         parentheses); the thesis reports no times.",
        TREE_TIME_LIMIT.as_secs()
    ));
    s.table(&tbl);
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    s.para(&format!(
        "Targets of issue 5, against the default rows: each example at most {} median, the \
         `patch` proof at most {}; over target: {} ({}). Non-default rows over the target, \
         for information: {}.",
        fmt_time(EXAMPLE_TARGET),
        fmt_time(PATCH_TARGET),
        list(&over),
        met(over.is_empty()),
        list(&over_other)
    ));
    if let Some(t) = example7_cell {
        s.para(&format!(
            "Issue 20's target for Example 7 revised with the cell neighbourhood: at most {}; \
             measured {} ({}).",
            fmt_time(EXAMPLE7_CELL_TARGET),
            fmt_time(t),
            met(t <= EXAMPLE7_CELL_TARGET)
        ));
    }
    Ok(s)
}

/// 4. Planning (the tree) against random sampling with the same closure test.
pub fn sampling(mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: planning against random sampling");
    let seeds = mode.seeds();
    let mut tbl = Table::new(&[
        "example",
        "object",
        "fingers",
        "random: grasps tested (median)",
        "random: time (median)",
        "random: found",
        "tree: closure tests (median)",
        "tree: time (median)",
        "tree: found",
        "time ratio random / tree",
    ]);
    for ex in thesis_examples()? {
        if ex.local_optimal || ex.object == "patch" {
            continue;
        }
        let set = object(ex.object)?;
        let t = table(&set, ex.model)?;
        let mut tester = ClosureTester::new(Builtin);
        let mut r_tests = Vec::new();
        let mut r_times = Vec::new();
        let mut r_found = 0;
        let options = TreeOptions {
            time_limit: Some(TREE_TIME_LIMIT),
            ..TreeOptions::default()
        };
        let mut tree = TreeSearch::new(Builtin);
        let mut t_tests = Vec::new();
        let mut t_times = Vec::new();
        let mut t_found = 0;
        let mut g = Vec::new();
        for seed in 0..seeds {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let t0 = Instant::now();
            let mut n = 0u64;
            let mut found = false;
            while n < SAMPLING_CAP {
                random_grasp(t.len(), ex.fingers, &mut rng, &mut g);
                n += 1;
                if tester.summary_grasp(&t, &g)?.form_closure {
                    found = true;
                    break;
                }
            }
            r_times.push(t0.elapsed().as_secs_f64());
            r_tests.push(n);
            r_found += usize::from(found);
            let t0 = Instant::now();
            let r = tree.run(
                &TreeProblem {
                    set: &set,
                    table: &t,
                    fingers: ex.fingers,
                    filter: &NoFilter,
                    heuristic: &ex.heuristic,
                    min_epsilon: None,
                },
                &options,
                seed,
            )?;
            t_times.push(t0.elapsed().as_secs_f64());
            t_tests.push(r.stats.fc_tests as u64);
            t_found += usize::from(matches!(r.outcome, Outcome::FormClosure { .. }));
        }
        let rt = Dist::of(r_times).context("no times")?.median;
        let tt = Dist::of(t_times).context("no times")?.median;
        tbl.row(vec![
            ex.label.into(),
            ex.object.into(),
            ex.fingers.to_string(),
            median_u(r_tests).unwrap_or(0).to_string(),
            fmt_time(rt),
            format!("{r_found}/{seeds}"),
            median_u(t_tests).unwrap_or(0).to_string(),
            fmt_time(tt),
            format!("{t_found}/{seeds}"),
            fmt_ratio(rt, tt),
        ]);
    }
    let mut s = Section::new("4. Planning against random sampling");
    s.para(&format!(
        "Seeds 0..{seeds} per example (the examples with a solution, thesis configurations \
         as in section 3). Random sampling draws grasps of distinct uniformly random points \
         (ChaCha8, the seed) and runs the same closure test (`ClosureTester::summary_grasp`, \
         built-in backend) until the first form-closure grasp, giving up after \
         {SAMPLING_CAP} grasps. The tree runs with `TreeOptions::default()` (so \
         `ROOT_PROBES` = {ROOT_PROBES} seeded random grasps are tested before the root's \
         local search) and the same seed until its first form-closure grasp; its closure \
         tests include the probes, the `||PO||` local search's verdicts and union pruning."
    ));
    s.table(&tbl);
    Ok(s)
}

/// A no-solution family: a name and the candidate points of an object.
fn family_points(set: &PointSet, family: &str) -> Vec<usize> {
    (0..set.len())
        .filter(|&i| match family {
            // Every inward force -n has f_z < 0: nothing resists a downward push.
            "sphere, n_z > 0.05" => set.normal(i)[2] > NZ_MIN,
            // The thesis's no-solution object: every subset has no solution either.
            _ => true,
        })
        .collect()
}

/// The least `n_z` of the first family's points.
const NZ_MIN: f64 = 0.05;

/// 5. The tree against the exhaustive baseline on no-solution instances.
pub fn tree_vs_exhaustive(mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: tree against exhaustive");
    let sizes: Vec<usize> = if mode.quick {
        vec![16, 20, 24]
    } else {
        (16..=30).step_by(2).collect()
    };
    let mut tbl = Table::new(&[
        "instance",
        "N",
        "grasps C(N,7)",
        "exhaustive: verdict",
        "exhaustive: time",
        "tree: outcome",
        "tree: nodes",
        "tree: closure tests",
        "tree: time",
        "ratio exhaustive / tree",
    ]);
    let sphere = object("sphere")?;
    let patch = object("patch")?;
    for (family, base) in [("sphere, n_z > 0.05", &sphere), ("patch", &patch)] {
        let mut candidates = family_points(base, family);
        for &n in &sizes {
            let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
            candidates.shuffle(&mut rng);
            let Some(keep) = candidates.get(..n) else {
                continue;
            };
            let mut keep = keep.to_vec();
            keep.sort_unstable();
            let set = base.subset(&keep).context("subset")?;
            let t = table(&set, ContactModel::Frictionless)?;
            let t0 = Instant::now();
            let ex = exhaustive(&Builtin, &t, 7, &NoFilter, &ExhaustiveOptions::default())?;
            let ex_time = t0.elapsed().as_secs_f64();
            let options = TreeOptions {
                time_limit: Some(TREE_TIME_LIMIT),
                ..TreeOptions::default()
            };
            let mut tree = TreeSearch::new(Builtin);
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..5 {
                let t0 = Instant::now();
                let r = tree.run(
                    &TreeProblem {
                        set: &set,
                        table: &t,
                        fingers: 7,
                        filter: &NoFilter,
                        heuristic: &HeuristicKind::Po,
                        min_epsilon: None,
                    },
                    &options,
                    0,
                )?;
                times.push(t0.elapsed().as_secs_f64());
                last = Some(r);
            }
            let r = last.context("no runs")?;
            let tt = Dist::of(times).context("no times")?;
            tbl.row(vec![
                family.into(),
                n.to_string(),
                ex.grasps_tested.to_string(),
                if ex.first.is_some() {
                    "has form-closure (stopped at the first)".into()
                } else {
                    "none".into()
                },
                fmt_time(ex_time),
                outcome_name(&r.outcome),
                r.stats.nodes_expanded.to_string(),
                r.stats.fc_tests.to_string(),
                tt.show(),
                fmt_ratio(ex_time, tt.median),
            ]);
        }
    }
    let mut s = Section::new("5. Tree against exhaustive search on no-solution instances");
    s.para(&format!(
        "Frictionless, 7 fingers, N seeded random points (seed N) of: `sphere` points whose \
         outward normal has n_z > {NZ_MIN} (every inward force pushes down, so no grasp is \
         form-closure); and `patch`, the \
         thesis's no-solution object (Example 2), whose subsets have no solution either. \
         The tree searches a node or a few (column `nodes`). Where exhaustive search found a \
         form-closure grasp the row would say so. Exhaustive: \
         `fcgrasp_tree::exhaustive`, sequential, one run, every 7-subset tested with the \
         closure test (`grasps` is how many it tested). Tree: `TreeOptions::default()`, \
         `||PO||`, seed 0, median (p10-p90) of 5 runs."
    ));
    s.table(&tbl);
    Ok(s)
}

//! Section 7 of the bench, and `cargo xtask bench hard`: the tree on hard instances,
//! no-solution (and one near-miss) sets, with and without union pruning.

use std::time::Instant;

use anyhow::Context;
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::Builtin;
use fcgrasp_search::{HeuristicKind, Neighborhood, NoFilter};
use fcgrasp_tree::{TreeOptions, TreeProblem, TreeSearch};
use fcgrasp_wrench::ContactModel;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::common::{frictional, object, outcome_name, table, TREE_TIME_LIMIT};
use super::{fmt_time, Dist, Mode, Section, Table};

/// How a hard instance selects its candidate points from an object.
#[derive(Debug, Clone, Copy)]
enum Select {
    /// Points whose outward normal has `n_z` above the value.
    NormalZ(f64),
    /// Points above this fraction of the object's largest `|z|`.
    Height(f64),
}

/// A hard instance: `n` seeded random points (seed `n`) of an object's selected points, a
/// kNN graph over them, and a contact model.
struct Hard {
    label: &'static str,
    object: &'static str,
    select: Select,
    n: usize,
    model: ContactModel,
    fingers: usize,
}

/// Neighbours per point of the hard instances' kNN graphs (the subsample breaks the
/// objects' own grids).
const HARD_KNN: usize = 6;

fn hard_set(h: &Hard) -> anyhow::Result<PointSet> {
    let base = object(h.object)?;
    let zmax = (0..base.len())
        .map(|i| base.position(i)[2].abs())
        .fold(0.0, f64::max);
    let mut candidates: Vec<usize> = (0..base.len())
        .filter(|&i| match h.select {
            Select::NormalZ(t) => base.normal(i)[2] > t,
            Select::Height(f) => base.position(i)[2] > f * zmax,
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(h.n as u64);
    candidates.shuffle(&mut rng);
    candidates.truncate(h.n);
    candidates.sort_unstable();
    let sub = base.subset(&candidates).context("subset")?;
    let graph = fcgrasp_geometry::graph::knn(sub.positions(), HARD_KNN).context("kNN graph")?;
    sub.with_neighbors(graph).context("kNN graph")
}

/// 7. Hard instances: no-solution (and one near-miss) sets, with and without union pruning.
pub fn hard_instances(mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: hard instances");
    let f3 = frictional(0.2)?;
    let fl = ContactModel::Frictionless;
    let h = |label, object, select, n, model, fingers| Hard {
        label,
        object,
        select,
        n,
        model,
        fingers,
    };
    let mut instances = vec![
        h("bulb, n_z > 0.2", "bulb", Select::NormalZ(0.2), 240, f3, 3),
        h("bulb, n_z > 0.2", "bulb", Select::NormalZ(0.2), 360, f3, 3),
        h(
            "sphere, n_z > 0.2",
            "sphere",
            Select::NormalZ(0.2),
            300,
            f3,
            3,
        ),
        h("patch", "patch", Select::NormalZ(-1.0), 300, f3, 3),
        h(
            "revolved, z > 0.3 z_max",
            "revolved",
            Select::Height(0.3),
            300,
            f3,
            3,
        ),
        h(
            "airfoil, n_z > -0.05",
            "airfoil",
            Select::NormalZ(-0.05),
            500,
            fl,
            7,
        ),
        h(
            "airfoil, n_z > -0.05",
            "airfoil",
            Select::NormalZ(-0.05),
            600,
            fl,
            7,
        ),
        h(
            "revolved, n_z > 0",
            "revolved",
            Select::NormalZ(0.0),
            550,
            fl,
            7,
        ),
        h(
            "bulb, n_z > -0.15",
            "bulb",
            Select::NormalZ(-0.15),
            550,
            fl,
            7,
        ),
    ];
    if mode.quick {
        instances.retain(|h| h.n != 360 && h.n != 600);
    }
    // Without pruning the thesis's tree runs into the node budget on some of these.
    let node_budget = if mode.quick { 3_000 } else { 30_000 };
    let reps = if mode.quick { 3 } else { 7 };
    let mut tbl = Table::new(&[
        "instance",
        "N",
        "fingers, model",
        "union pruning",
        "neighbourhood",
        "outcome",
        "nodes",
        "pruned",
        "union tests",
        "closure tests",
        "depth",
        "time",
    ]);
    for inst in &instances {
        let set = hard_set(inst)?;
        let t = table(&set, inst.model)?;
        for prune in [true, false] {
            for hood in [Neighborhood::Cell, Neighborhood::Graph] {
                let mut options = TreeOptions {
                    time_limit: Some(TREE_TIME_LIMIT),
                    max_nodes: (!prune).then_some(node_budget),
                    prune_union: prune,
                    ..TreeOptions::default()
                };
                options.search.neighborhood = hood;
                options.search.record_trace = false;
                let mut tree = TreeSearch::new(Builtin);
                let mut times = Vec::new();
                let mut last = None;
                // Budget-bound runs are timed once.
                let runs = if prune { reps } else { 1 };
                for _ in 0..runs {
                    let t0 = Instant::now();
                    let r = tree.run(
                        &TreeProblem {
                            set: &set,
                            table: &t,
                            fingers: inst.fingers,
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
                let d = Dist::of(times).context("no times")?;
                let s = &r.stats;
                tbl.row(vec![
                    inst.label.into(),
                    set.len().to_string(),
                    match inst.model {
                        ContactModel::Frictionless => format!("{} frictionless", inst.fingers),
                        ContactModel::Frictional { mu, cone_sides } => {
                            format!("{} x {cone_sides}, mu {mu}", inst.fingers)
                        }
                        #[allow(unreachable_patterns)]
                        _ => inst.fingers.to_string(),
                    },
                    if prune {
                        "on (default)"
                    } else {
                        "off (thesis)"
                    }
                    .into(),
                    hood.name().into(),
                    outcome_name(&r.outcome),
                    s.nodes_expanded.to_string(),
                    s.pruned.to_string(),
                    s.union_tests.to_string(),
                    s.fc_tests.to_string(),
                    s.max_depth.to_string(),
                    if prune { d.show() } else { fmt_time(d.median) },
                ]);
            }
        }
    }
    let mut s = Section::new("7. Hard instances for the tree");
    s.para(&format!(
        "Issue 5 reports that a prototype needed 1300 to 2400 nodes to prove that frictional \\
         3-finger sets of 240 to 360 points have no solution, and that frictionless sets of \\
         500 to 600 points ran past 3000 nodes with graph moves. These instances are N \\
         seeded random points (seed N) of the points of a fixture object that pass a \\
         selection, with a {HARD_KNN}-nearest-neighbour graph: caps whose normals point up \\
         (`n_z > 0.2` exceeds sin(atan 0.2) = 0.196, so no frictional force with mu = 0.2 \\
         pushes up: no solution), the thesis's no-solution `patch`, frictionless upper \\
         halves with slightly downward normals allowed (the tree proves no solution), and a \\
         near-miss with a solution (the top of `revolved` by height, frictional). The tree \\
         runs with `TreeOptions::default()` (`||PO||`, seed 0, no trace) with union pruning \\
         on (the default; median (p10-p90) of {reps} runs) and off (the thesis's tree; one \\
         run, stopped after {node_budget} node searches: `budget (Nodes)`). `closure tests` \\
         include the union tests' (each one to a few subset tests and at most one on the \\
         whole union)."
    ));
    s.table(&tbl);
    Ok(s)
}

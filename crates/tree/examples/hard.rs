#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Hard instances for the tree (issue 5): caps of the thesis objects whose normals point
//! (nearly) up, subsampled, with a kNN graph. `cargo run --release -p fcgrasp-tree --example
//! hard` (env: `OBJ=bulb`, `NZ=0.1`, `N=300`, `FINGERS=3`, `MU=0.2` (0 frictionless),
//! `LIMIT=20` seconds, `SEEDS=1`, `HOOD=cell|graph|both`, `STARTS=1`, `EXH=1` to run the
//! exhaustive baseline too).

use std::time::{Duration, Instant};

use fcgrasp_geometry::generators::by_name;
use fcgrasp_geometry::graph::knn;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{HeuristicKind, Neighborhood, NoFilter};
use fcgrasp_tree::{exhaustive, ExhaustiveOptions, Outcome, TreeOptions, TreeProblem, TreeSearch};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let obj: String = env("OBJ", "bulb".to_string());
    let nz: f64 = env("NZ", 0.1);
    let n: usize = env("N", 300);
    let fingers: usize = env("FINGERS", 3);
    let mu: f64 = env("MU", 0.2);
    let limit: u64 = env("LIMIT", 20);
    let seeds: u64 = env("SEEDS", 1);
    let starts: usize = env("STARTS", 1);
    let hood: String = env("HOOD", "both".to_string());
    let base = by_name(&obj, 0).unwrap().set;
    // SEL=pos: points above the height z = NZ * (the object's z extent / 2); else normals.
    let by_pos = std::env::var("SEL").as_deref() == Ok("pos");
    let zmax = (0..base.len())
        .map(|i| base.position(i)[2].abs())
        .fold(0.0, f64::max);
    let mut cand: Vec<usize> = (0..base.len())
        .filter(|&i| {
            if by_pos {
                base.position(i)[2] > nz * zmax
            } else {
                base.normal(i)[2] > nz
            }
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    cand.shuffle(&mut rng);
    cand.truncate(n);
    cand.sort_unstable();
    let sub = base.subset(&cand).unwrap();
    let graph = knn(sub.positions(), 6).unwrap();
    let set = sub.with_neighbors(graph).unwrap();
    let model = if mu > 0.0 {
        ContactModel::frictional(mu, 20).unwrap()
    } else {
        ContactModel::Frictionless
    };
    let table = WrenchTable::new(&set, model, TorqueScale::Auto).unwrap();
    println!(
        "{obj} n_z > {nz}: {} points, {fingers} fingers, mu {mu}",
        set.len()
    );
    if std::env::var("EXH").is_ok() {
        let t = Instant::now();
        let ex = exhaustive(
            &Builtin,
            &table,
            fingers,
            &NoFilter,
            &ExhaustiveOptions::default(),
        )
        .unwrap();
        println!(
            "  exhaustive: {} ({} grasps, {:.1} s)",
            if ex.first.is_some() {
                "form-closure"
            } else {
                "none"
            },
            ex.grasps_tested,
            t.elapsed().as_secs_f64()
        );
    }
    let hoods = match hood.as_str() {
        "cell" => vec![Neighborhood::Cell],
        "graph" => vec![Neighborhood::Graph],
        _ => vec![Neighborhood::Cell, Neighborhood::Graph],
    };
    for hood in hoods {
        for seed in 0..seeds {
            let mut options = TreeOptions {
                time_limit: Some(Duration::from_secs(limit)),
                starts_per_node: starts,
                ..TreeOptions::default()
            };
            options.search.neighborhood = hood;
            options.search.record_trace = false;
            options.prune_union = std::env::var("PRUNE").as_deref() != Ok("0");
            let t = Instant::now();
            let r = TreeSearch::new(Builtin)
                .run(
                    &TreeProblem {
                        set: &set,
                        table: &table,
                        fingers,
                        filter: &NoFilter,
                        heuristic: &HeuristicKind::Po,
                        min_epsilon: None,
                    },
                    &options,
                    seed,
                )
                .unwrap();
            let kind = match &r.outcome {
                Outcome::FormClosure { .. } => "form-closure".to_string(),
                Outcome::NoSolution(_) => "no solution".to_string(),
                Outcome::BudgetExhausted(b) => format!("budget {b:?}"),
            };
            let s = &r.stats;
            println!(
                "  {:5} seed {seed}: {kind}, nodes {} (pruned {}, unions {}), depth {}, it {}, tests {}, tau {:.1e}, {:.1} ms",
                format!("{hood:?}"),
                s.nodes_expanded,
                s.pruned,
                s.union_tests,
                s.max_depth,
                s.iterations,
                s.fc_tests,
                s.max_tolerance,
                t.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}

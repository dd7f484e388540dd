#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Runs the tree on the thesis objects and prints what happened (a quick look, not a
//! benchmark: `cargo run --release -p fcgrasp-tree --example thesis`).

use std::time::Instant;

use fcgrasp_geometry::generators::by_name;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{HeuristicKind, Neighborhood, NoFilter, SearchOptions};
use fcgrasp_tree::{Outcome, TreeOptions, TreeProblem, TreeSearch};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

fn main() {
    let cases: Vec<(&str, ContactModel, usize, HeuristicKind)> = vec![
        ("revolved", ContactModel::Frictionless, 7, HeuristicKind::Po),
        ("patch", ContactModel::Frictionless, 7, HeuristicKind::Po),
        ("airfoil", ContactModel::Frictionless, 7, HeuristicKind::Po),
        (
            "airfoil",
            ContactModel::frictional(0.2, 20).unwrap(),
            4,
            HeuristicKind::Po,
        ),
        (
            "airfoil",
            ContactModel::frictional(0.2, 20).unwrap(),
            3,
            HeuristicKind::Po,
        ),
        (
            "sphere",
            ContactModel::frictional(0.3, 20).unwrap(),
            5,
            HeuristicKind::PoMinusPq,
        ),
        ("sphere", ContactModel::Frictionless, 7, HeuristicKind::Po),
        (
            "bulb",
            ContactModel::frictional(0.3, 20).unwrap(),
            5,
            HeuristicKind::Po,
        ),
    ];
    let hood = match std::env::var("HOOD").as_deref() {
        Ok("graph") => Neighborhood::Graph,
        _ => Neighborhood::Cell,
    };
    let starts: usize = std::env::var("STARTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let only = std::env::var("ONLY").ok();
    let seeds: u64 = std::env::var("SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let limit: u64 = std::env::var("LIMIT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let heur = std::env::var("HEUR").ok();
    for (i, (name, model, fingers, mut h)) in cases.into_iter().enumerate() {
        if only
            .as_ref()
            .is_some_and(|o| !o.split(',').any(|x| x == i.to_string()))
        {
            continue;
        }
        if let Some(x) = &heur {
            h = x.parse().unwrap();
        }
        let g = by_name(name, 0).unwrap();
        let table = WrenchTable::new(&g.set, model, TorqueScale::Auto).unwrap();
        for seed in 0..seeds {
            let options = TreeOptions {
                search: SearchOptions {
                    neighborhood: hood,
                    record_trace: false,
                    ..SearchOptions::default()
                },
                time_limit: Some(std::time::Duration::from_secs(limit)),
                starts_per_node: starts,
                ..TreeOptions::default()
            };
            let t = Instant::now();
            let r = TreeSearch::new(Builtin)
                .run(
                    &TreeProblem {
                        set: &g.set,
                        table: &table,
                        fingers,
                        filter: &NoFilter,
                        heuristic: &h,
                        min_epsilon: None,
                    },
                    &options,
                    seed,
                )
                .unwrap();
            let kind = match &r.outcome {
                Outcome::FormClosure { .. } => "form_closure".to_string(),
                Outcome::NoSolution(x) => format!("no_solution ({x})"),
                Outcome::BudgetExhausted(b) => format!("budget {b:?}"),
            };
            println!(
                "{name:9} {model:?} n={fingers} seed={seed}: {kind}, {} it, {} minima, {} nodes, depth {}, {:.3} ms",
                r.stats.iterations,
                r.stats.local_minima,
                r.stats.nodes_expanded,
                r.stats.max_depth,
                t.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}

#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Per-step time of `||PO|| - ||PQ||` searches on the airfoil (5 x 20, mu 0.2), sequential
//! against a 2-thread rayon pool (a profiling aid for branch and bound:
//! `cargo run --release -p fcgrasp-search --example popq_step`; env `HOOD=graph|cell`).

use std::time::Instant;

use fcgrasp_geometry::generators::by_name;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::*;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

fn main() {
    let g = by_name("airfoil", 0).unwrap();
    let model = ContactModel::frictional(0.2, 20).unwrap();
    let table = WrenchTable::new(&g.set, model, TorqueScale::Auto).unwrap();
    let allowed = AllowedSets::all(g.set.len(), 5);
    let problem = Problem {
        set: &g.set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    let hood = match std::env::var("HOOD").as_deref() {
        Ok("graph") => Neighborhood::Graph,
        _ => Neighborhood::Cell,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for par in [Par::Seq, Par::Rayon, Par::Seq, Par::Rayon] {
        let options = SearchOptions {
            neighborhood: hood,
            par,
            record_trace: false,
            max_iterations: if hood == Neighborhood::Cell {
                3
            } else {
                10_000
            },
            ..SearchOptions::default()
        };
        let (moves, tests, secs) = pool.install(|| {
            let mut s = LocalSearch::new(Builtin, options.closure);
            let t = Instant::now();
            let (mut moves, mut tests) = (0, 0);
            for seed in 0..2 {
                let r = s
                    .run(&problem, &HeuristicKind::PoMinusPq, &options, seed)
                    .unwrap();
                moves += r.iterations;
                tests += r.fc_tests;
            }
            (moves, tests, t.elapsed().as_secs_f64())
        });
        println!(
            "{hood:?} {par:?}: {moves} moves, {tests} closure tests, {:.3} ms per step",
            secs * 1e3 / moves.max(1) as f64
        );
    }
}

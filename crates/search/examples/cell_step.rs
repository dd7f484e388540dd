#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Times local-search steps on `revolved` (a profiling aid:
//! `cargo run --release -p fcgrasp-search --example cell_step`).

use std::time::Instant;

use fcgrasp_geometry::generators::by_name;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::*;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

fn main() {
    let g = by_name("revolved", 0).unwrap();
    let table = WrenchTable::new(&g.set, ContactModel::Frictionless, TorqueScale::Auto).unwrap();
    let allowed = AllowedSets::all(g.set.len(), 7);
    let problem = Problem {
        set: &g.set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    for hood in [Neighborhood::Graph, Neighborhood::Cell] {
        let options = SearchOptions {
            neighborhood: hood,
            record_trace: false,
            ..SearchOptions::default()
        };
        let mut s = LocalSearch::new(Builtin, options.closure);
        let (mut moves, t) = (0, Instant::now());
        for seed in 0..50 {
            moves += s.run(&problem, &Po, &options, seed).unwrap().iterations + 1;
        }
        println!(
            "{hood:?}: {:.2} us per step",
            t.elapsed().as_secs_f64() * 1e6 / moves as f64
        );
    }
}

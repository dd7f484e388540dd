#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The thesis's Examples 1-7 as the bench runs them (`cargo xtask bench examples`), for
//! profiling: `cargo run --release -p fcgrasp-tree --example speed` (env: `HOOD=cell|graph`
//! to run one neighbourhood, `REPS=N`, `ONLY=1,4` for some examples, `STARTS=K`).

use std::time::{Duration, Instant};

use fcgrasp_geometry::generators::by_name;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{Heuristic, HeuristicKind, Neighborhood, NoFilter};
use fcgrasp_tree::{Outcome, TreeOptions, TreeProblem, TreeSearch};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

/// A heuristic that hides `increasing_in_po` (the unsquared cell scan, for comparison).
struct Plain(HeuristicKind);

impl Heuristic for Plain {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn needs_closure_test(&self) -> bool {
        self.0.needs_closure_test()
    }
    fn index(&self, po: f64, summary: Option<&fcgrasp_closure::Summary>) -> f64 {
        self.0.index(po, summary)
    }
}

fn main() {
    let fl = ContactModel::Frictionless;
    let f2 = ContactModel::frictional(0.2, 20).unwrap();
    let f3 = ContactModel::frictional(0.3, 20).unwrap();
    use HeuristicKind::{Po, PoMinusPq as Pq};
    let cases = [
        ("1", "revolved", fl, 7, Po, false, 0),
        ("2", "patch", fl, 7, Po, false, 0),
        ("3", "airfoil", fl, 7, Po, false, 0),
        ("4", "airfoil", fl, 7, Po, false, 1),
        ("5", "airfoil", f2, 4, Po, false, 0),
        ("6", "airfoil", f2, 3, Po, false, 0),
        ("7", "sphere", f3, 5, Pq, false, 0),
        ("7r", "sphere", f3, 5, Pq, true, 0),
    ];
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(9);
    let starts: usize = std::env::var("STARTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let hoods: Vec<Option<Neighborhood>> = match std::env::var("HOOD").as_deref() {
        Ok("graph") => vec![Some(Neighborhood::Graph)],
        Ok("cell") => vec![Some(Neighborhood::Cell)],
        Ok("default") => vec![None],
        _ => vec![None, Some(Neighborhood::Cell), Some(Neighborhood::Graph)],
    };
    let only = std::env::var("ONLY").ok();
    let plain = std::env::var("PLAIN").as_deref() == Ok("1");
    for (label, object, model, fingers, h, lo, seed) in cases {
        if only
            .as_ref()
            .is_some_and(|o| !o.split(',').any(|x| x == label))
        {
            continue;
        }
        let set = by_name(object, 0).unwrap().set;
        let table = WrenchTable::new(&set, model, TorqueScale::Auto).unwrap();
        for hood in &hoods {
            let mut options = TreeOptions {
                time_limit: Some(Duration::from_secs(60)),
                starts_per_node: starts,
                ..TreeOptions::default()
            };
            if let Some(hd) = hood {
                options.search.neighborhood = *hd;
            }
            options.search.local_optimal = lo;
            options.prune_union = std::env::var("PRUNE").as_deref() != Ok("0");
            let mut tree = TreeSearch::new(Builtin);
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..reps {
                let t0 = Instant::now();
                let r = if plain {
                    tree.run(
                        &TreeProblem {
                            set: &set,
                            table: &table,
                            fingers,
                            filter: &NoFilter,
                            heuristic: &Plain(h),
                            min_epsilon: None,
                        },
                        &options,
                        seed,
                    )
                } else {
                    tree.run(
                        &TreeProblem {
                            set: &set,
                            table: &table,
                            fingers,
                            filter: &NoFilter,
                            heuristic: &h,
                            min_epsilon: None,
                        },
                        &options,
                        seed,
                    )
                }
                .unwrap();
                times.push(t0.elapsed().as_secs_f64());
                last = Some(r);
            }
            times.sort_by(f64::total_cmp);
            let r = last.unwrap();
            let kind = match &r.outcome {
                Outcome::FormClosure { .. } => "fc",
                Outcome::NoSolution(_) => "none",
                Outcome::BudgetExhausted(_) => "budget",
            };
            println!(
                "{label:3} {object:8} {:7} {kind:6} it {:5} minima {:4} nodes {:5} pruned {:4} unions {:4} tests {:6} median {:8.3} ms min {:8.3} ms",
                hood.map_or("default".into(), |x| format!("{x:?}")),
                r.stats.iterations,
                r.stats.local_minima,
                r.stats.nodes_expanded,
                r.stats.pruned,
                r.stats.union_tests,
                r.stats.fc_tests,
                times[times.len() / 2] * 1e3,
                times[0] * 1e3
            );
        }
    }
}

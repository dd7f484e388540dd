#![allow(clippy::unwrap_used, clippy::expect_used)]
//! With a quality floor, the tree and the portfolio find a grasp whose epsilon_l1 reaches
//! it exactly when one exists, checked against every grasp's epsilon.

mod common;

use common::{ring, MaskFilter};
use fcgrasp_geometry::generators::random::cone_cloud;
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_quality::epsilon_l1;
use fcgrasp_search::polish::QualityTable;
use fcgrasp_search::{FeasibilityFilter, HeuristicKind, NoFilter};
use fcgrasp_tree::*;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` random points of the ellipsoid with half-axes (1, 0.8, 0.6), outward normals, and
/// a ring graph.
fn ellipsoid(n: usize, seed: u64) -> PointSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let axes = [1.0, 0.8, 0.6];
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    while positions.len() < n {
        let v: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(0.1..=1.0).contains(&r) {
            continue;
        }
        let u = v.map(|x| x / r);
        positions.push(std::array::from_fn(|i| axes[i] * u[i]));
        normals.push(std::array::from_fn(|i| u[i] / axes[i]));
    }
    ring(positions, normals)
}

/// Every grasp's epsilon_l1 (ordered, distinct points the filter allows): the largest.
fn best_epsilon<F: FeasibilityFilter>(quality: &QualityTable, fingers: usize, filter: &F) -> f64 {
    let n = quality.len();
    let mut best = 0.0f64;
    let mut grasp = vec![0usize; fingers];
    fn go<F: FeasibilityFilter>(
        f: usize,
        grasp: &mut Vec<usize>,
        quality: &QualityTable,
        filter: &F,
        best: &mut f64,
    ) {
        let n = quality.len();
        if f == grasp.len() {
            let ws: Vec<_> = grasp
                .iter()
                .flat_map(|&g| quality.point(g).iter().copied())
                .collect();
            *best = best.max(epsilon_l1(&ws).unwrap().value);
            return;
        }
        // Interchangeable fingers need only increasing grasps.
        let from = if filter.is_finger_independent() && f > 0 {
            grasp[f - 1] + 1
        } else {
            0
        };
        for p in from..n {
            if grasp[..f].contains(&p) || !filter.allows(f, p) {
                continue;
            }
            grasp[f] = p;
            go(f + 1, grasp, quality, filter, best);
        }
    }
    let _ = n;
    go(0, &mut grasp, quality, filter, &mut best);
    best
}

#[derive(Default)]
struct Tally {
    found: usize,
    proved: usize,
    union_pruned: usize,
    quality_splits: usize,
}

fn check<F: FeasibilityFilter>(
    set: &PointSet,
    model: ContactModel,
    fingers: usize,
    filter: &F,
    seed: u64,
    tally: &mut Tally,
) {
    let table = WrenchTable::new(set, model, TorqueScale::Auto).unwrap();
    let quality = QualityTable::new(set, model, table.rho()).unwrap();
    let best = best_epsilon(&quality, fingers, filter);
    if best <= 0.0 {
        return;
    }
    for factor in [0.3, 0.8, 0.97, 0.995, 1.0 - 1e-6, 1.03, 1.5] {
        let floor = best * factor;
        let goal = MinEpsilon {
            table: &quality,
            floor,
        };
        let problem = TreeProblem {
            set,
            table: &table,
            fingers,
            filter,
            heuristic: &HeuristicKind::Po,
            min_epsilon: Some(goal),
        };
        let judge = |who: &str, outcome: &Outcome, tally: &mut Tally| match outcome {
            Outcome::FormClosure { grasp, verdict } => {
                assert!(factor < 1.0, "{who} found {grasp:?} above the best {best}");
                assert!(verdict.form_closure);
                for (f, &g) in grasp.iter().enumerate() {
                    assert!(filter.allows(f, g), "{who}: finger {f} on {g}");
                }
                let ws: Vec<_> = grasp
                    .iter()
                    .flat_map(|&g| quality.point(g).iter().copied())
                    .collect();
                let e = epsilon_l1(&ws).unwrap().value;
                assert!(
                    e >= goal.threshold(),
                    "{who}: {grasp:?} has epsilon {e} < floor {floor}"
                );
                tally.found += 1;
            }
            Outcome::NoSolution(reason) => {
                assert!(
                    factor > 1.0,
                    "{who} proved none ({reason}) but the best is {best} >= {floor}"
                );
                tally.proved += 1;
            }
            Outcome::BudgetExhausted(b) => panic!("{who}: unbounded search hit {b:?}"),
        };
        let options = TreeOptions::default();
        let r = TreeSearch::new(Builtin)
            .run(&problem, &options, seed)
            .unwrap();
        judge("tree", &r.outcome, tally);
        tally.union_pruned += r.stats.epsilon_pruned;
        tally.quality_splits += r.stats.quality_splits;
        // Without probes, pruning or union tests the tree must still be exact.
        let bare = TreeOptions {
            root_probes: 0,
            prune_union: false,
            ..TreeOptions::default()
        };
        let r = TreeSearch::new(Builtin).run(&problem, &bare, seed).unwrap();
        judge("bare tree", &r.outcome, tally);
        for head_start in [0, 4] {
            let p_options = PortfolioOptions {
                head_start,
                ..PortfolioOptions::default()
            };
            let r = Portfolio::new(Builtin)
                .run(&problem, &p_options, seed)
                .unwrap();
            judge("portfolio", &r.outcome, tally);
        }
    }
}

#[test]
fn the_tree_reaches_a_floor_exactly_when_a_grasp_does() {
    let mut tally = Tally::default();
    for seed in 0..8u64 {
        let set = ellipsoid(16, seed);
        let model = ContactModel::frictional(0.5, 4).unwrap();
        check(&set, model, 3, &NoFilter, seed, &mut tally);
        let set = ellipsoid(11, 100 + seed);
        check(
            &set,
            ContactModel::Frictionless,
            7,
            &NoFilter,
            seed,
            &mut tally,
        );
        // Points that cannot all close: normals within 100 degrees of +z.
        let mut rng = ChaCha8Rng::seed_from_u64(200 + seed);
        let (p, n) = cone_cloud(12, 100.0, &mut rng);
        let set = ring(p, n);
        check(&set, model, 3, &NoFilter, seed, &mut tally);
        // Fingers with their own points.
        let set = ellipsoid(11, 300 + seed);
        let mut rng = ChaCha8Rng::seed_from_u64(400 + seed);
        let masks = (0..3)
            .map(|_| (0..11).map(|_| rng.random_bool(0.7)).collect())
            .collect();
        check(&set, model, 3, &MaskFilter(masks), seed, &mut tally);
    }
    assert!(tally.found > 20, "{} found", tally.found);
    assert!(tally.proved > 20, "{} proved", tally.proved);
    assert!(tally.quality_splits > 0, "no quality split");
    assert!(tally.union_pruned > 0, "no union pruned");
}

//! The written reading of `bench scaling`: what the measured slopes and counts say about
//! the best, average and worst case, each claim stated only when the numbers meet its
//! condition.

use std::fmt::Write as _;

use super::{
    binomial, fmt_slope, log_log_slope, spread_t, spread_u, Family, Medians, Point, Source,
};
use crate::bench::fmt_time;

/// `lo to hi` of the finite values, two decimals.
fn range_of(v: &[Option<f64>]) -> String {
    let f: Vec<f64> = v
        .iter()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    let lo = f.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return "-".into();
    }
    let (lo, hi) = (fmt_slope(Some(lo)), fmt_slope(Some(hi)));
    if lo == hi {
        lo
    } else {
        format!("{lo} to {hi}")
    }
}

/// Whether every value is present and within `lo..=hi`.
fn all_within(v: &[Option<f64>], lo: f64, hi: f64) -> bool {
    !v.is_empty() && v.iter().all(|x| x.is_some_and(|x| (lo..=hi).contains(&x)))
}

/// Slopes within this distance of 1 are read as linear growth.
const LINEAR_BAND: f64 = 0.2;

/// Slopes within this distance of 0 are read as no growth.
const FLAT_BAND: f64 = 0.2;

/// The written reading, computed from the measurements: a line per family, then what the
/// numbers say about the best, average and worst case, each claim stated only when the
/// numbers meet its condition.
pub(super) fn reading(
    families: &[Family],
    medians: &[Vec<Medians>],
    data: &[Vec<Point>],
) -> String {
    let mut out = String::from("### Reading\n\n");
    let slope = |m: &[Medians], f: &dyn Fn(&Medians) -> f64| {
        log_log_slope(&m.iter().map(|x| (x.n, f(x))).collect::<Vec<_>>())
    };
    let outcome_count = |pts: &[Point], o: &str| {
        pts.iter()
            .flat_map(|p| p.runs.iter())
            .filter(|r| r.outcome == o)
            .count()
    };
    let run_count = |pts: &[Point]| pts.iter().map(|p| p.runs.len()).sum::<usize>();
    for ((family, m), pts) in families.iter().zip(medians).zip(data) {
        let total = run_count(pts);
        let verdict = ["form-closure", "no solution (proved)", "budget"]
            .iter()
            .map(|o| (o, outcome_count(pts, o)))
            .filter(|(_, k)| *k > 0)
            .map(|(o, k)| format!("{o} {k}/{total}"))
            .collect::<Vec<_>>()
            .join(", ");
        let nodes_max: Vec<String> = pts
            .iter()
            .map(|p| {
                p.runs
                    .iter()
                    .map(|r| r.nodes)
                    .max()
                    .unwrap_or(0)
                    .to_string()
            })
            .collect();
        let ends = match (m.first(), m.last()) {
            (Some(a), Some(b)) => format!(
                "median time {} at N = {:.0} and {} at N = {:.0}",
                fmt_time(a.time),
                a.n,
                fmt_time(b.time),
                b.n
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            out,
            "- {}: runs ended {verdict}; {ends}; slopes: time {}, iterations {}, time per \
             iteration {}; most nodes in one run, per N: {}.",
            family.label,
            fmt_slope(slope(m, &|x| x.time)),
            fmt_slope(slope(m, &|x| x.iterations)),
            fmt_slope(slope(m, &|x| x.per_iteration)),
            nodes_max.join(", "),
        );
    }
    out.push('\n');

    // Per step.
    let per_iteration: Vec<Option<f64>> = medians
        .iter()
        .map(|m| slope(m, &|x| x.per_iteration))
        .collect();
    let _ = write!(
        out,
        "**Cost per step.** The median time per local-search iteration had log-log slopes \
         {} over the four families",
        range_of(&per_iteration)
    );
    if all_within(&per_iteration, 1.0 - LINEAR_BAND, 1.0 + LINEAR_BAND) {
        out.push_str(
            ": a step costs time linear in N, as the cell neighbourhood predicts (a step \
             scores every point of each finger's cell against the current grasp's wrench \
             sums, so it costs about N times the fingers; `time per iteration` also \
             carries the per-run fixed work, the initial grasp and the closure tests, \
             divided among the iterations).\n\n",
        );
    } else {
        out.push_str(", which is not uniformly linear; see the table.\n\n");
    }

    // Best and average case: the families with solutions.
    let solvable: Vec<usize> = families
        .iter()
        .enumerate()
        .filter(|(_, f)| matches!(f.source, Source::Revolved))
        .map(|(k, _)| k)
        .collect();
    let pick = |ks: &[usize], f: &dyn Fn(&[Medians]) -> Option<f64>| -> Vec<Option<f64>> {
        ks.iter()
            .map(|&k| medians.get(k).and_then(|m| f(m)))
            .collect()
    };
    let s_time = pick(&solvable, &|m| slope(m, &|x| x.time));
    let s_iter = pick(&solvable, &|m| slope(m, &|x| x.iterations));
    let root_nodes = solvable.iter().all(|&k| {
        medians
            .get(k)
            .is_some_and(|m| m.iter().all(|x| x.nodes <= 1.0))
    });
    let solved_all = solvable.iter().all(|&k| {
        data.get(k)
            .is_some_and(|pts| outcome_count(pts, "form-closure") == run_count(pts))
    });
    let _ = write!(
        out,
        "**Best and average case (objects with solutions).** {}The median iteration counts \
         had slopes {} and the median times {}",
        if solved_all && root_nodes {
            "Every run found a form-closure grasp, and the median run found it in the first \
             node's local search (median nodes 1 at every N). "
        } else if solved_all {
            "Every run found a form-closure grasp. "
        } else {
            ""
        },
        range_of(&s_iter),
        range_of(&s_time),
    );
    if all_within(&s_iter, -FLAT_BAND, FLAT_BAND)
        && all_within(&s_time, 1.0 - LINEAR_BAND, 1.0 + LINEAR_BAND)
    {
        out.push_str(
            ": the number of moves to a form-closure grasp did not grow with the sampling \
             density, so planning time grew linearly in N, at a constant factor set by the \
             shape and the contact model. That is the best and the typical case measured \
             here: O(N) per plan.",
        );
    } else {
        out.push('.');
    }
    if let Some((k, last)) = solvable
        .iter()
        .filter_map(|&k| data.get(k).and_then(|p| p.last()).map(|l| (k, l)))
        .next()
    {
        let (t, lo, hi) = spread_t(&last.runs, |r| r.time);
        let (_, imin, imax) = spread_u(&last.runs.iter().map(|r| r.iterations).collect::<Vec<_>>());
        let _ = write!(
            out,
            " The spread over seeds is the average-case variation: for {} at N = {}, \
             p10-p90 {}-{} around a median of {} (x{:.1}), following the iteration counts \
             ({imin:.0}-{imax:.0}).",
            families.get(k).map_or("", |f| f.key),
            last.n,
            fmt_time(lo),
            fmt_time(hi),
            fmt_time(t),
            hi / lo
        );
    }
    out.push_str("\n\n");

    // Worst case measured: no solution.
    let none: Vec<usize> = families
        .iter()
        .enumerate()
        .filter(|(_, f)| !matches!(f.source, Source::Revolved))
        .map(|(k, _)| k)
        .collect();
    let n_time = pick(&none, &|m| slope(m, &|x| x.time));
    let n_iter = pick(&none, &|m| slope(m, &|x| x.iterations));
    let proved_all = none.iter().all(|&k| {
        data.get(k)
            .is_some_and(|pts| outcome_count(pts, "no solution (proved)") == run_count(pts))
    });
    let max_nodes = |k: usize, which: usize| -> u64 {
        data.get(k)
            .and_then(|pts| pts.get(which))
            .map_or(0, |p| p.runs.iter().map(|r| r.nodes).max().unwrap_or(0))
    };
    let last_ix = data.first().map_or(0, |p| p.len().saturating_sub(1));
    let not_growing = none
        .iter()
        .all(|&k| max_nodes(k, last_ix) <= max_nodes(k, 0));
    let overall_max = none
        .iter()
        .flat_map(|&k| data.get(k).into_iter().flatten())
        .flat_map(|p| p.runs.iter().map(|r| r.nodes))
        .max()
        .unwrap_or(0);
    let _ = write!(
        out,
        "**Worst case measured (no solution).** {}The most nodes any proof needed was \
         {overall_max}{}; the iteration counts had slopes {} and the times \
         {}.",
        if proved_all {
            "Every run ended with a proof that no form-closure grasp exists. "
        } else {
            ""
        },
        if not_growing {
            ", and the most nodes at the largest N was no more than at the smallest, so the \
             tree did not grow with N"
        } else {
            ""
        },
        range_of(&n_iter),
        range_of(&n_time),
    );
    if let Some(largest) = none
        .first()
        .and_then(|&k| data.get(k))
        .and_then(|p| p.last())
        .map(|p| p.n)
    {
        let fingers: Vec<usize> = none
            .iter()
            .filter_map(|&k| families.get(k).map(|f| f.fingers))
            .collect();
        let sizes: Vec<String> = fingers
            .iter()
            .map(|&n| format!("C(N, {n}) = {:.1e}", binomial(largest, n)))
            .collect();
        let _ = write!(
            out,
            " For scale: an exhaustive search tests every grasp, at N = {largest} that is {} \
             (section 5 of docs/performance.md times it at small N).",
            sizes.join(" and ")
        );
    }
    out.push_str("\n\n");
    out.push_str(
        "**What these numbers do not show.** They bound nothing beyond these four families. \
         In both no-solution families every primitive wrench lies, by construction, on one \
         side of the hyperplane f_z = 0, which may be why their proofs stayed small; an \
         instance whose wrenches are not separated by one hyperplane, or whose local minima \
         split the points evenly again and again, can need many more nodes (a split into \
         parts creates a child for every way of sharing the fingers among them, so the \
         tree can widen quickly with depth), and no measurement here bounds that worst \
         case. The times are from one shared 2-core \
         machine (load average above), single-threaded.\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_ranges() {
        assert_eq!(range_of(&[]), "-");
        assert_eq!(range_of(&[None, Some(f64::NAN)]), "-");
        assert_eq!(range_of(&[Some(1.187), Some(1.193)]), "1.19");
        assert_eq!(range_of(&[Some(-0.001), Some(0.15)]), "0.00 to 0.15");
        assert_eq!(range_of(&[Some(0.9), None, Some(1.1)]), "0.90 to 1.10");
    }
}

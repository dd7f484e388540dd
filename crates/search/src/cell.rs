//! The `cell` neighbourhood's fast path: under a heuristic without a closure test per
//! candidate (`||PO||`), each finger's best move is found by one scan over every point of its
//! cell, straight from the per-point wrench sums, with no candidate list.

use fcgrasp_math::vec6::{squared_norm_paired, sub_into};
use fcgrasp_wrench::Wrench;
use rayon::prelude::*;

use crate::filter::FeasibilityFilter;
use crate::heuristic::{tie_key, Heuristic, TIE_GRID};
use crate::local::{pick, po_after_move, Scored};
use crate::options::{Par, Problem, PAR_MIN_WORK};

/// Points per rayon task in [`best_cell_move`].
const CELL_CHUNK: usize = 2048;

/// The best `cell` move under a heuristic without closure tests, evaluated in place (no
/// candidate list): for finger `f`, `base = S - s(g_f)` once, then `||base + s(p)||^2` per
/// point `p` of its cell, in the same floating-point order as
/// [`po_after_move`](crate::local::po_after_move) so the
/// accepted move's index equals the next grasp's exactly.
///
/// When the heuristic is non-decreasing in `||PO||` ([`Heuristic::increasing_in_po`], true
/// for `||PO||`) candidates are ranked by the squared norm itself and only the winner's
/// index is computed (no square root, division or index call per point: about 2x faster
/// scans); otherwise by the index. Either way the key is compared on the
/// [`TIE_GRID`] (the squared key as `||S||^2 / k^2`, the square
/// of `||PO||`, so both live in the normalised wrench space and ties do not depend on the
/// object's scale) and the order is total: the key's cell, then the lowest finger, then the
/// lowest point, so the result does not depend on the chunking or the thread count. (With
/// the squared key, two candidates whose squared indices fall in different cells but whose
/// indices fall in the same one go to the smaller norm, not the lower finger.)
pub(crate) fn best_cell_move<H: Heuristic, F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
    heuristic: &H,
    par: Par,
    grasp: &[usize],
    sum: &Wrench,
    k: f64,
) -> Option<Scored> {
    let table = problem.table;
    let squared = heuristic.increasing_in_po();
    // `||S||^2 / k^2 / TIE_GRID` by one product per point (monotone in `||S||^2`).
    let to_grid = 1.0 / (k * k) / TIE_GRID;
    // Returns the best candidate of `points` for finger `f` with its key's cell in `index`.
    let scan = |f: usize, points: &[u32]| -> Option<Scored> {
        let sg = table.sum(grasp[f]);
        let mut base = *sum;
        sub_into(&mut base, sg);
        let mut best_key = f64::INFINITY;
        let mut best_point: Option<u32> = None;
        for &p in points {
            let pu = p as usize;
            let sp = table.sum(pu);
            let mut v = [0.0; 6];
            for i in 0..6 {
                v[i] = base[i] + sp[i];
            }
            let acc = squared_norm_paired(&v);
            let key = if squared {
                (acc * to_grid).round()
            } else {
                tie_key(heuristic.index(acc.sqrt() / k, None))
            };
            // Ties keep the earlier (lower) point; infinite and NaN keys never win.
            if key.is_nan() || key >= best_key {
                continue;
            }
            if grasp.contains(&pu) || !problem.filter.allows(f, pu) {
                continue;
            }
            best_key = key;
            best_point = Some(p);
        }
        best_point.map(|point| Scored {
            index: best_key,
            finger: f as u32,
            point,
            form_closure: None,
        })
    };
    let n = grasp.len();
    let total: usize = (0..n).map(|f| problem.allowed.mask(f).len()).sum();
    let best = if par == Par::Rayon && total >= PAR_MIN_WORK {
        let tasks: Vec<(usize, &[u32])> = (0..n)
            .flat_map(|f| {
                problem
                    .allowed
                    .mask(f)
                    .points()
                    .chunks(CELL_CHUNK)
                    .map(move |c| (f, c))
            })
            .collect();
        tasks
            .par_iter()
            .map(|&(f, c)| scan(f, c))
            .reduce(|| None, pick)
    } else {
        (0..n).fold(None, |best, f| {
            pick(best, scan(f, problem.allowed.mask(f).points()))
        })
    };
    best.map(|b| {
        // The scan kept the winner's grid cell; its index is recomputed by the accepted
        // move's own arithmetic.
        let po = po_after_move(table, grasp, sum, k, b.finger as usize, b.point as usize);
        Scored {
            index: heuristic.index(po, None),
            ..b
        }
    })
}

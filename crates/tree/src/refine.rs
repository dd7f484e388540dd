//! Refining a node's cells by a separating hyperplane, and the children that satisfy the
//! existence condition (thesis sections 4.2 and 4.3, generalised to any `n`); with a
//! quality floor, also by a direction below it (`crate::quality`).

use std::sync::Arc;

use fcgrasp_math::vec6::{dot, norm};
use fcgrasp_search::heuristic::tie_key;
use fcgrasp_search::PointMask;
use fcgrasp_wrench::{Wrench, WrenchTable};

use crate::quality::MinEpsilon;
use crate::tree::{Cell, TreeStats};

/// Where a point's primitive wrenches lie relative to the separating hyperplane
/// `Y = {w : e.w = 0}` of a local minimum, with tolerance `tau`.
///
/// `pos` means some wrench has `e.w > tau`, `neg` some wrench has `e.w < -tau`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Side {
    /// All wrenches in `e.w < tau` and at least one `< -tau`: `Omega(Y-)`.
    Minus,
    /// All wrenches in `e.w > -tau` and at least one `> tau`: `Omega(Y+)`.
    Plus,
    /// Wrenches strictly on both sides: `Omega(Y0)` (frictional only).
    Both,
    /// Every wrench within `tau` of the hyperplane: neither side.
    On,
}

impl Side {
    /// Does a point of this class supply a wrench strictly on the positive side?
    pub fn has_plus(self) -> bool {
        matches!(self, Side::Plus | Side::Both)
    }

    /// Does a point of this class supply a wrench strictly on the negative side?
    pub fn has_minus(self) -> bool {
        matches!(self, Side::Minus | Side::Both)
    }

    /// The class of a point whose wrenches `ws` have `e.w` in `[lo, hi]`.
    #[inline]
    pub fn classify(ws: &[Wrench], e: &Wrench, tau: f64) -> Side {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for w in ws {
            let d = dot(w, e);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        match (hi > tau, lo < -tau) {
            (true, true) => Side::Both,
            (true, false) => Side::Plus,
            (false, true) => Side::Minus,
            (false, false) => Side::On,
        }
    }
}

/// A part of a refined cell: the points of one class.
#[derive(Debug, Clone)]
pub(crate) struct Part {
    /// The points (shared by every child that draws from this part).
    pub(crate) mask: Arc<PointMask>,
    /// Their class.
    pub(crate) side: Side,
}

/// Splits `cell` into its non-empty classes, in the order Minus, Plus, Both, On.
pub(crate) fn refine_cell(cell: &PointMask, classify: &dyn Fn(usize) -> Side) -> Vec<Part> {
    // Two passes: classify and count, then fill lists of the exact sizes. The cell's
    // points are ascending, so each class's list is too (no sort).
    let sides: Vec<Side> = cell
        .points()
        .iter()
        .map(|&p| classify(p as usize))
        .collect();
    let mut counts = [0usize; 4];
    for &side in &sides {
        counts[side as usize] += 1;
    }
    let mut lists: [Vec<u32>; 4] = counts.map(Vec::with_capacity);
    for (&p, &side) in cell.points().iter().zip(&sides) {
        lists[side as usize].push(p);
    }
    let order = [Side::Minus, Side::Plus, Side::Both, Side::On];
    lists
        .into_iter()
        .zip(order)
        .filter(|(l, _)| !l.is_empty())
        .map(|(l, side)| Part {
            mask: Arc::new(PointMask::from_ascending(cell.universe(), l)),
            side,
        })
        .collect()
}

/// All ways to put `count` fingers into parts with the given capacities (each part at
/// most its capacity), in lexicographic order of the count vectors, largest first part
/// first.
pub(crate) fn compositions(count: usize, capacities: &[usize]) -> Vec<Vec<usize>> {
    fn go(rest: usize, caps: &[usize], cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        match caps.split_first() {
            None => {
                if rest == 0 {
                    out.push(cur.clone());
                }
            }
            Some((&cap, tail)) => {
                let room: usize = tail.iter().sum();
                let hi = rest.min(cap);
                let lo = rest.saturating_sub(room);
                for a in (lo..=hi).rev() {
                    cur.push(a);
                    go(rest - a, tail, cur, out);
                    cur.pop();
                }
            }
        }
    }
    let mut out = Vec::new();
    go(count, capacities, &mut Vec::new(), &mut out);
    out
}

/// The heuristic `h = sum_i (n / c - a_i)^2` of eq. 4.3 over the child's `c` parts with
/// `a_i` fingers each (zeros included), `n = sum a_i`.
pub(crate) fn balance(counts: impl IntoIterator<Item = usize> + Clone) -> f64 {
    let c = counts.clone().into_iter().count();
    let n: usize = counts.clone().into_iter().sum();
    if c == 0 {
        return 0.0;
    }
    let mean = n as f64 / c as f64;
    counts.into_iter().map(|a| (mean - a as f64).powi(2)).sum()
}

/// A node about to be searched.
#[derive(Debug)]
pub(crate) struct Pending {
    pub(crate) cells: Vec<Cell>,
    pub(crate) id: usize,
    pub(crate) depth: usize,
    pub(crate) h: f64,
    pub(crate) parent: Option<usize>,
    /// Every part of the parent's refined cells has a finger here, so the union of this
    /// node's points is the parent's.
    pub(crate) same_union: bool,
}

/// A pending child: one composition index per parent cell.
#[derive(Debug)]
pub(crate) struct ChildSpec {
    pub(crate) h: f64,
    pub(crate) choice: Vec<u32>,
    pub(crate) id: usize,
}

/// An expanded node on the DFS stack: its refined cells and its children, best first.
#[derive(Debug)]
pub(crate) struct Frame {
    pub(crate) id: usize,
    pub(crate) depth: usize,
    /// Per parent cell: its parts and the fingers to share out.
    pub(crate) parts: Vec<(Vec<Part>, Vec<usize>)>,
    /// Per parent cell: the admissible compositions.
    pub(crate) splits: Vec<Vec<Vec<usize>>>,
    pub(crate) children: Vec<ChildSpec>,
    pub(crate) next: usize,
    /// Whether the wrenches of all this node's points positively span R^6, once known
    /// (tested at this node, or by its first child with the same union).
    pub(crate) union_spans: Option<bool>,
    /// Whether the union test of a quality floor left this node's points open (found no
    /// direction below the floor), once known, as for `union_spans`.
    pub(crate) union_may_reach: Option<bool>,
}

/// What refines a node's cells.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Split<'a> {
    /// A local minimum's separating hyperplane `e` (eq. 4.1, in the closure table's
    /// wrenches). With a quality goal the points are classified in the quality
    /// convention's wrenches against the unit `e`, with the goal's threshold as the sides'
    /// tolerance: a grasp that counts has wrenches beyond it on both sides.
    Separating {
        /// The hyperplane's normal.
        e: Wrench,
        /// The quality floor, if any.
        goal: Option<MinEpsilon<'a>>,
    },
    /// A unit direction below the goal's threshold at a form-closure grasp: the children
    /// need one finger on a point whose support value in it exceeds the threshold.
    Quality {
        /// The direction.
        direction: Wrench,
        /// The quality floor.
        goal: MinEpsilon<'a>,
    },
}

/// Refines every cell of a node by `split`, made at the node's search's last `grasp`, and
/// lists the children that satisfy the existence condition, best (smallest `h`) first.
#[allow(clippy::too_many_arguments)]
pub(crate) fn refine(
    cells: Vec<Cell>,
    split: Split<'_>,
    grasp: &[usize],
    table: &WrenchTable,
    base_tolerance: f64,
    id: usize,
    depth: usize,
    next_id: &mut usize,
    stats: &mut TreeStats,
) -> Frame {
    // Every wrench of the grasp has e.w <= its certificate's tolerance; raising tau to the
    // largest of them puts every point of that grasp off the positive side, so no child
    // contains it (termination). Below a quality direction, every wrench of the grasp is
    // at most its epsilon, below the threshold.
    let unit = |e: &Wrench| {
        let len = norm(e);
        (len > 0.0 && len.is_finite()).then(|| e.map(|x| x / len))
    };
    let (classify, need_minus): (Box<dyn Fn(usize) -> Side + '_>, bool) = match split {
        Split::Separating {
            e,
            goal: Some(goal),
        } if unit(&e).is_some() => {
            let u = unit(&e).unwrap_or(e);
            let tau = raised_tolerance(base_tolerance, grasp, |p| goal.table.point(p), &u);
            stats.max_tolerance = stats.max_tolerance.max(tau);
            let t = tau.max(goal.threshold());
            (
                Box::new(move |p| Side::classify(goal.table.point(p), &u, t)),
                true,
            )
        }
        Split::Separating { e, .. } => {
            let tau = raised_tolerance(base_tolerance, grasp, |p| table.point(p), &e);
            stats.max_tolerance = stats.max_tolerance.max(tau);
            (
                Box::new(move |p| Side::classify(table.point(p), &e, tau)),
                true,
            )
        }
        Split::Quality { direction, goal } => {
            let t = goal.threshold();
            (
                Box::new(move |p| {
                    let up = goal.table.point(p).iter().any(|w| dot(w, &direction) > t);
                    if up {
                        Side::Plus
                    } else {
                        Side::On
                    }
                }),
                false,
            )
        }
    };
    let parts: Vec<(Vec<Part>, Vec<usize>)> = cells
        .into_iter()
        .map(|c| (refine_cell(&c.mask, &*classify), c.fingers))
        .collect();
    let splits: Vec<Vec<Vec<usize>>> = parts
        .iter()
        .map(|(ps, fs)| {
            compositions(
                fs.len(),
                &ps.iter().map(|p| p.mask.len()).collect::<Vec<_>>(),
            )
        })
        .collect();
    let mut children = Vec::new();
    if splits.iter().all(|s| !s.is_empty()) {
        let mut choice = vec![0u32; splits.len()];
        'product: loop {
            // The existence condition: some finger supplies a wrench strictly on each side
            // (on the positive side only, for a quality direction).
            let (mut plus, mut minus) = (false, false);
            let mut counts = Vec::new();
            for (c, (ps, _)) in parts.iter().enumerate() {
                let split = &splits[c][choice[c] as usize];
                for (part, &a) in ps.iter().zip(split) {
                    counts.push(a);
                    if a > 0 {
                        plus |= part.side.has_plus();
                        minus |= part.side.has_minus();
                    }
                }
            }
            if plus && (minus || !need_minus) {
                children.push(ChildSpec {
                    h: balance(counts.iter().copied()),
                    choice: choice.clone(),
                    id: 0,
                });
            }
            // Next element of the product (odometer, last cell fastest).
            for c in (0..choice.len()).rev() {
                choice[c] += 1;
                if (choice[c] as usize) < splits[c].len() {
                    continue 'product;
                }
                choice[c] = 0;
            }
            break;
        }
    }
    // Best first: smallest h on the tie grid; ties keep enumeration order (stable sort).
    children.sort_by(|a, b| tie_key(a.h).total_cmp(&tie_key(b.h)));
    for c in &mut children {
        c.id = *next_id;
        *next_id += 1;
    }
    Frame {
        id,
        depth,
        parts,
        splits,
        children,
        next: 0,
        union_spans: None,
        union_may_reach: None,
    }
}

/// The side tolerance that puts every point of `grasp` off the positive side of `e`: the
/// largest `e.w` over its wrenches, at least `base`.
fn raised_tolerance<'t>(
    base: f64,
    grasp: &[usize],
    wrenches: impl Fn(usize) -> &'t [Wrench],
    e: &Wrench,
) -> f64 {
    let mut tau = base;
    for &g in grasp {
        for w in wrenches(g) {
            tau = tau.max(dot(w, e));
        }
    }
    tau
}

/// Pops the next child to visit (depth first), building its cells.
pub(crate) fn next_child(stack: &mut Vec<Frame>) -> Option<Pending> {
    loop {
        let frame = stack.last_mut()?;
        if frame.next >= frame.children.len() {
            stack.pop();
            continue;
        }
        let spec = &frame.children[frame.next];
        frame.next += 1;
        let mut cells = Vec::new();
        let mut same_union = true;
        for (c, (ps, fingers)) in frame.parts.iter().enumerate() {
            let split = &frame.splits[c][spec.choice[c] as usize];
            let mut it = fingers.iter().copied();
            for (part, &a) in ps.iter().zip(split) {
                same_union &= a > 0;
                if a > 0 {
                    cells.push(Cell {
                        mask: part.mask.clone(),
                        fingers: it.by_ref().take(a).collect(),
                    });
                }
            }
        }
        return Some(Pending {
            cells,
            id: spec.id,
            depth: frame.depth + 1,
            h: spec.h,
            parent: Some(frame.id),
            same_union,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compositions_respect_capacities() {
        assert_eq!(compositions(2, &[1, 5]), vec![vec![1, 1], vec![0, 2]]);
        assert_eq!(compositions(3, &[1, 1]), Vec::<Vec<usize>>::new());
        assert_eq!(compositions(7, &[10, 10]).len(), 8);
        assert_eq!(compositions(3, &[5, 5, 5]).len(), 10);
    }

    #[test]
    fn balance_matches_eq_4_3() {
        // (3, 4) of 7 over 2 cells: (3.5-3)^2 + (3.5-4)^2 = 0.5.
        assert!((balance([3, 4]) - 0.5).abs() < 1e-12);
        assert_eq!(balance([1, 1, 1]), 0.0);
        assert!((balance([2, 1, 0]) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn classify_sides() {
        let e = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let w = |x: f64| [x, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(Side::classify(&[w(-1.0)], &e, 1e-9), Side::Minus);
        assert_eq!(Side::classify(&[w(1.0)], &e, 1e-9), Side::Plus);
        assert_eq!(Side::classify(&[w(1.0), w(-1.0)], &e, 1e-9), Side::Both);
        assert_eq!(Side::classify(&[w(1e-12), w(0.0)], &e, 1e-9), Side::On);
        assert_eq!(Side::classify(&[w(1e-12), w(-1.0)], &e, 1e-9), Side::Minus);
    }
}

//! The exhaustive baseline: every grasp, tested.
//!
//! Users run their own property tests against it, so it is public and as plain as it can
//! be: it enumerates every `n`-subset of the allowed points (when the filter is finger
//! independent) or every ordered assignment of distinct feasible points to fingers
//! (otherwise), in lexicographic order, and runs the closure test on each.

use fcgrasp_closure::{ClosureError, ClosureOptions, ClosureTester, Verdict, Wrench};
use fcgrasp_lp::LpSolver;
use fcgrasp_search::filter::allows_grasp;
use fcgrasp_search::{FeasibilityFilter, Par};
use fcgrasp_wrench::WrenchTable;
use rayon::prelude::*;

/// Options of [`exhaustive`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExhaustiveOptions {
    /// Count every form-closure grasp instead of stopping at the first.
    pub count_all: bool,
    /// Sequential or rayon (over the first finger's point).
    pub par: Par,
    /// Options of the closure test.
    pub closure: ClosureOptions,
}

/// The result of [`exhaustive`].
#[derive(Debug, Clone, PartialEq)]
pub struct ExhaustiveResult {
    /// The lexicographically first form-closure grasp and its verdict, if any.
    pub first: Option<(Vec<usize>, Verdict)>,
    /// Grasps tested in enumeration order up to and including the first form-closure one
    /// (all of them when there is none, or with `count_all`). Deterministic: parallel
    /// workers may have tested a few more.
    pub grasps_tested: u64,
    /// With `count_all`: the number of form-closure grasps.
    pub form_closure_count: Option<u64>,
}

/// What one first-finger branch found.
#[derive(Debug, Default)]
struct Branch {
    tested: u64,
    first: Option<Vec<usize>>,
    count: u64,
}

/// The number of grasps [`exhaustive`] enumerates before any whole-grasp filter, saturating
/// at `u64::MAX`: `C(a, fingers)` with interchangeable fingers (a finger-independent filter
/// allowing `a` of the `n` points), else the product over fingers of each finger's allowed
/// point count (an upper bound on the ordered assignments of distinct points).
pub fn search_space<F: FeasibilityFilter + ?Sized>(n: usize, fingers: usize, filter: &F) -> u64 {
    if filter.is_finger_independent() {
        let allowed = (0..n).filter(|&q| filter.allows(0, q)).count();
        binomial(allowed as u64, fingers as u64)
    } else {
        (0..fingers)
            .map(|f| (0..n).filter(|&q| filter.allows(f, q)).count() as u64)
            .fold(1u64, u64::saturating_mul)
    }
}

/// `C(n, k)`, saturating at `u64::MAX`.
pub fn binomial(n: u64, k: u64) -> u64 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut acc: u128 = 1;
    for i in 0..k {
        // acc = C(n, i); C(n, i) (n - i) is divisible by i + 1, and the product fits u128.
        acc = acc * u128::from(n - i) / u128::from(i + 1);
        if acc > u128::from(u64::MAX) {
            return u64::MAX;
        }
    }
    u64::try_from(acc).unwrap_or(u64::MAX)
}

/// Tests every grasp of `fingers` distinct points of a `table.len()`-point object that the
/// filter allows (see the module docs for the order).
pub fn exhaustive<S, F>(
    solver: &S,
    table: &WrenchTable,
    fingers: usize,
    filter: &F,
    options: &ExhaustiveOptions,
) -> Result<ExhaustiveResult, ClosureError>
where
    S: LpSolver + Clone,
    F: FeasibilityFilter + ?Sized,
{
    let n = table.len();
    let independent = filter.is_finger_independent();
    let allowed: Vec<Vec<usize>> = (0..fingers)
        .map(|f| {
            (0..n)
                .filter(|&p| filter.allows(if independent { 0 } else { f }, p))
                .collect()
        })
        .collect();
    if fingers == 0 || allowed.iter().any(|a| a.is_empty()) {
        return Ok(ExhaustiveResult {
            first: None,
            grasps_tested: 0,
            form_closure_count: options.count_all.then_some(0),
        });
    }
    let firsts = allowed[0].clone();
    let make = || {
        (
            ClosureTester::with_options(solver.clone(), options.closure),
            Vec::new(),
            Vec::new(),
        )
    };
    let branch = |state: &mut (ClosureTester<S>, Vec<Wrench>, Vec<usize>),
                  a: usize|
     -> Result<Branch, ClosureError> {
        let (tester, wrenches, grasp) = state;
        let mut out = Branch::default();
        grasp.clear();
        grasp.push(a);
        enumerate(
            filter,
            &allowed,
            independent,
            grasp,
            &mut |g: &[usize]| {
                table.gather(g, wrenches);
                let fc = tester.summary(wrenches)?.form_closure;
                out.tested += 1;
                if fc {
                    out.count += 1;
                    if out.first.is_none() {
                        out.first = Some(g.to_vec());
                    }
                    return Ok(!options.count_all);
                }
                Ok(false)
            },
        )?;
        Ok(out)
    };
    let chunk = match options.par {
        Par::Seq => 1,
        Par::Rayon => 4 * rayon::current_num_threads().max(1),
    };
    let mut tested = 0u64;
    let mut count = 0u64;
    let mut first = None;
    for block in firsts.chunks(chunk) {
        let results: Vec<Result<Branch, ClosureError>> = match options.par {
            Par::Seq => {
                let mut state = make();
                block.iter().map(|&a| branch(&mut state, a)).collect()
            }
            Par::Rayon => block
                .par_iter()
                .map_init(make, |st, &a| branch(st, a))
                .collect(),
        };
        for r in results {
            let b = r?;
            if first.is_some() && !options.count_all {
                break;
            }
            tested += b.tested;
            count += b.count;
            if first.is_none() {
                first = b.first;
            }
        }
        if first.is_some() && !options.count_all {
            break;
        }
    }
    let first = match first {
        Some(g) => {
            let mut tester = ClosureTester::with_options(solver.clone(), options.closure);
            let v = tester.test_grasp(table, &g)?;
            Some((g, v))
        }
        None => None,
    };
    Ok(ExhaustiveResult {
        first,
        grasps_tested: tested,
        form_closure_count: options.count_all.then_some(count),
    })
}

/// Extends `grasp` (its first entries fixed) in lexicographic order, calling `visit` on
/// each complete grasp; `visit` returns `true` to stop.
fn enumerate<F: FeasibilityFilter + ?Sized>(
    filter: &F,
    allowed: &[Vec<usize>],
    independent: bool,
    grasp: &mut Vec<usize>,
    visit: &mut dyn FnMut(&[usize]) -> Result<bool, ClosureError>,
) -> Result<bool, ClosureError> {
    let f = grasp.len();
    if f == allowed.len() {
        if allows_grasp(filter, grasp) {
            return visit(grasp);
        }
        return Ok(false);
    }
    let list = &allowed[f];
    // Subsets: strictly increasing indices; assignments: any distinct points.
    let start = if independent {
        list.partition_point(|&p| p <= grasp[f - 1])
    } else {
        0
    };
    for &p in &list[start..] {
        if !independent && grasp.contains(&p) {
            continue;
        }
        grasp.push(p);
        let stop = enumerate(filter, allowed, independent, grasp, visit)?;
        grasp.pop();
        if stop {
            return Ok(true);
        }
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fcgrasp_search::NoFilter;

    #[test]
    fn binomials_and_search_spaces() {
        for (n, k, want) in [
            (5, 0, 1),
            (5, 2, 10),
            (14, 7, 3432),
            (3, 4, 0),
            (800, 7, 40_529_210_272_690_400),
        ] {
            assert_eq!(binomial(n, k), want, "C({n}, {k})");
        }
        assert_eq!(binomial(10_000, 100), u64::MAX);
        assert_eq!(search_space(14, 7, &NoFilter), 3432);
    }
}

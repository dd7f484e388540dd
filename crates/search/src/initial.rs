//! Initial grasps: the checks of a problem and of a given grasp, seeded random draws, and
//! the exact bipartite matching that finds a grasp when the draws do not.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::filter::{allows_grasp, FeasibilityFilter};
use crate::options::{Problem, SearchError};

/// Checks that the problem has fingers and that its allowed sets and wrench table are over
/// the object's points.
pub(crate) fn check_problem<F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
) -> Result<(), SearchError> {
    let n = problem.allowed.fingers();
    if n == 0 {
        return Err(SearchError::NoFingers);
    }
    let expected = problem.set.len();
    for f in 0..n {
        let found = problem.allowed.mask(f).universe();
        if found != expected {
            return Err(SearchError::UniverseMismatch { expected, found });
        }
    }
    if problem.table.len() != expected {
        return Err(SearchError::UniverseMismatch {
            expected,
            found: problem.table.len(),
        });
    }
    Ok(())
}

/// Checks that `grasp` names at least one point, each one of the `points` points of the
/// object (in range), none twice: the part of a grasp's validity that needs no problem.
/// [`check_grasp`] and the umbrella's `Checker` both start here.
pub fn check_points(grasp: &[usize], points: usize) -> Result<(), SearchError> {
    let bad = |reason: String| Err(SearchError::InvalidGrasp { reason });
    if grasp.is_empty() {
        return bad("a grasp needs at least one point".into());
    }
    for (f, &p) in grasp.iter().enumerate() {
        if p >= points {
            return bad(format!(
                "point {p} (finger {f}) is out of range: the object has {points} points (0 to {})",
                points.saturating_sub(1)
            ));
        }
        if let Some(g) = grasp[..f].iter().position(|&q| q == p) {
            return bad(format!("point {p} is repeated (fingers {g} and {f})"));
        }
    }
    Ok(())
}

/// Checks that `grasp` has one distinct, allowed, feasible point per finger.
pub fn check_grasp<F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
    grasp: &[usize],
) -> Result<(), SearchError> {
    let n = problem.allowed.fingers();
    let bad = |reason: String| Err(SearchError::InvalidGrasp { reason });
    if grasp.len() != n {
        return bad(format!("{} points for {n} fingers", grasp.len()));
    }
    check_points(grasp, problem.set.len())?;
    for (f, &p) in grasp.iter().enumerate() {
        if !problem.allowed.mask(f).contains(p) {
            return bad(format!(
                "finger {f} may not take point {p} (outside its cell)"
            ));
        }
        if !problem.filter.allows(f, p) {
            return bad(format!(
                "finger {f} cannot take point {p} (the filter rejects it)"
            ));
        }
    }
    if !allows_grasp(problem.filter, grasp) {
        return bad("the filter rejects the grasp as a whole".into());
    }
    Ok(())
}

/// A seeded random grasp meeting the allowed sets and the filter.
///
/// Draws up to `attempts` random grasps (each finger a random allowed point, up to
/// [`DRAWS_PER_FINGER`] tries), then falls back to an exact bipartite matching of fingers to
/// their feasible points (in a seeded random order), which finds a grasp whenever one
/// exists for a per-finger filter. The error therefore means "none exists" for per-finger
/// filters, and "none found" when the filter also checks whole grasps.
pub fn initial_grasp<F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
    attempts: usize,
    seed: u64,
) -> Result<Vec<usize>, SearchError> {
    check_problem(problem)?;
    let n = problem.allowed.fingers();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for f in 0..n {
        if problem.allowed.mask(f).is_empty() {
            return Err(SearchError::NoFeasibleGrasp {
                reason: format!("finger {f} has no allowed point"),
            });
        }
    }
    let mut grasp = Vec::with_capacity(n);
    'attempt: for _ in 0..attempts {
        grasp.clear();
        for f in 0..n {
            let pts = problem.allowed.mask(f).points();
            let mut found = None;
            for _ in 0..DRAWS_PER_FINGER {
                let p = pts[rng.random_range(0..pts.len())] as usize;
                if !grasp.contains(&p) && problem.filter.allows(f, p) {
                    found = Some(p);
                    break;
                }
            }
            match found {
                Some(p) => grasp.push(p),
                None => continue 'attempt,
            }
        }
        if allows_grasp(problem.filter, &grasp) {
            return Ok(grasp);
        }
    }
    // Exact fallback: Kuhn's augmenting paths over the feasible points.
    let options: Vec<Vec<usize>> = (0..n)
        .map(|f| {
            let mut v: Vec<usize> = problem
                .allowed
                .mask(f)
                .points()
                .iter()
                .map(|&p| p as usize)
                .filter(|&p| problem.filter.allows(f, p))
                .collect();
            shuffle(&mut v, &mut rng);
            v
        })
        .collect();
    for (f, o) in options.iter().enumerate() {
        if o.is_empty() {
            return Err(SearchError::NoFeasibleGrasp {
                reason: format!("no point is feasible for finger {f}"),
            });
        }
    }
    let Some(grasp) = matching(&options, problem.set.len()) else {
        return Err(SearchError::NoFeasibleGrasp {
            reason: "the fingers' feasible points admit no assignment of distinct points".into(),
        });
    };
    if allows_grasp(problem.filter, &grasp) {
        Ok(grasp)
    } else {
        Err(SearchError::NoFeasibleGrasp {
            reason: format!("{attempts} random grasps and a matching were all rejected by the whole-grasp filter"),
        })
    }
}

/// Random draws per finger and attempt in [`initial_grasp`].
pub const DRAWS_PER_FINGER: usize = 64;

fn shuffle(v: &mut [usize], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

/// A perfect matching of fingers to distinct points (`options[f]` lists finger `f`'s), or
/// None: Kuhn's augmenting paths (recursion depth at most the number of fingers).
fn matching(options: &[Vec<usize>], universe: usize) -> Option<Vec<usize>> {
    fn augment(
        f: usize,
        options: &[Vec<usize>],
        owner: &mut [usize],
        visited: &mut [bool],
    ) -> bool {
        for &p in &options[f] {
            if visited[p] {
                continue;
            }
            visited[p] = true;
            if owner[p] == usize::MAX || augment(owner[p], options, owner, visited) {
                owner[p] = f;
                return true;
            }
        }
        false
    }
    let mut owner = vec![usize::MAX; universe];
    let mut visited = vec![false; universe];
    for f in 0..options.len() {
        visited.iter_mut().for_each(|v| *v = false);
        if !augment(f, options, &mut owner, &mut visited) {
            return None;
        }
    }
    let mut assigned = vec![usize::MAX; options.len()];
    for (p, &f) in owner.iter().enumerate() {
        if f != usize::MAX {
            assigned[f] = p;
        }
    }
    Some(assigned)
}

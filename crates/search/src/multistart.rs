//! K seeded starts of the local search.

use fcgrasp_lp::LpSolver;
use rayon::prelude::*;

use crate::filter::FeasibilityFilter;
use crate::heuristic::Heuristic;
use crate::local::{LocalSearch, Par, Problem, SearchError, SearchOptions, SearchResult, Status};

/// The seed of start `i` of a multi-start search seeded with `seed` (SplitMix64 of both, so
/// neighbouring seeds give unrelated starts).
pub fn start_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The outcome of [`multi_start`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultiStartResult {
    /// The chosen start: the lowest-numbered one that reached form-closure, else the one
    /// with the smallest final index (lowest number on ties).
    pub best: SearchResult,
    /// Which start it was.
    pub start: usize,
    /// Moves made over all starts that ran.
    pub iterations: usize,
    /// Closure tests over all starts that ran.
    pub fc_tests: usize,
}

/// Runs `starts` seeded local searches (start `i` uses [`start_seed`]`(seed, i)`), in
/// parallel with `par == Par::Rayon` (each start sequential inside), and returns the
/// deterministic choice described in [`MultiStartResult::best`].
pub fn multi_start<S, H, F>(
    solver: &S,
    problem: &Problem<'_, F>,
    heuristic: &H,
    options: &SearchOptions,
    seed: u64,
    starts: usize,
) -> Result<MultiStartResult, SearchError>
where
    S: LpSolver + Clone,
    H: Heuristic,
    F: FeasibilityFilter + ?Sized,
{
    let starts = starts.max(1);
    let inner = SearchOptions {
        par: Par::Seq,
        ..*options
    };
    // Start 0 always runs (it stops at the deadline itself); later starts are skipped once
    // the deadline has passed, and the result then says the time ran out.
    let run = |i: usize| -> Option<Result<SearchResult, SearchError>> {
        if i > 0 && options.should_stop() {
            return None;
        }
        let mut search = LocalSearch::new(solver.clone(), options.closure);
        Some(search.run(problem, heuristic, &inner, start_seed(seed, i)))
    };
    let results: Vec<Option<Result<SearchResult, SearchError>>> = match options.par {
        Par::Seq => {
            let mut out = Vec::new();
            for i in 0..starts {
                let r = run(i);
                let stop = match &r {
                    None => true,
                    Some(Ok(r)) => r.status == Status::FormClosure,
                    Some(Err(_)) => true,
                };
                out.push(r);
                if stop {
                    break;
                }
            }
            out
        }
        Par::Rayon => (0..starts).into_par_iter().map(run).collect(),
    };
    // Walk the starts in order; the counts cover the starts up to the chosen one when it is
    // form-closure (what a sequential run executes), so they do not depend on `par`.
    let mut iterations = 0;
    let mut fc_tests = 0;
    let mut timed_out = false;
    let mut chosen: Option<(usize, SearchResult)> = None;
    for (i, r) in results.into_iter().enumerate() {
        let Some(r) = r else {
            timed_out = true;
            continue;
        };
        let r = r?;
        iterations += r.iterations;
        fc_tests += r.fc_tests;
        timed_out |= r.status == Status::TimeLimit;
        let fc = r.status == Status::FormClosure;
        let better = match &chosen {
            None => true,
            Some((_, c)) => fc || r.index < c.index,
        };
        if better {
            chosen = Some((i, r));
        }
        if fc {
            break;
        }
    }
    let (start, mut best) = chosen.ok_or(SearchError::NoFingers)?;
    if timed_out && best.status != Status::FormClosure {
        best.status = Status::TimeLimit;
    }
    Ok(MultiStartResult {
        best,
        start,
        iterations,
        fc_tests,
    })
}

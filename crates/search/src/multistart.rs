//! K seeded starts of the local search.

use fcgrasp_lp::LpSolver;
use rayon::prelude::*;

use crate::filter::FeasibilityFilter;
use crate::heuristic::{tie_key, Heuristic};
use crate::local::{LocalSearch, Par, Problem, SearchError, SearchOptions, SearchResult, Status};

pub use crate::seed::start_seed;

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
    let first = || -> Result<SearchResult, SearchError> {
        let mut search = LocalSearch::new(solver.clone(), options.closure);
        search.run(problem, heuristic, &inner, start_seed(seed, 0))
    };
    let run = |i: usize| -> Option<Result<SearchResult, SearchError>> {
        if options.should_stop() {
            return None;
        }
        let mut search = LocalSearch::new(solver.clone(), options.closure);
        Some(search.run(problem, heuristic, &inner, start_seed(seed, i)))
    };
    let (first, rest): (_, Vec<Option<Result<SearchResult, SearchError>>>) = match options.par {
        Par::Seq => {
            let first = first();
            let mut out = Vec::new();
            if matches!(&first, Ok(r) if r.status != Status::FormClosure) {
                for i in 1..starts {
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
            }
            (first, out)
        }
        Par::Rayon => rayon::join(first, || (1..starts).into_par_iter().map(run).collect()),
    };
    // Walk the starts in order; the counts cover the starts up to the chosen one when it is
    // form-closure (what a sequential run executes), so they do not depend on `par`.
    let first = first?;
    let mut iterations = first.iterations;
    let mut fc_tests = first.fc_tests;
    let mut timed_out = first.status == Status::TimeLimit;
    let mut fc = first.status == Status::FormClosure;
    let (mut start, mut best) = (0, first);
    for (i, r) in rest.into_iter().enumerate() {
        if fc {
            break;
        }
        let Some(r) = r else {
            timed_out = true;
            continue;
        };
        let r = r?;
        iterations += r.iterations;
        fc_tests += r.fc_tests;
        timed_out |= r.status == Status::TimeLimit;
        fc = r.status == Status::FormClosure;
        if fc || tie_key(r.index) < tie_key(best.index) {
            (start, best) = (i + 1, r);
        }
    }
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

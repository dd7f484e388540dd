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
    let first = || -> Option<Result<SearchResult, SearchError>> {
        let mut search = LocalSearch::new(solver.clone(), options.closure);
        Some(search.run(problem, heuristic, &inner, start_seed(seed, 0)))
    };
    let run = |i: usize| -> Option<Result<SearchResult, SearchError>> {
        if options.should_stop() {
            return None;
        }
        let mut search = LocalSearch::new(solver.clone(), options.closure);
        Some(search.run(problem, heuristic, &inner, start_seed(seed, i)))
    };
    // The starts are summarised in order as they finish (`Tally::then`), so memory stays
    // bounded whatever `starts` is: collecting every start's result held each one's
    // verdict and trace, gigabytes for tens of millions of starts.
    let tally = match options.par {
        Par::Seq => {
            let mut tally = Tally::of(0, first());
            for i in 1..starts {
                if !matches!(&tally, Ok(t) if !t.fc && !t.stopped) {
                    break;
                }
                tally = Tally::then(tally, Tally::of(i, run(i)));
            }
            tally
        }
        Par::Rayon => {
            let (first, rest) = rayon::join(
                || Tally::of(0, first()),
                || {
                    (1..starts)
                        .into_par_iter()
                        .map(|i| Tally::of(i, run(i)))
                        .reduce(|| Ok(Tally::default()), Tally::then)
                },
            );
            Tally::then(first, rest)
        }
    };
    let Tally {
        iterations,
        fc_tests,
        timed_out,
        best,
        ..
    } = tally?;
    let Some((start, mut best)) = best else {
        // Start 0 always runs, and `then` never drops a chosen start.
        unreachable!("start 0 always runs")
    };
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

/// Starts summarised in order, as the in-order walk over their results sees them: the counts
/// and the time-out of the starts up to the first form-closure one (all of them without
/// one), and the chosen start so far (the first form-closure one, else the smallest final
/// index, the earliest on ties). `then` is associative with `Tally::default()` as its
/// identity, so a parallel reduction in index order gives the sequential walk's answer.
#[derive(Debug, Default)]
struct Tally {
    iterations: usize,
    fc_tests: usize,
    /// A start skipped at the deadline, or one that ended at it.
    timed_out: bool,
    /// A start was skipped at the deadline (a sequential walk stops there).
    stopped: bool,
    /// The chosen start reached form-closure (nothing after it counts).
    fc: bool,
    best: Option<(usize, SearchResult)>,
}

impl Tally {
    /// Start `i`: its result, or `None` when it was skipped at the deadline.
    fn of(i: usize, r: Option<Result<SearchResult, SearchError>>) -> Result<Tally, SearchError> {
        Ok(match r {
            None => Tally {
                timed_out: true,
                stopped: true,
                ..Tally::default()
            },
            Some(r) => {
                let r = r?;
                Tally {
                    iterations: r.iterations,
                    fc_tests: r.fc_tests,
                    timed_out: r.status == Status::TimeLimit,
                    stopped: false,
                    fc: r.status == Status::FormClosure,
                    best: Some((i, r)),
                }
            }
        })
    }

    /// `earlier` followed by `later`.
    fn then(
        earlier: Result<Tally, SearchError>,
        later: Result<Tally, SearchError>,
    ) -> Result<Tally, SearchError> {
        let earlier = earlier?;
        if earlier.fc {
            return Ok(earlier);
        }
        let later = later?;
        let best = match (earlier.best, later.best) {
            (None, b) | (b, None) => b,
            (Some(a), Some(b)) => {
                if later.fc || tie_key(b.1.index) < tie_key(a.1.index) {
                    Some(b)
                } else {
                    Some(a)
                }
            }
        };
        Ok(Tally {
            iterations: earlier.iterations + later.iterations,
            fc_tests: earlier.fc_tests + later.fc_tests,
            timed_out: earlier.timed_out | later.timed_out,
            stopped: earlier.stopped | later.stopped,
            fc: later.fc,
            best,
        })
    }
}

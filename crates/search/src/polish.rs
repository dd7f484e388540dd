//! Improving a form-closure grasp's quality: local search on an epsilon.
//!
//! The first form-closure grasp a search finds usually has a tiny margin (docs/quality.md).
//! From it, each step moves one finger to a candidate point that increases the chosen
//! epsilon by a whole cell of the [`TIE_GRID`]: by default the first one found, trying the
//! candidates in decreasing order of their bound ([`Step::First`]), or the one that
//! increases it most ([`Step::Steepest`]). The search stops when no single-finger move
//! increases it by a whole cell (2^-30, in the normalised wrench space): a locally
//! epsilon-optimal grasp. Epsilons in one cell are ties, won by the lowest finger, then
//! the lowest point, so the same object at another scale takes the same moves. Every grasp it passes
//! through is form-closure (its epsilon is positive). The candidates
//! ([`PolishOptions::neighborhood`]) are each finger's graph neighbours (`graph`), every
//! allowed point of its cell (`cell`), or by default (`auto`) the graph neighbours, and
//! the rest of the cell only when no neighbour improves: the search then ends at a grasp
//! that no move to any point of the cell improves, at a fraction of `cell`'s cost (most
//! steps screen a few neighbours instead of every point), though not always at the same
//! local optimum (docs/quality.md measures both).
//!
//! Most candidates are rejected without computing their epsilon (Pokorny and Kragic's
//! early rejection, made exact): for any unit `u`, the epsilon of a grasp is at most its
//! support value `h(u)`, and after moving finger `f` to point `p` that value is
//! `max(H_{-f}(u), s_p(u))` for L1 (`H_{-f}(u) + max(0, s_p(u))` for L-infinity), with
//! `H_{-f}` the other fingers' support and `s_p(u) = max_j u.w_pj`. The directions `u` are
//! the normals of the current grasp's [`SCREEN_DIRECTIONS`] nearest facets, where the
//! support values are smallest. Candidates whose bound cannot beat the current epsilon are
//! dropped; the others are evaluated in decreasing order of their bound, until one improves
//! ([`Step::First`]) or, for [`Step::Steepest`], until the bound falls below the best found
//! (branch and bound: the same answer as evaluating every candidate).
//!
//! The wrenches are the quality convention's (`fcgrasp_quality::contact_wrenches`), not
//! the closure table's normalised ones.

use std::collections::BinaryHeap;
use std::time::Instant;

use fcgrasp_geometry::PointSet;
use fcgrasp_quality::{
    epsilon_l1_reaching, epsilon_l1_with_planes, epsilon_linf_reaching, epsilon_linf_with_planes,
    Plane, Reaching,
};
use fcgrasp_wrench::Wrench;
use rayon::prelude::*;

use crate::allowed::AllowedSets;
use crate::filter::FeasibilityFilter;
use crate::heuristic::{tie_key, TIE_GRID};
use crate::options::{Cancel, Neighborhood, Par, SearchError};
use crate::quality_table::support;
pub use crate::quality_table::{QualityTable, CIRCLE_BOUND_EDGES};

/// What a plan optimises once it has a form-closure grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objective {
    /// The first form-closure grasp, as the thesis's algorithm returns it.
    First,
    /// The Ferrari-Canny L1 epsilon (the default).
    #[default]
    EpsilonL1,
    /// The L-infinity epsilon.
    EpsilonLinf,
}

impl Objective {
    /// The lower-case name (`first`, `epsilon-l1`, `epsilon-linf`), as
    /// [`FromStr`](std::str::FromStr) reads it.
    pub fn name(self) -> &'static str {
        match self {
            Objective::First => "first",
            Objective::EpsilonL1 => "epsilon-l1",
            Objective::EpsilonLinf => "epsilon-linf",
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "first" => Ok(Objective::First),
            "epsilon-l1" => Ok(Objective::EpsilonL1),
            "epsilon-linf" => Ok(Objective::EpsilonLinf),
            other => Err(format!(
                "unknown objective {other:?}: expected first, epsilon-l1 or epsilon-linf"
            )),
        }
    }
}

/// The facet normals of the current grasp that screen the candidates: this many, nearest
/// the origin first.
pub const SCREEN_DIRECTIONS: usize = 24;

/// The default of [`PolishOptions::max_moves`].
pub const DEFAULT_MAX_MOVES: usize = 1000;

/// Screening work (candidates x directions x wrenches per point) above which [`Par::Rayon`]
/// screens in parallel.
const PAR_SCREEN_WORK: usize = 1 << 16;

/// Which improving move a step of [`polish`] makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Step {
    /// The first candidate that raises the epsilon by a whole tie cell, trying them in
    /// decreasing order of their bound (the default). Measured with `cargo xtask bench
    /// robust` (docs/performance.md section 10, one run each at 064f72e): against
    /// `Steepest`, the p99 of the whole default plan fell from 66.1 to 37.6 ms (built-in),
    /// 54.7 to 46.7 ms (YCB) and 32.8 to 19.7 ms (degenerate), and rose from 19.7 to
    /// 26.3 ms (rare); the median final epsilon rose on three families of four (0.0618 to
    /// 0.0666, 0.0750 to 0.0778, 0.0799 to 0.0805; rare 0.0169 to 0.0164), and the
    /// ellipsoid reached 0.03 in 20 seeds of 20 instead of 19. Most exact epsilons of a
    /// steepest step are of candidates that lose, and proving a loser below the best
    /// costs about half a full evaluation.
    #[default]
    First,
    /// The candidate that raises the epsilon most (branch and bound over the bounds: the
    /// same move as evaluating every candidate).
    Steepest,
}

/// Options of [`polish`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolishOptions {
    /// The epsilon to increase ([`Objective::First`] makes no moves).
    pub objective: Objective,
    /// The candidates of a finger: its graph neighbours (`Graph`), every allowed point of
    /// its cell (`Cell`), or the neighbours and, when none improves, the rest of the cell
    /// (`Auto`, the default).
    pub neighborhood: Neighborhood,
    /// The most moves.
    pub max_moves: usize,
    /// Which improving move each step makes.
    pub step: Step,
    /// Sequential or rayon (for the screening; results do not depend on it).
    pub par: Par,
    /// Stop at the first step that starts after this.
    pub deadline: Option<Instant>,
    /// Stop as at the deadline once this flag is set.
    pub cancel: Option<Cancel>,
    /// Stop as soon as the epsilon reaches this value ([`PolishStatus::Reached`]): a search
    /// for any grasp of at least this quality (`--min-epsilon`) needs no more.
    pub target: Option<f64>,
}

impl Default for PolishOptions {
    fn default() -> Self {
        PolishOptions {
            objective: Objective::EpsilonL1,
            neighborhood: Neighborhood::Auto,
            max_moves: DEFAULT_MAX_MOVES,
            step: Step::First,
            par: Par::Seq,
            deadline: None,
            cancel: None,
            target: None,
        }
    }
}

impl PolishOptions {
    fn should_stop(&self) -> bool {
        self.cancel.is_some_and(|c| c.is_set())
            || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// How [`polish`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolishStatus {
    /// No single-finger move increases the epsilon: a local optimum.
    LocalOptimum,
    /// [`PolishOptions::max_moves`] moves were made.
    MoveLimit,
    /// The deadline passed (or the cancel flag was set).
    TimeLimit,
    /// The epsilon reached [`PolishOptions::target`].
    Reached,
    /// The start's epsilon could not be resolved (`fcgrasp_quality::QualityError::Unresolved`:
    /// rounding defeated the hull search on a nearly degenerate set): no move was made.
    Unresolved,
}

/// One grasp of the search's path.
#[derive(Debug, Clone, PartialEq)]
pub struct PolishStep {
    /// The grasp.
    pub grasp: Vec<usize>,
    /// Its epsilon.
    pub epsilon: f64,
    /// Exact epsilons computed up to it (the start's included).
    pub evaluations: usize,
    /// Seconds from the start of the search.
    pub seconds: f64,
}

/// What [`polish`] returns: the best grasp, its epsilon, and the path to it.
#[derive(Debug, Clone, PartialEq)]
pub struct PolishResult {
    /// The final grasp.
    pub grasp: Vec<usize>,
    /// Its epsilon.
    pub epsilon: f64,
    /// How the search ended.
    pub status: PolishStatus,
    /// Moves made.
    pub moves: usize,
    /// Exact epsilons computed.
    pub evaluations: usize,
    /// Candidates screened by their bound.
    pub screened: usize,
    /// The start and every grasp moved to, in order.
    pub path: Vec<PolishStep>,
}

/// The epsilon of `grasp` under `objective` (not [`Objective::First`]) with its facet
/// planes.
pub fn grasp_epsilon(
    table: &QualityTable,
    objective: Objective,
    grasp: &[usize],
) -> Result<(f64, Vec<Plane>), SearchError> {
    let fail = |e: fcgrasp_quality::QualityError| SearchError::InvalidGrasp {
        reason: e.to_string(),
    };
    match objective {
        Objective::EpsilonLinf => {
            let contacts: Vec<Vec<Wrench>> =
                grasp.iter().map(|&g| table.point(g).to_vec()).collect();
            let (e, planes) = epsilon_linf_with_planes(&contacts).map_err(fail)?;
            Ok((e.value, planes))
        }
        _ => {
            let all: Vec<Wrench> = grasp
                .iter()
                .flat_map(|&g| table.point(g).iter().copied())
                .collect();
            let (e, planes) = epsilon_l1_with_planes(&all).map_err(fail)?;
            Ok((e.value, planes))
        }
    }
}

/// The normals of this many nearest facets of each evaluated candidate join the screening
/// directions.
pub const LEARN_DIRECTIONS: usize = 4;

/// Heap pops between two looks at the clock.
const STOP_POLL: usize = 64;

/// Screening directions of one step at most (the learnt ones stop beyond it).
const MAX_LEARNT_DIRECTIONS: usize = 4096;

/// Which candidates a pass of a step screens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Each finger's graph neighbours.
    Neighbours,
    /// The rest of each finger's cell (after [`Phase::Neighbours`] found no improvement).
    RestOfCell,
    /// Every point of each finger's cell.
    WholeCell,
}

/// A candidate move with its bound on the epsilon, from the directions before `upto`.
#[derive(Debug, Clone, Copy)]
struct Bounded {
    ub: f64,
    /// `tie_key(ub)`, computed once (the heap compares it often).
    key: f64,
    finger: u32,
    point: u32,
    upto: usize,
}

impl Bounded {
    fn new(ub: f64, finger: u32, point: u32, upto: usize) -> Self {
        Bounded {
            ub,
            key: tie_key(ub),
            finger,
            point,
            upto,
        }
    }
}

impl PartialEq for Bounded {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for Bounded {}

impl PartialOrd for Bounded {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Bounded {
    /// Larger bound first in the max-heap (on the tie grid), then the lower finger, then
    /// the lower point.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.key
            .total_cmp(&other.key)
            .then((other.finger, other.point).cmp(&(self.finger, self.point)))
    }
}

/// Adds the direction `u` to the screen: per finger `f`, the support in `u` of the fingers
/// of `grasp` other than `f` (their maximum for L1, the sum of their positive parts for
/// L-infinity).
fn add_direction(
    table: &QualityTable,
    grasp: &[usize],
    linf: bool,
    u: Wrench,
    dirs: &mut Vec<Wrench>,
    others: &mut Vec<f64>,
) {
    let own: Vec<f64> = grasp.iter().map(|&g| support(table.point(g), &u)).collect();
    for f in 0..grasp.len() {
        let rest = own
            .iter()
            .enumerate()
            .filter(|&(c, _)| c != f)
            .map(|(_, &v)| v);
        others.push(if linf {
            rest.map(|v| v.max(0.0)).sum()
        } else {
            rest.fold(f64::NEG_INFINITY, f64::max)
        });
    }
    dirs.push(u);
}

/// The bound on the epsilon of the grasp with finger `f` moved to point `p`, from `start`
/// (at most `ub`) and the directions from `from` on; `None` as soon as it is below
/// `reject`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn bound(
    table: &QualityTable,
    linf: bool,
    dirs: &[Wrench],
    others: &[f64],
    n: usize,
    from: usize,
    f: u32,
    p: u32,
    start: f64,
    reject: f64,
) -> Option<f64> {
    let mut ub = start;
    for (d, u) in dirs.iter().enumerate().skip(from) {
        let s = table.support_bound(p as usize, u);
        let o = others[d * n + f as usize];
        ub = ub.min(if linf { o + s.max(0.0) } else { o.max(s) });
        if ub < reject {
            return None;
        }
    }
    Some(ub)
}

/// [`grasp_epsilon`], stopping early when the epsilon is proven below `floor`: `None`
/// then, with the facet planes of the search so far (whose normals still bound other
/// candidates). `None` also when the epsilon cannot be resolved
/// (`QualityError::Unresolved`): the search then never takes that grasp.
pub fn grasp_epsilon_reaching(
    table: &QualityTable,
    objective: Objective,
    grasp: &[usize],
    floor: f64,
) -> Result<(Option<f64>, Vec<Plane>), SearchError> {
    let fail = |e: fcgrasp_quality::QualityError| SearchError::InvalidGrasp {
        reason: e.to_string(),
    };
    let unresolved =
        |e: &fcgrasp_quality::QualityError| matches!(e, fcgrasp_quality::QualityError::Unresolved);
    let r = match objective {
        Objective::EpsilonLinf => {
            let contacts: Vec<Vec<Wrench>> =
                grasp.iter().map(|&g| table.point(g).to_vec()).collect();
            match epsilon_linf_reaching(&contacts, floor) {
                Ok(Reaching::Value(e, planes)) => (Some(e.value), planes),
                Ok(Reaching::Below { planes, .. }) => (None, planes),
                Err(e) if unresolved(&e) => (None, Vec::new()),
                Err(e) => return Err(fail(e)),
            }
        }
        _ => {
            let all: Vec<Wrench> = grasp
                .iter()
                .flat_map(|&g| table.point(g).iter().copied())
                .collect();
            match epsilon_l1_reaching(&all, floor) {
                Ok(Reaching::Value(e, planes)) => (Some(e.value), planes),
                Ok(Reaching::Below { planes, .. }) => (None, planes),
                Err(e) if unresolved(&e) => (None, Vec::new()),
                Err(e) => return Err(fail(e)),
            }
        }
    };
    Ok(r)
}

/// Increases the epsilon of `start` (a grasp of `allowed.len()` fingers, each on an allowed
/// point the filter accepts) by single-finger moves, as the module docs describe.
pub fn polish<F: FeasibilityFilter + ?Sized>(
    set: &PointSet,
    table: &QualityTable,
    allowed: &AllowedSets,
    filter: &F,
    start: &[usize],
    options: &PolishOptions,
) -> Result<PolishResult, SearchError> {
    let begin = Instant::now();
    let objective = options.objective;
    let mut grasp = start.to_vec();
    let (mut epsilon, mut planes) = if objective == Objective::First {
        (0.0, Vec::new())
    } else {
        match grasp_epsilon_reaching(table, objective, &grasp, f64::NEG_INFINITY)? {
            (Some(e), planes) => (e, planes),
            (None, _) => {
                let path = vec![PolishStep {
                    grasp: grasp.clone(),
                    epsilon: f64::NAN,
                    evaluations: 1,
                    seconds: begin.elapsed().as_secs_f64(),
                }];
                return Ok(PolishResult {
                    grasp,
                    epsilon: f64::NAN,
                    status: PolishStatus::Unresolved,
                    moves: 0,
                    evaluations: 1,
                    screened: 0,
                    path,
                });
            }
        }
    };
    let mut evaluations = usize::from(objective != Objective::First);
    let mut screened = 0usize;
    let mut path = vec![PolishStep {
        grasp: grasp.clone(),
        epsilon,
        evaluations,
        seconds: begin.elapsed().as_secs_f64(),
    }];
    let finish = |grasp: Vec<usize>, epsilon, status, moves, evaluations, screened, path| {
        Ok(PolishResult {
            grasp,
            epsilon,
            status,
            moves,
            evaluations,
            screened,
            path,
        })
    };
    if objective == Objective::First || epsilon.is_nan() || epsilon <= 0.0 {
        return finish(
            grasp,
            epsilon,
            PolishStatus::LocalOptimum,
            0,
            evaluations,
            0,
            path,
        );
    }
    let linf = objective == Objective::EpsilonLinf;
    let n = grasp.len();
    let whole = filter.grasp_filter();
    let mut moves = 0usize;
    loop {
        if options.target.is_some_and(|t| epsilon >= t) {
            return finish(
                grasp,
                epsilon,
                PolishStatus::Reached,
                moves,
                evaluations,
                screened,
                path,
            );
        }
        if moves >= options.max_moves {
            return finish(
                grasp,
                epsilon,
                PolishStatus::MoveLimit,
                moves,
                evaluations,
                screened,
                path,
            );
        }
        if options.should_stop() {
            return finish(
                grasp,
                epsilon,
                PolishStatus::TimeLimit,
                moves,
                evaluations,
                screened,
                path,
            );
        }
        // The screening directions (the nearest facets' normals), and per direction `d`
        // and finger `f` the support of the fingers other than `f` (`others[d * n + f]`).
        planes.sort_by(|a, b| a.offset.total_cmp(&b.offset));
        let mut dirs: Vec<Wrench> = Vec::new();
        let mut others: Vec<f64> = Vec::new();
        for p in planes.iter().take(SCREEN_DIRECTIONS) {
            add_direction(table, &grasp, linf, p.normal, &mut dirs, &mut others);
        }
        // A candidate can improve only when its bound's tie cell is above the current
        // epsilon's: `tie_key(ub) > cur` (`ub >= (cur + 0.5) TIE_GRID`, exactly, since the
        // grid is a power of two).
        let cur = tie_key(epsilon);
        let threshold = (cur + 0.5) * TIE_GRID;
        // Graph moves first; with the cell neighbourhood, the cell's other points only when
        // no graph move improves (a cell step screens every point of every finger's cell,
        // a graph step a few neighbours).
        let phases: &[Phase] = match options.neighborhood {
            Neighborhood::Graph => &[Phase::Neighbours],
            Neighborhood::Auto => &[Phase::Neighbours, Phase::RestOfCell],
            Neighborhood::Cell => &[Phase::WholeCell],
        };
        // The best candidate: its epsilon's tie cell, epsilon, finger, point and planes.
        let mut best: Option<(f64, f64, usize, usize, Vec<Plane>)> = None;
        let mut pops = 0usize;
        for &phase in phases {
            let mut candidates: Vec<(u32, u32)> = Vec::new();
            for (f, &g) in grasp.iter().enumerate() {
                let mask = allowed.mask(f);
                let mut consider = |p: usize| {
                    if p != g && !grasp.contains(&p) && mask.contains(p) && filter.allows(f, p) {
                        candidates.push((f as u32, p as u32));
                    }
                };
                let near = set.neighbors().of(g);
                match phase {
                    Phase::Neighbours => {
                        for &p in near {
                            consider(p as usize);
                        }
                    }
                    Phase::RestOfCell => {
                        for &p in mask.points() {
                            if !near.contains(&p) {
                                consider(p as usize);
                            }
                        }
                    }
                    Phase::WholeCell => {
                        for &p in mask.points() {
                            consider(p as usize);
                        }
                    }
                }
            }
            screened += candidates.len();
            let upto = dirs.len();
            // Per finger, the directions that can reject one of its moves: those where the
            // other fingers' support is below the threshold (elsewhere `max(o, s) >= o`),
            // most promising first. A candidate is tried against them alone, and bounded
            // by every direction only when it survives.
            let rejecters: Vec<Vec<usize>> = (0..n)
                .map(|f| {
                    let mut ds: Vec<usize> = (0..upto)
                        .filter(|&d| others[d * n + f] < threshold)
                        .collect();
                    ds.sort_by(|&a, &b| others[a * n + f].total_cmp(&others[b * n + f]));
                    ds
                })
                .collect();
            // The other directions cannot reject (there `max(o, s) >= o >= threshold`), but
            // they tighten a survivor's bound, which ranks it. In a pass over the cell a
            // survivor is bounded by them at once, so the heap holds final bounds
            // (re-bounding at the first pop cost a heap round trip for nearly every
            // survivor, measured); among a few neighbours most survivors are never popped,
            // and are bounded by them only when they are (`upto` 0).
            let eager = phase != Phase::Neighbours;
            let tighteners: Vec<Vec<usize>> = (0..n)
                .map(|f| {
                    (0..upto)
                        .filter(|&d| others[d * n + f] >= threshold || others[d * n + f].is_nan())
                        .collect()
                })
                .collect();
            let screen = |&(f, p): &(u32, u32)| -> Option<Bounded> {
                let mut ub = f64::INFINITY;
                for &d in &rejecters[f as usize] {
                    let s = table.support_bound(p as usize, &dirs[d]);
                    let o = others[d * n + f as usize];
                    ub = ub.min(if linf { o + s.max(0.0) } else { o.max(s) });
                    if ub < threshold {
                        return None;
                    }
                }
                let tight = &tighteners[f as usize];
                if !eager && !tight.is_empty() {
                    return Some(Bounded::new(ub, f, p, 0));
                }
                for &d in tight {
                    let s = table.support_bound(p as usize, &dirs[d]);
                    let o = others[d * n + f as usize];
                    ub = ub.min(if linf { o + s.max(0.0) } else { o.max(s) });
                }
                Some(Bounded::new(ub, f, p, upto))
            };
            let work = candidates.len() * upto * table.per_point();
            let ranked: Vec<Bounded> = if options.par == Par::Rayon && work >= PAR_SCREEN_WORK {
                candidates.par_iter().filter_map(screen).collect()
            } else {
                candidates.iter().filter_map(screen).collect()
            };
            // Best bound first (ties: lower finger, then point). A candidate whose bound
            // predates directions learnt since is bounded again by them before it is
            // evaluated: each exact epsilon adds its nearest facets' normals, which bound
            // the candidates like it.
            let mut heap: BinaryHeap<Bounded> = ranked.into();
            let mut trial = grasp.clone();
            while let Some(top) = heap.pop() {
                pops += 1;
                // Stop when no candidate left can win: below the best's cell, or in it
                // with a higher finger and point (or, with no best, not above the
                // current cell).
                let key = top.key;
                let done = match &best {
                    Some(b) => {
                        key < b.0
                            || (key == b.0 && (top.finger, top.point) > (b.2 as u32, b.3 as u32))
                    }
                    None => key <= cur,
                };
                if done || (pops % STOP_POLL == 0 && options.should_stop()) {
                    break;
                }
                // Bounds below the best's cell are rejected as they are refined.
                let beat = best.as_ref().map_or(threshold, |b| (b.0 - 0.5) * TIE_GRID);
                if top.upto < dirs.len() {
                    let (f, p, from) = (top.finger, top.point, top.upto);
                    if let Some(ub) =
                        bound(table, linf, &dirs, &others, n, from, f, p, top.ub, beat)
                    {
                        heap.push(Bounded::new(ub, top.finger, top.point, dirs.len()));
                    }
                    continue;
                }
                let (f, p) = (top.finger as usize, top.point as usize);
                trial[f] = p;
                let allowed_whole = whole.is_none_or(|w| w.allows_grasp(&trial));
                if allowed_whole {
                    // The epsilon only matters when it can win: the search stops early
                    // once it proves the candidate below `beat`.
                    let (e, mut pl) = grasp_epsilon_reaching(table, objective, &trial, beat)?;
                    evaluations += 1;
                    pl.sort_by(|a, b| a.offset.total_cmp(&b.offset));
                    if dirs.len() < MAX_LEARNT_DIRECTIONS {
                        for q in pl.iter().take(LEARN_DIRECTIONS) {
                            add_direction(table, &grasp, linf, q.normal, &mut dirs, &mut others);
                        }
                    }
                    let Some(e) = e else {
                        trial[f] = grasp[f];
                        continue;
                    };
                    let k = tie_key(e);
                    let wins = k > cur
                        && best
                            .as_ref()
                            .is_none_or(|b| k > b.0 || (k == b.0 && (f, p) < (b.2, b.3)));
                    if wins {
                        best = Some((k, e, f, p, pl));
                        if options.step == Step::First {
                            trial[f] = grasp[f];
                            break;
                        }
                    }
                }
                trial[f] = grasp[f];
            }
            if best.is_some() || options.should_stop() {
                break;
            }
        }
        let Some((_, e, f, p, pl)) = best else {
            let status = if options.should_stop() {
                PolishStatus::TimeLimit
            } else {
                PolishStatus::LocalOptimum
            };
            return finish(grasp, epsilon, status, moves, evaluations, screened, path);
        };
        grasp[f] = p;
        epsilon = e;
        planes = pl;
        moves += 1;
        path.push(PolishStep {
            grasp: grasp.clone(),
            epsilon,
            evaluations,
            seconds: begin.elapsed().as_secs_f64(),
        });
    }
}

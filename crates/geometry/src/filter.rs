//! The feasibility filter: which finger may touch which point (thesis section 3.3).
//!
//! The search (`fcgrasp-search`, which re-exports it) never knows *why* a point is
//! infeasible for a finger; kinematics (the `fcgrasp-kinematics` crate) implements this
//! trait with inverse kinematics, tests with random masks, and users with whatever
//! constraint they have. It lives here, with the point sets it indexes, so that kinematics
//! needs no search, LP or rayon.

/// Decides which contacts a grasp may use, one finger at a time.
///
/// Fingers are numbered `0..n` in the order of the grasp; points are indices into the
/// object's point set. Implementations must be deterministic (the same question always gets
/// the same answer) and thread-safe: the search asks from several rayon threads at once.
///
/// Constraints on whole grasps (two fingers that collide, a palm that must fit) are a
/// separate trait, [`GraspFilter`], which a filter offers through
/// [`grasp_filter`](Self::grasp_filter); the searches then check every grasp with it and
/// never take a per-finger fast path around it.
pub trait FeasibilityFilter: Sync {
    /// May finger `finger` touch point `point`?
    fn allows(&self, finger: usize, point: usize) -> bool;

    /// True when [`allows`](Self::allows) gives the same answer for every finger, so the
    /// fingers are interchangeable (the tree then counts fingers per cell instead of
    /// assigning each finger). The default is `false`, which is always correct.
    fn is_finger_independent(&self) -> bool {
        false
    }

    /// The whole-grasp constraint, when there is one (default `None`: every grasp whose
    /// contacts are individually allowed is allowed).
    ///
    /// The divide-and-conquer tree's completeness argument covers per-finger constraints:
    /// with a whole-grasp filter its `no_solution` says what it covers (the tree crate's
    /// `NoSolutionReason::PerFingerOnly`), because a node where no sampled grasp passes
    /// this filter is closed without a proof that none does.
    fn grasp_filter(&self) -> Option<&dyn GraspFilter> {
        None
    }
}

/// A constraint on whole grasps, checked only on grasps whose every contact passed
/// [`FeasibilityFilter::allows`]. Deterministic and thread-safe, like that trait.
pub trait GraspFilter: Sync {
    /// May the fingers take the whole grasp `grasp` (finger `f` at `grasp[f]`) together?
    fn allows_grasp(&self, grasp: &[usize]) -> bool;
}

/// Whether `filter` allows the whole grasp: its [`GraspFilter`], if it has one, accepts it
/// (the per-finger answers are not asked again).
pub fn allows_grasp<F: FeasibilityFilter + ?Sized>(filter: &F, grasp: &[usize]) -> bool {
    filter.grasp_filter().is_none_or(|g| g.allows_grasp(grasp))
}

/// The filter that allows everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFilter;

impl FeasibilityFilter for NoFilter {
    fn allows(&self, _finger: usize, _point: usize) -> bool {
        true
    }

    fn is_finger_independent(&self) -> bool {
        true
    }
}

impl<F: FeasibilityFilter + ?Sized> FeasibilityFilter for &F {
    fn allows(&self, finger: usize, point: usize) -> bool {
        (**self).allows(finger, point)
    }
    fn is_finger_independent(&self) -> bool {
        (**self).is_finger_independent()
    }
    fn grasp_filter(&self) -> Option<&dyn GraspFilter> {
        (**self).grasp_filter()
    }
}

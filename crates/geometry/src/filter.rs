//! The feasibility filter: which finger may touch which point (thesis section 3.3).
//!
//! The search (`fcgrasp-search`, which re-exports it) never knows *why* a point is
//! infeasible for a finger; kinematics (the `fcgrasp-kinematics` crate) implements this
//! trait with inverse kinematics, tests with random masks, and users with whatever
//! constraint they have. It lives here, with the point sets it indexes, so that kinematics
//! needs no search, LP or rayon.

/// Decides which contacts a grasp may use.
///
/// Fingers are numbered `0..n` in the order of the grasp; points are indices into the
/// object's point set. Implementations must be deterministic (the same question always gets
/// the same answer) and thread-safe: the search asks from several rayon threads at once.
pub trait FeasibilityFilter: Sync {
    /// May finger `finger` touch point `point`?
    fn allows(&self, finger: usize, point: usize) -> bool;

    /// May the fingers take the whole grasp `grasp` (finger `f` at `grasp[f]`) together?
    /// Called only on grasps whose every contact passed [`allows`](Self::allows). The
    /// default accepts every such grasp.
    ///
    /// The divide-and-conquer tree's completeness argument covers per-finger constraints
    /// only: a grasp rejected here is skipped by the local search, and the tree reports
    /// such filters as [`FeasibilityFilter::is_per_finger_only`]` == false`.
    fn allows_grasp(&self, grasp: &[usize]) -> bool {
        let _ = grasp;
        true
    }

    /// True when [`allows`](Self::allows) gives the same answer for every finger, so the
    /// fingers are interchangeable (the tree then counts fingers per cell instead of
    /// assigning each finger). The default is `false`, which is always correct.
    fn is_finger_independent(&self) -> bool {
        false
    }

    /// True when [`allows_grasp`](Self::allows_grasp) is the default (accepts every grasp
    /// whose contacts are individually allowed). The default is `true`; override it to
    /// `false` when you override `allows_grasp`.
    fn is_per_finger_only(&self) -> bool {
        true
    }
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
    fn allows_grasp(&self, grasp: &[usize]) -> bool {
        (**self).allows_grasp(grasp)
    }
    fn is_finger_independent(&self) -> bool {
        (**self).is_finger_independent()
    }
    fn is_per_finger_only(&self) -> bool {
        (**self).is_per_finger_only()
    }
}

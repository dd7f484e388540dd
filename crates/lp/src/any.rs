//! A backend chosen at run time, as a value: [`Backend`] names one, [`AnySolver`] dispatches
//! to it.
//!
//! ```
//! use fcgrasp_lp::{default_backend, AnySolver, AnyWorkspace, Backend, DenseLp, LpSolver, Solution};
//!
//! let backend: Backend = "builtin".parse()?;
//! assert_eq!(backend, default_backend());
//! let solver = AnySolver::new(backend)?;
//! // max x s.t. x <= 2.
//! let lp = DenseLp::new(&[1.0], &[1.0], &[2.0])?;
//! let (mut ws, mut out) = (AnyWorkspace::default(), Solution::default());
//! solver.solve(&lp, &mut ws, &mut out)?;
//! assert_eq!(out.x, [2.0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt;
use std::str::FromStr;

use crate::{DenseLp, LpError, LpSolver, Solution, WarmStart};

/// The LP backends fcgrasp knows, compiled in or not (see [`Backend::available`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Backend {
    /// `Builtin` (module `builtin`), feature `builtin`.
    Builtin,
    /// `Minilp` (module `minilp`), feature `minilp`.
    Minilp,
    /// `GoodLpMicrolp` (module `good_lp`), feature `good_lp`.
    Microlp,
    /// `GoodLpClarabel` (module `good_lp`), feature `good_lp`.
    Clarabel,
    /// `GoodLpHighs` (module `good_lp`), feature `highs`.
    Highs,
}

/// Every backend, compiled in or not.
const ALL: [Backend; 5] = [
    Backend::Builtin,
    Backend::Minilp,
    Backend::Microlp,
    Backend::Clarabel,
    Backend::Highs,
];

const AVAILABLE: &[Backend] = &[
    #[cfg(feature = "builtin")]
    Backend::Builtin,
    #[cfg(feature = "minilp")]
    Backend::Minilp,
    #[cfg(feature = "good_lp")]
    Backend::Microlp,
    #[cfg(feature = "good_lp")]
    Backend::Clarabel,
    #[cfg(feature = "highs")]
    Backend::Highs,
];

/// The backend to use when none is asked for: [`Backend::Builtin`], always (whether or not
/// it is compiled in; [`AnySolver::new`] says so if not).
pub fn default_backend() -> Backend {
    Backend::Builtin
}

impl Backend {
    /// Every backend, compiled in or not, in a fixed order.
    pub fn all() -> &'static [Backend] {
        &ALL
    }

    /// The backends compiled into this build, in the order of [`Backend::all`].
    pub fn available() -> &'static [Backend] {
        AVAILABLE
    }

    /// Whether this backend is compiled in.
    pub fn is_available(self) -> bool {
        AVAILABLE.contains(&self)
    }

    /// The name used by [`FromStr`], [`fmt::Display`] and [`LpSolver::name`].
    pub fn name(self) -> &'static str {
        match self {
            Backend::Builtin => "builtin",
            Backend::Minilp => "minilp",
            Backend::Microlp => "microlp",
            Backend::Clarabel => "clarabel",
            Backend::Highs => "highs",
        }
    }

    /// The Cargo feature of `fcgrasp-lp` that compiles this backend in.
    pub fn feature(self) -> &'static str {
        match self {
            Backend::Builtin => "builtin",
            Backend::Minilp => "minilp",
            Backend::Microlp | Backend::Clarabel => "good_lp",
            Backend::Highs => "highs",
        }
    }

    fn check_available(self) -> Result<Self, BackendError> {
        if self.is_available() {
            Ok(self)
        } else {
            Err(BackendError::NotCompiled {
                backend: self,
                feature: self.feature(),
            })
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Backend {
    type Err = BackendError;

    /// Parses `builtin|minilp|microlp|clarabel|highs`; fails for unknown names and for
    /// backends that are not compiled in.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ALL.iter()
            .copied()
            .find(|b| b.name() == s)
            .ok_or_else(|| BackendError::Unknown(s.to_owned()))?
            .check_available()
    }
}

/// Why a [`Backend`] cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum BackendError {
    /// No backend has this name.
    #[error(
        "unknown LP backend {0:?} (expected one of builtin, minilp, microlp, clarabel, highs)"
    )]
    Unknown(String),
    /// The backend exists but this build does not include it.
    #[error(
        "LP backend {backend} is not compiled in: enable the `{feature}` feature of fcgrasp-lp"
    )]
    NotCompiled {
        /// The backend asked for.
        backend: Backend,
        /// The Cargo feature that compiles it in.
        feature: &'static str,
    },
}

/// A backend selected at run time; implements [`LpSolver`] by dispatch.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum AnySolver {
    /// The built-in simplex.
    #[cfg(feature = "builtin")]
    Builtin(crate::builtin::Builtin),
    /// minilp.
    #[cfg(feature = "minilp")]
    Minilp(crate::minilp::Minilp),
    /// microlp through good_lp.
    #[cfg(feature = "good_lp")]
    Microlp(crate::good_lp::GoodLpMicrolp),
    /// clarabel through good_lp.
    #[cfg(feature = "good_lp")]
    Clarabel(crate::good_lp::GoodLpClarabel),
    /// HiGHS through good_lp.
    #[cfg(feature = "highs")]
    Highs(crate::good_lp::GoodLpHighs),
}

impl AnySolver {
    /// The solver for `backend`, or an error naming the feature to enable.
    pub fn new(backend: Backend) -> Result<Self, BackendError> {
        match backend.check_available()? {
            #[cfg(feature = "builtin")]
            Backend::Builtin => Ok(AnySolver::Builtin(crate::builtin::Builtin)),
            #[cfg(feature = "minilp")]
            Backend::Minilp => Ok(AnySolver::Minilp(crate::minilp::Minilp)),
            #[cfg(feature = "good_lp")]
            Backend::Microlp => Ok(AnySolver::Microlp(crate::good_lp::GoodLpMicrolp)),
            #[cfg(feature = "good_lp")]
            Backend::Clarabel => Ok(AnySolver::Clarabel(crate::good_lp::GoodLpClarabel)),
            #[cfg(feature = "highs")]
            Backend::Highs => Ok(AnySolver::Highs(crate::good_lp::GoodLpHighs)),
            #[allow(unreachable_patterns)]
            other => Err(BackendError::NotCompiled {
                backend: other,
                feature: other.feature(),
            }),
        }
    }

    /// Which backend this is.
    pub fn backend(&self) -> Backend {
        match *self {
            #[cfg(feature = "builtin")]
            AnySolver::Builtin(_) => Backend::Builtin,
            #[cfg(feature = "minilp")]
            AnySolver::Minilp(_) => Backend::Minilp,
            #[cfg(feature = "good_lp")]
            AnySolver::Microlp(_) => Backend::Microlp,
            #[cfg(feature = "good_lp")]
            AnySolver::Clarabel(_) => Backend::Clarabel,
            #[cfg(feature = "highs")]
            AnySolver::Highs(_) => Backend::Highs,
        }
    }
}

impl TryFrom<Backend> for AnySolver {
    type Error = BackendError;

    fn try_from(backend: Backend) -> Result<Self, BackendError> {
        AnySolver::new(backend)
    }
}

/// The workspace of [`AnySolver`]: whichever backend last used it keeps its scratch memory
/// here (switching backends replaces it).
#[derive(Debug, Default)]
#[non_exhaustive]
pub enum AnyWorkspace {
    /// Nothing yet (or a backend without scratch memory).
    #[default]
    Empty,
    /// The built-in solver's workspace (boxed: it is much larger than the other variants).
    #[cfg(feature = "builtin")]
    Builtin(Box<crate::builtin::BuiltinWorkspace>),
}

impl LpSolver for AnySolver {
    type Workspace = AnyWorkspace;

    fn name(&self) -> &'static str {
        self.backend().name()
    }

    fn warm_starts(&self) -> bool {
        match *self {
            #[cfg(feature = "builtin")]
            AnySolver::Builtin(s) => s.warm_starts(),
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    fn solve(
        &self,
        lp: &DenseLp<'_>,
        ws: &mut AnyWorkspace,
        out: &mut Solution,
    ) -> Result<(), LpError> {
        self.solve_from(lp, WarmStart::NONE, ws, out)
    }

    fn solve_from(
        &self,
        lp: &DenseLp<'_>,
        start: WarmStart<'_>,
        ws: &mut AnyWorkspace,
        out: &mut Solution,
    ) -> Result<(), LpError> {
        // Unused when no backend is compiled in.
        let _ = (lp, start, &ws, &out);
        match *self {
            #[cfg(feature = "builtin")]
            AnySolver::Builtin(s) => {
                if !matches!(ws, AnyWorkspace::Builtin(_)) {
                    *ws = AnyWorkspace::Builtin(Default::default());
                }
                match ws {
                    AnyWorkspace::Builtin(w) => s.solve_from(lp, start, w.as_mut(), out),
                    #[allow(unreachable_patterns)]
                    _ => Err(LpError::solver("builtin", "workspace of the wrong backend")),
                }
            }
            #[cfg(feature = "minilp")]
            AnySolver::Minilp(s) => s.solve(lp, &mut (), out),
            #[cfg(feature = "good_lp")]
            AnySolver::Microlp(s) => s.solve(lp, &mut (), out),
            #[cfg(feature = "good_lp")]
            AnySolver::Clarabel(s) => s.solve(lp, &mut (), out),
            #[cfg(feature = "highs")]
            AnySolver::Highs(s) => s.solve(lp, &mut (), out),
        }
    }
}

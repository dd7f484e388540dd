//! The error type of the umbrella crate: every lower crate's error, plus invalid settings.

use fcgrasp_closure::ClosureError;
use fcgrasp_geometry::GeometryError;
use fcgrasp_kinematics::KinematicsError;
use fcgrasp_lp::BackendError;
use fcgrasp_quality::QualityError;
use fcgrasp_search::SearchError;
use fcgrasp_tree::TreeError;
use fcgrasp_wrench::WrenchError;

/// An error from loading an object, checking a grasp or planning.
///
/// "Not form-closure", "local minimum", "no solution" and "budget exhausted" are answers
/// ([`crate::Plan::status`]), never errors. Match on [`Error::kind`]; ask
/// [`Error::is_input_error`] whether the caller's input was at fault.
#[derive(Debug, thiserror::Error)]
#[error("{kind}")]
pub struct Error {
    kind: Box<ErrorKind>,
}

impl Error {
    /// What went wrong.
    pub fn kind(&self) -> &ErrorKind {
        &self.kind
    }

    /// An [`ErrorKind::InvalidInput`] error.
    pub fn invalid(what: &'static str, message: impl Into<String>) -> Self {
        ErrorKind::InvalidInput {
            what,
            message: message.into(),
        }
        .into()
    }

    /// True when the error is the caller's: a bad file, a bad parameter, a grasp that does
    /// not fit the object, a hand that cannot be loaded. False for failures inside fcgrasp
    /// (an LP backend that failed or answered inconsistently, a thread pool that could not
    /// start). The CLI exits with code 2 for the first kind and 1 for the second.
    pub fn is_input_error(&self) -> bool {
        match &*self.kind {
            ErrorKind::Geometry(_)
            | ErrorKind::Wrench(_)
            | ErrorKind::Backend(_)
            | ErrorKind::Kinematics(_)
            | ErrorKind::InvalidInput { .. } => true,
            ErrorKind::Closure(e) => e.is_input_error(),
            ErrorKind::Search(e) => e.is_input_error(),
            ErrorKind::Tree(e) => e.is_input_error(),
            ErrorKind::ThreadPool(_) | ErrorKind::Quality(_) => false,
        }
    }
}

/// The kinds of [`Error`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Reading, validating or generating the object.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The contact model or torque scale.
    #[error(transparent)]
    Wrench(#[from] WrenchError),
    /// An LP backend that does not exist or is not compiled in.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The closure test (an LP failure, or wrenches it cannot test).
    #[error(transparent)]
    Closure(#[from] ClosureError),
    /// The local search.
    #[error(transparent)]
    Search(#[from] SearchError),
    /// The tree search.
    #[error(transparent)]
    Tree(#[from] TreeError),
    /// Loading a hand or computing joint angles.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A grasp quality (wrenches it cannot measure, or a certificate that failed).
    #[error(transparent)]
    Quality(#[from] QualityError),
    /// A setting or argument that cannot be used.
    #[error("{what}: {message}")]
    InvalidInput {
        /// The setting, e.g. `fingers` or `grasp`.
        what: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The rayon thread pool could not be built.
    #[error("could not start the thread pool: {0}")]
    ThreadPool(String),
}

impl From<ErrorKind> for Error {
    fn from(kind: ErrorKind) -> Self {
        Error {
            kind: Box::new(kind),
        }
    }
}

macro_rules! from_lower {
    ($($t:ty => $v:ident),* $(,)?) => {
        $(impl From<$t> for Error {
            fn from(e: $t) -> Self {
                ErrorKind::$v(e).into()
            }
        })*
    };
}

from_lower!(
    GeometryError => Geometry,
    WrenchError => Wrench,
    BackendError => Backend,
    ClosureError => Closure,
    SearchError => Search,
    TreeError => Tree,
    KinematicsError => Kinematics,
    QualityError => Quality,
);

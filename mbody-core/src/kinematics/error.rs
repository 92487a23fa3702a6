//! Why a kinematic sweep or one of its curves could not be given.

use std::fmt;

use crate::error::AnalysisError;
use crate::model::SizeError;

/// Why the bench could not move the linkage, or a curve could not be read off it.
#[derive(Debug, Clone, PartialEq)]
pub enum KinematicsError {
    /// A model evaluation failed, or a name or an option is wrong (unknown coordinate or point,
    /// a non-finite start value, a bad travel).
    Analysis(AnalysisError),
    /// The solved block of the loop equations is not square.
    NotSquare {
        /// The coordinates the bench would solve (those the loops depend on, neither held nor
        /// the driver).
        solved: Vec<String>,
        /// The loop equations.
        equations: usize,
    },
    /// `Φ_d` is singular: the held coordinates and the driver do not fix the solved ones.
    Singular {
        /// The driver value.
        driver: f64,
        /// `|det Φ_d|` relative to the product of its rows' norms.
        relative_determinant: f64,
    },
    /// Newton did not close the loops at a driver value, even in small steps.
    NoConvergence {
        /// The driver value it was stepping to.
        driver: f64,
        /// The last step's driver change.
        step: f64,
        /// `|Φ|∞` at the last iterate.
        residual: f64,
    },
    /// The sign of `det Φ_d` changed: the linkage left the start configuration's branch.
    BranchFlip {
        /// The last driver value on the branch.
        from: f64,
        /// The first driver value off it.
        to: f64,
    },
    /// A ratio's denominator is zero: the curve it is taken against does not move there.
    Stationary {
        /// What does not move.
        what: &'static str,
        /// The driver value.
        driver: f64,
    },
    /// A geometric construction has no answer at a position (parallel lines where a crossing is
    /// needed).
    Degenerate {
        /// The construction and why.
        what: &'static str,
        /// The driver value.
        driver: f64,
    },
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinematicsError::Analysis(e) => write!(f, "{e}"),
            KinematicsError::NotSquare { solved, equations } => write!(
                f,
                "the bench solves {} coordinates ({}) from {equations} loop equations; hold \
                 or drive coordinates so that exactly {equations} are left to solve",
                solved.len(),
                if solved.is_empty() {
                    "none".to_string()
                } else {
                    solved.join(", ")
                }
            ),
            KinematicsError::Singular {
                driver,
                relative_determinant,
            } => write!(
                f,
                "at driver = {driver}, the loop equations do not fix the solved coordinates \
                 (det Φ_d relative to its rows is {relative_determinant:e}): a toggle position, \
                 or a driver the loops do not move; start away from it or drive another \
                 coordinate"
            ),
            KinematicsError::NoConvergence {
                driver,
                step,
                residual,
            } => write!(
                f,
                "the loops do not close at driver = {driver}: Newton stopped at |Φ| = \
                 {residual:e} with a step of {step:e}; the linkage may not reach that position"
            ),
            KinematicsError::BranchFlip { from, to } => write!(
                f,
                "the linkage leaves the start configuration's branch between driver = {from} and \
                 {to} (det Φ_d changes sign: a toggle position); end the travel before it"
            ),
            KinematicsError::Stationary { what, driver } => write!(
                f,
                "at driver = {driver} the {what} does not move, so a ratio to it is not defined"
            ),
            KinematicsError::Degenerate { what, driver } => {
                write!(f, "at driver = {driver}: {what}")
            }
        }
    }
}

impl std::error::Error for KinematicsError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            KinematicsError::Analysis(e) => Some(e),
            _ => None,
        }
    }
}

impl From<AnalysisError> for KinematicsError {
    fn from(e: AnalysisError) -> Self {
        KinematicsError::Analysis(e)
    }
}

impl From<SizeError> for KinematicsError {
    fn from(e: SizeError) -> Self {
        KinematicsError::Analysis(AnalysisError::Size(e))
    }
}

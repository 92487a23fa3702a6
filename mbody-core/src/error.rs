//! The typed errors of the analyses.
//!
//! Every analysis checks its input (parameter values, coordinates, inputs, option values) and
//! every model evaluation (slice lengths, finiteness of the result) before it uses it, and
//! reports what is wrong as an [`AnalysisError`] instead of panicking. The messages say what was
//! found and what would be right.

use std::fmt;

use crate::model::SizeError;

/// Why an analysis could not give an answer.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisError {
    /// A slice passed to a model evaluation, or a vector in the options, has the wrong length.
    Size(SizeError),
    /// A parameter, coordinate, input or evaluated model quantity is NaN or infinite.
    NotFinite {
        /// What kind of value: `parameter`, `start coordinate`, `input`, `mass matrix entry`, ...
        what: &'static str,
        /// Its name (a parameter or coordinate name, or a matrix entry such as `K[1,0] (y, x)`).
        name: String,
        /// Its index (for matrices: the column-major index `i + j n`).
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A parameter has a finite value that no physical model can have (a mass or a moment of
    /// inertia that is not positive).
    NonPhysicalParameter {
        /// The parameter.
        name: String,
        /// The value given (SI).
        value: f64,
        /// Its SI unit.
        unit: String,
        /// What it is and what it must be: `a mass must be positive`.
        requirement: &'static str,
    },
    /// A parameter value lies outside the range its model file declares (`in [lo, hi]`).
    OutOfRange {
        /// The parameter.
        name: String,
        /// The value given (SI).
        value: f64,
        /// Its SI unit.
        unit: String,
        /// The declared range, SI.
        range: (f64, f64),
    },
    /// The mass matrix is not symmetric positive definite, so `M q̈ = Q` has no unique `q̈`.
    MassMatrixNotPositiveDefinite {
        /// The smallest eigenvalue of the (symmetrized) mass matrix, `<= 0` or tiny.
        smallest_eigenvalue: f64,
        /// The coordinate that dominates the eigenvector of that eigenvalue.
        coordinate: String,
        /// That eigenvector, coordinate by coordinate (unit length, significant entries).
        direction: Vec<(String, f64)>,
    },
    /// Newton–Raphson did not bring the residual below the tolerance.
    NoConvergence {
        /// Iterations done.
        iterations: usize,
        /// Norm of the residual `∂V/∂q` of the free coordinates at the last iterate (SI).
        residual: f64,
        /// The tolerance asked for.
        tolerance: f64,
        /// The coordinates that dominate the last residual, largest first, with their residual
        /// generalized force.
        dominant: Vec<(String, f64)>,
    },
    /// The equilibrium of a model with closed loops was not found: the bordered Newton
    /// iteration stalled from the start, and the damped motion released there did not lead to
    /// a rest either ([`crate::equilibrium`]'s module docs).
    LoopEquilibriumNotFound {
        /// The first Newton iteration's error ([`AnalysisError::NoConvergence`]).
        newton: Box<AnalysisError>,
        /// What the motion released from the start did, as a clause ("did not come to rest
        /// within 10 s: ...").
        settling: String,
    },
    /// The residual lies along directions in which the stiffness is zero, so no step can reduce
    /// it: the model has no equilibrium unless those directions are pinned or restrained.
    SingularStiffness {
        /// Norm of the residual at the point where no step could reduce it.
        residual: f64,
        /// The residual generalized forces, largest first.
        dominant: Vec<(String, f64)>,
        /// The zero-stiffness directions of the free coordinates, each as (coordinate, component).
        directions: Vec<Vec<(String, f64)>>,
    },
    /// No coordinate has the name asked for (in `pinned`, say).
    UnknownCoordinate {
        /// The name asked for.
        name: String,
        /// Every valid name, in declaration order.
        valid: Vec<String>,
    },
    /// No point has the name asked for.
    UnknownPoint {
        /// The name asked for.
        name: String,
        /// Every valid name, in the order of the point list.
        valid: Vec<String>,
    },
    /// An option has a value that cannot work.
    InvalidOption {
        /// The option.
        option: &'static str,
        /// The value given, formatted.
        value: String,
        /// What would be valid.
        expected: &'static str,
    },
    /// The time integration could not continue.
    IntegrationFailed {
        /// The time reached (s).
        time: f64,
        /// The step size at the failure (s).
        step: f64,
        /// Why: the step underflowed, the Newton iteration diverged, too many steps, ...
        reason: &'static str,
    },
    /// A band integral did not reach its relative accuracy within the evaluation budget.
    QuadratureNotConverged {
        /// The band (Hz).
        band: (f64, f64),
        /// The last estimate.
        value: f64,
        /// Its estimated absolute error.
        error_estimate: f64,
        /// The relative accuracy asked for.
        tolerance: f64,
        /// Integrand evaluations spent.
        evaluations: usize,
    },
    /// The reduced stiffness of a model with loops is not symmetric and the undamped
    /// eigenproblem has a complex eigenvalue: no real undamped mode exists.
    ComplexUndampedMode {
        /// `max|K_r − K_rᵀ| / max|K_r|`.
        asymmetry: f64,
        /// The complex eigenvalue `ω²` of `M_r⁻¹ K_r` (rad²/s²).
        eigenvalue: nalgebra::Complex<f64>,
    },
    /// The loops could not be closed from the given coordinates.
    AssemblyFailed {
        /// The row-scaled constraint residual left (m or rad).
        residual: f64,
        /// The loop statement with the largest residual, and that residual (unscaled, in the
        /// unit of its equation).
        worst: (String, f64),
        /// The coordinates held at their given values.
        held: Vec<String>,
    },
    /// An eigenvalue iteration did not converge (the matrix is finite, so this is rare).
    EigenNoConvergence {
        /// The matrix whose eigenvalues were sought.
        matrix: &'static str,
        /// Its dimension.
        size: usize,
    },
}

fn list(pairs: &[(String, f64)]) -> String {
    pairs
        .iter()
        .map(|(n, v)| format!("{n} {v:.6e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisError::Size(e) => write!(f, "{e}"),
            AnalysisError::NotFinite {
                what,
                name,
                index,
                value,
            } => write!(
                f,
                "{what} `{name}` (index {index}) is {value}; it must be a finite number"
            ),
            AnalysisError::NonPhysicalParameter {
                name,
                value,
                unit,
                requirement,
            } => write!(f, "parameter `{name}` is {value} {unit}; {requirement}"),
            AnalysisError::OutOfRange {
                name,
                value,
                unit,
                range: (lo, hi),
            } => write!(
                f,
                "parameter `{name}` is {value} {unit}, outside its declared range \
                 [{lo}, {hi}] {unit} (the model file's `in [..]`): give a value in that range"
            ),
            AnalysisError::MassMatrixNotPositiveDefinite {
                smallest_eigenvalue,
                coordinate,
                direction,
            } => write!(
                f,
                "the mass matrix is not positive definite: its smallest eigenvalue is \
                 {smallest_eigenvalue:e}, along a direction dominated by `{coordinate}` ({}); \
                 every coordinate must carry a positive mass or inertia",
                list(direction)
            ),
            AnalysisError::NoConvergence {
                iterations,
                residual,
                tolerance,
                dominant,
            } => write!(
                f,
                "equilibrium not found: after {iterations} Newton iterations the residual norm is \
                 {residual:e}, above the tolerance {tolerance:e}; the largest residual forces are: \
                 {}; try a start closer to the equilibrium, more iterations, or pin those \
                 coordinates",
                list(dominant)
            ),
            AnalysisError::LoopEquilibriumNotFound { newton, settling } => write!(
                f,
                "{newton}; released from the start with its dampers and the inputs held, the \
                 model {settling}"
            ),
            AnalysisError::SingularStiffness {
                residual,
                dominant,
                directions,
            } => {
                write!(
                    f,
                    "no equilibrium: the residual (norm {residual:e}; {}) acts along directions of \
                     zero stiffness, so no displacement can balance it",
                    list(dominant)
                )?;
                for (i, d) in directions.iter().enumerate() {
                    write!(f, "; direction {}: {}", i + 1, list(d))?;
                }
                write!(
                    f,
                    "; pin a coordinate that moves in each direction, or add a restraint"
                )
            }
            AnalysisError::UnknownCoordinate { name, valid } => write!(
                f,
                "no coordinate is named `{name}`; the coordinates are: {}",
                valid.join(", ")
            ),
            AnalysisError::UnknownPoint { name, valid } => write!(
                f,
                "no point is named `{name}`; the points are: {}",
                valid.join(", ")
            ),
            AnalysisError::InvalidOption {
                option,
                value,
                expected,
            } => write!(f, "option `{option}` is {value}; it must be {expected}"),
            AnalysisError::IntegrationFailed { time, step, reason } => write!(
                f,
                "the time integration stopped at t = {time} s with step {step:e} s: {reason}; \
                 loosen the tolerances, shorten the run, or check the model near that time"
            ),
            AnalysisError::QuadratureNotConverged {
                band,
                value,
                error_estimate,
                tolerance,
                evaluations,
            } => write!(
                f,
                "the integral over {} to {} Hz reached {value:e} ± {error_estimate:e} after                  {evaluations} evaluations, short of the relative accuracy {tolerance:e}; ask                  for a looser tolerance or a narrower band",
                band.0, band.1
            ),
            AnalysisError::ComplexUndampedMode {
                asymmetry,
                eigenvalue,
            } => write!(
                f,
                "the reduced stiffness is not symmetric (relative asymmetry {asymmetry:e}: a \
                 static force that is no potential) and the undamped eigenproblem has the \
                 complex eigenvalue ω² = {} {:+}i rad²/s², so there are no real undamped modes; \
                 the damped poles (damped_modes) and the linear responses still apply",
                eigenvalue.re, eigenvalue.im
            ),
            AnalysisError::AssemblyFailed {
                residual,
                worst,
                held,
            } => write!(
                f,
                "the loops do not close: with {} held, the constraint `{}` still misses by {:e} \
                 (row-scaled residual {residual:e}); give coordinates nearer a closed \
                 configuration, or hold fewer",
                if held.is_empty() {
                    "nothing".to_string()
                } else {
                    held.join(", ")
                },
                worst.0,
                worst.1
            ),
            AnalysisError::EigenNoConvergence { matrix, size } => write!(
                f,
                "the eigenvalue iteration for the {size} x {size} {matrix} did not converge"
            ),
        }
    }
}

impl std::error::Error for AnalysisError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            AnalysisError::Size(e) => Some(e),
            AnalysisError::LoopEquilibriumNotFound { newton, .. } => Some(newton.as_ref()),
            _ => None,
        }
    }
}

impl From<SizeError> for AnalysisError {
    fn from(e: SizeError) -> Self {
        AnalysisError::Size(e)
    }
}

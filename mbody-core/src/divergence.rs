//! When a nonlinear simulation has diverged, and how it says so.
//!
//! An unstable model walks away from its equilibrium; integrated on, its coordinates and rates
//! grow without bound, the steps shrink and the run would take the step budget to end in
//! nonsense. [`DivergenceLimits`] state what the run may reach: coordinate bounds and a largest
//! kinetic energy `T = ½ q̇ᵀ M q̇` (for an unstable conservative system `T + V` stays constant
//! while `V` falls without bound, so the growth shows in `T`). They are checked at the end of
//! every accepted step; the first one crossed stops the run, and so does the step budget
//! ([`SimulationOptions::max_steps`](crate::SimulationOptions)). The run then ends with the
//! samples before the stop and an [`Outcome::Stopped`] that says when and why: a typed
//! answer in bounded time, never a run to the budget followed by an error.

use std::fmt;

use crate::warnings::CoordinateRange;

/// What a run may reach before it counts as diverged (default: nothing watched).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DivergenceLimits {
    /// Coordinate bounds; leaving one stops the run.
    pub ranges: Vec<CoordinateRange>,
    /// Largest kinetic energy (J); exceeding it stops the run.
    pub max_kinetic_energy: Option<f64>,
}

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub enum Divergence {
    /// A coordinate left its bounds.
    OutOfRange {
        /// The coordinate.
        coordinate: String,
        /// Its value (SI).
        value: f64,
        /// The lower bound.
        min: f64,
        /// The upper bound.
        max: f64,
    },
    /// The kinetic energy exceeded its bound.
    KineticEnergy {
        /// `T` (J).
        energy: f64,
        /// The bound (J).
        limit: f64,
    },
    /// The step budget was used up.
    StepLimit {
        /// The number of attempted steps allowed.
        steps: usize,
    },
    /// The closed loops would leave the start's assembly branch: the determinant of the
    /// constraint Jacobian's block of the dependent coordinates ([`crate::partition`]) changed
    /// sign, or reached a toggle position where it vanishes.
    BranchFlip {
        /// The row-scaled determinant at the stop.
        determinant: f64,
        /// Whether it is a toggle position (`|det| <=` [`crate::assembly::TOGGLE_TOL`]).
        toggle: bool,
        /// The dependent coordinates of the block.
        dependent: Vec<String>,
    },
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Divergence::OutOfRange {
                coordinate,
                value,
                min,
                max,
            } => write!(
                f,
                "`{coordinate}` reached {value:.4e}, outside its bounds [{min:.4e}, {max:.4e}]"
            ),
            Divergence::KineticEnergy { energy, limit } => write!(
                f,
                "the kinetic energy reached {energy:.4e} J, beyond the bound {limit:.4e} J"
            ),
            Divergence::StepLimit { steps } => {
                write!(f, "the step budget of {steps} attempted steps was used up")
            }
            Divergence::BranchFlip {
                determinant,
                toggle,
                dependent,
            } => {
                let block = dependent.join(", ");
                if *toggle {
                    write!(
                        f,
                        "the loops reached a toggle position: the constraint Jacobian's block \
                         of the dependent coordinates {block} is singular (row-scaled \
                         determinant {determinant:.2e}), and past it the motion may go on \
                         either branch"
                    )
                } else {
                    write!(
                        f,
                        "the loops would pass onto their other assembly branch: the \
                         determinant of the constraint Jacobian's block of the dependent \
                         coordinates {block} changed sign (row-scaled {determinant:.4e})"
                    )
                }
            }
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It reached the end of the sample grid.
    Completed,
    /// It was stopped at `time` for `reason`; the histories end with the last sample before.
    Stopped {
        /// When (s).
        time: f64,
        /// Why.
        reason: Divergence,
    },
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Completed => write!(f, "completed"),
            Outcome::Stopped {
                time,
                reason: reason @ Divergence::BranchFlip { .. },
            } => write!(f, "stopped at t = {time:.4} s: {reason}"),
            Outcome::Stopped { time, reason } => {
                write!(f, "diverged: stopped at t = {time:.4} s, {reason}")
            }
        }
    }
}

/// The limits resolved to coordinate indices.
pub(crate) struct Watch {
    ranges: Vec<(usize, String, f64, f64)>,
    max_kinetic_energy: Option<f64>,
}

impl Watch {
    /// Resolves `limits` for the coordinates `names`; `Err` names what is invalid.
    pub(crate) fn new(
        limits: &DivergenceLimits,
        names: &[String],
    ) -> Result<Self, crate::AnalysisError> {
        use crate::AnalysisError;
        let mut ranges = Vec::new();
        for r in &limits.ranges {
            let i = r.resolve(names, "divergence range")?;
            ranges.push((i, names[i].clone(), r.min, r.max));
        }
        if let Some(e) = limits.max_kinetic_energy
            && !(e.is_finite() && e > 0.0)
        {
            return Err(AnalysisError::InvalidOption {
                option: "max_kinetic_energy",
                value: e.to_string(),
                expected: "a positive finite energy in J",
            });
        }
        Ok(Watch {
            ranges,
            max_kinetic_energy: limits.max_kinetic_energy,
        })
    }

    /// `true` when a kinetic-energy bound needs `T`.
    pub(crate) fn needs_energy(&self) -> bool {
        self.max_kinetic_energy.is_some()
    }

    /// The first limit `q` (and `T`, when asked) crosses.
    pub(crate) fn check(&self, q: &[f64], kinetic: f64) -> Option<Divergence> {
        for (i, coordinate, min, max) in &self.ranges {
            let (value, min, max) = (q[*i], *min, *max);
            if !(min..=max).contains(&value) {
                return Some(Divergence::OutOfRange {
                    coordinate: coordinate.clone(),
                    value,
                    min,
                    max,
                });
            }
        }
        match self.max_kinetic_energy {
            Some(limit) if kinetic.is_nan() || kinetic > limit => Some(Divergence::KineticEnergy {
                energy: kinetic,
                limit,
            }),
            _ => None,
        }
    }
}

//! Stability of an equilibrium from its [`Linearization`].
//!
//! **Static (energy) verdict.** An equilibrium is a minimum of `V` when the symmetric stiffness
//! `K = ∂²V/∂q²` is positive definite. With the eigenvalues `λᵢ` of `K` and the zero threshold
//! `|λ| <= tol_zero · max|λ|`:
//! * all `λᵢ > 0`: [`StaticVerdict::Stable`];
//! * none negative, some zero: [`StaticVerdict::Neutral`], with the zero-stiffness directions
//!   (rigid-body or rolling motions) and the coordinates they move;
//! * some `λᵢ < 0`: [`StaticVerdict::Unstable`], with the eigenvector of the most negative
//!   eigenvalue: moving along it lowers `V`.
//!
//! For a model with closed loops the stiffness is that of the independent coordinates,
//! `K_r = NᵀKN` ([`Linearization::reduced`]; its symmetric part), and each direction is mapped
//! back to every coordinate, `N v`. The counts of positive, zero and negative eigenvalues do
//! not depend on which coordinates are independent (Sylvester's law of inertia); their values
//! are those of the reduced coordinates.
//!
//! **Dynamic verdict.** The poles are the eigenvalues of the first-order state matrix
//! `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (real Schur form). A pole with `|λ| <= tol_pole · max|λ|` is a
//! zero pole (a rigid-body or rolling mode, which drifts but does not grow exponentially). Of the
//! others:
//! * all `Re λ < −tol_real · max|λ|`: [`DynamicVerdict::AsymptoticallyStable`] (apart from the
//!   zero poles, which are counted);
//! * none with `Re λ > tol_real · max|λ|` but some on the imaginary axis:
//!   [`DynamicVerdict::Marginal`] (undamped oscillations);
//! * some `Re λ > tol_real · max|λ|`: [`DynamicVerdict::Unstable`], with the pole of largest
//!   real part.

use nalgebra::Complex;

use crate::direction::{CoordinateDirection, is_zero_relative, null_space};
use crate::error::AnalysisError;
use crate::linearize::Linearization;

/// Thresholds of the stability verdicts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityOptions {
    /// A stiffness eigenvalue is zero when `|λ| <= tol_zero · max|λ|`.
    pub tol_zero: f64,
    /// A pole is zero when `|λ| <= tol_pole · max|λ|` (looser than `tol_zero`: a repeated zero
    /// pole of a rigid mode is computed only to about the square root of the rounding error).
    pub tol_pole: f64,
    /// A pole is on the imaginary axis when `|Re λ| <= tol_real · max|λ|`.
    pub tol_real: f64,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        StabilityOptions {
            tol_zero: 1e-8,
            tol_pole: 1e-6,
            tol_real: 1e-9,
        }
    }
}

/// The verdict from the stiffness alone.
#[derive(Debug, Clone, PartialEq)]
pub enum StaticVerdict {
    /// `K` is positive definite: a strict minimum of `V`.
    Stable,
    /// `K` is positive semidefinite with zero eigenvalues.
    Neutral {
        /// The zero-stiffness directions and the coordinates they move.
        zero_modes: Vec<CoordinateDirection>,
    },
    /// `K` has a negative eigenvalue: `V` decreases along `direction`.
    Unstable {
        /// The eigenvector of the most negative eigenvalue.
        direction: CoordinateDirection,
        /// How many eigenvalues are negative.
        negative: usize,
    },
}

/// The static stability of an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticStability {
    /// Eigenvalues of `K`, ascending.
    pub eigenvalues: Vec<f64>,
    /// The verdict.
    pub verdict: StaticVerdict,
}

/// The verdict from the poles of the damped linear model.
#[derive(Debug, Clone, PartialEq)]
pub enum DynamicVerdict {
    /// Every non-zero pole has a negative real part.
    AsymptoticallyStable {
        /// Zero poles (rigid-body or rolling motions), not counted against stability.
        zero_poles: usize,
    },
    /// No pole in the right half plane, but some on the imaginary axis.
    Marginal {
        /// The poles on the imaginary axis (`Im λ >= 0` of each pair).
        undamped: Vec<Complex<f64>>,
        /// Zero poles.
        zero_poles: usize,
    },
    /// A pole in the right half plane.
    Unstable {
        /// The pole with the largest real part.
        pole: Complex<f64>,
    },
}

/// The dynamic stability of an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicStability {
    /// All `2n` poles, sorted by magnitude.
    pub poles: Vec<Complex<f64>>,
    /// Number of zero poles.
    pub zero_poles: usize,
    /// Largest real part of the non-zero poles (`-inf` when there are none).
    pub max_real_part: f64,
    /// The verdict.
    pub verdict: DynamicVerdict,
}

/// Both verdicts.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// From the stiffness.
    pub stiffness: StaticStability,
    /// From the poles.
    pub dynamics: DynamicStability,
}

/// The static verdict with the default thresholds.
pub fn static_stability(lin: &Linearization) -> Result<StaticStability, AnalysisError> {
    static_stability_with(lin, &StabilityOptions::default())
}

/// The static verdict.
pub fn static_stability_with(
    lin: &Linearization,
    options: &StabilityOptions,
) -> Result<StaticStability, AnalysisError> {
    if let Some(map) = &lin.loops {
        let mut red = lin.reduced()?;
        red.stiffness = (&red.stiffness + red.stiffness.transpose()) * 0.5;
        let s = static_stability_with(&red, options)?;
        let lift = |d: CoordinateDirection| {
            let v = &map.basis * nalgebra::DVector::from_column_slice(&d.vector);
            CoordinateDirection::new(d.eigenvalue, v.as_slice(), &lin.coordinates)
        };
        let verdict = match s.verdict {
            StaticVerdict::Stable => StaticVerdict::Stable,
            StaticVerdict::Neutral { zero_modes } => StaticVerdict::Neutral {
                zero_modes: zero_modes.into_iter().map(lift).collect(),
            },
            StaticVerdict::Unstable {
                direction,
                negative,
            } => StaticVerdict::Unstable {
                direction: lift(direction),
                negative,
            },
        };
        return Ok(StaticStability {
            eigenvalues: s.eigenvalues,
            verdict,
        });
    }
    lin.validate()?;
    let (eigenvalues, zero_modes) = null_space(&lin.stiffness, &lin.coordinates, options.tol_zero)?;
    let negative: Vec<usize> = eigenvalues
        .iter()
        .enumerate()
        .filter(|&(_, &l)| l < 0.0 && !is_zero_relative(l, &eigenvalues, options.tol_zero))
        .map(|(i, _)| i)
        .collect();
    let verdict = if let Some(&i) = negative.first() {
        let (_, vectors) = crate::eigen::symmetric(&lin.stiffness, "stiffness matrix")?;
        let col: Vec<f64> = vectors.column(i).iter().copied().collect();
        StaticVerdict::Unstable {
            direction: CoordinateDirection::new(eigenvalues[i], &col, &lin.coordinates),
            negative: negative.len(),
        }
    } else if zero_modes.is_empty() {
        StaticVerdict::Stable
    } else {
        StaticVerdict::Neutral { zero_modes }
    };
    Ok(StaticStability {
        eigenvalues,
        verdict,
    })
}

/// Splits poles into zero poles and the rest, with the scale `max|λ|`.
pub(crate) fn split_zero_poles(
    poles: &[Complex<f64>],
    tol_pole: f64,
) -> (usize, Vec<Complex<f64>>, f64) {
    let scale = poles.iter().fold(0.0_f64, |a, l| a.max(l.norm()));
    let (zero, rest): (Vec<Complex<f64>>, Vec<Complex<f64>>) =
        poles.iter().partition(|l| l.norm() <= tol_pole * scale);
    (zero.len(), rest, scale)
}

/// The dynamic verdict with the default thresholds.
pub fn dynamic_stability(lin: &Linearization) -> Result<DynamicStability, AnalysisError> {
    dynamic_stability_with(lin, &StabilityOptions::default())
}

/// The dynamic verdict.
pub fn dynamic_stability_with(
    lin: &Linearization,
    options: &StabilityOptions,
) -> Result<DynamicStability, AnalysisError> {
    let poles = lin.state_eigenvalues()?;
    let (zero_poles, rest, scale) = split_zero_poles(&poles, options.tol_pole);
    let eps = options.tol_real * scale;
    let max_real_part = rest.iter().fold(f64::NEG_INFINITY, |a, l| a.max(l.re));
    let worst = rest
        .iter()
        .copied()
        .fold(None, |a: Option<Complex<f64>>, l| match a {
            Some(b) if b.re >= l.re => Some(b),
            _ => Some(l),
        });
    let verdict = match worst {
        Some(pole) if pole.re > eps => DynamicVerdict::Unstable { pole },
        _ => {
            let undamped: Vec<Complex<f64>> = rest
                .iter()
                .copied()
                .filter(|l| l.re.abs() <= eps && l.im >= 0.0)
                .collect();
            if undamped.is_empty() {
                DynamicVerdict::AsymptoticallyStable { zero_poles }
            } else {
                DynamicVerdict::Marginal {
                    undamped,
                    zero_poles,
                }
            }
        }
    };
    Ok(DynamicStability {
        poles,
        zero_poles,
        max_real_part,
        verdict,
    })
}

/// Both verdicts with the default thresholds.
pub fn stability(lin: &Linearization) -> Result<Stability, AnalysisError> {
    let options = StabilityOptions::default();
    Ok(Stability {
        stiffness: static_stability_with(lin, &options)?,
        dynamics: dynamic_stability_with(lin, &options)?,
    })
}

//! Integrals of spectral densities over a frequency band, to a stated accuracy.
//!
//! A response spectrum of a lightly damped model has peaks of half-width `ζ f` at its damped
//! frequencies (for the mud bike's 4.17 Hz pole, ζ ≈ 0.0085: 0.035 Hz), which a fixed grid
//! under-resolves. [`band_integral`] computes `∫_{f_lo}^{f_hi} g(f) df` by globally adaptive
//! Gauss–Kronrod quadrature (the 10-point Gauss / 21-point Kronrod pair, the panel with the
//! largest error estimate bisected first, as QUADPACK's QAGP) in the variable `u = ln f`,
//!
//! ```text
//! ∫ g(f) df = ∫ g(e^u) e^u du,
//! ```
//!
//! which spreads the decades of a band evenly, with the band first split at the given feature
//! frequencies: for a linearized model, [`resonance_features`] puts each damped pole's frequency
//! and the points one and four half-widths either side of it among them, so that no peak hides
//! between the nodes of a panel. The result carries the estimated error, and an integral that
//! does not reach the requested relative accuracy within the evaluation budget is an error, never
//! a number.

use std::cell::RefCell;

use bilby::{AdaptiveIntegrator, GKPair};

use crate::error::AnalysisError;
use crate::linearize::Linearization;
use crate::modes::damped_modes;

/// Most integrand evaluations of one [`band_integral`].
pub const MAX_EVALUATIONS: usize = 200_000;

/// The value of a [`band_integral`] with its accuracy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandIntegral {
    /// The integral.
    pub value: f64,
    /// The estimated absolute error (the sum of the panels' Gauss–Kronrod differences).
    pub error_estimate: f64,
    /// How many times the integrand was evaluated.
    pub evaluations: usize,
}

/// `∫_{band.0}^{band.1} g(f) df` to the relative accuracy `tolerance` (see the module docs),
/// the band split at the `features` inside it (Hz, any order). The first error of `g` is returned
/// as it is.
pub fn band_integral(
    band: (f64, f64),
    features: &[f64],
    tolerance: f64,
    g: impl Fn(f64) -> Result<f64, AnalysisError>,
) -> Result<BandIntegral, AnalysisError> {
    check_band(band)?;
    let (lo, hi) = band;
    if !(tolerance > 0.0 && tolerance < 1.0) {
        return Err(AnalysisError::InvalidOption {
            option: "tolerance",
            value: tolerance.to_string(),
            expected: "a relative accuracy between 0 and 1, such as 1e-9",
        });
    }
    let (a, b) = (lo.ln(), hi.ln());
    let mut breaks: Vec<f64> = features
        .iter()
        .filter(|f| f.is_finite() && **f > lo && **f < hi)
        .map(|f| f.ln())
        .collect();
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * (b - a));
    let failure: RefCell<Option<AnalysisError>> = RefCell::new(None);
    let h = |u: f64| {
        let f = u.exp();
        match g(f) {
            Ok(v) if v.is_finite() => v * f,
            Ok(v) => {
                failure
                    .borrow_mut()
                    .get_or_insert(AnalysisError::NotFinite {
                        what: "spectral density",
                        name: format!("at {f} Hz"),
                        index: 0,
                        value: v,
                    });
                0.0
            }
            Err(e) => {
                failure.borrow_mut().get_or_insert(e);
                0.0
            }
        }
    };
    let result = AdaptiveIntegrator::default()
        .with_pair(GKPair::G10K21)
        .with_rel_tol(tolerance)
        .with_abs_tol(0.0)
        .with_max_evals(MAX_EVALUATIONS)
        .integrate_with_breaks(a, b, &breaks, h)
        .map_err(|e| AnalysisError::InvalidOption {
            option: "band",
            value: format!("{lo} to {hi} Hz: {e}"),
            expected: "a band and features that can be integrated",
        })?;
    if let Some(e) = failure.into_inner() {
        return Err(e);
    }
    // A zero integrand meets no relative tolerance; its zero is exact.
    if !result.converged && result.value != 0.0 {
        return Err(AnalysisError::QuadratureNotConverged {
            band,
            value: result.value,
            error_estimate: result.error_estimate,
            tolerance,
            evaluations: result.num_evals,
        });
    }
    Ok(BandIntegral {
        value: result.value,
        error_estimate: result.error_estimate,
        evaluations: result.num_evals,
    })
}

/// A band `(lower, upper)` in Hz with `0 < lower < upper < ∞`, or the error that says so.
pub(crate) fn check_band(band: (f64, f64)) -> Result<(), AnalysisError> {
    let (lo, hi) = band;
    if lo > 0.0 && hi > lo && hi.is_finite() {
        Ok(())
    } else {
        Err(AnalysisError::InvalidOption {
            option: "band",
            value: format!("{lo} to {hi} Hz"),
            expected: "0 < lower < upper, finite",
        })
    }
}

/// The feature frequencies of a linearized model's spectra (Hz): for every oscillatory damped
/// pole `λ = −σ ± jω_d`, the damped frequency `ω_d / 2π` and the points one and four
/// half-widths `σ / 2π` either side of it.
pub fn resonance_features(lin: &Linearization) -> Result<Vec<f64>, AnalysisError> {
    let poles = damped_modes(lin)?;
    Ok(poles
        .oscillatory
        .iter()
        .flat_map(|p| {
            let centre = p.damped_frequency_hz;
            let half = -p.eigenvalue.re / (2.0 * std::f64::consts::PI);
            [-4.0, -1.0, 0.0, 1.0, 4.0].map(|k| centre + k * half)
        })
        .collect())
}

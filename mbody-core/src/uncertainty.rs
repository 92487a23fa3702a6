//! First-order propagation of independent parameter uncertainties.
//!
//! For a result `X(p)` with exact derivatives `dX/dp_k` ([`crate::sensitivity`]) and independent
//! parameters of standard deviations `σ_k`, the linearization `X ≈ X(p̄) + Σ_k dX/dp_k δp_k`
//! has the standard deviation
//!
//! ```text
//! σ_X = √(Σ_k (dX/dp_k σ_k)²),
//! ```
//!
//! exact for a result linear in the parameters and the first term of the expansion otherwise
//! (the next is of order `σ²` relative). [`Uncertainty::shares`] gives each parameter's part of
//! the variance, `(dX/dp_k σ_k)² / σ_X²`.

use crate::error::AnalysisError;

/// The standard deviation of one result and each parameter's share of its variance.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// `σ_X`.
    pub sigma: f64,
    /// `(dX/dp_k σ_k)² / σ_X²`, one per parameter (all 0 when `σ_X = 0`).
    pub shares: Vec<f64>,
}

/// `σ_X` of a result with derivatives `derivatives[k] = dX/dp_k` for independent parameters of
/// standard deviations `sigmas[k]` (see the module docs). The two lists must have one entry per
/// parameter; a standard deviation must be finite and not negative.
pub fn first_order(derivatives: &[f64], sigmas: &[f64]) -> Result<Uncertainty, AnalysisError> {
    crate::model::check_len("standard deviations", sigmas.len(), derivatives.len())?;
    if let Some(k) = sigmas.iter().position(|s| !(s.is_finite() && *s >= 0.0)) {
        return Err(AnalysisError::InvalidOption {
            option: "standard deviation",
            value: format!("{} (parameter #{k})", sigmas[k]),
            expected: "a finite standard deviation >= 0 per parameter",
        });
    }
    if let Some(k) = derivatives.iter().position(|d| !d.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "derivative",
            name: format!("#{k}"),
            index: k,
            value: derivatives[k],
        });
    }
    let parts: Vec<f64> = derivatives
        .iter()
        .zip(sigmas)
        .map(|(d, s)| (d * s).powi(2))
        .collect();
    let variance: f64 = parts.iter().sum();
    let shares = parts
        .iter()
        .map(|v| if variance > 0.0 { v / variance } else { 0.0 })
        .collect();
    Ok(Uncertainty {
        sigma: variance.sqrt(),
        shares,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sum_of_two_has_the_root_sum_of_squares() {
        // X = 3 p1 − 4 p2 with σ = 1: σ_X = 5, shares 9/25 and 16/25.
        let u = first_order(&[3.0, -4.0], &[1.0, 1.0]).unwrap();
        assert!((u.sigma - 5.0).abs() < 1e-15);
        assert!((u.shares[0] - 0.36).abs() < 1e-15 && (u.shares[1] - 0.64).abs() < 1e-15);
        assert_eq!(first_order(&[1.0], &[0.0]).unwrap().shares, vec![0.0]);
    }

    #[test]
    fn bad_deviations_are_refused() {
        assert!(first_order(&[1.0, 2.0], &[1.0]).is_err());
        assert!(first_order(&[1.0], &[-1.0]).is_err());
        assert!(first_order(&[1.0], &[f64::NAN]).is_err());
        assert!(first_order(&[f64::INFINITY], &[1.0]).is_err());
    }
}

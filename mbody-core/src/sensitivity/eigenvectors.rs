//! Derivatives of the mass-normalized undamped mode shapes (Nelson's method) and of the modal
//! damping ratios they give.
//!
//! **Shapes.** For a simple root `λ = ω²` of `K φ = λ M φ`, `φᵀ M φ = 1`, with the total
//! derivatives `dK`, `dM` of one parameter and `dλ = φᵀ (dK − λ dM) φ`, differentiating gives
//!
//! ```text
//! (K − λ M) dφ = −(dK − λ dM − dλ M) φ.
//! ```
//!
//! `K − λ M` is singular along `φ` only, so `dφ = v + c φ` where `v` solves the system with its
//! component `m` (the largest of `|φ|`) set to zero, row and column `m` struck out (Nelson,
//! AIAA J. 14, 1976), and `c` keeps the normalization, `d(φᵀ M φ) = 0`:
//!
//! ```text
//! c = −φᵀ M v − ½ φᵀ dM φ.
//! ```
//!
//! `K` is symmetrized as the modes take it.
//!
//! **Modal damping ratios.** `ζ = φᵀ C φ / (2 ω)` for an elastic mode, so
//!
//! ```text
//! dζ = (2 dφᵀ C φ + φᵀ dC φ) / (2 ω) − ζ dω / ω,    dω = dλ / (2 ω).
//! ```
//!
//! `φ` and `dφ` change sign together, so `dζ` does not depend on the sign convention of the
//! shapes. A repeated root (within [`REPEATED_GAP`]) has no derivative of one shape; it is
//! flagged and not given, and rigid and unstable modes (no `ζ`) are excluded.
//!
//! For a model with closed loops the same runs on the reduced form with its exact derivatives,
//! and the shapes' derivatives are mapped back, `dφ = dN z + N dz` ([`super::loops`]).

use nalgebra::{DMatrix, DVector};

use super::{REPEATED_GAP, Sensitivities};
use crate::error::AnalysisError;
use crate::linearize::Linearization;
use crate::modes::{ModeKind, undamped_modes};

/// The derivatives of one elastic mode's shape and modal damping ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDampingSensitivity {
    /// Index of the mode in [`crate::UndampedModes::modes`].
    pub mode: usize,
    /// `ζ = φᵀ C φ / (2 ω)`.
    pub damping_ratio: f64,
    /// `true` when the root is repeated: no derivative is given.
    pub repeated: bool,
    /// `dφ/dp_k` of the mass-normalized shape (as the modes give it, largest component
    /// positive), one per parameter (empty when repeated).
    pub d_shape: Vec<DVector<f64>>,
    /// `dζ/dp_k`, one per parameter (empty when repeated).
    pub d_damping_ratio: Vec<f64>,
}

impl Sensitivities {
    /// The derivatives of the elastic modes' shapes and modal damping ratios of `lin` (see
    /// [the module docs](self::super::eigenvectors)), ascending in `ω²`.
    pub fn modal_damping(
        &self,
        lin: &Linearization,
    ) -> Result<Vec<ModalDampingSensitivity>, AnalysisError> {
        if lin.loops.is_some() {
            return self.loop_modal_damping(lin);
        }
        let modes = undamped_modes(lin)?;
        let k = (&lin.stiffness + lin.stiffness.transpose()) * 0.5;
        let (m, c) = (&lin.mass, &lin.damping);
        let n = lin.dof();
        let mut out = Vec::new();
        for (r, mode) in modes.modes.iter().enumerate() {
            if mode.kind != ModeKind::Elastic {
                continue;
            }
            let lambda = mode.omega_squared;
            let zeta = mode.damping_ratio.unwrap_or(0.0);
            let repeated = modes.modes.iter().enumerate().any(|(j, o)| {
                j != r && (o.omega_squared - lambda).abs() <= REPEATED_GAP * lambda.abs()
            });
            if repeated {
                out.push(ModalDampingSensitivity {
                    mode: r,
                    damping_ratio: zeta,
                    repeated,
                    d_shape: Vec::new(),
                    d_damping_ratio: Vec::new(),
                });
                continue;
            }
            let phi = DVector::from_column_slice(&mode.shape);
            let pivot = phi.iamax();
            let keep: Vec<usize> = (0..n).filter(|&i| i != pivot).collect();
            let a = &k - m * lambda;
            let reduced = DMatrix::from_fn(n - 1, n - 1, |i, j| a[(keep[i], keep[j])]);
            let lu = reduced.lu();
            let omega = mode.omega;
            let c_phi = c * &phi;
            let (mut d_shape, mut d_zeta) = (Vec::new(), Vec::new());
            for j in 0..self.params.len() {
                let (dk, dm, dc) = (&self.stiffness[j], &self.mass[j], &self.damping[j]);
                let dk = (dk + dk.transpose()) * 0.5;
                let d_lambda = phi.dot(&((&dk - dm * lambda) * &phi));
                let f = -((&dk - dm * lambda - m * d_lambda) * &phi);
                let rhs = DVector::from_fn(n - 1, |i, _| f[keep[i]]);
                // One coordinate: nothing is left once the pivot is struck out, `v = 0`.
                let w = if keep.is_empty() {
                    rhs
                } else {
                    lu.solve(&rhs).ok_or(AnalysisError::EigenNoConvergence {
                        matrix: "K − ω² M with one row and column struck out",
                        size: n - 1,
                    })?
                };
                let mut v = DVector::zeros(n);
                for (i, &row) in keep.iter().enumerate() {
                    v[row] = w[i];
                }
                let cc = -phi.dot(&(m * &v)) - 0.5 * phi.dot(&(dm * &phi));
                let dphi = v + &phi * cc;
                let d_omega = d_lambda / (2.0 * omega);
                let dz = (2.0 * dphi.dot(&c_phi) + phi.dot(&(dc * &phi))) / (2.0 * omega)
                    - zeta * d_omega / omega;
                d_shape.push(dphi);
                d_zeta.push(dz);
            }
            out.push(ModalDampingSensitivity {
                mode: r,
                damping_ratio: zeta,
                repeated,
                d_shape,
                d_damping_ratio: d_zeta,
            });
        }
        Ok(out)
    }
}

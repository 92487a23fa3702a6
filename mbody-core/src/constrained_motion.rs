//! The constrained equations of motion of a model with closed loops, for time integration.
//!
//! Convention, as everywhere: `M q̈ + Φ_qᵀ λ = Q`, `Φ(q) = 0`. Differentiating the constraint
//! twice, `Φ_q q̈ = −γ` with `γ = (Φ_q q̇)_q q̇`, gives the bordered (index-1) system
//!
//! ```text
//! [ M    Φ_qᵀ ] [ q̈ ]   [ Q                          ]
//! [ Φ_q  0    ] [ λ  ] = [ −γ − 2α Φ_q q̇ − β² Φ      ]
//! ```
//!
//! whose last terms are Baumgarte's stabilization: the constraint error obeys
//! `Φ̈ + 2α Φ̇ + β² Φ = 0` instead of `Φ̈ = 0`, so drift decays (critically damped for
//! `α = β`) rather than growing linearly; `α = β = 0` is the plain index-1 system. The system is
//! solved by SVD, so a redundant constraint (a rank-deficient `Φ_q`) gives the minimum-norm
//! multipliers.
//!
//! **Projection.** After a step, [`project`] returns the configuration to `Φ = 0` and the rates
//! to `Φ_q q̇ = 0` by the minimum-norm corrections of [`crate::assembly`] (nothing held): the
//! standard coordinate projection, which keeps the constraint residual at the assembly
//! tolerance whatever the integrator's error.
//!
//! **Use in a simulation.** The right-hand side of the first-order system `(q, q̇)` is
//! `(q̇, q̈)` with `q̈` from [`accelerations`]; after each accepted step the integrator calls
//! [`project`] and continues from its result; the multipliers give the joint forces on the way
//! ([`crate::joints`]).

use nalgebra::{DMatrix, DVector};

use crate::assembly::{Assembly, assemble};
use crate::error::AnalysisError;
use crate::model::{Model, State};
use crate::partition::RANK_TOL;

/// Baumgarte's stabilization rates (1/s): `Φ̈ + 2α Φ̇ + β² Φ = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Baumgarte {
    /// `α` (1/s), on the velocity error.
    pub alpha: f64,
    /// `β` (1/s), on the position error.
    pub beta: f64,
}

/// The accelerations and multipliers of the bordered system.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedAccelerations {
    /// `q̈`, one per coordinate.
    pub qdd: Vec<f64>,
    /// `λ`, one per constraint equation.
    pub lambda: Vec<f64>,
}

/// `q̈` and `λ` at the state `s` (reads `t, q, q̇, u, u̇`) from the bordered system with the
/// stabilization `stab` (see the module docs).
pub fn accelerations<M: Model>(
    model: &M,
    p: &M::Params,
    s: &State,
    stab: Baumgarte,
    scratch: &mut M::Scratch,
) -> Result<ConstrainedAccelerations, AnalysisError> {
    if !(stab.alpha.is_finite() && stab.beta.is_finite() && stab.alpha >= 0.0 && stab.beta >= 0.0) {
        return Err(AnalysisError::InvalidOption {
            option: "Baumgarte rates",
            value: format!("alpha {}, beta {}", stab.alpha, stab.beta),
            expected: "finite rates of at least 0 (1/s)",
        });
    }
    let info = model.info();
    let (n, r) = (info.coordinates.len(), info.equation_count());
    let (mut m, mut q, mut jac) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; r * n]);
    let (mut phi, mut gamma) = (vec![0.0; r], vec![0.0; r]);
    let config = State::configuration(s.q);
    model.mass_matrix(p, &config, scratch, &mut m)?;
    model.forces(p, s, scratch, &mut q)?;
    model.constraints(p, &config, scratch, &mut phi)?;
    model.constraint_jacobian(p, &config, scratch, &mut jac)?;
    model.velocity_product(p, &State { qd: s.qd, ..config }, scratch, &mut gamma)?;
    let jq = DMatrix::from_column_slice(r, n, &jac);
    let rate = &jq * DVector::from_column_slice(s.qd);
    let mut a = DMatrix::zeros(n + r, n + r);
    a.view_mut((0, 0), (n, n))
        .copy_from(&DMatrix::from_column_slice(n, n, &m));
    a.view_mut((0, n), (n, r)).copy_from(&jq.transpose());
    a.view_mut((n, 0), (r, n)).copy_from(&jq);
    let mut rhs = DVector::zeros(n + r);
    rhs.rows_mut(0, n).copy_from_slice(&q);
    for i in 0..r {
        rhs[n + i] = -gamma[i] - 2.0 * stab.alpha * rate[i] - stab.beta * stab.beta * phi[i];
    }
    let svd = a.svd(true, true);
    let eps = RANK_TOL * svd.singular_values.max();
    let x = svd
        .solve(&rhs, eps)
        .map_err(|_| AnalysisError::EigenNoConvergence {
            matrix: "bordered mass matrix",
            size: n + r,
        })?;
    if let Some((i, &v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "constrained acceleration",
            name: info.name.clone(),
            index: i,
            value: v,
        });
    }
    Ok(ConstrainedAccelerations {
        qdd: x.rows(0, n).iter().copied().collect(),
        lambda: x.rows(n, r).iter().copied().collect(),
    })
}

/// Returns `q` to `Φ = 0` and `qd` to `Φ_q q̇ = 0` by minimum-norm corrections (module docs).
pub fn project<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    qd: &[f64],
) -> Result<Assembly, AnalysisError> {
    assemble(model, p, q, qd, &[])
}

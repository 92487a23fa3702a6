//! The settled deviation of a linearized model after a constant step of its inputs.
//!
//! After the last step the inputs are constant, so the linear response of
//! `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇` tends to the solution of
//!
//! ```text
//! K δq = B_u δu.
//! ```
//!
//! With `K = V Λ Vᵀ` (symmetric eigen) and the zero-stiffness directions `Z` (the eigenvectors
//! with `|λ| <= tol · max|λ|`):
//! * `Z` empty (`K` regular): `δq = K⁻¹ B_u δu`, solved directly (LU);
//! * otherwise the step must leave every `z ∈ Z` alone: `C z = 0`, `zᵀB_u = 0`, `zᵀB_ud = 0`
//!   (relative to the size of each matrix, `1e-9`). Then the momentum `zᵀM δq̇` starts at 0
//!   and stays 0 (`zᵀ` of the equations of motion is `d/dt (zᵀM δq̇) = 0`), so `zᵀM δq = 0` for
//!   all time: `δq` is a solution on the complement of `Z` plus `Z a` with
//!   `(ZᵀMZ) a = −ZᵀM δq`. A direction the step drives is returned instead: along it the model
//!   drifts and has no settled state.
//!
//! The solution on the complement: with coordinates `H` held at zero (those pinned in the
//! equilibrium search, say) such that `K_FF` of the others is regular, `K_FF δq_F = b_F` by LU
//! (any particular solution serves, since `b ⟂ Z` and the correction fixes the `Z` part);
//! otherwise the least-norm one, `Σ_{λᵢ ≠ 0} vᵢ vᵢᵀ b / λᵢ`.
//!
//! For a model with closed loops the same is solved in the independent coordinates,
//! `K_r δz = Nᵀ B_u δu` ([`Linearization::reduced`]), the held coordinates that are
//! independent held there, and mapped back, `δq = N δz`; the residual is that of the reduced
//! equations.
//!
//! The result is independent of any time response and serves as its reference. It is the
//! static answer: whether the response gets there (a stable equilibrium) is for
//! [`stability`](mod@crate::stability) to say.

use nalgebra::{DMatrix, DVector};

use crate::direction::CoordinateDirection;
use crate::error::AnalysisError;
use crate::linearize::Linearization;

/// The settled state of a linearized model (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum SettledState {
    /// The settled deviation of a unit step of each input alone, one vector per input.
    Settled {
        /// `δq` per unit step of input `j`, one entry per coordinate.
        per_input: Vec<DVector<f64>>,
        /// `|K Σδq − Σ B_u e_j|∞ / |Σ B_u e_j|∞`: how well the sum solves the equations.
        residual: f64,
    },
    /// An input step drives this zero-stiffness direction: the model drifts along it.
    Drifts {
        /// The direction, with the coordinates it moves.
        direction: CoordinateDirection,
    },
}

/// The settled state of `lin` with zero-stiffness threshold `tol` (relative to the largest
/// `|λ|` of `K`, as [`EquilibriumOptions::tol_null`](crate::EquilibriumOptions)), the
/// coordinates `held` (indices) at zero in the solution on the complement where their
/// complement's stiffness is regular (see the module docs).
pub fn settled_state(
    lin: &Linearization,
    tol: f64,
    held: &[usize],
) -> Result<SettledState, AnalysisError> {
    if !(tol.is_finite() && (0.0..1.0).contains(&tol)) {
        return Err(AnalysisError::InvalidOption {
            option: "tol",
            value: tol.to_string(),
            expected: "a relative threshold in [0, 1)",
        });
    }
    if let Some(map) = &lin.loops {
        let red = lin.reduced()?;
        let held_r: Vec<usize> = (0..map.independent.len())
            .filter(|&c| held.contains(&map.independent[c]))
            .collect();
        return Ok(match settled_state(&red, tol, &held_r)? {
            SettledState::Settled {
                per_input,
                residual,
            } => SettledState::Settled {
                per_input: per_input.iter().map(|z| &map.basis * z).collect(),
                residual,
            },
            SettledState::Drifts { direction } => {
                let v = &map.basis * DVector::from_column_slice(&direction.vector);
                SettledState::Drifts {
                    direction: CoordinateDirection::new(0.0, v.as_slice(), &lin.coordinates),
                }
            }
        });
    }
    lin.validate()?;
    let n = lin.dof();
    let (lambda, v) = crate::eigen::symmetric(&lin.stiffness, "stiffness matrix")?;
    let lmax = lambda.iter().fold(0.0_f64, |a, &l| a.max(l.abs()));
    let is_zero = |l: f64| l.abs() <= tol * lmax;
    let zs: Vec<DVector<f64>> = (0..n)
        .filter(|&i| is_zero(lambda[i]))
        .map(|i| v.column(i).into_owned())
        .collect();
    let scale = |m: &DMatrix<f64>| m.amax().max(f64::MIN_POSITIVE);
    for z in &zs {
        let drives = (&lin.damping * z).amax() > 1e-9 * scale(&lin.damping)
            || (lin.b_u.transpose() * z).amax() > 1e-9 * scale(&lin.b_u)
            || (lin.b_ud.transpose() * z).amax() > 1e-9 * scale(&lin.b_ud);
        if drives {
            let direction = CoordinateDirection::new(0.0, z.as_slice(), &lin.coordinates);
            return Ok(SettledState::Drifts { direction });
        }
    }
    let correction = if zs.is_empty() {
        None
    } else {
        crate::eigen::mass_cholesky(&lin.mass, &lin.coordinates)?;
        let z = DMatrix::from_columns(&zs);
        let mz = &lin.mass * &z;
        let g = z.transpose() * &mz;
        Some((z, mz, g.lu()))
    };
    let free: Vec<usize> = (0..n).filter(|i| !held.contains(i)).collect();
    let k = &lin.stiffness;
    let kff = DMatrix::from_fn(free.len(), free.len(), |a, b| k[(free[a], free[b])]).lu();
    let direct = (kff.is_invertible() && (zs.is_empty() || !held.is_empty())).then_some(kff);
    let mut per_input = Vec::with_capacity(lin.inputs.len());
    let mut total = DVector::zeros(n);
    let mut force_total = DVector::zeros(n);
    for j in 0..lin.inputs.len() {
        let b = lin.b_u.column(j).into_owned();
        let mut dq = DVector::zeros(n);
        let rhs = DVector::from_iterator(free.len(), free.iter().map(|&i| b[i]));
        match direct.as_ref().and_then(|lu| lu.solve(&rhs)) {
            Some(x) => {
                for (a, &i) in free.iter().enumerate() {
                    dq[i] = x[a];
                }
            }
            None => {
                for i in (0..n).filter(|&i| !is_zero(lambda[i])) {
                    let vi = v.column(i);
                    dq += vi * (vi.dot(&b) / lambda[i]);
                }
            }
        }
        if let Some((z, mz, g)) = &correction {
            // ZᵀMZ is positive definite with M (orthonormal Z), so the solve succeeds.
            if let Some(a) = g.solve(&-(mz.transpose() * &dq)) {
                dq += z * a;
            }
        }
        total += &dq;
        force_total += b;
        per_input.push(dq);
    }
    if let Some((i, &x)) = total.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "settled deviation",
            name: lin.coordinates[i].to_string(),
            index: i,
            value: x,
        });
    }
    let residual = if lin.inputs.is_empty() {
        0.0
    } else {
        (&lin.stiffness * &total - &force_total).amax() / force_total.amax().max(f64::MIN_POSITIVE)
    };
    Ok(SettledState::Settled {
        per_input,
        residual,
    })
}

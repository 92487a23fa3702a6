//! Assembly of a model with closed loops: positions and velocities that satisfy the loops, and
//! the branch they are on.
//!
//! **Positions.** From the given coordinates, with the coordinates `H` held at their values,
//! Gauss–Newton steps on the others `F` solve `Φ(q) = 0`:
//!
//! ```text
//! Δq_F = −Φ_{q,F}⁺ Φ(q)      (the minimum-norm step, by SVD)
//! ```
//!
//! Each step is the smallest change that closes the loops to first order, so the iteration
//! stays on the branch nearest the given values (the open or the crossed four-bar, as written).
//! It stops when the row-scaled residual `max_i |Φ_i| / max_j |(Φ_q)_ij|` is at most
//! [`ASSEMBLY_TOL`], and fails with [`AnalysisError::AssemblyFailed`] (which loop misses, and
//! by how much) when the residual stops falling.
//!
//! **Velocities.** With `q̇_H` held, the minimum-norm change of the given `q̇_F` that satisfies
//! `Φ_q q̇ = 0`: `q̇_F ← q̇_F − Φ_{q,F}⁺ Φ_q q̇`.
//!
//! **Branch.** At the assembled configuration the coordinates are partitioned
//! ([`crate::partition`], the held ones independent) and the sign of the dependent block's
//! determinant recorded in a [`Branch`]. [`Branch::check`] evaluates the same block at a later
//! configuration: the same sign is the same branch; the opposite sign means the motion passed
//! a toggle position (or jumped) onto the other branch; a row-scaled determinant of size at most
//! [`TOGGLE_TOL`] is a toggle position itself, where the branch is undecided.

use nalgebra::{DMatrix, DVector};

use crate::constrained::scaled_residual;
use crate::error::AnalysisError;
use crate::evaluate::{check_parameters, check_vector};
use crate::model::{Model, State};
use crate::partition::{Partition, RANK_TOL};

/// The row-scaled constraint residual (m or rad) at which the assembly stops.
pub const ASSEMBLY_TOL: f64 = 1e-12;

/// A row-scaled dependent determinant of at most this size is a toggle position.
pub const TOGGLE_TOL: f64 = 1e-8;

/// The assembly branch: which coordinates are dependent and the sign of their block.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The partition of the coordinates at the assembled configuration.
    pub partition: Partition,
    /// The dependent coordinates, by name.
    pub dependent: Vec<String>,
    /// The sign of `det Φ_d` there: `1` or `−1`.
    pub sign: f64,
}

/// What [`Branch::check`] found at a configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BranchCheck {
    /// `det Φ_d` has the branch's sign.
    Same {
        /// The row-scaled determinant.
        determinant: f64,
    },
    /// `det Φ_d` has the opposite sign: the configuration is on another branch.
    Flipped {
        /// The row-scaled determinant.
        determinant: f64,
    },
    /// `|det Φ_d|` is at most [`TOGGLE_TOL`]: a toggle position, where the branches meet.
    Toggle {
        /// The row-scaled determinant.
        determinant: f64,
    },
}

impl Branch {
    /// The branch check at the configuration `q` (see the module docs).
    pub fn check<M: Model>(
        &self,
        model: &M,
        p: &M::Params,
        q: &[f64],
    ) -> Result<BranchCheck, AnalysisError> {
        let info = model.info();
        check_vector("q", "coordinate", &info.coordinate_names(), q)?;
        let (n, r) = (q.len(), info.equation_count());
        let mut jac = vec![0.0; r * n];
        model.constraint_jacobian(p, &State::configuration(q), &mut model.scratch(), &mut jac)?;
        let determinant = self.partition.scaled_determinant(&jac, r)?;
        Ok(if determinant.abs() <= TOGGLE_TOL {
            BranchCheck::Toggle { determinant }
        } else if determinant * self.sign > 0.0 {
            BranchCheck::Same { determinant }
        } else {
            BranchCheck::Flipped { determinant }
        })
    }
}

/// An assembled configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembly {
    /// The coordinates, `Φ(q) = 0`.
    pub q: Vec<f64>,
    /// The rates, `Φ_q q̇ = 0`.
    pub qd: Vec<f64>,
    /// The coordinates held at their given values.
    pub held: Vec<String>,
    /// The coordinates solved for (all the others).
    pub solved: Vec<String>,
    /// The row-scaled constraint residual at `q` (m or rad).
    pub residual: f64,
    /// The row-scaled velocity residual `|Φ_q q̇|` (m/s or rad/s).
    pub velocity_residual: f64,
    /// Gauss–Newton iterations taken.
    pub iterations: usize,
    /// The branch of the assembled configuration.
    pub branch: Branch,
}

/// The minimum-norm solution of `A x = b` (SVD, singular values below `RANK_TOL` of the
/// largest dropped), each equation (row of `A` and `b`) first scaled to a largest entry of 1:
/// metres and radians made comparable for the rank decision, the solution of a consistent
/// system unchanged.
fn min_norm(mut a: DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let mut b = b.clone();
    for (i, mut row) in a.row_iter_mut().enumerate() {
        let big = row.amax();
        if big > 0.0 {
            row /= big;
            b[i] /= big;
        }
    }
    let svd = a.svd(true, true);
    let eps = RANK_TOL * svd.singular_values.max();
    svd.solve(&b, eps).ok()
}

/// Assembles `q` and `qd` (given values, every coordinate) with the coordinates `held` at their
/// given values (see the module docs).
pub fn assemble<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    qd: &[f64],
    held: &[String],
) -> Result<Assembly, AnalysisError> {
    check_parameters(model, p)?;
    let info = model.info();
    let names = info.coordinate_names();
    check_vector("q", "coordinate", &names, q)?;
    check_vector("qd", "coordinate rate", &names, qd)?;
    let mut held_idx = Vec::new();
    for h in held {
        match info.coordinate_index(h) {
            Some(i) => held_idx.push(i),
            None => {
                return Err(AnalysisError::UnknownCoordinate {
                    name: h.clone(),
                    valid: names.clone(),
                });
            }
        }
    }
    let (n, r) = (names.len(), info.equation_count());
    let free: Vec<usize> = (0..n).filter(|i| !held_idx.contains(i)).collect();
    let mut scratch = model.scratch();
    let mut q = q.to_vec();
    let (mut phi, mut jac) = (vec![0.0; r], vec![0.0; r * n]);
    let mut eval = |q: &[f64], phi: &mut [f64], jac: &mut [f64]| -> Result<f64, AnalysisError> {
        model.constraints(p, &State::configuration(q), &mut scratch, phi)?;
        model.constraint_jacobian(p, &State::configuration(q), &mut scratch, jac)?;
        let s = scaled_residual(phi, jac, r);
        if s.is_finite() {
            Ok(s)
        } else {
            Err(AnalysisError::NotFinite {
                what: "constraint residual",
                name: info.name.clone(),
                index: 0,
                value: s,
            })
        }
    };
    let mut residual = eval(&q, &mut phi, &mut jac)?;
    let mut iterations = 0;
    let failed = |residual: f64, phi: &[f64]| {
        let worst = info
            .loops
            .iter()
            .flat_map(|l| (l.first..l.first + l.equations).map(move |i| (l.name.clone(), i)))
            .filter(|(_, i)| *i < phi.len())
            .map(|(name, i)| (name, phi[i]))
            .fold((String::new(), 0.0_f64), |a, b| {
                if b.1.abs() > a.1.abs() { b } else { a }
            });
        AnalysisError::AssemblyFailed {
            residual,
            worst,
            held: held.to_vec(),
        }
    };
    while residual > ASSEMBLY_TOL {
        if iterations >= 50 || free.is_empty() {
            return Err(failed(residual, &phi));
        }
        let a = DMatrix::from_fn(r, free.len(), |i, c| jac[i + free[c] * r]);
        let step = min_norm(a, &-DVector::from_column_slice(&phi))
            .ok_or_else(|| failed(residual, &phi))?;
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let mut q_try = q.clone();
            for (c, &i) in free.iter().enumerate() {
                q_try[i] += alpha * step[c];
            }
            let (mut p_try, mut j_try) = (vec![0.0; r], vec![0.0; r * n]);
            if let Ok(s) = eval(&q_try, &mut p_try, &mut j_try)
                && s < residual
            {
                accepted = Some((q_try, p_try, j_try, s));
                break;
            }
            alpha *= 0.5;
        }
        let Some((q_new, p_new, j_new, s)) = accepted else {
            return Err(failed(residual, &phi));
        };
        (q, phi, jac, residual) = (q_new, p_new, j_new, s);
        iterations += 1;
    }
    let jq = DMatrix::from_column_slice(r, n, &jac);
    let mut v = DVector::from_column_slice(qd);
    let a = DMatrix::from_fn(r, free.len(), |i, c| jac[i + free[c] * r]);
    if let Some(dv) = min_norm(a, &-(&jq * &v)) {
        for (c, &i) in free.iter().enumerate() {
            v[i] += dv[c];
        }
    }
    let rate = jq * &v;
    let velocity_residual = scaled_residual(rate.as_slice(), &jac, r);
    let partition = Partition::of(&jac, r, &names, &held_idx)?;
    let sign = partition.determinant_sign;
    let branch = Branch {
        dependent: partition
            .dependent
            .iter()
            .map(|&i| names[i].clone())
            .collect(),
        partition,
        sign,
    };
    Ok(Assembly {
        q,
        qd: v.iter().copied().collect(),
        held: held.to_vec(),
        solved: free.iter().map(|&i| names[i].clone()).collect(),
        residual,
        velocity_residual,
        iterations,
        branch,
    })
}

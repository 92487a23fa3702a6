//! Coordinate partitioning of the constraint Jacobian: which coordinates are independent.
//!
//! The `r` loop equations `Φ(q) = 0` of a model with `n` coordinates leave `f = n − rank Φ_q`
//! independent motions. Coordinate partitioning splits the coordinates into `f` independent
//! ones `q_i` and `rank Φ_q` dependent ones `q_d` such that the dependent block `Φ_d = ∂Φ/∂q_d`
//! (of the independent equations) is regular; then every motion that keeps `Φ = 0` to first
//! order is
//!
//! ```text
//! δq = N δq_i,     N = [ I ; −Φ_d⁻¹ Φ_i ]      (rows of q_i, then of q_d, in coordinate order)
//! ```
//!
//! so the reduced coordinates are coordinates of the model, with their names and units, and
//! `Φ_q N = 0`.
//!
//! **Choice.** Each row of `Φ_q` is scaled to a largest entry of 1 (metres and radians made
//! comparable row by row), then Gaussian elimination with complete pivoting picks, step by
//! step, the largest remaining entry: its column becomes dependent, its row an independent
//! equation. That keeps `Φ_d` as well conditioned as the greedy choice can. Coordinates the
//! caller holds (the ones it drives or pins) are never chosen as dependent. Elimination stops
//! when the largest remaining entry is at most [`RANK_TOL`]: the equations left are dependent
//! on the chosen ones (a redundant constraint, or a toggle position where `Φ_q` loses rank).
//!
//! **Branch.** The sign of `det Φ_d` (equation rows in statement order, dependent columns in
//! coordinate order) tells the assembly branches of a loop apart: the open and the crossed
//! four-bar have opposite signs, and a configuration reached continuously stays on its branch
//! until `det Φ_d` passes through zero, a toggle position.

use nalgebra::DMatrix;

use crate::error::AnalysisError;

/// The largest remaining entry of the row-scaled Jacobian at or below which the remaining
/// equations count as dependent.
pub const RANK_TOL: f64 = 1e-9;

/// A split of the coordinates into independent and dependent ones (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    /// Indices of the independent coordinates, ascending.
    pub independent: Vec<usize>,
    /// Indices of the dependent coordinates, ascending.
    pub dependent: Vec<usize>,
    /// The independent equations (rows of `Φ`), ascending.
    pub equations: Vec<usize>,
    /// `N`, `n × f`: `δq = N δq_i` keeps `Φ = 0` to first order.
    pub basis: DMatrix<f64>,
    /// The sign of `det Φ_d`: `1` or `−1`.
    pub determinant_sign: f64,
}

impl Partition {
    /// The partition of the `r × n` Jacobian `jac` (column-major) that keeps the coordinates
    /// `held` (indices) independent. `names` names the coordinates, for the error.
    pub fn of(
        jac: &[f64],
        r: usize,
        names: &[String],
        held: &[usize],
    ) -> Result<Partition, AnalysisError> {
        let n = names.len();
        crate::model::check_len("constraint Jacobian", jac.len(), r * n)?;
        let full = DMatrix::from_column_slice(r, n, jac);
        let mut a = full.clone();
        for mut row in a.row_iter_mut() {
            let big = row.amax();
            if big > 0.0 {
                row /= big;
            }
        }
        let mut rows: Vec<usize> = (0..r).collect();
        let mut cols: Vec<usize> = (0..n).filter(|j| !held.contains(j)).collect();
        let (mut equations, mut dependent) = (Vec::new(), Vec::new());
        loop {
            let mut best: Option<(usize, usize, f64)> = None;
            for (ri, &i) in rows.iter().enumerate() {
                for (cj, &j) in cols.iter().enumerate() {
                    let v = a[(i, j)].abs();
                    if best.is_none_or(|b| v > b.2) {
                        best = Some((ri, cj, v));
                    }
                }
            }
            let Some((ri, cj, v)) = best else { break };
            if v <= RANK_TOL {
                break;
            }
            let (pi, pj) = (rows.swap_remove(ri), cols.swap_remove(cj));
            let pivot = a[(pi, pj)];
            for &i in &rows {
                let f = a[(i, pj)] / pivot;
                if f != 0.0 {
                    for j in 0..n {
                        let d = f * a[(pi, j)];
                        a[(i, j)] -= d;
                    }
                }
            }
            equations.push(pi);
            dependent.push(pj);
        }
        if let Some(&row) = rows.first() {
            let rank_left = rows.iter().any(|&i| {
                (0..n)
                    .filter(|j| held.contains(j))
                    .any(|j| a[(i, j)].abs() > RANK_TOL)
            });
            if rank_left {
                let held_names: Vec<&str> = held.iter().map(|&j| names[j].as_str()).collect();
                return Err(AnalysisError::InvalidOption {
                    option: "held coordinates",
                    value: format!(
                        "{} (constraint equation {row} is then fixed by them alone)",
                        held_names.join(", ")
                    ),
                    expected: "coordinates that the loops leave free to choose: hold fewer, or others",
                });
            }
        }
        equations.sort_unstable();
        dependent.sort_unstable();
        let independent: Vec<usize> = (0..n).filter(|j| !dependent.contains(j)).collect();
        let k = dependent.len();
        let phi_d = DMatrix::from_fn(k, k, |a, b| full[(equations[a], dependent[b])]);
        let phi_i = DMatrix::from_fn(k, independent.len(), |a, b| {
            full[(equations[a], independent[b])]
        });
        let lu = phi_d.lu();
        let det = lu.determinant();
        let solved = lu.solve(&phi_i).ok_or(AnalysisError::EigenNoConvergence {
            matrix: "dependent block of the constraint Jacobian",
            size: k,
        })?;
        let mut basis = DMatrix::zeros(n, independent.len());
        for (c, &j) in independent.iter().enumerate() {
            basis[(j, c)] = 1.0;
        }
        for (a, &j) in dependent.iter().enumerate() {
            for c in 0..independent.len() {
                basis[(j, c)] = -solved[(a, c)];
            }
        }
        Ok(Partition {
            independent,
            dependent,
            equations,
            basis,
            determinant_sign: if det < 0.0 { -1.0 } else { 1.0 },
        })
    }

    /// `det Φ_d` of the same rows and dependent columns in another Jacobian `jac` (`r × n`,
    /// column-major), each row scaled to a largest entry of 1 over all its columns (the sign
    /// is that of the unscaled determinant; its size compares with 1, zero at a toggle).
    pub fn scaled_determinant(&self, jac: &[f64], r: usize) -> Result<f64, AnalysisError> {
        let n = self.independent.len() + self.dependent.len();
        crate::model::check_len("constraint Jacobian", jac.len(), r * n)?;
        let full = DMatrix::from_column_slice(r, n, jac);
        let k = self.dependent.len();
        let block = DMatrix::from_fn(k, k, |a, b| {
            let row = self.equations[a];
            let big = full.row(row).amax();
            let v = full[(row, self.dependent[b])];
            if big > 0.0 { v / big } else { v }
        });
        Ok(block.determinant())
    }
}

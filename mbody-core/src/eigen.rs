//! Eigenvalue helpers on top of nalgebra (crate-private).
//!
//! * [`symmetric`]: `A = V Λ Vᵀ` of the symmetrized `(A + Aᵀ)/2`, eigenvalues ascending, the
//!   columns of `V` in the same order.
//! * [`general`]: the eigenvalues of a real square matrix from its real Schur form
//!   `A = Z T Zᵀ`, `T` quasi upper triangular: a 1 x 1 diagonal block is a real eigenvalue, a
//!   2 x 2 block `[[a, b], [c, d]]` gives `(a + d)/2 ± sqrt(((a − d)/2)² + b c)` (real or a
//!   conjugate pair).
//! * [`mass_cholesky`]: `M = L Lᵀ`, or the typed error that says which direction has no mass.

use nalgebra::{Cholesky, Complex, DMatrix, Dyn};

use crate::error::AnalysisError;

fn max_iterations(n: usize) -> usize {
    10_000 + 1_000 * n
}

/// Eigen decomposition of the symmetric part of `a`, eigenvalues ascending.
pub(crate) fn symmetric(
    a: &DMatrix<f64>,
    matrix: &'static str,
) -> Result<(Vec<f64>, DMatrix<f64>), AnalysisError> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Vec::new(), DMatrix::zeros(0, 0)));
    }
    let sym = (a + a.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::try_new(sym, f64::EPSILON, max_iterations(n))
        .ok_or(AnalysisError::EigenNoConvergence { matrix, size: n })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let vectors = DMatrix::from_fn(n, n, |r, c| eig.eigenvectors[(r, order[c])]);
    Ok((values, vectors))
}

/// Eigenvalues of a general real square matrix, in the order of its Schur form.
pub(crate) fn general(
    a: &DMatrix<f64>,
    matrix: &'static str,
) -> Result<Vec<Complex<f64>>, AnalysisError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let schur = a
        .clone()
        .try_schur(f64::EPSILON, max_iterations(n))
        .ok_or(AnalysisError::EigenNoConvergence { matrix, size: n })?;
    let (_, t) = schur.unpack();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            let half_trace = 0.5 * (a + d);
            let half_diff = 0.5 * (a - d);
            let disc = half_diff * half_diff + b * c;
            if disc >= 0.0 {
                let s = disc.sqrt();
                out.push(Complex::new(half_trace + s, 0.0));
                out.push(Complex::new(half_trace - s, 0.0));
            } else {
                let s = (-disc).sqrt();
                out.push(Complex::new(half_trace, s));
                out.push(Complex::new(half_trace, -s));
            }
            i += 2;
        } else {
            out.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
        }
    }
    Ok(out)
}

/// Cholesky factor of the symmetrized mass matrix, or the error that names the massless
/// direction.
pub(crate) fn mass_cholesky(
    mass: &DMatrix<f64>,
    names: &[String],
) -> Result<Cholesky<f64, Dyn>, AnalysisError> {
    let sym = (mass + mass.transpose()) * 0.5;
    let (values, vectors) = symmetric(&sym, "mass matrix")?;
    let largest = values.iter().fold(0.0_f64, |a, &v| a.max(v.abs()));
    // A pivot this small relative to the largest mass makes q̈ meaningless even if Cholesky
    // technically succeeds.
    let floor = 1e-14 * largest;
    let smallest = values.first().copied().unwrap_or(1.0);
    if smallest > floor
        && let Some(c) = Cholesky::new(sym)
    {
        return Ok(c);
    }
    let column: Vec<f64> = if vectors.ncols() > 0 {
        vectors.column(0).iter().copied().collect()
    } else {
        Vec::new()
    };
    let dir = crate::direction::CoordinateDirection::new(smallest, &column, names);
    Err(AnalysisError::MassMatrixNotPositiveDefinite {
        smallest_eigenvalue: smallest,
        coordinate: dir
            .components
            .first()
            .map_or_else(|| "?".to_string(), |c| c.0.clone()),
        direction: dir.components,
    })
}

/// An allocation-free Cholesky factorization `A = L Lᵀ` of a small symmetric positive definite
/// matrix, for the inner loop of the simulation. `L` is stored by rows, so that every inner
/// product runs over contiguous memory.
#[derive(Debug, Clone)]
pub(crate) struct SmallCholesky {
    n: usize,
    l: Vec<f64>,
    /// `1 / l_jj`: multiplications instead of divisions in the inner loops.
    inv: Vec<f64>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl SmallCholesky {
    pub(crate) fn new(n: usize) -> Self {
        SmallCholesky {
            n,
            l: vec![0.0; n * n],
            inv: vec![0.0; n],
        }
    }

    /// Factors `a` (`n x n`, column-major, lower triangle read); `false` when a pivot is not
    /// positive and finite.
    pub(crate) fn factor(&mut self, a: &[f64]) -> bool {
        let n = self.n;
        for j in 0..n {
            let (done, rest) = self.l.split_at_mut(j * n);
            let row_j = &mut rest[..n];
            // Row j of L: l_jk = (a_jk − Σ_{i<k} l_ji l_ki) / l_kk for k < j.
            for k in 0..j {
                let row_k = &done[k * n..k * n + n];
                row_j[k] = (a[j + k * n] - dot(&row_j[..k], &row_k[..k])) * self.inv[k];
            }
            let d = a[j + j * n] - dot(&row_j[..j], &row_j[..j]);
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            row_j[j] = d.sqrt();
            self.inv[j] = 1.0 / row_j[j];
        }
        true
    }

    /// Solves `A x = b` in place with the last factorization.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let row = &self.l[i * n..i * n + n];
            b[i] = (b[i] - dot(&row[..i], &b[..i])) * self.inv[i];
        }
        for i in (0..n).rev() {
            let row = &self.l[i * n..i * n + n];
            b[i] *= self.inv[i];
            let x = b[i];
            for (bk, l) in b[..i].iter_mut().zip(&row[..i]) {
                *bk -= l * x;
            }
        }
    }
}

/// An allocation-free LU factorization with partial pivoting `P A = L U` of a small square
/// matrix, stored by rows (the Newton matrix of the simulation).
#[derive(Debug, Clone)]
pub(crate) struct SmallLu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
    /// `1 / u_kk`.
    inv: Vec<f64>,
}

impl SmallLu {
    pub(crate) fn new(n: usize) -> Self {
        SmallLu {
            n,
            lu: vec![0.0; n * n],
            perm: (0..n).collect(),
            inv: vec![0.0; n],
        }
    }

    /// Factors the matrix whose row-major entries `row_major` holds; `false` when singular.
    pub(crate) fn factor(&mut self, row_major: &[f64]) -> bool {
        let n = self.n;
        self.lu.copy_from_slice(row_major);
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            let (mut best, mut piv) = (0.0, k);
            for i in k..n {
                let v = self.lu[i * n + k].abs();
                if v > best {
                    best = v;
                    piv = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            if piv != k {
                for c in 0..n {
                    self.lu.swap(k * n + c, piv * n + c);
                }
                self.perm.swap(k, piv);
            }
            let (top, bottom) = self.lu.split_at_mut((k + 1) * n);
            let row_k = &top[k * n..];
            let inv = 1.0 / row_k[k];
            self.inv[k] = inv;
            for row_i in bottom.chunks_exact_mut(n) {
                let f = row_i[k] * inv;
                row_i[k] = f;
                if f != 0.0 {
                    for (a, b) in row_i[k + 1..].iter_mut().zip(&row_k[k + 1..]) {
                        *a -= f * b;
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place; `work` has length `n`. Both triangular solves go by columns
    /// (`x_i −= l_ik x_k` for every `i` once `x_k` is known), so that the updates of one
    /// column are independent of each other; by rows every entry would wait on a running sum.
    pub(crate) fn solve(&self, b: &mut [f64], work: &mut [f64]) {
        let n = self.n;
        for (w, &p) in work.iter_mut().zip(&self.perm) {
            *w = b[p];
        }
        for k in 0..n {
            let wk = work[k];
            if wk != 0.0 {
                for (i, w) in work.iter_mut().enumerate().take(n).skip(k + 1) {
                    *w -= self.lu[i * n + k] * wk;
                }
            }
        }
        for k in (0..n).rev() {
            work[k] *= self.inv[k];
            let wk = work[k];
            if wk != 0.0 {
                for (i, w) in work[..k].iter_mut().enumerate() {
                    *w -= self.lu[i * n + k] * wk;
                }
            }
        }
        b[..n].copy_from_slice(&work[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A matrix whose leading entries are small, so that partial pivoting must swap rows.
    fn matrix(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 7 + j * 13) % 17) as f64 - 8.0;
            if i == j {
                x * 1e-3
            } else {
                x + 0.5 * (i as f64 - j as f64)
            }
        })
    }

    #[test]
    fn small_lu_solves_as_the_general_lu_does() {
        for n in [1, 2, 5, 16, 28] {
            let a = matrix(n);
            let b = DVector::from_fn(n, |i, _| (i as f64).sin() + 1.0);
            let expected = a.clone().lu().solve(&b).expect("regular");
            let row_major: Vec<f64> = a.transpose().iter().copied().collect();
            let mut lu = SmallLu::new(n);
            assert!(lu.factor(&row_major));
            let (mut x, mut work) = (b.as_slice().to_vec(), vec![0.0; n]);
            lu.solve(&mut x, &mut work);
            let residual = (&a * DVector::from_vec(x.clone()) - &b).amax();
            let scale = expected.amax().max(1.0);
            assert!(
                residual <= 1e-12 * scale * a.amax(),
                "n = {n}: residual {residual}"
            );
            for (x, e) in x.iter().zip(expected.iter()) {
                assert!((x - e).abs() <= 1e-10 * scale, "n = {n}: {x} against {e}");
            }
        }
    }

    #[test]
    fn small_lu_refuses_a_singular_matrix() {
        let mut lu = SmallLu::new(3);
        assert!(!lu.factor(&[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 0.0]));
        assert!(!lu.factor(&[1.0, 0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0, 1.0]));
    }
}

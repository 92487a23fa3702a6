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
    names: &[&'static str],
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
        coordinate: dir.components.first().map_or("?", |c| c.0),
        direction: dir.components,
    })
}

//! Statics and small vibrations of a model with closed kinematic loops.
//!
//! Convention, as everywhere: `M q̈ + Φ_qᵀ λ = Q`, `Φ(q) = 0`, so the joints' force on the
//! coordinates is `−Φ_qᵀ λ`.
//!
//! **Equilibrium.** Newton on the bordered system in `(q, λ)`:
//!
//! ```text
//! R(q, λ) = [ Q_static(q) − Φ_qᵀ λ ]  = 0,   J = [ Q_q − G(λ)   −Φ_qᵀ ]
//!           [ Φ(q)                 ]              [ Φ_q            0    ]
//! ```
//!
//! with `Q_static` every static generalized force (not only `−∂V/∂q`), `Q_q = ∂Q/∂q` at rest and
//! `G(λ) = ∂²(λᵀΦ)/∂q²` the geometric stiffness. The step solves `J Δ = −R` by least squares
//! (SVD of the equilibrated matrix, below), which also takes a redundant constraint (a
//! rank-deficient `Φ_q`) with the minimum-norm multipliers.
//!
//! [`find_equilibrium`](crate::find_equilibrium) takes this iteration for every model with loops
//! ([`bordered_newton`], with pins); [`Linearization`](crate::Linearization) reduces by
//! coordinate partitioning. The orthonormal reduction below is a second, independent
//! derivation of the same frequencies (tests/loops_statics.rs).
//!
//! **Linearization.** Around an equilibrium, `δq = N δz` with `N` an orthonormal basis of the
//! null space of `Φ_q` (its right singular vectors of zero singular value). Multiplying the
//! linearized equations by `Nᵀ` removes `δλ` (`Nᵀ Φ_qᵀ = 0`):
//!
//! ```text
//! M_r = Nᵀ M N,   K_r = Nᵀ (−Q_q + G(λ)) N,   C_r = −Nᵀ Q_q̇ N
//! ```
//!
//! and the undamped frequencies solve `K_r z = ω² M_r z`, mode shapes `N z` in every
//! coordinate. `K_r` is symmetric when every static force is a potential; otherwise
//! [`ReducedLinearization::asymmetry`] says by how much, and [`ReducedLinearization::frequencies`]
//! takes the general eigenproblem of `M_r⁻¹ K_r`.
//!
//! **Scaling before a rank decision.** A bordered matrix mixes units: stiffnesses (N/m, N m/rad),
//! masses and inertias, and constraint rows in metres or radians with lever arms of any length.
//! Its singular values then spread by the square of those ratios (a border of size `b` beside a
//! block of size `k` has singular values near `b²/k`), so a cut-off relative to the largest
//! singular value of the unscaled matrix drops genuine directions of a stiff model with short
//! links. [`scaled_min_norm_solve`] first equilibrates the matrix, `A → D_r A D_c` with positive
//! diagonal `D_r`, `D_c` that bring the largest entry of every row and column to 1 (Ruiz's
//! iteration, *A scaling algorithm to equilibrate both rows and columns norms in matrices*,
//! RAL-TR-2001-034), and only then cuts singular values below [`RANK_TOL`] of the largest. The
//! solution `x = D_c y` of `(D_r A D_c) y = D_r b` is the same for a regular matrix; for a
//! singular one it is the least-squares solution of least `|D_c⁻¹ x|`, the norm of the
//! equilibrated unknowns (equal constraint rows keep equal scalings, so a duplicated joint still
//! shares its multipliers evenly).

use crate::error::AnalysisError;
use crate::model::{Model, State};
use nalgebra::{DMatrix, DVector};

/// Singular values of the scaled constraint Jacobian below this fraction of the largest count
/// as zero: the constraint equations they belong to are dependent.
const RANK_TOL: f64 = 1e-9;

/// The sweeps of Ruiz's equilibration at most; each halves the logarithm of every row's and
/// column's distance from a largest entry of 1, so a few suffice.
const EQUILIBRATION_SWEEPS: usize = 20;

/// `D_r` and `D_c` (module docs): after them every nonzero row and column of `D_r A D_c` has a
/// largest entry within 1e-3 of 1 (or the sweeps ran out); a zero row or column keeps 1.
fn equilibrate(a: &DMatrix<f64>) -> (DVector<f64>, DVector<f64>) {
    let (m, n) = a.shape();
    let (mut dr, mut dc) = (DVector::from_element(m, 1.0), DVector::from_element(n, 1.0));
    for _ in 0..EQUILIBRATION_SWEEPS {
        let (mut row, mut col) = (vec![0.0_f64; m], vec![0.0_f64; n]);
        for j in 0..n {
            for i in 0..m {
                let v = (dr[i] * a[(i, j)] * dc[j]).abs();
                row[i] = row[i].max(v);
                col[j] = col[j].max(v);
            }
        }
        let off = |v: &f64| *v > 0.0 && (v - 1.0).abs() > 1e-3;
        if !row.iter().any(off) && !col.iter().any(off) {
            break;
        }
        for (d, v) in dr.iter_mut().zip(&row) {
            if *v > 0.0 {
                *d /= v.sqrt();
            }
        }
        for (d, v) in dc.iter_mut().zip(&col) {
            if *v > 0.0 {
                *d /= v.sqrt();
            }
        }
    }
    (dr, dc)
}

/// The least-squares solution of `A x = b` of least equilibrated norm, the rank decided on the
/// equilibrated matrix (module docs); `None` when the SVD does not converge or `A` is zero.
pub(crate) fn scaled_min_norm_solve(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let (dr, dc) = equilibrate(a);
    let scaled = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| dr[i] * a[(i, j)] * dc[j]);
    let svd = scaled.svd(true, true);
    let eps = RANK_TOL * svd.singular_values.max();
    let y = svd.solve(&b.component_mul(&dr), eps).ok()?;
    Some(y.component_mul(&dc))
}

/// A static equilibrium of a model with closed loops.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedEquilibrium {
    /// The coordinates, SI.
    pub q: Vec<f64>,
    /// The multipliers, one per constraint equation: the joint force on the coordinates is
    /// `−Φ_qᵀ λ`.
    pub lambda: Vec<f64>,
    /// `|Q_static − Φ_qᵀ λ|` at the solution.
    pub force_residual: f64,
    /// `|Φ|` at the solution.
    pub constraint_residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// The bordered Newton iteration from `start` with inputs `u`, until the force residual is
/// at most `tol` (N or N m) and the row-scaled constraint residual ([`scaled_residual`]) at
/// most the smaller of `tol` and [`CONSTRAINT_TOL`].
pub fn constrained_equilibrium<M: Model>(
    model: &M,
    p: &M::Params,
    start: &[f64],
    u: &[f64],
    tol: f64,
    max_iter: usize,
) -> Result<ConstrainedEquilibrium, AnalysisError> {
    let s = bordered_newton(model, p, start, u, &[], tol, max_iter)?;
    Ok(ConstrainedEquilibrium {
        q: s.q,
        lambda: s.lambda,
        force_residual: s.force_residual,
        constraint_residual: s.constraint_residual,
        iterations: s.iterations,
    })
}

/// The row-scaled constraint residual at which [`bordered_newton`] stops: each row of `Φ`
/// divided by the largest entry of its row of `Φ_q`, which makes it a distance in the
/// coordinate that moves the row most (m or rad).
pub const CONSTRAINT_TOL: f64 = 1e-10;

/// `max_i |Φ_i| / max_j |(Φ_q)_ij|`: each equation's residual as the change of the coordinate
/// it depends on most that would close it to first order (m or rad); a row with a zero
/// Jacobian row counts unscaled.
pub fn scaled_residual(phi: &[f64], jac: &[f64], r: usize) -> f64 {
    (0..r)
        .map(|i| {
            let big = jac
                .iter()
                .skip(i)
                .step_by(r.max(1))
                .fold(0.0_f64, |a, v| a.max(v.abs()));
            if big > 0.0 {
                phi[i].abs() / big
            } else {
                phi[i].abs()
            }
        })
        .fold(0.0, f64::max)
}

/// The solution of the bordered Newton iteration and how it got there.
#[derive(Debug, Clone, PartialEq)]
pub struct BorderedSolution {
    /// The coordinates, SI.
    pub q: Vec<f64>,
    /// The multipliers, one per constraint equation.
    pub lambda: Vec<f64>,
    /// `|Q_static − Φ_qᵀ λ|` over the free coordinates.
    pub force_residual: f64,
    /// The row-scaled constraint residual ([`scaled_residual`]).
    pub constraint_residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// The force residual at the start and after each iteration.
    pub history: Vec<f64>,
    /// The accepted step length of each iteration.
    pub step_lengths: Vec<f64>,
}

struct Residual {
    force: DVector<f64>,
    phi: Vec<f64>,
    jac: Vec<f64>,
    scaled: f64,
}

fn bordered_residual<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    lambda: &[f64],
    u: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Residual, AnalysisError> {
    let (n, r) = (q.len(), lambda.len());
    let mut qs = vec![0.0; n];
    let (mut phi, mut jac) = (vec![0.0; r], vec![0.0; r * n]);
    model.static_forces(p, &State::at_rest(0.0, q, u), scratch, &mut qs)?;
    model.constraints(p, &State::configuration(q), scratch, &mut phi)?;
    model.constraint_jacobian(p, &State::configuration(q), scratch, &mut jac)?;
    let jq = DMatrix::from_column_slice(r, n, &jac);
    let force =
        DVector::from_column_slice(&qs) - jq.transpose() * DVector::from_column_slice(lambda);
    let scaled = scaled_residual(&phi, &jac, r);
    Ok(Residual {
        force,
        phi,
        jac,
        scaled,
    })
}

/// Newton on the bordered system (module docs) for the coordinates not in `pinned` (indices,
/// held at their start values) and the multipliers, with step halving on the merit
/// `|R_F|² + |Φ|²` (the force residual of the free coordinates and the constraints).
pub fn bordered_newton<M: Model>(
    model: &M,
    p: &M::Params,
    start: &[f64],
    u: &[f64],
    pinned: &[usize],
    tol: f64,
    max_iter: usize,
) -> Result<BorderedSolution, AnalysisError> {
    let info = model.info();
    let n = info.coordinates.len();
    let r = info.equation_count();
    crate::model::check_len("start", start.len(), n)?;
    let free: Vec<usize> = (0..n).filter(|i| !pinned.contains(i)).collect();
    let nf = free.len();
    let mut scratch = model.scratch();
    let mut q = start.to_vec();
    let mut lambda = vec![0.0; r];
    let zeros_n = vec![0.0; n];
    let zeros_m = vec![0.0; u.len()];
    let (mut dq, mut g) = (vec![0.0; n * n], vec![0.0; n * n]);
    let free_norm = |f: &DVector<f64>| free.iter().map(|&i| f[i] * f[i]).sum::<f64>().sqrt();
    let merit =
        |res: &Residual| free_norm(&res.force).powi(2) + res.phi.iter().map(|x| x * x).sum::<f64>();
    let mut res = bordered_residual(model, p, &q, &lambda, u, &mut scratch)?;
    let mut history = Vec::new();
    let mut step_lengths = Vec::new();
    for iteration in 0..=max_iter {
        let fr = free_norm(&res.force);
        let cr = res.scaled;
        history.push(fr);
        if !(fr.is_finite() && cr.is_finite()) {
            return Err(AnalysisError::NotFinite {
                what: "equilibrium residual",
                name: info.name.clone(),
                index: iteration,
                value: fr + cr,
            });
        }
        if fr <= tol && cr <= CONSTRAINT_TOL.min(tol) {
            return Ok(BorderedSolution {
                q,
                lambda,
                force_residual: fr,
                constraint_residual: cr,
                iterations: iteration,
                history,
                step_lengths,
            });
        }
        let stuck = || AnalysisError::NoConvergence {
            iterations: iteration,
            residual: fr,
            tolerance: tol,
            dominant: dominant_residuals(info, &free, &res.force, cr),
        };
        if iteration == max_iter {
            return Err(stuck());
        }
        let full = State::new(0.0, &q, &zeros_n, u, &zeros_m);
        model.forces_dq(p, &full, &mut scratch, &mut dq)?;
        model.geometric_stiffness(p, &State::configuration(&q), &lambda, &mut scratch, &mut g)?;
        let jq = DMatrix::from_column_slice(r, n, &res.jac);
        let mut a = DMatrix::zeros(nf + r, nf + r);
        for (b, &j) in free.iter().enumerate() {
            for (c, &i) in free.iter().enumerate() {
                a[(c, b)] = dq[i + j * n] - g[i + j * n];
            }
            for k in 0..r {
                a[(b, nf + k)] = -jq[(k, j)];
                a[(nf + k, b)] = jq[(k, j)];
            }
        }
        let mut rhs = DVector::zeros(nf + r);
        for (c, &i) in free.iter().enumerate() {
            rhs[c] = -res.force[i];
        }
        for k in 0..r {
            rhs[nf + k] = -res.phi[k];
        }
        let step = scaled_min_norm_solve(&a, &rhs).ok_or_else(stuck)?;
        let phi0 = merit(&res);
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let mut q_try = q.clone();
            for (c, &i) in free.iter().enumerate() {
                q_try[i] += alpha * step[c];
            }
            let l_try: Vec<f64> = (0..r).map(|k| lambda[k] + alpha * step[nf + k]).collect();
            if let Ok(t) = bordered_residual(model, p, &q_try, &l_try, u, &mut scratch)
                && merit(&t).is_finite()
                && merit(&t) < phi0
            {
                accepted = Some((q_try, l_try, t));
                break;
            }
            alpha *= 0.5;
        }
        let Some((q_new, l_new, t)) = accepted else {
            return Err(stuck());
        };
        (q, lambda, res) = (q_new, l_new, t);
        step_lengths.push(alpha);
    }
    unreachable!("the loop returns at its last iteration")
}

/// The five coordinates with the largest force residual (N or N m), then the row-scaled
/// constraint residual (m or rad) where the loops are open beyond [`CONSTRAINT_TOL`]: a length
/// is not ranked against forces, so an open loop is said whatever the forces are.
fn dominant_residuals(
    info: &crate::model::ModelInfo,
    free: &[usize],
    force: &DVector<f64>,
    constraint: f64,
) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = free
        .iter()
        .map(|&i| (info.coordinates[i].name.clone(), force[i]))
        .collect();
    v.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    v.retain(|x| x.1 != 0.0);
    v.truncate(5);
    if constraint > CONSTRAINT_TOL {
        v.push((
            "row-scaled constraint residual (loops open)".into(),
            constraint,
        ));
    }
    v
}

/// An orthonormal basis of the null space of the `r × n` matrix `jac` (column-major), as the
/// columns of an `n × (n − rank)` matrix.
pub fn null_space(jac: &[f64], r: usize, n: usize) -> DMatrix<f64> {
    if r == 0 {
        return DMatrix::identity(n, n);
    }
    // The SVD of the n × n matrix Jᵀ J would square the condition; pad J to n rows instead.
    // Each row scaled to a largest entry of 1 (metres and radians made comparable) leaves the
    // null space as it is and puts the rank decision on comparable rows.
    let mut a = DMatrix::zeros(r.max(n), n);
    a.view_mut((0, 0), (r, n))
        .copy_from(&DMatrix::from_column_slice(r, n, jac));
    for mut row in a.row_iter_mut() {
        let big = row.amax();
        if big > 0.0 {
            row /= big;
        }
    }
    let svd = a.svd(false, true);
    let v_t = svd.v_t.expect("asked for");
    let largest = svd.singular_values.max();
    let null: Vec<usize> = (0..n)
        .filter(|&k| svd.singular_values[k] <= RANK_TOL * largest)
        .collect();
    let mut basis = DMatrix::zeros(n, null.len());
    for (c, &k) in null.iter().enumerate() {
        basis.set_column(c, &v_t.row(k).transpose());
    }
    basis
}

/// The linearization of a model with loops in its independent directions.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedLinearization {
    /// The basis `N`, `n × f`, of the motions that keep `Φ = 0` to first order.
    pub basis: DMatrix<f64>,
    /// `M_r = Nᵀ M N`.
    pub mass: DMatrix<f64>,
    /// `K_r = Nᵀ (−Q_q + G(λ)) N`, with the geometric stiffness of the preloaded joints.
    pub stiffness: DMatrix<f64>,
    /// `C_r = Nᵀ C N`, `C` = [`Model::linear_damping`] (`−Q_q̇` at rest without friction).
    pub damping: DMatrix<f64>,
}

impl ReducedLinearization {
    /// The linearization at the equilibrium `e` with inputs `u`.
    pub fn at<M: Model>(
        model: &M,
        p: &M::Params,
        e: &ConstrainedEquilibrium,
        u: &[f64],
    ) -> Result<ReducedLinearization, AnalysisError> {
        let info = model.info();
        let n = info.coordinates.len();
        let r = info.equation_count();
        let mut scratch = model.scratch();
        let q = &e.q;
        let zeros_n = vec![0.0; n];
        let zeros_m = vec![0.0; u.len()];
        let full = State::new(0.0, q, &zeros_n, u, &zeros_m);
        let mut buf = vec![0.0; n * n];
        let mut jac = vec![0.0; r * n];
        model.constraint_jacobian(p, &State::configuration(q), &mut scratch, &mut jac)?;
        let basis = null_space(&jac, r, n);
        model.mass_matrix(p, &State::configuration(q), &mut scratch, &mut buf)?;
        let m = DMatrix::from_column_slice(n, n, &buf);
        model.forces_dq(p, &full, &mut scratch, &mut buf)?;
        let qq = DMatrix::from_column_slice(n, n, &buf);
        model.geometric_stiffness(
            p,
            &State::configuration(q),
            &e.lambda,
            &mut scratch,
            &mut buf,
        )?;
        let g = DMatrix::from_column_slice(n, n, &buf);
        model.linear_damping(p, &full, &mut scratch, &mut buf)?;
        let c = DMatrix::from_column_slice(n, n, &buf);
        let nt = basis.transpose();
        Ok(ReducedLinearization {
            mass: &nt * m * &basis,
            stiffness: &nt * (g - qq) * &basis,
            damping: &nt * c * &basis,
            basis,
        })
    }

    /// `max |K_r − K_rᵀ| / max |K_r|`: zero when every static force is a potential.
    pub fn asymmetry(&self) -> f64 {
        let k = &self.stiffness;
        let scale = k.amax();
        if scale == 0.0 {
            0.0
        } else {
            (k - k.transpose()).amax() / scale
        }
    }

    /// The undamped eigenvalues `ω²` of `K_r z = ω² M_r z`, ascending by real part: the
    /// symmetric problem (Cholesky of `M_r`) when `K_r` is symmetric to rounding, the general
    /// one of `M_r⁻¹ K_r` otherwise (then an eigenvalue may be complex: its real part is given,
    /// and [`ReducedLinearization::asymmetry`] says that `K_r` is not symmetric).
    pub fn eigenvalues(&self) -> Result<Vec<f64>, AnalysisError> {
        let f = self.mass.nrows();
        let chol = self.mass.clone().cholesky().ok_or_else(|| {
            AnalysisError::MassMatrixNotPositiveDefinite {
                smallest_eigenvalue: self.mass.clone().symmetric_eigen().eigenvalues.min(),
                coordinate: String::new(),
                direction: Vec::new(),
            }
        })?;
        let mut w: Vec<f64> = if self.asymmetry() <= 1e-12 {
            let l_inv = chol
                .l()
                .try_inverse()
                .unwrap_or_else(|| DMatrix::zeros(f, f));
            let a = &l_inv * &self.stiffness * l_inv.transpose();
            let a = (&a + a.transpose()) * 0.5;
            a.symmetric_eigen().eigenvalues.iter().copied().collect()
        } else {
            let a = chol.solve(&self.stiffness);
            a.complex_eigenvalues().iter().map(|z| z.re).collect()
        };
        w.sort_by(f64::total_cmp);
        Ok(w)
    }
}

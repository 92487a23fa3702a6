//! One step of the TR-BDF2 method with error control (crate-private).
//!
//! TR-BDF2 (Bank et al. 1985; Hosea and Shampine, *Analysis and implementation of TR-BDF2*,
//! Appl. Numer. Math. 20, 1996) is the ESDIRK method with `γ = 2 − √2`, `d = γ/2`, `w = √2/4`
//!
//! ```text
//! c = (0, γ, 1)      A = | 0  0  0 |      b = (w, w, d)            (order 2, L-stable,
//!                        | d  d  0 |      b̂ = ((1−w)/3, (3w+1)/3, d/3)   stiffly accurate)
//!                        | w  w  d |
//! ```
//!
//! a trapezoidal stage to `t + γh` followed by a BDF2 stage to `t + h`. Both implicit stages
//! solve `z − d h f(t_i, z) = ψ_i` with the same iteration matrix (below; factored with the step
//! size `h'` of the last factorization, refactored when `h` moves 20 % away from it),
//! by simplified Newton; the stage derivatives are taken from the solved equations,
//! `kᵢ = (z − ψᵢ)/(d h)`, and `k₃` is the next step's `k₁` (first same as last). The local error
//! estimate is the difference to the third-order `b̂`, filtered by `W⁻¹` as Hosea and Shampine
//! recommend for stiff problems, `e = W⁻¹ h Σ (bᵢ − b̂ᵢ) kᵢ`, measured in the weighted RMS norm
//! with weights `1/(atol + rtol max(|xₙ|, |xₙ₊₁|))` (the Newton corrections with those of
//! `xₙ` alone). The dense output on the step is the cubic
//! Hermite interpolant of `xₙ, k₁, xₙ₊₁, k₃`.
//!
//! **Mechanical systems.** `x = (q, v)`, `f = (v, M(q)⁻¹ Q(t, q, v))`. A stage
//! `z = (z_q, z_v)` solves `z_q − dh z_v = ψ_q` and `z_v − dh M⁻¹Q = ψ_v`; with the first
//! equation eliminated and the second multiplied by `M(z_q)`,
//!
//! ```text
//! G(z_v) = M(z_q) (z_v − ψ_v) − dh Q(t, z_q, z_v) = 0,     z_q = ψ_q + dh z_v,
//! ```
//!
//! solved by simplified Newton with `S_M = M − dh ∂Q/∂q̇ − (dh)² ∂Q/∂q` (an `n x n` LU; `M`,
//! `∂Q/∂q`, `∂Q/∂q̇` from the start of a step, refreshed only when Newton stalls or a
//! discontinuity was passed). No iteration needs `M⁻¹`: each evaluates `M` and `Q` only. The
//! term `(∂M/∂q)(z_v − ψ_v)` is left out of `S_M`; like any error in the Newton matrix it slows
//! the convergence but does not change the solution. In this form `W = I − dh J` with
//! `J = [[0, I], [M⁻¹∂Q/∂q, M⁻¹∂Q/∂q̇]]`, and `W [a; b] = [r₁; r₂]` (the error filter) is
//! `S_M b = M r₂ + dh (∂Q/∂q) r₁`, `a = r₁ + dh b`.

use nalgebra::DVector;

use crate::eigen::SmallLu;

use crate::error::AnalysisError;

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const D: f64 = GAMMA / 2.0;
const W: f64 = std::f64::consts::SQRT_2 / 4.0;
const E1: f64 = W - (1.0 - W) / 3.0;
const E2: f64 = W - (3.0 * W + 1.0) / 3.0;
const E3: f64 = D - D / 3.0;

/// A mechanical system `M(q) v̇ = Q(t, q, v)`, `q̇ = v`, as the stepper needs it.
pub(crate) trait OdeSystem {
    /// `f(t, x)`; `at_end` asks for the limit from earlier times at a breakpoint. `Ok(false)`
    /// when the value is not finite (the step is retried smaller).
    fn rhs(
        &mut self,
        t: f64,
        at_end: bool,
        x: &DVector<f64>,
        out: &mut DVector<f64>,
    ) -> Result<bool, AnalysisError>;
    /// `M(q)` (`n x n`, column-major) and `Q(t, q, v)`; `at_end` as for [`OdeSystem::rhs`].
    #[allow(clippy::too_many_arguments)]
    fn mass_and_forces(
        &mut self,
        t: f64,
        at_end: bool,
        q: &[f64],
        v: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) -> Result<bool, AnalysisError>;
    /// `M`, `∂Q/∂q` and `∂Q/∂q̇` at `(t, x)`, `n x n` column-major; `Ok(false)` when not
    /// finite.
    fn jacobian(
        &mut self,
        t: f64,
        x: &DVector<f64>,
        mass: &mut [f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) -> Result<bool, AnalysisError>;
}

/// Tolerances of the stepper.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
}

/// Counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Counters {
    pub rhs: usize,
    pub jacobians: usize,
    pub factorizations: usize,
    pub newton_failures: usize,
}

/// The outcome of one attempted step.
pub(crate) enum Attempt {
    /// Accepted with this error norm (`<= 1`).
    Accepted(f64),
    /// Rejected with this error norm (`> 1`).
    Rejected(f64),
    /// The Newton iteration failed even with a fresh Jacobian, or `f` was not finite.
    Failed,
}

/// The stepper state between steps.
pub(crate) struct Stepper {
    /// Coordinates (half the state).
    n: usize,
    tol: Tolerances,
    /// `M`, `∂Q/∂q`, `∂Q/∂q̇` of the last Jacobian evaluation.
    mj: Vec<f64>,
    qq: Vec<f64>,
    qqd: Vec<f64>,
    /// `S_M` by rows.
    s: Vec<f64>,
    /// `M(z_q)` and `Q` of the current Newton iterate.
    mz: Vec<f64>,
    fq: Vec<f64>,
    lu: SmallLu,
    lu_ok: bool,
    lu_h: f64,
    work: Vec<f64>,
    rhs: Vec<f64>,
    jac_fresh: bool,
    jac_valid: bool,
    /// `f` at the step start.
    pub k1: DVector<f64>,
    /// `f` at the step end (after an accepted step).
    pub k3: DVector<f64>,
    k2: DVector<f64>,
    /// The solution at the step end (after an accepted step).
    pub x_new: DVector<f64>,
    z: DVector<f64>,
    psi: DVector<f64>,
    r: DVector<f64>,
    /// Error weights.
    w: DVector<f64>,
    /// The last observed Newton contraction rate (1 when unknown).
    theta: f64,
    pub counters: Counters,
}

/// The weighted RMS norm `sqrt(mean((vᵢ wᵢ)²))`.
fn wrms(v: &DVector<f64>, w: &DVector<f64>) -> f64 {
    let n = v.len().max(1) as f64;
    let s: f64 = v.iter().zip(w.iter()).map(|(a, b)| (a * b).powi(2)).sum();
    (s / n).sqrt()
}

/// `wᵢ = 1 / (atol + rtol max(|aᵢ|, |bᵢ|))`.
fn weights(a: &DVector<f64>, b: &DVector<f64>, tol: Tolerances, w: &mut DVector<f64>) {
    for ((w, a), b) in w.iter_mut().zip(a.iter()).zip(b.iter()) {
        *w = 1.0 / (tol.atol + tol.rtol * a.abs().max(b.abs()));
    }
}

impl Stepper {
    /// A stepper for `n` coordinates (`2n` states).
    pub fn new(n: usize, tol: Tolerances) -> Self {
        let z = || DVector::zeros(2 * n);
        Stepper {
            n,
            tol,
            mj: vec![0.0; n * n],
            qq: vec![0.0; n * n],
            qqd: vec![0.0; n * n],
            s: vec![0.0; n * n],
            mz: vec![0.0; n * n],
            fq: vec![0.0; n],
            lu: SmallLu::new(n),
            lu_ok: false,
            lu_h: 0.0,
            work: vec![0.0; n],
            rhs: vec![0.0; n],
            jac_fresh: false,
            jac_valid: false,
            k1: z(),
            k2: z(),
            k3: z(),
            x_new: z(),
            z: z(),
            psi: z(),
            r: z(),
            w: z(),
            theta: 1.0,
            counters: Counters::default(),
        }
    }

    /// Recomputes `k1 = f(t, x)` (after a discontinuity) and marks the Jacobian stale.
    pub fn restart<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &DVector<f64>,
    ) -> Result<bool, AnalysisError> {
        self.jac_valid = false;
        self.counters.rhs += 1;
        sys.rhs(t, false, x, &mut self.k1)
    }

    fn factor(&mut self, h: f64) -> bool {
        let n = self.n;
        let dh = D * h;
        for i in 0..n {
            for j in 0..n {
                let k = i + j * n;
                self.s[i * n + j] = self.mj[k] - dh * self.qqd[k] - dh * dh * self.qq[k];
            }
        }
        self.counters.factorizations += 1;
        self.lu_ok = self.lu.factor(&self.s);
        self.lu_h = h;
        self.theta = 1.0;
        self.lu_ok
    }

    /// `r ← W⁻¹ r`: `S_M b = M r₂ + dh (∂Q/∂q) r₁`, `a = r₁ + dh b` (see the module docs).
    fn wsolve(&mut self, r: &mut DVector<f64>) {
        let n = self.n;
        let dh = D * self.lu_h;
        let (r1, r2) = r.as_mut_slice().split_at_mut(n);
        self.rhs.fill(0.0);
        for j in 0..n {
            let (m_col, q_col) = (&self.mj[j * n..(j + 1) * n], &self.qq[j * n..(j + 1) * n]);
            let (x2, x1) = (r2[j], dh * r1[j]);
            for ((b, &mc), &qc) in self.rhs.iter_mut().zip(m_col).zip(q_col) {
                *b += mc * x2 + qc * x1;
            }
        }
        self.lu.solve(&mut self.rhs, &mut self.work);
        for ((a, b2), &b) in r1.iter_mut().zip(r2.iter_mut()).zip(self.rhs.iter()) {
            *a += dh * b;
            *b2 = b;
        }
    }

    /// Solves `G(z_v) = 0` (see the module docs) from the start `z_v` in `self.z`; on success
    /// `self.z` is the stage `(z_q, z_v)`.
    fn newton<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_s: f64,
        at_end: bool,
        h: f64,
    ) -> Result<bool, AnalysisError> {
        if !self.lu_ok {
            return Ok(false);
        }
        let n = self.n;
        let dh = D * h;
        let mut last = f64::INFINITY;
        for iter in 0..8 {
            {
                let (zq, zv) = self.z.as_mut_slice().split_at_mut(n);
                for ((q, &p), &v) in zq.iter_mut().zip(&self.psi.as_slice()[..n]).zip(zv.iter()) {
                    *q = p + dh * v;
                }
            }
            self.counters.rhs += 1;
            let (zq, zv) = self.z.as_slice().split_at(n);
            if !sys.mass_and_forces(t_s, at_end, zq, zv, &mut self.mz, &mut self.fq)? {
                return Ok(false);
            }
            // −G = dh Q − M (z_v − ψ_v), into rhs.
            for (b, &f) in self.rhs.iter_mut().zip(&self.fq) {
                *b = dh * f;
            }
            let psi_v = &self.psi.as_slice()[n..];
            for j in 0..n {
                let d = zv[j] - psi_v[j];
                for (b, &m) in self.rhs.iter_mut().zip(&self.mz[j * n..(j + 1) * n]) {
                    *b -= m * d;
                }
            }
            self.lu.solve(&mut self.rhs, &mut self.work);
            // The correction of the whole state: (dh Δv, Δv).
            let mut s2 = 0.0;
            for i in 0..n {
                let dv = self.rhs[i];
                self.z[n + i] += dv;
                s2 += (dh * dv * self.w[i]).powi(2) + (dv * self.w[n + i]).powi(2);
            }
            let norm = (s2 / (2 * n).max(1) as f64).sqrt();
            if !norm.is_finite() {
                return Ok(false);
            }
            // The contraction rate: measured from the second iteration on, else the last one seen.
            let rate = if iter > 0 { norm / last } else { self.theta };
            if iter > 0 {
                self.theta = rate;
            }
            if norm <= 1e-3 || (rate < 1.0 && rate / (1.0 - rate) * norm <= 0.03) {
                let (zq, zv) = self.z.as_mut_slice().split_at_mut(n);
                for ((q, &p), &v) in zq.iter_mut().zip(&self.psi.as_slice()[..n]).zip(zv.iter()) {
                    *q = p + dh * v;
                }
                return Ok(true);
            }
            if iter > 0 && rate >= 0.9 {
                return Ok(false);
            }
            last = norm;
        }
        Ok(false)
    }

    /// Attempts a step of size `h` from `(t, x)`; on acceptance `x_new`, `k3` hold the end.
    pub fn attempt<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &DVector<f64>,
        h: f64,
    ) -> Result<Attempt, AnalysisError> {
        loop {
            if !self.jac_valid {
                self.counters.jacobians += 1;
                if !sys.jacobian(t, x, &mut self.mj, &mut self.qq, &mut self.qqd)? {
                    return Ok(Attempt::Failed);
                }
                self.jac_valid = true;
                self.jac_fresh = true;
                self.lu_ok = false;
            }
            // W is only the Newton matrix: refactor when h has changed by more than 20 %.
            if (!self.lu_ok || (h / self.lu_h - 1.0).abs() > 0.2) && !self.factor(h) {
                return Ok(Attempt::Failed);
            }
            // Newton is measured with the weights of the step start.
            weights(x, x, self.tol, &mut self.w);
            // Stage 2: trapezoidal rule to t + γh.
            self.psi.copy_from(x);
            self.psi.axpy(D * h, &self.k1, 1.0);
            self.z.copy_from(x);
            self.z.axpy(GAMMA * h, &self.k1, 1.0);
            let mut ok = self.newton(sys, t + GAMMA * h, false, h)?;
            if ok {
                self.k2.copy_from(&self.z);
                self.k2 -= &self.psi;
                self.k2 /= D * h;
                // Stage 3: BDF2 to t + h.
                self.psi.copy_from(x);
                self.psi.axpy(W * h, &self.k1, 1.0);
                self.psi.axpy(W * h, &self.k2, 1.0);
                self.z.copy_from(&self.psi);
                self.z.axpy(D * h, &self.k2, 1.0);
                ok = self.newton(sys, t + h, true, h)?;
            }
            if !ok {
                self.counters.newton_failures += 1;
                if self.jac_fresh {
                    return Ok(Attempt::Failed);
                }
                self.jac_valid = false;
                continue;
            }
            self.jac_fresh = false;
            self.k3.copy_from(&self.z);
            self.k3 -= &self.psi;
            self.k3 /= D * h;
            self.x_new.copy_from(&self.z);
            // Error estimate, filtered by W⁻¹.
            self.r.copy_from(&self.k1);
            self.r *= E1 * h;
            self.r.axpy(E2 * h, &self.k2, 1.0);
            self.r.axpy(E3 * h, &self.k3, 1.0);
            let mut r = std::mem::replace(&mut self.r, DVector::zeros(0));
            self.wsolve(&mut r);
            self.r = r;
            weights(x, &self.x_new, self.tol, &mut self.w);
            let err = wrms(&self.r, &self.w);
            if !err.is_finite() {
                return Ok(Attempt::Failed);
            }
            return Ok(if err <= 1.0 {
                Attempt::Accepted(err)
            } else {
                Attempt::Rejected(err)
            });
        }
    }

    /// The step-size factor after a rejection with the error norm `err` (order 2: exponent
    /// 1/3), between 0.2 and 0.9.
    pub fn factor_rejected(err: f64) -> f64 {
        (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 0.9)
    }

    /// The step-size factor after an accepted step with the error norm `err`, the previous
    /// accepted one `err_prev`: the PI controller `0.9 err^(−0.7/3) err_prev^(0.4/3)` (Hairer and
    /// Wanner, *Solving ODEs II*, IV.8), between 0.2 and 2.5, at most 1 right after a rejection.
    pub fn factor_accepted(err: f64, err_prev: f64, after_rejection: bool) -> f64 {
        let (e, ep) = (err.max(1e-10), err_prev.max(1e-10));
        let f = (0.9 * e.powf(-0.7 / 3.0) * ep.powf(0.4 / 3.0)).clamp(0.2, 2.5);
        if after_rejection { f.min(1.0) } else { f }
    }
}

/// The cubic Hermite interpolant on `[t0, t0 + h]` at `θ = (τ − t0)/h`.
pub(crate) fn hermite(
    x0: &DVector<f64>,
    f0: &DVector<f64>,
    x1: &DVector<f64>,
    f1: &DVector<f64>,
    h: f64,
    theta: f64,
    out: &mut DVector<f64>,
) {
    let th = theta;
    for i in 0..x0.len() {
        let dy = x1[i] - x0[i];
        out[i] = (1.0 - th) * x0[i]
            + th * x1[i]
            + th * (th - 1.0) * ((1.0 - 2.0 * th) * dy + (th - 1.0) * h * f0[i] + th * h * f1[i]);
    }
}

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
//! solved by SVD after equilibration ([`crate::constrained`]: the rank decided on comparable
//! rows and columns, not on masses beside lever arms), so a redundant constraint (a
//! rank-deficient `Φ_q`) gives the minimum-norm multipliers.
//!
//! **Projection.** After a step, [`project`] returns the configuration to `Φ = 0` and the rates
//! to `Φ_q q̇ = 0` by the minimum-norm corrections of [`crate::assembly`] (nothing held): the
//! standard coordinate projection, which keeps the constraint residual at the assembly
//! tolerance whatever the integrator's error.
//!
//! **Use in a simulation.** [`crate::simulate`] integrates a model with loops by this index
//! reduction to the acceleration level with projection (Hairer and Wanner, *Solving ODEs II*,
//! VII.2; Eich, SIAM J. Numer. Anal. 30, 1993), with the same
//! TR-BDF2, contacts, events, warnings and divergence limits as a tree model:
//!
//! - The right-hand side of `x = (q, q̇)` is `(q̇, q̈)`, `q̈` from the bordered system above with
//!   no stabilization (`α = β = 0`), taken with the independent equations of the start's
//!   partition ([`crate::partition`]) and solved by an allocation-free LU with partial
//!   pivoting. The integrator's stages solve `z_v − ψ_v − dh q̈(t, z_q, z_v) = 0`: its mass
//!   matrix is the identity and its Newton matrix `I − dh J_v − (dh)² J_q` takes
//!   `J_q = P (Q_q − G(λ))` and `J_v = P Q_q̇`, with `P` the top left `n × n` block of the
//!   inverse bordered matrix (the inverse mass in the directions the loops leave free) and
//!   `G(λ) = ∂²(λᵀΦ)/∂q²` the geometric stiffness; the terms of `∂M/∂q`, `∂Φ_q/∂q` and `∂γ/∂q̇`
//!   are left out, which slows Newton a little but does not change the solution.
//! - After every accepted step, and at every sample (the dense output between two projected
//!   ends leaves the loops by its interpolation error), the state is projected in the metric
//!   of `M`: Gauss–Newton steps `[M Φ_qᵀ; Φ_q 0] [Δq; μ] = [0; −Φ]`, each the correction
//!   of least kinetic-energy norm `Δqᵀ M Δq` that closes the loops to first order, until the
//!   row-scaled residual ([`crate::constrained::scaled_residual`]) is at most
//!   [`PROJECTION_TOL`]; then the rates by `[M Φ_qᵀ; Φ_q 0] [Δq̇; μ] = [0; −Φ_q q̇]` with
//!   `Φ_q` of the projected configuration, the least kinetic-energy change onto
//!   `Φ_q q̇ = 0`, until `|Φ_q q̇|` (row-scaled) is at most [`PROJECTION_TOL`] times the
//!   largest rate (at least 1). The corrections are solved with the bordered matrix last
//!   factored, at a configuration within the step (refactored where there is none or two
//!   iterations did not suffice): the residuals are evaluated exactly, only the metric is that
//!   of a nearby `M`. The start is assembled first ([`crate::assembly`], nothing held, minimum
//!   norm). The residual of every sample is reported.
//! - An ideal road step's impulse `J = ∂Q/∂u̇ e_j Y` changes the rates by
//!   `[M Φ_qᵀ; Φ_q 0] [Δq̇; Λ] = [J; 0]`: the joints take their share of the impulse.
//! - After every accepted step the dependent block of the current partition is evaluated
//!   ([`crate::assembly::Branch`]): where its determinant changes sign or vanishes (a toggle
//!   position) the run stops with [`crate::Divergence::BranchFlip`], naming the dependent
//!   coordinates. The partition starts as the start's and is chosen anew ([`crate::partition`])
//!   where its row-scaled determinant has fallen below [`REPARTITION_BELOW`] and the new one's is
//!   at least twice as large: a motion so large that the start's dependent coordinates no longer
//!   fix the others (a pendulum's centre height near the horizontal, say) goes on with others,
//!   the new block's sign taken at that configuration, where both blocks are regular and so on
//!   the same branch. A real change of branch passes a configuration where `Φ_q` loses rank;
//!   there every block's determinant vanishes, so none is twice as large, the block in use keeps
//!   being checked, and its change of sign still stops the run. The test is on accepted steps:
//!   a step that crosses from one block's good region past its singularity in one go (a
//!   determinant from above [`REPARTITION_BELOW`] to the other sign) is stopped as a flip,
//!   conservatively.

use nalgebra::{DMatrix, DVector};

use crate::assembly::{Assembly, Branch, TOGGLE_TOL, assemble};
use crate::constrained::{scaled_min_norm_solve, scaled_residual};
use crate::divergence::Divergence;
use crate::eigen::SmallLu;
use crate::error::AnalysisError;
use crate::model::{Model, State};
use crate::partition::Partition;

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
    let x = scaled_min_norm_solve(&a, &rhs).ok_or(AnalysisError::EigenNoConvergence {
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

/// The row-scaled constraint residual (m or rad) to which [`LoopDynamics::project`] returns a
/// configuration.
pub const PROJECTION_TOL: f64 = 1e-12;

/// The row-scaled determinant of the dependent block below which the simulation looks for a
/// better partition (module docs); a well-chosen block has one near 1.
pub const REPARTITION_BELOW: f64 = 0.5;

/// The Gauss–Newton iterations of one projection before it counts as failed.
const PROJECTION_ITERATIONS: usize = 8;

/// The constrained dynamics of a simulation (see the module docs): allocation-free buffers for
/// the bordered matrix and its LU factors, and the branch of the start.
pub(crate) struct LoopDynamics {
    n: usize,
    r: usize,
    /// The independent equations (rows of `Φ`) that the bordered matrix takes.
    rows: Vec<usize>,
    branch: Branch,
    mass: Vec<f64>,
    force: Vec<f64>,
    phi: Vec<f64>,
    jac: Vec<f64>,
    gamma: Vec<f64>,
    /// The multipliers of the last [`LoopDynamics::accelerations`], one per equation.
    lambda: Vec<f64>,
    square: Vec<f64>,
    /// The bordered matrix by rows, `(n + k)²`.
    bordered: Vec<f64>,
    lu: SmallLu,
    /// Whether `lu` holds a factorization (of the last configuration factored).
    lu_valid: bool,
    b: Vec<f64>,
    work: Vec<f64>,
    /// The row-scaled constraint residual after the last projection.
    pub residual: f64,
}

impl LoopDynamics {
    /// Assembles the start `(q0, q̇0)` ([`assemble`], nothing held) and takes its branch; returns
    /// the assembled start with the dynamics.
    pub(crate) fn start<M: Model>(
        model: &M,
        p: &M::Params,
        q0: &[f64],
        qd0: &[f64],
    ) -> Result<(Assembly, Self), AnalysisError> {
        let a = assemble(model, p, q0, qd0, &[])?;
        let info = model.info();
        let (n, r) = (info.coordinates.len(), info.equation_count());
        let rows = a.branch.partition.equations.clone();
        let size = n + rows.len();
        let dynamics = LoopDynamics {
            n,
            r,
            rows,
            branch: a.branch.clone(),
            mass: vec![0.0; n * n],
            force: vec![0.0; n],
            phi: vec![0.0; r],
            jac: vec![0.0; r * n],
            gamma: vec![0.0; r],
            lambda: vec![0.0; r],
            square: vec![0.0; n * n],
            bordered: vec![0.0; size * size],
            lu: SmallLu::new(size),
            lu_valid: false,
            b: vec![0.0; size],
            work: vec![0.0; size],
            residual: a.residual,
        };
        Ok((a, dynamics))
    }

    /// Evaluates `M(q)` and `Φ_q(q)` and factors the bordered matrix; `Ok(false)` when an
    /// entry is not finite or the matrix is singular.
    fn factor<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        q: &[f64],
    ) -> Result<bool, AnalysisError> {
        let config = State::configuration(q);
        model.mass_matrix(p, &config, scratch, &mut self.mass)?;
        model.constraint_jacobian(p, &config, scratch, &mut self.jac)?;
        Ok(self.factor_evaluated())
    }

    /// Factors the bordered matrix of `self.mass` and `self.jac`.
    fn factor_evaluated(&mut self) -> bool {
        let (n, r) = (self.n, self.r);
        let size = n + self.rows.len();
        let a = &mut self.bordered;
        // M is symmetric: its column i (contiguous, column-major) is its row i.
        for (i, column) in self.mass.chunks_exact(n).enumerate() {
            a[i * size..i * size + n].copy_from_slice(column);
        }
        for (c, &row) in self.rows.iter().enumerate() {
            for j in 0..n {
                let v = self.jac[row + j * r];
                a[(n + c) * size + j] = v;
                a[j * size + n + c] = v;
            }
            a[(n + c) * size + n..(n + c + 1) * size].fill(0.0);
        }
        self.lu_valid = a.iter().all(|v| v.is_finite()) && self.lu.factor(a);
        self.lu_valid
    }

    /// Solves the factored bordered system for the right-hand side `[top; bottom]` (`bottom`
    /// one value per independent equation, in `self.b[n..]` already); the top of the solution
    /// into `top`.
    fn solve(&mut self, top: &mut [f64]) -> bool {
        let n = self.n;
        self.b[..n].copy_from_slice(top);
        self.lu.solve(&mut self.b, &mut self.work);
        top.copy_from_slice(&self.b[..n]);
        self.b.iter().all(|v| v.is_finite())
    }

    /// `q̈` of the bordered system at `s` into `qdd` (the multipliers kept for the Jacobian);
    /// `Ok(false)` when not finite or singular.
    pub(crate) fn accelerations<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        s: &State,
        qdd: &mut [f64],
    ) -> Result<bool, AnalysisError> {
        if !self.factor(model, p, scratch, s.q)? {
            return Ok(false);
        }
        model.forces(p, s, scratch, qdd)?;
        let config = State::configuration(s.q);
        model.velocity_product(p, &State { qd: s.qd, ..config }, scratch, &mut self.gamma)?;
        let n = self.n;
        for (c, &row) in self.rows.iter().enumerate() {
            self.b[n + c] = -self.gamma[row];
        }
        if !self.solve(qdd) {
            return Ok(false);
        }
        self.lambda.fill(0.0);
        for (c, &row) in self.rows.iter().enumerate() {
            self.lambda[row] = self.b[n + c];
        }
        Ok(true)
    }

    /// The Newton matrices of the integrator (see the module docs): `mass ← I`,
    /// `dq ← P (Q_q − G(λ))`, `dqd ← P Q_q̇`, `P` the top left block of the bordered inverse.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn jacobian<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        s: &State,
        mass: &mut [f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) -> Result<bool, AnalysisError> {
        let n = self.n;
        let mut qdd = std::mem::take(&mut self.force);
        let ok = self.accelerations(model, p, scratch, s, &mut qdd)?;
        self.force = qdd;
        if !ok {
            return Ok(false);
        }
        let config = State::configuration(s.q);
        model.forces_dq(p, s, scratch, dq)?;
        model.geometric_stiffness(p, &config, &self.lambda, scratch, &mut self.square)?;
        for (d, g) in dq.iter_mut().zip(&self.square) {
            *d -= g;
        }
        model.forces_dqd(p, s, scratch, dqd)?;
        for out in [dq, dqd] {
            for col in out.chunks_exact_mut(n) {
                self.b[n..].fill(0.0);
                if !self.solve(col) {
                    return Ok(false);
                }
            }
        }
        mass.fill(0.0);
        for i in 0..n {
            mass[i + i * n] = 1.0;
        }
        Ok(true)
    }

    /// The velocity change `Δq̇ = P J` of the generalized impulse `J` (in place): the bordered
    /// system `M Δq̇ + Φ_qᵀ Λ = J`, `Φ_q Δq̇ = 0` at `q`. `Ok(false)` when singular.
    pub(crate) fn impulse<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        q: &[f64],
        j: &mut [f64],
    ) -> Result<bool, AnalysisError> {
        if !self.factor(model, p, scratch, q)? {
            return Ok(false);
        }
        self.b[self.n..].fill(0.0);
        Ok(self.solve(j))
    }

    /// Evaluates `Φ(q)` and `Φ_q(q)`: the row-scaled residual.
    fn evaluate<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        q: &[f64],
    ) -> Result<f64, AnalysisError> {
        let config = State::configuration(q);
        model.constraints(p, &config, scratch, &mut self.phi)?;
        model.constraint_jacobian(p, &config, scratch, &mut self.jac)?;
        Ok(scaled_residual(&self.phi, &self.jac, self.r))
    }

    /// Projects the state `x = (q, q̇)` onto `Φ = 0` and `Φ_q q̇ = 0` in the metric of `M` (see
    /// the module docs); `self.residual` is the row-scaled residual after it. The corrections
    /// are solved with the bordered matrix last factored (within a step of `x`), refactored at
    /// `q` where none is valid or the iteration is slow: the projection's result is exact to
    /// the tolerance either way, only the metric is that of a nearby `M`.
    pub(crate) fn project<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        x: &mut DVector<f64>,
    ) -> Result<(), AnalysisError> {
        let n = self.n;
        let (q, v) = x.as_mut_slice().split_at_mut(n);
        let failed = |residual: f64| AnalysisError::NotFinite {
            what: "constraint residual after the projection onto the loops",
            name: model.info().name.clone(),
            index: PROJECTION_ITERATIONS,
            value: residual,
        };
        let mut fresh = false;
        let mut residual = self.evaluate(model, p, scratch, q)?;
        let mut iterations = 0;
        while residual > PROJECTION_TOL {
            if iterations == PROJECTION_ITERATIONS || !residual.is_finite() {
                return Err(failed(residual));
            }
            if !self.lu_valid || (iterations >= 2 && !fresh) {
                model.mass_matrix(p, &State::configuration(q), scratch, &mut self.mass)?;
                if !self.factor_evaluated() {
                    return Err(failed(residual));
                }
                fresh = true;
            }
            for (c, &row) in self.rows.iter().enumerate() {
                self.b[n + c] = -self.phi[row];
            }
            let mut dq = std::mem::take(&mut self.force);
            dq.fill(0.0);
            let ok = self.solve(&mut dq);
            for (q, d) in q.iter_mut().zip(&dq) {
                *q += d;
            }
            self.force = dq;
            if !ok {
                return Err(failed(residual));
            }
            residual = self.evaluate(model, p, scratch, q)?;
            iterations += 1;
        }
        // The rates at the projected configuration, whose Φ_q was evaluated last.
        let speed = v.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
        for iteration in 0..PROJECTION_ITERATIONS {
            for (c, &row) in self.rows.iter().enumerate() {
                self.b[n + c] = -(0..n)
                    .map(|j| self.jac[row + j * self.r] * v[j])
                    .sum::<f64>();
            }
            let rate: f64 = (0..self.rows.len())
                .map(|c| {
                    let row = self.rows[c];
                    let big = (0..n).fold(0.0_f64, |a, j| a.max(self.jac[row + j * self.r].abs()));
                    self.b[n + c].abs() / if big > 0.0 { big } else { 1.0 }
                })
                .fold(0.0, f64::max);
            if rate <= PROJECTION_TOL * speed {
                self.residual = residual;
                return Ok(());
            }
            if !self.lu_valid || (iteration >= 2 && !fresh) {
                model.mass_matrix(p, &State::configuration(q), scratch, &mut self.mass)?;
                if !self.factor_evaluated() {
                    return Err(failed(residual));
                }
                fresh = true;
                for (c, &row) in self.rows.iter().enumerate() {
                    self.b[n + c] = -(0..n)
                        .map(|j| self.jac[row + j * self.r] * v[j])
                        .sum::<f64>();
                }
            }
            let mut dv = std::mem::take(&mut self.force);
            dv.fill(0.0);
            let ok = self.solve(&mut dv);
            for (v, d) in v.iter_mut().zip(&dv) {
                *v += d;
            }
            self.force = dv;
            if !ok {
                return Err(failed(residual));
            }
        }
        Err(failed(residual))
    }

    /// The branch check at `q`: why the run stops, where the dependent block's determinant
    /// has left the branch's sign or reached a toggle position ([`crate::assembly`]); where it
    /// has not but is small, the partition is chosen anew (module docs).
    pub(crate) fn left_branch<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        q: &[f64],
    ) -> Result<Option<Divergence>, AnalysisError> {
        model.constraint_jacobian(p, &State::configuration(q), scratch, &mut self.jac)?;
        let determinant = self
            .branch
            .partition
            .scaled_determinant(&self.jac, self.r)?;
        let toggle = determinant.abs() <= TOGGLE_TOL;
        if toggle || determinant * self.branch.sign < 0.0 {
            return Ok(Some(Divergence::BranchFlip {
                determinant,
                toggle,
                dependent: self.branch.dependent.clone(),
            }));
        }
        if determinant.abs() < REPARTITION_BELOW {
            self.repartition(model, determinant.abs())?;
        }
        Ok(None)
    }

    /// Takes the partition of `self.jac` where its block's row-scaled determinant is at least
    /// twice `current` and it has as many independent equations (module docs).
    fn repartition<M: Model>(&mut self, model: &M, current: f64) -> Result<(), AnalysisError> {
        let names = model.info().coordinate_names();
        let Ok(partition) = Partition::of(&self.jac, self.r, &names, &[]) else {
            return Ok(());
        };
        if partition.equations.len() != self.rows.len()
            || partition.dependent == self.branch.partition.dependent
        {
            return Ok(());
        }
        let determinant = partition.scaled_determinant(&self.jac, self.r)?;
        if determinant.abs() >= 2.0 * current {
            self.rows = partition.equations.clone();
            self.lu_valid = false;
            self.branch = Branch {
                dependent: partition
                    .dependent
                    .iter()
                    .map(|&i| names[i].clone())
                    .collect(),
                partition,
                sign: determinant.signum(),
            };
        }
        Ok(())
    }
}

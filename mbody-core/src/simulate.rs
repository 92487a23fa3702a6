//! Nonlinear simulation of `M(q) q̈ = Q(t, q, q̇, u(t), u̇(t))`.
//!
//! A model with closed loops is integrated in the same way, with `q̈` of the bordered system
//! `M q̈ + Φ_qᵀ λ = Q`, `Φ_q q̈ = −γ`, and a projection onto the loops after every step and at
//! every sample ([`crate::constrained_motion`]); its run stops with
//! [`Divergence::BranchFlip`] where the loops would leave their assembly branch.
//!
//! **First-order form.** `x = (q, q̇)`, `ẋ = f(t, x) = (q̇, M(q)⁻¹ Q)`, with the Jacobian
//! `J = [[0, I], [M⁻¹ ∂Q/∂q, M⁻¹ ∂Q/∂q̇]]` from the generated force Jacobians (the term
//! `−M⁻¹ (∂M/∂q) q̈` is left out: `J` only drives the Newton iteration, not the accuracy).
//!
//! **Integrator.** The models are stiff (the mud bike has modes up to 78 Hz next to a fast
//! overdamped one, and a cubic contact law), so the integrator is implicit and L-stable:
//! TR-BDF2 with an embedded third-order error estimate, step-size control and cubic Hermite
//! dense output (crate-private module `trbdf2`). A crate was considered: `diffsol` (BDF/SDIRK
//! with root finding) pulls in `faer`, `petgraph`, `serde` and its own linear-algebra layers,
//! which costs minutes of the 2-core CI budget for a 22-state dense problem, and its event API
//! would still need the restart logic below. TR-BDF2 on nalgebra's dense LU is about 300
//! lines, uses the generated Jacobians directly, and its accuracy is checked by the tests
//! (closed-form linear responses, energy conservation, agreement with the exact linear
//! response).
//!
//! **Inputs.** Any [`TimeInput`]: a [`RoadInput`](crate::RoadInput) of time profiles, a
//! [`ProfileInput`](crate::ProfileInput) (a road profile under wheels at fixed offsets), or a
//! [`Terrain`](crate::Terrain), whose heights are read under the contacts' current positions,
//! so that every evaluation of `u`, `u̇` (stages, samples, events) reads the current `q`, `q̇`;
//! its `∂u/∂q` is not in the Jacobian `J` ([`crate::terrain`]). A smooth input (a sum of
//! cosines, a tire's envelope) has no breakpoints inside its extent, hence no restarts.
//!
//! **Discontinuities.** Steps end exactly at every [breakpoint](TimeInput::breakpoints)
//! of the inputs, where `u̇` may jump (the stage at the step end sees the limit from before),
//! and the integrator restarts there. An ideal step of height `Y` in input `j` puts the impulse
//! `∂Q/∂u̇ e_j Y δ(t − τ)` into the forces: the rates jump by
//! `Δq̇ = M⁻¹ ∂Q/∂u̇ e_j Y`, with `∂Q/∂u̇` evaluated at `q`, `q̇` before the jump and the input half
//! way up the step (exact when `Q` is affine in `u̇` with a coefficient that does not change
//! during the jump, as for a contact damper that stays in contact).
//!
//! **Contacts.** A unilateral contact only pushes: with its deflection `δ`
//! ([`Model::contact_deflections`]) and its law `F(δ, δ̇)` ([`Model::contact_laws`]) its force
//! in the generated `Q` is `max(0, F)` while `δ > 0` and zero otherwise. Each contact has two
//! switching functions: `δ` (it touches) and `min(δ, F)` (it pushes). The force has a kink
//! where `F` reaches zero while `δ > 0` (the damping term wins as the body moves away: the
//! contact lets go before `δ = 0`, with no sticking phase) and jumps at a touchdown with
//! `δ̇ > 0`, where the damper's `c δ̇` acts at once; both are events, as is `δ` reaching zero.
//! After every accepted step the signs of both functions at its end are compared with the
//! contact states; a change is located on the dense output by the Illinois method, the step
//! is cut back to the first switch, the state there is taken from the dense output, and the
//! integrator restarts with a fresh Jacobian. A contact is on when `δ > 0`; it is clamped when
//! `δ > 0` but `F ≤ 0` ([`ContactHistory::clamped`]).
//!
//! **Energy.** While a contact does not push, its energy `E(δ)` is not stored in the system:
//! the contact is assumed to recover its shape at once, so the energy it held when it let go
//! is booked as dissipated (and taken back if it pushes again while still deflected). The
//! dissipated energy `W` integrates besides the damping power `2 D` of the dampers and of the
//! pushing contacts over each step: the power is evaluated on the dense output at the five
//! Gauss–Legendre nodes of the step, and its interpolating quartic is integrated exactly to
//! each sample in the step and to its end (exact for the quartic power of a linear damper on the
//! cubic interpolant, and five evaluations a step however many samples it holds); see
//! [`Energies`](crate::Energies): with constant inputs `T + V + W` stays at its start value.
//!
//! The Newton iterations of the implicit stages evaluate `M` and `Q` only (no factorization of
//! `M`): see the crate-private `trbdf2` module. `M` is factored for `f` itself, at the start
//! of the run, after each discontinuity and at each sample.
//!
//! **Output.** The same [`TimeHistory`] as the linear response, on the same sample grid, with
//! `q̈ = f(t, x)` at each sample, the point positions [`Model::points`] and `T`, `V`, `W` per
//! sample; the contact deflections, forces, lift-off and clamped intervals; [`Warning`]s of
//! [`WarningLimits`] (lift-off, penetration, point distances, coordinate ranges); and solver
//! counters.
//!
//! **Divergence.** An unstable model walks away without bound; [`DivergenceLimits`] (coordinate
//! bounds, a largest kinetic energy) and the step budget stop such a run early, after an
//! accepted step, and [`Simulation::outcome`] says when and why (crate-private module
//! `divergence`).

use nalgebra::{DMatrix, DVector};

use crate::constrained_motion::LoopDynamics;
use crate::eigen::SmallCholesky;

use crate::divergence::Watch as DivergenceWatch;
pub use crate::divergence::{Divergence, DivergenceLimits, Outcome};
use crate::error::AnalysisError;
use crate::evaluate::{check_parameters, check_vector, coordinate_names, input_names};
use crate::history::{Energies, SampleGrid, TimeHistory};
use crate::model::{Model, State, check_len};
use crate::road::{Side, TimeInput, point_index};
use crate::terrain::Contacts;
use crate::trbdf2::{Attempt, OdeSystem, Stepper, Tolerances, hermite};
use crate::warnings::Watch;
pub use crate::warnings::{
    CoordinateRange, DistanceLimit, Warning, WarningKind, WarningLimits, rolling_note,
};

/// Options of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// The sample grid.
    pub grid: SampleGrid,
    /// Relative tolerance of the local error (default `1e-4`: for the mud bike after the 0.1 m
    /// enveloped step, lift-off times within 2e-4 s of a run at `1e-8`; tighten it for
    /// quantitative comparisons).
    pub rtol: f64,
    /// Absolute tolerance of the local error, SI units of each state (default `1e-6`).
    pub atol: f64,
    /// First step size (s, default `1e-5`).
    pub initial_step: f64,
    /// Largest step size (s, default `1e-2`): a contact that lifts off and touches down within
    /// one step would go unnoticed.
    pub max_step: f64,
    /// Largest number of attempted steps (default `10⁷`); using them up stops the run with
    /// [`Divergence::StepLimit`].
    pub max_steps: usize,
    /// What to warn about.
    pub limits: WarningLimits,
    /// What stops the run as diverged (default: nothing but the step budget).
    pub divergence: DivergenceLimits,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            grid: SampleGrid::default(),
            rtol: 1e-4,
            atol: 1e-6,
            initial_step: 1e-5,
            max_step: 1e-2,
            max_steps: 10_000_000,
            limits: WarningLimits::default(),
            divergence: DivergenceLimits::default(),
        }
    }
}

/// One unilateral contact's history.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactHistory {
    /// Its name.
    pub name: String,
    /// Deflection per sample (m, positive in contact).
    pub deflection: Vec<f64>,
    /// Normal force per sample (N, never negative): `max(0, F(δ, δ̇))` while `δ > 0`, else 0.
    pub force: Vec<f64>,
    /// Lift-off intervals `(start, end)` (`δ <= 0`), located as events; `end` is `None` when
    /// still off at the end.
    pub lift_off: Vec<(f64, Option<f64>)>,
    /// Clamped intervals `(start, end)`: deflected (`δ > 0`) while its law would pull
    /// (`F <= 0`), so that it carries no force; located as events, `end` as for `lift_off`.
    pub clamped: Vec<(f64, Option<f64>)>,
}

/// Solver counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large or Newton failure).
    pub rejected: usize,
    /// Evaluations of `M` and `Q` (in the Newton iterations, and of `f = (q̇, M⁻¹Q)` with a
    /// Cholesky factorization after restarts).
    pub rhs_evaluations: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// LU factorizations of the iteration matrix.
    pub factorizations: usize,
    /// Newton iterations that did not converge (each retried with a fresh Jacobian or a
    /// smaller step).
    pub newton_failures: usize,
    /// Contact switches located (touching and pushing, each counted).
    pub events: usize,
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The sampled histories, with energies.
    pub history: TimeHistory,
    /// One entry per contact.
    pub contacts: Vec<ContactHistory>,
    /// Excursions beyond the limits, by start time.
    pub warnings: Vec<Warning>,
    /// Solver counters.
    pub stats: SolverStats,
    /// Whether the run reached the end of the grid or was stopped as diverged (or, with
    /// closed loops, where they would leave their branch).
    pub outcome: Outcome,
    /// The row-scaled constraint residual `max_i |Φ_i| / max_j |(Φ_q)_ij|` (m or rad) of each
    /// sample of a model with closed loops ([`crate::constrained::scaled_residual`]); empty for
    /// a model without loops.
    pub constraint_residual: Vec<f64>,
}

struct System<'a, M: Model> {
    model: &'a M,
    p: &'a M::Params,
    road: &'a dyn TimeInput,
    /// The terrain's contact points, when the inputs depend on them.
    terrain: Option<Contacts<'a>>,
    n: usize,
    u: Vec<f64>,
    ud: Vec<f64>,
    mass: Vec<f64>,
    force: Vec<f64>,
    names: Vec<String>,
    chol: SmallCholesky,
    scratch: M::Scratch,
    /// The constrained dynamics of a model with closed loops.
    loops: Option<LoopDynamics>,
}

impl<M: Model> System<'_, M> {
    /// `u`, `u̇` into `self.u`, `self.ud` at `(t, q, q̇)`: the contacts' current positions for a
    /// terrain, else the time input's.
    fn inputs(&mut self, t: f64, side: Side, q: &[f64], v: &[f64]) -> Result<(), AnalysisError> {
        match &mut self.terrain {
            Some(c) => c.eval(
                self.model,
                self.p,
                &mut self.scratch,
                (t, side),
                q,
                v,
                (&mut self.u, &mut self.ud),
            ),
            None => {
                self.road.eval_into(t, side, &mut self.u, &mut self.ud);
                Ok(())
            }
        }
    }

    /// Factors `M(q)` into `self.chol`; `Ok(false)` when it is not finite, the typed error when
    /// it is not positive definite.
    fn mass_factor(&mut self, q: &[f64]) -> Result<bool, AnalysisError> {
        self.model.mass_matrix(
            self.p,
            &State::configuration(q),
            &mut self.scratch,
            &mut self.mass,
        )?;
        if self.mass.iter().any(|v| !v.is_finite()) {
            return Ok(false);
        }
        if self.chol.factor(&self.mass) {
            return Ok(true);
        }
        let m = DMatrix::from_column_slice(self.n, self.n, &self.mass);
        crate::eigen::mass_cholesky(&m, &self.names)?;
        // Positive definite by the eigenvalues but not by the pivots: tiny pivots.
        Ok(false)
    }
}

impl<M: Model> OdeSystem for System<'_, M> {
    fn rhs(
        &mut self,
        t: f64,
        at_end: bool,
        x: &DVector<f64>,
        out: &mut DVector<f64>,
    ) -> Result<bool, AnalysisError> {
        let n = self.n;
        let side = if at_end { Side::Left } else { Side::Right };
        let (q, v) = x.as_slice().split_at(n);
        self.inputs(t, side, q, v)?;
        if let Some(l) = &mut self.loops {
            let s = State::new(t, q, v, &self.u, &self.ud);
            if !l.accelerations(self.model, self.p, &mut self.scratch, &s, &mut self.force)? {
                return Ok(false);
            }
        } else {
            if !self.mass_factor(q)? {
                return Ok(false);
            }
            let s = State::new(t, q, v, &self.u, &self.ud);
            self.model
                .forces(self.p, &s, &mut self.scratch, &mut self.force)?;
            self.chol.solve(&mut self.force);
        }
        let o = out.as_mut_slice();
        o[..n].copy_from_slice(v);
        o[n..].copy_from_slice(&self.force);
        Ok(o.iter().all(|v| v.is_finite()))
    }

    fn mass_and_forces(
        &mut self,
        t: f64,
        at_end: bool,
        q: &[f64],
        v: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) -> Result<bool, AnalysisError> {
        let side = if at_end { Side::Left } else { Side::Right };
        self.inputs(t, side, q, v)?;
        let s = State::new(t, q, v, &self.u, &self.ud);
        if let Some(l) = &mut self.loops {
            // The constrained accelerations with the identity for the mass matrix.
            mass.fill(0.0);
            mass.iter_mut().step_by(self.n + 1).for_each(|m| *m = 1.0);
            return l.accelerations(self.model, self.p, &mut self.scratch, &s, force);
        }
        self.model
            .mass_matrix(self.p, &s, &mut self.scratch, mass)?;
        self.model.forces(self.p, &s, &mut self.scratch, force)?;
        Ok(mass.iter().chain(force.iter()).all(|v| v.is_finite()))
    }

    fn jacobian(
        &mut self,
        t: f64,
        x: &DVector<f64>,
        mass: &mut [f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) -> Result<bool, AnalysisError> {
        let (q, v) = x.as_slice().split_at(self.n);
        self.inputs(t, Side::Right, q, v)?;
        let (p, scratch) = (self.p, &mut self.scratch);
        let s = State::new(t, q, v, &self.u, &self.ud);
        if let Some(l) = &mut self.loops {
            return l.jacobian(self.model, p, scratch, &s, mass, dq, dqd);
        }
        self.model.mass_matrix(p, &s, scratch, mass)?;
        self.model.forces_dq(p, &s, scratch, dq)?;
        self.model.forces_dqd(p, &s, scratch, dqd)?;
        Ok(mass
            .iter()
            .chain(dq.iter())
            .chain(dqd.iter())
            .all(|v| v.is_finite()))
    }
}

fn check_positive(option: &'static str, v: f64) -> Result<(), AnalysisError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::InvalidOption {
            option,
            value: v.to_string(),
            expected: "a positive finite number",
        })
    }
}

/// The watched quantities, resolved to indices.
struct Watches {
    lift_off: Vec<Watch>,
    penetration: Vec<(usize, f64, Watch)>,
    distances: Vec<(usize, usize, f64, Watch)>,
    ranges: Vec<(usize, f64, f64, Watch)>,
}

impl Watches {
    fn new<M: Model>(model: &M, limits: &WarningLimits) -> Result<Self, AnalysisError> {
        let info = model.info();
        let names = coordinate_names(model);
        let mut penetration = Vec::new();
        if let Some(limit) = limits.max_contact_deflection {
            check_positive("max_contact_deflection", limit)?;
            for (i, contact) in info.contacts.iter().enumerate() {
                penetration.push((
                    i,
                    limit,
                    Watch::new(WarningKind::Penetration {
                        contact: contact.clone(),
                        limit,
                    }),
                ));
            }
        }
        let mut distances = Vec::new();
        for d in &limits.distances {
            check_positive("distance limit", d.max)?;
            let (ia, ib) = (point_index(model, &d.a)?, point_index(model, &d.b)?);
            let kind = WarningKind::Distance {
                a: info.points[ia].name.clone(),
                b: info.points[ib].name.clone(),
                limit: d.max,
            };
            distances.push((ia, ib, d.max, Watch::new(kind)));
        }
        let mut ranges = Vec::new();
        for r in &limits.ranges {
            let i = r.resolve(&names, "coordinate range")?;
            let kind = WarningKind::OutOfRange {
                coordinate: names[i].clone(),
                min: r.min,
                max: r.max,
            };
            ranges.push((i, r.min, r.max, Watch::new(kind)));
        }
        let lift_off = info
            .contacts
            .iter()
            .map(|contact| {
                Watch::new(WarningKind::LiftOff {
                    contact: contact.clone(),
                })
            })
            .collect();
        Ok(Watches {
            lift_off,
            penetration,
            distances,
            ranges,
        })
    }
}

/// The mutable state of a run besides the integrator.
struct Run {
    hist: TimeHistory,
    kinetic: Vec<f64>,
    potential: Vec<f64>,
    dissipated: Vec<f64>,
    contacts: Vec<ContactHistory>,
    warnings: Vec<Warning>,
    watches: Watches,
    lift_off_warnings: bool,
    /// Per contact: `δ > 0`.
    on: Vec<bool>,
    /// Per contact: `δ > 0` and `F > 0`.
    push: Vec<bool>,
    /// The dissipated energy `W` at the integrator's current time.
    account: f64,
    defl: Vec<f64>,
    laws: Vec<f64>,
    points: Vec<f64>,
    /// The row-scaled constraint residual per sample (a model with loops).
    residual: Vec<f64>,
}

impl Run {
    /// Writes sample `k` at `(t, x)` with the dissipated energy `dissipated`.
    #[allow(clippy::too_many_arguments)]
    fn record<M: Model>(
        &mut self,
        sys: &mut System<'_, M>,
        k: usize,
        t: f64,
        x: &DVector<f64>,
        dissipated: f64,
        f: &mut DVector<f64>,
    ) -> Result<(), AnalysisError> {
        let n = sys.n;
        let on_loops;
        let x = match &mut sys.loops {
            Some(l) => {
                let mut y = x.clone();
                l.project(sys.model, sys.p, &mut sys.scratch, &mut y)?;
                self.residual[k] = l.residual;
                on_loops = y;
                &on_loops
            }
            None => x,
        };
        if !sys.rhs(t, false, x, f)? {
            return Err(AnalysisError::NotFinite {
                what: "acceleration at a sample",
                name: format!("t = {t}"),
                index: k,
                value: f64::NAN,
            });
        }
        let (q, v) = x.as_slice().split_at(n);
        self.hist.q.column_mut(k).copy_from_slice(q);
        self.hist.qd.column_mut(k).copy_from_slice(v);
        self.hist.qdd.column_mut(k).copy_from(&f.rows(n, n));
        self.hist.u.column_mut(k).copy_from_slice(&sys.u);
        self.hist.ud.column_mut(k).copy_from_slice(&sys.ud);
        let s = State::new(t, q, v, &sys.u, &sys.ud);
        let scratch = &mut sys.scratch;
        sys.model.points(sys.p, &s, scratch, &mut self.points)?;
        self.hist
            .positions
            .column_mut(k)
            .copy_from_slice(&self.points);
        self.kinetic[k] = sys.model.kinetic_energy(sys.p, &s, scratch)?;
        sys.model
            .contact_deflections(sys.p, &s, scratch, &mut self.defl)?;
        sys.model.contact_laws(sys.p, &s, scratch, &mut self.laws)?;
        let nc = self.defl.len();
        let released: f64 = (0..nc)
            .filter(|&i| !self.push[i])
            .map(|i| self.laws[nc + i])
            .sum();
        self.potential[k] = sys.model.potential_energy(sys.p, &s, scratch)? - released;
        self.dissipated[k] = dissipated;
        let w = &mut self.warnings;
        for (i, c) in self.contacts.iter_mut().enumerate() {
            c.deflection[k] = self.defl[i];
            c.force[k] = if self.defl[i] > 0.0 {
                self.laws[i].max(0.0)
            } else {
                0.0
            };
            if self.lift_off_warnings && !self.on[i] {
                self.watches.lift_off[i].update(w, t, -self.defl[i], -self.defl[i]);
            }
        }
        for (i, limit, watch) in &mut self.watches.penetration {
            let d = self.defl[*i];
            watch.check(w, t, d, d - *limit);
        }
        for (a, b, max, watch) in &mut self.watches.distances {
            let dx = self.points[2 * *a] - self.points[2 * *b];
            let dy = self.points[2 * *a + 1] - self.points[2 * *b + 1];
            let d = dx.hypot(dy);
            watch.check(w, t, d, d - *max);
        }
        for (i, min, max, watch) in &mut self.watches.ranges {
            let v = q[*i];
            watch.check(w, t, v, (*min - v).max(v - *max));
        }
        Ok(())
    }

    /// Contact `i` starts (`push`) or stops pushing at `t`, where its energy is `energy`: the
    /// energy leaves the stored potential for the dissipated account, or comes back.
    fn set_push(&mut self, i: usize, push: bool, energy: f64) {
        self.push[i] = push;
        self.account += if push { -energy } else { energy };
    }

    /// Opens or closes contact `i`'s clamped interval at `t` after its switches there.
    fn update_clamped(&mut self, i: usize, t: f64) {
        let clamped = self.on[i] && !self.push[i];
        let c = &mut self.contacts[i];
        let open = c.clamped.last().is_some_and(|l| l.1.is_none());
        if clamped && !open {
            c.clamped.push((t, None));
        } else if !clamped
            && open
            && let Some(last) = c.clamped.last_mut()
        {
            last.1 = Some(t);
        }
    }

    /// A contact touched (`on`) or lifted off at `t`.
    fn switch(&mut self, i: usize, t: f64, on: bool) {
        self.on[i] = on;
        let c = &mut self.contacts[i];
        if on {
            if let Some(last) = c.lift_off.last_mut() {
                last.1 = Some(t);
            }
            self.watches.lift_off[i].close(&mut self.warnings, t);
        } else {
            c.lift_off.push((t, None));
            if self.lift_off_warnings {
                self.watches.lift_off[i].open(&mut self.warnings, t, 0.0, 0.0);
            }
        }
    }
}

/// Contact deflections `defl` and laws `laws` ([`Model::contact_laws`]) at `(t, x)`.
fn contact_state<M: Model>(
    sys: &mut System<'_, M>,
    t: f64,
    side: Side,
    x: &DVector<f64>,
    defl: &mut [f64],
    laws: &mut [f64],
) -> Result<(), AnalysisError> {
    let (q, v) = x.as_slice().split_at(sys.n);
    sys.inputs(t, side, q, v)?;
    let s = State::new(t, q, v, &sys.u, &sys.ud);
    sys.model
        .contact_deflections(sys.p, &s, &mut sys.scratch, defl)?;
    sys.model.contact_laws(sys.p, &s, &mut sys.scratch, laws)?;
    Ok(())
}

/// A switching function of one contact (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Event {
    /// `δ`: the contact touches.
    Touch(usize),
    /// `min(δ, F)`: the contact pushes.
    Push(usize),
}

impl Event {
    fn value(self, defl: &[f64], laws: &[f64]) -> f64 {
        match self {
            Event::Touch(i) => defl[i],
            Event::Push(i) => defl[i].min(laws[i]),
        }
    }

    /// The contact state this function switches, in `run`.
    fn state(self, run: &Run) -> bool {
        match self {
            Event::Touch(i) => run.on[i],
            Event::Push(i) => run.push[i],
        }
    }
}

/// The dissipated power at `(t, x)`: `2 D` less the damping power of the contacts that do not
/// push (`push`). `defl` and `laws` are buffers.
fn dissipated_power<M: Model>(
    sys: &mut System<'_, M>,
    t: f64,
    x: &DVector<f64>,
    push: &[bool],
    defl: &mut [f64],
    laws: &mut [f64],
) -> Result<f64, AnalysisError> {
    contact_state(sys, t, Side::Right, x, defl, laws)?;
    let (q, v) = x.as_slice().split_at(sys.n);
    let s = State::new(t, q, v, &sys.u, &sys.ud);
    let d = sys.model.dissipation(sys.p, &s, &mut sys.scratch)?;
    let nc = push.len();
    let idle: f64 = (0..nc)
        .filter(|&c| !push[c])
        .map(|c| laws[2 * nc + c])
        .sum();
    Ok(2.0 * d - idle)
}

/// The five Gauss–Legendre nodes on `[0, 1]`.
const POWER_NODES: [f64; 5] = [
    0.046_910_077_030_668_004,
    0.230_765_344_947_158_45,
    0.5,
    0.769_234_655_052_841_6,
    0.953_089_922_969_332,
];

/// The dissipated energy's quadrature over a step: the power at [`POWER_NODES`] of the step's
/// part `[a, b]`, and the antiderivatives `Lⱼ(θ) = ∫₀^θ ℓⱼ` of the nodes' Lagrange polynomials
/// (monomial coefficients of `θ¹ … θ⁵`), so that `∫ₐ^{a + θ(b − a)} P = (b − a) Σⱼ Pⱼ Lⱼ(θ)`
/// for the interpolating quartic of `P`.
struct Quadrature {
    x: DVector<f64>,
    defl: Vec<f64>,
    laws: Vec<f64>,
    antiderivatives: [[f64; 5]; 5],
    power: [f64; 5],
    span: (f64, f64),
}

impl Quadrature {
    fn new(n: usize, nc: usize) -> Self {
        let mut antiderivatives = [[0.0; 5]; 5];
        for (j, a) in antiderivatives.iter_mut().enumerate() {
            // ℓⱼ(θ) = Πₖ≠ⱼ (θ − θₖ) / (θⱼ − θₖ), multiplied out in powers of θ.
            let mut c = [0.0; 5];
            c[0] = 1.0;
            let mut degree = 0;
            for (k, &tk) in POWER_NODES.iter().enumerate() {
                if k == j {
                    continue;
                }
                let scale = 1.0 / (POWER_NODES[j] - tk);
                for i in (0..=degree + 1).rev() {
                    let shifted = if i > 0 { c[i - 1] } else { 0.0 };
                    c[i] = (shifted - tk * c[i]) * scale;
                }
                degree += 1;
            }
            for (i, ai) in a.iter_mut().enumerate() {
                *ai = c[i] / (i + 1) as f64;
            }
        }
        Quadrature {
            x: DVector::zeros(2 * n),
            defl: vec![0.0; nc],
            laws: vec![0.0; 3 * nc],
            antiderivatives,
            power: [0.0; 5],
            span: (0.0, 0.0),
        }
    }

    /// Evaluates the power at the nodes of `[a, b]` inside the step `(t, t + h]` from `x`, on
    /// the dense output, for [`Quadrature::to`].
    #[allow(clippy::too_many_arguments)]
    fn sample<M: Model>(
        &mut self,
        sys: &mut System<'_, M>,
        st: &Stepper,
        t: f64,
        h: f64,
        x: &DVector<f64>,
        (a, b): (f64, f64),
        push: &[bool],
    ) -> Result<(), AnalysisError> {
        self.span = (a, b);
        if b <= a {
            return Ok(());
        }
        for (p, &node) in self.power.iter_mut().zip(&POWER_NODES) {
            let s = a + (b - a) * node;
            hermite(x, &st.k1, &st.x_new, &st.k3, h, (s - t) / h, &mut self.x);
            *p = dissipated_power(sys, s, &self.x, push, &mut self.defl, &mut self.laws)?;
        }
        Ok(())
    }

    /// The energy dissipated over `[a, s]` of the part last sampled, `a ≤ s ≤ b`.
    fn to(&self, s: f64) -> f64 {
        let (a, b) = self.span;
        if b <= a {
            return 0.0;
        }
        let theta = ((s - a) / (b - a)).clamp(0.0, 1.0);
        let sum: f64 = self
            .antiderivatives
            .iter()
            .zip(&self.power)
            .map(|(c, p)| p * c.iter().rev().fold(0.0, |acc, ci| acc * theta + ci) * theta)
            .sum();
        (b - a) * sum
    }
}

/// Applies the ideal steps at `t` to the rates (see the module docs).
fn apply_jumps<M: Model>(
    sys: &mut System<'_, M>,
    jumps: &[crate::road::Jump],
    t: f64,
    x: &mut DVector<f64>,
) -> Result<(), AnalysisError> {
    let n = sys.n;
    let m = sys.u.len();
    for j in jumps {
        let (q, v) = x.as_slice().split_at(n);
        sys.inputs(t, Side::Left, q, v)?;
        sys.u[j.channel] += 0.5 * j.height;
        let mut dud = vec![0.0; n * m];
        let s = State::new(t, q, v, &sys.u, &sys.ud);
        sys.model
            .forces_dud(sys.p, &s, &mut sys.scratch, &mut dud)?;
        let mut dv: Vec<f64> = (0..n).map(|i| dud[i + j.channel * n] * j.height).collect();
        let solved = match &mut sys.loops {
            Some(l) => l.impulse(sys.model, sys.p, &mut sys.scratch, q, &mut dv)?,
            None => {
                sys.mass_factor(q)? && {
                    sys.chol.solve(&mut dv);
                    true
                }
            }
        };
        if !solved {
            return Err(AnalysisError::NotFinite {
                what: "mass matrix entry at a jump",
                name: format!("t = {t}"),
                index: 0,
                value: f64::NAN,
            });
        }
        for i in 0..n {
            x[n + i] += dv[i];
        }
    }
    Ok(())
}

/// Simulates `model` from `(q0, q̇0)` at `t = 0` under `road` (see the module docs).
///
/// The quarter car let go 1 cm above its equilibrium on a flat road: undamped it would
/// exchange energy forever; with its dampers the motion dies out and it comes back to rest,
/// and `T + V` never rises above its start:
///
/// ```
/// use mbody_compiler::EvaluatedModel;
/// use mbody_core::{
///     EquilibriumOptions, Model, Profile, RoadInput, SampleGrid, SimulationOptions,
///     find_equilibrium, simulate,
/// };
///
/// let car = EvaluatedModel::compile(include_str!("../../models/quarter_car.mbd"))
///     .expect("the README's quarter car compiles");
/// let p = car.params();
/// let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default())?;
/// let start = [eq.q[0] + 0.01, eq.q[1]];
/// let flat = RoadInput::new(vec![Profile::Zero])?;
/// let options = SimulationOptions {
///     grid: SampleGrid { t_end: 4.0, dt: 0.01 },
///     ..SimulationOptions::default()
/// };
/// let run = simulate(&car, &p, &start, &[0.0, 0.0], &flat, &options)?;
/// let h = &run.history;
/// let last = h.t.len() - 1;
/// assert!((h.q[(0, last)] - eq.q[0]).abs() < 1e-5 && (h.q[(1, last)] - eq.q[1]).abs() < 1e-5);
/// let energy = h.energy.as_ref().expect("a simulation gives T and V").total();
/// assert!(energy.iter().all(|&e| e <= energy[0] + 1e-6));
/// # Ok::<(), mbody_core::AnalysisError>(())
/// ```
pub fn simulate<M: Model, I: TimeInput>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    qd0: &[f64],
    road: &I,
    options: &SimulationOptions,
) -> Result<Simulation, AnalysisError> {
    check_parameters(model, p)?;
    let names = coordinate_names(model);
    let inputs = input_names(model);
    check_vector("q0", "start coordinate", &names, q0)?;
    check_vector("qd0", "start rate", &names, qd0)?;
    check_len("road channels", road.channel_count(), inputs.len())?;
    check_positive("rtol", options.rtol)?;
    check_positive("atol", options.atol)?;
    check_positive("initial_step", options.initial_step)?;
    check_positive("max_step", options.max_step)?;
    let times = options.grid.times()?;
    let divergence = DivergenceWatch::new(&options.divergence, &names)?;
    let t_end = times.last().copied().unwrap_or(0.0);
    let info = model.info();
    let (n, m, nc) = (names.len(), inputs.len(), info.contacts.len());
    let eps = 1e-12 * t_end.max(1.0);
    let (start, loops) = if info.loops.is_empty() {
        (None, None)
    } else {
        let (a, l) = LoopDynamics::start(model, p, q0, qd0)?;
        (Some((a.q, a.qd)), Some(l))
    };
    let (q0, qd0) = start
        .as_ref()
        .map_or((q0, qd0), |(q, qd)| (q.as_slice(), qd.as_slice()));

    let terrain = match road.terrain() {
        Some(t) => Some(Contacts::new(t, model, p)?),
        None => None,
    };
    let mut sys = System {
        model,
        p,
        road,
        terrain,
        n,
        u: vec![0.0; m],
        ud: vec![0.0; m],
        mass: vec![0.0; n * n],
        force: vec![0.0; n],
        names: names.clone(),
        chol: SmallCholesky::new(n),
        scratch: model.scratch(),
        loops,
    };
    let samples = times.len();
    let point_names = info.points.iter().map(|p| p.name.clone()).collect();
    let mut run = Run {
        hist: TimeHistory::zeros(names.clone(), inputs, point_names, times),
        kinetic: vec![0.0; samples],
        potential: vec![0.0; samples],
        dissipated: vec![0.0; samples],
        contacts: info
            .contacts
            .iter()
            .map(|name| ContactHistory {
                name: name.clone(),
                deflection: vec![0.0; samples],
                force: vec![0.0; samples],
                lift_off: Vec::new(),
                clamped: Vec::new(),
            })
            .collect(),
        warnings: Vec::new(),
        watches: Watches::new(model, &options.limits)?,
        lift_off_warnings: options.limits.lift_off,
        on: vec![true; nc],
        push: vec![true; nc],
        account: 0.0,
        defl: vec![0.0; nc],
        laws: vec![0.0; 3 * nc],
        points: vec![0.0; 2 * info.points.len()],
        residual: vec![0.0; if info.loops.is_empty() { 0 } else { samples }],
    };
    let all_jumps: Vec<_> = road
        .jumps()
        .into_iter()
        .filter(|j| j.time >= -eps && j.time <= t_end + eps)
        .collect();
    let mut stops: Vec<f64> = road
        .breakpoints()
        .into_iter()
        .filter(|&b| b > eps && b < t_end - eps)
        .collect();
    stops.push(t_end);

    let mut x = DVector::from_iterator(2 * n, q0.iter().chain(qd0).copied());
    let start_jumps: Vec<_> = all_jumps
        .iter()
        .copied()
        .filter(|j| j.time <= eps)
        .collect();
    apply_jumps(&mut sys, &start_jumps, 0.0, &mut x)?;
    let mut d_new = vec![0.0; nc];
    let mut l_new = vec![0.0; 3 * nc];
    contact_state(&mut sys, 0.0, Side::Right, &x, &mut d_new, &mut l_new)?;
    for (i, &d) in d_new.iter().enumerate() {
        run.push[i] = d.min(l_new[i]) > 0.0;
        if d <= 0.0 {
            run.switch(i, 0.0, false);
        }
        run.update_clamped(i, 0.0);
    }
    let mut quad = Quadrature::new(n, nc);
    let tol = Tolerances {
        rtol: options.rtol,
        atol: options.atol,
    };
    let mut stepper = Stepper::new(n, tol);
    let mut f = DVector::zeros(2 * n);
    let mut xs = DVector::zeros(2 * n);
    run.record(&mut sys, 0, 0.0, &x, 0.0, &mut f)?;
    let fail = |t: f64, h: f64, reason| AnalysisError::IntegrationFailed {
        time: t,
        step: h,
        reason,
    };
    if !stepper.restart(&mut sys, 0.0, &x)? {
        return Err(fail(
            0.0,
            0.0,
            "the right-hand side is not finite at the start",
        ));
    }
    let mut stats = SolverStats::default();
    let mut next_sample = 1;
    let mut next_stop = 0;
    let mut t = 0.0;
    let mut h = options.initial_step.min(options.max_step);
    let mut attempts = 0;
    let mut err_prev = 1.0;
    let mut rejected_last = false;
    let mut outcome = Outcome::Completed;
    while t < t_end - eps {
        attempts += 1;
        if attempts > options.max_steps {
            outcome = Outcome::Stopped {
                time: t,
                reason: Divergence::StepLimit {
                    steps: options.max_steps,
                },
            };
            break;
        }
        while stops[next_stop] <= t + eps {
            next_stop += 1;
        }
        let stop = stops[next_stop];
        h = h.min(options.max_step);
        let hit = t + 1.01 * h >= stop;
        if hit {
            h = stop - t;
        }
        if h <= 1e-14 * t.abs().max(1.0) {
            return Err(fail(t, h, "the step size underflowed"));
        }
        let err = match stepper.attempt(&mut sys, t, &x, h)? {
            Attempt::Accepted(err) => err,
            Attempt::Rejected(err) => {
                stats.rejected += 1;
                h *= Stepper::factor_rejected(err);
                rejected_last = true;
                continue;
            }
            Attempt::Failed => {
                stats.rejected += 1;
                rejected_last = true;
                h *= 0.25;
                continue;
            }
        };
        stats.steps += 1;
        let t1 = t + h;
        // Contact switches in (t, t1].
        contact_state(
            &mut sys,
            t1,
            Side::Left,
            &stepper.x_new,
            &mut d_new,
            &mut l_new,
        )?;
        let mut t_next = t1;
        let mut switched: Vec<Event> = Vec::new();
        for e in (0..nc).flat_map(|i| [Event::Touch(i), Event::Push(i)]) {
            let state = e.state(&run);
            if (e.value(&d_new, &l_new) > 0.0) != state {
                let ts = locate(&mut sys, &stepper, t, h, &x, e, state, &mut xs)?;
                if ts < t_next - eps {
                    t_next = ts;
                    switched.clear();
                }
                if ts <= t_next + eps {
                    switched.push(e);
                }
            }
        }
        // Samples in (t, t_next].
        quad.sample(&mut sys, &stepper, t, h, &x, (t, t_next), &run.push)?;
        while next_sample < run.hist.len() && run.hist.t[next_sample] <= t_next + eps {
            let ts = run.hist.t[next_sample].min(t_next);
            hermite(
                &x,
                &stepper.k1,
                &stepper.x_new,
                &stepper.k3,
                h,
                (ts - t) / h,
                &mut xs,
            );
            let w = run.account + quad.to(ts);
            run.record(&mut sys, next_sample, ts, &xs, w, &mut f)?;
            next_sample += 1;
        }
        run.account += quad.to(t_next);
        if switched.is_empty() {
            x.copy_from(&stepper.x_new);
        } else {
            hermite(
                &x,
                &stepper.k1,
                &stepper.x_new,
                &stepper.k3,
                h,
                (t_next - t) / h,
                &mut xs,
            );
            x.copy_from(&xs);
        }
        if let Some(l) = &mut sys.loops {
            l.project(model, p, &mut sys.scratch, &mut x)?;
        }
        let jumps_here: Vec<_> = all_jumps
            .iter()
            .copied()
            .filter(|j| hit && switched.is_empty() && (j.time - t_next).abs() <= eps)
            .collect();
        t = t_next;
        if !jumps_here.is_empty() {
            apply_jumps(&mut sys, &jumps_here, t, &mut x)?;
            let k = next_sample - 1;
            if (run.hist.t[k] - t).abs() <= eps {
                run.record(&mut sys, k, t, &x, run.account, &mut f)?;
            }
        }
        if !switched.is_empty() {
            contact_state(&mut sys, t, Side::Right, &x, &mut d_new, &mut l_new)?;
        }
        for &e in &switched {
            match e {
                Event::Touch(i) => {
                    let on = !run.on[i];
                    run.switch(i, t, on);
                }
                Event::Push(i) => {
                    let push = !run.push[i];
                    run.set_push(i, push, l_new[nc + i]);
                }
            }
            stats.events += 1;
        }
        for &e in &switched {
            let (Event::Touch(i) | Event::Push(i)) = e;
            run.update_clamped(i, t);
        }
        if !switched.is_empty() || hit {
            if !stepper.restart(&mut sys, t, &x)? {
                return Err(fail(
                    t,
                    h,
                    "the right-hand side is not finite after a restart",
                ));
            }
        } else {
            std::mem::swap(&mut stepper.k1, &mut stepper.k3);
        }
        h *= Stepper::factor_accepted(err, err_prev, rejected_last);
        err_prev = err;
        rejected_last = false;
        let (q, v) = x.as_slice().split_at(n);
        let kinetic = if divergence.needs_energy() {
            let s = State::new(t, q, v, &[], &[]);
            model.kinetic_energy(p, &s, &mut sys.scratch)?
        } else {
            0.0
        };
        if let Some(reason) = divergence.check(q, kinetic) {
            outcome = Outcome::Stopped { time: t, reason };
            break;
        }
        if let Some(l) = &mut sys.loops
            && let Some(reason) = l.left_branch(model, p, &mut sys.scratch, q)?
        {
            outcome = Outcome::Stopped { time: t, reason };
            break;
        }
    }
    if outcome == Outcome::Completed {
        // Samples not yet written (t_end reached within eps of the last sample).
        while next_sample < run.hist.len() {
            let ts = run.hist.t[next_sample];
            let w = run.account;
            run.record(&mut sys, next_sample, ts, &x, w, &mut f)?;
            next_sample += 1;
        }
    } else {
        run.hist.truncate(next_sample);
        run.kinetic.truncate(next_sample);
        run.potential.truncate(next_sample);
        run.dissipated.truncate(next_sample);
        for c in &mut run.contacts {
            c.deflection.truncate(next_sample);
            c.force.truncate(next_sample);
        }
        run.residual.truncate(next_sample);
    }
    let c = stepper.counters;
    stats.rhs_evaluations = c.rhs;
    stats.jacobians = c.jacobians;
    stats.factorizations = c.factorizations;
    stats.newton_failures = c.newton_failures;
    let mut warnings = run.warnings;
    warnings.extend(crate::warnings::table_range_warnings(model, p, &run.hist)?);
    warnings.sort_by(|a, b| a.start.total_cmp(&b.start));
    let mut history = run.hist;
    history.energy = Some(Energies {
        kinetic: run.kinetic,
        potential: run.potential,
        dissipated: run.dissipated,
    });
    Ok(Simulation {
        history,
        contacts: run.contacts,
        warnings,
        stats,
        outcome,
        constraint_residual: run.residual,
    })
}

/// The first time in `(t, t + h]` at which the switching function `e` leaves the state `on`
/// (Illinois method on the dense output); returns the end of the final bracket on the switched
/// side.
#[allow(clippy::too_many_arguments)]
fn locate<M: Model>(
    sys: &mut System<'_, M>,
    st: &Stepper,
    t: f64,
    h: f64,
    x: &DVector<f64>,
    e: Event,
    on: bool,
    xs: &mut DVector<f64>,
) -> Result<f64, AnalysisError> {
    let nc = sys.model.info().contacts.len();
    let (mut d, mut l) = (vec![0.0; nc], vec![0.0; 3 * nc]);
    let mut g = |theta: f64, xs: &mut DVector<f64>| -> Result<f64, AnalysisError> {
        hermite(x, &st.k1, &st.x_new, &st.k3, h, theta, xs);
        let side = if theta >= 1.0 {
            Side::Left
        } else {
            Side::Right
        };
        contact_state(sys, t + theta * h, side, xs, &mut d, &mut l)?;
        let v = e.value(&d, &l);
        // Positive on the side the contact starts on.
        Ok(if on { v } else { -v + f64::MIN_POSITIVE })
    };
    let (mut a, mut b) = (0.0_f64, 1.0_f64);
    let (mut ga, mut gb) = (g(a, xs)?, g(b, xs)?);
    if ga <= 0.0 {
        // Already switched at the step start (a touching contact): switch at once.
        return Ok(t + 1e-9 * h);
    }
    let mut side = 0;
    for _ in 0..100 {
        if b - a <= 1e-10 {
            break;
        }
        let c = if gb < 0.0 && ga > 0.0 {
            (a * gb - b * ga) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        let c = if c > a && c < b { c } else { 0.5 * (a + b) };
        let gc = g(c, xs)?;
        if gc > 0.0 {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        }
    }
    Ok(t + b * h)
}

#[cfg(test)]
mod tests {
    use super::{POWER_NODES, Quadrature};

    /// The quadrature integrates a quartic power exactly to every point of the step: against
    /// the antiderivative in closed form, and its nodes' weights (θ = 1) are Gauss–Legendre's.
    #[test]
    fn the_power_quadrature_is_exact_for_quartics_to_every_sample() {
        let mut q = Quadrature::new(1, 0);
        let (a, b) = (0.3, 0.3 + 2.5e-3);
        let p = |s: f64| {
            let x = (s - a) / (b - a);
            1.5 - 2.0 * x + 0.7 * x * x - 3.0 * x.powi(3) + 4.0 * x.powi(4)
        };
        let integral = |s: f64| {
            let x = (s - a) / (b - a);
            (b - a) * (1.5 * x - x * x + 0.7 * x.powi(3) / 3.0 - 0.75 * x.powi(4) + 0.8 * x.powi(5))
        };
        q.span = (a, b);
        for (pj, &node) in q.power.iter_mut().zip(&POWER_NODES) {
            *pj = p(a + (b - a) * node);
        }
        for k in 0..=20 {
            let s = a + (b - a) * k as f64 / 20.0;
            let (got, want) = (q.to(s), integral(s));
            // Rounding of the five terms: a few ulps of (b − a) Σ |coefficients|.
            assert!(
                (got - want).abs() <= 1e-14 * (b - a) * 11.2,
                "{s}: {got} vs {want}"
            );
        }
        let weights: Vec<f64> = q
            .antiderivatives
            .iter()
            .map(|c| c.iter().sum::<f64>())
            .collect();
        let gl = [
            0.118_463_442_528_094_54,
            0.239_314_335_249_683_23,
            0.284_444_444_444_444_45,
            0.239_314_335_249_683_23,
            0.118_463_442_528_094_54,
        ];
        for (w, g) in weights.iter().zip(gl) {
            assert!((w - g).abs() < 1e-14, "{weights:?}");
        }
    }
}

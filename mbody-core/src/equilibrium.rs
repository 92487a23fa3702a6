//! Static equilibrium by damped Newton–Raphson.
//!
//! A static equilibrium of `M q̈ = Q(t, q, q̇, u, u̇)` with `t = 0`, `q̇ = 0`, `u̇ = 0` and the
//! inputs held at `u` is a root of the residual
//!
//! ```text
//! g(q) = −Q(0, q, 0, u, 0) = ∂V/∂q,      ∂g/∂q = K(q) = ∂²V/∂q²  (the generated stiffness)
//! ```
//!
//! Coordinates listed in [`EquilibriumOptions::pinned`] are held at their start value; the
//! iteration solves `g_F(q) = 0` for the free coordinates `F` with the Jacobian `K_FF`.
//!
//! **Step.** With `K_FF = V Λ Vᵀ` (symmetric eigen), the Newton step is the least-norm
//! (pseudo-inverse) solution `d = −Σ_{|λᵢ| > τ} vᵢ (vᵢᵀ g_F) / λᵢ`, `τ = tol_null · max|λ|`, so a
//! singular `K_FF` (a rolling wheel, a free rigid-body motion) gives the equilibrium nearest the
//! start instead of failing. If no step length reduces the residual, Levenberg–Marquardt steps
//! `d = −Σ vᵢ λᵢ (vᵢᵀ g_F) / (λᵢ² + μ)` with growing `μ` are tried.
//!
//! **Line search.** The merit function is `φ = |g_F|²`, whose slope along `d` is
//! `2 g_Fᵀ K_FF d` (`−2|P g_F|²` for the Newton step, `P` the projector on the range of
//! `K_FF`). The step length `α = 1, ½, ¼, …` is halved until the Armijo condition
//! `φ(q + α d) <= φ(q) + 10⁻⁴ α · slope` holds, so a poor start still converges.
//!
//! **Result.** The solution, its residual norm, the residual norm per iteration, the residual of
//! the pinned coordinates (zero when the pinned solution is an equilibrium of the free system
//! too), and the zero-stiffness directions: the eigenvectors of `K` with
//! `|λ| <= tol_null · max|λ|`, each with the coordinates it moves. When `K_FF` itself is singular
//! the equilibrium is not unique; [`Equilibrium::uniqueness_note`] says why and what to pin.
//! The unilateral contacts at the solution ([`crate::ground`]): a contact that has lifted off
//! means the solution balances only with the ground pulling, which
//! [`Equilibrium::ground_note`] says.
//!
//! **Closed loops.** A model with loop equations `Φ(q) = 0` takes the bordered Newton iteration
//! of [`crate::constrained`] instead, in `(q_F, λ)` with the same pins, converged when the force
//! residual `|Q_F − (Φ_qᵀ λ)_F|` is at most `tol` and the row-scaled constraint residual at most
//! [`CONSTRAINT_TOL`](crate::constrained::CONSTRAINT_TOL). The stiffness is then that of the
//! independent directions (see `loop_equilibrium` below and [`crate::partition`]), and the
//! multipliers are reported as joint forces ([`crate::joints`]). Where that iteration stalls
//! (a linearized step of a linkage can turn a link by a radian, far off the loop, from a start
//! that is far from the rest), the model is released from the start with its inputs at zero and
//! its own dampers, and the iteration starts again from where the motion is after 10 s
//! (dynamic relaxation, as multibody codes' dynamic equilibrium does it), at rest or still
//! creeping towards it: the rest it then finds is the one the model's motion reaches from the
//! start, with the pinned coordinates held at their start values ([`Equilibrium::settled`]).
//! Where that fails too, [`AnalysisError::LoopEquilibriumNotFound`] says what the first
//! iteration and the released motion did.

use nalgebra::{DMatrix, DVector};

use crate::constrained::bordered_newton;
use crate::direction::{CoordinateDirection, null_space};
use crate::error::AnalysisError;
use crate::evaluate::{self, check_parameters, check_vector, coordinate_names, input_names};
use crate::ground::{ContactAtRest, contacts_at_rest};
use crate::history::SampleGrid;
use crate::joints::{JointForce, joint_forces};
use crate::model::{Model, State};
use crate::partition::Partition;
use crate::road::{Profile, RoadInput};
use crate::simulate::{Outcome, SimulationOptions, simulate};

/// Options of [`find_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumOptions {
    /// Start values of all coordinates; `None` takes each coordinate's reference value
    /// ([`Symbol::default`](crate::Symbol::default)).
    pub start: Option<Vec<f64>>,
    /// Names of coordinates held at their start value.
    pub pinned: Vec<String>,
    /// Input values `u`, held fixed; `None` means all zero.
    pub inputs: Option<Vec<f64>>,
    /// Converged when the residual norm of the free coordinates is at most this (SI: N, N m).
    pub tol: f64,
    /// Maximum Newton iterations.
    pub max_iter: usize,
    /// Relative eigenvalue threshold of a zero-stiffness direction: `|λ| <= tol_null · max|λ|`.
    pub tol_null: f64,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        EquilibriumOptions {
            start: None,
            pinned: Vec::new(),
            inputs: None,
            tol: 1e-10,
            max_iter: 100,
            tol_null: 1e-8,
        }
    }
}

impl EquilibriumOptions {
    /// These options with the coordinate `name` pinned at its start value.
    pub fn pin(mut self, name: &str) -> Self {
        self.pinned.push(name.to_string());
        self
    }

    /// These options with the start values `q`.
    pub fn start(mut self, q: Vec<f64>) -> Self {
        self.start = Some(q);
        self
    }

    /// These options with the inputs held at `u`.
    pub fn inputs(mut self, u: Vec<f64>) -> Self {
        self.inputs = Some(u);
        self
    }
}

/// A pinned coordinate and the generalized force it would need to stay pinned.
#[derive(Debug, Clone, PartialEq)]
pub struct PinnedCoordinate {
    /// Its name.
    pub name: String,
    /// Its index in the coordinates.
    pub index: usize,
    /// The value it is held at.
    pub value: f64,
    /// Its residual `∂V/∂qᵢ` at the solution: zero when the free system is in equilibrium there.
    pub residual: f64,
}

/// A static equilibrium found by [`find_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// The equilibrium coordinates.
    pub q: Vec<f64>,
    /// The inputs it was found for.
    pub u: Vec<f64>,
    /// Norm of the residual `∂V/∂q` over the free coordinates (SI).
    pub residual: f64,
    /// Newton iterations done.
    pub iterations: usize,
    /// Residual norm of the free coordinates at the start and after every iteration
    /// (`iterations + 1` entries, the last equal to `residual`).
    pub history: Vec<f64>,
    /// The accepted step length `α` of every iteration (1 = full Newton step).
    pub step_lengths: Vec<f64>,
    /// The pinned coordinates with their residuals.
    pub pinned: Vec<PinnedCoordinate>,
    /// Norm of the residual of the pinned coordinates.
    pub pinned_residual: f64,
    /// Norm of the residual over all coordinates.
    pub full_residual: f64,
    /// Eigenvalues of `K` at the solution, ascending.
    pub stiffness_eigenvalues: Vec<f64>,
    /// The zero-stiffness directions of the full `K` at the solution.
    pub zero_stiffness: Vec<CoordinateDirection>,
    /// The zero-stiffness directions of `K` restricted to the free coordinates (pinned
    /// components zero): nonempty means the equilibrium found is one of a family.
    pub free_zero_stiffness: Vec<CoordinateDirection>,
    /// The unilateral contacts at the solution ([`crate::ground`]): a lifted one means the
    /// solution is no rest state on the ground.
    pub contacts: Vec<ContactAtRest>,
    /// The multipliers `λ` of the loop equations (`M q̈ + Φ_qᵀ λ = Q`); empty for a tree model.
    pub lambda: Vec<f64>,
    /// The force of each loop-closing joint ([`crate::joints`]); empty for a tree model.
    pub joints: Vec<JointForce>,
    /// The row-scaled constraint residual `max_i |Φ_i| / max_j |(Φ_q)_ij|` (m or rad) at the
    /// solution, at most [`CONSTRAINT_TOL`](crate::constrained::CONSTRAINT_TOL); 0 for a tree model.
    pub constraint_residual: f64,
    /// The static residual of every coordinate at the solution (SI): `−Q_static` for a tree
    /// (`∂V/∂q` where the static forces are potentials), `−(Q_static − Φ_qᵀ λ)` with closed
    /// loops; the pinned coordinates' entries are what holds the pins.
    pub static_residual: Vec<f64>,
    /// `true` when the bordered Newton of a loop model stalled from the start and was started
    /// again from the rest of the damped motion released there (module docs); `history` and
    /// `iterations` are then those of the second Newton.
    pub settled: bool,
}

impl Equilibrium {
    /// `true` when the stiffness of the free coordinates is nonsingular, so the equilibrium is
    /// locally unique.
    pub fn is_unique(&self) -> bool {
        self.free_zero_stiffness.is_empty()
    }

    /// `true` when the residual of every coordinate, pinned ones included, is at most `tol`:
    /// the pinned solution is an equilibrium of the unpinned system too.
    pub fn is_free_equilibrium(&self, tol: f64) -> bool {
        self.full_residual <= tol
    }

    /// The contacts that pull at the solution, lifted off (deflection below zero) or in tension
    /// (closed with their law pulling): the solution holds only with those contacts pulling,
    /// so it is no equilibrium on the ground.
    pub fn off_ground(&self) -> Vec<&ContactAtRest> {
        self.contacts.iter().filter(|c| c.pulls()).collect()
    }

    /// `true` when no unilateral contact pulls (lifted off or in tension): the solution is a
    /// rest state of the model as it is, contacts that only push included.
    pub fn on_ground(&self) -> bool {
        self.off_ground().is_empty()
    }

    /// Why the solution is not an equilibrium on the ground, naming the contacts and their
    /// forces, or `None` when it is one.
    pub fn ground_note(&self) -> Option<String> {
        let off = self.off_ground();
        if off.is_empty() {
            return None;
        }
        let list: Vec<String> = off.iter().map(|c| c.to_string()).collect();
        Some(format!(
            "the static root is not an equilibrium on the ground: it balances only with {} \
             contact(s) lifted off or in tension and their force laws pulling ({}), and a contact can only \
             push; the model as it is would leave the ground",
            off.len(),
            list.join("; ")
        ))
    }

    /// Why the equilibrium is not unique, or `None` when it is.
    pub fn uniqueness_note(&self) -> Option<String> {
        if self.is_unique() {
            return None;
        }
        let mut s = format!(
            "the equilibrium is not unique: the stiffness of the free coordinates is zero along {} \
             direction(s), so moving along them changes the potential energy only at higher \
             order; the solution returned is the one nearest the start (least-norm Newton steps)",
            self.free_zero_stiffness.len()
        );
        for (i, d) in self.free_zero_stiffness.iter().enumerate() {
            s += &format!("; direction {}: {}", i + 1, d);
            if let Some((name, _)) = d.components.first() {
                s += &format!(" (pin `{name}` to fix it)");
            }
        }
        Some(s)
    }
}

/// The residual `g = −Q(0, q, 0, u, 0)`, or `None` when the model gives a non-finite value.
fn residual<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    u: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Option<DVector<f64>>, AnalysisError> {
    match evaluate::static_forces(model, p, &State::at_rest(0.0, q, u), scratch) {
        Ok(f) => Ok(Some(-f)),
        Err(AnalysisError::NotFinite { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

fn dominant(names: &[String], free: &[usize], r: &DVector<f64>) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = free
        .iter()
        .zip(r.iter())
        .map(|(&i, &x)| (names[i].clone(), x))
        .collect();
    v.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    let big = v.first().map_or(0.0, |x| x.1.abs());
    v.retain(|x| x.1.abs() >= 1e-3 * big && x.1 != 0.0);
    v.truncate(5);
    v
}

/// The pinned coordinates at `q` with their residuals `g` (what holds them), and the residuals'
/// Euclidean norm.
fn pinned_coordinates(
    names: &[String],
    pinned_idx: &[usize],
    q: &DVector<f64>,
    g: &DVector<f64>,
) -> (Vec<PinnedCoordinate>, f64) {
    let pinned: Vec<PinnedCoordinate> = pinned_idx
        .iter()
        .map(|&i| PinnedCoordinate {
            name: names[i].clone(),
            index: i,
            value: q[i],
            residual: g[i],
        })
        .collect();
    let norm = pinned
        .iter()
        .map(|c| c.residual.powi(2))
        .sum::<f64>()
        .sqrt();
    (pinned, norm)
}

fn sub_vector(g: &DVector<f64>, idx: &[usize]) -> DVector<f64> {
    DVector::from_iterator(idx.len(), idx.iter().map(|&i| g[i]))
}

fn sub_matrix(k: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |r, c| k[(idx[r], idx[c])])
}

/// Finds a static equilibrium `∂V/∂q = 0` of `model` (see the module docs).
///
/// The quarter car of the README: the tire carries both masses, the suspension the body, so
/// `z_u = r − (m_s + m_u) g / k_t` and `z_s = z_u + L_s − m_s g / k_s`:
///
/// ```
/// use mbody_compiler::EvaluatedModel;
/// use mbody_core::{EquilibriumOptions, Model, find_equilibrium};
///
/// let car = EvaluatedModel::compile(include_str!("../../models/quarter_car.mbd"))
///     .expect("the README's quarter car compiles");
/// let p = car.params();
/// let (m_s, m_u, k_s, k_t, l_s, r, g) = (300.0, 40.0, 20e3, 200e3, 0.3, 0.3, 9.81);
/// let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default())?;
/// let z_u = r - (m_s + m_u) * g / k_t;
/// let z_s = z_u + l_s - m_s * g / k_s;
/// assert!((eq.q[0] - z_s).abs() < 1e-12 && (eq.q[1] - z_u).abs() < 1e-12);
/// # Ok::<(), mbody_core::AnalysisError>(())
/// ```
pub fn find_equilibrium<M: Model>(
    model: &M,
    p: &M::Params,
    options: &EquilibriumOptions,
) -> Result<Equilibrium, AnalysisError> {
    if !(options.tol.is_finite() && options.tol > 0.0) {
        return Err(AnalysisError::InvalidOption {
            option: "tol",
            value: options.tol.to_string(),
            expected: "a positive finite residual norm",
        });
    }
    if !(options.tol_null.is_finite() && (0.0..1.0).contains(&options.tol_null)) {
        return Err(AnalysisError::InvalidOption {
            option: "tol_null",
            value: options.tol_null.to_string(),
            expected: "a relative threshold in [0, 1)",
        });
    }
    check_parameters(model, p)?;
    let names = coordinate_names(model);
    let inputs = input_names(model);
    let n = names.len();

    let q_start: Vec<f64> = match &options.start {
        Some(q) => q.clone(),
        None => model.info().coordinates.iter().map(|c| c.default).collect(),
    };
    check_vector("start", "start coordinate", &names, &q_start)?;
    let u: Vec<f64> = match &options.inputs {
        Some(u) => u.clone(),
        None => vec![0.0; inputs.len()],
    };
    check_vector("inputs", "input", &inputs, &u)?;

    let mut is_pinned = vec![false; n];
    for name in &options.pinned {
        match names.iter().position(|c| c == name) {
            Some(i) => is_pinned[i] = true,
            None => {
                return Err(AnalysisError::UnknownCoordinate {
                    name: name.clone(),
                    valid: names.clone(),
                });
            }
        }
    }
    let free: Vec<usize> = (0..n).filter(|&i| !is_pinned[i]).collect();
    let pinned_idx: Vec<usize> = (0..n).filter(|&i| is_pinned[i]).collect();
    if !model.info().loops.is_empty() {
        return loop_equilibrium(model, p, options, names, q_start, u, &pinned_idx);
    }

    let mut scratch = model.scratch();
    let mut q = DVector::from_vec(q_start);
    let mut g = residual(model, p, q.as_slice(), &u, &mut scratch)?.ok_or_else(|| {
        // Re-evaluate to report which force is not finite.
        let qd = vec![0.0; n];
        let ud = vec![0.0; u.len()];
        let rest = State::new(0.0, q.as_slice(), &qd, &u, &ud);
        match evaluate::forces(model, p, &rest, &mut scratch) {
            Err(e) => e,
            Ok(_) => AnalysisError::NotFinite {
                what: "generalized force at the start",
                name: String::from("?"),
                index: 0,
                value: f64::NAN,
            },
        }
    })?;
    let mut r = sub_vector(&g, &free);
    let mut norm = r.norm();
    let mut history = vec![norm];
    let mut step_lengths = Vec::new();
    let mut iterations = 0;

    while norm > options.tol {
        if iterations >= options.max_iter {
            return Err(AnalysisError::NoConvergence {
                iterations,
                residual: norm,
                tolerance: options.tol,
                dominant: dominant(&names, &free, &r),
            });
        }
        let k_full = evaluate::stiffness(
            model,
            p,
            &State::at_rest(0.0, q.as_slice(), &u),
            &mut scratch,
        )?;
        let k = sub_matrix(&k_full, &free);
        let (lambda, v) = crate::eigen::symmetric(&k, "stiffness matrix")?;
        let lmax = lambda.iter().fold(0.0_f64, |a, &l| a.max(l.abs()));
        let cutoff = options.tol_null * lmax;
        let vg = v.transpose() * &r; // modal residual
        let phi0 = norm * norm;

        // Candidate directions: the pseudo-inverse Newton step, then LM steps.
        let mut mus = vec![None];
        let s2 = if lmax > 0.0 { lmax * lmax } else { 1.0 };
        mus.extend([1e-8, 1e-6, 1e-4, 1e-2, 1.0, 1e2].map(|f| Some(f * s2)));
        let mut accepted = None;
        'directions: for mu in mus {
            let coeff = DVector::from_iterator(
                lambda.len(),
                lambda.iter().zip(vg.iter()).map(|(&l, &c)| match mu {
                    None if l.abs() > cutoff && l != 0.0 => -c / l,
                    None => 0.0,
                    Some(mu) => -c * l / (l * l + mu),
                }),
            );
            let d = &v * coeff;
            let slope = 2.0 * r.dot(&(&k * &d));
            if slope.is_nan() || slope >= 0.0 || d.amax() == 0.0 {
                continue;
            }
            let mut alpha = 1.0;
            for _ in 0..60 {
                let mut q_try = q.clone();
                for (j, &i) in free.iter().enumerate() {
                    q_try[i] += alpha * d[j];
                }
                if let Some(g_try) = residual(model, p, q_try.as_slice(), &u, &mut scratch)? {
                    let r_try = sub_vector(&g_try, &free);
                    let phi = r_try.norm_squared();
                    if phi <= phi0 + 1e-4 * alpha * slope {
                        accepted = Some((q_try, g_try, r_try, alpha));
                        break 'directions;
                    }
                }
                alpha *= 0.5;
            }
        }
        iterations += 1;
        match accepted {
            Some((q_new, g_new, r_new, alpha)) => {
                q = q_new;
                g = g_new;
                r = r_new;
                norm = r.norm();
                history.push(norm);
                step_lengths.push(alpha);
            }
            None => {
                // No step reduces |g_F|: either the residual is along zero stiffness (no
                // equilibrium exists) or the iteration is stuck.
                let free_names: Vec<String> = free.iter().map(|&i| names[i].clone()).collect();
                let (_, zero) = null_space(&k, &free_names, options.tol_null)?;
                let along: f64 = zero
                    .iter()
                    .map(|z| {
                        let zv = DVector::from_column_slice(&z.vector);
                        zv.dot(&r).powi(2)
                    })
                    .sum::<f64>()
                    .sqrt();
                if !zero.is_empty() && along >= 0.5 * norm {
                    return Err(AnalysisError::SingularStiffness {
                        residual: norm,
                        dominant: dominant(&names, &free, &r),
                        directions: zero.into_iter().map(|z| z.components).collect(),
                    });
                }
                return Err(AnalysisError::NoConvergence {
                    iterations,
                    residual: norm,
                    tolerance: options.tol,
                    dominant: dominant(&names, &free, &r),
                });
            }
        }
    }

    let k_full = evaluate::stiffness(
        model,
        p,
        &State::at_rest(0.0, q.as_slice(), &u),
        &mut scratch,
    )?;
    let (stiffness_eigenvalues, zero_stiffness) = null_space(&k_full, &names, options.tol_null)?;
    let k_free = sub_matrix(&k_full, &free);
    let free_names: Vec<String> = free.iter().map(|&i| names[i].clone()).collect();
    let (_, free_zero) = null_space(&k_free, &free_names, options.tol_null)?;
    let free_zero_stiffness = free_zero
        .into_iter()
        .map(|z| {
            let mut full = vec![0.0; n];
            for (j, &i) in free.iter().enumerate() {
                full[i] = z.vector[j];
            }
            CoordinateDirection::new(z.eigenvalue, &full, &names)
        })
        .collect();
    let (pinned, pinned_residual) = pinned_coordinates(&names, &pinned_idx, &q, &g);
    let contacts = contacts_at_rest(model, p, q.as_slice(), &u, &mut scratch)?;
    Ok(Equilibrium {
        coordinates: names,
        q: q.iter().copied().collect(),
        u,
        residual: norm,
        iterations,
        history,
        step_lengths,
        pinned,
        pinned_residual,
        full_residual: g.norm(),
        stiffness_eigenvalues,
        zero_stiffness,
        free_zero_stiffness,
        contacts,
        lambda: Vec::new(),
        joints: Vec::new(),
        constraint_residual: 0.0,
        static_residual: g.iter().copied().collect(),
        settled: false,
    })
}

/// How long the damped motion from the start of a stalled loop equilibrium may take to settle
/// (s), its sample interval (s), and the largest rate (m/s or rad/s) at its end that counts as
/// settled.
const SETTLE_TIME: f64 = 10.0;
const SETTLE_SAMPLE: f64 = 0.05;
const SETTLED_RATE: f64 = 1e-3;
/// The steps the settling run may take: a model that runs away (no rest near its start, or
/// unstable) stops there, after a second or two, instead of at the simulation's default budget.
const SETTLE_STEPS: usize = 200_000;

/// Where the model comes to rest when released from `start` with the inputs `u` held, by its
/// own nonlinear motion with its dampers (dynamic relaxation: the start of a second Newton
/// iteration where the first stalled); the pinned coordinates put back to their start values.
/// Also the clause of [`AnalysisError::LoopEquilibriumNotFound`] that describes the end state
/// when the rates there exceed [`SETTLED_RATE`] (Newton is still tried from it: a slow creep
/// towards a rest, an overdamped mode, converges from there). `Err`: what went wrong otherwise,
/// as such a clause: the inputs are not all zero (a held input is not a road profile), or the
/// run fails or stops.
fn settled<M: Model>(
    model: &M,
    p: &M::Params,
    start: &[f64],
    u: &[f64],
    pinned: &[usize],
) -> Result<(Vec<f64>, Result<(), String>), String> {
    if u.iter().any(|&v| v != 0.0) {
        return Err(
            "was not released: the inputs are not zero (a settling run holds a road \
                    at rest, not an input held away from zero)"
                .into(),
        );
    }
    let road = RoadInput::new(vec![Profile::Zero; u.len()]).map_err(|e| e.to_string())?;
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: SETTLE_TIME,
            dt: SETTLE_SAMPLE,
        },
        max_steps: SETTLE_STEPS,
        ..Default::default()
    };
    let run = simulate(model, p, start, &vec![0.0; start.len()], &road, &options)
        .map_err(|e| format!("could not be followed: {e}"))?;
    if let Outcome::Stopped { time, reason } = &run.outcome {
        return Err(format!("was stopped at t = {time:.3} s: {reason}"));
    }
    let last = run
        .history
        .len()
        .checked_sub(1)
        .ok_or("was not followed: the run holds no sample")?;
    let rates = run.history.qd.column(last);
    let fastest = rates.iamax();
    let mut q: Vec<f64> = run.history.q.column(last).iter().copied().collect();
    for &i in pinned {
        q[i] = start[i];
    }
    let still = if rates[fastest].abs() > SETTLED_RATE {
        let names = model.info().coordinate_names();
        Err(format!(
            "did not come to rest within {SETTLE_TIME} s (at its end `{}` still moves at {:.3e}, \
             SI, above {SETTLED_RATE:e}: the model may have no rest near its start, a spring \
             that pulls the linkage through its travel, say, or too little damping)",
            names[fastest], rates[fastest]
        ))
    } else {
        Ok(())
    };
    Ok((q, still))
}

/// The equilibrium of a model with closed loops: the bordered Newton iteration of
/// [`crate::constrained`] with the pins, the stiffness in the independent directions
/// ([`crate::partition`]), and the joint forces.
///
/// The residual of a coordinate is `−(Q_static − Φ_qᵀ λ)`, the balance with the joint forces
/// included; the stiffness is `K = −∂Q/∂q + Σ λ_i ∂²Φ_i/∂q²` reduced to the independent
/// coordinates, `K_r = Nᵀ K N`, whose eigenvalues (of its symmetric part) are reported, their
/// directions `N v` in every coordinate. The free zero-stiffness directions are those of the
/// basis that also holds the pinned coordinates.
fn loop_equilibrium<M: Model>(
    model: &M,
    p: &M::Params,
    options: &EquilibriumOptions,
    names: Vec<String>,
    q_start: Vec<f64>,
    u: Vec<f64>,
    pinned_idx: &[usize],
) -> Result<Equilibrium, AnalysisError> {
    let info = model.info();
    let (n, r) = (names.len(), info.equation_count());
    let newton = |start: &[f64]| {
        bordered_newton(
            model,
            p,
            start,
            &u,
            pinned_idx,
            options.tol,
            options.max_iter,
        )
    };
    let (sol, was_settled) = match newton(&q_start) {
        Ok(sol) => (sol, false),
        Err(stalled @ AnalysisError::NoConvergence { .. }) => {
            let wrap = |settling: String| AnalysisError::LoopEquilibriumNotFound {
                newton: Box::new(stalled.clone()),
                settling,
            };
            let (rest, still) = settled(model, p, &q_start, &u, pinned_idx).map_err(wrap)?;
            let again = newton(&rest).map_err(|e| {
                wrap(match still {
                    Ok(()) => format!("came to rest, but Newton from there failed too: {e}"),
                    Err(moving) => format!("{moving}, and Newton from its end failed too: {e}"),
                })
            })?;
            (again, true)
        }
        Err(e) => return Err(e),
    };
    let mut scratch = model.scratch();
    let q = DVector::from_column_slice(&sol.q);
    let qs = evaluate::static_forces(model, p, &State::at_rest(0.0, &sol.q, &u), &mut scratch)?;
    let mut jac = vec![0.0; r * n];
    model.constraint_jacobian(p, &State::configuration(&sol.q), &mut scratch, &mut jac)?;
    let jq = DMatrix::from_column_slice(r, n, &jac);
    let g = -(qs - jq.transpose() * DVector::from_column_slice(&sol.lambda));
    let k = crate::linearize::loop_stiffness(model, p, &sol.q, &u, &sol.lambda, &mut scratch)?;
    let reduced = |held: &[usize]| -> Result<(DMatrix<f64>, Vec<usize>), AnalysisError> {
        let part = Partition::of(&jac, r, &names, held)?;
        let keep: Vec<usize> = (0..part.independent.len())
            .filter(|&c| !held.contains(&part.independent[c]))
            .collect();
        let basis = part.basis.select_columns(&keep);
        let idx = keep.iter().map(|&c| part.independent[c]).collect();
        Ok((basis, idx))
    };
    let lift = |basis: &DMatrix<f64>, dirs: Vec<CoordinateDirection>| -> Vec<CoordinateDirection> {
        dirs.into_iter()
            .map(|d| {
                let v = basis * DVector::from_column_slice(&d.vector);
                CoordinateDirection::new(d.eigenvalue, v.as_slice(), &names)
            })
            .collect()
    };
    let symmetric = |b: &DMatrix<f64>| {
        let kr = b.transpose() * &k * b;
        (&kr + kr.transpose()) * 0.5
    };
    let (basis, independent) = reduced(&[])?;
    let ind_names: Vec<String> = independent.iter().map(|&i| names[i].clone()).collect();
    let (stiffness_eigenvalues, zero) =
        null_space(&symmetric(&basis), &ind_names, options.tol_null)?;
    let zero_stiffness = lift(&basis, zero);
    let (free_basis, free_idx) = reduced(pinned_idx)?;
    let free_names: Vec<String> = free_idx.iter().map(|&i| names[i].clone()).collect();
    let (_, free_zero) = null_space(&symmetric(&free_basis), &free_names, options.tol_null)?;
    let free_zero_stiffness = lift(&free_basis, free_zero);
    let (pinned, pinned_residual) = pinned_coordinates(&names, pinned_idx, &q, &g);
    let contacts = contacts_at_rest(model, p, &sol.q, &u, &mut scratch)?;
    Ok(Equilibrium {
        joints: joint_forces(info, &sol.lambda, &jac),
        coordinates: names,
        q: sol.q,
        u,
        residual: sol.force_residual,
        iterations: sol.iterations,
        history: sol.history,
        step_lengths: sol.step_lengths,
        pinned,
        pinned_residual,
        full_residual: g.norm(),
        stiffness_eigenvalues,
        zero_stiffness,
        free_zero_stiffness,
        contacts,
        lambda: sol.lambda,
        constraint_residual: sol.constraint_residual,
        static_residual: g.iter().copied().collect(),
        settled: was_settled,
    })
}

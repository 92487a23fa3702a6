//! The step responses of a study: the lagged step of the step cases, linear and nonlinear.
//!
//! [`run`](super::run) computes every [`StepCase`](super::StepCase) of a study here, from the
//! equilibrium, the linearization and the modes before them. The step of height `Y` reaches the inputs in their declaration order: one input
//! sees it at `t = 0`; two inputs are front and rear, the second one `t0 = wheelbase / v` later
//! (the wheelbase from [`StudyOptions::wheelbase_points`](super::StudyOptions)). Per speed:
//!
//! 1. **The exact linear response to the ideal step** (`u = Y H(t)`, `Y H(t − t0)`), by
//!    [`linear_response`]: exact on any grid, with the jump of the rates
//!    `Δq̇ = M⁻¹ B_ud e_j Y` that the impulse `B_ud Y δ(t)` of a damper on the input gives.
//! 2. **The enveloped step** (when [`StepOptions::tire_radius`] names the tire radius `r`,
//!    `0 < Y ≤ r`): the path of the centre of a tire of radius `r` rolling over the edge, whose
//!    rate is finite. Its linear response, and unless [`StepOptions::nonlinear`] leaves it out
//!    ([`Nonlinear::LeftOut`], with the reason) the nonlinear simulation of the same input from the equilibrium at rest, watched by
//!    [`StepOptions::limits`] (lift-off, penetration, point distances, coordinate ranges):
//!    lift-off intervals are shaded on the plots and every warning is kept with the case.
//! 3. **What the numbers say**: the extremes of every coordinate's deviation from the
//!    equilibrium; the exact settled state; the settling time; the modal energies.
//!
//! **Settled state.** After the last step the inputs are constant, so the linear response
//! tends to the solution of `K δq = B_u δu` ([`settled_state`]): solved directly when `K` is
//! regular; along each zero-stiffness direction `z` (rolling) `K` says nothing, but when
//! `C z = 0` and `zᵀB_u = zᵀB_ud = 0` the momentum `zᵀM δq̇` stays 0 from rest, so `zᵀM δq = 0`
//! for all time, which fixes that component. The result is independent of the time response
//! and is its reference. A step that drives a zero-stiffness direction has none (the model
//! drifts), and the case says so.
//!
//! **What does not apply.** A model without inputs has no step responses ([`NO_INPUTS`]). An
//! equilibrium off the ground (a contact pulling) has none either: it is no rest state to step
//! from. An unstable equilibrium has no settled state and no linear responses (they grow
//! without bound); its nonlinear run is made and stopped once it diverges, by
//! [`divergence_limits`]: the length coordinates within ten model sizes of the equilibrium and
//! the kinetic energy below a thousand times the work the road does over the step, and at
//! most [`STEPS_PER_SAMPLE`] integrator steps per sample. Each case lists what was not computed
//! and why.
//!
//! **Settling time** of a length coordinate that the step moves in the settled state (the
//! heights, for a vehicle): the time after which its deviation stays within
//! [`StepOptions::settling_band`] · |Y| of the settled value. The ideal-step response is
//! computed up to [`StepOptions::settling_horizon`] for it (exact, so only the samples cost);
//! the plots and extremes use [`StepOptions::grid`].
//!
//! **Modal energies** ([`mbody_core::energy`]): `E_r = ½ η̇_r² + ½ ω_r² (η_r − η_s,r)²` about
//! the static deflection of the current input, summing exactly to the energy of the motion
//! about it. The mode with the largest peak `E_r` took
//! the most of the steps' energy; the mode with the largest `E_r` at the end of the grid is
//! the one still ringing, which decides the settling.

use mbody_core::{
    AnalysisError, CoordinateRange, Divergence, DivergenceLimits, Equilibrium, EquilibriumOptions,
    Linearization, Model, ModelInfo, Outcome, Parameters, Profile, ResponseOptions, RoadInput,
    SampleGrid, SettledState, SimulationOptions, State, UndampedModes, WarningKind, WarningLimits,
    linear_response, modal_energies, settled_state, simulate,
};
use nalgebra::DVector;

use super::{StepCase, StudyError, StudyOptions, TimeHistory};

/// What the step responses compute.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOptions {
    /// The sample grid of the plots, extremes and the nonlinear simulation (default 3 s at
    /// 1 ms).
    pub grid: SampleGrid,
    /// How long the ideal-step response is followed to find the settling time (s, default 30;
    /// at least the grid's end).
    pub settling_horizon: f64,
    /// The settling band as a fraction of the step height (default 0.02).
    pub settling_band: f64,
    /// The parameter holding the tire radius of the enveloped step (`None`: no enveloped step,
    /// hence no nonlinear simulation).
    pub tire_radius: Option<String>,
    /// Whether the nonlinear model is simulated with the enveloped step (default
    /// [`Nonlinear::Simulate`]).
    pub nonlinear: Nonlinear,
    /// What the nonlinear simulation warns about (the range in which the model means
    /// anything).
    pub limits: WarningLimits,
}

impl Default for StepOptions {
    fn default() -> Self {
        StepOptions {
            grid: SampleGrid::default(),
            settling_horizon: 30.0,
            settling_band: 0.02,
            tire_radius: None,
            nonlinear: Nonlinear::Simulate,
            limits: WarningLimits::default(),
        }
    }
}

/// Whether the step cases simulate the nonlinear model (the enveloped step, from rest at the
/// equilibrium).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Nonlinear {
    /// Simulate it.
    #[default]
    Simulate,
    /// Leave it out for the reason given, which each case lists with what was not computed
    /// (`"the nonlinear simulation: {reason}"`).
    LeftOut(String),
}

/// The largest, smallest and last value of one coordinate's deviation from equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// Largest deviation.
    pub max: f64,
    /// Smallest deviation.
    pub min: f64,
    /// Deviation at the end of the grid.
    pub last: f64,
}

impl Extremes {
    /// The largest `|deviation|`.
    pub fn peak(&self) -> f64 {
        self.max.abs().max(self.min.abs())
    }
}

/// The jump of the rates at one ideal step.
#[derive(Debug, Clone, PartialEq)]
pub struct RateJump {
    /// The input that steps.
    pub input: String,
    /// When (s).
    pub time: f64,
    /// `Δq̇ = M⁻¹ B_ud e_j Y`, per coordinate.
    pub rates: Vec<f64>,
}

/// The settling of the coordinates the step moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Settling {
    /// The band half-width (SI units of the coordinates: `band fraction · |Y|`).
    pub band: f64,
    /// How far the response was followed (s).
    pub horizon: f64,
    /// Per settling coordinate (index): the settling time, `None` when not settled within
    /// the horizon.
    pub coordinates: Vec<(usize, Option<f64>)>,
}

impl Settling {
    /// The largest settling time of the coordinates: `Some(None)` when one has not settled,
    /// `None` when there is no settling coordinate.
    pub fn time(&self) -> Option<Option<f64>> {
        if self.coordinates.is_empty() {
            return None;
        }
        let mut worst = 0.0_f64;
        for (_, t) in &self.coordinates {
            match t {
                Some(t) => worst = worst.max(*t),
                None => return Some(None),
            }
        }
        Some(Some(worst))
    }
}

/// The nonlinear simulation of one step case.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearRun {
    /// Extremes of every coordinate's deviation.
    pub extremes: Vec<Extremes>,
    /// Lift-off intervals: contact, start, end (`None`: still off at the end).
    pub lift_off: Vec<(String, f64, Option<f64>)>,
    /// The simulation's warnings, as sentences.
    pub warnings: Vec<String>,
    /// What the warnings are about, each once (`lift-off of `front_ground``, ...).
    pub kinds: Vec<String>,
    /// When the first warning began (s).
    pub first_warning: Option<f64>,
    /// Accepted steps of the integrator.
    pub steps: usize,
    /// When and why the run was stopped as diverged ([`divergence_limits`]); `None` when it
    /// reached the end of the grid.
    pub stopped: Option<(f64, Divergence)>,
    /// The largest row-scaled constraint residual of the run's samples (m or rad,
    /// [`Simulation::constraint_residual`](crate::core::Simulation)); `None` without loops.
    pub constraint_residual: Option<f64>,
}

/// Everything computed for one step case besides its histories.
#[derive(Debug, Clone, PartialEq)]
pub struct StepAnalysis {
    /// The time of the step at each input (s).
    pub input_times: Vec<f64>,
    /// Extremes of the ideal-step linear response, per coordinate.
    pub ideal: Vec<Extremes>,
    /// The exact settled deviation, per coordinate (`None` when the step drives a
    /// zero-stiffness direction).
    pub settled: Option<Vec<f64>>,
    /// `|K δq − B_u δu|` of the settled state, relative to `|B_u δu|`.
    pub settled_residual: f64,
    /// The rate jumps at the ideal steps within the grid.
    pub rate_jumps: Vec<RateJump>,
    /// The settling of the length coordinates the step moves.
    pub settling: Option<Settling>,
    /// The largest `|δq − settled|` of those coordinates over the last fifth of the grid
    /// ([`TAIL`]): what is still ringing at its end.
    pub residual_at_end: Option<f64>,
    /// Peak modal energy per undamped mode (J).
    pub modal_peak: Vec<f64>,
    /// Modal energy at the end of the grid per undamped mode (J).
    pub modal_end: Vec<f64>,
    /// Modal energy per mode at the last sample before and the first at or after the last
    /// input's step, and what that step alone would put into each mode from rest (J): more
    /// than the sum means it adds to the motion already there, less that it partly cancels it.
    pub modal_around_last_step: Option<[Vec<f64>; 3]>,
    /// Extremes of the linear response to the enveloped step.
    pub enveloped: Option<Vec<Extremes>>,
    /// Contacts whose deflection the linear responses take negative (the ground would pull
    /// the tire): history label, contact, first time, total time (s).
    pub tension: Vec<(&'static str, String, f64, f64)>,
    /// The nonlinear simulation of the enveloped step.
    pub nonlinear: Option<NonlinearRun>,
    /// What was not computed, and why.
    pub not_computed: Vec<String>,
}

/// Label of the ideal-step linear history.
pub const IDEAL: &str = "linear, ideal step";
/// Label of the enveloped-step linear history.
pub const ENVELOPED: &str = "linear, enveloped step";
/// Label of the nonlinear history.
pub const NONLINEAR: &str = "nonlinear, enveloped step";

/// Why a model without inputs has no step responses.
pub const NO_INPUTS: &str = "no inputs: no step responses (the model has no inputs to step)";

/// The step budget of the nonlinear run, per sample of the grid (the mud bike takes about 2):
/// a run that needs more is stopped with its reason rather than left to walk on.
pub const STEPS_PER_SAMPLE: usize = 100;

/// The residual at the end is taken over the last `1 / TAIL` of the grid.
pub const TAIL: usize = 5;

/// Relative size below which a settled deviation counts as zero.
const ZERO: f64 = 1e-9;

/// What the step cases are computed from: the results of the study before them.
pub(super) struct Basis<'a> {
    /// The model's self-description.
    pub info: &'a ModelInfo,
    /// The equilibrium.
    pub equilibrium: &'a Equilibrium,
    /// The linearization about it.
    pub lin: &'a Linearization,
    /// The undamped modes.
    pub modes: &'a UndampedModes,
    /// Why the equilibrium is unstable, when it is.
    pub unstable: Option<String>,
}

/// The step cases of `options` (one per speed), each with its histories and analysis (see
/// the module docs). Parts that cannot be computed for this model or these options are listed
/// in [`StepAnalysis::not_computed`]; an error is returned only for an invalid option or an
/// analysis that fails.
pub(super) fn cases<M: Model>(
    model: &M,
    p: &M::Params,
    study: &StudyOptions,
    wheelbase: Option<f64>,
    basis: &Basis,
) -> Result<Vec<StepCase>, StudyError> {
    let options = &study.step;
    let grid = options.grid;
    let samples = grid.intervals()? + 1;
    if !(options.settling_band.is_finite() && options.settling_band > 0.0) {
        return Err(StudyError::Option(format!(
            "the settling band must be a positive fraction of the step, got {}",
            options.settling_band
        )));
    }
    if !options.settling_horizon.is_finite() {
        return Err(StudyError::Option(format!(
            "the settling horizon must be a finite time, got {}",
            options.settling_horizon
        )));
    }
    let lin = basis.lin;
    let n = lin.dof();
    let inputs = lin.inputs.len();
    let radius = match &options.tire_radius {
        Some(name) => {
            let i = basis
                .info
                .params
                .iter()
                .position(|s| s.name == *name)
                .ok_or_else(|| {
                    let valid: Vec<&str> =
                        basis.info.params.iter().map(|s| s.name.as_str()).collect();
                    StudyError::Option(format!(
                        "no parameter is named `{name}` (the tire radius of the enveloped step); \
                         the parameters are: {}",
                        valid.join(", ")
                    ))
                })?;
            Some(p.values()[i])
        }
        None => None,
    };
    let mut long = grid;
    long.t_end = options.settling_horizon.max(grid.t_end);
    let time: Vec<f64> = grid.times()?;
    let ss = lin.state_space()?;
    let to_modal = basis.modes.shapes.transpose() * &lin.mass;
    let omega2: Vec<f64> = basis
        .modes
        .modes
        .iter()
        .map(|m| m.omega_squared.max(0.0))
        .collect();
    let mut cases = Vec::with_capacity(study.speeds.len());
    for &speed in &study.speeds {
        let y = study.step_height;
        let delay = wheelbase.map(|w| w / speed);
        let case = |histories: Vec<TimeHistory>, analysis: StepAnalysis| StepCase {
            speed,
            height: y,
            delay,
            histories,
            analysis,
        };
        let mut not_computed = Vec::new();
        let delays = match input_delays(inputs, delay) {
            Ok(d) => d,
            Err(why) => {
                let why = if inputs == 0 {
                    NO_INPUTS.to_string()
                } else {
                    why
                };
                cases.push(case(Vec::new(), empty(why)));
                continue;
            }
        };
        if let Some(note) = basis.equilibrium.ground_note() {
            let why = format!("the step responses: {note}");
            cases.push(case(Vec::new(), empty(why)));
            continue;
        }
        if let Some(why) = &basis.unstable {
            let (analysis, history) =
                unstable_case(model, p, lin, options, radius, (speed, y), &delays, why)?;
            cases.push(case(history.into_iter().collect(), analysis));
            continue;
        }
        let (per_unit_input, settled_residual) = match settled_states(basis) {
            Ok((s, r)) => (Some(s), r),
            Err(why) => {
                not_computed.push(why);
                (None, f64::NAN)
            }
        };
        let settled = per_unit_input.as_ref().map(|s| {
            (0..n)
                .map(|i| y * s.iter().map(|v| v[i]).sum::<f64>())
                .collect::<Vec<f64>>()
        });
        // 1. The ideal step, exact, followed to the settling horizon.
        let ideal_road = RoadInput::lagged(
            &Profile::Step {
                height: y,
                time: 0.0,
            },
            &delays,
        )?;
        let response = linear_response(
            lin,
            &ideal_road,
            None,
            &ResponseOptions {
                grid: long,
                ..Default::default()
            },
        )?;
        let deviation = |h: &mbody_core::TimeHistory, i: usize, k: usize| h.q[(i, k)] - lin.q0[i];
        let count = samples.min(response.len());
        let signals = |h: &mbody_core::TimeHistory| deviations(h, lin, count);
        let ideal_history = TimeHistory {
            label: IDEAL.into(),
            time: time[..count].to_vec(),
            signals: signals(&response),
            intervals: Vec::new(),
            warnings: Vec::new(),
        };
        let ideal = extremes(&ideal_history);
        let mut tension = Vec::new();
        tension_of(model, p, &response, count, IDEAL, &mut tension)?;
        let rate_jumps: Vec<RateJump> = ideal_road
            .jumps()
            .iter()
            .filter(|j| j.time <= grid.t_end)
            .map(|j| RateJump {
                input: lin.inputs[j.channel].clone(),
                time: j.time,
                rates: (0..n)
                    .map(|i| ss.b_d[(n + i, j.channel)] * j.height)
                    .collect(),
            })
            .collect();
        let settling = settled.as_ref().map(|s| {
            let band = options.settling_band * y.abs();
            let coordinates = (0..n)
                .filter(|&i| {
                    basis.info.coordinates[i].si_unit.trim() == "m"
                        && s[i].abs() > ZERO * y.abs().max(f64::MIN_POSITIVE)
                })
                .map(|i| {
                    let last_out = (0..response.len())
                        .rev()
                        .find(|&k| (deviation(&response, i, k) - s[i]).abs() > band);
                    let t = match last_out {
                        None => Some(0.0),
                        Some(k) if k + 1 < response.len() => Some(response.t[k + 1]),
                        Some(_) => None,
                    };
                    (i, t)
                })
                .collect();
            Settling {
                band,
                horizon: long.t_end,
                coordinates,
            }
        });
        let residual_at_end = settling.as_ref().and_then(|st| {
            let s = settled.as_ref()?;
            let from = count - count.div_ceil(TAIL);
            st.coordinates
                .iter()
                .flat_map(|(i, _)| (from..count).map(move |k| (*i, k)))
                .map(|(i, k)| (deviation(&response, i, k) - s[i]).abs())
                .reduce(f64::max)
        });
        let last_step = delays.iter().copied().fold(0.0, f64::max);
        let (modal_peak, modal_end, modal_around_last_step) = match &per_unit_input {
            Some(per_input) => {
                let e = modal_energies(&response, count, lin, basis.modes, per_input)?;
                let after = response.t.iter().position(|&t| t >= last_step);
                let around = match (after, per_input.last()) {
                    (Some(k), Some(ss_last)) if k > 0 && k < e.len() && last_step > 0.0 => {
                        // The last input's step alone: its rate jump and its static shift.
                        let j = per_input.len() - 1;
                        let jump =
                            DVector::from_iterator(n, (0..n).map(|i| ss.b_d[(n + i, j)] * y));
                        let shift = ss_last * y;
                        let (d_rate, d_pos) = (&to_modal * jump, &to_modal * shift);
                        let alone = (0..omega2.len())
                            .map(|r| 0.5 * (d_rate[r].powi(2) + omega2[r] * d_pos[r].powi(2)))
                            .collect();
                        Some([e[k - 1].clone(), e[k].clone(), alone])
                    }
                    _ => None,
                };
                let peak = (0..omega2.len())
                    .map(|r| e.iter().map(|x| x[r]).fold(0.0, f64::max))
                    .collect();
                (peak, e.last().cloned().unwrap_or_default(), around)
            }
            None => (Vec::new(), Vec::new(), None),
        };
        let mut histories = vec![ideal_history];

        // 2. The enveloped step: linear, then nonlinear.
        let mut enveloped = None;
        let mut nonlinear = None;
        match radius {
            None => not_computed.push(
                "the enveloped step and the nonlinear simulation: no tire radius is named in \
                 the study options"
                    .into(),
            ),
            Some(r) if !(y > 0.0 && y <= r) => not_computed.push(format!(
                "the enveloped step and the nonlinear simulation: a tire of radius {r} m \
                 envelopes an edge of height 0 < Y <= {r} m, not {y} m"
            )),
            Some(r) => {
                let profile = Profile::EnvelopedStep {
                    height: y,
                    radius: r,
                    speed,
                    start: 0.0,
                };
                let road = RoadInput::lagged(&profile, &delays)?;
                let lr = linear_response(
                    lin,
                    &road,
                    None,
                    &ResponseOptions {
                        grid,
                        ..Default::default()
                    },
                )?;
                let h = TimeHistory {
                    label: ENVELOPED.into(),
                    time: lr.t.clone(),
                    signals: signals(&lr),
                    intervals: Vec::new(),
                    warnings: Vec::new(),
                };
                enveloped = Some(extremes(&h));
                tension_of(model, p, &lr, lr.len(), ENVELOPED, &mut tension)?;
                histories.push(h);
                match &options.nonlinear {
                    Nonlinear::LeftOut(why) => {
                        not_computed.push(format!("the nonlinear simulation: {why}"));
                    }
                    Nonlinear::Simulate => {
                        let divergence = divergence_limits(model, p, lin, y)?;
                        let run = nonlinear_run(model, p, lin, &road, options, divergence, count);
                        match run {
                            Ok((run, h)) => {
                                nonlinear = Some(run);
                                histories.push(h);
                            }
                            Err(why) => not_computed.push(why),
                        }
                    }
                }
            }
        }
        cases.push(case(
            histories,
            StepAnalysis {
                input_times: delays,
                ideal,
                settled,
                settled_residual,
                rate_jumps,
                settling,
                residual_at_end,
                modal_peak,
                modal_end,
                modal_around_last_step,
                enveloped,
                tension,
                nonlinear,
                not_computed,
            },
        ));
    }
    Ok(cases)
}

/// The deviations from the equilibrium `q0` of the first `count` samples of `h`, per coordinate.
fn deviations(
    h: &mbody_core::TimeHistory,
    lin: &Linearization,
    count: usize,
) -> Vec<(String, Vec<f64>)> {
    (0..lin.dof())
        .map(|i| {
            let v = (0..count.min(h.len()))
                .map(|k| h.q[(i, k)] - lin.q0[i])
                .collect();
            (lin.coordinates[i].to_string(), v)
        })
        .collect()
}

/// The nonlinear simulation of `road` from rest at the equilibrium with the study's warning
/// limits and `divergence`, and its history (the first `count` samples); `Err` says why it
/// failed.
fn nonlinear_run<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    road: &RoadInput,
    options: &StepOptions,
    divergence: DivergenceLimits,
    count: usize,
) -> Result<(NonlinearRun, TimeHistory), String> {
    let sim_options = SimulationOptions {
        grid: options.grid,
        limits: options.limits.clone(),
        divergence,
        max_steps: STEPS_PER_SAMPLE * count.max(100),
        ..Default::default()
    };
    let at_rest = vec![0.0; lin.dof()];
    let s = simulate(model, p, lin.q0.as_slice(), &at_rest, road, &sim_options)
        .map_err(|e| format!("the nonlinear simulation of the enveloped step: {e}"))?;
    let t_end = s.history.t.last().copied().unwrap_or(0.0);
    let lift_off: Vec<(String, f64, Option<f64>)> = s
        .contacts
        .iter()
        .flat_map(|c| c.lift_off.iter().map(|(a, b)| (c.name.clone(), *a, *b)))
        .collect();
    let warnings: Vec<String> = s.warnings.iter().map(|w| w.to_string()).collect();
    let mut kinds: Vec<String> = Vec::new();
    for w in &s.warnings {
        let k = kind_text(&w.kind);
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    let first_warning = s.warnings.iter().map(|w| w.start).reduce(f64::min);
    let stopped = match s.outcome {
        Outcome::Completed => None,
        Outcome::Stopped { time, reason } => Some((time, reason)),
    };
    let h = TimeHistory {
        label: NONLINEAR.into(),
        time: s.history.t.clone(),
        signals: deviations(&s.history, lin, count),
        intervals: lift_off
            .iter()
            .map(|(c, a, b)| (format!("{c} off"), *a, b.unwrap_or(t_end)))
            .collect(),
        warnings: warnings.clone(),
    };
    let run = NonlinearRun {
        extremes: extremes(&h),
        lift_off,
        warnings,
        kinds,
        first_warning,
        steps: s.stats.steps,
        stopped,
        constraint_residual: s.constraint_residual.iter().copied().reduce(f64::max),
    };
    Ok((run, h))
}

/// The step case of an unstable equilibrium: no linear responses, no settled state (`why`
/// says so), and the nonlinear run of the enveloped step, which the divergence limits stop
/// once it has left.
#[allow(clippy::too_many_arguments)]
fn unstable_case<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    options: &StepOptions,
    radius: Option<f64>,
    (speed, y): (f64, f64),
    delays: &[f64],
    why: &str,
) -> Result<(StepAnalysis, Option<TimeHistory>), StudyError> {
    let mut analysis = empty(format!(
        "the linear step responses, the settled state and the settling: {why}, so there is no \
         steady state and the linear responses grow without bound"
    ));
    analysis.input_times = delays.to_vec();
    let mut history = None;
    match (radius, &options.nonlinear) {
        (_, Nonlinear::LeftOut(left_out)) => analysis
            .not_computed
            .push(format!("the nonlinear simulation: {left_out}")),
        (Some(r), Nonlinear::Simulate) if y > 0.0 && y <= r => {
            let profile = Profile::EnvelopedStep {
                height: y,
                radius: r,
                speed,
                start: 0.0,
            };
            let road = RoadInput::lagged(&profile, delays)?;
            let divergence = divergence_limits(model, p, lin, y)?;
            let count = options.grid.intervals()? + 1;
            match nonlinear_run(model, p, lin, &road, options, divergence, count) {
                Ok((run, h)) => {
                    analysis.nonlinear = Some(run);
                    history = Some(h);
                }
                Err(e) => analysis.not_computed.push(e),
            }
        }
        _ => analysis.not_computed.push(
            "the nonlinear simulation: it needs the enveloped step (a tire radius r with \
             0 < Y <= r)"
                .into(),
        ),
    }
    Ok((analysis, history))
}

/// The delay of each input behind the first, for the inputs in declaration order (see the
/// module docs): one input at `t = 0`; two inputs front and rear, the second `rear_delay`
/// (wheelbase / v) later. `Err` says why the delays are not defined (no inputs, no wheelbase,
/// more than two inputs). The ride comfort ([`super::comfort`]) uses the same delays.
pub fn input_delays(inputs: usize, rear_delay: Option<f64>) -> Result<Vec<f64>, String> {
    match (inputs, rear_delay) {
        (0, _) => Err("the model has no inputs".into()),
        (1, _) => Ok(vec![0.0]),
        (2, Some(t0)) => Ok(vec![0.0, t0]),
        (2, None) => Err(
            "the second input's delay needs the wheelbase: name the two points in the study \
             options (wheelbase points)"
                .into(),
        ),
        (m, _) => Err(format!(
            "the lagged input is defined for one or two inputs (front, rear); this model has {m}"
        )),
    }
}

/// A warning's subject in a few words.
fn kind_text(kind: &WarningKind) -> String {
    match kind {
        WarningKind::LiftOff { contact } => format!("lift-off of `{contact}`"),
        WarningKind::Penetration { contact, limit } => {
            format!("`{contact}` deflected beyond {limit} m")
        }
        WarningKind::Distance { a, b, limit } => format!("`{a}` and `{b}` over {limit} m apart"),
        WarningKind::TableRange { table, element, .. } => {
            format!("`{element}` outside the measured range of table `{table}`")
        }
        WarningKind::OutOfRange {
            coordinate,
            min,
            max,
        } => format!("`{coordinate}` outside [{min}, {max}]"),
    }
}

/// Appends, per contact of the model, when the first `count` samples of the linear response
/// `h` take its deflection negative (the linear model lets the ground pull the tire).
fn tension_of<M: Model>(
    model: &M,
    p: &M::Params,
    h: &mbody_core::TimeHistory,
    count: usize,
    label: &'static str,
    out: &mut Vec<(&'static str, String, f64, f64)>,
) -> Result<(), StudyError> {
    let contacts = &model.info().contacts;
    if contacts.is_empty() {
        return Ok(());
    }
    let mut d = vec![0.0; contacts.len()];
    let mut first: Vec<Option<f64>> = vec![None; contacts.len()];
    let mut total = vec![0.0; contacts.len()];
    let dt = if h.len() > 1 { h.t[1] - h.t[0] } else { 0.0 };
    let mut q = vec![0.0; h.q.nrows()];
    let mut u = vec![0.0; h.u.nrows()];
    let mut scratch = model.scratch();
    for k in 0..count.min(h.len()) {
        q.iter_mut().enumerate().for_each(|(i, v)| *v = h.q[(i, k)]);
        u.iter_mut().enumerate().for_each(|(i, v)| *v = h.u[(i, k)]);
        model
            .contact_deflections(p, &State::at_rest(h.t[k], &q, &u), &mut scratch, &mut d)
            .map_err(AnalysisError::from)?;
        for (c, &dc) in d.iter().enumerate() {
            if dc < 0.0 {
                first[c].get_or_insert(h.t[k]);
                total[c] += dt;
            }
        }
    }
    for (c, f) in first.iter().enumerate() {
        if let Some(t) = f {
            out.push((label, contacts[c].clone(), *t, total[c]));
        }
    }
    Ok(())
}

/// An analysis that says only why nothing was computed.
fn empty(why: String) -> StepAnalysis {
    StepAnalysis {
        input_times: Vec::new(),
        ideal: Vec::new(),
        settled: None,
        settled_residual: 0.0,
        rate_jumps: Vec::new(),
        settling: None,
        residual_at_end: None,
        modal_peak: Vec::new(),
        modal_end: Vec::new(),
        modal_around_last_step: None,
        enveloped: None,
        tension: Vec::new(),
        nonlinear: None,
        not_computed: vec![why],
    }
}

/// Extremes of every signal of `h`.
fn extremes(h: &TimeHistory) -> Vec<Extremes> {
    h.signals
        .iter()
        .map(|(_, v)| Extremes {
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            last: v.last().copied().unwrap_or(f64::NAN),
        })
        .collect()
}

/// The settled deviation for a unit step of each input alone, one vector per input, and the
/// relative residual of their sum ([`settled_state`], the coordinates pinned in the
/// equilibrium search held); `Err` says why there is none.
fn settled_states(basis: &Basis) -> Result<(Vec<DVector<f64>>, f64), String> {
    let pinned: Vec<usize> = basis.equilibrium.pinned.iter().map(|p| p.index).collect();
    match settled_state(basis.lin, EquilibriumOptions::default().tol_null, &pinned) {
        Ok(SettledState::Settled {
            per_input,
            residual,
        }) => Ok((per_input, residual)),
        Ok(SettledState::Drifts { direction }) => Err(format!(
            "the settled state: the step drives the zero-stiffness direction [{}], along which \
             the model drifts",
            super::render::dominant(&direction.components, 4)
        )),
        Err(e) => Err(format!("the settled state: {e}")),
    }
}

/// What stops the nonlinear run of a step of height `y` as diverged (see the module docs):
/// every length coordinate within `q0 ± 10 L`, `L` the larger of the model's extent at
/// equilibrium (its points) and `|y|`; the kinetic energy below `10³ Y² max|B_u|` with
/// `Y = max(|y|, L / 100)`, a thousand times the work the stiffest input coupling does over the step.
pub fn divergence_limits<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    y: f64,
) -> Result<DivergenceLimits, StudyError> {
    let info = model.info();
    let mut xy = vec![0.0; 2 * info.points.len()];
    model
        .points(
            p,
            &State::configuration(lin.q0.as_slice()),
            &mut model.scratch(),
            &mut xy,
        )
        .map_err(AnalysisError::from)?;
    let extent = |k: usize| {
        let v = xy.iter().skip(k).step_by(2);
        let lo = v.clone().copied().fold(f64::INFINITY, f64::min);
        let hi = v.copied().fold(f64::NEG_INFINITY, f64::max);
        if hi >= lo { hi - lo } else { 0.0 }
    };
    let length = |i: usize| info.coordinates[i].si_unit.trim() == "m";
    let q_size = (0..lin.dof())
        .filter(|&i| length(i))
        .fold(0.0_f64, |a, i| a.max(lin.q0[i].abs()));
    let size = extent(0).max(extent(1)).max(q_size).max(y.abs());
    let size = if size > 0.0 { size } else { 1.0 };
    let ranges = (0..lin.dof())
        .filter(|&i| length(i))
        .map(|i| CoordinateRange {
            coordinate: info.coordinates[i].name.to_string(),
            min: lin.q0[i] - 10.0 * size,
            max: lin.q0[i] + 10.0 * size,
        })
        .collect();
    let height = y.abs().max(size / 100.0);
    let coupling = lin.b_u.amax();
    let max_kinetic_energy = Some(1e3 * height * height * coupling).filter(|e| *e > 0.0);
    Ok(DivergenceLimits {
        ranges,
        max_kinetic_energy,
    })
}

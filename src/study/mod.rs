//! A ride-dynamics study of any model, end to end: structure, equilibrium, stiffness and
//! stability, undamped and damped vibration, and the place where step responses plug in.
//!
//! [`run`] first checks that the parameters describe a physical model
//! ([`validate_parameters`]: finite, positive masses and inertias, a positive definite mass
//! matrix; the page runs the same check), then does the analyses of `mbody-core` in the order
//! of a vibration course (Part 1: bodies, constraints, coordinates, energies; Part 2:
//! Newton–Raphson equilibrium with pinned coordinates, `K`, stability; Part 3: `M`, undamped
//! modes, modal decoupling, `C`, modal damping beside the exact damped poles) and keeps every result in a [`Study`]. A study renders itself
//! as terminal text ([`Study::summary`]), JSON ([`Study::to_json`]), and an HTML report with its
//! figures as SVG and PNG files ([`Study::write_files`]).
//!
//! The analyses themselves live in `mbody-core` ([`mbody_core::energy`],
//! [`mbody_core::dampers`], [`mbody_core::pairing`]); the study only gathers them.
//!
//! **Step responses** are part of [`run`] ([`steps`]): one [`StepCase`] per speed of
//! [`StudyOptions::speeds`], with its time histories and its numbers ([`StepCase::analysis`]),
//! the nonlinear run as [`StepOptions::nonlinear`] says. A study is complete when [`run`]
//! returns: the report, the summary, the JSON and the page are views of it, and say which parts
//! were not computed and why.
//!
//! **Ride comfort** (when [`StudyOptions::comfort`] names a point) is computed by [`run`] for
//! the step cases' speeds ([`comfort::compute`]): the ISO 2631-1 weighted RMS acceleration on
//! ISO 8608 road classes, shown after the step responses.
//!
//! **Parameter sensitivities** ([`sensitivity`]) are computed by [`run`] for every study: the
//! exact derivatives of each elastic mode's frequency and modal damping ratio (and of `a_w`
//! when [`ComfortStudy::sensitivities`] asks) by every parameter, normalized by each
//! parameter's range and ranked, shown after part 3 (or after the ride comfort) as tables and
//! tornado charts. A model the sensitivities do not take (a free rolling direction that is not
//! pinned) gets one sentence saying so.
//!
//! **Suspension kinematics** (when [`StudyOptions::kinematics`] names a frame, a driver and a
//! travel) are swept once about the equilibrium by [`run`] ([`kinematics`]): axle path,
//! leverage ratio, wheel rate, anti-squat and chain growth, shown after part 3.
//!
//! **What does not apply is said, not faked.** An equilibrium that holds only with a contact
//! pulling ([`Equilibrium::ground_note`]) is no rest state on the ground: the stability
//! sentence says so first, `stable` is false, and there are no step responses or comfort. An
//! unstable equilibrium is said up front (one stability sentence, with the divergent
//! direction); it has no settled state and no linear step responses, and its nonlinear run
//! stops as diverged ([`steps::divergence_limits`]) with the reason. A model without inputs has
//! no step responses; one without a zero-stiffness direction has its settled state solved
//! directly.

pub mod comfort;
mod joint_report;
mod kinds;
pub mod kinematics;
mod render;
pub mod sensitivity;
mod stability;
mod step_report;
pub mod steps;

pub use mbody_core::DamperContribution;
use mbody_core::derivatives::ParameterDerivatives;
use mbody_core::{
    AnalysisError, DampedModes, DampedShapes, DynamicStability, DynamicVerdict, Equilibrium,
    EquilibriumOptions, Linearization, ModeKind, ModelInfo, Parameters, StaticStability,
    StaticVerdict, UndampedModes, damped_mode_shapes, damped_modes, damper_contributions,
    dynamic_stability, energy_shares, find_equilibrium, static_stability, undamped_modes,
    validate_parameters,
};

use crate::report::{ReportError, Svg, drawing};
pub use comfort::{ComfortAnalysis, ComfortStudy};
pub use kinds::{PoleKind, PoleNumbers, mode_frequency, mode_kind_name};
pub use kinematics::{ChainOptions, KinematicAnalysis, KinematicOptions, ShockSpring};
pub use mbody_core::display::unit as display_unit;
pub use sensitivity::SensitivityAnalysis;
pub use stability::StabilityWords;
pub use step_report::{step_plot, step_plots};
pub use steps::{Nonlinear, StepAnalysis, StepOptions};

/// What to study.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StudyOptions {
    /// Coordinates pinned in the equilibrium search (a rolling coordinate, say).
    pub pinned: Vec<String>,
    /// Two points whose horizontal distance at equilibrium is the wheelbase (front, rear).
    pub wheelbase_points: Option<(String, String)>,
    /// Speeds of the step cases (m/s).
    pub speeds: Vec<f64>,
    /// Step height (m).
    pub step_height: f64,
    /// How the step responses are computed ([`steps`]).
    pub step: StepOptions,
    /// The ride comfort at the step speeds ([`comfort::compute`]); `None`: not studied.
    pub comfort: Option<ComfortStudy>,
    /// The suspension's kinematic sweep about the equilibrium ([`kinematics`]); `None`: not
    /// studied.
    pub kinematics: Option<KinematicOptions>,
}

/// Why a study could not be done.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyError {
    /// An analysis failed.
    Analysis(AnalysisError),
    /// A figure or file could not be made.
    Report(ReportError),
    /// An option is invalid.
    Option(String),
}

impl std::fmt::Display for StudyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StudyError::Analysis(e) => write!(f, "analysis failed: {e}"),
            StudyError::Report(e) => write!(f, "report failed: {e}"),
            StudyError::Option(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for StudyError {}

impl From<AnalysisError> for StudyError {
    fn from(e: AnalysisError) -> Self {
        StudyError::Analysis(e)
    }
}

impl From<ReportError> for StudyError {
    fn from(e: ReportError) -> Self {
        StudyError::Report(e)
    }
}

/// One time history of a step case: coordinates (or any named signals) against time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeHistory {
    /// What produced it ("linear, ideal step", "nonlinear, enveloped step", ...).
    pub label: String,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Named signals, each as long as `time` (coordinate deviations from equilibrium, say).
    pub signals: Vec<(String, Vec<f64>)>,
    /// Intervals in which something noteworthy holds (`"front tire off the ground"`, start,
    /// end), shaded on the plots.
    pub intervals: Vec<(String, f64, f64)>,
    /// Warnings to print next to the plots (lift-off, penetration, angles out of range).
    pub warnings: Vec<String>,
}

/// One step case: a speed, the delay of the rear input, its histories and what they show.
#[derive(Debug, Clone, PartialEq)]
pub struct StepCase {
    /// Speed (m/s).
    pub speed: f64,
    /// Step height (m).
    pub height: f64,
    /// Delay of the rear wheel's input, wheelbase / speed (s), when the wheelbase is known.
    pub delay: Option<f64>,
    /// The histories (none when the case could not be computed: [`StepAnalysis::not_computed`]
    /// says why).
    pub histories: Vec<TimeHistory>,
    /// What the step responses show (extremes, settled state, settling, modal energies, the
    /// nonlinear run) and what could not be computed.
    pub analysis: StepAnalysis,
}

/// Everything a study found.
#[derive(Debug, Clone)]
pub struct Study {
    /// The model's self-description.
    pub info: ModelInfo,
    /// The options it was run with.
    pub options: StudyOptions,
    /// Parameter values in declaration order (SI).
    pub parameters: Vec<f64>,
    /// The equilibrium.
    pub equilibrium: Equilibrium,
    /// The linearization about it.
    pub linearization: Linearization,
    /// The verdict from `K`.
    pub static_stability: StaticStability,
    /// The verdict from the poles.
    pub dynamic_stability: DynamicStability,
    /// Undamped modes.
    pub modes: UndampedModes,
    /// Exact damped poles.
    pub damped: DampedModes,
    /// The damped shapes and their MAC pairing with the undamped modes: the one pole matcher
    /// of every view ([`DampedShapes::pole_of`]).
    pub shapes: DampedShapes,
    /// Per mode, the share of its strain energy `½ φᵀKφ` owned by each coordinate
    /// ([`mbody_core::energy`]: sums to 1; empty for modes that are not elastic).
    pub energy_shares: Vec<Vec<f64>>,
    /// The damping coefficients and their parts of `C`.
    pub dampers: Vec<DamperContribution>,
    /// The wheelbase at equilibrium (m), when [`StudyOptions::wheelbase_points`] is set.
    pub wheelbase: Option<f64>,
    /// The step cases.
    pub steps: Vec<StepCase>,
    /// The ride comfort, when [`StudyOptions::comfort`] asks for it.
    pub comfort: Option<ComfortAnalysis>,
    /// The kinematic curves, when [`StudyOptions::kinematics`] asks for them.
    pub kinematics: Option<KinematicAnalysis>,
    /// The range-normalized parameter sensitivities of the modes (and of `a_w` when
    /// [`ComfortStudy::sensitivities`] asks), ranked ([`sensitivity`]).
    pub sensitivities: SensitivityAnalysis,
    /// Figures: file stem, caption, picture.
    pub figures: Vec<(String, String, Svg)>,
}

/// `true` when `K` or the poles show an instability.
fn unstable(s: &StaticStability, d: &DynamicStability) -> bool {
    matches!(s.verdict, StaticVerdict::Unstable { .. })
        || matches!(d.verdict, DynamicVerdict::Unstable { .. })
}

/// Why the verdicts `s` and `d` call the equilibrium unstable (the divergent direction of `K`
/// or the growing pole), or `None` when they do not.
fn unstable_reason(s: &StaticStability, d: &DynamicStability) -> Option<String> {
    if let StaticVerdict::Unstable { direction, .. } = &s.verdict {
        return Some(format!(
            "the equilibrium is unstable (the potential energy decreases along [{}])",
            render::dominant(&direction.components, 4)
        ));
    }
    if let DynamicVerdict::Unstable { pole } = &d.verdict {
        return Some(format!(
            "the equilibrium is unstable (the pole {:.4}{:+.4}i grows)",
            pole.re, pole.im
        ));
    }
    None
}

/// The title of mode `r` (0-based) in the report's figures and on the page: its number and its
/// frequency to 4 significant digits, or its kind where it has no frequency.
pub fn mode_title(r: usize, m: &mbody_core::Mode) -> String {
    match m.kind {
        ModeKind::Elastic => format!(
            "mode {}: {} Hz",
            r + 1,
            crate::report::sig(m.frequency_hz, 4)
        ),
        ModeKind::Rigid => format!("mode {}: rigid (0 Hz)", r + 1),
        ModeKind::Unstable => format!("mode {}: unstable", r + 1),
    }
}

/// Runs the study of `model` with parameters `p` (see the module docs): every analysis the
/// options ask for, the step responses included, into one complete [`Study`].
pub fn run<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    options: &StudyOptions,
) -> Result<Study, StudyError> {
    if let Some(v) = options
        .speeds
        .iter()
        .find(|v| !(v.is_finite() && **v > 0.0))
    {
        return Err(StudyError::Option(format!(
            "a speed must be a positive number of m/s, got {v}"
        )));
    }
    if let Some((_, v)) = options
        .speeds
        .iter()
        .enumerate()
        .find(|(i, v)| options.speeds[..*i].contains(v))
    {
        return Err(StudyError::Option(format!(
            "the speed {v} m/s is given twice; each step case needs its own speed"
        )));
    }
    if !options.step_height.is_finite() {
        return Err(StudyError::Option(format!(
            "the step height must be a finite number of metres, got {}",
            options.step_height
        )));
    }
    validate_parameters(model, p)?;
    let info = model.info();
    let mut eq_options = EquilibriumOptions::default();
    for name in &options.pinned {
        eq_options = eq_options.pin(name);
    }
    let equilibrium = find_equilibrium(model, p, &eq_options)?;
    let kinematics = match &options.kinematics {
        Some(k) => Some(kinematics::compute(model, p, &equilibrium.q, k)?),
        None => None,
    };
    let lin = Linearization::at_equilibrium(model, p, &equilibrium)?;
    let static_stability = static_stability(&lin)?;
    let dynamic_stability = dynamic_stability(&lin)?;
    let modes = undamped_modes(&lin)?;
    let damped = damped_modes(&lin)?;
    let shapes = damped_mode_shapes(&lin, &modes, &damped)?;
    let energy_shares = energy_shares(&lin, &modes);
    let dampers = damper_contributions(model, p, &lin);

    let wheelbase = match &options.wheelbase_points {
        Some((front, rear)) => {
            let config = drawing::configuration(model, p, &equilibrium.q, &mut model.scratch())?;
            let find = |name: &str| {
                info.point_index(name).ok_or_else(|| {
                    let valid: Vec<&str> = info.points.iter().map(|p| p.name.as_str()).collect();
                    StudyError::Option(format!(
                        "no point is named `{name}`; the points are: {}",
                        valid.join(", ")
                    ))
                })
            };
            let (i, j) = (find(front)?, find(rear)?);
            Some((config.points[j].0 - config.points[i].0).abs())
        }
        None => None,
    };
    let steps = steps::cases(
        model,
        p,
        options,
        wheelbase,
        &steps::Basis {
            info,
            equilibrium: &equilibrium,
            lin: &lin,
            modes: &modes,
            unstable: unstable_reason(&static_stability, &dynamic_stability),
        },
    )?;
    let comfort = match &options.comfort {
        Some(c) if !equilibrium.on_ground() || unstable(&static_stability, &dynamic_stability) => {
            Some(ComfortAnalysis {
                options: c.clone(),
                cases: Vec::new(),
                not_computed: Some(match equilibrium.ground_note() {
                    Some(note) => note,
                    None => "the equilibrium is unstable, so the model has no steady random \
                             vibration about it"
                        .into(),
                }),
            })
        }
        Some(c) => Some(comfort::compute(
            model,
            p,
            &lin,
            &options.speeds,
            wheelbase,
            c,
        )?),
        None => None,
    };
    let sensitivities = sensitivity::compute(
        model,
        p,
        &lin,
        &modes,
        &options.pinned,
        comfort.as_ref(),
        options.wheelbase_points.as_ref(),
    );

    let mut figures = Vec::new();
    let caption = format!("{} at its static equilibrium", info.name);
    let svg = drawing::configuration_svg(model, p, &equilibrium.q, &caption, "")?;
    figures.push(("configuration".to_string(), caption, svg));
    for (r, m) in modes.modes.iter().enumerate() {
        let title = mode_title(r, m);
        let (svg, a) = drawing::mode_shape_svg(model, p, &equilibrium.q, &m.shape, &title)?;
        let caption = format!(
            "{title}; moves {}; drawn at amplitude {}",
            render::dominant(&m.direction.components, 3),
            crate::report::sig(a, 3)
        );
        figures.push((format!("mode_{:02}", r + 1), caption, svg));
    }

    Ok(Study {
        info: info.clone(),
        options: options.clone(),
        parameters: p.values(),
        equilibrium,
        linearization: lin,
        static_stability,
        dynamic_stability,
        modes,
        damped,
        shapes,
        energy_shares,
        dampers,
        wheelbase,
        steps,
        comfort,
        kinematics,
        sensitivities,
        figures,
    })
}

impl Study {
    /// Why the equilibrium is unstable (the divergent direction of `K` or the growing pole),
    /// or `None` when it is not.
    pub fn unstable_reason(&self) -> Option<String> {
        unstable_reason(&self.static_stability, &self.dynamic_stability)
    }

    /// `true` when the equilibrium rests on the ground (no unilateral contact has lifted off,
    /// see [`Equilibrium::ground_note`]) and neither `K` nor the poles show an instability
    /// (zero-stiffness rigid or rolling directions and their zero poles are allowed).
    pub fn is_stable(&self) -> bool {
        self.equilibrium.on_ground() && !unstable(&self.static_stability, &self.dynamic_stability)
    }

    /// The index of the elastic mode whose strain energy is most in coordinate `name`.
    pub fn mode_dominated_by(&self, name: &str) -> Option<usize> {
        let i = self.info.coordinate_index(name)?;
        self.energy_shares
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.is_empty())
            .max_by(|a, b| a.1[i].total_cmp(&b.1[i]))
            .map(|(r, _)| r)
    }
}

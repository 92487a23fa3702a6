//! Design optimization with exact gradients: the parameters, within their ranges, that minimize
//! the ISO 2631-1 `a_w` of a point on an ISO 8608 road, subject to a bound on the contacts' RMS
//! deflection deviation (every contact's, or those [`OptimizeOptions::contacts`] names).
//!
//! **Problem.** For design variables `x` (chosen parameters, the others held),
//!
//! ```text
//! minimize   a_w(x)                      (fixed nodes, [`crate::sensitivity::comfort`])
//! subject to σ_c(x) ≤ σ_max  for every bounded contact c   ([`crate::sensitivity::deflection`])
//!            lo_i ≤ x_i ≤ hi_i
//! ```
//!
//! at one speed `v` on one road class, the inputs delayed as the study delays them (the first at
//! 0, a second by `wheelbase / v`, the wheelbase measured between two points at each design's
//! equilibrium). Every design is solved afresh: equilibrium (with the pinned coordinates),
//! linearization, `a_w` and `σ_c`.
//!
//! **Fixed nodes.** Both quantities are integrated on Gauss–Legendre nodes fixed once, at the
//! start, between the start's resonance features ([`crate::resonance_features`]): `a_w` over the
//! comfort band, `σ_c` over the road's band [`crate::RoadClass::time_band`]. The objective is
//! then a smooth function of `x` (adaptive quadrature would move its panels with `x`) and its
//! gradient is exact for the quadrature; [`Optimum::adaptive_weighted_rms`] gives the adaptive
//! `a_w` ([`crate::comfort()`]) at the optimum, to judge the nodes there.
//!
//! **Gradients.** Total derivatives through the equilibrium's shift: `dM`, `dK`, `dC` from the
//! model's parameter derivatives ([`crate::sensitivity::sensitivities`]), `dB_u`, `dB_ud`
//! ([`crate::sensitivity::inputs`]), the deflection Jacobians' `dD_q`, `dD_u`
//! ([`crate::sensitivity::deflection`]) and the output row `dc` and the points' positions (so
//! the wheelbase and the rear input's delay `dτ = d(wheelbase)/v`) by Richardson-extrapolated
//! central differences of the exact Jacobians along `(e_k, dq0/dp_k)` (about `1e-12` relative;
//! the point Jacobian is itself a central difference in `q`, which leaves a rounding of about
//! `1e-7` relative in `dc` where the equilibrium moves).
//!
//! **Closed loops.** A model with loops takes the same chain: the bordered equilibrium's shift,
//! and `a_w` and `σ_c` with their derivatives on the reduced model, the partitioning basis'
//! derivative included ([`crate::sensitivity::loops`]). Where the exact gradients cannot be
//! computed (a free rolling direction that is not pinned, static forces of a model with loops
//! that are no potentials) [`DesignProblem::new`] refuses the problem
//! ([`OptimizeError::Gradients`]) before any step.
//!
//! **Optimizer.** SLSQP (Kraft's sequential quadratic programming with a BFGS Hessian, the
//! `slsqp` crate) on the scaled problem `u_i = (x_i − lo_i)/(hi_i − lo_i) ∈ [0, 1]`,
//! `F(u) = a_w(x)/a_w(x_start)`, `G_c(u) = σ_c(x)/σ_max − 1 ≤ 0`. An iteration is one of its
//! major steps (an evaluation with gradient), an evaluation any call of the model's chain.
//!
//! **KKT.** At the optimum, with the active set `A` (bounds with `u_i` within `1e-8` of 0 or 1,
//! constraints with `G_c ≥ −1e-6`), the multipliers `μ ≥ 0` minimize `|∇F + Σ_{c∈A} μ_c ∇G_c|`
//! on the variables not at a bound (every subset of the first eight active constraints is tried,
//! the best with `μ ≥ 0` kept), and the KKT residual is the largest of `|r_i|` on the free variables
//! and the wrong-signed parts, `max(0, −r_i)` at a lower and `max(0, r_i)` at an upper bound,
//! `r = ∇F + Σ μ_c ∇G_c`: zero at a KKT point. It is in the scaled units (relative change of
//! `a_w` per unit fraction of the ranges).
//!
//! **Infeasible.** When the optimizer ends on a design that violates the bound by more than
//! `1e-6` relative, no design it visited met it: [`OptimizeError::Infeasible`] gives the least
//! largest `σ_c` it found and where, not a design.

use std::cell::{Cell, RefCell};

use nalgebra::{DMatrix, DVector};

use crate::comfort::{ComfortOptions, RoadClass, Weighting, comfort};
use crate::deflection::deflection_jacobians;
use crate::derivatives::ParameterDerivatives;
use crate::equilibrium::{EquilibriumOptions, find_equilibrium};
use crate::error::AnalysisError;
use crate::linearize::Linearization;
use crate::model::{ParamError, Parameters};
use crate::quadrature::resonance_features;
use crate::response::PointJacobian;
use crate::sensitivity::comfort::{
    ComfortOutput, FixedNodes, OutputMotion, comfort_total_sensitivity, fixed_weighted_rms,
};
use crate::sensitivity::deflection::{
    DeflectionOutput, JacobianDerivatives, deflection_jacobian_derivatives, deflection_sensitivity,
};
use crate::sensitivity::{
    InputDerivatives, LoopSensitivities, Sensitivities, input_derivatives, sensitivities,
};
use crate::validate::{check_parameter, validate_parameters};

/// A design variable: a parameter and its bounds (SI), or `None` for its declared range.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The parameter's name.
    pub name: String,
    /// `(lo, hi)`, or `None` for the range the model declares (`in [lo, hi]`).
    pub bounds: Option<(f64, f64)>,
}

/// The comfort objective: `a_w` of a point at one speed on one road class.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    /// The point whose vertical acceleration is weighted.
    pub point: String,
    /// The road.
    pub road: RoadClass,
    /// Speed (m/s).
    pub speed: f64,
    /// The weighting.
    pub weighting: Weighting,
    /// The comfort band (Hz).
    pub band: (f64, f64),
    /// The front and rear points whose horizontal distance at equilibrium, over the speed,
    /// delays the second input (needed by a model of two inputs).
    pub wheelbase: Option<(String, String)>,
}

/// What [`DesignProblem::new`] sets up.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeOptions {
    /// The design variables.
    pub variables: Vec<Variable>,
    /// The objective.
    pub objective: Objective,
    /// Coordinates held in the equilibrium search (a rolling wheel's angle).
    pub pinned: Vec<String>,
    /// The bound on the contacts' RMS deflection deviation (m), or `None`.
    pub max_tire_deflection: Option<f64>,
    /// The contacts the bound applies to, by name (empty: every contact of the model).
    pub contacts: Vec<String>,
    /// Gauss–Legendre panels per piece of each band (between two resonance features).
    pub panels: usize,
    /// Nodes per panel.
    pub order: usize,
    /// Most evaluations the optimizer may spend.
    pub max_evaluations: usize,
    /// Stop when a major step changes the scaled objective by less than this, relatively.
    pub tolerance: f64,
}

impl OptimizeOptions {
    /// `a_w` of `point` at `speed` on `road` (Wk, 0.5 to 80 Hz) over `variables`, no bound (on
    /// every contact when one is set), no pins, 4 panels of 8 nodes, 200 evaluations, tolerance `1e-10`.
    pub fn new(variables: Vec<Variable>, point: &str, road: RoadClass, speed: f64) -> Self {
        OptimizeOptions {
            variables,
            objective: Objective {
                point: point.to_string(),
                road,
                speed,
                weighting: Weighting::Wk,
                band: ComfortOptions::default().band,
                wheelbase: None,
            },
            pinned: Vec::new(),
            max_tire_deflection: None,
            contacts: Vec::new(),
            panels: 4,
            order: 8,
            max_evaluations: 200,
            tolerance: 1e-10,
        }
    }
}

/// Why an optimization cannot be set up or has no answer.
#[derive(Debug, Clone, PartialEq)]
pub enum OptimizeError {
    /// No design variable is given.
    NoVariables,
    /// A variable names no parameter of the model.
    UnknownParameter {
        /// The name given.
        name: String,
        /// The model's parameters.
        valid: Vec<String>,
    },
    /// A parameter is given twice.
    RepeatedParameter {
        /// The parameter.
        name: String,
    },
    /// A variable has no bounds and its parameter declares no range.
    NoRange {
        /// The parameter.
        name: String,
    },
    /// A variable's bounds are not an interval `lo < hi` of finite numbers.
    EmptyRange {
        /// The parameter.
        name: String,
        /// Bottom.
        lo: f64,
        /// Top.
        hi: f64,
    },
    /// A bound is a value the parameter cannot take (outside its declared range, or not
    /// physical).
    InvalidBound {
        /// The parameter.
        name: String,
        /// Why.
        error: AnalysisError,
    },
    /// The start (the parameter's present value) lies outside the bounds.
    StartOutsideRange {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
        /// Bottom.
        lo: f64,
        /// Top.
        hi: f64,
    },
    /// The tire deflection bound is not a positive finite number of metres.
    InvalidDeflectionBound {
        /// The value given.
        value: f64,
    },
    /// A tire deflection bound on a model without contacts.
    NoContacts,
    /// A bounded contact names no contact of the model.
    UnknownContact {
        /// The name given.
        name: String,
        /// The model's contacts.
        valid: Vec<String>,
    },
    /// Contacts named for a bound that is not set.
    ContactsWithoutBound,
    /// The exact gradients cannot be computed for the model at the start (a free rolling
    /// direction that is not pinned, static forces of a model with loops that are no potentials).
    Gradients(AnalysisError),
    /// The inputs' delays cannot be set (no input, two without a wheelbase, more than two).
    Delays {
        /// Why.
        reason: String,
    },
    /// No design visited meets the tire deflection bound.
    Infeasible {
        /// The bound (m).
        bound: f64,
        /// The least largest RMS deflection found (m).
        least: f64,
        /// Its contact.
        contact: String,
        /// The design where it was found, `(name, value)` in SI.
        at: Vec<(String, f64)>,
    },
    /// An analysis of a design failed.
    Analysis(AnalysisError),
    /// The optimizer stopped without an answer.
    Optimizer {
        /// Its status.
        status: String,
    },
}

impl std::fmt::Display for OptimizeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OptimizeError::NoVariables => {
                write!(
                    f,
                    "no design variable is given: name at least one parameter"
                )
            }
            OptimizeError::UnknownParameter { name, valid } => write!(
                f,
                "`{name}` is not a parameter of the model; parameters: {}",
                valid.join(", ")
            ),
            OptimizeError::RepeatedParameter { name } => {
                write!(
                    f,
                    "the parameter `{name}` is given twice as a design variable"
                )
            }
            OptimizeError::NoRange { name } => write!(
                f,
                "the parameter `{name}` declares no range: give its bounds (LO:HI, SI)"
            ),
            OptimizeError::EmptyRange { name, lo, hi } => write!(
                f,
                "the bounds of `{name}`, [{lo}, {hi}], are empty: they need finite LO < HI"
            ),
            OptimizeError::InvalidBound { name, error } => {
                write!(f, "a bound of `{name}` is not a value it can take: {error}")
            }
            OptimizeError::StartOutsideRange {
                name,
                value,
                lo,
                hi,
            } => write!(
                f,
                "the start value of `{name}`, {value}, is outside its bounds [{lo}, {hi}]: \
                 widen them or set a start inside"
            ),
            OptimizeError::InvalidDeflectionBound { value } => write!(
                f,
                "the tire deflection bound {value} is not a positive number of metres"
            ),
            OptimizeError::NoContacts => write!(
                f,
                "the model has no contacts, so a tire deflection bound means nothing"
            ),
            OptimizeError::UnknownContact { name, valid } => write!(
                f,
                "`{name}` is not a contact of the model; contacts: {}",
                valid.join(", ")
            ),
            OptimizeError::ContactsWithoutBound => write!(
                f,
                "contacts are named for a deflection bound, but no bound is set: give the bound \
                 or name no contact"
            ),
            OptimizeError::Gradients(AnalysisError::SingularStiffness { directions, .. })
                if !directions.is_empty() =>
            {
                let dirs: Vec<String> = directions
                    .iter()
                    .map(|d| {
                        let parts: Vec<String> = d
                            .iter()
                            .take(4)
                            .map(|(n, v)| format!("{n} {v:.3}"))
                            .collect();
                        format!("[{}]", parts.join(", "))
                    })
                    .collect();
                write!(
                    f,
                    "the exact gradients cannot be computed for this model at the start: K has \
                     no stiffness along {} (a free rolling or rigid direction), so the \
                     equilibrium's shift with the parameters is undetermined: pin a coordinate \
                     that moves along it",
                    dirs.join(" and ")
                )
            }
            OptimizeError::Gradients(e) => write!(
                f,
                "the exact gradients cannot be computed for this model at the start: {e}"
            ),
            OptimizeError::Delays { reason } => write!(f, "the road inputs: {reason}"),
            OptimizeError::Infeasible {
                bound,
                least,
                contact,
                at,
            } => {
                let at: Vec<String> = at.iter().map(|(n, v)| format!("{n} = {v}")).collect();
                write!(
                    f,
                    "infeasible: no design within the bounds met the RMS tire deflection bound \
                     {bound} m; the least found was {least} m ({contact}) at {}",
                    at.join(", ")
                )
            }
            OptimizeError::Analysis(e) => write!(f, "{e}"),
            OptimizeError::Optimizer { status } => {
                write!(f, "the optimizer stopped without an answer: {status}")
            }
        }
    }
}

impl std::error::Error for OptimizeError {}

impl From<AnalysisError> for OptimizeError {
    fn from(e: AnalysisError) -> Self {
        OptimizeError::Analysis(e)
    }
}

impl From<ParamError> for OptimizeError {
    fn from(e: ParamError) -> Self {
        match e {
            ParamError::Unknown { name, valid } => OptimizeError::UnknownParameter { name, valid },
            ParamError::NotFinite { name, value } => {
                OptimizeError::Analysis(AnalysisError::InvalidOption {
                    option: "design",
                    value: format!("{name} = {value}"),
                    expected: "finite values of the design variables",
                })
            }
        }
    }
}

/// The objective and the constraints at one design.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The design, one value per variable (SI).
    pub values: Vec<f64>,
    /// `a_w` on the fixed nodes (m/s²).
    pub weighted_rms: f64,
    /// Each bounded contact's RMS deflection deviation on the fixed nodes (m), in the order of
    /// [`DesignProblem::contacts`].
    pub tire_rms: Vec<f64>,
    /// The derivatives, when asked.
    pub gradient: Option<Gradient>,
}

/// The derivatives of an [`Evaluation`] by the variables (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Gradient {
    /// `d a_w / dx_i`.
    pub weighted_rms: Vec<f64>,
    /// `dσ_c / dx_i`, one vector per bounded contact.
    pub tire_rms: Vec<Vec<f64>>,
}

/// A constraint active at the optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Active {
    /// Variable `i` at its lower bound.
    Lower(usize),
    /// Variable `i` at its upper bound.
    Upper(usize),
    /// Contact `c`'s RMS deflection at the bound.
    TireDeflection(usize),
}

/// The result of [`DesignProblem::minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// The variables' names.
    pub names: Vec<String>,
    /// Their bounds (SI).
    pub bounds: Vec<(f64, f64)>,
    /// The bounded contacts ([`DesignProblem::contacts`]).
    pub contacts: Vec<String>,
    /// The tire deflection bound (m).
    pub max_tire_deflection: Option<f64>,
    /// The start, with its gradient.
    pub start: Evaluation,
    /// The optimum, with its gradient.
    pub optimum: Evaluation,
    /// The adaptive `a_w` ([`crate::comfort()`], relative accuracy `1e-9`) at the optimum.
    pub adaptive_weighted_rms: f64,
    /// The constraints active at the optimum.
    pub active: Vec<Active>,
    /// The multipliers `μ_c ≥ 0` of the active tire constraints (scaled problem), in the order
    /// of `active`'s tire entries.
    pub multipliers: Vec<f64>,
    /// The KKT residual of the scaled problem (module docs).
    pub kkt_residual: f64,
    /// The optimizer's major iterations.
    pub iterations: usize,
    /// Evaluations of the model's chain the optimizer asked for.
    pub evaluations: usize,
    /// The optimizer's stopping reason.
    pub status: String,
    /// The fixed nodes of `a_w` and of the tire deflections.
    pub nodes: (usize, usize),
}

/// An optimization set up on a model (module docs): the variables resolved, the nodes fixed.
pub struct DesignProblem<'a, M: ParameterDerivatives> {
    model: &'a M,
    base: M::Params,
    options: OptimizeOptions,
    names: Vec<String>,
    bounds: Vec<(f64, f64)>,
    start: Vec<f64>,
    pinned: Vec<usize>,
    /// The bounded contacts' indices among the model's, and their names.
    bounded: Vec<usize>,
    bounded_names: Vec<String>,
    comfort_nodes: FixedNodes,
    road_nodes: FixedNodes,
}

/// Step of the output's and the positions' Richardson differences for a parameter at `v`.
fn step(v: f64) -> f64 {
    1e-3 * v.abs().max(1e-3)
}

impl<'a, M: ParameterDerivatives> DesignProblem<'a, M> {
    /// Resolves the variables of `options` on `model` with the parameters `p` (the start and the
    /// values of the other parameters), and fixes the quadrature nodes at the start.
    pub fn new(
        model: &'a M,
        p: &M::Params,
        options: &OptimizeOptions,
    ) -> Result<Self, OptimizeError> {
        let info = model.info();
        if options.variables.is_empty() {
            return Err(OptimizeError::NoVariables);
        }
        let (mut names, mut bounds, mut start) = (Vec::new(), Vec::new(), Vec::new());
        for v in &options.variables {
            let Some(k) = info.params.iter().position(|s| s.name == v.name) else {
                return Err(OptimizeError::UnknownParameter {
                    name: v.name.clone(),
                    valid: info.params.iter().map(|s| s.name.clone()).collect(),
                });
            };
            if names.contains(&v.name) {
                return Err(OptimizeError::RepeatedParameter {
                    name: v.name.clone(),
                });
            }
            let Some((lo, hi)) = v.bounds.or(info.params[k].range) else {
                return Err(OptimizeError::NoRange {
                    name: v.name.clone(),
                });
            };
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(OptimizeError::EmptyRange {
                    name: v.name.clone(),
                    lo,
                    hi,
                });
            }
            for b in [lo, hi] {
                check_parameter(info, k, b).map_err(|error| OptimizeError::InvalidBound {
                    name: v.name.clone(),
                    error,
                })?;
            }
            let value = p.get(&v.name)?;
            if !(lo..=hi).contains(&value) {
                return Err(OptimizeError::StartOutsideRange {
                    name: v.name.clone(),
                    value,
                    lo,
                    hi,
                });
            }
            names.push(v.name.clone());
            bounds.push((lo, hi));
            start.push(value);
        }
        if let Some(b) = options.max_tire_deflection {
            if !(b > 0.0 && b.is_finite()) {
                return Err(OptimizeError::InvalidDeflectionBound { value: b });
            }
            if info.contacts.is_empty() {
                return Err(OptimizeError::NoContacts);
            }
        }
        let bounded: Vec<usize> = match options.max_tire_deflection {
            None if !options.contacts.is_empty() => {
                return Err(OptimizeError::ContactsWithoutBound);
            }
            None => (0..info.contacts.len()).collect(),
            Some(_) if options.contacts.is_empty() => (0..info.contacts.len()).collect(),
            Some(_) => {
                let mut v = Vec::new();
                for name in &options.contacts {
                    let k = info
                        .contacts
                        .iter()
                        .position(|c| c == name)
                        .ok_or_else(|| OptimizeError::UnknownContact {
                            name: name.clone(),
                            valid: info.contacts.clone(),
                        })?;
                    if !v.contains(&k) {
                        v.push(k);
                    }
                }
                v
            }
        };
        let bounded_names = bounded.iter().map(|&k| info.contacts[k].clone()).collect();
        let o = &options.objective;
        if !(o.speed > 0.0 && o.speed.is_finite()) {
            return Err(AnalysisError::InvalidOption {
                option: "speed",
                value: o.speed.to_string(),
                expected: "a positive speed in m/s",
            }
            .into());
        }
        match (info.inputs.len(), &o.wheelbase) {
            (1, _) | (2, Some(_)) => {}
            (0, _) => {
                return Err(OptimizeError::Delays {
                    reason: "the model has no input, so no road moves it".into(),
                });
            }
            (2, None) => {
                return Err(OptimizeError::Delays {
                    reason: "a model of two inputs needs the wheelbase points that delay the \
                             second"
                        .into(),
                });
            }
            (m, _) => {
                return Err(OptimizeError::Delays {
                    reason: format!("{m} inputs: one road input, or two a wheelbase apart"),
                });
            }
        }
        let mut pinned = Vec::new();
        for name in &options.pinned {
            pinned.push(info.coordinate_index(name).ok_or_else(|| {
                AnalysisError::UnknownCoordinate {
                    name: name.clone(),
                    valid: info.coordinate_names(),
                }
            })?);
        }
        let mut problem = DesignProblem {
            model,
            base: p.clone(),
            options: options.clone(),
            names,
            bounds,
            start,
            pinned,
            bounded,
            bounded_names,
            comfort_nodes: FixedNodes::new(o.band, &[], 1, 2)?,
            road_nodes: FixedNodes::new(RoadClass::time_band(o.speed), &[], 1, 2)?,
        };
        let (p0, lin) = problem.linearize(&problem.start)?;
        sensitivities(model, &p0, &lin, &problem.pinned).map_err(OptimizeError::Gradients)?;
        let features = resonance_features(&lin)?;
        problem.comfort_nodes = FixedNodes::new(o.band, &features, options.panels, options.order)?;
        problem.road_nodes = FixedNodes::new(
            RoadClass::time_band(o.speed),
            &features,
            options.panels,
            options.order,
        )?;
        // The start's chain must run: a point or wheelbase the model lacks is refused here.
        problem.evaluate(&problem.start.clone(), false)?;
        Ok(problem)
    }

    /// The variables' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The variables' bounds (SI).
    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    /// The start (the parameters' values given to [`DesignProblem::new`]).
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The contacts whose deflection is bounded (every contact without a bound, reported
    /// only), in the model's order or the order [`OptimizeOptions::contacts`] names them.
    pub fn contacts(&self) -> &[String] {
        &self.bounded_names
    }

    /// The nodes of `a_w` and of the tire deflections.
    pub fn nodes(&self) -> (&FixedNodes, &FixedNodes) {
        (&self.comfort_nodes, &self.road_nodes)
    }

    /// The parameters with the design `x`.
    pub fn parameters(&self, x: &[f64]) -> Result<M::Params, OptimizeError> {
        crate::model::check_len("design", x.len(), self.names.len())
            .map_err(AnalysisError::from)?;
        let mut p = self.base.clone();
        for (name, v) in self.names.iter().zip(x) {
            p.set(name, *v)?;
        }
        Ok(p)
    }

    fn linearize(&self, x: &[f64]) -> Result<(M::Params, Linearization), OptimizeError> {
        let p = self.parameters(x)?;
        validate_parameters(self.model, &p)?;
        let mut eq = EquilibriumOptions::default();
        for name in &self.options.pinned {
            eq = eq.pin(name);
        }
        let e = find_equilibrium(self.model, &p, &eq)?;
        let lin = Linearization::at_equilibrium(self.model, &p, &e)?;
        Ok((p, lin))
    }

    /// The indices of the objective's point and of the wheelbase points.
    fn point_indices(
        &self,
        points: &PointJacobian,
    ) -> Result<(usize, Option<(usize, usize)>), OptimizeError> {
        let at = |name: &str| -> Result<usize, OptimizeError> {
            points.points.iter().position(|n| n == name).ok_or_else(|| {
                AnalysisError::UnknownPoint {
                    name: name.to_string(),
                    valid: points.points.clone(),
                }
                .into()
            })
        };
        let o = &self.options.objective;
        let wheelbase = match (&o.wheelbase, self.model.info().inputs.len()) {
            (Some((f, r)), 2) => Some((at(f)?, at(r)?)),
            _ => None,
        };
        Ok((at(&o.point)?, wheelbase))
    }

    /// `a_w` and every `σ_c` at the design `x` on the fixed nodes, with their exact
    /// derivatives by the variables when `gradient` (module docs).
    pub fn evaluate(&self, x: &[f64], gradient: bool) -> Result<Evaluation, OptimizeError> {
        let (p, lin) = self.linearize(x)?;
        let points = PointJacobian::of(self.model, &p, lin.q0.as_slice())?;
        let (point, wheelbase) = self.point_indices(&points)?;
        let o = &self.options.objective;
        let delays = match wheelbase {
            Some((f, r)) => vec![0.0, (points.p0[2 * r] - points.p0[2 * f]).abs() / o.speed],
            None => vec![0.0],
        };
        let output = ComfortOutput {
            output: points.jacobian.row(2 * point + 1).iter().copied().collect(),
            road: o.road,
            speed: o.speed,
            delays: delays.clone(),
            weighting: o.weighting,
        };
        let deflection = DeflectionOutput {
            road: o.road,
            speed: o.speed,
            delays,
        };
        let jac = deflection_jacobians(self.model, &p, lin.q0.as_slice(), lin.u0.as_slice())?;
        if !gradient {
            let weighted_rms = fixed_weighted_rms(&lin, &output, &self.comfort_nodes)?;
            let none = self.restrict(&lin, None)?;
            let inputs = InputDerivatives {
                b_u: Vec::new(),
                b_ud: Vec::new(),
            };
            let djac = JacobianDerivatives {
                dq: Vec::new(),
                du: Vec::new(),
            };
            let tires = deflection_sensitivity(
                &lin,
                &none,
                &inputs,
                &jac,
                &djac,
                &deflection,
                &[],
                &self.road_nodes,
            )?;
            return Ok(Evaluation {
                values: x.to_vec(),
                weighted_rms,
                tire_rms: self.pick(&tires.rms),
                gradient: None,
            });
        }
        let all = sensitivities(self.model, &p, &lin, &self.pinned)?;
        let sens = self.restrict(&lin, Some(&all))?;
        let inputs = input_derivatives(self.model, &p, &lin, &sens)?;
        let motion = self.motion(&p, &lin, &sens, &points, point, wheelbase)?;
        let c =
            comfort_total_sensitivity(&lin, &sens, &inputs, &output, &motion, &self.comfort_nodes)?;
        let djac = deflection_jacobian_derivatives(self.model, &p, &lin, &sens)?;
        let tires = deflection_sensitivity(
            &lin,
            &sens,
            &inputs,
            &jac,
            &djac,
            &deflection,
            &motion.d_delays,
            &self.road_nodes,
        )?;
        Ok(Evaluation {
            values: x.to_vec(),
            weighted_rms: c.weighted_rms,
            tire_rms: self.pick(&tires.rms),
            gradient: Some(Gradient {
                weighted_rms: c.d_weighted_rms,
                tire_rms: self.pick(&tires.d_rms),
            }),
        })
    }

    /// The bounded contacts' entries of `all` (one per contact of the model).
    fn pick<T: Clone>(&self, all: &[T]) -> Vec<T> {
        self.bounded.iter().map(|&k| all[k].clone()).collect()
    }

    /// The sensitivities of the variables alone (none for `None`).
    fn restrict(
        &self,
        lin: &Linearization,
        all: Option<&Sensitivities>,
    ) -> Result<Sensitivities, OptimizeError> {
        let Some(all) = all else {
            return Ok(Sensitivities::none(lin.dof()));
        };
        let index: Vec<usize> = self
            .names
            .iter()
            .map(|n| all.params.iter().position(|a| a == n))
            .collect::<Option<Vec<usize>>>()
            .ok_or_else(|| AnalysisError::InvalidOption {
                option: "parameter",
                value: self.names.join(", "),
                expected: "parameters the sensitivities name",
            })?;
        Ok(Sensitivities {
            params: index.iter().map(|&k| all.params[k].clone()).collect(),
            range_scale: index.iter().map(|&k| all.range_scale[k]).collect(),
            equilibrium: all.equilibrium.select_columns(&index),
            mass: index.iter().map(|&k| all.mass[k].clone()).collect(),
            stiffness: index.iter().map(|&k| all.stiffness[k].clone()).collect(),
            damping: index.iter().map(|&k| all.damping[k].clone()).collect(),
            loops: all.loops.as_ref().map(|l| LoopSensitivities {
                jacobian: l.jacobian.clone(),
                lambda: l.lambda.clone(),
                multipliers: l.multipliers.select_columns(&index),
                jacobian_dp: index.iter().map(|&k| l.jacobian_dp[k].clone()).collect(),
            }),
        })
    }

    /// `dc/dx_i` of the output row and `dτ/dx_i` of the delays, by Richardson-extrapolated
    /// central differences of the point Jacobian along `(e_i, dq0/dx_i)`.
    fn motion(
        &self,
        p: &M::Params,
        lin: &Linearization,
        sens: &Sensitivities,
        points: &PointJacobian,
        point: usize,
        wheelbase: Option<(usize, usize)>,
    ) -> Result<OutputMotion, OptimizeError> {
        let n = lin.dof();
        let speed = self.options.objective.speed;
        let (mut d_output, mut d_delays) = (Vec::new(), Vec::new());
        for (k, name) in sens.params.iter().enumerate() {
            let v = p.get(name)?;
            // The row, then the wheelbase's signed distance.
            let at = |t: f64| -> Result<Vec<f64>, OptimizeError> {
                let mut pp = p.clone();
                pp.set(name, v + t)?;
                let q: Vec<f64> = (0..n)
                    .map(|i| lin.q0[i] + t * sens.equilibrium[(i, k)])
                    .collect();
                let j = PointJacobian::of(self.model, &pp, &q)?;
                let mut row: Vec<f64> = j.jacobian.row(2 * point + 1).iter().copied().collect();
                if let Some((f, r)) = wheelbase {
                    row.push(j.p0[2 * r] - j.p0[2 * f]);
                }
                Ok(row)
            };
            let central = |h: f64| -> Result<Vec<f64>, OptimizeError> {
                let (a, b) = (at(h)?, at(-h)?);
                Ok(a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect())
            };
            let h = step(v);
            let (coarse, fine) = (central(h)?, central(h / 2.0)?);
            let mut d: Vec<f64> = fine
                .iter()
                .zip(&coarse)
                .map(|(f, c)| (4.0 * f - c) / 3.0)
                .collect();
            let delays = match wheelbase {
                Some((f, r)) => {
                    let sign = (points.p0[2 * r] - points.p0[2 * f]).signum();
                    let dw = d.pop().unwrap_or(0.0);
                    vec![0.0, sign * dw / speed]
                }
                None => vec![0.0],
            };
            d_output.push(d);
            d_delays.push(delays);
        }
        Ok(OutputMotion { d_output, d_delays })
    }

    /// Minimizes `a_w` over the variables subject to the tire deflection bound (module docs).
    pub fn minimize(&self) -> Result<Optimum, OptimizeError> {
        let nv = self.names.len();
        let scale: Vec<f64> = self.bounds.iter().map(|(lo, hi)| hi - lo).collect();
        let to_x = |u: &[f64]| -> Vec<f64> {
            u.iter()
                .zip(&self.bounds)
                .zip(&scale)
                .map(|((u, (lo, _)), s)| lo + u * s)
                .collect()
        };
        let start = self.evaluate(&self.start, true)?;
        let f0 = start.weighted_rms;
        if f0.is_nan() || f0 <= 0.0 {
            return Err(AnalysisError::InvalidOption {
                option: "objective",
                value: format!("a_w = {f0} m/s² at the start"),
                expected: "a point that the road moves",
            }
            .into());
        }
        let bound = self.options.max_tire_deflection;
        let contacts = if bound.is_some() {
            self.contacts().len()
        } else {
            0
        };
        let cache: RefCell<Option<Evaluation>> = RefCell::new(None);
        let failure: RefCell<Option<OptimizeError>> = RefCell::new(None);
        let (iterations, evaluations) = (Cell::new(0usize), Cell::new(0usize));
        // The least largest σ_c met, its contact and design.
        let least: RefCell<Option<(f64, usize, Vec<f64>)>> = RefCell::new(None);
        let at = |u: &[f64], gradient: bool| -> Option<Evaluation> {
            if failure.borrow().is_some() {
                return None;
            }
            let x = to_x(u);
            if let Some(e) = cache.borrow().as_ref()
                && e.values == x
                && (e.gradient.is_some() || !gradient)
            {
                return Some(e.clone());
            }
            evaluations.set(evaluations.get() + 1);
            if gradient {
                iterations.set(iterations.get() + 1);
            }
            match self.evaluate(&x, gradient) {
                Ok(e) => {
                    if let Some((c, s)) = e
                        .tire_rms
                        .iter()
                        .enumerate()
                        .max_by(|a, b| a.1.total_cmp(b.1))
                    {
                        let mut l = least.borrow_mut();
                        if l.as_ref().is_none_or(|(v, _, _)| s < v) {
                            *l = Some((*s, c, x.clone()));
                        }
                    }
                    *cache.borrow_mut() = Some(e.clone());
                    Some(e)
                }
                Err(err) => {
                    *failure.borrow_mut() = Some(err);
                    None
                }
            }
        };
        let objective = |u: &[f64], g: Option<&mut [f64]>, _: &mut ()| -> f64 {
            let Some(e) = at(u, g.is_some()) else {
                return f64::NAN;
            };
            if let (Some(g), Some(d)) = (g, &e.gradient) {
                for i in 0..nv {
                    g[i] = d.weighted_rms[i] * scale[i] / f0;
                }
            }
            e.weighted_rms / f0
        };
        let bound_value = bound.unwrap_or(1.0);
        let constraints: Vec<_> = (0..contacts)
            .map(|c| {
                let at = &at;
                let scale = &scale;
                move |u: &[f64], g: Option<&mut [f64]>, _: &mut ()| -> f64 {
                    let Some(e) = at(u, g.is_some()) else {
                        return f64::NAN;
                    };
                    if let (Some(g), Some(d)) = (g, &e.gradient) {
                        for i in 0..nv {
                            g[i] = d.tire_rms[c][i] * scale[i] / bound_value;
                        }
                    }
                    e.tire_rms[c] / bound_value - 1.0
                }
            })
            .collect();
        let u0: Vec<f64> = self
            .start
            .iter()
            .zip(&self.bounds)
            .zip(&scale)
            .map(|((x, (lo, _)), s)| (x - lo) / s)
            .collect();
        let stop = slsqp::StopTols {
            ftol_rel: self.options.tolerance,
            ..slsqp::StopTols::default()
        };
        let unit = vec![(0.0, 1.0); nv];
        let result = slsqp::minimize(
            objective,
            &u0,
            &unit,
            &constraints,
            (),
            self.options.max_evaluations,
            Some(stop),
        );
        drop(constraints);
        if let Some(e) = failure.borrow_mut().take() {
            return Err(e);
        }
        let (status, u) = match result {
            Ok((s, u, _)) => (format!("{s:?}"), u),
            Err((s, u, _)) => match s {
                slsqp::FailStatus::RoundoffLimited => (format!("{s:?}"), u),
                _ => {
                    return Err(OptimizeError::Optimizer {
                        status: format!("{s:?}"),
                    });
                }
            },
        };
        let u: Vec<f64> = u.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let optimum = self.evaluate(&to_x(&u), true)?;
        if let Some(b) = bound {
            let worst = optimum.tire_rms.iter().fold(0.0f64, |a, s| a.max(*s));
            if worst > b * (1.0 + 1e-6) {
                let (least, c, x) = least.borrow_mut().take().unwrap_or((worst, 0, to_x(&u)));
                return Err(OptimizeError::Infeasible {
                    bound: b,
                    least,
                    contact: self.contacts()[c].clone(),
                    at: self.names.iter().cloned().zip(x).collect(),
                });
            }
        }
        let (active, multipliers, kkt_residual) = self.kkt(&u, &optimum, f0, &scale);
        let (p, lin) = self.linearize(&optimum.values)?;
        let points = PointJacobian::of(self.model, &p, lin.q0.as_slice())?;
        let (_, wheelbase) = self.point_indices(&points)?;
        let o = &self.options.objective;
        let delays = match wheelbase {
            Some((f, r)) => vec![0.0, (points.p0[2 * r] - points.p0[2 * f]).abs() / o.speed],
            None => vec![0.0],
        };
        let adaptive = comfort(
            &lin,
            &points,
            &ComfortOptions {
                point: o.point.clone(),
                road: o.road,
                speed: o.speed,
                delays,
                weighting: o.weighting,
                band: o.band,
                tolerance: 1e-9,
                samples: 2,
            },
        )?;
        Ok(Optimum {
            names: self.names.clone(),
            bounds: self.bounds.clone(),
            contacts: self.contacts().to_vec(),
            max_tire_deflection: bound,
            start,
            optimum,
            adaptive_weighted_rms: adaptive.weighted_rms,
            active,
            multipliers,
            kkt_residual,
            iterations: iterations.get(),
            evaluations: evaluations.get(),
            status,
            nodes: (
                self.comfort_nodes.frequencies.len(),
                self.road_nodes.frequencies.len(),
            ),
        })
    }

    /// The active set, the tire multipliers and the KKT residual at the scaled design `u`
    /// (module docs).
    fn kkt(
        &self,
        u: &[f64],
        e: &Evaluation,
        f0: f64,
        scale: &[f64],
    ) -> (Vec<Active>, Vec<f64>, f64) {
        let Some(d) = &e.gradient else {
            return (Vec::new(), Vec::new(), f64::NAN);
        };
        let nv = u.len();
        let grad_f: Vec<f64> = (0..nv).map(|i| d.weighted_rms[i] * scale[i] / f0).collect();
        let mut active = Vec::new();
        for (i, &ui) in u.iter().enumerate() {
            if ui <= 1e-8 {
                active.push(Active::Lower(i));
            } else if ui >= 1.0 - 1e-8 {
                active.push(Active::Upper(i));
            }
        }
        let mut tires = Vec::new();
        if let Some(b) = self.options.max_tire_deflection {
            for (c, s) in e.tire_rms.iter().enumerate() {
                if s / b - 1.0 >= -1e-6 {
                    tires.push(c);
                }
            }
        }
        let grad_g: Vec<Vec<f64>> = tires
            .iter()
            .map(|&c| {
                let b = self.options.max_tire_deflection.unwrap_or(1.0);
                (0..nv).map(|i| d.tire_rms[c][i] * scale[i] / b).collect()
            })
            .collect();
        let residual = |mu: &[f64], set: &[usize]| -> f64 {
            let r: Vec<f64> = (0..nv)
                .map(|i| {
                    grad_f[i]
                        + set
                            .iter()
                            .zip(mu)
                            .map(|(&j, m)| m * grad_g[j][i])
                            .sum::<f64>()
                })
                .collect();
            (0..nv)
                .map(|i| {
                    if active.contains(&Active::Lower(i)) {
                        (-r[i]).max(0.0)
                    } else if active.contains(&Active::Upper(i)) {
                        r[i].max(0.0)
                    } else {
                        r[i].abs()
                    }
                })
                .fold(0.0, f64::max)
        };
        let free: Vec<usize> = (0..nv)
            .filter(|i| {
                !active.contains(&Active::Lower(*i)) && !active.contains(&Active::Upper(*i))
            })
            .collect();
        let mut best = (residual(&[], &[]), Vec::new(), Vec::new());
        for mask in 1usize..(1 << tires.len().min(8)) {
            let set: Vec<usize> = (0..tires.len()).filter(|j| mask >> j & 1 == 1).collect();
            if free.is_empty() {
                break;
            }
            let a = DMatrix::from_fn(free.len(), set.len(), |r, c| grad_g[set[c]][free[r]]);
            let b = DVector::from_iterator(free.len(), free.iter().map(|&i| -grad_f[i]));
            let Ok(mu) = a.svd(true, true).solve(&b, 1e-14) else {
                continue;
            };
            let mu: Vec<f64> = mu.iter().copied().collect();
            if mu.iter().any(|m| *m < 0.0) {
                continue;
            }
            let r = residual(&mu, &set);
            if r < best.0 {
                best = (r, set, mu);
            }
        }
        let (kkt, set, mu) = best;
        let mut multipliers = vec![0.0; tires.len()];
        for (j, m) in set.iter().zip(mu) {
            multipliers[*j] = m;
        }
        active.extend(tires.iter().map(|&c| Active::TireDeflection(c)));
        (active, multipliers, kkt)
    }
}

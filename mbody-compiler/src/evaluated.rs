//! The evaluated model: every function of the table in `functions.rs` as an instruction tape
//! ([`crate::tape`]), evaluated at run time from the model text, with no Rust to compile. It
//! implements [`mbody_core::Model`], so every analysis, the study, the report and the page run
//! on it as on the generated code.
//!
//! It computes what the generated code computes, from the same graph outputs with the same
//! operations, so the two agree to rounding (`powi`, for one, may be expanded differently by the
//! optimizer of the generated code). Its [`ModelInfo`] is built from the same description of the
//! model as the generated code's (`info.rs`), and it owns it: dropping the model frees it.
//! Parameters are run-time values by name with the file's defaults ([`Params`]), SI units like
//! the generated code's. The slots live in a [`Scratch`] that the caller owns and reuses
//! ([`Model::scratch`]): its first use with a model sizes it, and then evaluation allocates
//! nothing.

use crate::compile::{check, parse, parse_in};
use crate::diag::Diagnostic;
use crate::equations::Equations;
use crate::functions::{Arg, Function};
use crate::info::Info;
use crate::loops;
use crate::lower::{self, Model as Lowered};
use crate::pchip::Knot;
use crate::tape::{Leaves, Tape, collect_constants};
use mbody_core::derivatives::ParameterDerivatives;
use mbody_core::table::TableRange;
use mbody_core::validate::ParamKind;
use mbody_core::{
    BodyInfo, Constraint, ConstraintKind, Drawing, EnergyTerm, LoopInfo, LoopKind, Model,
    ModelInfo, OpCount, ParamError, Parameters, PointInfo, SizeError, State, Symbol,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Parameter values of one evaluated model, by name; [`Model::params`] gives the file's.
///
/// They carry the model's parameter names, so that an evaluation with another model's
/// parameters is refused rather than read in the wrong order.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    names: Arc<[String]>,
    values: Vec<f64>,
}

impl Params {
    fn index(&self, name: &str) -> Result<usize, ParamError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ParamError::Unknown {
                name: name.to_string(),
                valid: self.names.to_vec(),
            })
    }
}

impl Parameters for Params {
    fn values(&self) -> Vec<f64> {
        self.values.clone()
    }

    fn get(&self, name: &str) -> Result<f64, ParamError> {
        Ok(self.values[self.index(name)?])
    }

    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let k = self.index(name)?;
        if !value.is_finite() {
            return Err(ParamError::NotFinite {
                name: name.to_string(),
                value,
            });
        }
        self.values[k] = value;
        Ok(())
    }
}

/// The `argument` of the [`SizeError`] for parameters of a model with other parameter names.
pub const FOREIGN_PARAMS: &str = "p (the parameters of a model with other parameter names)";

/// The slots of evaluations, owned by the caller and reused; `Scratch::default()` fits any model
/// (it is sized and filled on first use with a model, and again if used with another).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    model: u64,
    slots: Vec<f64>,
}

/// Distinguishes models, so that a [`Scratch`] knows whose constants it holds. 0 is no model.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A compiled model evaluated at run time.
#[derive(Debug, Clone)]
pub struct EvaluatedModel {
    id: u64,
    info: ModelInfo,
    param_names: Arc<[String]>,
    leaves: Leaves,
    /// One tape per function, in the order of [`Function::ALL`].
    tapes: Vec<Tape>,
    slots: usize,
    /// The knots of the model's tables.
    tables: Arc<[Vec<Knot>]>,
    /// The arguments of the table laws, and their measured ranges.
    table_tape: Tape,
    table_ranges: Vec<TableRange>,
}

/// The arguments of [`Model::table_arguments`].
const TABLE_ARGS: &[Arg] = &[Arg::T, Arg::Q, Arg::Qd, Arg::U, Arg::Ud];

/// The description of `info.rs` as the `ModelInfo` that the analyses read.
fn model_info(info: Info) -> ModelInfo {
    let symbols = |list: Vec<crate::info::Symbol>| -> Vec<Symbol> {
        list.into_iter()
            .map(|s| Symbol {
                name: s.name,
                unit: s.unit,
                si_unit: s.si_unit,
                doc: s.doc,
                default: s.default,
                range: s.range,
            })
            .collect()
    };
    ModelInfo {
        name: info.name,
        description: info.description,
        source: info.source,
        params: symbols(info.params),
        coordinates: symbols(info.coordinates),
        inputs: symbols(info.inputs),
        bodies: info
            .bodies
            .into_iter()
            .map(|b| BodyInfo {
                name: b.name,
                centre: b.centre,
                own_coordinates: b.own_coordinates,
                angle_coordinate: b.angle_coordinate,
            })
            .collect(),
        constraints: info
            .constraints
            .into_iter()
            .map(|c| Constraint {
                body: c.body,
                kind: match c.kind {
                    lower::ConstraintKind::Pin => ConstraintKind::Pin,
                    lower::ConstraintKind::Slider => ConstraintKind::Slider,
                    lower::ConstraintKind::Rolling => ConstraintKind::Rolling,
                    lower::ConstraintKind::Free | lower::ConstraintKind::Explicit => {
                        ConstraintKind::Explicit
                    }
                },
                count: c.count,
                description: c.description,
            })
            .collect(),
        points: info
            .points
            .into_iter()
            .map(|p| PointInfo {
                name: p.name,
                body: p.body,
            })
            .collect(),
        drawings: info
            .drawings
            .into_iter()
            .map(|d| match d {
                lower::Drawing::Line(ix) => Drawing::Line(ix),
                lower::Drawing::Circle {
                    centre,
                    radius_param,
                    body,
                } => Drawing::Circle {
                    centre,
                    radius_param,
                    body,
                },
            })
            .collect(),
        contacts: info.contacts,
        energy_terms: info
            .energy_terms
            .into_iter()
            .map(|t| EnergyTerm {
                kind: t.kind.to_string(),
                element: t.element,
                formula: t.formula,
            })
            .collect(),
        op_counts: info
            .op_counts
            .into_iter()
            .map(|(function, operations)| OpCount {
                function: function.to_string(),
                operations,
            })
            .collect(),
        loops: info
            .loops
            .into_iter()
            .map(|l| LoopInfo {
                name: l.name,
                kind: match l.kind {
                    loops::Kind::Pin => LoopKind::Pin,
                    loops::Kind::Slider => LoopKind::Slider,
                    loops::Kind::Constraint => LoopKind::Constraint,
                },
                bodies: l.bodies,
                first: l.first,
                equations: l.equations,
            })
            .collect(),
        independent_constraints: info.independent_constraints,
        param_kinds: info
            .param_kinds
            .into_iter()
            .map(|k| {
                k.map(|q| match q {
                    lower::Quantity::Mass => ParamKind::Mass,
                    lower::Quantity::Inertia => ParamKind::Inertia,
                    lower::Quantity::Stiffness => ParamKind::Stiffness,
                    lower::Quantity::Damping => ParamKind::Damping,
                })
            })
            .collect(),
    }
}

impl EvaluatedModel {
    /// Compiles model text into tapes: [`parse`], [`check`], then one tape per function. Errors
    /// are the compiler's located diagnostics, as `mbody::model!` shows them. The model's
    /// [`ModelInfo::source`] is `<inline>`, as for `mbody::model!` on text; see
    /// [`EvaluatedModel::with_source`].
    pub fn compile(text: &str) -> Result<EvaluatedModel, Vec<Diagnostic>> {
        let syntax = parse(text)?;
        Ok(check(text, &syntax)?.evaluated())
    }

    /// [`EvaluatedModel::compile`] for the text of a model file in `dir`, from which its
    /// tables' files are read.
    pub fn compile_in(
        text: &str,
        dir: &std::path::Path,
    ) -> Result<EvaluatedModel, Vec<Diagnostic>> {
        let syntax = parse_in(text, dir)?;
        Ok(check(text, &syntax)?.evaluated())
    }

    pub(crate) fn new(m: &Lowered, eq: &Equations) -> EvaluatedModel {
        let mut leaves = Leaves::new(
            m.params.len(),
            m.coords.len(),
            m.inputs.len(),
            m.loops.phi.len(),
        );
        let table_args: Vec<_> = m.table_uses.iter().map(|u| u.argument).collect();
        for f in Function::ALL {
            collect_constants(&m.graph, f.outputs(eq), &mut leaves);
        }
        collect_constants(&m.graph, &table_args, &mut leaves);
        let tapes: Vec<Tape> = Function::ALL
            .iter()
            .map(|f| Tape::build(&m.graph, f.outputs(eq), f.args(), &mut leaves))
            .collect();
        let table_tape = Tape::build(&m.graph, &table_args, TABLE_ARGS, &mut leaves);
        let slots = tapes
            .iter()
            .chain([&table_tape])
            .map(Tape::slots)
            .max()
            .unwrap_or(0)
            .max(leaves.len());
        let table_ranges = m
            .table_uses
            .iter()
            .map(|u| TableRange {
                table: u.table.clone(),
                element: u.element.clone(),
                min: u.range.0,
                max: u.range.1,
                unit: u.unit.clone(),
            })
            .collect();
        let info = Info::new(m, "<inline>", |f| tapes[f as usize].operations());
        EvaluatedModel {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            info: model_info(info),
            param_names: m.params.iter().map(|p| p.name.clone()).collect(),
            leaves,
            tapes,
            slots,
            tables: m.graph.tables().into(),
            table_tape,
            table_ranges,
        }
    }

    /// The model with [`ModelInfo::source`] set to `source` (the model file as the user names
    /// it, say).
    pub fn with_source(mut self, source: &str) -> EvaluatedModel {
        self.info.source = source.to_string();
        self
    }

    /// Length of the output of a function (1 for a scalar).
    pub fn output_len(&self, f: Function) -> usize {
        self.tapes[f as usize].len()
    }

    /// Number of operations of a function's tape: the count the generated code reports.
    pub fn operations(&self, f: Function) -> usize {
        self.tapes[f as usize].operations()
    }

    /// Evaluates `f` at `s` into `out` (length [`EvaluatedModel::output_len`]), reading the
    /// fields of `s` that `f` takes ([`Function::args`]), and the multipliers `lambda` if it
    /// takes them (empty otherwise), and checking their lengths and that of `out`. Parameters
    /// of a model with other parameter names are refused with the argument [`FOREIGN_PARAMS`].
    pub fn eval(
        &self,
        f: Function,
        p: &Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        self.run(
            &self.tapes[f as usize],
            f.args(),
            p,
            s,
            lambda,
            scratch,
            out,
        )
    }

    /// Runs `tape`, which reads `args`, at `s` into `out`, checking the lengths as
    /// [`EvaluatedModel::eval`] says.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        tape: &Tape,
        args: &[Arg],
        p: &Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let (n, m) = (self.info.coordinates.len(), self.info.inputs.len());
        for &a in args {
            let (found, expected) = match a {
                Arg::T => continue,
                Arg::Q => (s.q.len(), n),
                Arg::Qd => (s.qd.len(), n),
                Arg::U => (s.u.len(), m),
                Arg::Ud => (s.ud.len(), m),
                Arg::Lambda => (lambda.len(), self.leaves.equations),
            };
            if found != expected {
                return Err(SizeError {
                    argument: a.name(),
                    expected,
                    found,
                });
            }
        }
        if out.len() != tape.len() {
            return Err(SizeError {
                argument: "out",
                expected: tape.len(),
                found: out.len(),
            });
        }
        if !Arc::ptr_eq(&p.names, &self.param_names) && p.names != self.param_names {
            return Err(SizeError {
                argument: FOREIGN_PARAMS,
                expected: self.param_names.len(),
                found: p.values.len(),
            });
        }
        if scratch.model != self.id {
            scratch.slots.clear();
            scratch.slots.resize(self.slots, 0.0);
            self.leaves.write_constants(&mut scratch.slots);
            scratch.model = self.id;
        }
        let slots = &mut scratch.slots;
        slots[..p.values.len()].copy_from_slice(&p.values);
        for &a in args {
            let start = self.leaves.start(a);
            let v = match a {
                Arg::T => {
                    slots[start] = s.t;
                    continue;
                }
                Arg::Q => s.q,
                Arg::Qd => s.qd,
                Arg::U => s.u,
                Arg::Ud => s.ud,
                Arg::Lambda => lambda,
            };
            slots[start..start + v.len()].copy_from_slice(v);
        }
        tape.run(slots, &self.tables, out);
        Ok(())
    }

    /// Evaluates a scalar function (an energy or the dissipation function).
    pub fn eval_scalar(
        &self,
        f: Function,
        p: &Params,
        s: &State,
        scratch: &mut Scratch,
    ) -> Result<f64, SizeError> {
        let mut out = [0.0];
        self.eval(f, p, s, &[], scratch, &mut out)?;
        Ok(out[0])
    }
}

/// One array function of [`Model`] as an evaluation of its tape.
macro_rules! array {
    ($($name:ident => $f:ident),* $(,)?) => {$(
        fn $name(
            &self,
            p: &Params,
            s: &State,
            scratch: &mut Scratch,
            out: &mut [f64],
        ) -> Result<(), SizeError> {
            self.eval(Function::$f, p, s, &[], scratch, out)
        }
    )*};
}

/// One scalar function of [`Model`] as an evaluation of its tape.
macro_rules! scalar {
    ($($name:ident => $f:ident),* $(,)?) => {$(
        fn $name(&self, p: &Params, s: &State, scratch: &mut Scratch) -> Result<f64, SizeError> {
            self.eval_scalar(Function::$f, p, s, scratch)
        }
    )*};
}

impl Model for EvaluatedModel {
    type Params = Params;
    type Scratch = Scratch;

    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn table_ranges(&self) -> Vec<TableRange> {
        self.table_ranges.clone()
    }

    fn table_arguments(
        &self,
        p: &Params,
        s: &State,
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        self.run(&self.table_tape, TABLE_ARGS, p, s, &[], scratch, out)
    }

    fn params(&self) -> Params {
        Params {
            names: self.param_names.clone(),
            values: self.info.params.iter().map(|p| p.default).collect(),
        }
    }

    fn scratch(&self) -> Scratch {
        Scratch::default()
    }

    array! {
        mass_matrix => MassMatrix,
        forces => Forces,
        static_forces => StaticForces,
        forces_dq => ForcesDq,
        forces_dqd => ForcesDqd,
        forces_du => ForcesDu,
        forces_dud => ForcesDud,
        linear_damping => LinearDamping,
        linear_forces_dud => LinearForcesDud,
        stiffness => Stiffness,
        points => Points,
        contact_deflections => ContactDeflections,
        contact_deflections_dq => ContactDeflectionsDq,
        contact_deflections_du => ContactDeflectionsDu,
        contact_laws => ContactLaws,
        constraints => Constraints,
        constraint_jacobian => ConstraintJacobian,
        velocity_product => VelocityProduct,
    }

    fn geometric_stiffness(
        &self,
        p: &Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        self.eval(Function::GeometricStiffness, p, s, lambda, scratch, out)
    }

    scalar! {
        kinetic_energy => KineticEnergy,
        potential_energy => PotentialEnergy,
        dissipation => Dissipation,
    }
}

impl ParameterDerivatives for EvaluatedModel {
    array! {
        mass_matrix_dp => MassMatrixDp,
        static_forces_dp => StaticForcesDp,
        stiffness_dp => StiffnessDp,
        damping_dp => DampingDp,
        mass_matrix_rate => MassMatrixRate,
        stiffness_rate => StiffnessRate,
        damping_rate => DampingRate,
        constraints_dp => ConstraintsDp,
        constraint_jacobian_dp => ConstraintJacobianDp,
        constraint_jacobian_rate => ConstraintJacobianRate,
    }

    fn geometric_stiffness_dp(
        &self,
        p: &Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        self.eval(Function::GeometricStiffnessDp, p, s, lambda, scratch, out)
    }

    fn geometric_stiffness_rate(
        &self,
        p: &Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        self.eval(Function::GeometricStiffnessRate, p, s, lambda, scratch, out)
    }
}

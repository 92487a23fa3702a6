//! The evaluated model: every function of the table in `functions.rs` as an instruction tape
//! ([`crate::tape`]), evaluated at run time from the model text, with no Rust to compile.
//!
//! It computes what the generated code computes, from the same graph outputs with the same
//! operations, so the two agree to rounding (`powi`, for one, may be expanded differently by the
//! optimizer of the generated code). Parameters are run-time values by name with the file's
//! defaults ([`Params`]), SI units like the generated code's. The slots live in a [`Scratch`] that
//! the caller owns and reuses: its first use with a model sizes it, and then evaluation allocates
//! nothing.

use crate::compile::{check, parse};
use crate::diag::Diagnostic;
use crate::equations::Equations;
use crate::functions::{Arg, Function};
use crate::lower::{Model, Symbol};
use crate::tape::{Leaves, Tape, collect_constants};
use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// A parameter, coordinate or input of a model: name, unit as written, doc, and the file's value in
/// SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name in the model file.
    pub name: String,
    /// Unit as written in the model file.
    pub unit: String,
    /// The doc string.
    pub doc: String,
    /// The model file's value, SI.
    pub default: f64,
}

impl From<&Symbol> for Variable {
    fn from(s: &Symbol) -> Self {
        Variable {
            name: s.name.clone(),
            unit: s.unit.clone(),
            doc: s.doc.clone(),
            default: s.default,
        }
    }
}

/// Parameter values of one evaluated model, by name; [`EvaluatedModel::params`] gives the file's.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    names: Arc<[String]>,
    values: Vec<f64>,
}

/// A parameter name or value that cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// No parameter of that name; `valid` lists the model's.
    Unknown {
        /// The name asked for.
        name: String,
        /// The model's parameter names.
        valid: Vec<String>,
    },
    /// A parameter value must be finite.
    NotFinite {
        /// The parameter.
        name: String,
        /// The value refused.
        value: f64,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Unknown { name, valid } => write!(
                f,
                "no parameter `{name}`; the model's parameters are {}",
                valid.join(", ")
            ),
            ParamError::NotFinite { name, value } => {
                write!(f, "parameter `{name}` must be finite, not {value}")
            }
        }
    }
}

impl std::error::Error for ParamError {}

impl Params {
    /// The values in the order of [`EvaluatedModel::param_info`].
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    fn index(&self, name: &str) -> Result<usize, ParamError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ParamError::Unknown {
                name: name.to_string(),
                valid: self.names.to_vec(),
            })
    }

    /// The value of a parameter.
    pub fn get(&self, name: &str) -> Result<f64, ParamError> {
        Ok(self.values[self.index(name)?])
    }

    /// Sets a parameter to a finite value.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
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

/// The variables of one evaluation. A function reads only the arguments of its layout
/// ([`Function::args`]); the others may be left empty.
#[derive(Debug, Clone, Copy, Default)]
pub struct State<'a> {
    /// Time (s).
    pub t: f64,
    /// Coordinates, length `n`.
    pub q: &'a [f64],
    /// Coordinate rates, length `n`.
    pub qd: &'a [f64],
    /// Inputs, length `m`.
    pub u: &'a [f64],
    /// Input rates, length `m`.
    pub ud: &'a [f64],
}

/// An evaluation that cannot run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EvalError {
    /// A slice has the wrong length.
    Size {
        /// Which argument (`q`, `qd`, `u`, `ud`, `out`).
        argument: &'static str,
        /// The length the function needs.
        expected: usize,
        /// The length it was given.
        found: usize,
    },
    /// The parameters belong to a model with other parameter names.
    ForeignParams,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Size {
                argument,
                expected,
                found,
            } => write!(
                f,
                "argument `{argument}` has length {found}, the model needs {expected}"
            ),
            EvalError::ForeignParams => write!(
                f,
                "the parameters belong to another model; take them from this model's `params()`"
            ),
        }
    }
}

impl std::error::Error for EvalError {}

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
    name: String,
    description: String,
    params: Vec<Variable>,
    param_names: Arc<[String]>,
    coordinates: Vec<Variable>,
    inputs: Vec<Variable>,
    points: Vec<String>,
    contacts: Vec<String>,
    leaves: Leaves,
    /// One tape per function, in the order of [`Function::ALL`].
    tapes: Vec<Tape>,
    slots: usize,
}

impl EvaluatedModel {
    /// Compiles model text into tapes: [`parse`], [`check`], then one tape per function. Errors
    /// are the compiler's located diagnostics, as `mbody::model!` shows them.
    pub fn compile(text: &str) -> Result<EvaluatedModel, Vec<Diagnostic>> {
        let syntax = parse(text)?;
        Ok(check(text, &syntax)?.evaluated())
    }

    pub(crate) fn new(m: &Model, eq: &Equations) -> EvaluatedModel {
        let mut leaves = Leaves::new(m.params.len(), m.coords.len(), m.inputs.len());
        for f in Function::ALL {
            collect_constants(&m.graph, f.outputs(eq), &mut leaves);
        }
        let tapes: Vec<Tape> = Function::ALL
            .iter()
            .map(|f| Tape::build(&m.graph, f.outputs(eq), f.args(), &mut leaves))
            .collect();
        let slots = tapes
            .iter()
            .map(Tape::slots)
            .max()
            .unwrap_or(0)
            .max(leaves.len());
        EvaluatedModel {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            name: m.name.clone(),
            description: m.description.clone(),
            params: m.params.iter().map(Variable::from).collect(),
            param_names: m.params.iter().map(|p| p.name.clone()).collect(),
            coordinates: m.coords.iter().map(Variable::from).collect(),
            inputs: m.inputs.iter().map(Variable::from).collect(),
            points: m.points().into_iter().map(|p| p.0).collect(),
            contacts: m.contacts.clone(),
            leaves,
            tapes,
            slots,
        }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model's description.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The parameters, in the order of [`Params::values`].
    pub fn param_info(&self) -> &[Variable] {
        &self.params
    }

    /// The coordinates `q`.
    pub fn coordinates(&self) -> &[Variable] {
        &self.coordinates
    }

    /// The inputs `u`.
    pub fn inputs(&self) -> &[Variable] {
        &self.inputs
    }

    /// Names of the points whose positions [`Function::Points`] writes.
    pub fn points(&self) -> &[String] {
        &self.points
    }

    /// Names of the unilateral contacts, in the order of [`Function::ContactDeflections`].
    pub fn contacts(&self) -> &[String] {
        &self.contacts
    }

    /// The model file's parameter values.
    pub fn params(&self) -> Params {
        Params {
            names: self.param_names.clone(),
            values: self.params.iter().map(|p| p.default).collect(),
        }
    }

    /// Length of the output of a function (1 for a scalar).
    pub fn output_len(&self, f: Function) -> usize {
        self.tapes[f as usize].len()
    }

    /// Number of operations of a function's tape: the count the generated code reports.
    pub fn operations(&self, f: Function) -> usize {
        self.tapes[f as usize].operations()
    }

    /// Evaluates `f` at `state` into `out` (length [`EvaluatedModel::output_len`]).
    pub fn eval(
        &self,
        f: Function,
        p: &Params,
        state: &State,
        scratch: &mut Scratch,
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        let tape = &self.tapes[f as usize];
        let (n, m) = (self.coordinates.len(), self.inputs.len());
        for &a in f.args() {
            let (found, expected) = match a {
                Arg::T => continue,
                Arg::Q => (state.q.len(), n),
                Arg::Qd => (state.qd.len(), n),
                Arg::U => (state.u.len(), m),
                Arg::Ud => (state.ud.len(), m),
            };
            if found != expected {
                return Err(EvalError::Size {
                    argument: a.name(),
                    expected,
                    found,
                });
            }
        }
        if out.len() != tape.len() {
            return Err(EvalError::Size {
                argument: "out",
                expected: tape.len(),
                found: out.len(),
            });
        }
        if !Arc::ptr_eq(&p.names, &self.param_names) && p.names != self.param_names {
            return Err(EvalError::ForeignParams);
        }
        if scratch.model != self.id {
            scratch.slots.clear();
            scratch.slots.resize(self.slots, 0.0);
            self.leaves.write_constants(&mut scratch.slots);
            scratch.model = self.id;
        }
        let slots = &mut scratch.slots;
        slots[..p.values.len()].copy_from_slice(&p.values);
        for &a in f.args() {
            let start = self.leaves.start(a);
            let v = match a {
                Arg::T => {
                    slots[start] = state.t;
                    continue;
                }
                Arg::Q => state.q,
                Arg::Qd => state.qd,
                Arg::U => state.u,
                Arg::Ud => state.ud,
            };
            slots[start..start + v.len()].copy_from_slice(v);
        }
        tape.run(slots, out);
        Ok(())
    }

    /// Evaluates a scalar function (an energy or the dissipation function).
    pub fn eval_scalar(
        &self,
        f: Function,
        p: &Params,
        state: &State,
        scratch: &mut Scratch,
    ) -> Result<f64, EvalError> {
        let mut out = [0.0];
        self.eval(f, p, state, scratch, &mut out)?;
        Ok(out[0])
    }
}

//! The mbody runtime: the [`Model`] trait that compiled models implement, and the analyses that
//! answer ride-dynamics questions about any model.
#![warn(missing_docs)]

mod model;

pub use model::{
    BodyInfo, Constraint, ConstraintKind, Drawing, EnergyTerm, Model, ModelInfo, OpCount,
    ParamError, Parameters, PointInfo, SizeError, Symbol, check_len,
};

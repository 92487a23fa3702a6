//! Whether a parameter set describes a physical model, checked before any study uses it.
//!
//! [`validate_parameters`] asks, in this order:
//! 1. every parameter value is finite ([`check_parameters`]);
//! 2. every value lies in its parameter's declared range ([`Symbol::range`](crate::Symbol::range),
//!    `in [lo, hi]` in the model file, bounds included), and every mass and every moment of
//!    inertia is positive: a parameter whose SI unit is `kg` is a
//!    mass, one in `kg m^2` a moment of inertia (the compiler checks that a body's `mass` is in kg
//!    and its `inertia` in kg m², so these are the parameters bodies are built from). A zero or
//!    negative mass is refused even where another body keeps `M` positive definite: a body
//!    without mass has no `q̈` of its own. Where the compiler knows from a parameter's use what
//!    it is ([`ModelInfo::param_kinds`](crate::ModelInfo::param_kinds), [`ParamKind`]), the
//!    physics fixes its sign: a body's mass or inertia is positive, the stiffness of a spring
//!    (or a contact's stiffness coefficient) and a damping coefficient are not negative
//!    ([`check_parameter`]);
//! 3. the mass matrix `M(q_ref)` at the reference coordinates
//!    ([`Symbol::default`](crate::Symbol::default)) is symmetric positive definite, so
//!    `M q̈ = Q` has one `q̈`.
//!
//! Each failure is a typed [`AnalysisError`] that names the parameter (or the coordinate
//! direction of `M` that has no mass) and says what would be right. The command line and the
//! page run the same check, so a value one refuses the other refuses too.

use crate::error::AnalysisError;
use crate::evaluate::{self, check_parameters, coordinate_names};
use crate::model::{Model, ModelInfo, Parameters, Symbol};

/// What a parameter is, where its use in the model fixes its sign: the compiler knows it from
/// the parameter's units and where the model uses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    /// A body's `mass`: positive.
    Mass,
    /// A body's `inertia`: positive.
    Inertia,
    /// The stiffness of a spring, torsion spring or ring, or a coefficient of a contact's force
    /// with the dimension of force per deflection^k: not negative.
    Stiffness,
    /// A damper's coefficient, or a coefficient of a contact's force with the dimension of
    /// force per deflection rate: not negative.
    Damping,
}

impl ParamKind {
    /// Whether `value` is one this kind of parameter can take.
    pub fn allows(self, value: f64) -> bool {
        match self {
            ParamKind::Mass | ParamKind::Inertia => value > 0.0,
            ParamKind::Stiffness | ParamKind::Damping => value >= 0.0,
        }
    }

    /// What it is and what it must be, as a sentence: `a stiffness must not be negative`.
    pub fn requirement(self) -> &'static str {
        match self {
            ParamKind::Mass => "a mass must be positive (greater than 0)",
            ParamKind::Inertia => "a moment of inertia must be positive (greater than 0)",
            ParamKind::Stiffness => "a stiffness must not be negative (0 or more)",
            ParamKind::Damping => "a damping coefficient must not be negative (0 or more)",
        }
    }
}

/// What a parameter of this SI unit must satisfy beyond being finite, or `None`.
pub fn requirement(si_unit: &str) -> Option<&'static str> {
    match si_unit.trim() {
        "kg" => Some("a mass must be positive (greater than 0)"),
        "kg m^2" => Some("a moment of inertia must be positive (greater than 0)"),
        _ => None,
    }
}

/// Checks one value of the parameter `sym` against its declared range and its SI unit (step 2
/// of the module docs).
pub fn check_value(sym: &Symbol, value: f64) -> Result<(), AnalysisError> {
    if let Some((lo, hi)) = sym.range
        && !(lo..=hi).contains(&value)
    {
        return Err(AnalysisError::OutOfRange {
            name: sym.name.clone(),
            value,
            unit: sym.si_unit.trim().to_string(),
            range: (lo, hi),
        });
    }
    match requirement(&sym.si_unit) {
        Some(requirement) if value <= 0.0 => Err(AnalysisError::NonPhysicalParameter {
            name: sym.name.clone(),
            value,
            unit: sym.si_unit.trim().to_string(),
            requirement,
        }),
        _ => Ok(()),
    }
}

/// Checks value `value` of parameter number `k` of `info`: [`check_value`], then the sign
/// rule of what the parameter is ([`ModelInfo::param_kind`]). A `k` past the parameters is an
/// [`AnalysisError::Size`].
pub fn check_parameter(info: &ModelInfo, k: usize, value: f64) -> Result<(), AnalysisError> {
    let sym = info.params.get(k).ok_or(crate::model::SizeError {
        argument: "p",
        expected: info.params.len(),
        found: k + 1,
    })?;
    check_value(sym, value)?;
    match info.param_kind(k) {
        Some(kind) if !kind.allows(value) => Err(AnalysisError::NonPhysicalParameter {
            name: sym.name.clone(),
            value,
            unit: sym.si_unit.trim().to_string(),
            requirement: kind.requirement(),
        }),
        _ => Ok(()),
    }
}

/// Checks that `p` describes a physical model (see the module docs).
pub fn validate_parameters<M: Model>(model: &M, p: &M::Params) -> Result<(), AnalysisError> {
    check_parameters(model, p)?;
    let info = model.info();
    for (k, v) in p.values().into_iter().enumerate() {
        check_parameter(info, k, v)?;
    }
    let q: Vec<f64> = info.coordinates.iter().map(|c| c.default).collect();
    let mass = evaluate::mass_matrix(model, p, &q, &mut model.scratch())?;
    crate::eigen::mass_cholesky(&mass, &coordinate_names(model))?;
    Ok(())
}

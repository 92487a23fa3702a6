//! The contact deflections and their Jacobians at a configuration, as the compiler generates
//! them.
//!
//! A unilateral contact's deflection `δ(t, q, u)` (positive in contact) is linearized about
//! `(q0, u0)` as
//!
//! ```text
//! δ(q0 + δq, u0 + δu) ≈ δ(q0, u0) + D_q δq + D_u δu,   D_q = ∂δ/∂q,   D_u = ∂δ/∂u
//! ```
//!
//! with `D_q` (`contacts x n`) and `D_u` (`contacts x m`) the model's exact derivatives
//! ([`Model::contact_deflections_dq`], [`Model::contact_deflections_du`]), differentiated on
//! the same expression graph as the deflections themselves. A deflection reads no rates, so
//! its rate is `δ̇ = D_q q̇ + D_u u̇` and the deviation of a linear response per unit road
//! height is `D_q X(ω) + D_u U(ω)`.

use nalgebra::DMatrix;

use crate::error::AnalysisError;
use crate::evaluate::{check_parameters, check_vector, coordinate_names, input_names};
use crate::model::{Model, State};

/// The contact deflections at a configuration and their Jacobians.
#[derive(Debug, Clone, PartialEq)]
pub struct DeflectionJacobians {
    /// The contact names ([`crate::ModelInfo::contacts`]), in the order of the rows.
    pub contacts: Vec<String>,
    /// The deflections `δ(q0, u0)` (m, positive in contact).
    pub deflections: Vec<f64>,
    /// `D_q = ∂δ/∂q`, `contacts x n`.
    pub dq: DMatrix<f64>,
    /// `D_u = ∂δ/∂u`, `contacts x m`.
    pub du: DMatrix<f64>,
}

/// Checks that every entry of a model output is finite.
fn finite(what: &'static str, contacts: &[String], v: &[f64]) -> Result<(), AnalysisError> {
    let rows = contacts.len().max(1);
    match v.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(AnalysisError::NotFinite {
            what,
            name: format!(
                "{} (column {})",
                contacts.get(k % rows).map_or("?", String::as_str),
                k / rows
            ),
            index: k,
            value: v[k],
        }),
        None => Ok(()),
    }
}

/// The deflections and their Jacobians `D_q`, `D_u` at `(q, u)` (`t = 0`), for the
/// tire-deflection transfer `D_q X(ω) + D_u U(ω)`. `q` and `u` are checked against the model's
/// coordinates and inputs, and every value the model returns must be finite.
pub fn deflection_jacobians<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    u: &[f64],
) -> Result<DeflectionJacobians, AnalysisError> {
    check_parameters(model, p)?;
    check_vector("q", "coordinate", &coordinate_names(model), q)?;
    check_vector("u", "input", &input_names(model), u)?;
    let info = model.info();
    let contacts = info.contacts.clone();
    let (c, n, m) = (contacts.len(), q.len(), u.len());
    let s = State::at_rest(0.0, q, u);
    let mut scratch = model.scratch();
    let mut deflections = vec![0.0; c];
    model.contact_deflections(p, &s, &mut scratch, &mut deflections)?;
    finite("contact deflection", &contacts, &deflections)?;
    let mut dq = vec![0.0; c * n];
    model.contact_deflections_dq(p, &s, &mut scratch, &mut dq)?;
    finite("deflection Jacobian D_q entry", &contacts, &dq)?;
    let mut du = vec![0.0; c * m];
    model.contact_deflections_du(p, &s, &mut scratch, &mut du)?;
    finite("deflection Jacobian D_u entry", &contacts, &du)?;
    Ok(DeflectionJacobians {
        contacts,
        deflections,
        dq: DMatrix::from_vec(c, n, dq),
        du: DMatrix::from_vec(c, m, du),
    })
}

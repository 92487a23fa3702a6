//! Checked evaluation of a [`Model`] into nalgebra matrices.
//!
//! Each function allocates the output for the model's sizes (`n` coordinates from
//! [`ModelInfo::dof`](crate::ModelInfo::dof), `m` inputs), calls the model's function with the
//! caller's scratch buffers, and checks that every entry of the result is finite. Matrices come back as `DMatrix` (the model
//! writes them column-major, which is nalgebra's storage order). The argument checks
//! ([`check_parameters`], [`check_vector`]) are what the analyses run first.

use nalgebra::{DMatrix, DVector};

use crate::error::AnalysisError;
use crate::model::{Model, Parameters, State, Symbol, check_len};

/// Checks that every parameter value of `p` is finite.
pub fn check_parameters<M: Model>(model: &M, p: &M::Params) -> Result<(), AnalysisError> {
    let names = &model.info().params;
    for (i, v) in p.values().into_iter().enumerate() {
        if !v.is_finite() {
            return Err(AnalysisError::NotFinite {
                what: "parameter",
                name: names
                    .get(i)
                    .map_or_else(|| format!("#{i}"), |s| s.name.clone()),
                index: i,
                value: v,
            });
        }
    }
    Ok(())
}

/// Checks the length of `values` against `names` and that every value is finite.
///
/// `argument` names the vector in a [`SizeError`](crate::SizeError), `what` names its entries
/// in [`AnalysisError::NotFinite`].
pub fn check_vector(
    argument: &'static str,
    what: &'static str,
    names: &[String],
    values: &[f64],
) -> Result<(), AnalysisError> {
    check_len(argument, values.len(), names.len())?;
    for (i, (&v, name)) in values.iter().zip(names).enumerate() {
        if !v.is_finite() {
            return Err(AnalysisError::NotFinite {
                what,
                name: name.clone(),
                index: i,
                value: v,
            });
        }
    }
    Ok(())
}

/// The coordinate names of a model, in declaration order.
pub fn coordinate_names<M: Model>(model: &M) -> Vec<String> {
    model.info().coordinate_names()
}

/// The input names of a model, in declaration order.
pub fn input_names<M: Model>(model: &M) -> Vec<String> {
    model.info().input_names()
}

/// The name of entry `i` of `symbols`, `?` past the end.
fn name_of(symbols: &[Symbol], i: usize) -> &str {
    symbols.get(i).map_or("?", |s| s.name.as_str())
}

/// Checks that every entry of a model's vector output is finite; `symbols` name the entries.
fn finite_vector(
    what: &'static str,
    symbols: &[Symbol],
    values: Vec<f64>,
) -> Result<DVector<f64>, AnalysisError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(AnalysisError::NotFinite {
            what,
            name: name_of(symbols, i).to_string(),
            index: i,
            value: values[i],
        }),
        None => Ok(DVector::from_vec(values)),
    }
}

fn finite_matrix(
    what: &'static str,
    symbol: &str,
    rows: &[Symbol],
    cols: &[Symbol],
    m: DMatrix<f64>,
) -> Result<DMatrix<f64>, AnalysisError> {
    let r = m.nrows();
    for (k, &v) in m.as_slice().iter().enumerate() {
        if !v.is_finite() {
            let (i, j) = (k % r.max(1), k / r.max(1));
            let (ri, cj) = (name_of(rows, i), name_of(cols, j));
            return Err(AnalysisError::NotFinite {
                what,
                name: format!("{symbol}[{i},{j}] ({ri}, {cj})"),
                index: k,
                value: v,
            });
        }
    }
    Ok(m)
}

/// Mass matrix `M(q)`, `n x n`.
pub fn mass_matrix<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    scratch: &mut M::Scratch,
) -> Result<DMatrix<f64>, AnalysisError> {
    let names = &model.info().coordinates;
    let n = names.len();
    let mut out = vec![0.0; n * n];
    model.mass_matrix(p, &State::configuration(q), scratch, &mut out)?;
    finite_matrix(
        "mass matrix entry",
        "M",
        names,
        names,
        DMatrix::from_vec(n, n, out),
    )
}

/// Generalized forces `Q(t, q, q̇, u, u̇)`, length `n`.
pub fn forces<M: Model>(
    model: &M,
    p: &M::Params,
    s: &State,
    scratch: &mut M::Scratch,
) -> Result<DVector<f64>, AnalysisError> {
    let names = &model.info().coordinates;
    let mut out = vec![0.0; names.len()];
    model.forces(p, s, scratch, &mut out)?;
    finite_vector("generalized force", names, out)
}

/// Static generalized forces `Q(t, q, 0, u, 0)` with every contact closed, length `n`.
pub fn static_forces<M: Model>(
    model: &M,
    p: &M::Params,
    s: &State,
    scratch: &mut M::Scratch,
) -> Result<DVector<f64>, AnalysisError> {
    let names = &model.info().coordinates;
    let mut out = vec![0.0; names.len()];
    model.static_forces(p, s, scratch, &mut out)?;
    finite_vector("static generalized force", names, out)
}

/// Which Jacobian of `Q` to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceJacobian {
    /// `∂Q/∂q`, `n x n`.
    Q,
    /// `∂Q/∂q̇`, `n x n`.
    Qd,
    /// `∂Q/∂u`, `n x m`.
    U,
    /// `∂Q/∂u̇`, `n x m`.
    Ud,
    /// The linear analyses' damping `C`, `n x n`: `−∂Q/∂q̇` without the friction elements
    /// ([`Model::linear_damping`]).
    LinearDamping,
    /// The linear analyses' `B_ud`, `n x m`: `∂Q/∂u̇` without the friction elements
    /// ([`Model::linear_forces_dud`]).
    LinearUd,
}

/// A Jacobian of the generalized forces, `n x n` or `n x m`.
pub fn force_jacobian<M: Model>(
    model: &M,
    p: &M::Params,
    which: ForceJacobian,
    s: &State,
    scratch: &mut M::Scratch,
) -> Result<DMatrix<f64>, AnalysisError> {
    let info = model.info();
    let (rows, inputs) = (&info.coordinates, &info.inputs);
    let n = rows.len();
    let (cols, what, symbol) = match which {
        ForceJacobian::Q => (rows, "dQ/dq entry", "dQ/dq"),
        ForceJacobian::Qd => (rows, "dQ/dqd entry", "dQ/dqd"),
        ForceJacobian::U => (inputs, "dQ/du entry", "dQ/du"),
        ForceJacobian::Ud => (inputs, "dQ/dud entry", "dQ/dud"),
        ForceJacobian::LinearDamping => (rows, "damping entry", "C"),
        ForceJacobian::LinearUd => (inputs, "dQ/dud entry", "B_ud"),
    };
    let c = cols.len();
    let mut out = vec![0.0; n * c];
    match which {
        ForceJacobian::Q => model.forces_dq(p, s, scratch, &mut out)?,
        ForceJacobian::Qd => model.forces_dqd(p, s, scratch, &mut out)?,
        ForceJacobian::U => model.forces_du(p, s, scratch, &mut out)?,
        ForceJacobian::Ud => model.forces_dud(p, s, scratch, &mut out)?,
        ForceJacobian::LinearDamping => model.linear_damping(p, s, scratch, &mut out)?,
        ForceJacobian::LinearUd => model.linear_forces_dud(p, s, scratch, &mut out)?,
    }
    finite_matrix(what, symbol, rows, cols, DMatrix::from_vec(n, c, out))
}

/// Tangent stiffness `∂²V/∂q²`, `n x n`.
pub fn stiffness<M: Model>(
    model: &M,
    p: &M::Params,
    s: &State,
    scratch: &mut M::Scratch,
) -> Result<DMatrix<f64>, AnalysisError> {
    let names = &model.info().coordinates;
    let n = names.len();
    let mut out = vec![0.0; n * n];
    model.stiffness(p, s, scratch, &mut out)?;
    finite_matrix(
        "stiffness entry",
        "K",
        names,
        names,
        DMatrix::from_vec(n, n, out),
    )
}

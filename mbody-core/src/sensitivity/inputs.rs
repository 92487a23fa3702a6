//! The total derivatives of the input matrices `B_u = ∂Q/∂u` and `B_ud = ∂Q/∂u̇` with respect to
//! every parameter, the equilibrium shift included.
//!
//! The model generates no parameter derivative of `B_u` or `B_ud`
//! ([`crate::derivatives::ParameterDerivatives`] covers `M`, `Q_static`, `K` and `C`), so the
//! total derivative along the path `t ↦ (p + t e_k, q0 + t dq0/dp_k)` is taken from the model's
//! own exact `∂Q/∂u`, `∂Q/∂u̇` by central differences with one Richardson extrapolation,
//!
//! ```text
//! D(h) = (B(h) − B(−h)) / 2h,    dB/dp_k = (4 D(h/2) − D(h)) / 3 + O(h⁴),
//! ```
//!
//! with `h = 1e-3 max(|p_k|, 1e-3)`: a truncation of order `(h/|p_k|)⁴ ≈ 1e-12` relative for a
//! smooth dependence and a rounding of about `ε |B| / h`, `1e-13 |B| / |p_k|`. The inputs are
//! those of the linearization, `u0`; rates and velocities are zero.

use nalgebra::DMatrix;

use super::Sensitivities;
use crate::error::AnalysisError;
use crate::evaluate::{ForceJacobian, force_jacobian};
use crate::linearize::Linearization;
use crate::model::{Model, ParamError, Parameters, State};

/// A parameter that the sensitivities name but the parameter set does not take.
fn parameter(e: ParamError) -> AnalysisError {
    AnalysisError::InvalidOption {
        option: "parameter",
        value: e.to_string(),
        expected: "the sensitivities of this model's parameter set",
    }
}

/// `dB_u/dp_k` and `dB_ud/dp_k`, one `n x m` matrix per parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct InputDerivatives {
    /// `dB_u/dp_k`.
    pub b_u: Vec<DMatrix<f64>>,
    /// `dB_ud/dp_k`.
    pub b_ud: Vec<DMatrix<f64>>,
}

/// The total derivatives of `lin.b_u` and `lin.b_ud` of `model` with `p` (see the module docs),
/// `sens` the sensitivities of the same linearization.
pub fn input_derivatives<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    sens: &Sensitivities,
) -> Result<InputDerivatives, AnalysisError> {
    let n = lin.dof();
    let names = &sens.params;
    crate::model::check_len("sensitivity coordinates", sens.equilibrium.nrows(), n)?;
    let mut scratch = model.scratch();
    let (zero_n, zero_m) = (vec![0.0; n], vec![0.0; lin.inputs.len()]);
    let mut both = |k: usize, t: f64| -> Result<(DMatrix<f64>, DMatrix<f64>), AnalysisError> {
        let mut pp = p.clone();
        let v = p.get(&names[k]).map_err(parameter)?;
        pp.set(&names[k], v + t).map_err(parameter)?;
        let q: Vec<f64> = (0..n)
            .map(|i| lin.q0[i] + t * sens.equilibrium[(i, k)])
            .collect();
        let s = State::new(0.0, &q, &zero_n, &lin.u0, &zero_m);
        Ok((
            force_jacobian(model, &pp, ForceJacobian::U, &s, &mut scratch)?,
            force_jacobian(model, &pp, ForceJacobian::Ud, &s, &mut scratch)?,
        ))
    };
    let (mut b_u, mut b_ud) = (Vec::new(), Vec::new());
    for (k, name) in names.iter().enumerate() {
        let h = 1e-3 * p.get(name).map_err(parameter)?.abs().max(1e-3);
        let mut central = |h: f64| -> Result<(DMatrix<f64>, DMatrix<f64>), AnalysisError> {
            let (up, udp) = both(k, h)?;
            let (um, udm) = both(k, -h)?;
            Ok(((up - um) / (2.0 * h), (udp - udm) / (2.0 * h)))
        };
        let (u1, ud1) = central(h)?;
        let (u2, ud2) = central(0.5 * h)?;
        b_u.push((u2 * 4.0 - u1) / 3.0);
        b_ud.push((ud2 * 4.0 - ud1) / 3.0);
    }
    Ok(InputDerivatives { b_u, b_ud })
}

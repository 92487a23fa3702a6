//! The RMS deviation of every contact's deflection on an ISO 8608 road, on fixed quadrature
//! nodes, and its exact total derivative with respect to every parameter.
//!
//! **Quantity.** A contact's deflection is linearized as `δ ≈ δ(q0, u0) + D_q δq + D_u δu`
//! ([`crate::deflection`]). For a road height `U e^{jωt}` with channel `m` delayed by `τ_m`, the
//! deviation per unit road height is
//!
//! ```text
//! d_c(ω) = D_q,c X(ω) + Σ_m D_u,cm e^{−jωτ_m},    A X = Σ_m b_m e^{−jωτ_m},
//! ```
//!
//! `A = K − ω² M + jω C`, `b_m` column `m` of `B_u + jω B_ud`, and on the fixed nodes
//! ([`super::comfort::FixedNodes`], over the road's band [`crate::RoadClass::time_band`], as the
//! study integrates it adaptively)
//!
//! ```text
//! σ_c² = Σᵢ wᵢ S_u(fᵢ) |d_c(ωᵢ)|².
//! ```
//!
//! **Derivative.** With the adjoint `Aᵀ z_c = D_q,cᵀ` (one solve per contact and node, shared by
//! every parameter),
//!
//! ```text
//! dd_c = dD_q,c X + z_cᵀ (db − dA X) + Σ_m dD_u,cm e^{−jωτ_m}
//!        + Σ_m (−jω) (z_cᵀ b_m + D_u,cm) e^{−jωτ_m} dτ_m,
//! ```
//!
//! `dA = dK − ω² dM + jω dC`, `db = Σ_m (dB_u + jω dB_ud) e_m e^{−jωτ_m}` ([`super::inputs`]),
//! `d|d_c|² = 2 Re(d̄_c dd_c)` and `dσ_c = d(σ_c²) / (2 σ_c)`.
//!
//! **The Jacobians' derivatives.** The model generates no parameter derivative of `D_q` or `D_u`,
//! so their total derivatives along `t ↦ (p + t e_k, q0 + t dq0/dp_k)` are taken, as
//! [`super::inputs`] takes those of `B_u`, by central differences of the model's exact
//! Jacobians with one Richardson extrapolation, `(4 D(h/2) − D(h)) / 3`,
//! `h = 1e-3 max(|p_k|, 1e-3)`: a truncation of about `1e-12` relative for a smooth dependence
//! and a rounding of about `1e-13 |D| / |p_k|` ([`deflection_jacobian_derivatives`]).
//!
//! **Closed loops.** For a model with loops the same runs on the reduced model with the rows
//! `D_q N`, whose derivative `dD_q N + D_q dN` takes the basis' own ([`super::loops`],
//! "Responses").

use nalgebra::{Complex, DMatrix, DVector};

use super::Sensitivities;
use super::comfort::FixedNodes;
use super::inputs::InputDerivatives;
use crate::comfort::RoadClass;
use crate::deflection::{DeflectionJacobians, deflection_jacobians};
use crate::error::AnalysisError;
use crate::linearize::Linearization;
use crate::model::{Model, ParamError, Parameters};

/// `dD_q/dp_k` and `dD_u/dp_k`, one `contacts x n` and one `contacts x m` matrix per parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobianDerivatives {
    /// `dD_q/dp_k`.
    pub dq: Vec<DMatrix<f64>>,
    /// `dD_u/dp_k`.
    pub du: Vec<DMatrix<f64>>,
}

/// A parameter that the sensitivities name but the parameter set does not take.
fn parameter(e: ParamError) -> AnalysisError {
    AnalysisError::InvalidOption {
        option: "parameter",
        value: e.to_string(),
        expected: "the sensitivities of this model's parameter set",
    }
}

/// The total derivatives of the deflection Jacobians of `model` with `p` at the equilibrium of
/// `lin` along every parameter of `sens` (see the module docs).
pub fn deflection_jacobian_derivatives<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    sens: &Sensitivities,
) -> Result<JacobianDerivatives, AnalysisError> {
    let n = lin.dof();
    crate::model::check_len("sensitivity coordinates", sens.equilibrium.nrows(), n)?;
    let at = |k: usize, t: f64| -> Result<DeflectionJacobians, AnalysisError> {
        let name = &sens.params[k];
        let mut pp = p.clone();
        let v = p.get(name).map_err(parameter)?;
        pp.set(name, v + t).map_err(parameter)?;
        let q: Vec<f64> = (0..n)
            .map(|i| lin.q0[i] + t * sens.equilibrium[(i, k)])
            .collect();
        deflection_jacobians(model, &pp, &q, lin.u0.as_slice())
    };
    let (mut dq, mut du) = (Vec::new(), Vec::new());
    for (k, name) in sens.params.iter().enumerate() {
        let h = 1e-3 * p.get(name).map_err(parameter)?.abs().max(1e-3);
        let central = |h: f64| -> Result<(DMatrix<f64>, DMatrix<f64>), AnalysisError> {
            let (a, b) = (at(k, h)?, at(k, -h)?);
            Ok(((a.dq - b.dq) / (2.0 * h), (a.du - b.du) / (2.0 * h)))
        };
        let (q1, u1) = central(h)?;
        let (q2, u2) = central(0.5 * h)?;
        dq.push((q2 * 4.0 - q1) / 3.0);
        du.push((u2 * 4.0 - u1) / 3.0);
    }
    Ok(JacobianDerivatives { dq, du })
}

/// The road, speed and delays of [`deflection_sensitivity`].
#[derive(Debug, Clone, PartialEq)]
pub struct DeflectionOutput {
    /// The road.
    pub road: RoadClass,
    /// Speed (m/s).
    pub speed: f64,
    /// Delay of each input channel (s), one per input.
    pub delays: Vec<f64>,
}

/// The RMS deflection deviations on fixed nodes and their derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct DeflectionSensitivity {
    /// The contacts, in the model's order.
    pub contacts: Vec<String>,
    /// Each contact's deflection at equilibrium (m).
    pub static_deflection: Vec<f64>,
    /// Each contact's RMS deviation `σ_c` (m).
    pub rms: Vec<f64>,
    /// `dσ_c/dp_k`: one vector per contact, one entry per parameter (empty without parameters).
    pub d_rms: Vec<Vec<f64>>,
}

/// `σ_c` of every contact on `nodes` and its total derivative by every parameter of `sens`
/// (see the module docs): `jac` the deflection Jacobians at the equilibrium of `lin`, `djac`
/// their derivatives, `inputs` those of `B_u`, `B_ud`, and `d_delays[k]` the delays' derivatives
/// by parameter `k` (zeros where the delays are fixed). Without parameters (`sens` naming none)
/// only `σ_c` is computed.
#[allow(clippy::too_many_arguments)]
pub fn deflection_sensitivity(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
    jac: &DeflectionJacobians,
    djac: &JacobianDerivatives,
    out: &DeflectionOutput,
    d_delays: &[Vec<f64>],
    nodes: &FixedNodes,
) -> Result<DeflectionSensitivity, AnalysisError> {
    lin.validate()?;
    let (n, m, np) = (lin.dof(), lin.inputs.len(), sens.params.len());
    let nc = jac.contacts.len();
    crate::model::check_len("delays", out.delays.len(), m)?;
    crate::model::check_len("deflection Jacobian rows", jac.dq.nrows(), nc)?;
    crate::model::check_len("deflection Jacobian columns", jac.dq.ncols(), n)?;
    crate::model::check_len("deflection input Jacobian columns", jac.du.ncols(), m)?;
    crate::model::check_len("input derivatives", inputs.b_u.len(), np)?;
    crate::model::check_len("input rate derivatives", inputs.b_ud.len(), np)?;
    crate::model::check_len("deflection Jacobian derivatives", djac.dq.len(), np)?;
    crate::model::check_len("deflection input Jacobian derivatives", djac.du.len(), np)?;
    crate::model::check_len("delay derivatives", d_delays.len(), np)?;
    if let Some(d) = d_delays.iter().find(|d| d.len() != m) {
        crate::model::check_len("delay derivative", d.len(), m)?;
    }
    if !(out.speed > 0.0 && out.speed.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            option: "speed",
            value: out.speed.to_string(),
            expected: "a positive speed in m/s",
        });
    }
    if lin.loops.is_some() {
        // The reduced model with the rows D_q N, which move with N (module docs).
        let red = super::loops::reduce_response(lin, sens, inputs)?;
        let nb = &red.basis;
        let reduced = DeflectionJacobians {
            dq: &jac.dq * nb,
            ..jac.clone()
        };
        let moved = JacobianDerivatives {
            dq: (0..np)
                .map(|k| &djac.dq[k] * nb + &jac.dq * &red.basis_dp[k])
                .collect(),
            du: djac.du.clone(),
        };
        return deflection_sensitivity(
            &red.lin,
            &red.sens,
            &red.inputs,
            &reduced,
            &moved,
            out,
            d_delays,
            nodes,
        );
    }
    let re = |a: &DMatrix<f64>| a.map(|v| Complex::new(v, 0.0));
    let (mass, damp, stiff) = (re(&lin.mass), re(&lin.damping), re(&lin.stiffness));
    let (bu, bud) = (re(&lin.b_u), re(&lin.b_ud));
    let (d_mass, d_damp, d_stiff): (Vec<_>, Vec<_>, Vec<_>) = (
        sens.mass.iter().map(re).collect(),
        sens.damping.iter().map(re).collect(),
        sens.stiffness.iter().map(re).collect(),
    );
    let (d_bu, d_bud): (Vec<_>, Vec<_>) = (
        inputs.b_u.iter().map(re).collect(),
        inputs.b_ud.iter().map(re).collect(),
    );
    let (d_dq, d_du): (Vec<_>, Vec<_>) = (
        djac.dq.iter().map(re).collect(),
        djac.du.iter().map(re).collect(),
    );
    let dq = re(&jac.dq);
    let mut total = vec![0.0; nc];
    let mut d_total = vec![vec![0.0; np]; nc];
    for (&f, &wq) in nodes.frequencies.iter().zip(&nodes.weights) {
        let w = std::f64::consts::TAU * f;
        let jw = Complex::new(0.0, w);
        let a = &stiff - &mass * Complex::new(w * w, 0.0) + &damp * jw;
        let lag = DVector::from_iterator(
            m,
            out.delays.iter().map(|&t| Complex::from_polar(1.0, -w * t)),
        );
        let b_all = &bu + &bud * jw;
        let singular = || AnalysisError::InvalidOption {
            option: "frequency",
            value: format!("{f} Hz"),
            expected: "a frequency that is not a resonance of the undamped system",
        };
        let x = a
            .clone()
            .lu()
            .solve(&(&b_all * &lag))
            .ok_or_else(singular)?;
        let direct: DVector<Complex<f64>> = re(&jac.du) * &lag;
        let d = &dq * &x + &direct;
        let g = wq * out.road.time_density(f, out.speed);
        for c in 0..nc {
            total[c] += g * d[c].norm_sqr();
        }
        if np == 0 {
            continue;
        }
        // The adjoints z_c, one column per contact.
        let z = a
            .transpose()
            .lu()
            .solve(&dq.transpose())
            .ok_or_else(singular)?;
        // (z_cᵀ b_m + D_u,cm), contacts x inputs.
        let zb = z.transpose() * &b_all + re(&jac.du);
        for k in 0..np {
            let da_x = (&d_stiff[k] - &d_mass[k] * Complex::new(w * w, 0.0) + &d_damp[k] * jw) * &x;
            let db = (&d_bu[k] + &d_bud[k] * jw) * &lag;
            let v = db - da_x;
            let moved = &d_dq[k] * &x + &d_du[k] * &lag;
            for c in 0..nc {
                let delayed: Complex<f64> = (0..m)
                    .map(|i| -jw * zb[(c, i)] * lag[i] * d_delays[k][i])
                    .sum();
                let dd = z.column(c).dot(&v) + moved[c] + delayed;
                d_total[c][k] += g * 2.0 * (d[c].conj() * dd).re;
            }
        }
    }
    let rms: Vec<f64> = total.iter().map(|t| t.sqrt()).collect();
    let d_rms = if np == 0 {
        Vec::new()
    } else {
        d_total
            .iter()
            .zip(&rms)
            .map(|(d, s)| {
                d.iter()
                    .map(|v| if *s > 0.0 { v / (2.0 * s) } else { 0.0 })
                    .collect()
            })
            .collect()
    };
    Ok(DeflectionSensitivity {
        contacts: jac.contacts.clone(),
        static_deflection: jac.deflections.clone(),
        rms,
        d_rms,
    })
}

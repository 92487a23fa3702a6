//! The peak of a linear ideal-step response and its derivative (envelope theorem).
//!
//! **Response.** An ideal step of height `Y` of input `j` at `t = 0` ([`crate::response`]) puts
//! the state at `x(0⁺) = [0; M⁻¹ B_ud e_j Y]`, after which `δu = Y e_j` is constant, so the
//! augmented state `z = (x, δu_j)` obeys `ż = E z`,
//!
//! ```text
//! E = | A  B e_j |,   z(t) = exp(E t) z₀,   z₀ = (0, M⁻¹ B_ud e_j Y, Y),
//!     | 0  0     |
//! ```
//!
//! and the output is a fixed combination `y = cᵀ δq` of the coordinates.
//!
//! **Peak.** `y` is sampled at `samples` equal steps over `[0, t_end]` (`exp(E Δt)` once), the
//! sample of largest `|y|` taken, and an interior one refined by Newton's method on
//! `ẏ = cᵀ δq̇ = 0` with `ÿ = cᵀ δq̈` (both from `ż = E z`), exact `exp(E t)` at each iterate.
//! The peak is `y(t*)`, signed.
//!
//! **Derivative.** At an interior extreme `ẏ(t*) = 0`, so by the envelope theorem
//! `d y(t*) / dp = ∂y/∂p (t*)`, `t*` held; at an end of the window `t*` is fixed anyway. With
//! `dE` the derivative of `E` and Van Loan's block exponential,
//!
//! ```text
//! exp(| E  dE | t) = | exp(E t)  d exp(E t) |,    dz(t) = d exp(E t) z₀ + exp(E t) dz₀,
//!     | 0  E  |      | 0         exp(E t)   |
//! ```
//!
//! where `dA₂₁ = −M⁻¹ (dK + dM A₂₁)`, `dA₂₂ = −M⁻¹ (dC + dM A₂₂)`, `dB₂ = M⁻¹ (dB_u − dM B₂)`
//! and `dz₀ = (0, M⁻¹ (dB_ud − dM M⁻¹ B_ud) e_j Y, 0)` (subscript 2: the lower block rows;
//! `dB_u`, `dB_ud` from [`super::inputs`]).
//!
//! **Closed loops.** For a model with loops the response is that of the reduced model
//! ([`crate::Linearization::reduced`]) with the output `Nᵀ c`; `N` moves with the parameter,
//! so the output does, and `d y(t*) = cᵀ N dz(t*) + (dNᵀ c)ᵀ z(t*)` with the reduced
//! matrices' derivatives in `dE` ([`super::loops`], "Responses").

use nalgebra::{DMatrix, DVector};

use super::Sensitivities;
use super::inputs::InputDerivatives;
use crate::error::AnalysisError;
use crate::linearize::Linearization;

/// Most sample intervals [`StepPeakOptions::samples`] may ask for (each costs a matrix
/// exponential's product; more would only run long).
pub const MAX_PEAK_SAMPLES: usize = 1_000_000;

/// The step, output and window of [`step_peak`].
#[derive(Debug, Clone, PartialEq)]
pub struct StepPeakOptions {
    /// The input that steps (its index).
    pub input: usize,
    /// The step height `Y` (the input's unit).
    pub height: f64,
    /// `c`, the output `y = cᵀ δq`, one entry per coordinate.
    pub output: Vec<f64>,
    /// The end of the window (s).
    pub t_end: f64,
    /// Sample intervals over the window for locating the peak.
    pub samples: usize,
}

/// The peak of the step response and its derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct StepPeak {
    /// `t*` (s).
    pub time: f64,
    /// `y(t*)`, signed.
    pub value: f64,
    /// `d y(t*) / dp_k`, one per parameter (empty from [`step_peak_value`]).
    pub d_value: Vec<f64>,
}

fn invalid(option: &'static str, value: String, expected: &'static str) -> AnalysisError {
    AnalysisError::InvalidOption {
        option,
        value,
        expected,
    }
}

/// `E` and `z₀` of the module docs.
struct Augmented {
    e: DMatrix<f64>,
    z0: DVector<f64>,
}

/// `E` and `z₀` of a tree linearization (the callers reduce one with loops first).
fn augmented(lin: &Linearization, o: &StepPeakOptions) -> Result<Augmented, AnalysisError> {
    lin.validate()?;
    let n = lin.dof();
    crate::model::check_len("output", o.output.len(), n)?;
    if o.input >= lin.inputs.len() {
        return Err(invalid(
            "input",
            o.input.to_string(),
            "the index of an input",
        ));
    }
    let window = o.t_end.is_finite()
        && o.t_end > 0.0
        && (2..=MAX_PEAK_SAMPLES).contains(&o.samples)
        && o.height.is_finite();
    if !window {
        return Err(invalid(
            "window",
            format!(
                "t_end {} s, {} samples, height {}",
                o.t_end, o.samples, o.height
            ),
            "a positive finite end time, 2 to 1000000 samples and a finite height",
        ));
    }
    let ss = lin.state_space()?;
    let mut e = DMatrix::zeros(2 * n + 1, 2 * n + 1);
    e.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&ss.a);
    e.view_mut((0, 2 * n), (2 * n, 1))
        .copy_from(&ss.b.column(o.input));
    let mut z0 = DVector::zeros(2 * n + 1);
    for i in 0..n {
        z0[n + i] = ss.b_d[(n + i, o.input)] * o.height;
    }
    z0[2 * n] = o.height;
    Ok(Augmented { e, z0 })
}

/// `y(t)`, `ẏ(t)` and `ÿ(t)` of `ż = E z`.
fn output_at(aug: &Augmented, c: &[f64], t: f64) -> (f64, f64, f64) {
    let n = c.len();
    let z = (&aug.e * t).exp() * &aug.z0;
    let zd = &aug.e * &z;
    let dot = |v: &DVector<f64>, off: usize| (0..n).map(|i| c[i] * v[off + i]).sum::<f64>();
    (dot(&z, 0), dot(&z, n), dot(&zd, n))
}

/// The peak of the step response (module docs), without derivatives.
pub fn step_peak_value(
    lin: &Linearization,
    options: &StepPeakOptions,
) -> Result<StepPeak, AnalysisError> {
    if let Some(map) = &lin.loops {
        lin.validate()?;
        crate::model::check_len("output", options.output.len(), lin.dof())?;
        let row = map.basis.transpose() * DVector::from_column_slice(&options.output);
        let reduced = StepPeakOptions {
            output: row.iter().copied().collect(),
            ..options.clone()
        };
        return step_peak_value(&lin.reduced()?, &reduced);
    }
    let aug = augmented(lin, options)?;
    let (time, value) = locate(&aug, options);
    Ok(StepPeak {
        time,
        value,
        d_value: Vec::new(),
    })
}

fn locate(aug: &Augmented, o: &StepPeakOptions) -> (f64, f64) {
    let n = o.output.len();
    let dt = o.t_end / o.samples as f64;
    let phi = (&aug.e * dt).exp();
    let mut z = aug.z0.clone();
    let y = |z: &DVector<f64>| (0..n).map(|i| o.output[i] * z[i]).sum::<f64>();
    let (mut best, mut best_y) = (0, y(&z));
    for k in 1..=o.samples {
        z = &phi * z;
        let v = y(&z);
        if v.abs() > best_y.abs() {
            (best, best_y) = (k, v);
        }
    }
    if best == 0 || best == o.samples {
        return (best as f64 * dt, best_y);
    }
    let (lo, hi) = ((best - 1) as f64 * dt, (best + 1) as f64 * dt);
    let mut t = best as f64 * dt;
    for _ in 0..50 {
        let (_, yd, ydd) = output_at(aug, &o.output, t);
        if ydd == 0.0 {
            break;
        }
        let next = (t - yd / ydd).clamp(lo, hi);
        let done = (next - t).abs() <= 1e-14 * o.t_end;
        t = next;
        if done {
            break;
        }
    }
    let (v, _, _) = output_at(aug, &o.output, t);
    if v.abs() >= best_y.abs() {
        (t, v)
    } else {
        (best as f64 * dt, best_y)
    }
}

/// The peak of the step response and its derivative with respect to every parameter (module
/// docs). `sens` and `inputs` must be those of `lin`.
pub fn step_peak(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
    options: &StepPeakOptions,
) -> Result<StepPeak, AnalysisError> {
    if lin.loops.is_some() {
        lin.validate()?;
        crate::model::check_len("output", options.output.len(), lin.dof())?;
        let red = super::loops::reduce_response(lin, sens, inputs)?;
        let reduced = StepPeakOptions {
            output: red.row(&options.output),
            ..options.clone()
        };
        let d_output: Vec<Vec<f64>> = (0..sens.params.len())
            .map(|k| red.row_dp(&options.output, None, k))
            .collect();
        return peak(&red.lin, &red.sens, &red.inputs, &reduced, &d_output);
    }
    peak(lin, sens, inputs, options, &[])
}

/// [`step_peak`] of a tree linearization, the output moving by `d_output[k]` per unit `p_k`
/// (held where `d_output` is empty).
fn peak(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
    options: &StepPeakOptions,
    d_output: &[Vec<f64>],
) -> Result<StepPeak, AnalysisError> {
    let aug = augmented(lin, options)?;
    let n = lin.dof();
    let np = sens.params.len();
    crate::model::check_len("input derivatives", inputs.b_u.len(), np)?;
    let (time, value) = locate(&aug, options);
    let chol = crate::eigen::mass_cholesky(&lin.mass, &lin.coordinates)?;
    let a21 = aug.e.view((n, 0), (n, n)).into_owned();
    let a22 = aug.e.view((n, n), (n, n)).into_owned();
    let b2 = aug.e.view((n, 2 * n), (n, 1)).into_owned();
    let bd2 = chol.solve(&lin.b_ud.column(options.input).into_owned());
    let size = 2 * n + 1;
    let expo = (&aug.e * time).exp();
    let z_peak = &expo * &aug.z0;
    let mut d_value = Vec::with_capacity(np);
    for k in 0..np {
        let dm = &sens.mass[k];
        let mut de = DMatrix::zeros(size, size);
        de.view_mut((n, 0), (n, n))
            .copy_from(&(-chol.solve(&(&sens.stiffness[k] + dm * &a21))));
        de.view_mut((n, n), (n, n))
            .copy_from(&(-chol.solve(&(&sens.damping[k] + dm * &a22))));
        let dbu = inputs.b_u[k].column(options.input).into_owned();
        de.view_mut((n, 2 * n), (n, 1))
            .copy_from(&chol.solve(&(dbu - dm * &b2)));
        let mut big = DMatrix::zeros(2 * size, 2 * size);
        big.view_mut((0, 0), (size, size)).copy_from(&aug.e);
        big.view_mut((size, size), (size, size)).copy_from(&aug.e);
        big.view_mut((0, size), (size, size)).copy_from(&de);
        let d_expo = (big * time)
            .exp()
            .view((0, size), (size, size))
            .into_owned();
        let dbud = inputs.b_ud[k].column(options.input).into_owned();
        let dz0_low = chol.solve(&(dbud - dm * &bd2)) * options.height;
        let mut dz0 = DVector::zeros(size);
        dz0.rows_mut(n, n).copy_from(&dz0_low);
        let dz = d_expo * &aug.z0 + &expo * dz0;
        let mut dy: f64 = (0..n).map(|i| options.output[i] * dz[i]).sum();
        if let Some(dc) = d_output.get(k) {
            dy += (0..n).map(|i| dc[i] * z_peak[i]).sum::<f64>();
        }
        d_value.push(dy);
    }
    Ok(StepPeak {
        time,
        value,
        d_value,
    })
}

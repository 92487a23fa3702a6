//! The derivative of the ISO 2631-1 weighted RMS acceleration `a_w` ([`crate::comfort`]) on
//! fixed quadrature nodes, so that a finite difference of the same quadrature is comparable.
//!
//! **Quadrature.** The band is split at the given feature frequencies (for example
//! [`crate::resonance_features`] of the unperturbed model), each piece into `subdivisions`
//! equal panels in `u = ln f`, each panel integrated by `order`-point Gauss–Legendre:
//! `∫ g(f) df = ∫ g(eᵘ) eᵘ du ≈ Σᵢ wᵢ g(fᵢ)`. The nodes do not move with the parameters.
//!
//! **Integrand.** With the output a fixed combination `y = cᵀ δq` of the coordinates (one
//! coordinate, say), `A(ω) = K − ω² M + jω C`, `b(ω) = Σ_k (B_u + jω B_ud) e_k e^{−jω τ_k}` and
//! `X = A⁻¹ b`, the acceleration per unit road height is `a = −ω² cᵀ X`, and
//!
//! ```text
//! a_w² = Σᵢ wᵢ W(fᵢ)² S_u(fᵢ) ωᵢ⁴ |cᵀ X(ωᵢ)|².
//! ```
//!
//! **Derivative.** `d(cᵀX) = zᵀ (db − dA X)` with the adjoint `Aᵀ z = c` (one solve per node for
//! every parameter), `dA = dK − ω² dM + jω dC`, `db` from `dB_u`, `dB_ud`
//! ([`super::inputs`]); `d|y|² = 2 Re(ȳ dy)` and `d a_w = d(a_w²) / (2 a_w)`.
//!
//! **Moving output and delays.** [`comfort_sensitivity`] holds `c` and the delays `τ_m` fixed.
//! Where they move with the parameter too (a point Jacobian's row at a shifting equilibrium, a
//! wheelbase over the speed), [`comfort_total_sensitivity`] adds, with `X = Σ_m X_m`,
//! `X_m = A⁻¹ b_m e^{−jωτ_m}` and `b_m` column `m` of `B_u + jω B_ud`,
//!
//! ```text
//! dy += dcᵀ X + Σ_m (−jω) zᵀ b_m e^{−jωτ_m} dτ_m.
//! ```
//!
//! **Closed loops.** For a model with loops all of this runs on the reduced model with the
//! output `Nᵀ c`, which moves with the basis `N` even where `c` is held:
//! `d(Nᵀ c) = dNᵀ c + Nᵀ dc`, and the reduced input matrices move with `N` too
//! ([`super::loops`], "Responses").

use nalgebra::{Complex, DMatrix, DVector};

use super::Sensitivities;
use super::inputs::InputDerivatives;
use crate::comfort::{RoadClass, Weighting};
use crate::error::AnalysisError;
use crate::linearize::Linearization;

/// Fixed quadrature nodes over a frequency band (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedNodes {
    /// The nodes (Hz), ascending.
    pub frequencies: Vec<f64>,
    /// The weights (Hz): `∫ g df ≈ Σ wᵢ g(fᵢ)`.
    pub weights: Vec<f64>,
}

/// The `order` Gauss–Legendre nodes and weights on `[−1, 1]`, by Newton's method on `P_order`.
fn gauss_legendre(order: usize) -> Vec<(f64, f64)> {
    (0..order)
        .map(|i| {
            let nf = order as f64;
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=order {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                    (p0, p1) = (p1, p2);
                }
                dp = nf * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / dp;
                x -= step;
                if step.abs() <= 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Most panels per piece of the band [`FixedNodes::new`] takes (each node costs a complex
/// solve of the model's size; more would only run long).
pub const MAX_PANELS: usize = 4096;

impl FixedNodes {
    /// `order`-point Gauss–Legendre on `subdivisions` equal panels in `ln f` of each piece of
    /// `band` between the `features` inside it.
    pub fn new(
        band: (f64, f64),
        features: &[f64],
        subdivisions: usize,
        order: usize,
    ) -> Result<Self, AnalysisError> {
        crate::quadrature::check_band(band)?;
        if !(1..=MAX_PANELS).contains(&subdivisions) || !(2..=64).contains(&order) {
            return Err(AnalysisError::InvalidOption {
                option: "quadrature",
                value: format!("{subdivisions} panels of {order} nodes"),
                expected: "1 to 4096 panels per piece and 2 to 64 nodes per panel",
            });
        }
        let mut cuts: Vec<f64> = features
            .iter()
            .copied()
            .filter(|f| f.is_finite() && *f > band.0 && *f < band.1)
            .chain([band.0, band.1])
            .map(f64::ln)
            .collect();
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let rule = gauss_legendre(order);
        let (mut frequencies, mut weights) = (Vec::new(), Vec::new());
        for w in cuts.windows(2) {
            let width = (w[1] - w[0]) / subdivisions as f64;
            for s in 0..subdivisions {
                let mid = w[0] + (s as f64 + 0.5) * width;
                for &(x, g) in rule.iter().rev() {
                    let f = (mid + 0.5 * width * x).exp();
                    frequencies.push(f);
                    weights.push(0.5 * width * g * f);
                }
            }
        }
        Ok(FixedNodes {
            frequencies,
            weights,
        })
    }
}

/// The road, speed, delays, weighting and output of [`comfort_sensitivity`].
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortOutput {
    /// `c`, the output `y = cᵀ δq` whose acceleration is weighted, one entry per coordinate.
    pub output: Vec<f64>,
    /// The road.
    pub road: RoadClass,
    /// Speed (m/s).
    pub speed: f64,
    /// Delay of each input channel (s), one per input.
    pub delays: Vec<f64>,
    /// The weighting.
    pub weighting: Weighting,
}

/// `a_w` on fixed nodes and its derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortSensitivity {
    /// `a_w` (m/s²) by the fixed quadrature.
    pub weighted_rms: f64,
    /// `d a_w / dp_k`, one per parameter.
    pub d_weighted_rms: Vec<f64>,
}

fn complex(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

/// How the output `c` and the input delays `τ` of a [`ComfortOutput`] move with each
/// parameter ([`comfort_total_sensitivity`]).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputMotion {
    /// `dc/dp_k`, one vector of the coordinates' length per parameter.
    pub d_output: Vec<Vec<f64>>,
    /// `dτ/dp_k` (s per unit of the parameter), one vector of the inputs' length per parameter.
    pub d_delays: Vec<Vec<f64>>,
}

/// `a_w` of `out` on `nodes` and its derivative with respect to every parameter, the output and
/// the delays held (module docs).
pub fn comfort_sensitivity(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
    out: &ComfortOutput,
    nodes: &FixedNodes,
) -> Result<ComfortSensitivity, AnalysisError> {
    weighted(lin, sens, inputs, out, None, nodes)
}

/// `a_w` of `out` on `nodes` and its total derivative with respect to every parameter, the
/// output and the delays moving as `motion` says (module docs).
pub fn comfort_total_sensitivity(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
    out: &ComfortOutput,
    motion: &OutputMotion,
    nodes: &FixedNodes,
) -> Result<ComfortSensitivity, AnalysisError> {
    let np = sens.params.len();
    crate::model::check_len("output derivatives", motion.d_output.len(), np)?;
    crate::model::check_len("delay derivatives", motion.d_delays.len(), np)?;
    for (dc, dt) in motion.d_output.iter().zip(&motion.d_delays) {
        crate::model::check_len("output derivative", dc.len(), lin.dof())?;
        crate::model::check_len("delay derivative", dt.len(), lin.inputs.len())?;
    }
    weighted(lin, sens, inputs, out, Some(motion), nodes)
}

/// `a_w` on the fixed nodes alone: [`comfort_sensitivity`] without parameters.
pub fn fixed_weighted_rms(
    lin: &Linearization,
    out: &ComfortOutput,
    nodes: &FixedNodes,
) -> Result<f64, AnalysisError> {
    let none = Sensitivities::none(lin.dof());
    let inputs = InputDerivatives {
        b_u: Vec::new(),
        b_ud: Vec::new(),
    };
    Ok(weighted(lin, &none, &inputs, out, None, nodes)?.weighted_rms)
}

fn weighted(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
    out: &ComfortOutput,
    motion: Option<&OutputMotion>,
    nodes: &FixedNodes,
) -> Result<ComfortSensitivity, AnalysisError> {
    lin.validate()?;
    let (n, m, np) = (lin.dof(), lin.inputs.len(), sens.params.len());
    crate::model::check_len("output", out.output.len(), n)?;
    if lin.loops.is_some() {
        // The reduced model with the output Nᵀ c, which moves with N (module docs).
        let red = super::loops::reduce_response(lin, sens, inputs)?;
        let reduced = ComfortOutput {
            output: red.row(&out.output),
            ..out.clone()
        };
        let motion = (np > 0).then(|| OutputMotion {
            d_output: (0..np)
                .map(|k| red.row_dp(&out.output, motion.map(|o| &o.d_output[k][..]), k))
                .collect(),
            d_delays: motion.map_or_else(|| vec![vec![0.0; m]; np], |o| o.d_delays.clone()),
        });
        return weighted(
            &red.lin,
            &red.sens,
            &red.inputs,
            &reduced,
            motion.as_ref(),
            nodes,
        );
    }
    crate::model::check_len("delays", out.delays.len(), m)?;
    crate::model::check_len("input derivatives", inputs.b_u.len(), np)?;
    crate::model::check_len("input rate derivatives", inputs.b_ud.len(), np)?;
    if !(out.speed > 0.0 && out.speed.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            option: "speed",
            value: out.speed.to_string(),
            expected: "a positive speed in m/s",
        });
    }
    let c = DVector::from_iterator(n, out.output.iter().map(|&v| Complex::new(v, 0.0)));
    let (mass, damp, stiff) = (
        complex(&lin.mass),
        complex(&lin.damping),
        complex(&lin.stiffness),
    );
    let (bu, bud) = (complex(&lin.b_u), complex(&lin.b_ud));
    let mut total = 0.0;
    let mut d_total = vec![0.0; np];
    for (&f, &wq) in nodes.frequencies.iter().zip(&nodes.weights) {
        let w = std::f64::consts::TAU * f;
        let jw = Complex::new(0.0, w);
        let a = &stiff - &mass * Complex::new(w * w, 0.0) + &damp * jw;
        let lag = DVector::from_iterator(
            m,
            out.delays.iter().map(|&t| Complex::from_polar(1.0, -w * t)),
        );
        let b = (&bu + &bud * jw) * &lag;
        let lu = a.clone().lu();
        let singular = || AnalysisError::InvalidOption {
            option: "frequency",
            value: format!("{f} Hz"),
            expected: "a frequency that is not a resonance of the undamped system",
        };
        let x = lu.solve(&b).ok_or_else(singular)?;
        let y = c.dot(&x);
        let g =
            wq * out.weighting.gain(f).powi(2) * out.road.time_density(f, out.speed) * w.powi(4);
        total += g * y.norm_sqr();
        if np == 0 {
            continue;
        }
        let z = a.transpose().lu().solve(&c).ok_or_else(singular)?;
        // (−jω) zᵀ b_m e^{−jωτ_m}: y's change per unit delay of input m.
        let per_delay: Vec<Complex<f64>> = match motion {
            Some(_) => {
                let zb = (&bu + &bud * jw).transpose() * &z;
                (0..m).map(|k| -jw * zb[k] * lag[k]).collect()
            }
            None => Vec::new(),
        };
        // zᵀ D X and zᵀ D e for a real matrix D, from the real and imaginary parts.
        let (xr, xi) = (x.map(|v| v.re), x.map(|v| v.im));
        let (zr, zi) = (z.map(|v| v.re), z.map(|v| v.im));
        let bilinear = |a: &DMatrix<f64>, ur: &DVector<f64>, ui: &DVector<f64>| {
            let (ar, ai) = (a * ur, a * ui);
            Complex::new(zr.dot(&ar) - zi.dot(&ai), zr.dot(&ai) + zi.dot(&ar))
        };
        let (lr, li) = (lag.map(|v| v.re), lag.map(|v| v.im));
        for (k, d) in d_total.iter_mut().enumerate() {
            let da_x = bilinear(&sens.stiffness[k], &xr, &xi)
                - bilinear(&sens.mass[k], &xr, &xi) * (w * w)
                + bilinear(&sens.damping[k], &xr, &xi) * jw;
            let db = bilinear(&inputs.b_u[k], &lr, &li) + bilinear(&inputs.b_ud[k], &lr, &li) * jw;
            let mut dy = db - da_x;
            if let Some(motion) = motion {
                let moved: Complex<f64> = motion.d_output[k]
                    .iter()
                    .zip(x.iter())
                    .map(|(dc, x)| x * *dc)
                    .sum();
                let delayed: Complex<f64> = per_delay
                    .iter()
                    .zip(&motion.d_delays[k])
                    .map(|(p, t)| p * *t)
                    .sum();
                dy += moved + delayed;
            }
            *d += g * 2.0 * (y.conj() * dy).re;
        }
    }
    let weighted_rms = total.sqrt();
    let d_weighted_rms = d_total
        .iter()
        .map(|d| {
            if weighted_rms > 0.0 {
                d / (2.0 * weighted_rms)
            } else {
                0.0
            }
        })
        .collect();
    Ok(ComfortSensitivity {
        weighted_rms,
        d_weighted_rms,
    })
}

//! Ride comfort on a random road: the ISO 2631-1 frequency-weighted RMS acceleration of a point,
//! from the frequency response of the linearized model and an ISO 8608 road spectrum.
//!
//! **Road.** ISO 8608 gives the displacement spectral density of a road as a function of the
//! spatial frequency `n` (cycles/m): `G_d(n) = G_d(n₀) (n / n₀)^(−2)`, `n₀ = 0.1 /m`, with
//! `G_d(n₀) = 16·10⁻⁶ · 4^k m³` for the classes A, B, C, … (k = 0, 1, 2, …). At speed `v` the road
//! height under a wheel has the one-sided time spectrum `S_u(f) = G_d(f / v) / v`.
//!
//! **Response.** Every input channel sees the same road, channel `i` delayed by `τᵢ` (the rear
//! wheel `wheelbase / v` behind the front). For a road height `U e^{jωt}` the linearized model
//! `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇` answers with `δq = X(ω) U`,
//!
//! ```text
//! (K − ω² M + jω C) X = Σᵢ (B_u + jω B_ud) eᵢ e^{−jω τᵢ}
//! ```
//!
//! and the acceleration of a point with linearized position `p0 + J δq` is `−ω² J X(ω) U`. With
//! closed loops the response is the reduced model's, `X = N X_r` ([`crate::linearize`]).
//!
//! **Weighting.** ISO 2631-1 (Annex A) weights acceleration by `W(f) = H_h H_l H_t H_s` (band
//! limits, acceleration–velocity transition, upward step):
//!
//! ```text
//! H_h = 1 / (1 + √2 ω₁/s + ω₁²/s²)            H_l = 1 / (1 + √2 s/ω₂ + s²/ω₂²)
//! H_t = (1 + s/ω₃) / (1 + s/(Q₄ω₄) + s²/ω₄²)   H_s = (1 + s/(Q₅ω₅) + s²/ω₅²) / (1 + s/(Q₆ω₆) + s²/ω₆²) · ω₅²/ω₆²
//! ```
//!
//! `Wk` (vertical, seated): f₁ = 0.4, f₂ = 100, f₃ = f₄ = 12.5 Hz, Q₄ = 0.63, f₅ = 2.37 Hz,
//! Q₅ = 0.91, f₆ = 3.35 Hz, Q₆ = 0.91. `Wd` (horizontal): f₁ = 0.4, f₂ = 100, f₃ = f₄ = 2 Hz,
//! Q₄ = 0.63, no upward step.
//!
//! **Result.** `a_w = √(∫ W(f)² |−ω² J_y X(ω)|² S_u(f) df)` over the band (0.5 to 80 Hz by
//! default, the standard's comfort band), integrated to a stated relative accuracy (1e-9 of
//! `a_w²` by default) by adaptive Gauss–Kronrod quadrature with the band split at the model's
//! resonances ([`crate::quadrature`]); the wheelbase delay makes the integrand non-rational, so
//! there is no closed form in general. The spectrum for plots is sampled on a separate
//! logarithmic grid.
//!
//! **Road band.** ISO 8608 defines a road's spectrum over the spatial band
//! [`RoadClass::SPATIAL_BAND`], 0.011 to 2.83 cycles/m; at speed `v` that is `0.011 v` to
//! `2.83 v` Hz, the band over which a response that depends on the whole road (a tire's
//! deflection, say) is integrated ([`RoadClass::time_band`]).

use std::cell::RefCell;
use std::collections::HashMap;

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::AnalysisError;
use crate::linearize::Linearization;
use crate::quadrature::{band_integral, check_band, resonance_features};
use crate::response::PointJacobian;
use crate::weighting::FrequencyWeighting;

/// An ISO 2631-1 frequency weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// Vertical acceleration, seated or standing (comfort and health).
    Wk,
    /// Horizontal acceleration.
    Wd,
}

impl Weighting {
    /// `|W(j 2π f)|` at the frequency `f` (Hz), from the standard's parameters in
    /// [`crate::weighting`].
    pub fn gain(self, f: f64) -> f64 {
        FrequencyWeighting::from(self).gain(f)
    }
}

/// An ISO 8608 road class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadClass {
    /// Very good.
    A,
    /// Good.
    B,
    /// Average.
    C,
    /// Poor.
    D,
    /// Very poor.
    E,
}

impl RoadClass {
    /// The spatial band over which ISO 8608 defines a road's spectrum (cycles/m).
    pub const SPATIAL_BAND: (f64, f64) = (0.011, 2.83);

    /// [`Self::SPATIAL_BAND`] seen at speed `v` (m/s): the road's band in time (Hz).
    pub fn time_band(v: f64) -> (f64, f64) {
        (Self::SPATIAL_BAND.0 * v, Self::SPATIAL_BAND.1 * v)
    }

    /// `G_d(n₀)` at `n₀ = 0.1 cycles/m`, m³ (the class's geometric mean).
    pub fn reference_density(self) -> f64 {
        let k = match self {
            RoadClass::A => 0,
            RoadClass::B => 1,
            RoadClass::C => 2,
            RoadClass::D => 3,
            RoadClass::E => 4,
        };
        16e-6 * 4f64.powi(k)
    }

    /// The one-sided time spectrum `S_u(f) = G_d(f / v) / v` of the road height under a wheel at
    /// speed `v` (m²/Hz).
    pub fn time_density(self, f: f64, v: f64) -> f64 {
        let n = f / v;
        self.reference_density() * (n / 0.1).powi(-2) / v
    }
}

/// What [`comfort`] computes.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortOptions {
    /// The point whose vertical acceleration is weighted (a name of `ModelInfo::points`).
    pub point: String,
    /// The road.
    pub road: RoadClass,
    /// Speed (m/s).
    pub speed: f64,
    /// Delay of each input channel behind the first (s), one per input; for a bicycle
    /// `[0, wheelbase / v]`.
    pub delays: Vec<f64>,
    /// The weighting.
    pub weighting: Weighting,
    /// Frequency band (Hz).
    pub band: (f64, f64),
    /// Relative accuracy of the weighted and the plain mean square.
    pub tolerance: f64,
    /// Frequencies of the returned spectrum (for plots), on a logarithmic grid over the band.
    pub samples: usize,
}

impl Default for ComfortOptions {
    fn default() -> Self {
        ComfortOptions {
            point: String::new(),
            road: RoadClass::B,
            speed: 5.0,
            delays: Vec::new(),
            weighting: Weighting::Wk,
            band: (0.5, 80.0),
            tolerance: 1e-9,
            samples: 801,
        }
    }
}

/// The result of [`comfort`].
#[derive(Debug, Clone, PartialEq)]
pub struct Comfort {
    /// Frequency-weighted RMS acceleration `a_w` (m/s²).
    pub weighted_rms: f64,
    /// Unweighted RMS acceleration over the band (m/s²).
    pub rms: f64,
    /// The estimated relative error of `weighted_rms²` (at most the tolerance asked for).
    pub error_estimate: f64,
    /// Evaluations of the frequency response spent on the two integrals.
    pub evaluations: usize,
    /// The frequencies of the spectrum (Hz).
    pub frequencies: Vec<f64>,
    /// `|a(f)| / |u(f)|`: acceleration per unit road height (1/s²).
    pub acceleration_gain: Vec<f64>,
    /// The weighted acceleration spectrum `W² |a|² S_u` ((m/s²)²/Hz).
    pub weighted_density: Vec<f64>,
}

/// `X(ω)`: the coordinates' complex amplitudes per unit road height. For a model with closed
/// loops, `N X_r(ω)` of the reduced model ([`Linearization::reduced`]), which keeps
/// `Φ_q X = 0`.
pub fn frequency_response(
    lin: &Linearization,
    delays: &[f64],
    f: f64,
) -> Result<DVector<Complex<f64>>, AnalysisError> {
    if let Some(map) = &lin.loops {
        let x = frequency_response(&lin.reduced()?, delays, f)?;
        return Ok(map.basis.map(|v| Complex::new(v, 0.0)) * x);
    }
    let n = lin.dof();
    let m = lin.inputs.len();
    if delays.len() != m {
        return Err(AnalysisError::InvalidOption {
            option: "delays",
            value: format!("{} delays", delays.len()),
            expected: "one delay per input channel",
        });
    }
    let w = 2.0 * std::f64::consts::PI * f;
    let jw = Complex::new(0.0, w);
    let a = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(lin.stiffness[(i, j)] - w * w * lin.mass[(i, j)], 0.0)
            + jw * lin.damping[(i, j)]
    });
    let b = DVector::from_fn(n, |i, _| {
        (0..m)
            .map(|k| {
                (Complex::new(lin.b_u[(i, k)], 0.0) + jw * lin.b_ud[(i, k)])
                    * Complex::from_polar(1.0, -w * delays[k])
            })
            .sum::<Complex<f64>>()
    });
    a.lu().solve(&b).ok_or(AnalysisError::InvalidOption {
        option: "frequency",
        value: format!("{f} Hz"),
        expected: "a frequency that is not a resonance of the undamped system",
    })
}

/// ISO 2631-1 weighted RMS acceleration of a point on an ISO 8608 road (see the module docs).
pub fn comfort(
    lin: &Linearization,
    points: &PointJacobian,
    options: &ComfortOptions,
) -> Result<Comfort, AnalysisError> {
    lin.validate()?;
    check_band(options.band)?;
    let (f_lo, f_hi) = options.band;
    if !(options.speed > 0.0 && options.speed.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            option: "speed",
            value: options.speed.to_string(),
            expected: "a positive speed in m/s",
        });
    }
    if options.samples < 2 {
        return Err(AnalysisError::InvalidOption {
            option: "samples",
            value: options.samples.to_string(),
            expected: "at least 2 frequencies for the spectrum",
        });
    }
    let Some(k) = points.points.iter().position(|p| *p == options.point) else {
        return Err(AnalysisError::UnknownPoint {
            name: options.point.clone(),
            valid: points.points.clone(),
        });
    };
    // The vertical row of the point in the Jacobian (rows x, y per point).
    let row = points.jacobian.row(2 * k + 1);
    // |a(f)| per unit road height, and the densities W² |a|² S_u and |a|² S_u. The two
    // integrals start on the same panels, so each frequency's response is solved once.
    let solved: RefCell<HashMap<u64, f64>> = RefCell::default();
    let gain = |f: f64| -> Result<f64, AnalysisError> {
        if let Some(&a) = solved.borrow().get(&f.to_bits()) {
            return Ok(a);
        }
        let x = frequency_response(lin, &options.delays, f)?;
        let w = 2.0 * std::f64::consts::PI * f;
        let y: Complex<f64> = row.iter().zip(x.iter()).map(|(r, xi)| xi * *r).sum();
        let a = y.norm() * w * w;
        solved.borrow_mut().insert(f.to_bits(), a);
        Ok(a)
    };
    let plain = |f: f64| Ok(gain(f)?.powi(2) * options.road.time_density(f, options.speed));
    let weighted = |f: f64| Ok(options.weighting.gain(f).powi(2) * plain(f)?);
    let features = resonance_features(lin)?;
    let w2 = band_integral(options.band, &features, options.tolerance, weighted)?;
    let a2 = band_integral(options.band, &features, options.tolerance, plain)?;
    let ratio = (f_hi / f_lo).ln();
    let count = options.samples;
    let frequencies: Vec<f64> = (0..count)
        .map(|i| f_lo * (ratio * i as f64 / (count - 1) as f64).exp())
        .collect();
    let acceleration_gain = frequencies
        .iter()
        .map(|&f| gain(f))
        .collect::<Result<Vec<f64>, _>>()?;
    let weighted_density = frequencies
        .iter()
        .zip(&acceleration_gain)
        .map(|(&f, a)| {
            options.weighting.gain(f).powi(2) * a * a * options.road.time_density(f, options.speed)
        })
        .collect();
    Ok(Comfort {
        weighted_rms: w2.value.sqrt(),
        rms: a2.value.sqrt(),
        error_estimate: if w2.value > 0.0 {
            w2.error_estimate / w2.value
        } else {
            0.0
        },
        evaluations: w2.evaluations + a2.evaluations,
        frequencies,
        acceleration_gain,
        weighted_density,
    })
}

//! The tire's envelope of a road profile: a moving average over the contact length.
//!
//! A tire does not follow a point: it meets the road over its contact patch, so a profile
//! measured every millimetre, with its joints and grit, is not what the wheel feels. The
//! envelope here is the fixed-footprint model: the tire as a contact patch of length `ℓ` with
//! a uniform pressure, whose effective road height is the mean of the profile under it,
//!
//! ```text
//! h_e(s) = (1/ℓ) ∫_{s−ℓ/2}^{s+ℓ/2} h(ξ) dξ,      h_e'(s) = (h(s + ℓ/2) − h(s − ℓ/2)) / ℓ.
//! ```
//!
//! It is linear with the transfer function `H(n) = sin(πnℓ) / (πnℓ)` ([`TireEnvelope::gain`]):
//! wavelengths much longer than the patch pass (`H → 1`), a wavelength equal to it is removed,
//! and a step of height `Y` becomes a linear ramp of length `ℓ` centred on the step. `h_e` is
//! C¹ wherever `h` is continuous. The contact length may be given, or taken from the tire's
//! radius `r` and its deflection `δ` as the chord of the undeformed circle at the depth `δ`,
//! `ℓ = 2 √(2rδ − δ²)` ([`TireEnvelope::from_deflection`]).
//!
//! What it leaves out: the patch is fixed, so an obstacle taller than the deflection is still
//! averaged, where a real tire's patch shrinks and its centre rides over the edge with the
//! rim's shape (the enveloped step of [`crate::road`] is that rigid-rim limit; the tandem-cam
//! model of Schmeitz and Pacejka sits between the two).
//!
//! **Computation.** For samples, interpolated linearly and flat outside their extent, the
//! antiderivative `F(x) = ∫_{s₀}^x (h − h₀) dξ` is exact: a running trapezoid sum at the samples
//! and a quadratic between them, so `h_e(s) = h₀ + (F(s + ℓ/2) − F(s − ℓ/2)) / ℓ` costs two
//! binary searches and is exact up to rounding. For a cosine sum the average of its periodic
//! continuation is exact too: each amplitude times `H(nₖ)` (within `ℓ/2` of the ends that
//! differs from the average of the flat continuation), over the same extent.

use std::f64::consts::PI;

use crate::error::AnalysisError;
use crate::profile::{RoadProfile, Samples, Shape, invalid};
use crate::road::Side;

/// A tire's contact patch for the moving-average envelope (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireEnvelope {
    contact_length: f64,
}

/// A sampled profile averaged over a contact length.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Averaged {
    samples: Samples,
    /// `F(sᵢ)` at every sample.
    integral: Vec<f64>,
    length: f64,
}

impl Averaged {
    fn new(samples: Samples, length: f64) -> Self {
        let (xs, hs) = (&samples.distance, &samples.height);
        let h0 = hs[0];
        let mut integral = Vec::with_capacity(xs.len());
        let mut sum = 0.0;
        integral.push(sum);
        for i in 1..xs.len() {
            sum += 0.5 * (hs[i - 1] + hs[i] - 2.0 * h0) * (xs[i] - xs[i - 1]);
            integral.push(sum);
        }
        Averaged {
            samples,
            integral,
            length,
        }
    }

    pub(crate) fn extent(&self) -> (f64, f64) {
        let xs = &self.samples.distance;
        (xs[0], xs[xs.len() - 1])
    }

    /// `F(x)` of the flat-extended linear interpolation.
    fn antiderivative(&self, x: f64) -> f64 {
        let (xs, hs) = (&self.samples.distance, &self.samples.height);
        let h0 = hs[0];
        let last = xs.len() - 1;
        if x <= xs[0] {
            return 0.0;
        }
        if x >= xs[last] {
            return self.integral[last] + (hs[last] - h0) * (x - xs[last]);
        }
        let i = xs.partition_point(|&k| k <= x).clamp(1, last) - 1;
        let slope = (hs[i + 1] - hs[i]) / (xs[i + 1] - xs[i]);
        let dx = x - xs[i];
        self.integral[i] + dx * (hs[i] - h0 + 0.5 * slope * dx)
    }

    pub(crate) fn eval(&self, s: f64, _side: Side) -> (f64, f64) {
        let half = 0.5 * self.length;
        let (a, b) = (s - half, s + half);
        let h0 = self.samples.height[0];
        let height = h0 + (self.antiderivative(b) - self.antiderivative(a)) / self.length;
        let slope = (self.samples.eval(b, Side::Right).0 - self.samples.eval(a, Side::Right).0)
            / self.length;
        (height, slope)
    }
}

impl TireEnvelope {
    /// A contact patch of `contact_length` (m, positive, finite).
    pub fn new(contact_length: f64) -> Result<Self, AnalysisError> {
        if !(contact_length.is_finite() && contact_length > 0.0) {
            return Err(invalid(
                "contact length",
                contact_length.to_string(),
                "a positive finite length in m",
            ));
        }
        Ok(TireEnvelope { contact_length })
    }

    /// The patch of a tire of `radius` (m) deflected by `deflection` (m, `0 < δ <= r`):
    /// `ℓ = 2 √(2rδ − δ²)`.
    pub fn from_deflection(radius: f64, deflection: f64) -> Result<Self, AnalysisError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(invalid(
                "tire radius",
                radius.to_string(),
                "a positive finite radius in m",
            ));
        }
        if !(deflection.is_finite() && deflection > 0.0 && deflection <= radius) {
            return Err(invalid(
                "tire deflection",
                deflection.to_string(),
                "a positive deflection in m, at most the tire radius",
            ));
        }
        Self::new(2.0 * (2.0 * radius * deflection - deflection * deflection).sqrt())
    }

    /// `ℓ` (m).
    pub fn contact_length(&self) -> f64 {
        self.contact_length
    }

    /// `H(n) = sin(πnℓ) / (πnℓ)` at the spatial frequency `n` (cycles/m).
    pub fn gain(&self, n: f64) -> f64 {
        let x = PI * n * self.contact_length;
        if x.abs() < 1e-4 {
            // 1 − x²/6: the next term, x⁴/120, is below rounding here.
            1.0 - x * x / 6.0
        } else {
            x.sin() / x
        }
    }

    /// The profile as the tire feels it (see the module docs); a profile that is already an
    /// envelope is refused (averaging twice is a different filter).
    pub fn apply(&self, profile: &RoadProfile) -> Result<RoadProfile, AnalysisError> {
        let shape = match &profile.shape {
            Shape::Samples(s) => Shape::Averaged(Averaged::new(s.clone(), self.contact_length)),
            Shape::Cosines(c, extent) => Shape::Cosines(c.filtered(|n| self.gain(n))?, *extent),
            Shape::Averaged(_) => {
                return Err(invalid(
                    "road profile",
                    "an envelope".into(),
                    "a sampled profile or a cosine sum (a profile is enveloped once)",
                ));
            }
        };
        Ok(RoadProfile { shape })
    }
}

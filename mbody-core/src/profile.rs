//! Longitudinal road profiles: a height `h(s)` (m) over the road distance `s` (m), with its
//! slope `h'(s) = dh/ds`.
//!
//! A [`RoadProfile`] is one of
//!
//! * **samples** `(sᵢ, hᵢ)`, `s` strictly increasing, interpolated linearly:
//!   `h(s) = hᵢ + (hᵢ₊₁ − hᵢ)(s − sᵢ)/(sᵢ₊₁ − sᵢ)` on `[sᵢ, sᵢ₊₁]`, so `h'` is the secant slope
//!   and jumps at every sample (a measured profile, [`crate::profile_csv`]). Linear, not cubic:
//!   it never overshoots the data and keeps their extrema, which matters for a measured profile
//!   with noise at the sample spacing; a tire does not follow that spacing anyway, and its
//!   envelope ([`crate::envelope`]) is smooth (C¹) whatever the interpolation;
//! * a **sum of cosines** `h(s) = Σ Aᵢ cos(2π nᵢ s + φᵢ)` over `[0, L]`
//!   ([`CosineSum`], the random roads of [`crate::random_road`](mod@crate::random_road)), or over
//!   any `[s₀, s₁]` as the periodic continuation ([`RoadProfile::cosines_over`]: a run over
//!   several laps of the same road, or a rear wheel that starts behind `s = 0`);
//! * a **moving average** of either over a tire's contact length ([`crate::envelope`]).
//!
//! **Outside the extent.** Every profile has an extent `[s₀, s₁]` ([`RoadProfile::extent`]: the
//! first and last sample, `[0, L]` for a cosine sum unless given). Outside it the road continues **flat at
//! the end heights**: `h(s) = h(s₀)` for `s < s₀`, `h(s) = h(s₁)` for `s > s₁`, slope 0. That
//! keeps a simulation running past the end of a measured road, but it is no longer that road:
//! [`RoadProfile::overrun`] says how far a distance lies outside, and the time inputs
//! ([`crate::profile_input::ProfileInput::overrun`]) record the farthest any evaluation went.
//!
//! **Breakpoints.** Where `h` or `h'` is not continuous ([`RoadProfile::breakpoints`]: every
//! sample, the ends of a cosine sum) [`Side::Left`] gives the limit from smaller distances and
//! [`Side::Right`] the value after, as in [`crate::road`]; a moving average is C¹ and has none.

use crate::cosines::CosineSum;
use crate::envelope::Averaged;
use crate::error::AnalysisError;
use crate::road::Side;

/// A longitudinal road profile (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadProfile {
    pub(crate) shape: Shape,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Shape {
    Samples(Samples),
    /// The sum and its extent.
    Cosines(CosineSum, (f64, f64)),
    Averaged(Averaged),
}

/// Heights at strictly increasing distances, at least two, all finite.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Samples {
    pub(crate) distance: Vec<f64>,
    pub(crate) height: Vec<f64>,
}

pub(crate) fn invalid(
    option: &'static str,
    value: String,
    expected: &'static str,
) -> AnalysisError {
    AnalysisError::InvalidOption {
        option,
        value,
        expected,
    }
}

impl Samples {
    /// The segment `i` with `sᵢ <= s <= sᵢ₊₁` for `s` inside the extent, the side deciding at a
    /// sample.
    fn segment(&self, s: f64, side: Side) -> usize {
        let xs = &self.distance;
        let after = match side {
            Side::Right => xs.partition_point(|&x| x <= s),
            Side::Left => xs.partition_point(|&x| x < s),
        };
        after.clamp(1, xs.len() - 1) - 1
    }

    /// `(h, h')` of the flat-extended linear interpolation.
    pub(crate) fn eval(&self, s: f64, side: Side) -> (f64, f64) {
        let (xs, hs) = (&self.distance, &self.height);
        let last = xs.len() - 1;
        let before = match side {
            Side::Right => s < xs[0],
            Side::Left => s <= xs[0],
        };
        let after = match side {
            Side::Right => s >= xs[last],
            Side::Left => s > xs[last],
        };
        if before {
            return (hs[0], 0.0);
        }
        if after {
            return (hs[last], 0.0);
        }
        let i = self.segment(s, side);
        let slope = (hs[i + 1] - hs[i]) / (xs[i + 1] - xs[i]);
        (hs[i] + slope * (s - xs[i]), slope)
    }
}

impl RoadProfile {
    /// Heights `height[i]` (m) at the distances `distance[i]` (m), linear between them; at least
    /// two points, distances strictly increasing, everything finite.
    pub fn sampled(distance: Vec<f64>, height: Vec<f64>) -> Result<Self, AnalysisError> {
        if distance.len() < 2 || distance.len() != height.len() {
            return Err(invalid(
                "sampled road profile",
                format!("{} distances, {} heights", distance.len(), height.len()),
                "as many heights as distances, at least two",
            ));
        }
        for (&s, &h) in distance.iter().zip(&height) {
            if !s.is_finite() {
                return Err(invalid(
                    "profile distance",
                    s.to_string(),
                    "a finite distance",
                ));
            }
            if !h.is_finite() {
                return Err(invalid("profile height", h.to_string(), "a finite height"));
            }
        }
        if let Some(w) = distance.windows(2).find(|w| w[1] <= w[0]) {
            return Err(invalid(
                "profile distance",
                format!("{} after {}", w[1], w[0]),
                "strictly increasing distances",
            ));
        }
        Ok(RoadProfile {
            shape: Shape::Samples(Samples { distance, height }),
        })
    }

    /// The sum of cosines as a profile over `[0, L]`.
    pub fn cosines(sum: CosineSum) -> Self {
        let length = sum.length();
        RoadProfile {
            shape: Shape::Cosines(sum, (0.0, length)),
        }
    }

    /// The sum of cosines, continued periodically, as a profile over `[start, end]` (m, finite,
    /// `start < end`).
    pub fn cosines_over(sum: CosineSum, start: f64, end: f64) -> Result<Self, AnalysisError> {
        if !(start.is_finite() && end.is_finite() && start < end) {
            return Err(invalid(
                "cosine profile extent",
                format!("[{start}, {end}]"),
                "finite distances in m, the start before the end",
            ));
        }
        Ok(RoadProfile {
            shape: Shape::Cosines(sum, (start, end)),
        })
    }

    /// The cosine sum, when the profile is one.
    pub fn as_cosines(&self) -> Option<&CosineSum> {
        match &self.shape {
            Shape::Cosines(c, _) => Some(c),
            _ => None,
        }
    }

    /// The distances and heights, when the profile is sampled.
    pub fn samples(&self) -> Option<(&[f64], &[f64])> {
        match &self.shape {
            Shape::Samples(s) => Some((&s.distance, &s.height)),
            _ => None,
        }
    }

    /// `[s₀, s₁]`, where the profile is defined (m).
    pub fn extent(&self) -> (f64, f64) {
        match &self.shape {
            Shape::Samples(s) => (s.distance[0], s.distance[s.distance.len() - 1]),
            Shape::Cosines(_, extent) => *extent,
            Shape::Averaged(a) => a.extent(),
        }
    }

    /// How far `s` lies outside the extent (m), 0 inside it (the ends included).
    pub fn overrun(&self, s: f64) -> f64 {
        let (a, b) = self.extent();
        (a - s).max(s - b).max(0.0)
    }

    /// `(h(s), h'(s))` (m, m/m), one-sided at a breakpoint, flat outside the extent.
    pub fn eval(&self, s: f64, side: Side) -> (f64, f64) {
        match &self.shape {
            Shape::Samples(samples) => samples.eval(s, side),
            Shape::Cosines(c, (a, b)) => {
                let (a, b) = (*a, *b);
                let before = match side {
                    Side::Right => s < a,
                    Side::Left => s <= a,
                };
                let after = match side {
                    Side::Right => s >= b,
                    Side::Left => s > b,
                };
                if before {
                    (c.eval(a).0, 0.0)
                } else if after {
                    (c.eval(b).0, 0.0)
                } else {
                    c.eval(s)
                }
            }
            Shape::Averaged(a) => a.eval(s, side),
        }
    }

    /// `h(s)`, right-continuous.
    pub fn height(&self, s: f64) -> f64 {
        self.eval(s, Side::Right).0
    }

    /// `h'(s)`, right-continuous.
    pub fn slope(&self, s: f64) -> f64 {
        self.eval(s, Side::Right).1
    }

    /// The distances where `h` or `h'` is not continuous, ascending.
    pub fn breakpoints(&self) -> Vec<f64> {
        match &self.shape {
            Shape::Samples(s) => s.distance.clone(),
            Shape::Cosines(_, (a, b)) => vec![*a, *b],
            Shape::Averaged(_) => Vec::new(),
        }
    }

    /// The profile sampled every `spacing` metres over its extent (the last sample at the end),
    /// as a linearly interpolated profile.
    pub fn resampled(&self, spacing: f64) -> Result<RoadProfile, AnalysisError> {
        let (a, b) = self.extent();
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(invalid(
                "profile spacing",
                spacing.to_string(),
                "a positive finite spacing in m",
            ));
        }
        // A last interval shorter than a part in 10⁹ of the spacing is dropped, so that rounding
        // never puts two samples at the same distance.
        let intervals = ((b - a) / spacing - 1e-9).ceil();
        if intervals > 1e8 {
            return Err(invalid(
                "profile spacing",
                spacing.to_string(),
                "a spacing that gives at most 1e8 samples over the extent",
            ));
        }
        let count = (intervals as usize).max(1);
        let distance: Vec<f64> = (0..=count)
            .map(|i| {
                if i == count {
                    b
                } else {
                    a + i as f64 * spacing
                }
            })
            .collect();
        let height = distance.iter().map(|&s| self.height(s)).collect();
        RoadProfile::sampled(distance, height)
    }
}

impl From<CosineSum> for RoadProfile {
    fn from(sum: CosineSum) -> Self {
        RoadProfile::cosines(sum)
    }
}

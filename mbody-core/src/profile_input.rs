//! A road profile as a model's time inputs: every input channel `i` is a wheel at the fixed
//! distance offset `dᵢ` on the same profile, travelled at the constant speed `v > 0`:
//!
//! ```text
//! uᵢ(t) = h(v t + dᵢ),      u̇ᵢ(t) = v h'(v t + dᵢ).
//! ```
//!
//! A wheel `b` behind another has the offset `d − b` and sees the same road `b / v` later. It is
//! a [`TimeInput`], so [`simulate`](crate::simulate()) reads it; there are no ideal steps (every
//! profile is continuous), and its breakpoints are the times at which a wheel crosses a
//! breakpoint of the profile (none inside a tire's envelope, the two ends of a cosine sum). The
//! offsets are fixed: for contacts that move along the road with the suspension's travel, the
//! same input becomes a [`Terrain`](crate::terrain::Terrain).
//!
//! **Leaving the profile.** Outside its extent a profile is flat ([`crate::profile`]).
//! [`ProfileInput::on_profile`] gives the times during which every wheel is on it, and
//! [`ProfileInput::overrun`] the farthest distance beyond the extent at which any channel has
//! been evaluated so far (the warning a simulation that ran past the road's end can report).

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::AnalysisError;
use crate::profile::{RoadProfile, invalid};
use crate::road::{Side, TimeInput};

/// A profile under wheels at fixed offsets, at a constant speed (see the module docs).
#[derive(Debug)]
pub struct ProfileInput {
    profile: RoadProfile,
    speed: f64,
    offsets: Vec<f64>,
    /// The largest overrun seen (m), as the bits of a non-negative `f64`, whose order as
    /// integers is their order as numbers.
    overrun: AtomicU64,
}

impl Clone for ProfileInput {
    fn clone(&self) -> Self {
        ProfileInput {
            profile: self.profile.clone(),
            speed: self.speed,
            offsets: self.offsets.clone(),
            overrun: AtomicU64::new(self.overrun.load(Ordering::Relaxed)),
        }
    }
}

impl ProfileInput {
    /// Channel `i` at the distance `offsets[i]` (m) at `t = 0`, moving at `speed` (m/s).
    pub fn new(profile: RoadProfile, speed: f64, offsets: Vec<f64>) -> Result<Self, AnalysisError> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(invalid(
                "speed",
                speed.to_string(),
                "a positive finite speed in m/s",
            ));
        }
        if offsets.is_empty() {
            return Err(invalid(
                "offsets",
                "none".into(),
                "one distance offset per input channel",
            ));
        }
        if let Some(d) = offsets.iter().find(|d| !d.is_finite()) {
            return Err(invalid("offset", d.to_string(), "a finite distance in m"));
        }
        Ok(ProfileInput {
            profile,
            speed,
            offsets,
            overrun: AtomicU64::new(0f64.to_bits()),
        })
    }

    /// Two channels, front then rear, a `wheelbase` (m, positive) apart: at `t = 0` the rear
    /// wheel is at the start `s₀` of the profile and the front one `wheelbase` ahead.
    pub fn front_rear(
        profile: RoadProfile,
        speed: f64,
        wheelbase: f64,
    ) -> Result<Self, AnalysisError> {
        if !(wheelbase.is_finite() && wheelbase > 0.0) {
            return Err(invalid(
                "wheelbase",
                wheelbase.to_string(),
                "a positive finite distance in m",
            ));
        }
        let start = profile.extent().0;
        Self::new(profile, speed, vec![start + wheelbase, start])
    }

    /// The profile.
    pub fn profile(&self) -> &RoadProfile {
        &self.profile
    }

    /// The speed `v` (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The offsets `dᵢ` (m), one per channel.
    pub fn offsets(&self) -> &[f64] {
        &self.offsets
    }

    /// Writes `u(t)` and `u̇(t)` into `u`, `ud` (lengths: the channel count; extra entries are
    /// left alone), one-sided at a breakpoint, and records how far outside the profile any
    /// channel was.
    pub fn eval_into(&self, t: f64, side: Side, u: &mut [f64], ud: &mut [f64]) {
        for ((&d, u), ud) in self.offsets.iter().zip(u.iter_mut()).zip(ud.iter_mut()) {
            let s = self.speed * t + d;
            let (h, slope) = self.profile.eval(s, side);
            (*u, *ud) = (h, self.speed * slope);
            self.record_overrun(s);
        }
    }

    /// Channel `i` moved along the road by `moved[i]` (m) at the rate `rate[i]` (m/s):
    /// `uᵢ = h(v t + dᵢ + aᵢ)`, `u̇ᵢ = h'(v t + dᵢ + aᵢ) (v + ȧᵢ)` ([`crate::terrain`]).
    pub(crate) fn eval_moved(
        &self,
        t: f64,
        side: Side,
        (moved, rate): (&[f64], &[f64]),
        u: &mut [f64],
        ud: &mut [f64],
    ) {
        let channels = self.offsets.iter().zip(moved).zip(rate);
        for (((&d, &a), &ad), (u, ud)) in channels.zip(u.iter_mut().zip(ud.iter_mut())) {
            let s = self.speed * t + d + a;
            let (h, slope) = self.profile.eval(s, side);
            (*u, *ud) = (h, slope * (self.speed + ad));
            self.record_overrun(s);
        }
    }

    fn record_overrun(&self, s: f64) {
        let overrun = self.profile.overrun(s);
        if overrun > 0.0 {
            self.overrun.fetch_max(overrun.to_bits(), Ordering::Relaxed);
        }
    }

    /// `u(t)`, right-continuous.
    pub fn values(&self, t: f64) -> Vec<f64> {
        let (mut u, mut ud) = (vec![0.0; self.offsets.len()], vec![0.0; self.offsets.len()]);
        self.eval_into(t, Side::Right, &mut u, &mut ud);
        u
    }

    /// `u̇(t)`, right-continuous.
    pub fn rates(&self, t: f64) -> Vec<f64> {
        let (mut u, mut ud) = (vec![0.0; self.offsets.len()], vec![0.0; self.offsets.len()]);
        self.eval_into(t, Side::Right, &mut u, &mut ud);
        ud
    }

    /// Every time where some `u` or `u̇` is not continuous, ascending, without repeats:
    /// `(bⱼ − dᵢ) / v` for every breakpoint `bⱼ` of the profile and every channel.
    pub fn breakpoints(&self) -> Vec<f64> {
        let marks = self.profile.breakpoints();
        let mut out: Vec<f64> = self
            .offsets
            .iter()
            .flat_map(|&d| marks.iter().map(move |&b| (b - d) / self.speed))
            .collect();
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// `[t_a, t_b]`, the times during which every channel is inside the profile's extent
    /// (empty, `t_a > t_b`, when the offsets span more than the extent).
    pub fn on_profile(&self) -> (f64, f64) {
        let (s0, s1) = self.profile.extent();
        let lo = self.offsets.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .offsets
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        ((s0 - lo) / self.speed, (s1 - hi) / self.speed)
    }

    /// The farthest distance beyond the extent (m) at which any channel has been evaluated,
    /// `None` if every evaluation was on the profile.
    pub fn overrun(&self) -> Option<f64> {
        let d = f64::from_bits(self.overrun.load(Ordering::Relaxed));
        (d > 0.0).then_some(d)
    }
}

impl TimeInput for ProfileInput {
    fn channel_count(&self) -> usize {
        self.offsets.len()
    }

    fn eval_into(&self, t: f64, side: Side, u: &mut [f64], ud: &mut [f64]) {
        ProfileInput::eval_into(self, t, side, u, ud);
    }

    fn breakpoints(&self) -> Vec<f64> {
        ProfileInput::breakpoints(self)
    }
}

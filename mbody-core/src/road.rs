//! Road inputs: one height profile `u(t)` per input channel, with its rate `u̇(t)`.
//!
//! Every [`Profile`] is a function of time `t` (s) and gives absolute heights (m); the analyses
//! subtract the inputs `u0` they were linearized about. With `τ = t − start`:
//!
//! * [`Profile::Step`]: `u = Y H(τ)`. Its rate is the Dirac `Y δ(τ)`, which is not part of
//!   [`Profile::eval`]; it is listed by [`RoadInput::jumps`] so that the solvers treat it exactly.
//! * [`Profile::Ramp`]: `u = Y min(max(τ/T, 0), 1)`.
//! * [`Profile::HalfSine`]: `u = Y sin(πτ/T)` for `0 <= τ <= T`, else 0.
//! * [`Profile::CosineBump`]: `u = ½ Y (1 − cos(2πτ/T))` for `0 <= τ <= T`, else 0.
//! * [`Profile::Sampled`]: heights `hᵢ` at road distances `xᵢ` (strictly increasing), traversed
//!   at speed `v`: `u = interp(v τ)`, linear between the samples, `h₀` before and `h_last` after.
//! * [`Profile::EnvelopedStep`]: a tire of radius `r` rolling at speed `v` over an edge of
//!   height `Y` (`0 < Y <= r`). Its centre follows the edge with its rim: with
//!   `w = sqrt(r² − (r − Y)²)` and the distance to the edge `d = w − v τ`,
//!   `u = 0` for `d >= w`, `u = Y − r + sqrt(r² − d²)` for `0 <= d < w`, `u = Y` for `d < 0`;
//!   `u̇ = v d / sqrt(r² − d²)` in contact. `τ = 0` is the first touch.
//!
//! Bumps of a given road length `L` passed at speed `v` last `T = L / v`
//! ([`Profile::half_sine_bump`], [`Profile::cosine_bump`]). A wheel that follows another by a
//! wheelbase `b` sees the same profile `b / v` later ([`RoadInput::lagged`],
//! [`RoadInput::front_rear`]).
//!
//! **Breakpoints.** The times where `u` or `u̇` is not smooth ([`RoadInput::breakpoints`]) are
//! where the solvers end their steps. At a breakpoint, [`Side::Left`] gives the limit from
//! before and [`Side::Right`] the value after; elsewhere both agree.

use crate::error::AnalysisError;
use crate::evaluate::check_parameters;
use crate::model::{Model, State};

/// One channel's height profile (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// No input: `u = 0`.
    Zero,
    /// An ideal step of height `height` (m) at `time` (s).
    Step {
        /// The step height `Y`.
        height: f64,
        /// When it happens.
        time: f64,
    },
    /// A linear rise of `height` over `duration`, starting at `start`.
    Ramp {
        /// The total rise `Y`.
        height: f64,
        /// Start time.
        start: f64,
        /// Rise time `T > 0`.
        duration: f64,
    },
    /// A half-sine bump `Y sin(πτ/T)`.
    HalfSine {
        /// Peak height `Y`.
        height: f64,
        /// Start time.
        start: f64,
        /// Duration `T > 0`.
        duration: f64,
    },
    /// A cosine bump `½ Y (1 − cos(2πτ/T))`.
    CosineBump {
        /// Peak height `Y`.
        height: f64,
        /// Start time.
        start: f64,
        /// Duration `T > 0`.
        duration: f64,
    },
    /// A sampled road, linear between the samples.
    Sampled {
        /// When the wheel is at road distance 0.
        start: f64,
        /// Speed `v > 0` (m/s).
        speed: f64,
        /// Road distances `xᵢ` (m), strictly increasing, at least two.
        distance: Vec<f64>,
        /// Heights `hᵢ` (m) at those distances.
        height: Vec<f64>,
    },
    /// The enveloped step of a tire of radius `radius` over an edge of height `height`.
    EnvelopedStep {
        /// Edge height `Y`, `0 < Y <= r`.
        height: f64,
        /// Tire radius `r`.
        radius: f64,
        /// Speed `v > 0`.
        speed: f64,
        /// Time of the first touch.
        start: f64,
    },
}

/// Which one-sided value to take at a breakpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The limit from earlier times.
    Left,
    /// The value from later times (the profiles are right-continuous).
    Right,
}

/// An ideal step: `u` of `channel` jumps by `height` at `time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    /// When (s).
    pub time: f64,
    /// The input channel.
    pub channel: usize,
    /// The jump of `u` (m).
    pub height: f64,
}

#[derive(PartialEq)]
enum Piece {
    Before,
    Inside,
    After,
}

/// Where `τ` lies relative to `[a, b]`, the boundaries taken from `side`.
fn piece(tau: f64, a: f64, b: f64, side: Side) -> Piece {
    let (before, after) = match side {
        Side::Right => (tau < a, tau >= b),
        Side::Left => (tau <= a, tau > b),
    };
    if before {
        Piece::Before
    } else if after {
        Piece::After
    } else {
        Piece::Inside
    }
}

fn invalid(option: &'static str, value: f64, expected: &'static str) -> AnalysisError {
    AnalysisError::InvalidOption {
        option,
        value: value.to_string(),
        expected,
    }
}

fn finite(option: &'static str, value: f64) -> Result<(), AnalysisError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(option, value, "a finite number"))
    }
}

fn positive(option: &'static str, value: f64) -> Result<(), AnalysisError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(option, value, "a positive finite number"))
    }
}

impl Profile {
    /// A half-sine bump of road length `length` passed at `speed`, starting at `start`.
    pub fn half_sine_bump(height: f64, length: f64, speed: f64, start: f64) -> Self {
        Profile::HalfSine {
            height,
            start,
            duration: length / speed,
        }
    }

    /// A cosine bump of road length `length` passed at `speed`, starting at `start`.
    pub fn cosine_bump(height: f64, length: f64, speed: f64, start: f64) -> Self {
        Profile::CosineBump {
            height,
            start,
            duration: length / speed,
        }
    }

    /// Checks that every number can work (finite, positive durations and speeds, increasing
    /// sample distances, `0 < Y <= r`).
    pub fn validate(&self) -> Result<(), AnalysisError> {
        match self {
            Profile::Zero => Ok(()),
            Profile::Step { height, time } => {
                finite("step height", *height)?;
                finite("step time", *time)
            }
            Profile::Ramp {
                height,
                start,
                duration,
            }
            | Profile::HalfSine {
                height,
                start,
                duration,
            }
            | Profile::CosineBump {
                height,
                start,
                duration,
            } => {
                finite("profile height", *height)?;
                finite("profile start", *start)?;
                positive("profile duration", *duration)
            }
            Profile::Sampled {
                start,
                speed,
                distance,
                height,
            } => {
                finite("sampled start", *start)?;
                positive("sampled speed", *speed)?;
                if distance.len() < 2 || distance.len() != height.len() {
                    return Err(AnalysisError::InvalidOption {
                        option: "sampled profile",
                        value: format!("{} distances, {} heights", distance.len(), height.len()),
                        expected: "as many heights as distances, at least two",
                    });
                }
                for (&x, &h) in distance.iter().zip(height) {
                    finite("sampled distance", x)?;
                    finite("sampled height", h)?;
                }
                if let Some(w) = distance.windows(2).find(|w| w[1] <= w[0]) {
                    return Err(invalid(
                        "sampled distance",
                        w[1],
                        "strictly increasing distances",
                    ));
                }
                Ok(())
            }
            Profile::EnvelopedStep {
                height,
                radius,
                speed,
                start,
            } => {
                positive("enveloped step radius", *radius)?;
                positive("enveloped step speed", *speed)?;
                finite("enveloped step start", *start)?;
                if !(height.is_finite() && *height > 0.0 && height <= radius) {
                    return Err(invalid(
                        "enveloped step height",
                        *height,
                        "positive and at most the tire radius",
                    ));
                }
                Ok(())
            }
        }
    }

    /// The same profile `delay` seconds later.
    pub fn delayed(&self, delay: f64) -> Self {
        let mut p = self.clone();
        match &mut p {
            Profile::Zero => {}
            Profile::Step { time, .. } => *time += delay,
            Profile::Ramp { start, .. }
            | Profile::HalfSine { start, .. }
            | Profile::CosineBump { start, .. }
            | Profile::Sampled { start, .. }
            | Profile::EnvelopedStep { start, .. } => *start += delay,
        }
        p
    }

    /// `(u, u̇)` at `t`, one-sided at a breakpoint; the Dirac of a step is left out.
    pub fn eval(&self, t: f64, side: Side) -> (f64, f64) {
        use std::f64::consts::PI;
        match self {
            Profile::Zero => (0.0, 0.0),
            Profile::Step { height, time } => {
                let on = match side {
                    Side::Right => t >= *time,
                    Side::Left => t > *time,
                };
                (if on { *height } else { 0.0 }, 0.0)
            }
            Profile::Ramp {
                height,
                start,
                duration,
            } => match piece(t - start, 0.0, *duration, side) {
                Piece::Before => (0.0, 0.0),
                Piece::Inside => (height * (t - start) / duration, height / duration),
                Piece::After => (*height, 0.0),
            },
            Profile::HalfSine {
                height,
                start,
                duration,
            } => match piece(t - start, 0.0, *duration, side) {
                Piece::Inside => {
                    let a = PI * (t - start) / duration;
                    (height * a.sin(), height * PI / duration * a.cos())
                }
                _ => (0.0, 0.0),
            },
            Profile::CosineBump {
                height,
                start,
                duration,
            } => match piece(t - start, 0.0, *duration, side) {
                Piece::Inside => {
                    let a = 2.0 * PI * (t - start) / duration;
                    (
                        0.5 * height * (1.0 - a.cos()),
                        height * PI / duration * a.sin(),
                    )
                }
                _ => (0.0, 0.0),
            },
            Profile::Sampled {
                start,
                speed,
                distance,
                height,
            } => sampled(*start, *speed, distance, height, t, side),
            Profile::EnvelopedStep {
                height,
                radius,
                speed,
                start,
            } => {
                let w = enveloped_width(*height, *radius);
                match piece(t - start, 0.0, w / speed, side) {
                    Piece::Before => (0.0, 0.0),
                    Piece::Inside => {
                        let d = w - speed * (t - start);
                        let root = (radius * radius - d * d).max(0.0).sqrt();
                        let rate = if root > 0.0 { speed * d / root } else { 0.0 };
                        (height - radius + root, rate)
                    }
                    Piece::After => (*height, 0.0),
                }
            }
        }
    }

    fn breakpoints(&self, out: &mut Vec<f64>) {
        match self {
            Profile::Zero => {}
            Profile::Step { time, .. } => out.push(*time),
            Profile::Ramp {
                start, duration, ..
            }
            | Profile::HalfSine {
                start, duration, ..
            }
            | Profile::CosineBump {
                start, duration, ..
            } => out.extend([*start, start + duration]),
            Profile::Sampled {
                start,
                speed,
                distance,
                ..
            } => out.extend(distance.iter().map(|x| start + x / speed)),
            Profile::EnvelopedStep {
                height,
                radius,
                speed,
                start,
            } => out.extend([*start, start + enveloped_width(*height, *radius) / speed]),
        }
    }
}

/// The horizontal length `w = sqrt(r² − (r − Y)²)` of the enveloped step.
pub fn enveloped_width(height: f64, radius: f64) -> f64 {
    (radius * radius - (radius - height).powi(2))
        .max(0.0)
        .sqrt()
}

fn sampled(start: f64, speed: f64, xs: &[f64], hs: &[f64], t: f64, side: Side) -> (f64, f64) {
    // Unvalidated input (the fields are public) gives a value, never a panic.
    let len = xs.len().min(hs.len());
    let (xs, hs) = (&xs[..len], &hs[..len]);
    let (Some(&x0), Some(&xl), Some(&h0), Some(&hl)) =
        (xs.first(), xs.last(), hs.first(), hs.last())
    else {
        return (0.0, 0.0);
    };
    let x = speed * (t - start);
    let i = match piece(x, x0, xl, side) {
        Piece::Before => return (h0, 0.0),
        Piece::After => return (hl, 0.0),
        Piece::Inside => match side {
            Side::Right => xs.partition_point(|&k| k <= x),
            Side::Left => xs.partition_point(|&k| k < x),
        },
    };
    if len < 2 {
        return (h0, 0.0);
    }
    let i = i.clamp(1, len - 1) - 1;
    let slope = (hs[i + 1] - hs[i]) / (xs[i + 1] - xs[i]);
    (hs[i] + slope * (x - xs[i]), slope * speed)
}

/// The inputs of every channel of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadInput {
    channels: Vec<Profile>,
}

impl RoadInput {
    /// One profile per input channel, each checked with [`Profile::validate`].
    pub fn new(channels: Vec<Profile>) -> Result<Self, AnalysisError> {
        for c in &channels {
            c.validate()?;
        }
        Ok(RoadInput { channels })
    }

    /// The same profile on every channel, channel `i` delayed by `delays[i]` (s).
    pub fn lagged(profile: &Profile, delays: &[f64]) -> Result<Self, AnalysisError> {
        for &d in delays {
            finite("delay", d)?;
        }
        Self::new(delays.iter().map(|&d| profile.delayed(d)).collect())
    }

    /// Two channels, front then rear: the rear sees the profile `wheelbase / speed` later.
    pub fn front_rear(
        profile: &Profile,
        wheelbase: f64,
        speed: f64,
    ) -> Result<Self, AnalysisError> {
        positive("speed", speed)?;
        finite("wheelbase", wheelbase)?;
        Self::lagged(profile, &[0.0, wheelbase / speed])
    }

    /// The profiles, one per channel.
    pub fn channels(&self) -> &[Profile] {
        &self.channels
    }

    /// Writes `u(t)` and `u̇(t)` (Diracs left out) into `u`, `ud` (lengths: the channel count;
    /// extra entries are left alone).
    pub fn eval_into(&self, t: f64, side: Side, u: &mut [f64], ud: &mut [f64]) {
        for ((c, u), ud) in self.channels.iter().zip(u.iter_mut()).zip(ud.iter_mut()) {
            (*u, *ud) = c.eval(t, side);
        }
    }

    /// `u(t)`, right-continuous.
    pub fn values(&self, t: f64) -> Vec<f64> {
        self.channels
            .iter()
            .map(|c| c.eval(t, Side::Right).0)
            .collect()
    }

    /// `u̇(t)` without the Diracs, right-continuous.
    pub fn rates(&self, t: f64) -> Vec<f64> {
        self.channels
            .iter()
            .map(|c| c.eval(t, Side::Right).1)
            .collect()
    }

    /// The ideal steps, by time.
    pub fn jumps(&self) -> Vec<Jump> {
        let mut out: Vec<Jump> = self
            .channels
            .iter()
            .enumerate()
            .filter_map(|(channel, c)| match c {
                Profile::Step { height, time } => Some(Jump {
                    time: *time,
                    channel,
                    height: *height,
                }),
                _ => None,
            })
            .collect();
        out.sort_by(|a, b| a.time.total_cmp(&b.time));
        out
    }

    /// Every time where some `u` or `u̇` is not smooth, ascending, without repeats.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for c in &self.channels {
            c.breakpoints(&mut out);
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }
}

/// Positions `x, y` of every point of `model` at `q` (length `2 x points`), checked finite.
pub fn point_positions<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Vec<f64>, AnalysisError> {
    check_parameters(model, p)?;
    let points = &model.info().points;
    let mut out = vec![0.0; 2 * points.len()];
    model.points(p, &State::configuration(q), scratch, &mut out)?;
    if let Some((index, &value)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "point position",
            name: points.get(index / 2).map_or("?", |n| &n.name).to_string(),
            index,
            value,
        });
    }
    Ok(out)
}

/// Index of the point `name`, or the typed error listing the valid names.
pub fn point_index<M: Model>(model: &M, name: &str) -> Result<usize, AnalysisError> {
    let info = model.info();
    info.point_index(name)
        .ok_or_else(|| AnalysisError::UnknownPoint {
            name: name.to_string(),
            valid: info.points.iter().map(|p| p.name.clone()).collect(),
        })
}

/// `|x_a − x_b|`, the horizontal distance between the points `a` and `b` at `q`: the wheelbase
/// when `a`, `b` are the tire centres.
pub fn horizontal_distance<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    a: &str,
    b: &str,
) -> Result<f64, AnalysisError> {
    let (ia, ib) = (point_index(model, a)?, point_index(model, b)?);
    let pos = point_positions(model, p, q, &mut model.scratch())?;
    Ok((pos[2 * ia] - pos[2 * ib]).abs())
}

/// A model's time inputs as [`crate::simulate()`] reads them: `u(t)` and `u̇(t)` per channel,
/// the times where they are not smooth, the ideal steps and, for a road under contacts that
/// move along it, the [`Terrain`](crate::terrain::Terrain).
///
/// [`RoadInput`] (time profiles with breakpoints and steps), [`ProfileInput`] (a road profile
/// under wheels at fixed offsets) and [`Terrain`](crate::terrain::Terrain) (the same under
/// contacts at their current positions) implement it.
///
/// [`ProfileInput`]: crate::profile_input::ProfileInput
pub trait TimeInput {
    /// The number of channels (the model's inputs).
    fn channel_count(&self) -> usize;

    /// Writes `u(t)` and `u̇(t)` (Diracs left out) into `u`, `ud`, one-sided at a breakpoint
    /// ([`Side`]). For a terrain: with every contact at its reference position.
    fn eval_into(&self, t: f64, side: Side, u: &mut [f64], ud: &mut [f64]);

    /// Every time where some `u` or `u̇` is not continuous, ascending, without repeats: the
    /// simulation ends a step and restarts its integrator at each.
    fn breakpoints(&self) -> Vec<f64>;

    /// The ideal steps, by time (none unless the input has steps).
    fn jumps(&self) -> Vec<Jump> {
        Vec::new()
    }

    /// The terrain, when the inputs depend on where the model's contacts are.
    fn terrain(&self) -> Option<&crate::terrain::Terrain> {
        None
    }
}

impl TimeInput for RoadInput {
    fn channel_count(&self) -> usize {
        self.channels.len()
    }

    fn eval_into(&self, t: f64, side: Side, u: &mut [f64], ud: &mut [f64]) {
        RoadInput::eval_into(self, t, side, u, ud);
    }

    fn breakpoints(&self) -> Vec<f64> {
        RoadInput::breakpoints(self)
    }

    fn jumps(&self) -> Vec<Jump> {
        RoadInput::jumps(self)
    }
}

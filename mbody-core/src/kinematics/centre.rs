//! Instant centres of one link relative to another, from two points' velocities.
//!
//! For two points `P₁, P₂` of a link with velocities `v₁, v₂` (per unit driver rate) its angular
//! velocity is `ω = (P₂ − P₁) × (v₂ − v₁) / |P₂ − P₁|²`. Relative to a link `A` (two points
//! `Q₁, Q₂`, velocities `u₁, u₂`, angular velocity `ω_A`), the relative velocity of `P₁` is
//! `v_rel = v₁ − u₁ − ω_A ẑ × (P₁ − Q₁)` and `ω_rel = ω − ω_A`. The relative motion is a rotation
//! about the instant centre `I = P₁ + ẑ × v_rel / ω_rel`. Where `|ω_rel| |P₂ − P₁|` is below
//! 10⁻⁹ of `|v_rel|` (or of the fastest point's speed, if larger) the links translate relative
//! to each other (they are parallel): the instant centre is at infinity, in the direction
//! `ẑ × v_rel`, and [`InstantCentre::AtInfinity`] says so; where `|v_rel|` too is below 10⁻⁹ of
//! the fastest point's speed, the links do not move relative to each other
//! ([`InstantCentre::NoRelativeMotion`]). The bench holds the frame, so relative to the frame
//! the velocities are the points' own.

use super::bench::Sweep;
use super::error::KinematicsError;

/// Relative angular velocity, as a fraction of the relative velocity over the link's size,
/// below which the relative motion is a translation.
const PARALLEL: f64 = 1e-9;

/// The instant centre of a link relative to another at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InstantCentre {
    /// At a finite point `[x, y]` (m).
    At([f64; 2]),
    /// At infinity: the links are parallel and translate relative to each other; the centre
    /// lies along the unit direction given (perpendicular to the relative velocity).
    AtInfinity {
        /// The direction in which the centre lies.
        direction: [f64; 2],
    },
    /// The links do not move relative to each other at this position.
    NoRelativeMotion,
}

impl InstantCentre {
    /// The centre in homogeneous coordinates: `[x, y, 1]`, or `[dx, dy, 0]` at infinity;
    /// `None` without relative motion.
    pub fn homogeneous(&self) -> Option<[f64; 3]> {
        match *self {
            InstantCentre::At([x, y]) => Some([x, y, 1.0]),
            InstantCentre::AtInfinity { direction } => Some([direction[0], direction[1], 0.0]),
            InstantCentre::NoRelativeMotion => None,
        }
    }
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl Sweep {
    /// The instant centre of the link through the points `link` relative to the link through
    /// the points `relative_to` (`None`: relative to the held frame, the bench's ground), at
    /// every position.
    pub fn instant_centre(
        &self,
        link: (&str, &str),
        relative_to: Option<(&str, &str)>,
    ) -> Result<Vec<InstantCentre>, KinematicsError> {
        let (p1, p2) = (self.point_index(link.0)?, self.point_index(link.1)?);
        let other = match relative_to {
            Some((a, b)) => Some((self.point_index(a)?, self.point_index(b)?)),
            None => None,
        };
        let mut out = Vec::with_capacity(self.positions.len());
        for pos in &self.positions {
            let at = |i: usize| [pos.points[2 * i], pos.points[2 * i + 1]];
            let vel = |i: usize| [pos.dpoints[2 * i], pos.dpoints[2 * i + 1]];
            let omega = |a: usize, b: usize| -> Result<f64, KinematicsError> {
                let r = [at(b)[0] - at(a)[0], at(b)[1] - at(a)[1]];
                let dv = [vel(b)[0] - vel(a)[0], vel(b)[1] - vel(a)[1]];
                let rr = r[0] * r[0] + r[1] * r[1];
                if rr == 0.0 {
                    return Err(KinematicsError::Degenerate {
                        what: "the two points of a link coincide, so they do not give its rotation",
                        driver: pos.driver,
                    });
                }
                Ok(cross(r, dv) / rr)
            };
            let (x1, v1) = (at(p1), vel(p1));
            let mut w = omega(p1, p2)?;
            let mut v = v1;
            if let Some((q1, q2)) = other {
                let wa = omega(q1, q2)?;
                let (xq, uq) = (at(q1), vel(q1));
                let r = [x1[0] - xq[0], x1[1] - xq[1]];
                v = [v1[0] - uq[0] + wa * r[1], v1[1] - uq[1] - wa * r[0]];
                w -= wa;
            }
            let size = (at(p2)[0] - x1[0]).hypot(at(p2)[1] - x1[1]);
            let speed = v[0].hypot(v[1]);
            let scale = pos.dpoints.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
            out.push(if w.abs() * size <= PARALLEL * speed.max(scale) {
                if speed <= PARALLEL * scale {
                    InstantCentre::NoRelativeMotion
                } else {
                    InstantCentre::AtInfinity {
                        direction: [-v[1] / speed, v[0] / speed],
                    }
                }
            } else {
                InstantCentre::At([x1[0] - v[1] / w, x1[1] + v[0] / w])
            });
        }
        Ok(out)
    }
}

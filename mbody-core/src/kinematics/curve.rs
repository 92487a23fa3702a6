//! The curves over the travel, each with its first and second derivatives with respect to the
//! driver `e`: coordinates, points' paths, distances, wheel travel; and the ratios of a shock's
//! length `s` to the wheel travel `w`.
//!
//! A distance `s = |d|`, `d = A − B`: `s' = d·d'/s`, `s'' = (d'·d' + d·d'')/s − (d·d')²/s³`.
//!
//! Against the wheel travel, by the chain rule: `ds/dw = s'/w'`,
//! `d²s/dw² = (s'' w' − s' w'')/w'³`. The shock's stroke is its shortening, so the **motion
//! ratio** is `−ds/dw` (shock stroke per wheel travel, positive where the shock shortens as the
//! wheel rises) and the **leverage ratio** its reciprocal `−dw/ds`. The **wheel rate** of a shock
//! spring of tension `F_s(s)` (positive when it pulls, `F_s = dV/ds`) and stiffness
//! `k(s) = dF_s/ds` is `d²V/dw² = k (ds/dw)² + F_s d²s/dw²`, and the force it needs at the
//! wheel `dV/dw = F_s ds/dw`.

use super::bench::Sweep;
use super::error::KinematicsError;
use crate::error::AnalysisError;

/// A quantity over the travel: its value and its first and second derivatives with respect to
/// the driver, one entry per position.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Curve {
    /// The values.
    pub value: Vec<f64>,
    /// The first derivatives.
    pub d: Vec<f64>,
    /// The second derivatives.
    pub dd: Vec<f64>,
}

impl Curve {
    fn with_capacity(len: usize) -> Self {
        Curve {
            value: Vec::with_capacity(len),
            d: Vec::with_capacity(len),
            dd: Vec::with_capacity(len),
        }
    }

    pub(super) fn push(&mut self, value: f64, d: f64, dd: f64) {
        self.value.push(value);
        self.d.push(d);
        self.dd.push(dd);
    }
}

/// A point's path: its two coordinates as curves.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointPath {
    /// Horizontal.
    pub x: Curve,
    /// Vertical.
    pub y: Curve,
}

/// The ratios of a shock's length to the wheel travel, position by position.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionRatios {
    /// The shock's length `s`.
    pub shock_length: Vec<f64>,
    /// `ds/dw`.
    pub ds_dw: Vec<f64>,
    /// `d²s/dw²`.
    pub d2s_dw2: Vec<f64>,
    /// The motion ratio, shock stroke per wheel travel: `−ds/dw`.
    pub motion_ratio: Vec<f64>,
    /// The leverage ratio, wheel travel per shock stroke: `−dw/ds`.
    pub leverage_ratio: Vec<f64>,
}

impl SuspensionRatios {
    /// The ratios of `shock` (a length) to `travel`, both over the same sweep.
    pub fn new(
        sweep: &Sweep,
        shock: &Curve,
        travel: &Curve,
    ) -> Result<SuspensionRatios, KinematicsError> {
        let len = sweep.positions.len();
        if shock.value.len() != len || travel.value.len() != len {
            return Err(AnalysisError::InvalidOption {
                option: "curves",
                value: format!(
                    "{} and {} values for {len} positions",
                    shock.value.len(),
                    travel.value.len()
                ),
                expected: "curves of this sweep",
            }
            .into());
        }
        let mut r = SuspensionRatios {
            shock_length: shock.value.clone(),
            ds_dw: Vec::with_capacity(len),
            d2s_dw2: Vec::with_capacity(len),
            motion_ratio: Vec::with_capacity(len),
            leverage_ratio: Vec::with_capacity(len),
        };
        for (k, position) in sweep.positions.iter().enumerate() {
            let (s1, s2, w1, w2) = (shock.d[k], shock.dd[k], travel.d[k], travel.dd[k]);
            if w1 == 0.0 {
                return Err(KinematicsError::Stationary {
                    what: "wheel travel",
                    driver: position.driver,
                });
            }
            if s1 == 0.0 {
                return Err(KinematicsError::Stationary {
                    what: "shock length",
                    driver: position.driver,
                });
            }
            r.ds_dw.push(s1 / w1);
            r.d2s_dw2.push((s2 * w1 - s1 * w2) / (w1 * w1 * w1));
            r.motion_ratio.push(-s1 / w1);
            r.leverage_ratio.push(-w1 / s1);
        }
        Ok(r)
    }

    /// The wheel rate `k (ds/dw)² + F_s d²s/dw²` of a shock spring given as
    /// `spring(s) = (F_s, k)`: its tension (N, positive when it pulls) and its stiffness
    /// `dF_s/ds` (N/m) at the length `s`.
    pub fn wheel_rate(&self, spring: impl Fn(f64) -> (f64, f64)) -> Vec<f64> {
        (0..self.shock_length.len())
            .map(|k| {
                let (force, stiffness) = spring(self.shock_length[k]);
                stiffness * self.ds_dw[k] * self.ds_dw[k] + force * self.d2s_dw2[k]
            })
            .collect()
    }

    /// The force at the wheel that balances the shock spring, `dV/dw = F_s ds/dw` (N, positive
    /// where the spring resists the wheel's rise).
    pub fn wheel_force(&self, spring: impl Fn(f64) -> (f64, f64)) -> Vec<f64> {
        (0..self.shock_length.len())
            .map(|k| spring(self.shock_length[k]).0 * self.ds_dw[k])
            .collect()
    }
}

impl Sweep {
    /// The coordinate `name` over the travel (exact derivatives).
    pub fn coordinate(&self, name: &str) -> Result<Curve, KinematicsError> {
        let i = self
            .coordinates
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| AnalysisError::UnknownCoordinate {
                name: name.to_string(),
                valid: self.coordinates.clone(),
            })?;
        let mut c = Curve::with_capacity(self.positions.len());
        for p in &self.positions {
            c.push(p.q[i], p.dq[i], p.ddq[i]);
        }
        Ok(c)
    }

    pub(super) fn point_index(&self, name: &str) -> Result<usize, KinematicsError> {
        self.points.iter().position(|p| p == name).ok_or_else(|| {
            AnalysisError::UnknownPoint {
                name: name.to_string(),
                valid: self.points.clone(),
            }
            .into()
        })
    }

    /// The path of the point `name` (`body.point`, or `body` for its centre).
    pub fn point(&self, name: &str) -> Result<PointPath, KinematicsError> {
        let i = self.point_index(name)?;
        let mut path = PointPath {
            x: Curve::with_capacity(self.positions.len()),
            y: Curve::with_capacity(self.positions.len()),
        };
        for p in &self.positions {
            path.x
                .push(p.points[2 * i], p.dpoints[2 * i], p.ddpoints[2 * i]);
            path.y.push(
                p.points[2 * i + 1],
                p.dpoints[2 * i + 1],
                p.ddpoints[2 * i + 1],
            );
        }
        Ok(path)
    }

    /// The distance between the points `a` and `b` (a shock's length).
    pub fn distance(&self, a: &str, b: &str) -> Result<Curve, KinematicsError> {
        let (pa, pb) = (self.point(a)?, self.point(b)?);
        let mut c = Curve::with_capacity(self.positions.len());
        for (k, p) in self.positions.iter().enumerate() {
            let d = [pa.x.value[k] - pb.x.value[k], pa.y.value[k] - pb.y.value[k]];
            let d1 = [pa.x.d[k] - pb.x.d[k], pa.y.d[k] - pb.y.d[k]];
            let d2 = [pa.x.dd[k] - pb.x.dd[k], pa.y.dd[k] - pb.y.dd[k]];
            let s = d[0].hypot(d[1]);
            if s == 0.0 {
                return Err(KinematicsError::Degenerate {
                    what: "the two points coincide, so their distance has no derivative",
                    driver: p.driver,
                });
            }
            let dd1 = d[0] * d1[0] + d[1] * d1[1];
            let s1 = dd1 / s;
            let s2 = (d1[0] * d1[0] + d1[1] * d1[1] + d[0] * d2[0] + d[1] * d2[1]) / s
                - dd1 * dd1 / (s * s * s);
            c.push(s, s1, s2);
        }
        Ok(c)
    }

    /// The wheel travel of the point `axle`: its rise from the first position, perpendicular
    /// to the ground line (world `y`, the frame held at its attitude).
    pub fn wheel_travel(&self, axle: &str) -> Result<Curve, KinematicsError> {
        let mut y = self.point(axle)?.y;
        let first = y.value[0];
        for v in &mut y.value {
            *v -= first;
        }
        Ok(y)
    }
}

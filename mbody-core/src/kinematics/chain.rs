//! The chain's upper run over the travel: chain growth, pedal kickback and anti-squat.
//!
//! **The upper run** is the outer common tangent, above both sprockets, of the chainring
//! (centre `C₁`, pitch radius `r₁`) and the cog (centre `C₂`, the rear axle, radius `r₂`). With
//! `d = C₂ − C₁`, `L = |d|` and `n` the run's upward unit normal, `n·C₁ + r₁ = n·C₂ + r₂`, so
//! `n·d = r₁ − r₂`: `n` makes the angle `ψ = φ + τ acos k` with `φ` the angle of `d`,
//! `k = (r₁ − r₂)/L` and `τ = ±1` the side that puts the run above. It touches the sprockets at
//! `C₁ + r₁ n` and `C₂ + r₂ n`, and its length is `ℓ = √(L² − (r₁ − r₂)²)`. With the driver's
//! derivatives of `d`: `L' = d·d'/L`, `φ' = d × d'/L²`, `k' = −(r₁ − r₂) L'/L²` and
//! `ψ' = φ' − τ k'/√(1 − k²)`, `ℓ' = L L'/ℓ` (the second derivatives likewise).
//!
//! **Chain growth** is `ℓ − ℓ₀`, the change of the upper run from the first position (the
//! distance from the bottom bracket to the axle is [`Sweep::distance`]).
//!
//! **Pedal kickback** is the chainring's backward rotation while the suspension moves with the
//! rear wheel not turning (the frame held). The chain between a link fixed on the cog and one
//! fixed on the chainring keeps its length: `σ r₂ (ψ − a₂) + ℓ + σ r₁ (β − ψ)` with `σ` the
//! sense in which the chain wraps the sprockets (`σ = sign(n × t)`, `t` the run's direction from
//! the cog to the chainring), `a₂` fixed and `β` the chainring's angle. So the chainring turns
//! back by `κ = (ℓ − ℓ₀ − σ (r₁ − r₂)(ψ − ψ₀)) / r₁` (rad).
//!
//! **Anti-squat** by the standard construction: the line through the rear axle and the instant
//! centre of the link that carries the axle (relative to the frame) meets the upper run at the
//! point `X`; the line from the rear tire's contact point (the axle less the rear tire's radius,
//! straight down) through `X` is read where it crosses the vertical through the front contact;
//! its height above the ground line (horizontal through the rear contact), divided by the
//! centre of mass's height above it, is the anti-squat, in percent. Lines and points are taken
//! in homogeneous coordinates, so a centre or a crossing at infinity (parallel lines) needs no
//! special case; a construction without a crossing is a [`KinematicsError::Degenerate`].

use super::bench::Sweep;
use super::centre::InstantCentre;
use super::curve::Curve;
use super::error::KinematicsError;
use crate::error::AnalysisError;

/// Homogeneous vectors whose cross product is below this fraction of the product of their
/// norms are parallel (the same point, or the same line).
const PARALLEL: f64 = 1e-12;

/// A chainring and a cog: their centres (points of the model) and pitch radii.
#[derive(Debug, Clone, PartialEq)]
pub struct Drivetrain {
    /// The chainring's centre, the bottom bracket: a point of the frame.
    pub chainring: String,
    /// The chainring's pitch radius (m).
    pub chainring_radius: f64,
    /// The cog's centre, the rear axle.
    pub cog: String,
    /// The cog's pitch radius (m) (one gear).
    pub cog_radius: f64,
}

/// The upper chain run at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRun {
    /// Where it leaves the chainring.
    pub chainring_point: [f64; 2],
    /// Where it leaves the cog.
    pub cog_point: [f64; 2],
    /// Its length `ℓ` (m).
    pub length: f64,
    /// The angle `ψ` of its upward normal (rad).
    pub normal_angle: f64,
}

/// The anti-squat construction's data besides the drivetrain.
#[derive(Debug, Clone, PartialEq)]
pub struct AntiSquat {
    /// The gear.
    pub drivetrain: Drivetrain,
    /// Two points of the link that carries the rear axle (for a Horst link the seatstay).
    pub axle_link: (String, String),
    /// The rear tire's radius: its contact point is this far straight below the cog's centre.
    pub rear_radius: f64,
    /// A point straight above the front contact (the front axle).
    pub front_contact: String,
    /// The centre of mass of the bike and rider, world `[x, y]` (m) with the frame as held.
    pub centre_of_mass: [f64; 2],
}

/// The anti-squat at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntiSquatPoint {
    /// The anti-squat, in percent of the centre of mass's height.
    pub percent: f64,
    /// The instant centre of the axle's link relative to the frame.
    pub instant_centre: InstantCentre,
    /// The height of the anti-squat line at the front contact's vertical, above the ground line
    /// (m).
    pub line_height: f64,
    /// The centre of mass's height above the ground line (m).
    pub centre_of_mass_height: f64,
}

/// The run and its derivatives at one position.
struct RunAt {
    run: ChainRun,
    /// `ℓ, ℓ', ℓ''`.
    length: [f64; 3],
    /// `ψ, ψ', ψ''`.
    angle: [f64; 3],
    /// The wrap sense `σ`.
    sense: f64,
}

fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm3(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The line through, or the crossing of, `a` and `b`, scaled to unit length; `None` where they
/// are parallel.
fn join(a: [f64; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let c = cross3(a, b);
    let nc = norm3(c);
    if nc <= PARALLEL * norm3(a) * norm3(b) || !nc.is_finite() {
        None
    } else {
        Some([c[0] / nc, c[1] / nc, c[2] / nc])
    }
}

impl Drivetrain {
    fn check(&self) -> Result<(), KinematicsError> {
        for (option, r) in [
            ("drivetrain.chainring_radius", self.chainring_radius),
            ("drivetrain.cog_radius", self.cog_radius),
        ] {
            if !(r > 0.0 && r.is_finite()) {
                return Err(AnalysisError::InvalidOption {
                    option,
                    value: format!("{r}"),
                    expected: "a positive pitch radius in m",
                }
                .into());
            }
        }
        Ok(())
    }
}

impl Sweep {
    fn runs(&self, drive: &Drivetrain) -> Result<Vec<RunAt>, KinematicsError> {
        drive.check()?;
        let (ring, cog) = (self.point(&drive.chainring)?, self.point(&drive.cog)?);
        let (r1, r2) = (drive.chainring_radius, drive.cog_radius);
        let dr = r1 - r2;
        let mut out = Vec::with_capacity(self.positions.len());
        for (i, pos) in self.positions.iter().enumerate() {
            let c1 = [ring.x.value[i], ring.y.value[i]];
            let c2 = [cog.x.value[i], cog.y.value[i]];
            let d = [c2[0] - c1[0], c2[1] - c1[1]];
            let d1 = [cog.x.d[i] - ring.x.d[i], cog.y.d[i] - ring.y.d[i]];
            let d2 = [cog.x.dd[i] - ring.x.dd[i], cog.y.dd[i] - ring.y.dd[i]];
            let l = d[0].hypot(d[1]);
            if l <= dr.abs() {
                return Err(KinematicsError::Degenerate {
                    what: "the chainring and the cog overlap, so they have no common tangent",
                    driver: pos.driver,
                });
            }
            let dd1 = d[0] * d1[0] + d[1] * d1[1];
            let l1 = dd1 / l;
            let l2 = (d1[0] * d1[0] + d1[1] * d1[1] + d[0] * d2[0] + d[1] * d2[1]) / l
                - dd1 * dd1 / (l * l * l);
            let phi = d[1].atan2(d[0]);
            let c = cross2(d, d1);
            let phi1 = c / (l * l);
            let phi2 = cross2(d, d2) / (l * l) - 2.0 * c * dd1 / (l * l * l * l);
            let k = dr / l;
            let k1 = -dr * l1 / (l * l);
            let k2 = -dr * (l2 / (l * l) - 2.0 * l1 * l1 / (l * l * l));
            let root = (1.0 - k * k).sqrt();
            // The side whose normal points up.
            let tau = if (phi + k.acos()).sin() >= (phi - k.acos()).sin() {
                1.0
            } else {
                -1.0
            };
            let psi = phi + tau * k.acos();
            let psi1 = phi1 - tau * k1 / root;
            let psi2 = phi2 - tau * (k2 / root + k * k1 * k1 / (root * root * root));
            let n = [psi.cos(), psi.sin()];
            let length = (l * l - dr * dr).sqrt();
            let length1 = l * l1 / length;
            let length2 =
                (l1 * l1 + l * l2) / length - (l * l1) * (l * l1) / (length * length * length);
            let t1 = [c1[0] + r1 * n[0], c1[1] + r1 * n[1]];
            let t2 = [c2[0] + r2 * n[0], c2[1] + r2 * n[1]];
            let sense = cross2(n, [t1[0] - t2[0], t1[1] - t2[1]]).signum();
            out.push(RunAt {
                run: ChainRun {
                    chainring_point: t1,
                    cog_point: t2,
                    length,
                    normal_angle: psi,
                },
                length: [length, length1, length2],
                angle: [psi, psi1, psi2],
                sense,
            });
        }
        Ok(out)
    }

    /// The upper chain run at every position.
    pub fn chain_run(&self, drive: &Drivetrain) -> Result<Vec<ChainRun>, KinematicsError> {
        Ok(self.runs(drive)?.into_iter().map(|r| r.run).collect())
    }

    /// The chain growth `ℓ − ℓ₀` of the upper run (m).
    pub fn chain_growth(&self, drive: &Drivetrain) -> Result<Curve, KinematicsError> {
        let runs = self.runs(drive)?;
        let first = runs[0].length[0];
        let mut c = Curve::default();
        for r in &runs {
            c.push(r.length[0] - first, r.length[1], r.length[2]);
        }
        Ok(c)
    }

    /// The pedal kickback `κ` (rad, positive backward) with the rear wheel not turning.
    pub fn pedal_kickback(&self, drive: &Drivetrain) -> Result<Curve, KinematicsError> {
        let runs = self.runs(drive)?;
        let (l0, psi0) = (runs[0].length[0], runs[0].angle[0]);
        let (r1, dr) = (
            drive.chainring_radius,
            drive.chainring_radius - drive.cog_radius,
        );
        let mut c = Curve::default();
        for r in &runs {
            let s = r.sense;
            c.push(
                (r.length[0] - l0 - s * dr * (r.angle[0] - psi0)) / r1,
                (r.length[1] - s * dr * r.angle[1]) / r1,
                (r.length[2] - s * dr * r.angle[2]) / r1,
            );
        }
        Ok(c)
    }

    /// The anti-squat at every position, by the construction of the module docs.
    pub fn anti_squat(&self, a: &AntiSquat) -> Result<Vec<AntiSquatPoint>, KinematicsError> {
        if !(a.rear_radius > 0.0 && a.rear_radius.is_finite()) {
            return Err(AnalysisError::InvalidOption {
                option: "rear_radius",
                value: format!("{}", a.rear_radius),
                expected: "the rear tire's positive radius in m",
            }
            .into());
        }
        if !a.centre_of_mass.iter().all(|v| v.is_finite()) {
            return Err(AnalysisError::InvalidOption {
                option: "centre_of_mass",
                value: format!("{:?}", a.centre_of_mass),
                expected: "a finite point [x, y] in m",
            }
            .into());
        }
        let runs = self.runs(&a.drivetrain)?;
        let centres =
            self.instant_centre((a.axle_link.0.as_str(), a.axle_link.1.as_str()), None)?;
        let axle = self.point_index(&a.drivetrain.cog)?;
        let front = self.point_index(&a.front_contact)?;
        let mut out = Vec::with_capacity(runs.len());
        for ((pos, run), centre) in self.positions.iter().zip(&runs).zip(centres) {
            let degenerate = |what| KinematicsError::Degenerate {
                what,
                driver: pos.driver,
            };
            let axle_at = [pos.points[2 * axle], pos.points[2 * axle + 1], 1.0];
            let ic = centre.homogeneous().ok_or_else(|| {
                degenerate(
                    "the link that carries the axle does not move, so it has no instant centre",
                )
            })?;
            let (t1, t2) = (run.run.chainring_point, run.run.cog_point);
            let chain = join([t1[0], t1[1], 1.0], [t2[0], t2[1], 1.0])
                .ok_or_else(|| degenerate("the chain run has no length"))?;
            let axle_line = join(axle_at, ic).ok_or_else(|| {
                degenerate(
                    "the instant centre is at the axle, so it gives no line through the axle",
                )
            })?;
            let crossing = join(chain, axle_line).ok_or_else(|| {
                degenerate("the chain run lies on the line through the axle and the instant centre")
            })?;
            let ground = axle_at[1] - a.rear_radius;
            let contact = [axle_at[0], ground, 1.0];
            let line = join(contact, crossing).ok_or_else(|| {
                degenerate("the chain run meets the axle's line at the rear contact point")
            })?;
            let x_front = pos.points[2 * front];
            let vertical = join([x_front, 0.0, 1.0], [0.0, 1.0, 0.0])
                .ok_or_else(|| degenerate("the front contact is not finite"))?;
            let reading = join(line, vertical).ok_or_else(|| {
                degenerate("the anti-squat line is vertical, so it never reaches the front contact's vertical")
            })?;
            if reading[2].abs() <= PARALLEL * norm3(reading) {
                return Err(degenerate(
                    "the anti-squat line is vertical, so it never reaches the front contact's vertical",
                ));
            }
            let height = a.centre_of_mass[1] - ground;
            if height.is_nan() || height <= 0.0 {
                return Err(degenerate(
                    "the centre of mass is not above the ground line",
                ));
            }
            let line_height = reading[1] / reading[2] - ground;
            out.push(AntiSquatPoint {
                percent: 100.0 * line_height / height,
                instant_centre: centre,
                line_height,
                centre_of_mass_height: height,
            });
        }
        Ok(out)
    }
}

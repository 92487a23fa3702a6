//! Suspension kinematics on a bench: a linkage moved through its travel by one driving
//! coordinate, with the frame held, and the curves a suspension designer reads off it.
//!
//! **The bench.** The coordinates `q` split into the held ones `h` (the frame's coordinates, at
//! the attitude of the start configuration: the frame is the ground of the bench), the driver
//! `e`, the solved ones `d` (every other coordinate on which the loop equations `Φ(q)` depend)
//! and the carried ones (on which `Φ` does not depend: the wheels' spin, a fork, a rider; they
//! keep their start values). The loops `Φ(q) = 0` must make the solved block square: as many
//! solved coordinates as equations, with `Φ_d = ∂Φ/∂q_d` invertible. At each driver value the
//! solved coordinates come from Newton on `Φ(q_d; h, e) = 0`,
//!
//! ```text
//! Φ_d Δq_d = −Φ,
//! ```
//!
//! started from the previous position by its second-order Taylor step (continuation), and
//! converged to `|Φ|∞ ≤` [`Bench::tolerance`]. The branch of the start configuration (an open
//! or a crossed four-bar) is the sign of `det Φ_d` there; a position with the other sign is an
//! error that names the driver values between which the branch flipped (a toggle, or a step that
//! jumped to the other assembly).
//!
//! **Exact derivatives.** Along the path every coordinate is a function of the driver. With
//! `Φ(q(e)) = 0`, `Φ_q q' = 0`: `q' = N`, `N = [I; −Φ_d⁻¹ Φ_e]` (1 for the driver, 0 for the held
//! and carried coordinates). Differentiating again, `Φ_q q'' + (Φ_q q')_q q' = 0`, and `q''` is zero
//! but in the solved block: `Φ_d q_d'' = −γ(q, q')` with `γ` the model's velocity product
//! ([`Model::velocity_product`] at `q̇ = q'`). Both are exact (to the rounding of one solve).
//!
//! **Points.** The trait gives the points' positions `P(q)` but not their Jacobian, so their
//! derivatives along the path come from central differences of `f(h) = P(q + h q' + ½ h² q'')`,
//! the path's own Taylor arc: `f'(0) = P_q q'` and `f''(0) = P_q q'' + P_qq[q', q']` exactly, the
//! differences `(f(h) − f(−h)) / 2h` and `(f(h) − 2 f(0) + f(−h)) / h²` are extrapolated from `h`
//! and `2h` (Richardson), so their error is `O(h⁴)`, with `h` the driver change that moves the
//! configuration by 10⁻³ of the model's size. No loop is solved for them; tests compare them with
//! closed forms (relative errors below 10⁻⁹ for the first derivative, 10⁻⁷ for the second).
//!
//! The outputs over the travel, each a [`Curve`] (its value and its first and second derivatives
//! with respect to the driver): coordinates, points' paths, distances between points (a shock's
//! length), wheel travel (the rise of a point perpendicular to the ground line: world `y`, the
//! frame held at its attitude); the motion ratio and the leverage ratio and the wheel rate
//! ([`SuspensionRatios`]); instant centres ([`centre`]); chain growth, pedal kickback and
//! anti-squat ([`chain`]).

mod bench;
pub mod centre;
pub mod chain;
mod curve;
mod error;

pub use bench::{Bench, Position, Sweep, Travel};
pub use centre::InstantCentre;
pub use chain::{AntiSquat, AntiSquatPoint, ChainRun, Drivetrain};
pub use curve::{Curve, PointPath, SuspensionRatios};
pub use error::KinematicsError;

#[cfg(doc)]
use crate::model::Model;

//! What an accelerometer fixed in a body reads: the specific force of a point, its acceleration
//! minus gravity, in the body's axes.
//!
//! **Definition.** With the ground's `y` up and gravity `g⃗ = (0, −g)`, a point `p` of a body
//! at the angle `θ` (counter-clockwise, the body's `x` axis `(cos θ, sin θ)`, its `y` axis
//! `(−sin θ, cos θ)`) reads
//!
//! ```text
//! f = Rᵀ(θ) (p̈ − g⃗) = | cos θ   sin θ | | p̈_x     |
//!                       | −sin θ  cos θ | | p̈_y + g |
//! ```
//!
//! so a body at rest reads `+g` along its own up axis and, pitched by `θ`, `g sin θ` fore–aft
//! (the gravity projection an accelerometer cannot tell from acceleration); a body in free
//! fall reads zero. [`SensorAxes::Ground`] reads `p̈ − g⃗` in the ground's axes instead.
//!
//! **Nonlinear history.** `p̈ = J(q) q̈ + q̇ᵀ (∂²p/∂q²) q̇` from the sampled `q, q̇, q̈`, by
//! differences of the point positions along the unit directions `a = q̈ / ‖q̈‖∞` and
//! `v = q̇ / ‖q̇‖∞`, steps `h` and `2h`, `h = 10⁻³ max(1, ‖q‖∞)`, each Richardson-extrapolated:
//!
//! ```text
//! C(h) = (p(q + h a) − p(q − h a)) / 2h              J q̈ ≈ ‖q̈‖∞ (4 C(h) − C(2h)) / 3
//! D(h) = (p(q + h v) − 2 p(q) + p(q − h v)) / h²     q̇ᵀ(∂²p/∂q²)q̇ ≈ ‖q̇‖∞² (4 D(h) − D(2h)) / 3
//! ```
//!
//! truncation `O(h⁴)` (about `10⁻¹²` relative), rounding about `ε |p| / h²` (`10⁻¹⁰` of
//! `‖q̇‖² |p|`). A point at rest reads its gravity exactly.
//!
//! **Linear response.** About the equilibrium (`θ₀`, the point's Jacobian `J`), to first order
//! in the deviations, with `a = J δq̈`:
//!
//! ```text
//! f_x = cos θ₀ a_x + sin θ₀ a_y + g sin θ₀ + g cos θ₀ δθ
//! f_y = −sin θ₀ a_x + cos θ₀ a_y + g cos θ₀ − g sin θ₀ δθ
//! ```
//!
//! the terms in `δθ` being the pitch's gravity projection; in the ground's axes `f = a − g⃗`.
//!
//! **Body axes.** The body's angle is read from its angle coordinate
//! ([`crate::BodyInfo::angle_coordinate`]); a body whose angle is an expression or a constant
//! has no such coordinate, and asking for its axes is an error (read it in the ground's axes:
//! for a body that does not rotate they are its own).

use crate::error::AnalysisError;
use crate::history::TimeHistory;
use crate::linearize::Linearization;
use crate::model::{Model, State};
use crate::response::PointJacobian;

/// The axes a reading is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorAxes {
    /// The body's own axes: `x` fore–aft, `y` its up.
    Body,
    /// The ground's axes: `x` along the road, `y` up.
    Ground,
}

/// A specific-force history of one point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecificForce {
    /// The point.
    pub point: String,
    /// The axes.
    pub axes: SensorAxes,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Along the `x` axis (fore–aft in the body), m/s².
    pub x: Vec<f64>,
    /// Along the `y` axis (up in the body), m/s².
    pub y: Vec<f64>,
}

/// The coordinate step `h` of the differences, relative to `max(1, ‖q‖∞)`.
const STEP: f64 = 1e-3;

fn check_gravity(g: f64) -> Result<(), AnalysisError> {
    if g.is_finite() {
        Ok(())
    } else {
        Err(AnalysisError::InvalidOption {
            option: "gravity",
            value: g.to_string(),
            expected: "a finite gravity in m/s² (the model's g, 9.81 on earth)",
        })
    }
}

/// The point's index and the coordinate index of its body's angle, if the axes need one.
fn locate(
    info: &crate::model::ModelInfo,
    point: &str,
    axes: SensorAxes,
) -> Result<(usize, Option<usize>), AnalysisError> {
    let k = info
        .point_index(point)
        .ok_or_else(|| AnalysisError::UnknownPoint {
            name: point.to_string(),
            valid: info.points.iter().map(|p| p.name.clone()).collect(),
        })?;
    if axes == SensorAxes::Ground {
        return Ok((k, None));
    }
    let body = &info.points[k].body;
    let angle = info
        .bodies
        .iter()
        .find(|b| &b.name == body)
        .and_then(|b| b.angle_coordinate.as_ref())
        .and_then(|c| info.coordinate_index(c));
    match angle {
        Some(i) => Ok((k, Some(i))),
        None => Err(AnalysisError::InvalidOption {
            option: "axes",
            value: format!("the axes of body `{body}`, whose angle is not one coordinate"),
            expected: "SensorAxes::Body for a body with an angle coordinate, or SensorAxes::Ground (a body that does not rotate has the ground's axes)",
        }),
    }
}

/// `Rᵀ(θ) (a_x, a_y + g)`, or `(a_x, a_y + g)` without an angle.
fn rotate(theta: Option<f64>, ax: f64, ay: f64, g: f64) -> (f64, f64) {
    let fy = ay + g;
    match theta {
        Some(th) => {
            let (s, c) = th.sin_cos();
            (c * ax + s * fy, -s * ax + c * fy)
        }
        None => (ax, fy),
    }
}

/// The specific force of `point` over a nonlinear history of `model` (see the module docs);
/// `gravity` is the model's `g` (m/s², acting along −y).
pub fn specific_force<M: Model>(
    model: &M,
    p: &M::Params,
    history: &TimeHistory,
    point: &str,
    gravity: f64,
    axes: SensorAxes,
) -> Result<SpecificForce, AnalysisError> {
    check_gravity(gravity)?;
    let info = model.info();
    let n = info.dof();
    crate::model::check_len("history coordinates", history.q.nrows(), n)?;
    for (name, m) in [
        ("history rates", &history.qd),
        ("history accelerations", &history.qdd),
    ] {
        crate::model::check_len(name, m.nrows(), n)?;
        crate::model::check_len(name, m.ncols(), history.len())?;
    }
    crate::model::check_len("history coordinates", history.q.ncols(), history.len())?;
    let (k, angle) = locate(info, point, axes)?;
    let mut scratch = model.scratch();
    let mut out = vec![0.0; 2 * info.points.len()];
    let mut at = |q: &[f64]| -> Result<(f64, f64), AnalysisError> {
        model.points(p, &State::configuration(q), &mut scratch, &mut out)?;
        Ok((out[2 * k], out[2 * k + 1]))
    };
    let (mut x, mut y) = (
        Vec::with_capacity(history.len()),
        Vec::with_capacity(history.len()),
    );
    let mut plus = vec![0.0; n];
    let mut minus = vec![0.0; n];
    for j in 0..history.len() {
        let q: Vec<f64> = history.q.column(j).iter().copied().collect();
        let qd = history.qd.column(j);
        let qdd = history.qdd.column(j);
        if let Some(v) = q
            .iter()
            .chain(qd.iter())
            .chain(qdd.iter())
            .find(|v| !v.is_finite())
        {
            return Err(AnalysisError::NotFinite {
                what: "history sample",
                name: format!("t = {}", history.t[j]),
                index: j,
                value: *v,
            });
        }
        let delta = STEP * q.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let (cx, cy) = at(&q)?;
        let mut along = |v: &[f64], h: f64| -> Result<[(f64, f64); 2], AnalysisError> {
            for i in 0..n {
                plus[i] = q[i] + h * v[i];
                minus[i] = q[i] - h * v[i];
            }
            Ok([at(&plus)?, at(&minus)?])
        };
        let mut ax = 0.0;
        let mut ay = 0.0;
        // J q̈: central first differences along q̈, Richardson-extrapolated.
        let amax = qdd.amax();
        if amax > 0.0 {
            let u: Vec<f64> = qdd.iter().map(|v| v / amax).collect();
            let [p1, m1] = along(&u, delta)?;
            let [p2, m2] = along(&u, 2.0 * delta)?;
            let first = |a1: f64, b1: f64, a2: f64, b2: f64| {
                (4.0 * (a1 - b1) / (2.0 * delta) - (a2 - b2) / (4.0 * delta)) / 3.0
            };
            ax += amax * first(p1.0, m1.0, p2.0, m2.0);
            ay += amax * first(p1.1, m1.1, p2.1, m2.1);
        }
        // q̇ᵀ (∂²p/∂q²) q̇: central second differences along q̇, Richardson-extrapolated.
        let vmax = qd.amax();
        if vmax > 0.0 {
            let u: Vec<f64> = qd.iter().map(|v| v / vmax).collect();
            let [p1, m1] = along(&u, delta)?;
            let [p2, m2] = along(&u, 2.0 * delta)?;
            let second = |a1: f64, b1: f64, a2: f64, b2: f64, c: f64| {
                let d1 = (a1 - 2.0 * c + b1) / (delta * delta);
                let d2 = (a2 - 2.0 * c + b2) / (4.0 * delta * delta);
                (4.0 * d1 - d2) / 3.0
            };
            ax += vmax * vmax * second(p1.0, m1.0, p2.0, m2.0, cx);
            ay += vmax * vmax * second(p1.1, m1.1, p2.1, m2.1, cy);
        }
        let (fx, fy) = rotate(angle.map(|i| q[i]), ax, ay, gravity);
        x.push(fx);
        y.push(fy);
    }
    Ok(SpecificForce {
        point: point.to_string(),
        axes,
        t: history.t.clone(),
        x,
        y,
    })
}

/// The specific force of `point` over a linear response `history` of `lin` (from
/// [`crate::linear_response`]), to first order (see the module docs). `info` is the model's, for
/// the point's body and its angle coordinate; `points` the point Jacobian at `lin.q0`.
pub fn linear_specific_force(
    info: &crate::model::ModelInfo,
    lin: &Linearization,
    points: &PointJacobian,
    history: &TimeHistory,
    point: &str,
    gravity: f64,
    axes: SensorAxes,
) -> Result<SpecificForce, AnalysisError> {
    check_gravity(gravity)?;
    lin.validate()?;
    let n = lin.dof();
    crate::model::check_len("model coordinates", info.dof(), n)?;
    crate::model::check_len("point Jacobian columns", points.jacobian.ncols(), n)?;
    crate::model::check_len(
        "point Jacobian rows",
        points.jacobian.nrows(),
        2 * info.points.len(),
    )?;
    crate::model::check_len("history coordinates", history.q.nrows(), n)?;
    crate::model::check_len("history accelerations", history.qdd.nrows(), n)?;
    crate::model::check_len("history accelerations", history.qdd.ncols(), history.len())?;
    crate::model::check_len("history coordinates", history.q.ncols(), history.len())?;
    let (k, angle) = locate(info, point, axes)?;
    let jx = points.jacobian.row(2 * k);
    let jy = points.jacobian.row(2 * k + 1);
    let (mut x, mut y) = (
        Vec::with_capacity(history.len()),
        Vec::with_capacity(history.len()),
    );
    for j in 0..history.len() {
        let qdd = history.qdd.column(j);
        let ax = jx.iter().zip(qdd.iter()).map(|(a, b)| a * b).sum::<f64>();
        let ay = jy.iter().zip(qdd.iter()).map(|(a, b)| a * b).sum::<f64>();
        let (fx, fy) = match angle {
            Some(i) => {
                let (s0, c0) = lin.q0[i].sin_cos();
                let dth = history.q[(i, j)] - lin.q0[i];
                (
                    c0 * ax + s0 * ay + gravity * s0 + gravity * c0 * dth,
                    -s0 * ax + c0 * ay + gravity * c0 - gravity * s0 * dth,
                )
            }
            None => (ax, ay + gravity),
        };
        if !(fx.is_finite() && fy.is_finite()) {
            return Err(AnalysisError::NotFinite {
                what: "specific force",
                name: format!("t = {}", history.t[j]),
                index: j,
                value: if fx.is_finite() { fy } else { fx },
            });
        }
        x.push(fx);
        y.push(fy);
    }
    Ok(SpecificForce {
        point: point.to_string(),
        axes,
        t: history.t.clone(),
        x,
        y,
    })
}

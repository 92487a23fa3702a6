//! Exact time responses of the linear model `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇`.
//!
//! With the state `x = (δq, δq̇)` and `ẋ = A x + B δu + B_d δu̇` ([`Linearization::state_space`]),
//! `δu = u(t) − u0`, the state starts at rest at the equilibrium, `x(0⁻) = 0`, unless
//! [`ResponseOptions::initial`] gives other start deviations.
//!
//! **Piecewise-linear input, exact.** On an interval `[a, b]`, `h = b − a`, in which `δu` is
//! linear, `δu(a + τ) = δu_a + s τ` with `s = (δu(b⁻) − δu(a⁺)) / h` (so `δu̇ = s`), the
//! augmented state `z = (x, w, s)` with `ẇ = s`, `ṡ = 0` obeys `ż = E z`,
//!
//! ```text
//!     | A  B  B_d |                  | Φ  Γ₁  Γ₂ |
//! E = | 0  0  I   |,     exp(E h) =  | 0  I   hI |,     x(b⁻) = Φ x(a⁺) + Γ₁ δu_a + Γ₂ s
//!     | 0  0  0   |                  | 0  0   I  |
//! ```
//!
//! which is exact: no hold assumption is made between the ends for a piecewise-linear input (a
//! first-order hold). Steps, ramps and sampled profiles are piecewise linear, so their responses
//! are exact to rounding. The other profiles (half-sine, cosine bump, enveloped step) are
//! replaced by their linear interpolant on the sample grid, an `O(Δt²)` error.
//!
//! **Breakpoints.** The intervals are the sample intervals split at every
//! [breakpoint](crate::RoadInput::breakpoints) of the input, so kinks of `u` are honoured
//! exactly. `exp(E Δt)` is computed once (scaling and squaring with Padé, nalgebra's
//! `Matrix::exp`); a split interval takes two more exponentials.
//!
//! **Ideal steps.** A step `Y` of input `j` at `τ` puts `B_ud Y δ(t − τ)` into the force, so the
//! state jumps, `x(τ⁺) = x(τ⁻) + B_d e_j Y = x(τ⁻) + [0; M⁻¹ B_ud e_j Y]`, and `δu` steps with it.
//! Steps before `t = 0` are not applied (their height is an offset of `u` that the response
//! starts with).
//!
//! **Outputs.** Per sample: `q = q0 + δq`, `q̇`, `q̈ = A₂ x + B₂ δu + B_d₂ δu̇` (the lower
//! halves, with the input's own rate `u̇(t_k⁺)`), `u`, `u̇`, and with a [`PointJacobian`] the
//! linearized point positions `p0 + J δq`.
//!
//! **Closed loops.** For a model with loops the response is that of the reduced model in the
//! independent coordinates ([`Linearization::reduced`]), mapped back to every coordinate:
//! `δq = N δz`, `δq̇ = N δż`, `δq̈ = N δz̈`, the points through `J N`. Start deviations are
//! given in every coordinate; their independent components are the start of `δz` (the others
//! follow from the loops).
//!
//! [`PointJacobian`] is `∂(point positions)/∂q` at `q0` by central differences of
//! [`Model::points`], step `hⱼ = 10⁻⁶ max(1, |q0ⱼ|)`: truncation `O(h²)`, rounding about
//! `ε |p| / h`, so about `10⁻¹⁰` relative.

use nalgebra::{DMatrix, DVector};

use crate::error::AnalysisError;
use crate::evaluate::check_vector;
use crate::history::{SampleGrid, TimeHistory};
use crate::linearize::Linearization;
use crate::model::{Model, check_len};
use crate::road::{RoadInput, Side, point_positions};

/// The linearized point positions `p(q0 + δq) ≈ p0 + J δq`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointJacobian {
    /// Point names.
    pub points: Vec<String>,
    /// `p(q0)`, `x, y` pairs.
    pub p0: DVector<f64>,
    /// `∂p/∂q`, `2 points x n`.
    pub jacobian: DMatrix<f64>,
}

impl PointJacobian {
    /// The point Jacobian of `model` at `q0` by central differences (see the module docs).
    pub fn of<M: Model>(model: &M, p: &M::Params, q0: &[f64]) -> Result<Self, AnalysisError> {
        let info = model.info();
        let names = info.coordinate_names();
        check_vector("q0", "coordinate", &names, q0)?;
        let mut scratch = model.scratch();
        let p0 = DVector::from_vec(point_positions(model, p, q0, &mut scratch)?);
        let mut jacobian = DMatrix::zeros(p0.len(), q0.len());
        let mut q = q0.to_vec();
        for j in 0..q0.len() {
            let h = 1e-6 * q0[j].abs().max(1.0);
            q[j] = q0[j] + h;
            let plus = point_positions(model, p, &q, &mut scratch)?;
            q[j] = q0[j] - h;
            let minus = point_positions(model, p, &q, &mut scratch)?;
            q[j] = q0[j];
            for i in 0..p0.len() {
                jacobian[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        Ok(PointJacobian {
            points: info.points.iter().map(|p| p.name.clone()).collect(),
            p0,
            jacobian,
        })
    }
}

/// Options of [`linear_response`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ResponseOptions {
    /// The sample grid.
    pub grid: SampleGrid,
    /// The start deviations `(δq(0), δq̇(0))` before any jump at `t = 0`; `None`: at rest at
    /// the equilibrium.
    pub initial: Option<(Vec<f64>, Vec<f64>)>,
}

/// Rows per block of [`Propagator::step`].
const BLOCK: usize = 8;

/// The top block row `[Φ Γ₁ Γ₂]` of `exp(E h)`, column-major, its rows padded with zeros to a
/// multiple of [`BLOCK`].
struct Propagator {
    rows: usize,
    padded: usize,
    top: Vec<f64>,
}

impl Propagator {
    fn new(ss: &crate::linearize::StateSpace, h: f64) -> Self {
        let n2 = ss.a.nrows();
        let m = ss.b.ncols();
        let mut e = DMatrix::zeros(n2 + 2 * m, n2 + 2 * m);
        e.view_mut((0, 0), (n2, n2)).copy_from(&(&ss.a * h));
        e.view_mut((0, n2), (n2, m)).copy_from(&(&ss.b * h));
        e.view_mut((0, n2 + m), (n2, m)).copy_from(&(&ss.b_d * h));
        e.view_mut((n2, n2 + m), (m, m))
            .copy_from(&(DMatrix::identity(m, m) * h));
        let x = e.exp();
        let padded = n2.div_ceil(BLOCK) * BLOCK;
        let mut top = vec![0.0; padded * x.ncols()];
        for (j, col) in x.column_iter().enumerate() {
            top[j * padded..j * padded + n2].copy_from_slice(&col.as_slice()[..n2]);
        }
        Propagator {
            rows: n2,
            padded,
            top,
        }
    }

    /// `x ← Φ x + Γ₁ δu + Γ₂ s` with `z = (x, δu, s)`, by blocks of rows whose accumulators
    /// stay in registers.
    fn step(&self, z: &[f64], x: &mut [f64]) {
        propagate(&self.top, self.padded, self.rows, z, x);
    }
}

/// `x = top · z` by blocks of rows, compiled for the processor's widest vector unit at run time.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx", "aarch64+neon"))]
fn propagate(top: &[f64], padded: usize, rows: usize, z: &[f64], x: &mut [f64]) {
    for r0 in (0..padded).step_by(BLOCK) {
        let mut acc = [0.0; BLOCK];
        for (j, &c) in z.iter().enumerate() {
            let col = &top[j * padded + r0..j * padded + r0 + BLOCK];
            for (a, &v) in acc.iter_mut().zip(col) {
                *a += v * c;
            }
        }
        let end = (r0 + BLOCK).min(rows);
        x[r0..end].copy_from_slice(&acc[..end - r0]);
    }
}

/// Breakpoints and jumps closer than this fraction of `Δt` to a sample time are taken at it.
const SNAP: f64 = 1e-9;

/// The exact response of `lin` to `road`, sampled on `options.grid` (see the module docs).
///
/// `points`, when given, must be the point Jacobian at `lin.q0` of the same model.
pub fn linear_response(
    lin: &Linearization,
    road: &RoadInput,
    points: Option<&PointJacobian>,
    options: &ResponseOptions,
) -> Result<TimeHistory, AnalysisError> {
    if lin.loops.is_some() {
        return loop_response(lin, road, points, options);
    }
    let ss = lin.state_space()?;
    let (n, m) = (lin.dof(), lin.inputs.len());
    check_len("road channels", road.channels().len(), m)?;
    if let Some(pj) = points {
        check_len("point Jacobian columns", pj.jacobian.ncols(), n)?;
        check_len("point Jacobian rows", pj.jacobian.nrows(), pj.p0.len())?;
    }
    let grid = options.grid;
    let times = grid.times()?;
    let dt = grid.dt;
    let t_end = times.last().copied().unwrap_or(0.0);
    let snap = SNAP * dt;
    let breaks: Vec<f64> = road
        .breakpoints()
        .into_iter()
        .filter(|&b| b > snap && b < t_end - snap)
        .collect();
    let jumps: Vec<_> = road
        .jumps()
        .into_iter()
        .filter(|j| j.time >= -snap && j.time <= t_end + snap)
        .collect();
    let point_names = points.map_or_else(Vec::new, |p| p.points.clone());
    let mut hist = TimeHistory::zeros(
        lin.coordinates.clone(),
        lin.inputs.clone(),
        point_names,
        times,
    );

    let full = Propagator::new(&ss, dt);
    let u0 = DVector::from_column_slice(&lin.u0);
    let q0 = DVector::from_column_slice(&lin.q0);
    // z = (x, δu, s), the argument of the propagator; x = (δq, δq̇) is its head. The step
    // writes the new x into the head of the other buffer.
    let n2 = 2 * n;
    let mut z = vec![0.0; n2 + 2 * m];
    let mut z_next = z.clone();
    if let Some((dq0, dqd0)) = &options.initial {
        check_vector(
            "initial δq",
            "initial coordinate deviation",
            &lin.coordinates,
            dq0,
        )?;
        check_vector(
            "initial δq̇",
            "initial rate deviation",
            &lin.coordinates,
            dqd0,
        )?;
        z[..n].copy_from_slice(dq0);
        z[n..n2].copy_from_slice(dqd0);
    }
    let (mut ub, mut ud) = (vec![0.0; m], vec![0.0; m]);
    let mut next_jump = 0;
    let mut next_break = 0;
    let apply_jumps = |x: &mut [f64], t: f64, next: &mut usize| {
        while *next < jumps.len() && jumps[*next].time <= t + snap {
            let j = jumps[*next];
            for (i, xi) in x.iter_mut().enumerate() {
                *xi += ss.b_d[(i, j.channel)] * j.height;
            }
            *next += 1;
        }
    };
    // δq and δq̇ go into hist.q and hist.qd (q0 is added at the end); the other outputs follow
    // as matrix products over all samples.
    let mut nodes = Vec::new();
    // u(a⁺) of the interval starting at the previous sample (set at each sample).
    let mut u_right = vec![0.0; m];
    for k in 0..hist.len() {
        let tk = k as f64 * dt;
        if k > 0 {
            // Propagate from t_{k−1} to t_k through the breakpoints inside.
            let mut a = tk - dt;
            nodes.clear();
            while next_break < breaks.len() && breaks[next_break] < tk - snap {
                if breaks[next_break] > a + snap {
                    nodes.push(breaks[next_break]);
                }
                next_break += 1;
            }
            nodes.push(tk);
            let split = nodes.len() > 1;
            for (j, &b) in nodes.iter().enumerate() {
                if j > 0 {
                    road.eval_into(a, Side::Right, &mut u_right, &mut ud);
                }
                road.eval_into(b, Side::Left, &mut ub, &mut ud);
                let h = b - a;
                for i in 0..m {
                    z[n2 + i] = u_right[i] - u0[i];
                    z[n2 + m + i] = (ub[i] - u_right[i]) / h;
                }
                if split {
                    Propagator::new(&ss, h).step(&z, &mut z_next[..n2]);
                } else {
                    full.step(&z, &mut z_next[..n2]);
                }
                std::mem::swap(&mut z, &mut z_next);
                if b < tk {
                    apply_jumps(&mut z[..n2], b, &mut next_jump);
                }
                a = b;
            }
        }
        apply_jumps(&mut z[..n2], tk, &mut next_jump);
        hist.q.as_mut_slice()[k * n..(k + 1) * n].copy_from_slice(&z[..n]);
        hist.qd.as_mut_slice()[k * n..(k + 1) * n].copy_from_slice(&z[n..n2]);
        road.eval_into(tk, Side::Right, &mut u_right, &mut ud);
        hist.u.as_mut_slice()[k * m..(k + 1) * m].copy_from_slice(&u_right);
        hist.ud.as_mut_slice()[k * m..(k + 1) * m].copy_from_slice(&ud);
    }
    // q̈ = A₂₁ δq + A₂₂ δq̇ + B₂ (u − u0) + B_d₂ u̇
    let a2 = ss.a.rows(n, n);
    hist.qdd.gemm(1.0, &a2.columns(0, n), &hist.q, 0.0);
    hist.qdd.gemm(1.0, &a2.columns(n, n), &hist.qd, 1.0);
    let b2 = ss.b.rows(n, n);
    hist.qdd.gemm(1.0, &b2, &hist.u, 1.0);
    let b2u0 = b2 * &u0;
    for mut col in hist.qdd.column_iter_mut() {
        col -= &b2u0;
    }
    hist.qdd.gemm(1.0, &ss.b_d.rows(n, n), &hist.ud, 1.0);
    if let Some(pj) = points {
        hist.positions.gemm(1.0, &pj.jacobian, &hist.q, 0.0);
        for mut col in hist.positions.column_iter_mut() {
            col += &pj.p0;
        }
    }
    for mut col in hist.q.column_iter_mut() {
        col += &q0;
    }
    Ok(hist)
}

/// [`linear_response`] of a model with loops: the reduced model's, mapped back (module docs).
fn loop_response(
    lin: &Linearization,
    road: &RoadInput,
    points: Option<&PointJacobian>,
    options: &ResponseOptions,
) -> Result<TimeHistory, AnalysisError> {
    let red = lin.reduced()?;
    let map = lin.loops.as_ref().ok_or(AnalysisError::InvalidOption {
        option: "linearization",
        value: "a tree model".into(),
        expected: "a linearization with closed loops",
    })?;
    let nb = &map.basis;
    let reduced_points = match points {
        Some(pj) => {
            check_len("point Jacobian columns", pj.jacobian.ncols(), lin.dof())?;
            Some(PointJacobian {
                points: pj.points.clone(),
                p0: pj.p0.clone(),
                jacobian: &pj.jacobian * nb,
            })
        }
        None => None,
    };
    let initial = match &options.initial {
        Some((dq0, dqd0)) => {
            check_vector(
                "initial δq",
                "initial coordinate deviation",
                &lin.coordinates,
                dq0,
            )?;
            check_vector(
                "initial δq̇",
                "initial rate deviation",
                &lin.coordinates,
                dqd0,
            )?;
            let pick = |v: &[f64]| map.independent.iter().map(|&i| v[i]).collect::<Vec<f64>>();
            Some((pick(dq0), pick(dqd0)))
        }
        None => None,
    };
    let h = linear_response(
        &red,
        road,
        reduced_points.as_ref(),
        &ResponseOptions {
            grid: options.grid,
            initial,
        },
    )?;
    let mut full = TimeHistory::zeros(
        lin.coordinates.clone(),
        lin.inputs.clone(),
        h.points.clone(),
        h.t.clone(),
    );
    let q0 = DVector::from_column_slice(&lin.q0);
    let z0 = DVector::from_column_slice(&red.q0);
    let mut dz = h.q.clone();
    for mut col in dz.column_iter_mut() {
        col -= &z0;
    }
    full.q = nb * dz;
    for mut col in full.q.column_iter_mut() {
        col += &q0;
    }
    full.qd = nb * &h.qd;
    full.qdd = nb * &h.qdd;
    full.u = h.u;
    full.ud = h.ud;
    full.positions = h.positions;
    Ok(full)
}

//! Exact first derivatives of the equilibrium, the undamped natural frequencies and the damped
//! poles with respect to every parameter, from the model's generated parameter derivatives
//! ([`ParameterDerivatives`]).
//!
//! **Equilibrium.** The equilibrium `q0(p)` solves `Q_static(q0, p) = 0` on the free
//! coordinates `f` (the pinned ones held). Differentiating, with `K = −∂Q_static/∂q` (the
//! tangent stiffness at the equilibrium),
//!
//! ```text
//! K_ff dq0_f/dp_k = ∂Q_static,f/∂p_k,    dq0_pinned/dp_k = 0.
//! ```
//!
//! A singular `K_ff` (a free zero-stiffness direction, such as rolling) leaves the shift
//! undetermined: it is refused with the directions to pin.
//!
//! **Matrices.** `M`, `K` and `C` move with the parameter and with the equilibrium:
//! `dX/dp_k = ∂X/∂p_k + X'[dq0/dp_k]`, `X'[v] = Σ_j ∂X/∂q_j v_j`.
//!
//! **Natural frequencies.** For `K φ = ω² M φ` with `φᵀ M φ = 1` and a simple root,
//!
//! ```text
//! dω²/dp_k = φᵀ (dK/dp_k − ω² dM/dp_k) φ,    dω/dp_k = dω²/dp_k / (2ω).
//! ```
//!
//! A root within a relative `1e-6` of another is *repeated*: the derivative of one member is not
//! defined (only that of the pair's invariant subspace), so it is flagged and not given. Rigid
//! modes (`ω² ≈ 0`) are excluded.
//!
//! **Damped poles.** For a simple root `s` of `(s² M + s C + K) x = 0` with left eigenvector
//! `yᵀ (s² M + s C + K) = 0`,
//!
//! ```text
//! ds/dp_k = −yᵀ (s² dM + s dC + dK) x / yᵀ (2 s M + C) x.
//! ```
//!
//! `x` and `y` are the right singular vectors of the smallest singular value of `Q(s)` and
//! `Q(s)ᵀ` (exactly the null vectors at a root).
//!
//! **Closed loops.** For a model with loops the equilibrium's shift comes from the bordered
//! static system with the multipliers' shift `dλ/dp`, `K` moves with the total derivative of
//! the geometric stiffness, and the frequencies' derivatives take the bordered identity
//! `dω² = φᵀ (dK − ω² dM) φ + 2 μᵀ dΦ_q φ`; the modal damping ratios and the damped poles are
//! those of the reduced form with its exact derivatives ([`loops`], which derives them), and so
//! are the step peaks ([`response`]), `a_w` ([`comfort`]) and the RMS contact deflections
//! ([`deflection`]), whose output rows and input matrices move with the partitioning basis too.
//!
//! **Normalized.** Where a parameter declares a range `[lo, hi]`, `(hi − lo) dX/dp_k` is the
//! change of `X` across the range to first order, comparable between parameters of different
//! units ([`Sensitivities::range_scale`]).

use nalgebra::{Complex, DMatrix, DVector};

use crate::derivatives::ParameterDerivatives;
use crate::direction::CoordinateDirection;
use crate::error::AnalysisError;
use crate::evaluate::check_parameters;
use crate::linearize::Linearization;
use crate::model::{SizeError, State};
use crate::modes::{ModeKind, damped_modes, undamped_modes};

pub mod comfort;
mod damped;
pub mod deflection;
pub mod eigenvectors;
pub mod inputs;
pub mod loops;
pub mod response;

pub use comfort::{ComfortOutput, ComfortSensitivity, FixedNodes, comfort_sensitivity};
pub use eigenvectors::ModalDampingSensitivity;
pub use inputs::{InputDerivatives, input_derivatives};
pub use loops::LoopSensitivities;
pub use response::{StepPeak, StepPeakOptions, step_peak, step_peak_value};

/// Relative gap below which two natural frequencies count as one repeated root.
pub const REPEATED_GAP: f64 = 1e-6;

/// The total derivatives of the equilibrium and of `M`, `K`, `C` with respect to every
/// parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivities {
    /// Parameter names, in the order of the columns and of the lists.
    pub params: Vec<String>,
    /// For each parameter, `(hi − lo)` of its declared range, or `None`.
    pub range_scale: Vec<Option<f64>>,
    /// `dq0/dp`, `n x P` (column `k` is the shift of the equilibrium per unit `p_k`).
    pub equilibrium: DMatrix<f64>,
    /// `dM/dp_k`, the equilibrium shift included, one `n x n` matrix per parameter.
    pub mass: Vec<DMatrix<f64>>,
    /// `dK/dp_k`, the equilibrium shift included.
    pub stiffness: Vec<DMatrix<f64>>,
    /// `dC/dp_k`, the equilibrium shift included.
    pub damping: Vec<DMatrix<f64>>,
    /// For a model with closed loops, the multipliers' shift and the constraint Jacobian's
    /// derivatives ([`loops`]); `None` for a tree model.
    pub loops: Option<LoopSensitivities>,
}

/// The derivatives of one undamped mode's `ω²` (and `ω`) with respect to every parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencySensitivity {
    /// Index of the mode in [`crate::UndampedModes::modes`].
    pub mode: usize,
    /// `ω²` (rad²/s², negative for a divergence).
    pub omega_squared: f64,
    /// `true` when the root is repeated (within [`REPEATED_GAP`]): no derivative is given.
    pub repeated: bool,
    /// `dω²/dp_k`, one per parameter (empty when repeated).
    pub d_omega_squared: Vec<f64>,
    /// `d f/dp_k` of the natural frequency `f = ω/2π` in Hz, for an elastic mode (empty
    /// otherwise).
    pub d_frequency_hz: Vec<f64>,
}

/// The derivatives of one damped pole with respect to every parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleSensitivity {
    /// The pole `s` (1/s), `Im s ≥ 0`.
    pub pole: Complex<f64>,
    /// `true` when another pole lies within [`REPEATED_GAP`] of it: no derivative is given.
    pub repeated: bool,
    /// `ds/dp_k`, one per parameter (empty when repeated).
    pub d_pole: Vec<Complex<f64>>,
}

fn eval(
    len: usize,
    f: impl FnOnce(&mut [f64]) -> Result<(), SizeError>,
) -> Result<Vec<f64>, AnalysisError> {
    let mut out = vec![0.0; len];
    f(&mut out)?;
    if let Some(k) = out.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::NotFinite {
            what: "parameter derivative entry",
            name: format!("#{k}"),
            index: k,
            value: out[k],
        });
    }
    Ok(out)
}

/// The `P` matrices `n x n` of a parameter derivative, parameter slowest.
fn matrices(v: &[f64], n: usize, params: usize) -> Vec<DMatrix<f64>> {
    (0..params)
        .map(|k| DMatrix::from_column_slice(n, n, &v[k * n * n..(k + 1) * n * n]))
        .collect()
}

/// The total derivatives of the equilibrium `lin.q0` (with the coordinates `pinned`, by index,
/// held) and of `M`, `K`, `C` of `lin` with respect to every parameter (see the module docs).
/// `lin` must be the linearization of `model` with `p` about an equilibrium. For a model with
/// closed loops the shift is that of the bordered equilibrium, with the joint forces' shift
/// ([`LoopSensitivities::multipliers`]), and `dK/dp_k` includes the geometric stiffness'.
pub fn sensitivities<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    pinned: &[usize],
) -> Result<Sensitivities, AnalysisError> {
    check_parameters(model, p)?;
    let info = model.info();
    let n = info.dof();
    let np = info.params.len();
    crate::model::check_len("q0", lin.q0.len(), n)?;
    crate::model::check_len("u0", lin.u0.len(), info.inputs.len())?;
    if let Some(&k) = pinned.iter().find(|&&k| k >= n) {
        return Err(AnalysisError::InvalidOption {
            option: "pinned",
            value: k.to_string(),
            expected: "indices of coordinates",
        });
    }
    let (q0, u0) = (lin.q0.as_slice(), lin.u0.as_slice());
    let mut scratch = model.scratch();
    let s = State::at_rest(0.0, q0, u0);
    let sc = &mut scratch;
    let free: Vec<usize> = (0..n).filter(|k| !pinned.contains(k)).collect();
    let (equilibrium, shift) = if info.loops.is_empty() {
        let dq_static = eval(n * np, |o| model.static_forces_dp(p, &s, sc, o))?;
        let k_ff = DMatrix::from_fn(free.len(), free.len(), |i, j| {
            lin.stiffness[(free[i], free[j])]
        });
        let rhs = DMatrix::from_fn(free.len(), np, |i, k| dq_static[free[i] + k * n]);
        let shift_f = solve_free(&k_ff, &rhs, &free, &info.coordinate_names())?;
        let mut equilibrium = DMatrix::zeros(n, np);
        for (i, &f) in free.iter().enumerate() {
            for k in 0..np {
                equilibrium[(f, k)] = shift_f[(i, k)];
            }
        }
        (equilibrium, None)
    } else {
        let shift = loops::shift(model, p, lin, &free, sc)?;
        (shift.equilibrium.clone(), Some(shift))
    };
    let mut mass = matrices(
        &eval(n * n * np, |o| model.mass_matrix_dp(p, &s, sc, o))?,
        n,
        np,
    );
    let mut stiffness = matrices(
        &eval(n * n * np, |o| model.stiffness_dp(p, &s, sc, o))?,
        n,
        np,
    );
    let mut damping = matrices(
        &eval(n * n * np, |o| model.damping_dp(p, &s, sc, o))?,
        n,
        np,
    );
    for k in 0..np {
        let v: Vec<f64> = equilibrium.column(k).iter().copied().collect();
        if v.iter().all(|&x| x == 0.0) {
            continue;
        }
        let sv = State::new(0.0, q0, &v, u0, &[]);
        let dm = eval(n * n, |o| model.mass_matrix_rate(p, &sv, sc, o))?;
        let dk = eval(n * n, |o| model.stiffness_rate(p, &sv, sc, o))?;
        let dc = eval(n * n, |o| model.damping_rate(p, &sv, sc, o))?;
        mass[k] += DMatrix::from_vec(n, n, dm);
        stiffness[k] += DMatrix::from_vec(n, n, dk);
        damping[k] += DMatrix::from_vec(n, n, dc);
    }
    let loops = match shift {
        Some(shift) => Some(loops::finish(model, p, lin, shift, &mut stiffness, sc)?),
        None => None,
    };
    Ok(Sensitivities {
        params: info.params.iter().map(|s| s.name.clone()).collect(),
        range_scale: info
            .params
            .iter()
            .map(|s| s.range.map(|(lo, hi)| hi - lo))
            .collect(),
        equilibrium,
        mass,
        stiffness,
        damping,
        loops,
    })
}

/// `K_ff⁻¹ rhs` by the symmetric eigen-decomposition of `K_ff`, refusing a singular `K_ff`.
fn solve_free(
    k_ff: &DMatrix<f64>,
    rhs: &DMatrix<f64>,
    free: &[usize],
    names: &[String],
) -> Result<DMatrix<f64>, AnalysisError> {
    if free.is_empty() {
        return Ok(DMatrix::zeros(0, rhs.ncols()));
    }
    let sym = (k_ff + k_ff.transpose()) * 0.5;
    let eig = sym.clone().symmetric_eigen();
    let scale = eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let zero: Vec<usize> = (0..free.len())
        .filter(|&i| eig.eigenvalues[i].abs() <= 1e-10 * scale)
        .collect();
    if !zero.is_empty() {
        let free_names: Vec<String> = free.iter().map(|&f| names[f].clone()).collect();
        return Err(AnalysisError::SingularStiffness {
            residual: 0.0,
            dominant: Vec::new(),
            directions: zero
                .iter()
                .map(|&i| {
                    let v: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
                    CoordinateDirection::new(eig.eigenvalues[i], &v, &free_names).components
                })
                .collect(),
        });
    }
    k_ff.clone()
        .lu()
        .solve(rhs)
        .ok_or_else(|| AnalysisError::SingularStiffness {
            residual: 0.0,
            dominant: Vec::new(),
            directions: Vec::new(),
        })
}

impl Sensitivities {
    /// The sensitivities with respect to no parameter, of a linearization of `dof` coordinates:
    /// for the quantities whose derivative routines also give their value.
    pub fn none(dof: usize) -> Self {
        Sensitivities {
            params: Vec::new(),
            range_scale: Vec::new(),
            equilibrium: DMatrix::zeros(dof, 0),
            mass: Vec::new(),
            stiffness: Vec::new(),
            damping: Vec::new(),
            loops: None,
        }
    }

    /// `X (hi − lo)` of column `k` where parameter `k` declares a range, `X` otherwise: the
    /// derivatives `d[k]` normalized by the declared ranges.
    pub fn normalized(&self, d: &[f64]) -> Vec<f64> {
        d.iter()
            .zip(&self.range_scale)
            .map(|(v, s)| v * s.unwrap_or(1.0))
            .collect()
    }

    /// The derivatives of the undamped natural frequencies of `lin` (see the module docs): one
    /// entry per non-rigid mode, ascending in `ω²`.
    pub fn frequencies(
        &self,
        lin: &Linearization,
    ) -> Result<Vec<FrequencySensitivity>, AnalysisError> {
        if lin.loops.is_some() {
            loops::loop_map(lin)?;
        }
        let modes = undamped_modes(lin)?;
        let w2: Vec<f64> = modes.modes.iter().map(|m| m.omega_squared).collect();
        let mut out = Vec::new();
        for (i, m) in modes.modes.iter().enumerate() {
            if m.kind == ModeKind::Rigid {
                continue;
            }
            let repeated = w2.iter().enumerate().any(|(j, &o)| {
                j != i && (o - m.omega_squared).abs() <= REPEATED_GAP * m.omega_squared.abs()
            });
            if repeated {
                out.push(FrequencySensitivity {
                    mode: i,
                    omega_squared: m.omega_squared,
                    repeated,
                    d_omega_squared: Vec::new(),
                    d_frequency_hz: Vec::new(),
                });
                continue;
            }
            let phi = DVector::from_column_slice(&m.shape);
            let d: Vec<f64> = if lin.loops.is_some() {
                self.bordered_frequency(lin, &phi, m.omega_squared)?
            } else {
                (0..self.params.len())
                    .map(|k| {
                        let a = &self.stiffness[k] - &self.mass[k] * m.omega_squared;
                        phi.dot(&(a * &phi))
                    })
                    .collect()
            };
            let d_hz = if m.kind == ModeKind::Elastic {
                d.iter()
                    .map(|v| v / (2.0 * m.omega) / (2.0 * std::f64::consts::PI))
                    .collect()
            } else {
                Vec::new()
            };
            out.push(FrequencySensitivity {
                mode: i,
                omega_squared: m.omega_squared,
                repeated,
                d_omega_squared: d,
                d_frequency_hz: d_hz,
            });
        }
        Ok(out)
    }

    /// The derivatives of the non-zero damped poles of `lin` with `Im s ≥ 0` (see the module
    /// docs): the oscillatory poles ascending in natural frequency, then the real ones
    /// ascending in magnitude. For a model with loops, those of the reduced form
    /// ([`Sensitivities::reduced`]).
    pub fn poles(&self, lin: &Linearization) -> Result<Vec<PoleSensitivity>, AnalysisError> {
        if lin.loops.is_some() {
            let (lin_r, sens_r) = self.reduced(lin)?;
            return sens_r.poles(&lin_r);
        }
        let dm = damped_modes(lin)?;
        let poles: Vec<Complex<f64>> = dm
            .oscillatory
            .iter()
            .map(|p| p.eigenvalue)
            .chain(dm.overdamped.iter().map(|&r| Complex::new(r, 0.0)))
            .collect();
        let c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
        let (mass, damp, stiff) = (c(&lin.mass), c(&lin.damping), c(&lin.stiffness));
        let mut out = Vec::new();
        for &s in &poles {
            let repeated = dm
                .eigenvalues
                .iter()
                .filter(|&&e| (e - s).norm() <= REPEATED_GAP * s.norm())
                .count()
                > 1;
            if repeated {
                out.push(PoleSensitivity {
                    pole: s,
                    repeated,
                    d_pole: Vec::new(),
                });
                continue;
            }
            let q = &mass * (s * s) + &damp * s + &stiff;
            let x = null_vector(q.clone());
            let y = null_vector(q.transpose());
            let denom = (y.transpose() * ((&mass * (s * 2.0) + &damp) * &x))[(0, 0)];
            let d_pole = (0..self.params.len())
                .map(|k| {
                    let dq = c(&self.mass[k]) * (s * s)
                        + c(&self.damping[k]) * s
                        + c(&self.stiffness[k]);
                    -(y.transpose() * (dq * &x))[(0, 0)] / denom
                })
                .collect();
            out.push(PoleSensitivity {
                pole: s,
                repeated,
                d_pole,
            });
        }
        Ok(out)
    }
}

/// The right singular vector of the smallest singular value of `a`: its null vector when `a`
/// is singular.
fn null_vector(a: DMatrix<Complex<f64>>) -> DVector<Complex<f64>> {
    let n = a.ncols();
    let svd = a.svd(false, true);
    let v_t = svd.v_t.unwrap_or_else(|| DMatrix::identity(n, n));
    let k = svd.singular_values.imin();
    // Row k of Vᴴ is the conjugate of the right singular vector.
    DVector::from_iterator(n, v_t.row(k).iter().map(|z| z.conj()))
}

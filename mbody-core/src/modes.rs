//! Undamped and damped vibration modes of a [`Linearization`].
//!
//! **Undamped modes.** The generalized eigenproblem `K x = ω² M x` is reduced with the Cholesky
//! factor `M = L Lᵀ` to the symmetric standard problem
//!
//! ```text
//! (L⁻¹ K L⁻ᵀ) v = ω² v,     x = L⁻ᵀ v
//! ```
//!
//! solved by symmetric eigendecomposition. The columns of `X = [x₁ … xₙ]` are mass-normalized,
//! `XᵀMX = I`, `XᵀKX = Ω² = diag(ω²)`; the reported orthogonality errors are
//! `max|XᵀMX − I|` and `max|XᵀKX − Ω²|` (absolute, in the units of `K`). Frequencies are
//! `f = ω/2π` in Hz, ascending. A mode with `|ω²| <= tol_rigid · max|ω²|` is a rigid-body (or
//! rolling) mode, one with a negative `ω²` beyond that is an unstable (divergent) one. Each mode
//! is also given scaled to a unit largest component, `φ = x / max|x|`, with modal mass `φᵀMφ`
//! and modal stiffness `φᵀKφ`. Signs are chosen so that the largest component is positive.
//!
//! **Modal damping.** For the mass-normalized shapes `ζᵣ = xᵣᵀ C xᵣ / (2 ωᵣ)` (none for rigid or
//! unstable modes). The damping is proportional when `XᵀCX` is diagonal; the
//! non-proportionality measure is `max_{i≠j} |(XᵀCX)ᵢⱼ| / max_k |(XᵀCX)ₖₖ|` over the elastic
//! modes (0 for proportional damping; of order 1 or more means the modal damping ratios do not
//! describe the damped motion and the exact poles below must be used).
//!
//! **Closed loops.** For a model with loops the problem is solved in the independent
//! coordinates, `K_r z = ω² M_r z` ([`Linearization::reduced`]), and the shapes are mapped back
//! to every coordinate, `x = N z`; since `NᵀMN = M_r`, `XᵀMX = I` holds with the full `M`, and
//! the modal damping `XᵀCX` and the checks above are those of the full matrices. When `K_r` is
//! not symmetric (a static force that is no potential, [`LoopMap::asymmetry`](crate::LoopMap)
//! above [`SYMMETRY_TOL`]) the general eigenproblem of `M_r⁻¹ K_r` is solved instead of the
//! Cholesky one; a complex eigenvalue there is an error, since no real undamped mode exists.
//!
//! **Damped modes.** The exact poles are the `2n` eigenvalues `λ` of the first-order state matrix
//! `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (see [`Linearization::state_eigenvalues`]). Each oscillatory
//! conjugate pair is reported once (the one with `Im λ > 0`) with damped frequency
//! `|Im λ|/2π`, natural frequency `|λ|/2π` and damping ratio `−Re λ/|λ|`; real poles (overdamped
//! modes, or divergent ones when positive) are listed separately; zero poles (rigid-body modes)
//! are counted. The complex eigenvectors (damped mode shapes) are in [`damped`](crate::damped).

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix};

use crate::direction::CoordinateDirection;
use crate::error::AnalysisError;
use crate::linearize::{Linearization, SYMMETRY_TOL};
use crate::stability::split_zero_poles;

/// Thresholds of the mode classification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeOptions {
    /// A mode is rigid when `|ω²| <= tol_rigid · max|ω²|`.
    pub tol_rigid: f64,
    /// A pole is zero when `|λ| <= tol_pole · max|λ|`.
    pub tol_pole: f64,
    /// A pole is real when `|Im λ| <= tol_real · |λ|`.
    pub tol_real: f64,
}

impl Default for ModeOptions {
    fn default() -> Self {
        ModeOptions {
            tol_rigid: 1e-8,
            tol_pole: 1e-6,
            tol_real: 1e-9,
        }
    }
}

/// What kind of undamped mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// `ω² ≈ 0`: a rigid-body or rolling motion.
    Rigid,
    /// `ω² > 0`: a vibration.
    Elastic,
    /// `ω² < 0`: a divergence (the equilibrium is unstable along it).
    Unstable,
}

/// One undamped mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Its kind.
    pub kind: ModeKind,
    /// The eigenvalue `ω²` (rad²/s²), signed.
    pub omega_squared: f64,
    /// `ω` (rad/s) for an elastic mode, 0 otherwise.
    pub omega: f64,
    /// `ω/2π` (Hz) for an elastic mode, 0 otherwise.
    pub frequency_hz: f64,
    /// Mass-normalized shape `x` (`xᵀMx = 1`), one entry per coordinate.
    pub shape: Vec<f64>,
    /// `xᵀMx` of the mass-normalized shape (1 up to rounding).
    pub modal_mass: f64,
    /// `xᵀKx` of the mass-normalized shape (`ω²` up to rounding).
    pub modal_stiffness: f64,
    /// The shape scaled to a largest component of 1.
    pub shape_unit_max: Vec<f64>,
    /// `φᵀMφ` of the unit-max shape.
    pub modal_mass_unit_max: f64,
    /// `φᵀKφ` of the unit-max shape.
    pub modal_stiffness_unit_max: f64,
    /// `ζ = xᵀCx / (2ω)` for an elastic mode.
    pub damping_ratio: Option<f64>,
    /// The shape as a unit direction with the coordinates it moves (eigenvalue `ω²`).
    pub direction: CoordinateDirection,
}

/// The undamped modes of a linearization.
#[derive(Debug, Clone, PartialEq)]
pub struct UndampedModes {
    /// Coordinate names, the order of every shape.
    pub coordinates: Vec<String>,
    /// The modes, ascending in `ω²`.
    pub modes: Vec<Mode>,
    /// The mass-normalized shapes as the columns of `X`.
    pub shapes: DMatrix<f64>,
    /// The modal damping matrix `XᵀCX`.
    pub modal_damping: DMatrix<f64>,
    /// `max|XᵀMX − I|`.
    pub mass_orthogonality_error: f64,
    /// `max|XᵀKX − Ω²|`.
    pub stiffness_orthogonality_error: f64,
    /// `max_{i≠j} |(XᵀCX)ᵢⱼ| / max_k |(XᵀCX)ₖₖ|` over the elastic modes.
    pub non_proportionality: f64,
}

impl UndampedModes {
    /// The frequencies in Hz, ascending (0 for rigid and unstable modes).
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.modes.iter().map(|m| m.frequency_hz).collect()
    }

    /// Number of rigid modes.
    pub fn rigid_count(&self) -> usize {
        self.modes
            .iter()
            .filter(|m| m.kind == ModeKind::Rigid)
            .count()
    }
}

/// An oscillatory pole pair `λ, λ̄` of the damped model, reported by `λ` with `Im λ > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedPole {
    /// The pole with positive imaginary part (1/s).
    pub eigenvalue: Complex<f64>,
    /// `|Im λ| / 2π` (Hz).
    pub damped_frequency_hz: f64,
    /// `|λ| / 2π` (Hz).
    pub natural_frequency_hz: f64,
    /// `−Re λ / |λ|`.
    pub damping_ratio: f64,
}

/// The exact poles of the damped linear model.
#[derive(Debug, Clone, PartialEq)]
pub struct DampedModes {
    /// All `2n` eigenvalues of the state matrix, by magnitude.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Oscillatory pairs, each once, ascending in natural frequency.
    pub oscillatory: Vec<DampedPole>,
    /// Real non-zero poles (1/s), ascending in magnitude: overdamped when negative, divergent when
    /// positive.
    pub overdamped: Vec<f64>,
    /// Number of zero poles (rigid-body or rolling motions).
    pub zero_poles: usize,
}

/// The undamped modes with the default thresholds.
///
/// For the quarter car, `det(K − ω² M) = 0` gives `ω₁² ω₂² = det K / det M = k_s k_t / (m_s m_u)`
/// and `ω₁² + ω₂² = k_s / m_s + (k_s + k_t) / m_u`:
///
/// ```
/// use mbody_compiler::EvaluatedModel;
/// use mbody_core::{EquilibriumOptions, Linearization, Model, find_equilibrium, undamped_modes};
///
/// let car = EvaluatedModel::compile(include_str!("../../models/quarter_car.mbd"))
///     .expect("the README's quarter car compiles");
/// let p = car.params();
/// let (m_s, m_u, k_s, k_t, l_s, r, g) = (300.0, 40.0, 20e3, 200e3, 0.3, 0.3, 9.81);
/// let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default())?;
/// let modes = undamped_modes(&Linearization::at_equilibrium(&car, &p, &eq)?)?;
/// let w2: Vec<f64> = modes.modes.iter().map(|m| m.omega * m.omega).collect();
/// assert!((w2[0] * w2[1] / (k_s * k_t / (m_s * m_u)) - 1.0).abs() < 1e-9);
/// assert!(((w2[0] + w2[1]) / (k_s / m_s + (k_s + k_t) / m_u) - 1.0).abs() < 1e-9);
/// # let _ = (l_s, r, g);
/// # Ok::<(), mbody_core::AnalysisError>(())
/// ```
pub fn undamped_modes(lin: &Linearization) -> Result<UndampedModes, AnalysisError> {
    undamped_modes_with(lin, &ModeOptions::default())
}

fn quad(a: &DMatrix<f64>, x: &[f64]) -> f64 {
    let n = x.len();
    let mut s = 0.0;
    for j in 0..n {
        for i in 0..n {
            s += x[i] * a[(i, j)] * x[j];
        }
    }
    s
}

/// `K x = ω² M x` of a tree linearization (or a reduced one) by Cholesky (module docs): the
/// eigenvalues ascending and the mass-normalized shapes as columns.
fn symmetric_problem(lin: &Linearization) -> Result<(Vec<f64>, DMatrix<f64>), AnalysisError> {
    let names = &lin.coordinates;
    let chol = crate::eigen::mass_cholesky(&lin.mass, names)?;
    let l = chol.l();
    let k = (&lin.stiffness + lin.stiffness.transpose()) * 0.5;
    let singular = AnalysisError::MassMatrixNotPositiveDefinite {
        smallest_eigenvalue: 0.0,
        coordinate: names.first().cloned().unwrap_or_else(|| "?".to_string()),
        direction: Vec::new(),
    };
    let y = l.solve_lower_triangular(&k).ok_or(singular.clone())?; // L⁻¹ K
    let z = l
        .solve_lower_triangular(&y.transpose())
        .ok_or(singular.clone())?; // L⁻¹ K L⁻ᵀ
    let (omega2, v) = crate::eigen::symmetric(&z, "reduced stiffness L⁻¹KL⁻ᵀ")?;
    let x = l.tr_solve_lower_triangular(&v).ok_or(singular)?; // L⁻ᵀ V
    Ok((omega2.to_vec(), x))
}

/// `K_r z = ω² M_r z` with a non-symmetric `K_r` (a static force that is no potential): the
/// eigenvalues of `M_r⁻¹ K_r` by the real Schur form, each real one's shape the right singular
/// vector of `M_r⁻¹ K_r − ω² I` of least singular value, mass-normalized (`zᵀ M_r z = 1`).
/// A complex eigenvalue means there is no real undamped mode: an error that says so.
fn general_problem(
    lin: &Linearization,
    asymmetry: f64,
) -> Result<(Vec<f64>, DMatrix<f64>), AnalysisError> {
    let f = lin.dof();
    let chol = crate::eigen::mass_cholesky(&lin.mass, &lin.coordinates)?;
    let a = chol.solve(&lin.stiffness);
    let mut w = crate::eigen::general(&a, "M_r⁻¹ K_r")?;
    let scale = w
        .iter()
        .fold(0.0_f64, |s, l| s.max(l.norm()))
        .max(f64::MIN_POSITIVE);
    if let Some(c) = w.iter().find(|l| l.im.abs() > 1e-9 * scale) {
        return Err(AnalysisError::ComplexUndampedMode {
            asymmetry,
            eigenvalue: *c,
        });
    }
    w.sort_by(|x, y| x.re.total_cmp(&y.re));
    let mut x = DMatrix::zeros(f, f);
    for (c, l) in w.iter().enumerate() {
        let shifted = &a - DMatrix::identity(f, f) * l.re;
        let svd = shifted.svd(false, true);
        let v_t = svd.v_t.ok_or(AnalysisError::EigenNoConvergence {
            matrix: "M_r⁻¹ K_r − ω² I",
            size: f,
        })?;
        let k = svd.singular_values.imin();
        let z = v_t.row(k).transpose();
        let mass = (z.transpose() * &lin.mass * &z)[(0, 0)];
        x.set_column(c, &(z / mass.sqrt()));
    }
    Ok((w.iter().map(|l| l.re).collect(), x))
}

/// The undamped modes (see the module docs).
pub fn undamped_modes_with(
    lin: &Linearization,
    options: &ModeOptions,
) -> Result<UndampedModes, AnalysisError> {
    lin.validate()?;
    let names = &lin.coordinates;
    let (omega2, mut x) = match &lin.loops {
        None => symmetric_problem(lin)?,
        Some(map) => {
            let red = lin.reduced()?;
            let (w, z) = if map.asymmetry <= SYMMETRY_TOL {
                symmetric_problem(&red)?
            } else {
                general_problem(&red, map.asymmetry)?
            };
            (w, &map.basis * z)
        }
    };
    let n = x.ncols();
    let k = (&lin.stiffness + lin.stiffness.transpose()) * 0.5;
    let m = (&lin.mass + lin.mass.transpose()) * 0.5;
    for mut col in x.column_iter_mut() {
        let big = col
            .iter()
            .fold(0.0_f64, |b, &c| if c.abs() > b.abs() { c } else { b });
        if big < 0.0 {
            col.neg_mut();
        }
    }
    let xt = x.transpose();
    let mm = &xt * &m * &x;
    let kk = &xt * &k * &x;
    let cm = &xt * &lin.damping * &x;
    let mut mass_err = 0.0_f64;
    let mut stiff_err = 0.0_f64;
    for j in 0..n {
        for i in 0..n {
            let (dm, dk) = if i == j { (1.0, omega2[i]) } else { (0.0, 0.0) };
            mass_err = mass_err.max((mm[(i, j)] - dm).abs());
            stiff_err = stiff_err.max((kk[(i, j)] - dk).abs());
        }
    }
    let scale = omega2.iter().fold(0.0_f64, |a, &w| a.max(w.abs()));
    let mut modes = Vec::with_capacity(n);
    for r in 0..n {
        let w2 = omega2[r];
        let kind = if w2.abs() <= options.tol_rigid * scale {
            ModeKind::Rigid
        } else if w2 > 0.0 {
            ModeKind::Elastic
        } else {
            ModeKind::Unstable
        };
        let omega = if kind == ModeKind::Elastic {
            w2.sqrt()
        } else {
            0.0
        };
        let shape: Vec<f64> = x.column(r).iter().copied().collect();
        let big = shape.iter().fold(0.0_f64, |a, &c| a.max(c.abs()));
        let shape_unit_max: Vec<f64> = if big > 0.0 {
            shape.iter().map(|c| c / big).collect()
        } else {
            shape.clone()
        };
        modes.push(Mode {
            kind,
            omega_squared: w2,
            omega,
            frequency_hz: omega / (2.0 * PI),
            modal_mass: mm[(r, r)],
            modal_stiffness: kk[(r, r)],
            modal_mass_unit_max: quad(&m, &shape_unit_max),
            modal_stiffness_unit_max: quad(&k, &shape_unit_max),
            damping_ratio: (kind == ModeKind::Elastic).then(|| cm[(r, r)] / (2.0 * omega)),
            direction: CoordinateDirection::new(w2, &shape, names),
            shape,
            shape_unit_max,
        });
    }
    let elastic: Vec<usize> = (0..n)
        .filter(|&r| modes[r].kind == ModeKind::Elastic)
        .collect();
    let mut diag = 0.0_f64;
    let mut off = 0.0_f64;
    for &i in &elastic {
        diag = diag.max(cm[(i, i)].abs());
        for &j in &elastic {
            if i != j {
                off = off.max(cm[(i, j)].abs());
            }
        }
    }
    let non_proportionality = if off == 0.0 {
        0.0
    } else if diag == 0.0 {
        f64::INFINITY
    } else {
        off / diag
    };
    Ok(UndampedModes {
        coordinates: names.clone(),
        modes,
        shapes: x,
        modal_damping: cm,
        mass_orthogonality_error: mass_err,
        stiffness_orthogonality_error: stiff_err,
        non_proportionality,
    })
}

/// The exact damped poles with the default thresholds.
///
/// The poles are the roots of `det(s² M + s C + K) = 0`: their product over all four is
/// `det K / det M` and their sum `−tr(M⁻¹ C)`. For the quarter car, with `c_s` and `c_t` on
/// the suspension and the tire:
///
/// ```
/// use mbody_compiler::EvaluatedModel;
/// use mbody_core::{EquilibriumOptions, Linearization, Model, damped_modes, find_equilibrium};
///
/// let car = EvaluatedModel::compile(include_str!("../../models/quarter_car.mbd"))
///     .expect("the README's quarter car compiles");
/// let p = car.params();
/// let (m_s, m_u, k_s, k_t, l_s, r, g) = (300.0, 40.0, 20e3, 200e3, 0.3, 0.3, 9.81);
/// let (c_s, c_t) = (1.5e3, 50.0);
/// let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default())?;
/// let poles = damped_modes(&Linearization::at_equilibrium(&car, &p, &eq)?)?;
/// assert_eq!(poles.oscillatory.len(), 2, "body and wheel hop, both underdamped");
/// let (mut sum, mut product) = (0.0, 1.0);
/// for pole in &poles.oscillatory {
///     let s = pole.eigenvalue;
///     assert!(s.re < 0.0, "a decaying pole");
///     sum += 2.0 * s.re;
///     product *= s.norm_sqr();
/// }
/// assert!((sum / -(c_s / m_s + (c_s + c_t) / m_u) - 1.0).abs() < 1e-9);
/// assert!((product / (k_s * k_t / (m_s * m_u)) - 1.0).abs() < 1e-9);
/// # let _ = (l_s, r, g);
/// # Ok::<(), mbody_core::AnalysisError>(())
/// ```
pub fn damped_modes(lin: &Linearization) -> Result<DampedModes, AnalysisError> {
    damped_modes_with(lin, &ModeOptions::default())
}

/// The exact damped poles (see the module docs).
pub fn damped_modes_with(
    lin: &Linearization,
    options: &ModeOptions,
) -> Result<DampedModes, AnalysisError> {
    let eigenvalues = lin.state_eigenvalues()?;
    let (zero_poles, rest, _) = split_zero_poles(&eigenvalues, options.tol_pole);
    let mut oscillatory = Vec::new();
    let mut overdamped = Vec::new();
    for l in rest {
        let mag = l.norm();
        if l.im.abs() <= options.tol_real * mag {
            overdamped.push(l.re);
        } else if l.im > 0.0 {
            oscillatory.push(DampedPole {
                eigenvalue: l,
                damped_frequency_hz: l.im.abs() / (2.0 * PI),
                natural_frequency_hz: mag / (2.0 * PI),
                damping_ratio: -l.re / mag,
            });
        }
    }
    oscillatory.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    overdamped.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    Ok(DampedModes {
        eigenvalues,
        oscillatory,
        overdamped,
        zero_poles,
    })
}

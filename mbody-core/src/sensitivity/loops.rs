//! Sensitivities of a model with closed loops, in the bordered formulation.
//!
//! Convention as everywhere: `M q̈ + Φ_qᵀ λ = Q`, `Φ(q) = 0`; `G(λ) = Σ_i λ_i ∂²Φ_i/∂q²` is the
//! geometric stiffness and `K = −∂Q/∂q + G(λ)` the stiffness of the linearization
//! ([`crate::linearize`]).
//!
//! **Equilibrium.** The equilibrium solves `Q_static(q, p) − Φ_q(q, p)ᵀ λ = 0` on the free
//! coordinates `f` and `Φ(q, p) = 0`. Differentiating both by `p_k` (the pinned coordinates
//! held, their force rows dropped as in the Newton iteration):
//!
//! ```text
//! [ K_ff    Φ_q,fᵀ ] [ dq_f/dp_k ]   [ ∂Q_static,f/∂p_k − (∂Φ_q/∂p_k)ᵀ_f λ ]
//! [ Φ_q,f   0      ] [ dλ/dp_k   ] = [ −∂Φ/∂p_k                          ]
//! ```
//!
//! so the joint forces' sensitivities `dλ/dp` come with the shift, and no basis of the null
//! space is differentiated. The bordered matrix is regular when `K` is regular on the motions
//! that keep `Φ = 0` (`N_fᵀ K_ff N_f`, `N_f` a basis of the null space of `Φ_q,f`) and `Φ_q,f`
//! has full rank; a singular `N_fᵀ K_ff N_f` (a free rolling direction) is refused with its
//! directions, as for a tree; with redundant constraints the multipliers' shift is the one of
//! least (equilibrated) norm, and a parameter that would make the redundant equations
//! inconsistent is refused.
//!
//! **Matrices.** `M` and `C` move as for a tree. `K` takes `∂²V/∂q²`'s derivatives (so the
//! static forces must be potentials: [`Linearization::stiffness_mismatch`] is checked) and the
//! total derivative of the geometric stiffness, which is linear in `λ`:
//!
//! ```text
//! dG/dp_k = ∂G(λ)/∂p_k + G'(λ)[dq0/dp_k] + G(dλ/dp_k),
//! dΦ_q/dp_k = ∂Φ_q/∂p_k + Φ_q'[dq0/dp_k].
//! ```
//!
//! **Frequencies.** The constrained eigenproblem is `K φ + Φ_qᵀ μ = ω² M φ`, `Φ_q φ = 0`,
//! `φᵀ M φ = 1` (in a basis `N` of the null space of `Φ_q`: `φ = N z`, `K_r z = ω² M_r z`, and
//! `μ` solves `Φ_qᵀ μ = (ω² M − K) φ`, consistent because `Nᵀ (ω² M − K) N z = 0`).
//! Differentiating both equations,
//!
//! ```text
//! (K − ω² M) dφ + Φ_qᵀ dμ + (dK − ω² dM − dω² M) φ + dΦ_qᵀ μ = 0,   Φ_q dφ + dΦ_q φ = 0,
//! ```
//!
//! and multiplying the first by `φᵀ`: `φᵀ Φ_qᵀ = 0` removes `dμ`, and for a symmetric `K`,
//! `φᵀ (K − ω² M) = −μᵀ Φ_q`, so `φᵀ (K − ω² M) dφ = −μᵀ Φ_q dφ = μᵀ dΦ_q φ`. Hence
//!
//! ```text
//! dω²/dp_k = φᵀ (dK − ω² dM) φ + 2 μᵀ dΦ_q φ.
//! ```
//!
//! This is `zᵀ (dK_r − ω² dM_r) z` of the reduced problem with the basis' own derivative: with
//! `dK_r = dNᵀ K N + Nᵀ dK N + Nᵀ K dN` (and `M` alike), the terms in `dN` give
//! `2 zᵀ dNᵀ (K − ω² M) φ = −2 μᵀ Φ_q dN z = 2 μᵀ dΦ_q φ` by `Φ_q dN = −dΦ_q N`. So the
//! bordered identity is the reduced formula with the basis handled exactly, and
//! [`Sensitivities::reduced`] gives that second derivation (tests/sensitivity_loops.rs
//! compares the two, and both with central differences of the whole analysis).
//!
//! **Reduced form.** For the damping ratios and the damped poles, which need eigenvector
//! derivatives or a quadratic eigenproblem, the analysis runs on the reduced linearization
//! ([`Linearization::reduced`]) with the reduced matrices' total derivatives. The basis of
//! coordinate partitioning is `N = [I; −Φ_d⁻¹ Φ_i]` (independent rows, then dependent, in
//! coordinate order), so its independent rows do not move, and `Φ_q N = 0` gives its
//! dependent rows' derivative: `Φ_q,d dN_d = −dΦ_q N`. The reduced coordinates are coordinates
//! of the model, so `dq0/dp` restricted to them is the reduced equilibrium's shift. A mode
//! shape in every coordinate is `φ = N z`, so `dφ = dN z + N dz`.
//!
//! **Responses.** The frequency-domain and step responses of a model with loops are those of
//! the reduced model, `M_r δz̈ + C_r δż + K_r δz = Nᵀ B_u δu + Nᵀ B_ud δu̇`, mapped back by
//! `δq = N δz`. An output `y = cᵀ δq = (Nᵀ c)ᵀ δz` (the ISO 2631 `a_w`'s point, the step
//! peak's coordinate) and a contact's deflection Jacobian `D_q δq = (D_q N) δz` become rows of
//! the reduced model, and everything reduced moves with the parameter through `N` as well
//! ([`ReducedResponse`]):
//!
//! ```text
//! d(Nᵀ c) = dNᵀ c + Nᵀ dc,    d(D_q N) = dD_q N + D_q dN,
//! d(Nᵀ B_u) = dNᵀ B_u + Nᵀ dB_u,    d(Nᵀ B_ud) = dNᵀ B_ud + Nᵀ dB_ud,
//! ```
//!
//! with `dM_r`, `dK_r`, `dC_r` as above, `dB_u`, `dB_ud` the total derivatives in every
//! coordinate ([`super::inputs`], along `(e_k, dq0/dp_k)`) and `dc`, `dD_q` the caller's. The
//! tree formulas of [`super::comfort`], [`super::response`] and [`super::deflection`] then run
//! on the reduced model with a moving output.

use nalgebra::{DMatrix, DVector};

use super::inputs::InputDerivatives;
use super::{ModalDampingSensitivity, Sensitivities, eval};
use crate::constrained::{null_space, scaled_min_norm_solve};
use crate::derivatives::ParameterDerivatives;
use crate::direction::CoordinateDirection;
use crate::error::AnalysisError;
use crate::linearize::{Linearization, LoopMap};
use crate::model::{State, check_len};
use crate::modes::undamped_modes;
use crate::partition::RANK_TOL;

/// Relative mismatch between `∂²V/∂q² + G` and `K = −∂Q/∂q + G` above which the static forces
/// are not all potentials, and the generated `∂K/∂p` (of `∂²V/∂q²`) is not that of `K`.
pub const POTENTIAL_TOL: f64 = 1e-8;

/// What the loops add to the sensitivities of a model with closed loops (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSensitivities {
    /// `Φ_q` at the equilibrium, `r x n`.
    pub jacobian: DMatrix<f64>,
    /// The multipliers `λ` at the equilibrium (the joint force on the coordinates is
    /// `−Φ_qᵀ λ`).
    pub lambda: Vec<f64>,
    /// `dλ/dp`, `r x P`: column `k` is the joint forces' shift per unit `p_k`.
    pub multipliers: DMatrix<f64>,
    /// `dΦ_q/dp_k`, the equilibrium shift included, one `r x n` matrix per parameter.
    pub jacobian_dp: Vec<DMatrix<f64>>,
}

/// The loop map of `lin`, refusing a linearization that lost it or whose static forces are
/// not all potentials.
pub(super) fn loop_map(lin: &Linearization) -> Result<&LoopMap, AnalysisError> {
    let map = lin
        .loops
        .as_ref()
        .ok_or_else(|| AnalysisError::InvalidOption {
            option: "lin",
            value: "a linearization without the loops' independent directions".into(),
            expected: "the linearization of the model with closed loops about its equilibrium \
                   (Linearization::at_equilibrium)",
        })?;
    if lin.stiffness_mismatch.is_nan() || lin.stiffness_mismatch > POTENTIAL_TOL {
        return Err(AnalysisError::InvalidOption {
            option: "model",
            value: format!(
                "static forces that are not all potentials (∂²V/∂q² + G differs from \
                 −∂Q/∂q + G by {:.1e} of |K|)",
                lin.stiffness_mismatch
            ),
            expected: "static forces that are potentials: the sensitivities of a model with \
                       loops differentiate K = ∂²V/∂q² + G",
        });
    }
    Ok(map)
}

/// The shift `dq0/dp` (`n x P`) and `dλ/dp` (`r x P`) of the bordered equilibrium of `lin`
/// with the coordinates not in `free` held (module docs), and `Φ_q`, `∂Φ_q/∂p` (`r n P`).
pub(super) struct Shift {
    pub equilibrium: DMatrix<f64>,
    pub multipliers: DMatrix<f64>,
    pub jacobian: DMatrix<f64>,
    pub jacobian_dp: Vec<f64>,
}

pub(super) fn shift<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    free: &[usize],
    scratch: &mut M::Scratch,
) -> Result<Shift, AnalysisError> {
    let map = loop_map(lin)?;
    let info = model.info();
    let (n, np, r) = (info.dof(), info.params.len(), info.equation_count());
    check_len("lambda", map.lambda.len(), r)?;
    let (q0, u0) = (lin.q0.as_slice(), lin.u0.as_slice());
    let s = State::at_rest(0.0, q0, u0);
    let sq = State::configuration(q0);
    let dq_static = eval(n * np, |o| model.static_forces_dp(p, &s, scratch, o))?;
    let phi_dp = eval(r * np, |o| model.constraints_dp(p, &sq, scratch, o))?;
    let jacobian_dp = eval(r * n * np, |o| {
        model.constraint_jacobian_dp(p, &sq, scratch, o)
    })?;
    let jacobian = DMatrix::from_vec(
        r,
        n,
        eval(r * n, |o| model.constraint_jacobian(p, &sq, scratch, o))?,
    );
    let nf = free.len();
    let jf = DMatrix::from_fn(r, nf, |i, j| jacobian[(i, free[j])]);
    let k_ff = DMatrix::from_fn(nf, nf, |i, j| lin.stiffness[(free[i], free[j])]);
    check_regular(&jf, &k_ff, free, &info.coordinate_names())?;
    let mut a = DMatrix::zeros(nf + r, nf + r);
    a.view_mut((0, 0), (nf, nf)).copy_from(&k_ff);
    a.view_mut((0, nf), (nf, r)).copy_from(&jf.transpose());
    a.view_mut((nf, 0), (r, nf)).copy_from(&jf);
    let (mut equilibrium, mut multipliers) = (DMatrix::zeros(n, np), DMatrix::zeros(r, np));
    for k in 0..np {
        let mut b = DVector::zeros(nf + r);
        for (i, &c) in free.iter().enumerate() {
            let load: f64 = (0..r)
                .map(|l| jacobian_dp[l + c * r + k * r * n] * map.lambda[l])
                .sum();
            b[i] = dq_static[c + k * n] - load;
        }
        for l in 0..r {
            b[nf + l] = -phi_dp[l + k * r];
        }
        let x = scaled_min_norm_solve(&a, &b).ok_or(AnalysisError::EigenNoConvergence {
            matrix: "bordered static system [K Φ_qᵀ; Φ_q 0]",
            size: nf + r,
        })?;
        let residual = (&a * &x - &b).amax();
        let scale = b.amax() + a.amax() * x.amax();
        if residual > 1e-8 * scale {
            return Err(AnalysisError::InvalidOption {
                option: "parameter",
                value: format!(
                    "{} (the redundant loop equations would not stay consistent: the \
                     bordered system's residual is {residual:.1e} of {scale:.1e})",
                    info.params[k].name
                ),
                expected: "parameters that keep the redundant constraint equations of the loops \
                           dependent",
            });
        }
        for (i, &c) in free.iter().enumerate() {
            equilibrium[(c, k)] = x[i];
        }
        for l in 0..r {
            multipliers[(l, k)] = x[nf + l];
        }
    }
    Ok(Shift {
        equilibrium,
        multipliers,
        jacobian,
        jacobian_dp,
    })
}

/// Refuses a stiffness that is singular on the free motions that keep `Φ = 0`, naming those
/// directions by coordinate.
fn check_regular(
    jf: &DMatrix<f64>,
    k_ff: &DMatrix<f64>,
    free: &[usize],
    names: &[String],
) -> Result<(), AnalysisError> {
    let nb = null_space(jf.as_slice(), jf.nrows(), jf.ncols());
    if nb.ncols() == 0 {
        return Ok(());
    }
    let kr = nb.transpose() * k_ff * &nb;
    let eig = ((&kr + kr.transpose()) * 0.5).symmetric_eigen();
    let scale = eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let free_names: Vec<String> = free.iter().map(|&f| names[f].clone()).collect();
    let directions: Vec<Vec<(String, f64)>> = (0..nb.ncols())
        .filter(|&i| eig.eigenvalues[i].abs() <= 1e-10 * scale)
        .map(|i| {
            let v: Vec<f64> = (&nb * eig.eigenvectors.column(i)).iter().copied().collect();
            CoordinateDirection::new(eig.eigenvalues[i], &v, &free_names).components
        })
        .collect();
    if directions.is_empty() {
        Ok(())
    } else {
        Err(AnalysisError::SingularStiffness {
            residual: 0.0,
            dominant: Vec::new(),
            directions,
        })
    }
}

/// Adds the total derivative of the geometric stiffness to `stiffness` and gives the loops'
/// part of the sensitivities (module docs).
pub(super) fn finish<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    shift: Shift,
    stiffness: &mut [DMatrix<f64>],
    scratch: &mut M::Scratch,
) -> Result<LoopSensitivities, AnalysisError> {
    let map = loop_map(lin)?;
    let info = model.info();
    let (n, np, r) = (info.dof(), info.params.len(), info.equation_count());
    let (q0, u0) = (lin.q0.as_slice(), lin.u0.as_slice());
    let sq = State::configuration(q0);
    let lambda = &map.lambda;
    let g_dp = eval(n * n * np, |o| {
        model.geometric_stiffness_dp(p, &sq, lambda, scratch, o)
    })?;
    let mut jacobian_dp = Vec::with_capacity(np);
    for (k, dk) in stiffness.iter_mut().enumerate() {
        *dk += DMatrix::from_column_slice(n, n, &g_dp[k * n * n..(k + 1) * n * n]);
        let mut dj =
            DMatrix::from_column_slice(r, n, &shift.jacobian_dp[k * r * n..(k + 1) * r * n]);
        let v: Vec<f64> = shift.equilibrium.column(k).iter().copied().collect();
        if v.iter().any(|&x| x != 0.0) {
            let sv = State::new(0.0, q0, &v, u0, &[]);
            let gr = eval(n * n, |o| {
                model.geometric_stiffness_rate(p, &sv, lambda, scratch, o)
            })?;
            *dk += DMatrix::from_vec(n, n, gr);
            let jr = eval(r * n, |o| {
                model.constraint_jacobian_rate(p, &sv, scratch, o)
            })?;
            dj += DMatrix::from_vec(r, n, jr);
        }
        let dl: Vec<f64> = shift.multipliers.column(k).iter().copied().collect();
        if dl.iter().any(|&x| x != 0.0) {
            let g = eval(n * n, |o| {
                model.geometric_stiffness(p, &sq, &dl, scratch, o)
            })?;
            *dk += DMatrix::from_vec(n, n, g);
        }
        jacobian_dp.push(dj);
    }
    Ok(LoopSensitivities {
        jacobian: shift.jacobian,
        lambda: lambda.clone(),
        multipliers: shift.multipliers,
        jacobian_dp,
    })
}

/// The least-squares `μ` of `Φ_qᵀ μ = b` of least norm, each constraint row of `Φ_q` scaled to
/// a largest entry of 1 first (its multiplier by the inverse) and the rank decided at
/// [`RANK_TOL`] of the largest singular value. The rows of `Φ_qᵀ` (the coordinates) are not
/// equilibrated: a coordinate that no constraint moves, but for a rounding-level entry, would
/// be scaled up with the rounding of `b` in its row and pull `μ` off.
fn multipliers(jac: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let mut jt = jac.transpose();
    let mut scale = vec![1.0; jt.ncols()];
    for (k, mut col) in jt.column_iter_mut().enumerate() {
        let big = col.amax();
        if big > 0.0 {
            col /= big;
            scale[k] = big;
        }
    }
    let svd = jt.svd(true, true);
    let eps = RANK_TOL * svd.singular_values.max();
    let mu = svd.solve(b, eps).ok()?;
    Some(DVector::from_iterator(
        mu.len(),
        mu.iter().zip(&scale).map(|(m, s)| m / s),
    ))
}

/// The reduced linearization, the sensitivities of its matrices, and `dN/dp_k` of the basis.
pub(super) struct Reduced {
    pub lin: Linearization,
    pub sens: Sensitivities,
    pub basis_dp: Vec<DMatrix<f64>>,
}

impl Sensitivities {
    /// `dω²/dp_k` of the constrained mode `φ` (mass-normalized, `Φ_q φ = 0`) of `ω²` by the
    /// bordered identity (module docs).
    pub(super) fn bordered_frequency(
        &self,
        lin: &Linearization,
        phi: &DVector<f64>,
        omega_squared: f64,
    ) -> Result<Vec<f64>, AnalysisError> {
        let ls = self.loop_part()?;
        let rhs = (&lin.mass * omega_squared - &lin.stiffness) * phi;
        let mu = multipliers(&ls.jacobian, &rhs).ok_or(AnalysisError::EigenNoConvergence {
            matrix: "transposed constraint Jacobian",
            size: lin.dof(),
        })?;
        Ok((0..self.params.len())
            .map(|k| {
                let a = &self.stiffness[k] - &self.mass[k] * omega_squared;
                phi.dot(&(a * phi)) + 2.0 * mu.dot(&(&ls.jacobian_dp[k] * phi))
            })
            .collect())
    }

    fn loop_part(&self) -> Result<&LoopSensitivities, AnalysisError> {
        self.loops
            .as_ref()
            .ok_or_else(|| AnalysisError::InvalidOption {
                option: "sensitivities",
                value: "the sensitivities of a model without loops".into(),
                expected: "the sensitivities of the same model with loops as the linearization",
            })
    }

    /// The reduced linearization of `lin` (a model with loops) and the total derivatives of its
    /// matrices `M_r`, `K_r`, `C_r` (module docs): a tree linearization and its sensitivities,
    /// in the independent coordinates. For a tree model, copies of both.
    pub fn reduced(
        &self,
        lin: &Linearization,
    ) -> Result<(Linearization, Sensitivities), AnalysisError> {
        if lin.loops.is_none() {
            return Ok((lin.clone(), self.clone()));
        }
        let r = self.reduce(lin)?;
        Ok((r.lin, r.sens))
    }

    pub(super) fn reduce(&self, lin: &Linearization) -> Result<Reduced, AnalysisError> {
        let map = loop_map(lin)?;
        let ls = self.loop_part()?;
        let n = lin.dof();
        check_len("sensitivity coordinates", self.equilibrium.nrows(), n)?;
        check_len("sensitivity constraint columns", ls.jacobian.ncols(), n)?;
        let nb = &map.basis;
        let f = nb.ncols();
        let dependent: Vec<usize> = (0..n).filter(|i| !map.independent.contains(i)).collect();
        let jd = DMatrix::from_fn(ls.jacobian.nrows(), dependent.len(), |i, j| {
            ls.jacobian[(i, dependent[j])]
        });
        let nt = nb.transpose();
        let (m, k, c) = (&lin.mass, &lin.stiffness, &lin.damping);
        let moved = |x: &DMatrix<f64>, dx: &DMatrix<f64>, dn: &DMatrix<f64>| {
            dn.transpose() * x * nb + &nt * dx * nb + &nt * x * dn
        };
        let (mut mass, mut stiffness, mut damping, mut basis_dp) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for j in 0..self.params.len() {
            let rhs = -(&ls.jacobian_dp[j] * nb);
            let mut dn = DMatrix::zeros(n, f);
            for col in 0..f {
                let x = scaled_min_norm_solve(&jd, &rhs.column(col).into_owned()).ok_or(
                    AnalysisError::EigenNoConvergence {
                        matrix: "dependent block of the constraint Jacobian",
                        size: dependent.len(),
                    },
                )?;
                for (i, &d) in dependent.iter().enumerate() {
                    dn[(d, col)] = x[i];
                }
            }
            mass.push(moved(m, &self.mass[j], &dn));
            stiffness.push(moved(k, &self.stiffness[j], &dn));
            damping.push(moved(c, &self.damping[j], &dn));
            basis_dp.push(dn);
        }
        let equilibrium = DMatrix::from_fn(f, self.params.len(), |i, j| {
            self.equilibrium[(map.independent[i], j)]
        });
        Ok(Reduced {
            lin: lin.reduced()?,
            sens: Sensitivities {
                params: self.params.clone(),
                range_scale: self.range_scale.clone(),
                equilibrium,
                mass,
                stiffness,
                damping,
                loops: None,
            },
            basis_dp,
        })
    }

    /// The modal damping sensitivities of a model with loops: those of the reduced form, the
    /// shapes' derivatives in every coordinate with the signs of [`undamped_modes`] (module
    /// docs).
    pub(super) fn loop_modal_damping(
        &self,
        lin: &Linearization,
    ) -> Result<Vec<ModalDampingSensitivity>, AnalysisError> {
        let map = loop_map(lin)?;
        let red = self.reduce(lin)?;
        let full = undamped_modes(lin)?;
        let reduced = undamped_modes(&red.lin)?;
        check_len("reduced modes", reduced.modes.len(), full.modes.len())?;
        let nb = &map.basis;
        red.sens
            .modal_damping(&red.lin)?
            .into_iter()
            .map(|mut d| {
                let z = DVector::from_column_slice(&reduced.modes[d.mode].shape);
                let phi = DVector::from_column_slice(&full.modes[d.mode].shape);
                let sign = if phi.dot(&(nb * &z)) < 0.0 { -1.0 } else { 1.0 };
                d.d_shape = d
                    .d_shape
                    .iter()
                    .zip(&red.basis_dp)
                    .map(|(dz, dn)| (dn * &z + nb * dz) * sign)
                    .collect();
                if let Some(zeta) = full.modes[d.mode].damping_ratio {
                    d.damping_ratio = zeta;
                }
                Ok(d)
            })
            .collect()
    }
}

/// A linearization with loops in its reduced form, with the reduced matrices' and input
/// matrices' total derivatives and the basis' derivative, for the responses (module docs).
pub(super) struct ReducedResponse {
    /// The reduced linearization ([`Linearization::reduced`]).
    pub lin: Linearization,
    /// The total derivatives of `M_r`, `K_r`, `C_r` (none when the sensitivities name no
    /// parameter).
    pub sens: Sensitivities,
    /// `d(Nᵀ B_u)/dp_k` and `d(Nᵀ B_ud)/dp_k`.
    pub inputs: InputDerivatives,
    /// `N`, `n x f`.
    pub basis: DMatrix<f64>,
    /// `dN/dp_k`, one `n x f` matrix per parameter.
    pub basis_dp: Vec<DMatrix<f64>>,
}

/// The reduced form of `lin` (a model with loops) with the derivatives of `sens` and `inputs`
/// carried into it (module docs). `sens` may name no parameter (for the value alone).
pub(super) fn reduce_response(
    lin: &Linearization,
    sens: &Sensitivities,
    inputs: &InputDerivatives,
) -> Result<ReducedResponse, AnalysisError> {
    let map = loop_map(lin)?;
    let np = sens.params.len();
    check_len("input derivatives", inputs.b_u.len(), np)?;
    check_len("input rate derivatives", inputs.b_ud.len(), np)?;
    let nb = map.basis.clone();
    if np == 0 {
        let red = lin.reduced()?;
        let f = red.dof();
        return Ok(ReducedResponse {
            lin: red,
            sens: Sensitivities::none(f),
            inputs: InputDerivatives {
                b_u: Vec::new(),
                b_ud: Vec::new(),
            },
            basis: nb,
            basis_dp: Vec::new(),
        });
    }
    let (n, m) = (lin.dof(), lin.inputs.len());
    for (bu, bud) in inputs.b_u.iter().zip(&inputs.b_ud) {
        for d in [bu, bud] {
            check_len("input derivative rows", d.nrows(), n)?;
            check_len("input derivative columns", d.ncols(), m)?;
        }
    }
    let red = sens.reduce(lin)?;
    let nt = nb.transpose();
    let moved =
        |b: &DMatrix<f64>, db: &DMatrix<f64>, dn: &DMatrix<f64>| dn.transpose() * b + &nt * db;
    let b_u = (0..np)
        .map(|k| moved(&lin.b_u, &inputs.b_u[k], &red.basis_dp[k]))
        .collect();
    let b_ud = (0..np)
        .map(|k| moved(&lin.b_ud, &inputs.b_ud[k], &red.basis_dp[k]))
        .collect();
    Ok(ReducedResponse {
        lin: red.lin,
        sens: red.sens,
        inputs: InputDerivatives { b_u, b_ud },
        basis: nb,
        basis_dp: red.basis_dp,
    })
}

impl ReducedResponse {
    /// `Nᵀ c`: the output `y = cᵀ δq` as a row of the reduced model.
    pub fn row(&self, c: &[f64]) -> Vec<f64> {
        (self.basis.transpose() * DVector::from_column_slice(c))
            .iter()
            .copied()
            .collect()
    }

    /// `dNᵀ c + Nᵀ dc` by parameter `k` (`dc` zero when `None`).
    pub fn row_dp(&self, c: &[f64], dc: Option<&[f64]>, k: usize) -> Vec<f64> {
        let mut d = self.basis_dp[k].transpose() * DVector::from_column_slice(c);
        if let Some(dc) = dc {
            d += self.basis.transpose() * DVector::from_column_slice(dc);
        }
        d.iter().copied().collect()
    }
}

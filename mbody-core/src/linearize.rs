//! Linearization about a static equilibrium.
//!
//! About an equilibrium `q0` with the inputs held at `u0` (`q̇ = 0`, `u̇ = 0`, `t = 0`), the
//! equations of motion `M(q) q̈ = Q(t, q, q̇, u, u̇)` become, for small `δq`, `δu`,
//!
//! ```text
//! M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇
//! M = M(q0),  K = ∂²V/∂q²(q0),  C = −∂Q/∂q̇,  B_u = ∂Q/∂u,  B_ud = ∂Q/∂u̇
//! ```
//!
//! **Friction.** A friction element's force `N tanh(ṡ / V)` ([`Model::linear_damping`]) is zero
//! at rest, so it is in none of `K`, `B_u` and the static forces; its rate Jacobian `N/V` at
//! rest, a damper steep enough to lock every small motion that moves `s`, is left out of `C` and
//! `B_ud`: the linear model is that of the model without its friction elements. Friction of a
//! Coulomb type has no linearization about rest that a small amplitude would justify (the
//! equivalent viscous damping of harmonic balance, `4N / (π ω a)`, grows without bound as the
//! amplitude `a` falls), so the linear answers are those of the frictionless model, and say so.
//!
//! (`M(q) q̈` has no first-order term because `q̈ = 0` at equilibrium). `K` is the generated
//! tangent stiffness. For forces that come from `V` and from a Rayleigh function quadratic in
//! the rates, `K = −∂Q/∂q` at `q̇ = 0`, `u̇ = 0`; [`Linearization::stiffness_mismatch`] reports
//! how far the two differ, a check on the generated code.
//!
//! The first-order form with state `x = (δq, δq̇)` is
//!
//! ```text
//! ẋ = A x + B δu + B_d δu̇,   A = [[0, I], [−M⁻¹K, −M⁻¹C]],   B = [0; M⁻¹B_u],   B_d = [0; M⁻¹B_ud]
//! ```
//!
//! and its eigenvalues are the poles of the linearized model. They are computed from the
//! similar matrix `S A S⁻¹`, `S = diag(I, I/s)` with `s = sqrt(max|M⁻¹K|)`, which has the same
//! eigenvalues and better balanced entries.
//!
//! **Closed loops.** With the loop equations `Φ(q) = 0` and their multipliers at the
//! equilibrium (`M q̈ + Φ_qᵀ λ = Q`), the linearized equations are
//!
//! ```text
//! M δq̈ + C δq̇ + K δq + Φ_qᵀ δλ = B_u δu + B_ud δu̇,   Φ_q δq = 0,
//! K = −∂Q/∂q + G(λ),   G(λ) = Σ λ_i ∂²Φ_i/∂q²  (the geometric stiffness of the loaded joints)
//! ```
//!
//! `K` here is `−∂Q/∂q` rather than the generated `∂²V/∂q²`, so static forces that are no
//! potential count too; [`Linearization::stiffness_mismatch`] compares the two as for a tree.
//! The motions that keep `Φ = 0` are `δq = N δz` with `N` from coordinate partitioning
//! ([`crate::partition`]): `δz` are the independent coordinates themselves. Partitioning,
//! rather than an orthonormal null space, is chosen so that the reduced coordinates are
//! coordinates of the model, with names and units the study can show, the same split the
//! assembly uses for its branch; the pivoting keeps the dependent block well conditioned.
//! Multiplying by `Nᵀ` removes `δλ`:
//!
//! ```text
//! M_r δz̈ + C_r δż + K_r δz = Nᵀ B_u δu + Nᵀ B_ud δu̇,   M_r = NᵀMN, C_r = NᵀCN, K_r = NᵀKN
//! ```
//!
//! The matrices of the [`Linearization`] stay in every coordinate, and [`LoopMap`] carries
//! `N`; every analysis ([`Linearization::reduced`]) works on the reduced form and maps its
//! answers back, `δq = N δz`. `K_r` is symmetric when every static force is a potential;
//! [`LoopMap::asymmetry`] says by how much it is not. The state space in every coordinate
//! ([`Linearization::state_space`]) is the acceleration-level (index-1) form of the bordered
//! system, `δq̈ = P (B_u δu + B_ud δu̇ − K δq − C δq̇)` with `P = N M_r⁻¹ Nᵀ`: exact on the
//! motions `δq = N δz`, `δq̇ = N δż`, which it leaves invariant; its further `2(n − f)`
//! eigenvalues are zero (the drift of `Φ_q δq` off the constraints), so the poles are taken
//! from the reduced form instead.

use nalgebra::{Complex, DMatrix};

use crate::equilibrium::Equilibrium;
use crate::error::AnalysisError;
use crate::evaluate::{
    self, ForceJacobian, check_parameters, check_vector, coordinate_names, input_names,
};
use crate::model::{Model, State, check_len};

/// The linear model `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇` about an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// Coordinate names, in the order of the rows and columns.
    pub coordinates: Vec<String>,
    /// Input names, in the order of the columns of `b_u`, `b_ud`.
    pub inputs: Vec<String>,
    /// The coordinates linearized about.
    pub q0: Vec<f64>,
    /// The inputs linearized about.
    pub u0: Vec<f64>,
    /// Mass matrix `M(q0)`, `n x n`.
    pub mass: DMatrix<f64>,
    /// Stiffness `K = ∂²V/∂q²(q0)`, `n x n`.
    pub stiffness: DMatrix<f64>,
    /// Damping `C = −∂Q/∂q̇`, `n x n`.
    pub damping: DMatrix<f64>,
    /// Input matrix `B_u = ∂Q/∂u`, `n x m`.
    pub b_u: DMatrix<f64>,
    /// Input-rate matrix `B_ud = ∂Q/∂u̇`, `n x m`.
    pub b_ud: DMatrix<f64>,
    /// The generalized forces `Q(0, q0, 0, u0, 0)` (zero at an equilibrium).
    pub static_forces: Vec<f64>,
    /// `max|K + ∂Q/∂q| / max(max|K|, tiny)`: 0 when the generated stiffness and force Jacobian
    /// agree (they should for static forces). For a model with loops, `max|∂²V/∂q² + ∂Q/∂q|`
    /// relative to `max|K|`.
    pub stiffness_mismatch: f64,
    /// The independent directions of a model with closed loops; `None` for a tree model.
    pub loops: Option<LoopMap>,
}

/// The independent directions of a linearized model with closed loops (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopMap {
    /// The independent coordinates (indices into the coordinates), ascending.
    pub independent: Vec<usize>,
    /// `N`, `n × f`: `δq = N δz`, `δz` the deviations of the independent coordinates.
    pub basis: DMatrix<f64>,
    /// The multipliers at `q0`.
    pub lambda: Vec<f64>,
    /// The sign of the dependent block's determinant at `q0` ([`crate::partition`]).
    pub determinant_sign: f64,
    /// `max|K_r − K_rᵀ| / max|K_r|`: 0 when every static force is a potential.
    pub asymmetry: f64,
}

/// Relative asymmetry of `K_r` above which the undamped modes take the general eigenproblem.
pub const SYMMETRY_TOL: f64 = 1e-10;

/// The first-order form `ẋ = A x + B δu + B_d δu̇` of a [`Linearization`], `x = (δq, δq̇)`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`, `2n x 2n`.
    pub a: DMatrix<f64>,
    /// `B = [0; M⁻¹B_u]`, `2n x m`.
    pub b: DMatrix<f64>,
    /// `B_d = [0; M⁻¹B_ud]`, `2n x m`.
    pub b_d: DMatrix<f64>,
}

/// Linearizes `model` about `q0` with inputs `u0` (`t = 0`, `q̇ = 0`, `u̇ = 0`).
///
/// `q0` need not be an equilibrium; [`Linearization::static_forces`] shows how far from one it
/// is.
pub fn linearize<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    u0: &[f64],
) -> Result<Linearization, AnalysisError> {
    linearize_with(model, p, q0, u0, None)
}

/// The stiffness `K = −∂Q/∂q + G(λ)` of a model with loops at `q` (module docs).
pub(crate) fn loop_stiffness<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    u: &[f64],
    lambda: &[f64],
    scratch: &mut M::Scratch,
) -> Result<DMatrix<f64>, AnalysisError> {
    let n = q.len();
    let (qd, ud) = (vec![0.0; n], vec![0.0; u.len()]);
    let s = State::new(0.0, q, &qd, u, &ud);
    let dq = evaluate::force_jacobian(model, p, ForceJacobian::Q, &s, scratch)?;
    let mut g = vec![0.0; n * n];
    model.geometric_stiffness(p, &State::configuration(q), lambda, scratch, &mut g)?;
    Ok(DMatrix::from_column_slice(n, n, &g) - dq)
}

/// The multipliers that balance the static forces at `q0` best, `Φ_qᵀ λ = Q_static` by least
/// squares: the equilibrium's own at an equilibrium.
fn balancing_multipliers<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    u0: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Vec<f64>, AnalysisError> {
    let (n, r) = (q0.len(), model.info().equation_count());
    let qs = evaluate::static_forces(model, p, &State::at_rest(0.0, q0, u0), scratch)?;
    let mut jac = vec![0.0; r * n];
    model.constraint_jacobian(p, &State::configuration(q0), scratch, &mut jac)?;
    // Each constraint row scaled to a largest entry of 1 (its multiplier by the inverse), so
    // that the rank decision compares equations in metres with equations in radians.
    let mut jt = DMatrix::from_column_slice(r, n, &jac).transpose();
    let mut scale = vec![1.0; r];
    for (k, mut col) in jt.column_iter_mut().enumerate() {
        let big = col.amax();
        if big > 0.0 {
            col /= big;
            scale[k] = big;
        }
    }
    let svd = jt.svd(true, true);
    let eps = crate::partition::RANK_TOL * svd.singular_values.max();
    let l = svd
        .solve(&qs, eps)
        .map_err(|_| AnalysisError::EigenNoConvergence {
            matrix: "transposed constraint Jacobian",
            size: n,
        })?;
    Ok(l.iter().zip(&scale).map(|(l, s)| l / s).collect())
}

/// [`linearize`] with the multipliers of the loops given (`None`: those that balance the
/// static forces best).
fn linearize_with<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    u0: &[f64],
    lambda: Option<&[f64]>,
) -> Result<Linearization, AnalysisError> {
    check_parameters(model, p)?;
    let coordinates = coordinate_names(model);
    let inputs = input_names(model);
    check_vector("q0", "coordinate", &coordinates, q0)?;
    check_vector("u0", "input", &inputs, u0)?;
    let n = coordinates.len();
    let m = inputs.len();
    let qd = vec![0.0; n];
    let ud = vec![0.0; m];
    let mut scratch = model.scratch();
    let s = State::new(0.0, q0, &qd, u0, &ud);
    let mass = evaluate::mass_matrix(model, p, q0, &mut scratch)?;
    let stiffness = evaluate::stiffness(model, p, &s, &mut scratch)?;
    let mut jac = |w| evaluate::force_jacobian(model, p, w, &s, &mut scratch);
    let dq = jac(ForceJacobian::Q)?;
    let b_u = jac(ForceJacobian::U)?;
    let damping = jac(ForceJacobian::LinearDamping)?;
    let b_ud = jac(ForceJacobian::LinearUd)?;
    let static_forces = evaluate::forces(model, p, &s, &mut scratch)?
        .iter()
        .copied()
        .collect();
    // `other` is the second estimate of `K` that the mismatch compares with: `−∂Q/∂q` for a
    // tree, the generated `∂²V/∂q²` with the geometric stiffness for a model with loops.
    let (stiffness, other, loops) = if model.info().loops.is_empty() {
        (stiffness, -&dq, None)
    } else {
        let r = model.info().equation_count();
        let lambda = match lambda {
            Some(l) => {
                check_len("lambda", l.len(), r)?;
                l.to_vec()
            }
            None => balancing_multipliers(model, p, q0, u0, &mut scratch)?,
        };
        let k = loop_stiffness(model, p, q0, u0, &lambda, &mut scratch)?;
        let other = &stiffness + (&k + &dq);
        let mut jac = vec![0.0; r * n];
        model.constraint_jacobian(p, &State::configuration(q0), &mut scratch, &mut jac)?;
        let part = crate::partition::Partition::of(&jac, r, &coordinates, &[])?;
        let kr = part.basis.transpose() * &k * &part.basis;
        let big = kr.amax();
        let asymmetry = if big > 0.0 {
            (&kr - kr.transpose()).amax() / big
        } else {
            0.0
        };
        let map = LoopMap {
            independent: part.independent,
            basis: part.basis,
            lambda,
            determinant_sign: part.determinant_sign,
            asymmetry,
        };
        (k, other, Some(map))
    };
    let scale = stiffness.amax().max(f64::MIN_POSITIVE);
    let stiffness_mismatch = if n == 0 {
        0.0
    } else {
        (&stiffness - &other).amax() / scale
    };
    Ok(Linearization {
        coordinates,
        inputs,
        q0: q0.to_vec(),
        u0: u0.to_vec(),
        mass,
        stiffness,
        damping,
        b_u,
        b_ud,
        static_forces,
        stiffness_mismatch,
        loops,
    })
}

impl Linearization {
    /// Linearizes `model` about a computed equilibrium (its `q` and inputs `u`).
    ///
    /// The quarter car's matrices are those of two masses on two springs:
    /// `K = [[k_s, −k_s], [−k_s, k_s + k_t]]`, and the road enters through the tire,
    /// `B_u = [0, k_t]ᵀ`:
    ///
    /// ```
    /// use mbody_compiler::EvaluatedModel;
    /// use mbody_core::{EquilibriumOptions, Linearization, Model, find_equilibrium};
    ///
    /// let car = EvaluatedModel::compile(include_str!("../../models/quarter_car.mbd"))
    ///     .expect("the README's quarter car compiles");
    /// let p = car.params();
    /// let (m_s, m_u, k_s, k_t, l_s, r, g) = (300.0, 40.0, 20e3, 200e3, 0.3, 0.3, 9.81);
    /// let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default())?;
    /// let lin = Linearization::at_equilibrium(&car, &p, &eq)?;
    /// let k = &lin.stiffness;
    /// assert!((k[(0, 0)] - k_s).abs() < 1e-9 && (k[(0, 1)] + k_s).abs() < 1e-9);
    /// assert!((k[(1, 1)] - (k_s + k_t)).abs() < 1e-9);
    /// assert!((lin.b_u[(1, 0)] - k_t).abs() < 1e-9 && lin.b_u[(0, 0)] == 0.0);
    /// assert!((lin.mass[(0, 0)] - m_s).abs() < 1e-12 && (lin.mass[(1, 1)] - m_u).abs() < 1e-12);
    /// # let _ = (l_s, r, g);
    /// # Ok::<(), mbody_core::AnalysisError>(())
    /// ```
    pub fn at_equilibrium<M: Model>(
        model: &M,
        p: &M::Params,
        eq: &Equilibrium,
    ) -> Result<Self, AnalysisError> {
        let lambda = (!eq.lambda.is_empty()).then_some(eq.lambda.as_slice());
        linearize_with(model, p, &eq.q, &eq.u, lambda)
    }

    /// Degrees of freedom `n`.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Checks that the matrices have the sizes of the coordinate and input lists and finite
    /// entries (the fields are public, so a caller may have edited them). Every analysis of a
    /// linearization runs this first.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let n = self.dof();
        let m = self.inputs.len();
        let square = [
            ("mass", "mass matrix entry", &self.mass, n),
            ("stiffness", "stiffness entry", &self.stiffness, n),
            ("damping", "damping entry", &self.damping, n),
            ("b_u", "input matrix entry", &self.b_u, m),
            ("b_ud", "input-rate matrix entry", &self.b_ud, m),
        ];
        for (argument, what, a, cols) in square {
            check_len(argument, a.nrows(), n)?;
            check_len(argument, a.ncols(), cols)?;
            if let Some((index, &value)) = a
                .as_slice()
                .iter()
                .enumerate()
                .find(|(_, v)| !v.is_finite())
            {
                return Err(AnalysisError::NotFinite {
                    what,
                    name: format!("{argument}[{},{}]", index % n.max(1), index / n.max(1)),
                    index,
                    value,
                });
            }
        }
        if let Some(map) = &self.loops {
            check_len("loop basis rows", map.basis.nrows(), n)?;
            check_len(
                "loop basis columns",
                map.basis.ncols(),
                map.independent.len(),
            )?;
            if let Some(&i) = map.independent.iter().find(|&&i| i >= n) {
                return Err(AnalysisError::Size(crate::model::SizeError {
                    argument: "loop independent coordinate index",
                    expected: n,
                    found: i,
                }));
            }
        }
        Ok(())
    }

    /// The linear model in the independent coordinates: a copy for a tree model; for a model
    /// with loops `M_r, K_r, C_r, Nᵀ B_u, Nᵀ B_ud` with the independent coordinates' names and
    /// values (module docs), itself a tree linearization.
    pub fn reduced(&self) -> Result<Linearization, AnalysisError> {
        self.validate()?;
        let Some(map) = &self.loops else {
            return Ok(self.clone());
        };
        let nb = &map.basis;
        let nt = nb.transpose();
        let pick = |v: &[f64]| map.independent.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        let mismatch = self.stiffness_mismatch;
        Ok(Linearization {
            coordinates: map
                .independent
                .iter()
                .map(|&i| self.coordinates[i].clone())
                .collect(),
            inputs: self.inputs.clone(),
            q0: pick(&self.q0),
            u0: self.u0.clone(),
            mass: &nt * &self.mass * nb,
            stiffness: &nt * &self.stiffness * nb,
            damping: &nt * &self.damping * nb,
            b_u: &nt * &self.b_u,
            b_ud: &nt * &self.b_ud,
            static_forces: (&nt * DMatrix::from_column_slice(self.dof(), 1, &self.static_forces))
                .iter()
                .copied()
                .collect(),
            stiffness_mismatch: mismatch,
            loops: None,
        })
    }

    /// The first-order state-space form, in every coordinate (for a model with loops the
    /// acceleration-level form of the module docs). Fails when `M` (or `M_r`) is not positive
    /// definite.
    pub fn state_space(&self) -> Result<StateSpace, AnalysisError> {
        self.validate()?;
        if let Some(map) = &self.loops {
            let red = self.reduced()?;
            let chol = crate::eigen::mass_cholesky(&red.mass, &red.coordinates)?;
            let nb = &map.basis;
            // P X = N M_r⁻¹ Nᵀ X.
            let p = |x: &DMatrix<f64>| nb * chol.solve(&(nb.transpose() * x));
            let n = self.dof();
            let m = self.inputs.len();
            let mut a = DMatrix::zeros(2 * n, 2 * n);
            a.view_mut((0, n), (n, n))
                .copy_from(&DMatrix::identity(n, n));
            a.view_mut((n, 0), (n, n)).copy_from(&(-p(&self.stiffness)));
            a.view_mut((n, n), (n, n)).copy_from(&(-p(&self.damping)));
            let mut b = DMatrix::zeros(2 * n, m);
            b.view_mut((n, 0), (n, m)).copy_from(&p(&self.b_u));
            let mut b_d = DMatrix::zeros(2 * n, m);
            b_d.view_mut((n, 0), (n, m)).copy_from(&p(&self.b_ud));
            return Ok(StateSpace { a, b, b_d });
        }
        let n = self.dof();
        let m = self.inputs.len();
        let chol = crate::eigen::mass_cholesky(&self.mass, &self.coordinates)?;
        let mk = chol.solve(&self.stiffness);
        let mc = chol.solve(&self.damping);
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        a.view_mut((n, 0), (n, n)).copy_from(&(-mk));
        a.view_mut((n, n), (n, n)).copy_from(&(-mc));
        let mut b = DMatrix::zeros(2 * n, m);
        b.view_mut((n, 0), (n, m)).copy_from(&chol.solve(&self.b_u));
        let mut b_d = DMatrix::zeros(2 * n, m);
        b_d.view_mut((n, 0), (n, m))
            .copy_from(&chol.solve(&self.b_ud));
        Ok(StateSpace { a, b, b_d })
    }

    /// The `2n` eigenvalues (poles) of `A`, sorted by magnitude, then by imaginary part; for a
    /// model with loops the `2f` of the reduced form.
    pub fn state_eigenvalues(&self) -> Result<Vec<Complex<f64>>, AnalysisError> {
        self.validate()?;
        if self.loops.is_some() {
            return self.reduced()?.state_eigenvalues();
        }
        let n = self.dof();
        let chol = crate::eigen::mass_cholesky(&self.mass, &self.coordinates)?;
        let mk = chol.solve(&self.stiffness);
        let mc = chol.solve(&self.damping);
        let s = mk.amax().sqrt();
        let s = if s.is_finite() && s > 0.0 { s } else { 1.0 };
        // S A S⁻¹ with S = diag(I, I/s): [[0, s I], [−M⁻¹K / s, −M⁻¹C]].
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n))
            .copy_from(&(DMatrix::identity(n, n) * s));
        a.view_mut((n, 0), (n, n)).copy_from(&(mk * (-1.0 / s)));
        a.view_mut((n, n), (n, n)).copy_from(&(-mc));
        let mut poles = crate::eigen::general(&a, "state matrix")?;
        poles.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
        Ok(poles)
    }
}

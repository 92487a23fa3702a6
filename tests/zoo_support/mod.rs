//! Shared checks of the model-zoo tests: each model's `M`, `K`, `C`, `B_u` and `B_ud` are
//! written by hand in its test from the physics (or, for the larger models, from kinematics
//! written by hand and differentiated with [`hyperdual`] numbers); these helpers compare them
//! entry by entry with mbody's linearization, solve the generalized eigenproblem
//! `K x = ω² M x` of the hand-written matrices independently (in closed form for 2 × 2, else
//! Cholesky `M = L Lᵀ` and the symmetric eigen of `L⁻¹ K L⁻ᵀ` in nalgebra directly) and compare
//! mbody's poles with the eigenvalues of the hand-written first-order system.
#![allow(dead_code)]

pub mod hyperdual;

use mbody::core::{
    Complex, Equilibrium, EquilibriumOptions, Linearization, Model, UndampedModes,
    find_equilibrium, undamped_modes,
};
use nalgebra::DMatrix;

/// Relative tolerance of every comparison with an independent number.
pub const TOL: f64 = 1e-9;

/// mbody's equilibrium from the reference configuration, its linearization and undamped modes.
pub fn analyse<M: Model>(model: &M, p: &M::Params) -> (Equilibrium, Linearization, UndampedModes) {
    let eq = find_equilibrium(model, p, &EquilibriumOptions::default()).expect("equilibrium");
    let lin = Linearization::at_equilibrium(model, p, &eq).expect("linearizes");
    let modes = undamped_modes(&lin).expect("modes");
    (eq, lin, modes)
}

/// `|got − want| <= TOL |want|`.
pub fn assert_close(what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= TOL * want.abs(),
        "{what}: mbody {got:.15e}, by hand {want:.15e}, relative error {:.2e}",
        (got - want).abs() / want.abs()
    );
}

/// `|got − want| <= TOL max(|want|, scale)`: for a value that may be zero (an equilibrium
/// angle), `scale` is the size it is measured against.
pub fn assert_near(what: &str, got: f64, want: f64, scale: f64) {
    assert!(
        (got - want).abs() <= TOL * want.abs().max(scale),
        "{what}: mbody {got:.15e}, by hand {want:.15e}, against {scale:e}"
    );
}

/// Entry by entry, `|got − want| <= TOL |want| + 1e-12 max|want|`: each entry to `TOL`
/// relative to itself, above a floor of round-off for entries that vanish or nearly cancel.
pub fn assert_matrix(what: &str, got: &DMatrix<f64>, want: &DMatrix<f64>) {
    assert_eq!(got.shape(), want.shape(), "{what}: shape");
    let floor = 1e-12 * want.amax();
    for i in 0..want.nrows() {
        for j in 0..want.ncols() {
            let (g, w) = (got[(i, j)], want[(i, j)]);
            assert!(
                (g - w).abs() <= TOL * w.abs() + floor,
                "{what}[{i},{j}]: mbody {g:.15e}, by hand {w:.15e}"
            );
        }
    }
}

/// mbody's `M`, `K`, `C`, `B_u`, `B_ud` against the hand-written ones, entry by entry
/// ([`assert_matrix`]).
pub fn assert_linearization(lin: &Linearization, [m, k, c, b_u, b_ud]: [&DMatrix<f64>; 5]) {
    assert_matrix("M", &lin.mass, m);
    assert_matrix("K", &lin.stiffness, k);
    assert_matrix("C", &lin.damping, c);
    assert_matrix("B_u", &lin.b_u, b_u);
    assert_matrix("B_ud", &lin.b_ud, b_ud);
}

/// The eigenvalues `ω²` of `K x = ω² M x`, ascending, and the `M`-normalized shapes (columns).
pub fn generalized_eigen(m: &DMatrix<f64>, k: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let l = m.clone().cholesky().expect("M positive definite").unpack();
    let y = l.solve_lower_triangular(k).expect("L invertible");
    let a = l
        .solve_lower_triangular(&y.transpose())
        .expect("L invertible");
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let n = order.len();
    let mut shapes = DMatrix::zeros(n, n);
    for (c, &i) in order.iter().enumerate() {
        let x = l
            .tr_solve_lower_triangular(&eig.eigenvectors.column(i).into_owned())
            .expect("L invertible");
        shapes.set_column(c, &x);
    }
    (order.iter().map(|&i| eig.eigenvalues[i]).collect(), shapes)
}

/// mbody's `ω²` and shapes against the hand-written eigenproblem's, mode by mode: each `ω²` to
/// `TOL` relative to itself above a floor of `1e-12 max|ω²|` (a rigid mode's `ω²` is round-off),
/// each shape, up to its sign, to `TOL` of its largest entry.
pub fn assert_modes(modes: &UndampedModes, omega2: &[f64], shapes: &DMatrix<f64>) {
    assert_eq!(modes.modes.len(), omega2.len(), "mode count");
    let floor = 1e-12 * omega2.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
    for (r, (mode, &w2)) in modes.modes.iter().zip(omega2).enumerate() {
        let got = mode.omega_squared;
        assert!(
            (got - w2).abs() <= TOL * w2.abs() + floor,
            "ω² of mode {r}: mbody {got:.15e}, by hand {w2:.15e}"
        );
        // A shape is defined up to its sign: take the hand-written one's that matches.
        let want = shapes.column(r);
        let dot: f64 = mode.shape.iter().zip(want.iter()).map(|(a, b)| a * b).sum();
        let sign = if dot < 0.0 { -1.0 } else { 1.0 };
        let scale = want.amax();
        for (i, &x) in mode.shape.iter().enumerate() {
            let w = sign * want[i];
            assert!(
                (x - w).abs() <= TOL * scale,
                "mode {r}, coordinate {i}: mbody {x:e}, by hand {w:e}"
            );
        }
    }
}

/// The poles of the hand-written first-order system `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`
/// (nalgebra's Schur decomposition) against mbody's: as many zero poles (`|λ| <= 1e-6 max|λ|`:
/// a rigid mode's pair, a defective double root that no eigen solver resolves better than
/// `√ε`), and each other pole matched with the nearest of mbody's to `TOL` relative to its
/// magnitude. Returns the hand-written poles.
pub fn assert_poles(
    lin: &Linearization,
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Vec<Complex<f64>> {
    let n = m.nrows();
    let chol = m.clone().cholesky().expect("M positive definite");
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&-chol.solve(k));
    a.view_mut((n, n), (n, n)).copy_from(&-chol.solve(c));
    let hand: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    let poles = lin.state_eigenvalues().expect("poles");
    assert_eq!(poles.len(), hand.len(), "pole count");
    let zero = 1e-6 * hand.iter().fold(0.0_f64, |a, h| a.max(h.norm()));
    let zeros = |v: &[Complex<f64>]| v.iter().filter(|s| s.norm() <= zero).count();
    assert_eq!(
        zeros(&poles),
        zeros(&hand),
        "zero poles: mbody {poles:?}, by hand {hand:?}"
    );
    for h in hand.iter().filter(|h| h.norm() > zero) {
        let nearest = poles
            .iter()
            .map(|s| (s - h).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest <= TOL * h.norm(),
            "hand-written pole {h}: nearest of mbody's poles {nearest:e} away ({poles:?})"
        );
    }
    hand
}

/// The world position of the named point (a body centre or `body.point`) at `q`.
pub fn point<M: Model>(model: &M, p: &M::Params, q: &[f64], name: &str) -> [f64; 2] {
    let info = model.info();
    let i = info
        .point_index(name)
        .unwrap_or_else(|| panic!("no point {name}"));
    let mut out = vec![0.0; 2 * info.points.len()];
    model
        .points(
            p,
            &mbody::core::State::configuration(q),
            &mut model.scratch(),
            &mut out,
        )
        .expect("sizes");
    [out[2 * i], out[2 * i + 1]]
}

/// The named point's position at `q` against the hand-computed one, to `TOL` of `scale`.
pub fn assert_point<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    name: &str,
    want: [f64; 2],
    scale: f64,
) {
    let got = point(model, p, q, name);
    assert_near(&format!("{name}.x"), got[0], want[0], scale);
    assert_near(&format!("{name}.y"), got[1], want[1], scale);
}

/// The closed-form eigenproblem of a 2 × 2 `K x = λ M x`: the roots of
/// `det(K − λM) = a λ² − b λ + c`, `a = M₁₁M₂₂ − M₁₂²`, `b = K₁₁M₂₂ + K₂₂M₁₁ − 2 K₁₂M₁₂`,
/// `c = K₁₁K₂₂ − K₁₂²` (ascending, without cancellation), and the `M`-normalized shapes from
/// the longer of the two rows' null vectors.
pub fn closed_form_2x2(m: &DMatrix<f64>, k: &DMatrix<f64>) -> ([f64; 2], DMatrix<f64>) {
    let a = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let b = k[(0, 0)] * m[(1, 1)] + k[(1, 1)] * m[(0, 0)] - 2.0 * k[(0, 1)] * m[(0, 1)];
    let c = k[(0, 0)] * k[(1, 1)] - k[(0, 1)] * k[(1, 0)];
    let q = 0.5 * (b + b.signum() * (b * b - 4.0 * a * c).sqrt());
    let mut roots = [q / a, c / q];
    roots.sort_by(f64::total_cmp);
    let mut shapes = DMatrix::zeros(2, 2);
    for (col, lambda) in roots.into_iter().enumerate() {
        let off = k[(0, 1)] - lambda * m[(0, 1)];
        let first = [-off, k[(0, 0)] - lambda * m[(0, 0)]];
        let second = [k[(1, 1)] - lambda * m[(1, 1)], -off];
        let length = |v: [f64; 2]| v[0].hypot(v[1]);
        let x = if length(first) >= length(second) {
            first
        } else {
            second
        };
        let norm =
            (m[(0, 0)] * x[0] * x[0] + 2.0 * m[(0, 1)] * x[0] * x[1] + m[(1, 1)] * x[1] * x[1])
                .sqrt();
        shapes[(0, col)] = x[0] / norm;
        shapes[(1, col)] = x[1] / norm;
    }
    (roots, shapes)
}

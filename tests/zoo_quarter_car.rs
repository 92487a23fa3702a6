//! The README tutorial's quarter car (`models/quarter_car.mbd`) against a hand derivation.
//!
//! Coordinates `q = (z_s, z_u)`: body and wheel-centre heights. With the tire closed,
//!
//! ```text
//! V = m_s g z_s + m_u g z_u + ½ k_s (z_s − z_u − L_s)² + ½ k_t (r + road − z_u)²
//! D = ½ c_s (ż_s − ż_u)² + ½ c_t (road̊ − ż_u)²
//! M = diag(m_s, m_u),  K = [[k_s, −k_s], [−k_s, k_s + k_t]],  C likewise with c_s, c_t,
//! B_u = [0, k_t]ᵀ,  B_ud = [0, c_t]ᵀ
//! ```
//!
//! The static deflections are `(m_s + m_u) g / k_t` of the tire and `m_s g / k_s` of the
//! suspension; `ω²` are the roots of `m_s m_u λ² − (k_s m_u + (k_s + k_t) m_s) λ + k_s k_t = 0`.

mod zoo_support;

use mbody::core::Model;
use nalgebra::{DMatrix, dmatrix};
use zoo_support::{analyse, assert_close, assert_matrix, assert_modes, assert_poles};

mbody::model!("models/quarter_car.mbd");

/// The model file is the README's tutorial text and the user-crate fixture, byte for byte.
#[test]
fn the_file_is_the_readme_tutorial() {
    let root = env!("CARGO_MANIFEST_DIR");
    let read = |p: &str| std::fs::read_to_string(format!("{root}/{p}")).expect(p);
    let model = read("models/quarter_car.mbd");
    let readme = read("README.md");
    let section = readme
        .split("## A model from scratch: the quarter car")
        .nth(1)
        .expect("the tutorial section");
    let block = section
        .split("```text\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("the tutorial's model block");
    assert_eq!(
        model, block,
        "models/quarter_car.mbd differs from the README tutorial"
    );
    assert_eq!(
        model,
        read("tests/fixtures/user-crate/models/quarter_car.mbd")
    );
}

#[test]
fn quarter_car_against_the_hand_derivation() {
    let p = QuarterCarParams::default();
    assert_eq!(QuarterCar.info().dof(), 2);
    let (eq, lin, modes) = analyse(&QuarterCar, &p);

    // Static deflections: the tire carries both masses, the suspension the body.
    let z_u = p.r - (p.m_s + p.m_u) * p.g / p.k_t;
    let z_s = z_u + p.L_s - p.m_s * p.g / p.k_s;
    assert_close("z_u", eq.q[1], z_u);
    assert_close("z_s", eq.q[0], z_s);

    let m = dmatrix![p.m_s, 0.0; 0.0, p.m_u];
    let k = dmatrix![p.k_s, -p.k_s; -p.k_s, p.k_s + p.k_t];
    let c = dmatrix![p.c_s, -p.c_s; -p.c_s, p.c_s + p.c_t];
    assert_matrix("M", &lin.mass, &m);
    assert_matrix("K", &lin.stiffness, &k);
    assert_matrix("C", &lin.damping, &c);
    assert_matrix(
        "B_u",
        &lin.b_u,
        &DMatrix::from_column_slice(2, 1, &[0.0, p.k_t]),
    );
    assert_matrix(
        "B_ud",
        &lin.b_ud,
        &DMatrix::from_column_slice(2, 1, &[0.0, p.c_t]),
    );

    // The 2 × 2 characteristic polynomial a λ² − b λ + c = 0, roots without cancellation.
    let a = p.m_s * p.m_u;
    let b = p.k_s * p.m_u + (p.k_s + p.k_t) * p.m_s;
    let cc = p.k_s * p.k_t;
    let big = (b + (b * b - 4.0 * a * cc).sqrt()) / (2.0 * a);
    let small = cc / (a * big);
    // Shapes: z_u / z_s = (k_s − λ m_s) / k_s from the first row; M-normalized.
    let mut shapes = DMatrix::zeros(2, 2);
    for (col, lambda) in [small, big].into_iter().enumerate() {
        let ratio = (p.k_s - lambda * p.m_s) / p.k_s;
        let norm = (p.m_s + p.m_u * ratio * ratio).sqrt();
        shapes[(0, col)] = 1.0 / norm;
        shapes[(1, col)] = ratio / norm;
    }
    assert_modes(&modes, &[small, big], &shapes);
    // The bounce below the body's ω² on the two springs in series, the wheel hop above the
    // wheel's between a held body and the road.
    assert!(small < p.k_s * p.k_t / (p.k_s + p.k_t) / p.m_s);
    assert!(big > (p.k_s + p.k_t) / p.m_u);

    assert_poles(&lin, &m, &c, &k);
}

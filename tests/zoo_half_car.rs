//! The pitch-plane half car (`models/half_car.mbd`, bounce and pitch) against a hand derivation.
//!
//! Coordinates `q = (z, θ)`. The axle heights are `y_f = z − a sin θ`, `y_r = z + b sin θ`, and
//!
//! ```text
//! V = m g z + ½ k_f (y_f − u_f − L_f)² + ½ k_r (y_r − u_r − L_r)²
//! D = ½ c_f (ẏ_f − u̇_f)² + ½ c_r (ẏ_r − u̇_r)²
//! ```
//!
//! At rest the springs carry `m g b / (a + b)` front and `m g a / (a + b)` rear, so their
//! stretches are `d_f = −m g b / ((a + b) k_f)`, `d_r = −m g a / ((a + b) k_r)` and
//! `sin θ0 = (L_r + d_r − L_f − d_f) / (a + b)`, `z0 = L_f + d_f + a sin θ0`. With
//! `∇y_f = (1, −a cos θ0)`, `∇y_r = (1, b cos θ0)` and the curvatures `∂²y_f/∂θ² = a sin θ0`,
//! `∂²y_r/∂θ² = −b sin θ0`:
//!
//! ```text
//! M = diag(m, I)
//! K = k_f ∇y_f ∇y_fᵀ + k_r ∇y_r ∇y_rᵀ + (k_f d_f a − k_r d_r b) sin θ0 e_θ e_θᵀ
//! C = c_f ∇y_f ∇y_fᵀ + c_r ∇y_r ∇y_rᵀ,   B_u = [k_f ∇y_f, k_r ∇y_r],   B_ud = [c_f ∇y_f, c_r ∇y_r]
//! ```
//!
//! and the bounce and pitch `ω²` are the roots of
//! `m I λ² − (K_zz I + K_θθ m) λ + K_zz K_θθ − K_zθ² = 0`.

mod zoo_support;

use mbody::core::{Model, Parameters};
use nalgebra::{DMatrix, dmatrix};
use zoo_support::{
    analyse, assert_close, assert_linearization, assert_modes, assert_near, assert_point,
    assert_poles, closed_form_2x2,
};

mbody::model!("models/half_car.mbd");

/// The hand-derived equilibrium `(z0, θ0)` and `M, K, C, B_u, B_ud` there.
fn hand(p: &HalfCarParams) -> ([f64; 2], [DMatrix<f64>; 5]) {
    let l = p.a + p.b;
    let d_f = -p.m * p.g * p.b / (l * p.k_f);
    let d_r = -p.m * p.g * p.a / (l * p.k_r);
    let s = (p.L_r + d_r - p.L_f - d_f) / l;
    let th = s.asin();
    let z = p.L_f + d_f + p.a * s;
    let c = th.cos();
    let (gf, gr) = ([1.0, -p.a * c], [1.0, p.b * c]);
    let outer = |w_f: f64, w_r: f64| {
        DMatrix::from_fn(2, 2, |i, j| w_f * gf[i] * gf[j] + w_r * gr[i] * gr[j])
    };
    let mut k = outer(p.k_f, p.k_r);
    k[(1, 1)] += (p.k_f * d_f * p.a - p.k_r * d_r * p.b) * s;
    let columns = |w_f: f64, w_r: f64| {
        DMatrix::from_column_slice(2, 2, &[w_f * gf[0], w_f * gf[1], w_r * gr[0], w_r * gr[1]])
    };
    (
        [z, th],
        [
            dmatrix![p.m, 0.0; 0.0, p.I],
            k,
            outer(p.c_f, p.c_r),
            columns(p.k_f, p.k_r),
            columns(p.c_f, p.c_r),
        ],
    )
}

fn check(p: &HalfCarParams) {
    let (eq, lin, modes) = analyse(&HalfCar, p);
    let (q0, [m, k, c, b_u, b_ud]) = hand(p);
    assert_close("z0", eq.q[0], q0[0]);
    assert_near("θ0", eq.q[1], q0[1], 1.0);
    let (sn, cs) = q0[1].sin_cos();
    let at = |name: &str, want: [f64; 2]| assert_point(&HalfCar, p, &eq.q, name, want, p.a);
    at("car.front_axle", [-p.a * cs, q0[0] - p.a * sn]);
    at("car.rear_axle", [p.b * cs, q0[0] + p.b * sn]);
    at(
        "car.seat",
        [
            -p.x_seat * cs - p.h_seat * sn,
            q0[0] - p.x_seat * sn + p.h_seat * cs,
        ],
    );
    assert_linearization(&lin, [&m, &k, &c, &b_u, &b_ud]);
    let (omega2, shapes) = closed_form_2x2(&m, &k);
    assert_modes(&modes, &omega2, &shapes);
    assert_poles(&lin, &m, &c, &k);
}

#[test]
fn half_car_against_the_hand_derivation() {
    assert_eq!(HalfCar.info().dof(), 2);
    let inputs: Vec<&str> = HalfCar
        .info()
        .inputs
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(inputs, ["road_f", "road_r"], "the front input first");
    let p = HalfCarParams::default();
    check(&p);
    // The nose sits lower: the front spring is the more deflected, the car pitches nose down.
    let (eq, _, _) = analyse(&HalfCar, &p);
    assert!(eq.q[1] > 0.0);
}

/// Front and rear springs with `k_f a = k_r b` and `θ0 = 0` decouple bounce and pitch:
/// `ω² = (k_f + k_r) / m` and `(k_f a² + k_r b²) / I`.
#[test]
fn decoupled_bounce_and_pitch() {
    let mut p = HalfCarParams::default();
    p.set("k_r", p.k_f * p.a / p.b).expect("k_r");
    // The rear free length that levels the car: L_f − d_f = L_r − d_r (compressions d).
    let l = p.a + p.b;
    let d_f = p.m * p.g * p.b / (l * p.k_f);
    let d_r = p.m * p.g * p.a / (l * p.k_r);
    p.L_r = p.L_f - d_f + d_r;
    check(&p);
    let (eq, _, modes) = analyse(&HalfCar, &p);
    assert!(eq.q[1].abs() < 1e-12, "level: θ0 = {}", eq.q[1]);
    let bounce = (p.k_f + p.k_r) / p.m;
    let pitch = (p.k_f * p.a * p.a + p.k_r * p.b * p.b) / p.I;
    let mut want = [bounce, pitch];
    want.sort_by(f64::total_cmp);
    assert_close("lower ω²", modes.modes[0].omega_squared, want[0]);
    assert_close("higher ω²", modes.modes[1].omega_squared, want[1]);
}

/// The named points a study needs: the axles for the wheelbase, the seat for ride comfort.
#[test]
fn study_points() {
    let names: Vec<&str> = HalfCar
        .info()
        .points
        .iter()
        .map(|pt| pt.name.as_str())
        .collect();
    for want in ["car.front_axle", "car.rear_axle", "car.seat"] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
}

//! The pitch-plane half car with wheels (`models/half_car_wheels.mbd`, 4 DOF) against a hand
//! derivation.
//!
//! Coordinates `q = (z, θ, z_f, z_r)`. The suspension lengths are `e_f = z − a sin θ − z_f`,
//! `e_r = z + b sin θ − z_r`; the tire deflections `r + u_f − z_f`, `r + u_r − z_r`; and
//!
//! ```text
//! V = m g z + m_uf g z_f + m_ur g z_r + ½ k_sf (e_f − L_sf)² + ½ k_sr (e_r − L_sr)²
//!     + ½ k_t (r + u_f − z_f)² + ½ k_t (r + u_r − z_r)²
//! ```
//!
//! At rest each tire carries its axle's share of the body, `m g b / (a + b)` front and
//! `m g a / (a + b)` rear, and its unsprung mass; each suspension the body's share alone. With
//! the suspension stretches `d_f`, `d_r` (negative: compressed), `sin θ0 = (y_r − y_f) / (a + b)`
//! from the axle heights `y = z_wheel + L + d`, and
//! `∇e_f = (1, −a cos θ0, −1, 0)`, `∇e_r = (1, b cos θ0, 0, −1)`:
//!
//! ```text
//! M = diag(m, I, m_uf, m_ur)
//! K = k_sf ∇e_f ∇e_fᵀ + k_sr ∇e_r ∇e_rᵀ + (k_sf d_f a − k_sr d_r b) sin θ0 e_θ e_θᵀ
//!     + k_t (e_zf e_zfᵀ + e_zr e_zrᵀ)
//! C = c_sf ∇e_f ∇e_fᵀ + c_sr ∇e_r ∇e_rᵀ + c_t (e_zf e_zfᵀ + e_zr e_zrᵀ)
//! B_u = k_t [e_zf, e_zr],   B_ud = c_t [e_zf, e_zr]
//! ```

mod zoo_support;

use mbody::core::Model;
use nalgebra::DMatrix;
use zoo_support::{
    analyse, assert_close, assert_linearization, assert_modes, assert_near, assert_point,
    assert_poles, generalized_eigen,
};

mbody::model!("models/half_car_wheels.mbd");

/// The hand-derived equilibrium `(z0, θ0, z_f0, z_r0)` and `M, K, C, B_u, B_ud` there.
fn hand(p: &HalfCarWheelsParams) -> ([f64; 4], [DMatrix<f64>; 5]) {
    let l = p.a + p.b;
    let (front, rear) = (p.m * p.g * p.b / l, p.m * p.g * p.a / l);
    let z_f = p.r - (front + p.m_uf * p.g) / p.k_t;
    let z_r = p.r - (rear + p.m_ur * p.g) / p.k_t;
    let (d_f, d_r) = (-front / p.k_sf, -rear / p.k_sr);
    let (y_f, y_r) = (z_f + p.L_sf + d_f, z_r + p.L_sr + d_r);
    let s = (y_r - y_f) / l;
    let th = s.asin();
    let z = y_f + p.a * s;
    let c = th.cos();
    let (ef, er) = ([1.0, -p.a * c, -1.0, 0.0], [1.0, p.b * c, 0.0, -1.0]);
    let outer = |w_f: f64, w_r: f64, w_t: f64| {
        let mut a = DMatrix::from_fn(4, 4, |i, j| w_f * ef[i] * ef[j] + w_r * er[i] * er[j]);
        a[(2, 2)] += w_t;
        a[(3, 3)] += w_t;
        a
    };
    let mut k = outer(p.k_sf, p.k_sr, p.k_t);
    k[(1, 1)] += (p.k_sf * d_f * p.a - p.k_sr * d_r * p.b) * s;
    let tires = |w: f64| {
        let mut a = DMatrix::zeros(4, 2);
        a[(2, 0)] = w;
        a[(3, 1)] = w;
        a
    };
    (
        [z, th, z_f, z_r],
        [
            DMatrix::from_diagonal(&nalgebra::dvector![p.m, p.I, p.m_uf, p.m_ur]),
            k,
            outer(p.c_sf, p.c_sr, p.c_t),
            tires(p.k_t),
            tires(p.c_t),
        ],
    )
}

#[test]
fn half_car_with_wheels_against_the_hand_derivation() {
    let info = HalfCarWheels.info();
    assert_eq!(info.dof(), 4);
    let inputs: Vec<&str> = info.inputs.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(inputs, ["road_f", "road_r"], "the front input first");
    let p = HalfCarWheelsParams::default();
    let (eq, lin, modes) = analyse(&HalfCarWheels, &p);
    let (q0, [m, k, c, b_u, b_ud]) = hand(&p);
    for (i, name) in ["z", "z_f", "z_r"].iter().enumerate() {
        let j = [0, 2, 3][i];
        assert_close(name, eq.q[j], q0[j]);
    }
    assert_near("θ0", eq.q[1], q0[1], 1.0);
    assert!(
        eq.q[1] > 0.0,
        "nose down: the front carries more per unit of stiffness"
    );
    let (sn, cs) = q0[1].sin_cos();
    let q = &eq.q;
    let at = |name: &str, want: [f64; 2]| assert_point(&HalfCarWheels, &p, q, name, want, p.a);
    at("car.front_axle", [-p.a * cs, q0[0] - p.a * sn]);
    at("car.rear_axle", [p.b * cs, q0[0] + p.b * sn]);
    at(
        "car.seat",
        [
            -p.x_seat * cs - p.h_seat * sn,
            q0[0] - p.x_seat * sn + p.h_seat * cs,
        ],
    );
    at("front_wheel", [-p.a, q0[2]]);
    at("rear_wheel", [p.b, q0[3]]);
    assert_linearization(&lin, [&m, &k, &c, &b_u, &b_ud]);
    let (omega2, shapes) = generalized_eigen(&m, &k);
    assert_modes(&modes, &omega2, &shapes);
    assert_poles(&lin, &m, &c, &k);

    // Bounce and pitch below 2 Hz, the two wheel hops near √((k_s + k_t) / m_u).
    let f = modes.frequencies_hz();
    assert!(f[1] < 2.0 && f[2] > 8.0, "{f:?}");
    let hop = |k_s: f64, m_u: f64| ((k_s + p.k_t) / m_u).sqrt() / (2.0 * std::f64::consts::PI);
    let mut hops = [hop(p.k_sf, p.m_uf), hop(p.k_sr, p.m_ur)];
    hops.sort_by(f64::total_cmp);
    for (got, near) in f[2..].iter().zip(hops) {
        assert!((got / near - 1.0).abs() < 0.02, "{got} Hz vs {near} Hz");
    }
}

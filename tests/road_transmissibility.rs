//! The compiled quarter car's transmissibility against a hand 2x2 solve: with
//! `M = diag(m_s, m_u)`, `K = [[k_s, −k_s], [−k_s, k_s + k_t]]`, `C` likewise with `c_s, c_t`,
//! `B_u = (0, k_t)`, `B_ud = (0, c_t)` (derived in `tests/zoo_quarter_car.rs`), the body's
//! height per unit road height solves `(K − ω² M + jω C) X = (B_u + jω B_ud)` by Cramer's rule,
//! and its acceleration is `−ω² X_s`.

use std::f64::consts::PI;

use mbody::core::{
    Axis, EquilibriumOptions, Linearization, Output, PointJacobian, Reference,
    TransmissibilityOptions, find_equilibrium, transmissibility,
};
use nalgebra::Complex;

mbody::model!("models/quarter_car.mbd");

#[test]
fn quarter_car_against_the_hand_solve() {
    let p = QuarterCarParams::default();
    let eq = find_equilibrium(&QuarterCar, &p, &EquilibriumOptions::default()).unwrap();
    let lin = Linearization::at_equilibrium(&QuarterCar, &p, &eq).unwrap();
    let points = PointJacobian::of(&QuarterCar, &p, &lin.q0).unwrap();
    let options = TransmissibilityOptions {
        delays: vec![0.0],
        band: (0.1, 100.0),
        samples: 601,
        reference: Reference::Height,
    };
    let body = Output::Acceleration {
        point: "chassis".into(),
        axis: Axis::Y,
    };
    let accel = transmissibility(&lin, Some(&points), &body, &options).unwrap();
    let wheel = transmissibility(&lin, None, &Output::Coordinate("z_u".into()), &options).unwrap();
    let c = |re: f64, im: f64| Complex::new(re, im);
    for (i, &f) in accel.frequencies.iter().enumerate() {
        let w = 2.0 * PI * f;
        let a11 = c(p.k_s - w * w * p.m_s, w * p.c_s);
        let a12 = c(-p.k_s, -w * p.c_s);
        let a22 = c(p.k_s + p.k_t - w * w * p.m_u, w * (p.c_s + p.c_t));
        let b2 = c(p.k_t, w * p.c_t);
        let det = a11 * a22 - a12 * a12;
        let x_s = -a12 * b2 / det;
        let x_u = a11 * b2 / det;
        let want = -x_s * (w * w);
        assert!(
            (accel.response[i] - want).norm() < 1e-9 * want.norm(),
            "body acceleration at {f} Hz: {} against {want}",
            accel.response[i]
        );
        assert!(
            (wheel.response[i] - x_u).norm() < 1e-9 * x_u.norm(),
            "wheel at {f} Hz: {} against {x_u}",
            wheel.response[i]
        );
    }
    // The wheel hop, √((k_s + k_t)/m_u)/2π ≈ 11.7 Hz, is the wheel's peak, well above 1.
    let (k, peak) = wheel
        .magnitude
        .iter()
        .enumerate()
        .fold((0, 0.0), |b, (k, &m)| if m > b.1 { (k, m) } else { b });
    let hop = ((p.k_s + p.k_t) / p.m_u).sqrt() / (2.0 * PI);
    assert!(
        (wheel.frequencies[k] - hop).abs() < 0.1 * hop && peak > 1.5,
        "{peak} at {}",
        wheel.frequencies[k]
    );
}

//! The double pendulum (`models/double_pendulum.mbd`) against a hand derivation.
//!
//! Coordinates `q = (θ1, θ2)`, absolute angles of two uniform bars from the downward vertical.
//! The upper bar's centre is at `(l1/2)(sin θ1, −cos θ1)`, the lower bar's at
//! `l1 (sin θ1, −cos θ1) + (l2/2)(sin θ2, −cos θ2)`, so
//!
//! ```text
//! T = ½ (m1 l1²/3 + m2 l1²) θ̇1² + ½ m2 l1 l2 cos(θ1 − θ2) θ̇1 θ̇2 + ½ (m2 l2²/3) θ̇2²
//! V = −(m1/2 + m2) g l1 cos θ1 − m2 g (l2/2) cos θ2
//! M = [[m1 l1²/3 + m2 l1², m2 l1 l2 cos(θ1 − θ2) / 2], [·, m2 l2²/3]]
//! K = diag((m1/2 + m2) g l1 cos θ1, m2 g l2 cos θ2 / 2)
//! ```
//!
//! For equal bars (`m`, `l`) the small-oscillation `ω²` are the roots of
//! `7 λ² − 42 λ + 27 = 0` in `λ = ω² l / g`: `ω² = (3 ∓ 6/√7) g / l`.

mod zoo_support;

use mbody::core::{Model, Parameters, linearize};
use nalgebra::{DMatrix, dmatrix};
use zoo_support::{
    analyse, assert_close, assert_matrix, assert_modes, assert_near, assert_point, assert_poles,
    closed_form_2x2,
};

mbody::model!("models/double_pendulum.mbd");

/// `M(q)` and `K(q)` by hand.
fn hand(p: &DoublePendulumParams, q: [f64; 2]) -> (DMatrix<f64>, DMatrix<f64>) {
    let coupling = p.m2 * p.l1 * p.l2 * (q[0] - q[1]).cos() / 2.0;
    let m = dmatrix![
        p.m1 * p.l1 * p.l1 / 3.0 + p.m2 * p.l1 * p.l1, coupling;
        coupling, p.m2 * p.l2 * p.l2 / 3.0
    ];
    let k = dmatrix![
        (p.m1 / 2.0 + p.m2) * p.g * p.l1 * q[0].cos(), 0.0;
        0.0, p.m2 * p.g * p.l2 * q[1].cos() / 2.0
    ];
    (m, k)
}

fn check(p: &DoublePendulumParams) -> Vec<f64> {
    let (eq, lin, modes) = analyse(&DoublePendulum, p);
    assert_near("θ1", eq.q[0], 0.0, 1.0);
    assert_near("θ2", eq.q[1], 0.0, 1.0);
    let (m, k) = hand(p, [0.0, 0.0]);
    assert_matrix("M", &lin.mass, &m);
    assert_matrix("K", &lin.stiffness, &k);
    assert_matrix("C", &lin.damping, &DMatrix::zeros(2, 2));
    let (omega2, shapes) = closed_form_2x2(&m, &k);
    assert_modes(&modes, &omega2, &shapes);
    assert_poles(&lin, &m, &DMatrix::zeros(2, 2), &k);
    omega2.to_vec()
}

#[test]
fn double_pendulum_against_the_hand_derivation() {
    assert_eq!(DoublePendulum.info().dof(), 2);
    assert_eq!(DoublePendulum.info().constraint_count(), 4);
    let p = DoublePendulumParams::default();
    check(&p);
    // In phase below, out of phase above: the shapes' signs.
    let (_, _, modes) = analyse(&DoublePendulum, &p);
    assert!(modes.modes[0].shape[0] * modes.modes[0].shape[1] > 0.0);
    assert!(modes.modes[1].shape[0] * modes.modes[1].shape[1] < 0.0);

    // Away from equilibrium: M(q) with the coupling cos(θ1 − θ2), K(q) = ∂²V/∂q², and the
    // joint and tips where the chain puts them.
    let q = [0.7, -0.4];
    let lin = linearize(&DoublePendulum, &p, &q, &[]).expect("linearizes");
    let (m, k) = hand(&p, q);
    assert_matrix("M(q)", &lin.mass, &m);
    assert_matrix("K(q)", &lin.stiffness, &k);
    let joint = [p.l1 * q[0].sin(), -p.l1 * q[0].cos()];
    let tip = [joint[0] + p.l2 * q[1].sin(), joint[1] - p.l2 * q[1].cos()];
    let at = |name: &str, want: [f64; 2]| assert_point(&DoublePendulum, &p, &q, name, want, p.l1);
    at("upper.tip", joint);
    at("lower.top", joint);
    at("lower.tip", tip);
}

/// Equal bars: the classic `ω² = (3 ∓ 6/√7) g / l`.
#[test]
fn equal_bars_classic_frequencies() {
    let mut p = DoublePendulumParams::default();
    p.set("m2", p.m1).expect("m2");
    p.set("l2", p.l1).expect("l2");
    let omega2 = check(&p);
    let root7 = 7.0_f64.sqrt();
    assert_close("ω1²", omega2[0], (3.0 - 6.0 / root7) * p.g / p.l1);
    assert_close("ω2²", omega2[1], (3.0 + 6.0 / root7) * p.g / p.l1);
    let (_, _, modes) = analyse(&DoublePendulum, &p);
    assert_close(
        "mbody ω1²",
        modes.modes[0].omega_squared,
        (3.0 - 6.0 / root7) * p.g / p.l1,
    );
    assert_close(
        "mbody ω2²",
        modes.modes[1].omega_squared,
        (3.0 + 6.0 / root7) * p.g / p.l1,
    );
}

//! The constrained equations of motion (`mbody::core::constrained_motion`): the bordered
//! system's accelerations and joint forces against Newton's law for the pendulum written as a
//! loop, and a long run with projection that keeps the loop closed and the energy.

use mbody::core::constrained::scaled_residual;
use mbody::core::constrained_motion::{Baumgarte, accelerations, project};
use mbody::core::{Model, Parameters, State};

mod pendulum_loop {
    mbody::model!("models/pendulum_loop.mbd");
}

/// At any angle and rate, the bordered system gives the tree pendulum's `θ̈ = −m g l sin θ / J_O`
/// and the pin force `F = −λ = m a_G + m g ŷ` of the bar's free body.
#[test]
fn the_bordered_system_gives_newtons_pin_force() {
    let model = pendulum_loop::PendulumLoop;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let (m, l, g, r_g) = (v("m"), v("l"), v("g"), v("r_g"));
    for (th, w) in [(0.3_f64, 0.0_f64), (1.1, 2.5), (-0.4, -1.7)] {
        let q = [l * th.sin(), -l * th.cos(), th];
        let qd = [l * th.cos() * w, l * th.sin() * w, w];
        let s = State::new(0.0, &q, &qd, &[], &[]);
        let a = accelerations(&model, &p, &s, Baumgarte::default(), &mut ()).unwrap();
        let alpha = -m * g * l * th.sin() / (m * (r_g * r_g + l * l));
        assert!((a.qdd[2] - alpha).abs() < 1e-10, "{:?} vs {alpha}", a.qdd);
        let acc = [
            l * alpha * th.cos() - l * w * w * th.sin(),
            l * alpha * th.sin() + l * w * w * th.cos(),
        ];
        assert!((a.qdd[0] - acc[0]).abs() < 1e-10 && (a.qdd[1] - acc[1]).abs() < 1e-10);
        let force = [m * acc[0], m * acc[1] + m * g];
        assert!(
            (-a.lambda[0] - force[0]).abs() < 1e-9,
            "{:?} vs {force:?}",
            a.lambda
        );
        assert!(
            (-a.lambda[1] - force[1]).abs() < 1e-9,
            "{:?} vs {force:?}",
            a.lambda
        );
    }
    let bad = Baumgarte {
        alpha: -1.0,
        beta: 0.0,
    };
    let q = [0.0, -l, 0.0];
    let s = State::new(0.0, &q, &[0.0; 3], &[], &[]);
    assert!(accelerations(&model, &p, &s, bad, &mut ()).is_err());
}

fn energy(
    model: &pendulum_loop::PendulumLoop,
    p: &pendulum_loop::PendulumLoopParams,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    let t = model
        .kinetic_energy(p, &State::new(0.0, q, qd, &[], &[]), &mut ())
        .unwrap();
    t + model
        .potential_energy(p, &State::at_rest(0.0, q, &[]), &mut ())
        .unwrap()
}

/// Six seconds of a large swing (θ₀ = 1 rad) by the classical fourth-order Runge–Kutta rule
/// with a step of 2 ms, projected after every step: the row-scaled constraint residual stays
/// below 1e-9 and `T + V` within the rule's error (1e-8 relative); without projection or
/// stabilization the loop drifts open far more.
#[test]
fn a_long_projected_run_keeps_the_loop_closed_and_the_energy() {
    let model = pendulum_loop::PendulumLoop;
    let p = model.params();
    let l = p.get("l").unwrap();
    let th = 1.0_f64;
    let start = ([l * th.sin(), -l * th.cos(), th], [0.0; 3]);
    let rhs = |q: &[f64], qd: &[f64]| {
        let s = State::new(0.0, q, qd, &[], &[]);
        accelerations(&model, &p, &s, Baumgarte::default(), &mut ())
            .unwrap()
            .qdd
    };
    let step = |q: &[f64], qd: &[f64], h: f64| {
        let add = |a: &[f64], b: &[f64], k: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + k * y).collect()
        };
        let (k1q, k1v) = (qd.to_vec(), rhs(q, qd));
        let (q2, v2) = (add(q, &k1q, h / 2.0), add(qd, &k1v, h / 2.0));
        let (k2q, k2v) = (v2.clone(), rhs(&q2, &v2));
        let (q3, v3) = (add(q, &k2q, h / 2.0), add(qd, &k2v, h / 2.0));
        let (k3q, k3v) = (v3.clone(), rhs(&q3, &v3));
        let (q4, v4) = (add(q, &k3q, h), add(qd, &k3v, h));
        let (k4q, k4v) = (v4.clone(), rhs(&q4, &v4));
        let comb = |x: &[f64], a: &[f64], b: &[f64], c: &[f64], d: &[f64]| -> Vec<f64> {
            (0..x.len())
                .map(|i| x[i] + h / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]))
                .collect()
        };
        (
            comb(q, &k1q, &k2q, &k3q, &k4q),
            comb(qd, &k1v, &k2v, &k3v, &k4v),
        )
    };
    let residual = |q: &[f64]| {
        let (mut phi, mut jac) = (vec![0.0; 2], vec![0.0; 6]);
        model
            .constraints(&p, &State::configuration(q), &mut (), &mut phi)
            .unwrap();
        model
            .constraint_jacobian(&p, &State::configuration(q), &mut (), &mut jac)
            .unwrap();
        scaled_residual(&phi, &jac, 2)
    };
    let e0 = energy(&model, &p, &start.0, &start.1);
    let (mut q, mut qd) = (start.0.to_vec(), start.1.to_vec());
    let (mut worst_phi, mut worst_e, mut lowest) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..3_000 {
        let (qn, vn) = step(&q, &qd, 2e-3);
        let a = project(&model, &p, &qn, &vn).unwrap();
        (q, qd) = (a.q, a.qd);
        worst_phi = worst_phi.max(residual(&q));
        worst_e = worst_e.max((energy(&model, &p, &q, &qd) - e0).abs() / e0.abs());
        lowest = lowest.min(q[2]);
    }
    assert!(worst_phi < 1e-9, "{worst_phi}");
    assert!(worst_e < 1e-8, "{worst_e}");
    // It swung to the other side, nearly as far (no energy lost).
    assert!(lowest < -0.99, "{lowest}");

    let (mut q, mut qd) = (start.0.to_vec(), start.1.to_vec());
    for _ in 0..3_000 {
        (q, qd) = step(&q, &qd, 2e-3);
    }
    assert!(residual(&q) > 10.0 * worst_phi, "{}", residual(&q));
}

//! Linear responses and nonlinear simulations of small models against closed forms.
//!
//! * spring–mass `m ÿ + c (ẏ − u̇) + k (y − u) = −m g` (common model (a)): with `e = δy − Y`
//!   after a step `Y` at `t = 0`, `m ë + c ė + k e = 0`, `e(0⁺) = −Y`, `ė(0⁺) = c Y / m` (the
//!   impulse `c Y δ(t)` of the damper), so `e = e^{−ζωt} (−Y cos ω_d t + B sin ω_d t)`,
//!   `B = (c Y / m − ζ ω Y) / ω_d`;
//! * the undamped oscillator `ÿ + ω² y = ω² u` under a ramp `u = s t` (`y = s (t − sin ωt / ω)`,
//!   and the difference of two such after the ramp ends) and under a half-sine
//!   `u = Y sin Ωt` (`y = Y ω² / (ω² − Ω²) (sin Ωt − (Ω/ω) sin ωt)`);
//! * the 2-DOF chain (common model (b)) released from `x = (a, 0)`: with equal masses and
//!   springs the modes are `(1, 1)` at `ω₁ = sqrt(k/m)` and `(1, −1)` at `ω₂ = sqrt(3k/m)`, so
//!   `x₁ = a/2 (cos ω₁t + cos ω₂t)`, `x₂ = a/2 (cos ω₁t − cos ω₂t)`;
//! * the pendulum: `T + V` conserved, period `4 K(sin(θ₀/2)) / sqrt(g/l)` (`K` by the
//!   arithmetic–geometric mean).

mod common;

use common::{CHAIN, ChainParams, PENDULUM, PendulumParams, SPRING_MASS, SpringMassParams, close};
use mbody_core::{
    EquilibriumOptions, Linearization, Profile, ResponseOptions, RoadInput, SampleGrid,
    SimulationOptions, find_equilibrium, linear_response, linearize, simulate,
};
use std::f64::consts::PI;

fn spring_mass_lin(p: &SpringMassParams) -> Linearization {
    let eq = find_equilibrium(&SPRING_MASS, p, &EquilibriumOptions::default()).expect("eq");
    Linearization::at_equilibrium(&SPRING_MASS, p, &eq).expect("lin")
}

/// `(δy, δẏ)` of the damped oscillator after a base step `Y` at 0.
fn damped_step(p: &SpringMassParams, y: f64, t: f64) -> (f64, f64) {
    let w = (p.k / p.m).sqrt();
    let z = p.c / (2.0 * (p.k * p.m).sqrt());
    let wd = w * (1.0 - z * z).sqrt();
    let b = (p.c * y / p.m - z * w * y) / wd;
    let (s, c) = (wd * t).sin_cos();
    let env = (-z * w * t).exp();
    let e = env * (-y * c + b * s);
    let ed = -z * w * e + env * (y * wd * s + b * wd * c);
    (y + e, ed)
}

#[test]
fn step_response_of_the_damped_oscillator_is_its_closed_form() {
    let p = SpringMassParams::default();
    let lin = spring_mass_lin(&p);
    let y = 0.05;
    let road = RoadInput::new(vec![Profile::Step {
        height: y,
        time: 0.0,
    }])
    .expect("road");
    let grid = SampleGrid {
        t_end: 2.0,
        dt: 1e-3,
    };
    let r = linear_response(
        &lin,
        &road,
        None,
        &ResponseOptions {
            grid,
            ..Default::default()
        },
    )
    .expect("response");
    assert_eq!(r.len(), 2001);
    let q0 = lin.q0[0];
    for k in 0..r.len() {
        let t = r.t[k];
        let (e, ed) = damped_step(&p, y, t);
        close(r.q[(0, k)] - q0, e, 1e-9, "δy");
        close(r.qd[(0, k)], ed, 1e-9, "δẏ");
        // m ÿ = −c (ẏ − u̇) − k (δy − Y) after the step (u̇ = 0 there).
        close(r.qdd[(0, k)], -(p.c * ed + p.k * (e - y)) / p.m, 1e-8, "δÿ");
        assert_eq!(r.u[(0, k)], y);
    }
    // The impulse: the rate jumps to c Y / m at once.
    close(r.qd[(0, 0)], p.c * y / p.m, 1e-12, "ẏ(0⁺)");
}

#[test]
fn a_step_between_samples_is_split_exactly() {
    let p = SpringMassParams::default();
    let lin = spring_mass_lin(&p);
    let (y, tau) = (0.02, 0.123_45);
    let road = RoadInput::new(vec![Profile::Step {
        height: y,
        time: tau,
    }])
    .expect("road");
    let options = ResponseOptions {
        grid: SampleGrid {
            t_end: 1.0,
            dt: 0.01,
        },
        ..Default::default()
    };
    let r = linear_response(&lin, &road, None, &options).expect("response");
    for k in 0..r.len() {
        let t = r.t[k];
        let (e, ed) = if t < tau {
            (0.0, 0.0)
        } else {
            damped_step(&p, y, t - tau)
        };
        close(r.q[(0, k)] - lin.q0[0], e, 1e-9, "δy");
        close(r.qd[(0, k)], ed, 1e-9, "δẏ");
    }
}

fn undamped_lin() -> (SpringMassParams, Linearization) {
    let p = SpringMassParams {
        c: 0.0,
        ..Default::default()
    };
    (p.clone(), spring_mass_lin(&p))
}

#[test]
fn ramp_response_is_exact() {
    let (p, lin) = undamped_lin();
    let w = (p.k / p.m).sqrt();
    let (y, t_r) = (0.03, 0.2);
    let s = y / t_r;
    let ramp = |t: f64| {
        if t <= 0.0 {
            0.0
        } else {
            s * (t - (w * t).sin() / w)
        }
    };
    let road = RoadInput::new(vec![Profile::Ramp {
        height: y,
        start: 0.0,
        duration: t_r,
    }])
    .expect("road");
    // A coarse grid whose samples miss the ramp end: the breakpoint split keeps it exact.
    let options = ResponseOptions {
        grid: SampleGrid {
            t_end: 1.0,
            dt: 0.03,
        },
        ..Default::default()
    };
    let r = linear_response(&lin, &road, None, &options).expect("response");
    for k in 0..r.len() {
        let t = r.t[k];
        close(
            r.q[(0, k)] - lin.q0[0],
            ramp(t) - ramp(t - t_r),
            1e-10,
            "δy",
        );
    }
}

#[test]
fn half_sine_response_converges_as_dt_squared() {
    let (p, lin) = undamped_lin();
    let w = (p.k / p.m).sqrt();
    let (y, t_b) = (0.01, 0.25);
    let big = PI / t_b;
    let exact =
        |t: f64| y * w * w / (w * w - big * big) * ((big * t).sin() - big / w * (w * t).sin());
    let road = RoadInput::new(vec![Profile::HalfSine {
        height: y,
        start: 0.0,
        duration: t_b,
    }])
    .expect("road");
    let err = |dt: f64| {
        let options = ResponseOptions {
            grid: SampleGrid { t_end: t_b, dt },
            ..Default::default()
        };
        let r = linear_response(&lin, &road, None, &options).expect("response");
        (0..r.len())
            .map(|k| (r.q[(0, k)] - lin.q0[0] - exact(r.t[k])).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(1e-3), err(5e-4));
    assert!(e1 < 1e-6 * y / 1e-2, "error {e1}");
    let ratio = e1 / e2;
    assert!(
        (3.5..4.5).contains(&ratio),
        "error ratio {ratio} for dt halved"
    );
}

#[test]
fn released_chain_follows_its_two_modes() {
    let p = ChainParams::default();
    let lin = linearize(&CHAIN, &p, &[0.0, 0.0], &[]).expect("lin");
    let a = 0.01;
    let (w1, w2) = ((p.k1 / p.m1).sqrt(), (3.0 * p.k1 / p.m1).sqrt());
    let exact = |t: f64| {
        let (c1, c2) = ((w1 * t).cos(), (w2 * t).cos());
        (0.5 * a * (c1 + c2), 0.5 * a * (c1 - c2))
    };
    let grid = SampleGrid {
        t_end: 1.0,
        dt: 1e-3,
    };
    let road = RoadInput::new(vec![]).expect("no inputs");
    let options = ResponseOptions {
        grid,
        initial: Some((vec![a, 0.0], vec![0.0, 0.0])),
    };
    let r = linear_response(&lin, &road, None, &options).expect("response");
    let sim_options = SimulationOptions {
        grid,
        rtol: 1e-10,
        atol: 1e-13,
        ..Default::default()
    };
    let s = simulate(&CHAIN, &p, &[a, 0.0], &[0.0, 0.0], &road, &sim_options).expect("sim");
    for k in 0..r.len() {
        let (x1, x2) = exact(r.t[k]);
        close(r.q[(0, k)], x1, 1e-12, "linear x1");
        close(r.q[(1, k)], x2, 1e-12, "linear x2");
        close(s.history.q[(0, k)], x1, 1e-6 * a, "simulated x1");
        close(s.history.q[(1, k)], x2, 1e-6 * a, "simulated x2");
    }
}

#[test]
fn simulated_step_of_the_damped_oscillator_matches_the_closed_form() {
    let p = SpringMassParams::default();
    let lin = spring_mass_lin(&p);
    let y = 0.05;
    let road = RoadInput::new(vec![Profile::Step {
        height: y,
        time: 0.1,
    }])
    .expect("road");
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 1.0,
            dt: 1e-3,
        },
        rtol: 1e-10,
        atol: 1e-13,
        ..Default::default()
    };
    let s = simulate(&SPRING_MASS, &p, &lin.q0, &[0.0], &road, &options).expect("sim");
    let h = &s.history;
    for k in 0..h.len() {
        let t = h.t[k];
        let (e, ed) = if t < 0.1 {
            (0.0, 0.0)
        } else {
            damped_step(&p, y, t - 0.1)
        };
        close(h.q[(0, k)] - lin.q0[0], e, 1e-6 * y, "δy");
        close(h.qd[(0, k)], ed, 1e-6 * (p.c * y / p.m), "δẏ");
    }
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert!(s.contacts.is_empty());
}

/// `K(k)`, the complete elliptic integral of the first kind, by the AGM.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    for _ in 0..30 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

#[test]
fn undamped_pendulum_conserves_energy_and_keeps_its_period() {
    let p = PendulumParams::default();
    let th0: f64 = 1.0;
    let period = 4.0 * elliptic_k((0.5 * th0).sin()) / (p.g / p.l).sqrt();
    let road = RoadInput::new(vec![]).expect("no inputs");
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 10.0,
            dt: 1e-2,
        },
        rtol: 1e-10,
        atol: 1e-12,
        max_step: 0.1,
        ..Default::default()
    };
    let s = simulate(&PENDULUM, &p, &[th0], &[0.0], &road, &options).expect("sim");
    let e = s.history.energy.as_ref().expect("energies").total();
    let e0 = -p.m * p.g * p.l * th0.cos();
    assert!((e[0] - e0).abs() <= 1e-12 * e0.abs());
    let drift = e.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0.abs();
    assert!(drift <= 1e-6, "relative energy drift {drift:e}");
    // Downward zero crossings of θ̇ ... the first upward zero crossing of θ after a half period
    // is at 3/4 of the period: find it between samples by linear interpolation.
    let th = s.history.coordinate("theta").expect("theta");
    let k = (1..th.len())
        .find(|&k| s.history.t[k] > 0.5 * period && th[k - 1] < 0.0 && th[k] >= 0.0)
        .expect("crossing");
    let (t0, t1) = (s.history.t[k - 1], s.history.t[k]);
    let tc = t0 + (t1 - t0) * (-th[k - 1]) / (th[k] - th[k - 1]);
    // Linear interpolation of a sine over 0.01 s near its zero: error below 1e-6 s.
    close(tc, 0.75 * period, 1e-5, "3/4 period");
}

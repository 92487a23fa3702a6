//! The road as terrain (`mbody_core::terrain`): a contact meets the road where it is now.
//!
//! `tests/fixtures/trailing_arm.mbd` is a wheel on a trailing arm whose hub moves fore and aft
//! as it swings, `x_hub = −l cos φ`, `y_hub = y_p − l sin φ`. On a single cosine road
//! `h(s) = A cos(2π n s + ψ)` the terrain's run is checked against the same equation of motion
//! integrated by hand (classical Runge–Kutta, fixed step) with the road read at
//! `s = v t + x_hub(φ) − x_hub(φ_ref)` and `u̇ = h'(s)(v + l sin φ φ̇)`; the fixed-offset run
//! against the same integration with `s = v t`, and the two answers are shown to differ by far
//! more than either's error. The inputs recorded at every sample are the profile under the
//! recorded hub; a model whose contact point does not move in `x` (the quarter car) gets from a
//! terrain exactly what it gets from the fixed-offset input; a tire's envelope of a 1 mm
//! sampled profile composes with the terrain; bad terrains are typed errors.

use std::f64::consts::PI;

use mbody::core::{
    AnalysisError, CosineSum, EquilibriumOptions, Model, Parameters, ProfileInput, RoadProfile,
    SampleGrid, Side, Simulation, SimulationOptions, Terrain, TimeInput, TireEnvelope,
    find_equilibrium, simulate,
};

mbody::model!("tests/fixtures/trailing_arm.mbd");
mbody::model!("models/quarter_car.mbd");

/// The road: `A cos(2π n s + ψ)`, `n = 2` cycles/m (a 0.5 m wavelength), as a cosine sum of
/// period 5 m continued over `[-10, 60]` m.
const AMPLITUDE: f64 = 1e-3;
const HARMONIC: usize = 10;
const PERIOD: f64 = 5.0;
const PHASE: f64 = 0.3;
const SPEED: f64 = 4.0;
const T_END: f64 = 1.5;

fn road() -> RoadProfile {
    let sum = CosineSum::new(PERIOD, HARMONIC, vec![AMPLITUDE], vec![PHASE]).expect("sum");
    RoadProfile::cosines_over(sum, -10.0, 60.0).expect("profile")
}

fn h(s: f64) -> (f64, f64) {
    let w = 2.0 * PI * HARMONIC as f64 / PERIOD;
    (
        AMPLITUDE * (w * s + PHASE).cos(),
        -w * AMPLITUDE * (w * s + PHASE).sin(),
    )
}

struct Arm {
    m: f64,
    r_g: f64,
    l: f64,
    y_p: f64,
    k: f64,
    a_0: f64,
    k_t: f64,
    c_t: f64,
    r: f64,
    g: f64,
}

impl Arm {
    fn of(p: &impl Parameters) -> Arm {
        let get = |n: &str| p.get(n).expect("parameter");
        Arm {
            m: get("m"),
            r_g: get("r_g"),
            l: get("l"),
            y_p: get("y_p"),
            k: get("k"),
            a_0: get("a_0"),
            k_t: get("k_t"),
            c_t: get("c_t"),
            r: get("r"),
            g: get("g"),
        }
    }

    /// `(φ̇, φ̈)` and the tire force, the road read at `s(t, φ)`.
    fn rhs(&self, t: f64, y: [f64; 2], phi_ref: f64, terrain: bool) -> ([f64; 2], f64) {
        let [phi, w] = y;
        let (sin, cos) = phi.sin_cos();
        let moved = if terrain {
            -self.l * cos + self.l * phi_ref.cos()
        } else {
            0.0
        };
        let x_rate = if terrain { self.l * sin * w } else { 0.0 };
        let (u, slope) = h(SPEED * t + moved);
        let ud = slope * (SPEED + x_rate);
        let delta = self.r + u - (self.y_p - self.l * sin);
        let delta_rate = ud + self.l * cos * w;
        let force = self.k_t * delta + self.c_t * delta_rate;
        let inertia = self.m * (self.r_g * self.r_g + self.l * self.l);
        let moment =
            self.m * self.g * self.l * cos - self.k * (phi - self.a_0) - force * self.l * cos;
        ([w, moment / inertia], force)
    }

    /// `φ` at every `dt` up to `t_end` by RK4 with `per` steps per sample, and the smallest tire
    /// force met.
    fn integrate(&self, phi0: f64, dt: f64, samples: usize, terrain: bool) -> (Vec<f64>, f64) {
        let per = 100;
        let h = dt / per as f64;
        let mut y = [phi0, 0.0];
        let mut t = 0.0;
        let mut out = vec![phi0];
        let mut least = f64::INFINITY;
        let add = |y: [f64; 2], k: [f64; 2], c: f64| [y[0] + c * k[0], y[1] + c * k[1]];
        for _ in 1..samples {
            for _ in 0..per {
                let (k1, f) = self.rhs(t, y, phi0, terrain);
                least = least.min(f);
                let (k2, _) = self.rhs(t + h / 2.0, add(y, k1, h / 2.0), phi0, terrain);
                let (k3, _) = self.rhs(t + h / 2.0, add(y, k2, h / 2.0), phi0, terrain);
                let (k4, _) = self.rhs(t + h, add(y, k3, h), phi0, terrain);
                for i in 0..2 {
                    y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
                t += h;
            }
            out.push(y[0]);
        }
        (out, least)
    }
}

fn options(dt: f64) -> SimulationOptions {
    SimulationOptions {
        grid: SampleGrid { t_end: T_END, dt },
        rtol: 1e-9,
        atol: 1e-11,
        ..SimulationOptions::default()
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn phi_of(run: &Simulation) -> Vec<f64> {
    run.history.q.row(0).iter().copied().collect()
}

fn arm_equilibrium() -> f64 {
    let p = TrailingArm.params();
    find_equilibrium(&TrailingArm, &p, &EquilibriumOptions::default())
        .expect("equilibrium")
        .q[0]
}

fn terrain(profile: RoadProfile, phi_ref: f64) -> Terrain {
    let input = ProfileInput::new(profile, SPEED, vec![0.0]).expect("input");
    Terrain::new(input, vec!["arm.hub".into()], vec![phi_ref]).expect("terrain")
}

#[test]
fn terrain_follows_the_hub_as_a_hand_integration_does() {
    let p = TrailingArm.params();
    let phi0 = arm_equilibrium();
    let dt = 1e-3;
    let samples = (T_END / dt).round() as usize + 1;
    let arm = Arm::of(&p);

    let moving = terrain(road(), phi0);
    let run = simulate(&TrailingArm, &p, &[phi0], &[0.0], &moving, &options(dt)).expect("runs");
    let (by_hand, least) = arm.integrate(phi0, dt, samples, true);
    assert!(least > 100.0, "the tire keeps pushing ({least} N)");
    assert!(run.contacts[0].lift_off.is_empty() && run.contacts[0].clamped.is_empty());
    let error = max_diff(&phi_of(&run), &by_hand);

    let fixed = ProfileInput::new(road(), SPEED, vec![0.0]).expect("input");
    let run_fixed =
        simulate(&TrailingArm, &p, &[phi0], &[0.0], &fixed, &options(dt)).expect("runs");
    let (by_hand_fixed, _) = arm.integrate(phi0, dt, samples, false);
    let error_fixed = max_diff(&phi_of(&run_fixed), &by_hand_fixed);

    let effect = max_diff(&by_hand, &by_hand_fixed);
    eprintln!(
        "terrain vs hand: {error:.2e} rad; fixed offsets vs hand: {error_fixed:.2e} rad; \
         terrain vs fixed offsets: {effect:.2e} rad; steps {} / {}",
        run.stats.steps, run_fixed.stats.steps
    );
    assert!(
        error < 2e-8,
        "terrain run off the hand integration by {error} rad"
    );
    assert!(
        error_fixed < 2e-8,
        "fixed-offset run off by {error_fixed} rad"
    );
    assert!(
        effect > 1000.0 * error.max(error_fixed),
        "the hub's fore-aft motion changes the answer ({effect} rad) well beyond the errors"
    );
    // Smooth inputs: no breakpoint inside the run, no restarts besides the start.
    assert!(moving.breakpoints().is_empty());
    assert!(
        fixed
            .breakpoints()
            .iter()
            .all(|t| !(0.0..=T_END).contains(t))
    );
}

#[test]
fn the_inputs_are_the_profile_under_the_recorded_hub() {
    let p = TrailingArm.params();
    let phi0 = arm_equilibrium();
    let arm = Arm::of(&p);
    let moving = terrain(road(), phi0);
    let run = simulate(&TrailingArm, &p, &[phi0], &[0.0], &moving, &options(1e-3)).expect("runs");
    let hist = &run.history;
    let hub = hist
        .points
        .iter()
        .position(|n| n == "arm.hub")
        .expect("hub");
    let x_ref = -arm.l * phi0.cos();
    let (mut worst_u, mut worst_ud, mut worst_x) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..hist.t.len() {
        let (phi, w) = (hist.q[(0, k)], hist.qd[(0, k)]);
        let x = hist.positions[(2 * hub, k)];
        worst_x = worst_x.max((x + arm.l * phi.cos()).abs());
        let s = SPEED * hist.t[k] + x - x_ref;
        let (u, slope) = h(s);
        worst_u = worst_u.max((hist.u[(0, k)] - u).abs());
        let ud = slope * (SPEED + arm.l * phi.sin() * w);
        worst_ud = worst_ud.max((hist.ud[(0, k)] - ud).abs());
        if k % 250 == 0 {
            let sd = moving
                .contact_distances(&TrailingArm, &p, hist.t[k], &[phi])
                .expect("distances");
            assert!((sd[0] - s).abs() < 1e-12, "{} against {s}", sd[0]);
        }
    }
    eprintln!("u: {worst_u:.1e} m, u̇: {worst_ud:.1e} m/s, x_hub: {worst_x:.1e} m");
    assert!(
        worst_x < 1e-15,
        "the recorded hub is at −l cos φ ({worst_x})"
    );
    assert!(worst_u < 1e-15, "u is h(s) under the hub ({worst_u} m)");
    // u̇ reads ẋ from a forward difference (about 1e-8 relative), which enters times h'.
    assert!(worst_ud < 1e-10, "u̇ is h'(s)(v + ẋ) ({worst_ud} m/s)");
    // The hub moves along the road by millimetres, enough to matter on a 0.5 m wavelength.
    let moved = (0..hist.t.len())
        .map(|k| (hist.positions[(2 * hub, k)] - x_ref).abs())
        .fold(0.0, f64::max);
    assert!(moved > 5e-4, "the hub moved {moved} m along the road");
}

#[test]
fn a_contact_that_stays_put_gets_the_fixed_offset_input_exactly() {
    let p = QuarterCar.params();
    let eq = find_equilibrium(&QuarterCar, &p, &EquilibriumOptions::default()).expect("eq");
    let fixed = ProfileInput::new(road(), SPEED, vec![0.3]).expect("input");
    // The reference is not the start: the wheel's x does not depend on q anyway.
    let moving =
        Terrain::new(fixed.clone(), vec!["wheel".into()], vec![0.7, 0.2]).expect("terrain");
    let qd = [0.1, -0.2];
    let a = simulate(&QuarterCar, &p, &eq.q, &qd, &fixed, &options(1e-3)).expect("runs");
    let b = simulate(&QuarterCar, &p, &eq.q, &qd, &moving, &options(1e-3)).expect("runs");
    assert_eq!(a, b);
    assert!(a.history.u.iter().any(|u| u.abs() > 0.5 * AMPLITUDE));
}

#[test]
fn a_tire_envelope_of_a_sampled_profile_composes_with_the_terrain() {
    let p = TrailingArm.params();
    let phi0 = arm_equilibrium();
    let arm = Arm::of(&p);
    // The cosine road sampled every millimetre over [-1, 8] m, with a 5 mm ridge every 0.37 m
    // that no tire follows.
    let distance: Vec<f64> = (0..=9000).map(|i| -1.0 + i as f64 * 1e-3).collect();
    let height = distance
        .iter()
        .map(|&s| {
            h(s).0
                + if (s / 0.37).fract().abs() < 0.003 {
                    5e-3
                } else {
                    0.0
                }
        })
        .collect();
    let sampled = RoadProfile::sampled(distance, height).expect("samples");
    let envelope = TireEnvelope::new(0.08).expect("envelope");
    let felt = envelope.apply(&sampled).expect("enveloped");
    assert!(felt.breakpoints().is_empty(), "an envelope is C¹");
    let moving = terrain(felt.clone(), phi0);
    // The default tolerances: the point here is what the inputs are, not the accuracy.
    let loose = SimulationOptions {
        grid: SampleGrid {
            t_end: T_END,
            dt: 1e-3,
        },
        ..SimulationOptions::default()
    };
    let run = simulate(&TrailingArm, &p, &[phi0], &[0.0], &moving, &loose).expect("runs");
    let hist = &run.history;
    let hub = hist
        .points
        .iter()
        .position(|n| n == "arm.hub")
        .expect("hub");
    let x_ref = -arm.l * phi0.cos();
    let mut worst = 0.0_f64;
    for k in 0..hist.t.len() {
        let s = SPEED * hist.t[k] + hist.positions[(2 * hub, k)] - x_ref;
        let (u, slope) = felt.eval(s, Side::Right);
        let w = hist.qd[(0, k)];
        let ud = slope * (SPEED + arm.l * hist.q[(0, k)].sin() * w);
        worst = worst
            .max((hist.u[(0, k)] - u).abs())
            .max((hist.ud[(0, k)] - ud).abs() * 1e-3);
    }
    assert!(
        worst < 1e-13,
        "the recorded inputs are the envelope under the hub ({worst})"
    );
    // The envelope over 80 mm averages each 1 mm ridge down to a sixteenth of its 5 mm.
    let peak = hist.u.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    assert!(
        peak < AMPLITUDE + 5e-3 * (0.003 * 0.37 + 1e-3) / 0.08 + 1e-5,
        "peak {peak} m"
    );
    // The point follower of the same samples restarts at every sample it crosses.
    let follower = ProfileInput::new(sampled, SPEED, vec![0.0]).expect("input");
    let crossed = follower
        .breakpoints()
        .iter()
        .filter(|&&t| t > 0.0 && t < T_END)
        .count();
    assert!(crossed > 5000, "{crossed} breakpoints in the run");
    let point = simulate(&TrailingArm, &p, &[phi0], &[0.0], &follower, &loose).expect("runs");
    eprintln!(
        "steps: envelope as terrain {}, point follower {} ({crossed} samples crossed)",
        run.stats.steps, point.stats.steps
    );
    assert!(point.stats.steps >= crossed, "{} steps", point.stats.steps);
    assert!(
        run.stats.steps < point.stats.steps / 3,
        "{} steps over the envelope",
        run.stats.steps
    );
}

#[test]
fn bad_terrains_are_typed_errors() {
    let p = TrailingArm.params();
    let input = || ProfileInput::new(road(), SPEED, vec![0.0]).expect("input");
    let two = Terrain::new(
        input(),
        vec!["arm.hub".into(), "arm.pivot".into()],
        vec![0.5],
    );
    assert!(
        matches!(two, Err(AnalysisError::InvalidOption { option, .. }) if option == "terrain points")
    );
    let nan = Terrain::new(input(), vec!["arm.hub".into()], vec![f64::NAN]);
    assert!(matches!(nan, Err(AnalysisError::InvalidOption { .. })));
    let unknown = Terrain::new(input(), vec!["arm.axle".into()], vec![0.5]).expect("terrain");
    let e = simulate(&TrailingArm, &p, &[0.5], &[0.0], &unknown, &options(1e-2))
        .expect_err("no such point");
    assert!(
        matches!(&e, AnalysisError::UnknownPoint { name, .. } if name == "arm.axle"),
        "{e}"
    );
    let short = Terrain::new(input(), vec!["arm.hub".into()], vec![]).expect("terrain");
    let e = simulate(&TrailingArm, &p, &[0.5], &[0.0], &short, &options(1e-2))
        .expect_err("reference of the wrong length");
    assert!(e.to_string().contains("terrain reference"), "{e}");
}

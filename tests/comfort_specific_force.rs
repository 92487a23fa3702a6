//! What an accelerometer fixed in a body reads, against closed forms: a pendulum at rest reads
//! `+g` up in its own axes; a swinging pendulum's centre reads `(l θ̈ + g sin θ, l θ̇² + g cos θ)`
//! in the bar's axes (tangential with the gravity projection fore–aft, centripetal with gravity
//! along the bar); spinning without gravity, its pivot reads zero; a spinning body in free fall
//! reads zero at its centre and the centripetal `−ω² r` at a point `r` out; the linear response's
//! reading is the first-order one, `f_x = (g − l ω²) δθ`.

use mbody::core::{
    AnalysisError, EquilibriumOptions, Linearization, Model, PointJacobian, ResponseOptions,
    RoadInput, SampleGrid, SensorAxes, SimulationOptions, find_equilibrium, linear_response,
    linear_specific_force, simulate, specific_force,
};

mbody::model!("models/pendulum.mbd");
mbody::model!("models/quarter_car.mbd");

mbody::model!(
    "model Flyer \"a bar thrown into the air\"
param m = 2 kg
param l = 0.5 m
param g = 9.81 m/s^2
coord x = 0 m
coord y = 1 m
coord th = 0.3 rad
gravity g
body bar {
  mass m
  inertia m * l^2 / 12
  point tip = [l, 0]
  pose free(x, y)
  angle th
}
"
);

fn options(t_end: f64) -> SimulationOptions {
    SimulationOptions {
        grid: SampleGrid { t_end, dt: 1e-3 },
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    }
}

fn no_road() -> RoadInput {
    RoadInput::new(Vec::new()).unwrap()
}

#[test]
fn a_pendulum_at_rest_reads_g_up_in_its_own_axes() {
    let p = PendulumParams::default();
    let sim = simulate(&Pendulum, &p, &[0.0], &[0.0], &no_road(), &options(0.2)).unwrap();
    for point in ["bar", "bar.pivot"] {
        let f = specific_force(&Pendulum, &p, &sim.history, point, p.g, SensorAxes::Body).unwrap();
        for (x, y) in f.x.iter().zip(&f.y) {
            assert!(
                x.abs() < 1e-12 && (y - p.g).abs() < 1e-12,
                "{point}: ({x}, {y})"
            );
        }
    }
}

#[test]
fn a_swinging_pendulum_reads_tangential_centripetal_and_gravity_terms() {
    let p = PendulumParams::default();
    let sim = simulate(&Pendulum, &p, &[1.2], &[0.0], &no_road(), &options(2.0)).unwrap();
    let h = &sim.history;
    let body = specific_force(&Pendulum, &p, h, "bar", p.g, SensorAxes::Body).unwrap();
    let ground = specific_force(&Pendulum, &p, h, "bar", p.g, SensorAxes::Ground).unwrap();
    let (th, w, a) = (
        h.coordinate("th").unwrap(),
        h.velocity("th").unwrap(),
        h.acceleration("th").unwrap(),
    );
    let mut largest_centripetal = 0.0f64;
    for k in 0..h.len() {
        let (s, c) = th[k].sin_cos();
        let fx = p.l * a[k] + p.g * s;
        let fy = p.l * w[k] * w[k] + p.g * c;
        largest_centripetal = largest_centripetal.max(p.l * w[k] * w[k]);
        assert!(
            (body.x[k] - fx).abs() < 1e-7 * p.g && (body.y[k] - fy).abs() < 1e-7 * p.g,
            "t = {}: ({}, {}) against ({fx}, {fy})",
            h.t[k],
            body.x[k],
            body.y[k]
        );
        // The same vector in the ground's axes.
        let (gx, gy) = (c * fx - s * fy, s * fx + c * fy);
        assert!((ground.x[k] - gx).abs() < 1e-7 * p.g && (ground.y[k] - gy).abs() < 1e-7 * p.g);
    }
    assert!(
        largest_centripetal > 3.0,
        "the swing is fast enough to matter"
    );
}

#[test]
fn a_spinning_body_reads_its_centripetal_term() {
    let omega = 7.0;
    // The pendulum without gravity spins at a constant rate about its pivot.
    let p = PendulumParams {
        g: 0.0,
        ..PendulumParams::default()
    };
    let sim = simulate(&Pendulum, &p, &[0.0], &[omega], &no_road(), &options(1.0)).unwrap();
    let centre = specific_force(&Pendulum, &p, &sim.history, "bar", 0.0, SensorAxes::Body).unwrap();
    let pivot = specific_force(
        &Pendulum,
        &p,
        &sim.history,
        "bar.pivot",
        0.0,
        SensorAxes::Body,
    )
    .unwrap();
    let want = omega * omega * p.l;
    for k in 0..centre.t.len() {
        assert!(centre.x[k].abs() < 1e-7 * want && (centre.y[k] - want).abs() < 1e-7 * want);
        assert!(pivot.x[k].abs() < 1e-7 * want && pivot.y[k].abs() < 1e-7 * want);
    }
    // Thrown and spinning: the centre falls freely and reads zero, the tip its centripetal
    // acceleration toward the centre, along the bar's −x.
    let p = FlyerParams::default();
    let sim = simulate(
        &Flyer,
        &p,
        &[0.0, 1.0, 0.3],
        &[1.5, 2.0, omega],
        &no_road(),
        &options(0.5),
    )
    .unwrap();
    let centre = specific_force(&Flyer, &p, &sim.history, "bar", p.g, SensorAxes::Body).unwrap();
    let tip = specific_force(&Flyer, &p, &sim.history, "bar.tip", p.g, SensorAxes::Body).unwrap();
    let want = omega * omega * p.l;
    for k in 0..centre.t.len() {
        assert!(
            centre.x[k].abs() < 1e-9 * p.g && centre.y[k].abs() < 1e-9 * p.g,
            "free fall reads ({}, {})",
            centre.x[k],
            centre.y[k]
        );
        assert!((tip.x[k] + want).abs() < 1e-7 * want && tip.y[k].abs() < 1e-7 * want);
    }
}

#[test]
fn the_linear_reading_is_first_order_with_the_pitch_projection() {
    let p = PendulumParams::default();
    let eq = find_equilibrium(&Pendulum, &p, &EquilibriumOptions::default()).unwrap();
    let lin = Linearization::at_equilibrium(&Pendulum, &p, &eq).unwrap();
    let points = PointJacobian::of(&Pendulum, &p, &lin.q0).unwrap();
    let th0 = 0.01;
    let history = linear_response(
        &lin,
        &no_road(),
        Some(&points),
        &ResponseOptions {
            grid: SampleGrid {
                t_end: 2.0,
                dt: 1e-3,
            },
            initial: Some((vec![th0], vec![0.0])),
        },
    )
    .unwrap();
    let f = linear_specific_force(
        Pendulum.info(),
        &lin,
        &points,
        &history,
        "bar",
        p.g,
        SensorAxes::Body,
    )
    .unwrap();
    let w2 = p.m * p.g * p.l / (p.m * p.r_g.powi(2) + p.m * p.l.powi(2));
    for (k, t) in f.t.iter().enumerate() {
        let dth = th0 * (w2.sqrt() * t).cos();
        let want = (p.g - p.l * w2) * dth;
        assert!(
            (f.x[k] - want).abs() < 1e-9 * p.g * th0,
            "t = {t}: {} against {want}",
            f.x[k]
        );
        assert!((f.y[k] - p.g).abs() < 1e-12 * p.g);
    }
}

#[test]
fn bad_requests_are_typed_errors() {
    let p = PendulumParams::default();
    let sim = simulate(&Pendulum, &p, &[0.1], &[0.0], &no_road(), &options(0.01)).unwrap();
    let h = &sim.history;
    assert!(matches!(
        specific_force(&Pendulum, &p, h, "wheel", p.g, SensorAxes::Body).unwrap_err(),
        AnalysisError::UnknownPoint { .. }
    ));
    assert!(matches!(
        specific_force(&Pendulum, &p, h, "bar", f64::NAN, SensorAxes::Body).unwrap_err(),
        AnalysisError::InvalidOption {
            option: "gravity",
            ..
        }
    ));
    // The quarter car's chassis has the constant angle 0: no angle coordinate, no body axes;
    // the ground's axes are its own.
    let q = QuarterCarParams::default();
    let road = RoadInput::new(vec![mbody::core::Profile::Zero]).unwrap();
    let sim = simulate(
        &QuarterCar,
        &q,
        &[0.6, 0.3],
        &[0.0, 0.0],
        &road,
        &options(0.01),
    )
    .unwrap();
    let e = specific_force(
        &QuarterCar,
        &q,
        &sim.history,
        "chassis",
        q.g,
        SensorAxes::Body,
    )
    .unwrap_err();
    assert!(
        matches!(e, AnalysisError::InvalidOption { option: "axes", .. }),
        "{e}"
    );
    assert!(
        specific_force(
            &QuarterCar,
            &q,
            &sim.history,
            "chassis",
            q.g,
            SensorAxes::Ground
        )
        .is_ok()
    );
    // A history of another model.
    assert!(specific_force(&Pendulum, &p, &sim.history, "bar", p.g, SensorAxes::Body).is_err());
}

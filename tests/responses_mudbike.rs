//! Responses of the mud bike (specs/mudbike.md, sections Vibration, Step and The step in the
//! nonlinear model): damped modes, exact linear step responses, and the nonlinear simulation
//! against the linear response.

use mbody::core::{
    CoordinateRange, DistanceLimit, EquilibriumOptions, Linearization, PointJacobian, Profile,
    ResponseOptions, RoadInput, SampleGrid, SimulationOptions, TimeHistory, WarningKind,
    WarningLimits, damped_mode_shapes, damped_modes, find_equilibrium, horizontal_distance,
    linear_response, simulate, undamped_modes,
};

mbody::model!("models/mudbike.mbd");

fn setup() -> (MudBikeParams, Linearization) {
    setup_with(MudBikeParams::default())
}

fn setup_with(p: MudBikeParams) -> (MudBikeParams, Linearization) {
    let eq = find_equilibrium(&MudBike, &p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    let lin = Linearization::at_equilibrium(&MudBike, &p, &eq).expect("linearization");
    (p, lin)
}

fn wheelbase(p: &MudBikeParams, lin: &Linearization) -> f64 {
    horizontal_distance(&MudBike, p, &lin.q0, "front_tire", "rear_tire").expect("wheelbase")
}

#[test]
fn damped_modes_pair_with_the_undamped_ones() {
    let (_, lin) = setup();
    let und = undamped_modes(&lin).expect("undamped");
    let dam = damped_modes(&lin).expect("damped");
    let shapes = damped_mode_shapes(&lin, &und, &dam).expect("shapes");
    println!("{}", shapes.comparison_table());
    // 22 poles: the rolling mode's double zero, 9 oscillatory pairs, 2 real poles.
    assert_eq!(shapes.zero_poles, 2);
    assert_eq!(shapes.modes.len(), 11);
    assert_eq!(shapes.modes.iter().filter(|m| m.oscillatory).count(), 9);
    let (m, c, k) = (&lin.mass, &lin.damping, &lin.stiffness);
    let n = lin.dof();
    for d in &shapes.modes {
        // (λ² M + λ C + K) ψ = 0, independent of the state-space form.
        let l = d.eigenvalue;
        let scale = l.norm_sqr() * m.amax() + l.norm() * c.amax() + k.amax();
        for i in 0..n {
            let r: mbody::core::Complex<f64> = (0..n)
                .map(|j| d.shape[j] * (l * l * m[(i, j)] + l * c[(i, j)] + k[(i, j)]))
                .sum();
            assert!(r.norm() <= 1e-10 * scale, "row {i} of mode {l}: {r}");
        }
        assert!(d.residual <= 1e-12, "residual {}", d.residual);
        if d.oscillatory {
            assert!(d.mac > 0.9, "MAC {} of {l}", d.mac);
        }
    }
    // The strongly damped mode of the spec: modal ζ about 5, overdamped in truth.
    let row = shapes
        .comparison
        .iter()
        .find(|r| r.modal_damping_ratio > 1.0)
        .expect("overdamped mode");
    assert!((4.5..5.5).contains(&row.modal_damping_ratio));
    // Its two real poles λ₁, λ₂ (one pairs by MAC with the bounce mode, whose oscillatory
    // pole it does not need): exactly ζ = −(λ₁ + λ₂) / (2 sqrt(λ₁λ₂)), computed here from them.
    assert_eq!(row.damped_modes.len(), 2);
    assert!(
        row.damped_modes
            .iter()
            .all(|&i| !shapes.modes[i].oscillatory)
    );
    let (l1, l2) = (
        shapes.modes[row.damped_modes[0]].eigenvalue.re,
        shapes.modes[row.damped_modes[1]].eigenvalue.re,
    );
    let zeta = -(l1 + l2) / (2.0 * (l1 * l2).sqrt());
    assert!((5.0..6.0).contains(&zeta), "ζ {zeta}");
    assert_eq!(row.exact_damping_ratio, Some(zeta));
    // Every mode has an exact ratio; the lightly damped ones are within 0.07 of the modal one.
    for r in &shapes.comparison {
        let d = r.difference.expect("exact ζ");
        if r.modal_damping_ratio < 1.0 {
            assert!(d.abs() < 0.07, "{r:?}");
        }
    }
}

fn deviation(h: &TimeHistory, q0: &[f64], i: usize, k: usize) -> f64 {
    h.q[(i, k)] - q0[i]
}

#[test]
fn ideal_step_settles_with_every_height_raised() {
    let (p, lin) = setup();
    let wb = wheelbase(&p, &lin);
    assert!((wb - 0.849845).abs() < 1e-6, "wheelbase {wb}");
    let y = 0.1;
    let heights = ["y_f", "y_tF", "y_tB"];
    let eq = find_equilibrium(&MudBike, &p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    assert_eq!(eq.zero_stiffness.len(), 1);
    let z = &eq.zero_stiffness[0].vector;
    for v in [1.0, 5.0, 10.0] {
        let road = RoadInput::front_rear(
            &Profile::Step {
                height: y,
                time: 0.0,
            },
            wb,
            v,
        )
        .expect("road");
        // The slowest mode (32 Hz, ζ = 1e-4) decays as exp(−0.012 t): 3000 s leave 1e-15 of
        // it. The response is exact on any grid, so a coarse one will do.
        let options = ResponseOptions {
            grid: SampleGrid {
                t_end: 3000.0,
                dt: 2.5,
            },
            ..Default::default()
        };
        let r = linear_response(&lin, &road, None, &options).expect("response");
        let last = r.len() - 1;
        // Y higher: the heights by Y, nothing else. Along the rolling mode (the zero-stiffness
        // direction z, a double zero pole) the exact answer is 0 too (zᵀB_u = zᵀB_ud = 0), but
        // the rounding of B_u along z (1e-16 of its size) is integrated twice: after 3000 s it
        // has rolled the bike by less than 1e-5 m. Off that direction everything is back to
        // 1e-9.
        let d: Vec<f64> = (0..lin.dof())
            .map(|i| {
                let raised = if heights.contains(&lin.coordinates[i]) {
                    y
                } else {
                    0.0
                };
                deviation(&r, &lin.q0, i, last) - raised
            })
            .collect();
        let along: f64 = d.iter().zip(z).map(|(a, b)| a * b).sum();
        assert!(along.abs() < 1e-5, "v = {v}: rolled by {along}");
        for i in 0..lin.dof() {
            let off = d[i] - along * z[i];
            assert!(
                off.abs() < 1e-9,
                "v = {v}: {} off by {off}",
                lin.coordinates[i]
            );
            assert!(
                r.qd[(i, last)].abs() < 1e-8,
                "v = {v}: {} rate",
                lin.coordinates[i]
            );
        }
    }
    // Through the contact damper the step launches the front tire ring at c_cont Y / m_tire.
    let road = RoadInput::front_rear(
        &Profile::Step {
            height: y,
            time: 0.0,
        },
        wb,
        5.0,
    )
    .expect("road");
    let pj = PointJacobian::of(&MudBike, &p, &lin.q0).expect("point Jacobian");
    let options = ResponseOptions {
        grid: SampleGrid {
            t_end: 0.01,
            dt: 1e-3,
        },
        ..Default::default()
    };
    let r = linear_response(&lin, &road, Some(&pj), &options).expect("response");
    let i = |name| {
        lin.coordinates
            .iter()
            .position(|c| *c == name)
            .expect("coordinate")
    };
    assert!((r.qd[(i("y_tF"), 0)] - 200.0 * y / 1.0).abs() < 1e-9);
    assert_eq!(r.qd[(i("y_tB"), 0)], 0.0);
    // The linearized centre of the front tire is its height coordinate.
    let (_, ty) = r.point("front_tire").expect("point");
    for (k, &yk) in ty.iter().enumerate() {
        assert!((yk - r.q[(i("y_tF"), k)]).abs() < 1e-9);
    }
}

/// The largest `|nonlinear − linear|` over the heights and angles, relative to the largest
/// linear deviation of the same coordinate.
fn disagreement(y: f64, p: MudBikeParams) -> f64 {
    let (p, lin) = setup_with(p);
    let v = 5.0;
    let profile = Profile::EnvelopedStep {
        height: y,
        radius: 0.25,
        speed: v,
        start: 0.0,
    };
    let road = RoadInput::front_rear(&profile, wheelbase(&p, &lin), v).expect("road");
    // dt = 5e-5 s keeps the first-order-hold error of the curved input below 0.03 % at
    // Y = 0.1 mm (dt² v² / (8 r) against the peak).
    let grid = SampleGrid {
        t_end: 0.25,
        dt: 5e-5,
    };
    let lr = linear_response(
        &lin,
        &road,
        None,
        &ResponseOptions {
            grid,
            ..Default::default()
        },
    )
    .expect("linear");
    let options = SimulationOptions {
        grid,
        rtol: 1e-8,
        atol: 1e-11,
        ..Default::default()
    };
    let zero = vec![0.0; lin.dof()];
    let s = simulate(&MudBike, &p, &lin.q0, &zero, &road, &options).expect("simulation");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let mut worst = 0.0_f64;
    for name in ["y_f", "th_f", "s", "beta", "y_tF", "y_tB"] {
        let i = lin
            .coordinates
            .iter()
            .position(|c| *c == name)
            .expect("coordinate");
        let mut peak = 0.0_f64;
        let mut err = 0.0_f64;
        for k in 0..lr.len() {
            peak = peak.max(deviation(&lr, &lin.q0, i, k).abs());
            err = err.max((lr.q[(i, k)] - s.history.q[(i, k)]).abs());
        }
        println!(
            "Y = {y}: {name} peak {peak:.3e}, disagreement {:.3e}",
            err / peak
        );
        worst = worst.max(err / peak);
    }
    worst
}

#[test]
fn small_enveloped_steps_agree_with_the_linear_response() {
    // What is left is mostly the cubic contact law (k_cont2 δ³ about δ0 = 6 mm changes the
    // contact stiffness by 3 k_cont2 δ0 Δ for a deflection change Δ): the disagreement
    // shrinks with Y. At 1 mm it is 2.6 % of the peak in the tire heights, below 1 % in the
    // frame and rider motion.
    let p = MudBikeParams::default;
    let (big, small) = (disagreement(1e-3, p()), disagreement(1e-4, p()));
    assert!(big < 0.03, "1 mm step: {big}");
    assert!(small < 0.005, "0.1 mm step: {small}");
    let ratio = big / small;
    assert!(ratio > 5.0, "ratio {ratio}");
}

/// Without the cubic term of the contact law (the linear term raised to the same contact
/// stiffness at the default static deflection), a 1 mm step gives nonlinear and linear responses
/// within 1 % of the peak: what separates them with the cubic law is that law.
#[test]
fn with_a_linear_contact_law_a_1_mm_step_agrees_to_1_percent() {
    let (p0, lin0) = setup();
    let i = lin0
        .coordinates
        .iter()
        .position(|c| *c == "y_tF")
        .expect("y_tF");
    let delta0 = p0.r_tire - lin0.q0[i];
    let mut p = MudBikeParams::default();
    p.k_cont0 += 3.0 * p.k_cont2 * delta0 * delta0;
    p.k_cont2 = 0.0;
    let d = disagreement(1e-3, p);
    assert!(d < 0.01, "1 mm step with a linear contact law: {d}");
}

#[test]
fn large_enveloped_step_is_flagged() {
    let (p, lin) = setup();
    let v = 5.0;
    let profile = Profile::EnvelopedStep {
        height: 0.1,
        radius: 0.25,
        speed: v,
        start: 0.0,
    };
    let road = RoadInput::front_rear(&profile, wheelbase(&p, &lin), v).expect("road");
    let limits = WarningLimits {
        distances: vec![
            DistanceLimit {
                a: "front_rim".into(),
                b: "front_tire".into(),
                max: 0.1,
            },
            DistanceLimit {
                a: "rear_rim".into(),
                b: "rear_tire".into(),
                max: 0.1,
            },
        ],
        ranges: vec![CoordinateRange {
            coordinate: "th_f".into(),
            min: -0.5,
            max: 0.5,
        }],
        ..Default::default()
    };
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 1.0,
            dt: 1e-3,
        },
        limits,
        ..Default::default()
    };
    let zero = vec![0.0; lin.dof()];
    let s = simulate(&MudBike, &p, &lin.q0, &zero, &road, &options).expect("simulation");
    for w in &s.warnings {
        println!("{w}");
    }
    // Both tires leave the ground; the front one first, shortly after it meets the edge
    // (t = 0 .. 0.04 s) and before the rear one does (t0 = 0.17 s).
    for c in &s.contacts {
        assert!(!c.lift_off.is_empty(), "{} never lifts off", c.name);
    }
    let first = s.contacts[0].lift_off[0].0;
    assert!(first > 0.04 && first < 0.17, "front lift-off at {first}");
    let lift = s
        .warnings
        .iter()
        .filter(|w| matches!(w.kind, WarningKind::LiftOff { .. }));
    assert!(lift.count() >= 2);
    // Off the ground, the bike's weight is on nothing: T + V is not conserved (the dampers
    // work), but every sample has it.
    let e = s.history.energy.as_ref().expect("energy");
    assert_eq!(e.kinetic.len(), s.history.len());
}

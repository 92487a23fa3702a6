//! The nonlinear simulation of models with closed loops (`mbody::core::simulate` with the
//! constrained dynamics of `mbody::core::constrained_motion`): a pendulum written as a loop
//! against the same pendulum as a tree, the four-bar's energy over a long undamped run, the
//! Horst-link bike over a road step against its linear response, the generated code against the
//! evaluated model, and the stop where the loops would leave their branch.

use mbody::core::assembly::{BranchCheck, assemble};
use mbody::core::{
    Divergence, EquilibriumOptions, Linearization, Model, Outcome, Parameters, Profile,
    ResponseOptions, RoadInput, SampleGrid, Simulation, SimulationOptions, State, find_equilibrium,
    horizontal_distance, linear_response, simulate,
};
use mbody_compiler::EvaluatedModel;

mod pendulum {
    mbody::model!("models/pendulum.mbd");
}
mod pendulum_loop {
    mbody::model!("models/pendulum_loop.mbd");
}
mod driven {
    mbody::model!("tests/fixtures/pendulum_driven.mbd");
}
mod driven_loop {
    mbody::model!("tests/fixtures/pendulum_driven_loop.mbd");
}
mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod horst_link {
    mbody::model!("models/horst_link.mbd");
}

/// Tight tolerances for comparisons with an independent answer.
fn tight(t_end: f64, dt: f64) -> SimulationOptions {
    SimulationOptions {
        grid: SampleGrid { t_end, dt },
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    }
}

/// The row-scaled residual of `model` at `q`, evaluated here from `Φ` and `Φ_q`.
fn residual<M: Model>(model: &M, p: &M::Params, q: &[f64]) -> f64 {
    let (n, r) = (q.len(), model.info().equation_count());
    let (mut phi, mut jac) = (vec![0.0; r], vec![0.0; r * n]);
    let s = State::configuration(q);
    let mut scratch = model.scratch();
    model.constraints(p, &s, &mut scratch, &mut phi).unwrap();
    model
        .constraint_jacobian(p, &s, &mut scratch, &mut jac)
        .unwrap();
    mbody::core::constrained::scaled_residual(&phi, &jac, r)
}

/// Every sample's reported residual below 1e-9, and the same from `Φ` evaluated here.
fn loops_closed<M: Model>(model: &M, p: &M::Params, s: &Simulation) {
    assert_eq!(s.constraint_residual.len(), s.history.len());
    for k in 0..s.history.len() {
        let q: Vec<f64> = s.history.q.column(k).iter().copied().collect();
        let here = residual(model, p, &q);
        assert!(
            s.constraint_residual[k] < 1e-9 && here < 1e-9,
            "sample {k}: reported {}, evaluated {here}",
            s.constraint_residual[k]
        );
    }
}

/// The compound pendulum swinging from 1.2 rad for six seconds (about four periods), as a
/// tree (`th`) and as a free bar on a pin joint (`x, y, th`): the same angle and rate to 1e-6
/// at every sample, the centre on the circle `(l sin θ, −l cos θ)`, the loop closed.
#[test]
fn the_pendulum_as_a_loop_swings_as_the_tree() {
    let (tree, model) = (pendulum::Pendulum, pendulum_loop::PendulumLoop);
    let (tp, p) = (tree.params(), model.params());
    let l = p.get("l").unwrap();
    let th0 = 1.2_f64;
    let road = RoadInput::new(Vec::new()).unwrap();
    let options = tight(6.0, 1e-2);
    let a = simulate(&tree, &tp, &[th0], &[0.0], &road, &options).unwrap();
    let q0 = [l * th0.sin(), -l * th0.cos(), th0];
    let b = simulate(&model, &p, &q0, &[0.0; 3], &road, &options).unwrap();
    assert_eq!(b.outcome, Outcome::Completed);
    assert_eq!(a.history.len(), b.history.len());
    let mut lowest = 0.0_f64;
    for k in 0..a.history.len() {
        let (th, w) = (a.history.q[(0, k)], a.history.qd[(0, k)]);
        let (bt, bw) = (b.history.q[(2, k)], b.history.qd[(2, k)]);
        assert!(
            (bt - th).abs() < 1e-6,
            "t = {}: {bt} vs {th}",
            a.history.t[k]
        );
        assert!((bw - w).abs() < 1e-6, "t = {}: {bw} vs {w}", a.history.t[k]);
        assert!((b.history.q[(0, k)] - l * th.sin()).abs() < 1e-6);
        assert!((b.history.q[(1, k)] + l * th.cos()).abs() < 1e-6);
        lowest = lowest.min(th);
    }
    assert!(lowest < -1.19, "it swung to the other side: {lowest}");
    loops_closed(&model, &p, &b);
}

/// The driven pendulum (a torsion spring and damper to a driven angle) from 0.8 rad under an
/// ideal step of the drive at 0.5 s: the damper's impulse jumps the rate, in the tree by
/// `M⁻¹ J` and in the loop through the bordered system, and the two agree to 1e-6 at every
/// sample over five seconds (about four periods).
#[test]
fn the_driven_pendulum_as_a_loop_follows_the_tree_through_a_step() {
    let (tree, model) = (driven::PendulumDriven, driven_loop::PendulumDrivenLoop);
    let (tp, p) = (tree.params(), model.params());
    let l = p.get("l").unwrap();
    let th0 = 0.8_f64;
    let road = RoadInput::new(vec![Profile::Step {
        height: 0.5,
        time: 0.5,
    }])
    .unwrap();
    let options = tight(5.0, 1e-2);
    let a = simulate(&tree, &tp, &[th0], &[0.0], &road, &options).unwrap();
    let q0 = [l * th0.sin(), -l * th0.cos(), th0];
    let b = simulate(&model, &p, &q0, &[0.0; 3], &road, &options).unwrap();
    assert_eq!(b.outcome, Outcome::Completed);
    let mut jump = 0.0_f64;
    for k in 0..a.history.len() {
        let (th, w) = (a.history.q[(0, k)], a.history.qd[(0, k)]);
        assert!((b.history.q[(2, k)] - th).abs() < 1e-6, "sample {k}");
        assert!((b.history.qd[(2, k)] - w).abs() < 1e-6, "sample {k}");
        assert!((b.history.qd[(0, k)] - l * th.cos() * w).abs() < 1e-6);
        if k > 0 {
            jump = jump.max((a.history.qd[(0, k)] - a.history.qd[(0, k - 1)]).abs());
        }
    }
    // The step's impulse c_t Y / J_O is in both (a visible jump of the rate).
    let (m, r_g, c_t) = (
        p.get("m").unwrap(),
        p.get("r_g").unwrap(),
        p.get("c_t").unwrap(),
    );
    let dw = c_t * 0.5 / (m * (r_g * r_g + l * l));
    assert!(jump > 0.5 * dw, "{jump} vs {dw}");
    loops_closed(&model, &p, &b);
}

/// `T + V` of the four-bar over `t_end` from the crank turned 0.5 rad from rest.
fn four_bar_energy(rtol: f64, t_end: f64) -> (Simulation, f64) {
    let model = four_bar::FourBar;
    let p = model.params();
    let e = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    let mut q0 = e.q.clone();
    q0[0] += 0.5;
    let options = SimulationOptions {
        grid: SampleGrid { t_end, dt: 1e-2 },
        rtol,
        atol: rtol * 1e-2,
        ..Default::default()
    };
    let road = RoadInput::new(Vec::new()).unwrap();
    let s = simulate(&model, &p, &q0, &[0.0; 3], &road, &options).unwrap();
    let energy = s.history.energy.as_ref().unwrap();
    let total: Vec<f64> = (0..s.history.len())
        .map(|k| energy.kinetic[k] + energy.potential[k])
        .collect();
    let scale = energy.kinetic.iter().copied().fold(0.0, f64::max);
    let drift = total
        .iter()
        .map(|e| (e - total[0]).abs())
        .fold(0.0, f64::max);
    (s, drift / scale)
}

/// The undamped four-bar over 30 s (about 60 swings of the crank): `T + V` stays constant to
/// the integrator's tolerance (relative to the largest kinetic energy, at most 1e3 rtol at
/// rtol = 1e-6, and falling with the tolerance as the global error of a second-order method
/// does, as rtol^(2/3): a hundred times tighter, 21 times smaller; at least ten times is
/// asked), and the loop stays closed to 1e-9 at every sample.
#[test]
fn the_undamped_four_bar_keeps_its_energy_and_its_loop() {
    let model = four_bar::FourBar;
    let p = model.params();
    let (s, loose) = four_bar_energy(1e-6, 30.0);
    let (tight, fine) = four_bar_energy(1e-8, 30.0);
    assert_eq!(s.outcome, Outcome::Completed);
    assert_eq!(tight.outcome, Outcome::Completed);
    assert!(loose < 1e3 * 1e-6, "{loose}");
    assert!(fine < 0.1 * loose, "{fine} vs {loose}");
    loops_closed(&model, &p, &s);
    loops_closed(&model, &p, &tight);
    // It moved: the crank swings through about a radian.
    let crank = s.history.q.row(0);
    assert!(
        crank.max() - crank.min() > 0.9,
        "{}",
        crank.max() - crank.min()
    );
}

/// The Horst-link bike's equilibrium and the lagged road step of height `y` at 5 m/s.
fn horst_step<M: Model>(
    model: &M,
    p: &M::Params,
    y: f64,
    t_end: f64,
) -> (Linearization, RoadInput, SimulationOptions) {
    let eq = find_equilibrium(model, p, &EquilibriumOptions::default().pin("th_tF")).unwrap();
    let lin = Linearization::at_equilibrium(model, p, &eq).unwrap();
    let wb = horizontal_distance(model, p, &eq.q, "front_tire", "rear_tire").unwrap();
    let profile = Profile::Ramp {
        height: y,
        start: 0.05,
        duration: 0.01,
    };
    let road = RoadInput::lagged(&profile, &[0.0, wb / 5.0]).unwrap();
    let options = SimulationOptions {
        grid: SampleGrid { t_end, dt: 1e-3 },
        rtol: 1e-7,
        atol: 1e-9,
        ..Default::default()
    };
    (lin, road, options)
}

/// The Horst-link bike over a 5 mm ramp: the nonlinear run keeps the loop closed to 1e-9 and
/// its branch, and follows the exact linear response of the same input (the suspension moves
/// millimetres, so the two agree to a few per cent of the largest deviation, coordinate by
/// coordinate); the tires stay on the ground.
#[test]
fn the_horst_link_bike_over_a_small_step_follows_its_linear_response() {
    let model = horst_link::HorstLink;
    let p = model.params();
    let (lin, road, options) = horst_step(&model, &p, 0.005, 1.0);
    let s = simulate(&model, &p, &lin.q0, &vec![0.0; lin.dof()], &road, &options).unwrap();
    assert_eq!(s.outcome, Outcome::Completed);
    loops_closed(&model, &p, &s);
    let lr = linear_response(
        &lin,
        &road,
        None,
        &ResponseOptions {
            grid: options.grid,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(lr.len(), s.history.len());
    let names = model.info().coordinate_names();
    for (i, name) in names.iter().enumerate() {
        // The rolling coordinates drift freely in both; compare the suspension's.
        if ["x_f", "th_F", "th_B", "th_tF", "th_tB"].contains(&name.as_str()) {
            continue;
        }
        let big = (0..lr.len())
            .map(|k| (lr.q[(i, k)] - lin.q0[i]).abs())
            .fold(0.0, f64::max);
        let diff = (0..lr.len())
            .map(|k| (s.history.q[(i, k)] - lr.q[(i, k)]).abs())
            .fold(0.0, f64::max);
        assert!(big > 0.0, "{name} moves");
        assert!(diff < 0.05 * big, "{name}: {diff} vs {big}");
    }
    assert!(s.contacts.iter().all(|c| c.lift_off.is_empty()));
    let start = assemble(&model, &p, &lin.q0, &vec![0.0; lin.dof()], &[]).unwrap();
    let last: Vec<f64> = s
        .history
        .q
        .column(s.history.len() - 1)
        .iter()
        .copied()
        .collect();
    assert!(matches!(
        start.branch.check(&model, &p, &last).unwrap(),
        BranchCheck::Same { .. }
    ));
}

/// The Horst-link bike over a 5 cm step, as the generated code and as the evaluated model
/// compiled from the same file: both keep the loop closed to 1e-9 and the branch, and their
/// histories agree to 1e-8 m (or rad) at every sample.
#[test]
fn the_horst_link_bike_over_a_step_agrees_between_back_ends() {
    let model = horst_link::HorstLink;
    let p = model.params();
    let path = format!("{}/models/horst_link.mbd", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let evaluated = EvaluatedModel::compile(&text).unwrap_or_else(|e| panic!("{:?}", e[0]));
    let ep = evaluated.params();
    let (lin, road, options) = horst_step(&model, &p, 0.05, 0.6);
    let rest = vec![0.0; lin.dof()];
    let a = simulate(&model, &p, &lin.q0, &rest, &road, &options).unwrap();
    let b = simulate(&evaluated, &ep, &lin.q0, &rest, &road, &options).unwrap();
    for s in [&a, &b] {
        assert_eq!(s.outcome, Outcome::Completed);
    }
    loops_closed(&model, &p, &a);
    loops_closed(&evaluated, &ep, &b);
    assert_eq!(a.history.len(), b.history.len());
    let diff = (&a.history.q - &b.history.q).amax();
    assert!(diff < 1e-8, "{diff}");
    // The step moved the suspension by centimetres.
    let th_cs = model.info().coordinate_index("th_cs").unwrap();
    let row = a.history.q.row(th_cs);
    assert!(row.max() - row.min() > 0.01, "{}", row.max() - row.min());
}

/// A point mass held on a circle by a general constraint `x² + y² = l²`: at the start its
/// centre height `y` is the dependent coordinate, and near the horizontal `y` no longer fixes
/// `x` (`∂Φ/∂y = 2y → 0`) while the constraint stays regular (`∂Φ/∂x = 2x`). The run goes on
/// with `x` dependent: the mass climbs past the horizontal to the height its energy allows,
/// `y_max = y_0 + v_0² / (2g)`, swings back down past the horizontal again, keeps its energy
/// `m v²/2 + m g y` and stays on the circle, and the run completes.
#[test]
fn a_pendulum_as_a_loop_swings_past_the_horizontal_on_another_partition() {
    let model = circle();
    let p = model.params();
    let g = p.get("g").unwrap();
    let road = RoadInput::new(Vec::new()).unwrap();
    // 4 m/s along the circle: enough to climb past the horizontal (v² > 2 g 0.4), not over the
    // top (v² < 2 g 0.9).
    let options = tight(2.0, 1e-3);
    let s = simulate(&model, &p, &[0.3, -0.4], &[3.2, 2.4], &road, &options).unwrap();
    assert_eq!(s.outcome, Outcome::Completed, "{}", s.outcome);
    let y = s.history.q.row(1);
    let y_max = -0.4 + 16.0 / (2.0 * g);
    assert!((y.max() - y_max).abs() < 1e-4, "{} vs {y_max}", y.max());
    // Down past the horizontal again after the first climb.
    let top = y.iter().position(|&v| v == y.max()).unwrap();
    assert!(y.iter().skip(top).any(|&v| v < -0.1));
    for k in 0..s.history.len() {
        let (xd, yd) = (s.history.qd[(0, k)], s.history.qd[(1, k)]);
        let energy = 0.5 * (xd * xd + yd * yd) + g * s.history.q[(1, k)];
        let start = 0.5 * 16.0 - g * 0.4;
        assert!(
            (energy - start).abs() < 1e-6 * start.abs(),
            "sample {k}: {energy} vs {start}"
        );
    }
    loops_closed(&model, &p, &s);
}

/// A bead on two crossing wires, `x² − y² = 0`, sliding along `y = x` through the crossing:
/// there `Φ_q = (2x, −2y)` vanishes, the two branches `y = x` and `y = −x` meet, and no choice
/// of the dependent coordinate is regular. The run stops there as having left its branch,
/// names the dependent coordinate and keeps the samples up to the step that crossed.
#[test]
fn a_run_through_a_crossing_of_branches_stops_and_says_so() {
    let text = "model Crossing \"a bead on two crossing wires\"\n\
        param m = 1 kg\n\
        coord x = -0.1 m\ncoord y = -0.1 m\n\
        body bead {\n  mass m\n  inertia 0 [kg*m^2]\n  pose free(x, y)\n  angle 0\n}\n\
        constraint wires x^2 - y^2 = 0\n";
    let model = EvaluatedModel::compile(text).unwrap_or_else(|e| panic!("{:?}", e[0]));
    let p = model.params();
    let road = RoadInput::new(Vec::new()).unwrap();
    let s = simulate(
        &model,
        &p,
        &[-0.1, -0.1],
        &[1.0, 1.0],
        &road,
        &tight(0.2, 1e-3),
    )
    .unwrap();
    let Outcome::Stopped { time, reason } = &s.outcome else {
        panic!("{:?}", s.outcome)
    };
    let Divergence::BranchFlip { dependent, .. } = reason else {
        panic!("{reason:?}")
    };
    assert_eq!(dependent.len(), 1);
    assert!(
        s.outcome.to_string().contains("other assembly branch"),
        "{}",
        s.outcome
    );
    // The crossing is at t = 0.1 s (no force: the bead keeps its speed).
    assert!((*time - 0.1).abs() < 0.02, "{time}");
    // The samples stop at the step that crossed, each on the wire it travelled, `y = x`.
    let last = s.history.len() - 1;
    assert!(
        s.history.t[last] <= *time + 1e-12,
        "{} vs {time}",
        s.history.t[last]
    );
    for k in 0..=last {
        let (x, y) = (s.history.q[(0, k)], s.history.q[(1, k)]);
        assert!((x - y).abs() < 1e-9, "sample {k}: {x}, {y}");
    }
    loops_closed(&model, &p, &s);
}

/// The point mass on a circle of `a_pendulum_as_a_loop_swings_past_the_horizontal_on_another_partition`.
fn circle() -> EvaluatedModel {
    let text = "model Circle \"a point mass on a circle\"\n\
        param m = 1 kg\nparam l = 0.5 m\nparam g = 9.81 m/s^2\n\
        coord x = 0.3 m\ncoord y = -0.4 m\ngravity g\n\
        body bob {\n  mass m\n  inertia 0 [kg*m^2]\n  pose free(x, y)\n  angle 0\n}\n\
        constraint rod x^2 + y^2 = l^2\n";
    EvaluatedModel::compile(text).unwrap_or_else(|e| panic!("{:?}", e[0]))
}

/// A start that the loops cannot take is refused with the assembly's error, never integrated.
#[test]
fn a_start_off_the_loops_is_assembled_or_refused() {
    let model = pendulum_loop::PendulumLoop;
    let p = model.params();
    let road = RoadInput::new(Vec::new()).unwrap();
    let options = tight(0.1, 1e-2);
    // Off by 1 cm: assembled first, so the first sample is on the loop.
    let s = simulate(&model, &p, &[0.16, -0.47, 0.3], &[0.0; 3], &road, &options).unwrap();
    loops_closed(&model, &p, &s);
    assert!(
        simulate(
            &model,
            &p,
            &[f64::NAN, 0.0, 0.0],
            &[0.0; 3],
            &road,
            &options
        )
        .is_err()
    );
}

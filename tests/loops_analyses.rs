//! Models with closed loops through the core analyses (`find_equilibrium`, `linearize`, modes,
//! damped poles, stability, settled state, linear responses, assembly), against the same
//! mechanism as a tree and against hand derivations.

use mbody::core::assembly::{BranchCheck, assemble};
use mbody::core::constrained::{ReducedLinearization, constrained_equilibrium};
use mbody::core::stability::StaticVerdict;
use mbody::core::{
    AnalysisError, EquilibriumOptions, Linearization, Model, Parameters, Profile, ResponseOptions,
    RoadInput, SampleGrid, SettledState, State, damped_modes, find_equilibrium, linear_response,
    settled_state, static_stability, undamped_modes,
};
use mbody_compiler::EvaluatedModel;

mod pendulum {
    mbody::model!("models/pendulum.mbd");
}
mod pendulum_loop {
    mbody::model!("models/pendulum_loop.mbd");
}
mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod slider_crank {
    mbody::model!("models/slider_crank.mbd");
}
mod driven {
    mbody::model!("tests/fixtures/pendulum_driven.mbd");
}
mod driven_loop {
    mbody::model!("tests/fixtures/pendulum_driven_loop.mbd");
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// `Φ_q x` for a shape `x` of `model` at `q`: zero for a motion that keeps the loops closed.
fn constraint_rate<M: Model>(model: &M, p: &M::Params, q: &[f64], x: &[f64]) -> f64 {
    let (n, r) = (q.len(), model.info().equation_count());
    let mut jac = vec![0.0; r * n];
    model
        .constraint_jacobian(p, &State::configuration(q), &mut model.scratch(), &mut jac)
        .unwrap();
    let j = nalgebra::DMatrix::from_column_slice(r, n, &jac);
    (j * nalgebra::DVector::from_column_slice(x)).amax()
}

/// The pendulum written as a free bar on a pin joint: `find_equilibrium` hangs it where the
/// tree hangs, to 1e-10, the joint carries the weight `m g` (the free body of the bar), and
/// the modes have the tree's frequency and shape, in every coordinate.
#[test]
fn the_pendulum_as_a_loop_matches_the_tree_through_find_equilibrium_and_modes() {
    let (tree, model) = (pendulum::Pendulum, pendulum_loop::PendulumLoop);
    let (tp, p) = (tree.params(), model.params());
    let te = find_equilibrium(&tree, &tp, &EquilibriumOptions::default()).unwrap();
    let e = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    let v = |n: &str| p.get(n).unwrap();
    let (m, l, g, r_g) = (v("m"), v("l"), v("g"), v("r_g"));
    let th = te.q[0];
    assert!((e.q[2] - th).abs() < 1e-10, "{:?} vs {th}", e.q);
    assert!((e.q[0] - l * th.sin()).abs() < 1e-10 && (e.q[1] + l * th.cos()).abs() < 1e-10);
    assert!(e.constraint_residual <= 1e-10 && e.residual <= 1e-10);
    assert_eq!(e.joints.len(), 1);
    let f = e.joints[0].force.unwrap();
    assert!(f[0].abs() < 1e-9 && (f[1] - m * g).abs() < 1e-9, "{f:?}");
    // The joint's generalized force balances gravity on y: −Φ_qᵀλ = (0, m g, 0).
    assert!((e.joints[0].generalized[1] - m * g).abs() < 1e-9);
    assert_eq!(e.stiffness_eigenvalues.len(), 1);
    assert!(close(
        e.stiffness_eigenvalues[0],
        te.stiffness_eigenvalues[0],
        1e-10
    ));

    let tl = Linearization::at_equilibrium(&tree, &tp, &te).unwrap();
    let lin = Linearization::at_equilibrium(&model, &p, &e).unwrap();
    let map = lin.loops.as_ref().unwrap();
    assert_eq!(map.independent, vec![2], "th is the independent coordinate");
    assert!(map.asymmetry < 1e-12);
    let (tm, lm) = (undamped_modes(&tl).unwrap(), undamped_modes(&lin).unwrap());
    let w2 = m * g * l / (m * r_g * r_g + m * l * l);
    assert_eq!(lm.modes.len(), 1);
    assert!(close(tm.modes[0].omega_squared, w2, 1e-10));
    assert!(close(lm.modes[0].omega_squared, w2, 1e-10));
    let x = &lm.modes[0].shape;
    assert_eq!(x.len(), 3);
    assert!(close(x[2], tm.modes[0].shape[0], 1e-10), "{x:?}");
    assert!(constraint_rate(&model, &p, &e.q, x) < 1e-12);
    assert!(lm.mass_orthogonality_error < 1e-12);
    assert!(matches!(
        static_stability(&lin).unwrap().verdict,
        StaticVerdict::Stable
    ));
}

/// The four-bar's small oscillation about its crank: the equivalent inertia `J` and stiffness
/// `K` of the one-degree-of-freedom mechanism from Freudenstein's velocity and acceleration
/// ratios, derived by hand, give `ω² = K / J`; the equilibrium itself satisfies `dV/dθ₂ = 0`.
#[test]
fn the_four_bar_swings_at_the_frequency_of_its_equivalent_crank() {
    let model = four_bar::FourBar;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let (a, b, c, d, k_t, g) = (v("a"), v("b"), v("c"), v("d"), v("k_t"), v("g"));
    let (mass, inertia) = (1.0, 0.01); // every link, as in the model file
    let e = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    let (t2, t3, t4) = (e.q[0], e.q[1], e.q[2]);
    // Loop closure a e^{iθ2} + b e^{iθ3} − c e^{iθ4} − d = 0.
    assert!((a * t2.cos() + b * t3.cos() - c * t4.cos() - d).abs() < 1e-10);
    assert!((a * t2.sin() + b * t3.sin() - c * t4.sin()).abs() < 1e-10);
    // Velocity ratios per unit crank rate (the derivative of the closure, solved by hand).
    let w3 = a * (t4 - t2).sin() / (b * (t3 - t4).sin());
    let w4 = a * (t2 - t3).sin() / (c * (t4 - t3).sin());
    // Acceleration ratios: b α3 i e^{iθ3} − c α4 i e^{iθ4} = a e^{iθ2} + b w3² e^{iθ3} − c w4² e^{iθ4}.
    let rx = a * t2.cos() + b * w3 * w3 * t3.cos() - c * w4 * w4 * t4.cos();
    let ry = a * t2.sin() + b * w3 * w3 * t3.sin() - c * w4 * w4 * t4.sin();
    // Real part: −b α3 sinθ3 + c α4 sinθ4 = rx; imaginary: b α3 cosθ3 − c α4 cosθ4 = ry.
    let det = -b * t3.sin() * (-c * t4.cos()) - c * t4.sin() * b * t3.cos();
    let a3 = (rx * (-c * t4.cos()) - c * t4.sin() * ry) / det;
    let a4 = (-b * t3.sin() * ry - b * t3.cos() * rx) / det;
    // Heights of the centres and their first and second derivatives along the crank.
    let dy = [
        0.5 * a * t2.cos(),
        a * t2.cos() + 0.5 * b * t3.cos() * w3,
        0.5 * c * t4.cos() * w4,
    ];
    let ddy = [
        -0.5 * a * t2.sin(),
        -a * t2.sin() + 0.5 * b * (t3.cos() * a3 - t3.sin() * w3 * w3),
        0.5 * c * (t4.cos() * a4 - t4.sin() * w4 * w4),
    ];
    let dv = k_t * (t2 - 1.0) + mass * g * dy.iter().sum::<f64>();
    assert!(dv.abs() < 1e-9, "dV/dθ2 = {dv}");
    let stiffness = k_t + mass * g * ddy.iter().sum::<f64>();
    let v_coupler2 = a * a + 0.25 * b * b * w3 * w3 + a * b * w3 * (t2 - t3).cos();
    let inertia_eq = mass * (0.25 * a * a + v_coupler2 + 0.25 * c * c * w4 * w4)
        + inertia * (1.0 + w3 * w3 + w4 * w4);
    let w2 = stiffness / inertia_eq;

    let lin = Linearization::at_equilibrium(&model, &p, &e).unwrap();
    assert_eq!(
        lin.loops.as_ref().unwrap().independent,
        vec![0],
        "the crank is independent"
    );
    let modes = undamped_modes(&lin).unwrap();
    assert_eq!(modes.modes.len(), 1);
    assert!(
        close(modes.modes[0].omega_squared, w2, 1e-10),
        "{} vs {w2}",
        modes.modes[0].omega_squared
    );
    // The shape moves the rocker and coupler by the velocity ratios.
    let x = &modes.modes[0].shape;
    assert!(
        close(x[1] / x[0], w3, 1e-10) && close(x[2] / x[0], w4, 1e-10),
        "{x:?}"
    );
    // The joint at the coupler's end is loaded: without the geometric stiffness the reduced
    // stiffness would differ.
    assert!(e.joints[0].force.unwrap().iter().any(|f| f.abs() > 1.0));
}

/// The sprung slider-crank through `find_equilibrium` and the modes: at rest on the
/// slider-crank formula, at the frequency `ω² = k x'(θ)² / J(θ)` derived by hand.
#[test]
fn the_slider_crank_through_the_core_analyses() {
    let model = slider_crank::SliderCrank;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let (r, l, m_c, m_r, m_p, k) = (v("r"), v("l"), v("m_c"), v("m_r"), v("m_p"), v("k"));
    let e = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    let th = e.q[0];
    let x = r * th.cos() + (l * l - r * r * th.sin().powi(2)).sqrt();
    assert!((e.q[2] - x).abs() < 1e-10 && (x - v("x0")).abs() < 1e-10);
    let phi = (-r * th.sin() / l).asin();
    let dphi = -r * th.cos() / (l * phi.cos());
    let dx = -r * th.sin() - l * phi.sin() * dphi;
    let (gx, gy) = (
        -r * th.sin() - 0.5 * l * phi.sin() * dphi,
        r * th.cos() + 0.5 * l * phi.cos() * dphi,
    );
    let j = m_c * r * r / 3.0
        + m_r * (gx * gx + gy * gy)
        + m_r * l * l / 12.0 * dphi * dphi
        + m_p * dx * dx;
    let lin = Linearization::at_equilibrium(&model, &p, &e).unwrap();
    let modes = undamped_modes(&lin).unwrap();
    assert!(close(modes.modes[0].omega_squared, k * dx * dx / j, 1e-10));
    assert!(constraint_rate(&model, &p, &e.q, &modes.modes[0].shape) < 1e-12);
}

/// The driven, damped pendulum as a loop against its tree twin: the same damped poles, the
/// same settled state (closed form `δθ = k_t / (k_t + m g l)` per unit drive angle) and the
/// same exact step response of θ, with the centre following `δx = l δθ`, `δy = 0`.
#[test]
fn the_damped_loop_model_has_the_tree_poles_and_step_response() {
    let (tree, model) = (driven::PendulumDriven, driven_loop::PendulumDrivenLoop);
    let (tp, p) = (tree.params(), model.params());
    let te = find_equilibrium(&tree, &tp, &EquilibriumOptions::default()).unwrap();
    let e = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    let tl = Linearization::at_equilibrium(&tree, &tp, &te).unwrap();
    let lin = Linearization::at_equilibrium(&model, &p, &e).unwrap();
    let (td, ld) = (damped_modes(&tl).unwrap(), damped_modes(&lin).unwrap());
    assert_eq!(ld.eigenvalues.len(), 2);
    assert_eq!(ld.oscillatory.len(), td.oscillatory.len());
    for (a, b) in td.eigenvalues.iter().zip(&ld.eigenvalues) {
        assert!((a - b).norm() < 1e-10 * a.norm(), "{a} vs {b}");
    }
    // The state space in every coordinate has the reduced poles and zeros besides.
    let full = lin.state_space().unwrap();
    assert_eq!(full.a.nrows(), 6);

    let v = |n: &str| p.get(n).unwrap();
    let (m, l, g, k_t) = (v("m"), v("l"), v("g"), v("k_t"));
    let per_unit = k_t / (k_t + m * g * l);
    let SettledState::Settled { per_input, .. } = settled_state(&lin, 1e-8, &[]).unwrap() else {
        panic!("the driven pendulum settles");
    };
    let s = &per_input[0];
    assert!(close(s[2], per_unit, 1e-10) && close(s[0], l * per_unit, 1e-10) && s[1].abs() < 1e-12);

    let road = RoadInput::new(vec![Profile::Step {
        height: 0.05,
        time: 0.0,
    }])
    .unwrap();
    let options = ResponseOptions {
        grid: SampleGrid {
            t_end: 2.0,
            dt: 1e-3,
        },
        initial: None,
    };
    let th = linear_response(&tl, &road, None, &options).unwrap();
    let lh = linear_response(&lin, &road, None, &options).unwrap();
    let worst = (0..th.len())
        .map(|k| {
            let d = th.q[(0, k)] - te.q[0];
            let dl = [
                lh.q[(0, k)] - e.q[0],
                lh.q[(1, k)] - e.q[1],
                lh.q[(2, k)] - e.q[2],
            ];
            (dl[2] - d)
                .abs()
                .max((dl[0] - l * d).abs())
                .max(dl[1].abs())
                .max((lh.qd[(2, k)] - th.qd[(0, k)]).abs())
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-10, "{worst}");
    // It moves: the step is not trivially answered by zeros.
    assert!(th.q.row(0).iter().any(|&q| (q - te.q[0]).abs() > 1e-3));
}

/// The four-bar's two assembly branches for one crank angle, the coupler point found by the
/// intersection of two circles (about the crank's end, radius b, and the rocker's pivot,
/// radius c): assembled from values near each, the branch signs differ and each check says
/// which branch a configuration is on; the rates follow Freudenstein's velocity ratios.
#[test]
fn the_four_bar_assembles_on_the_branch_nearest_the_given_values() {
    let model = four_bar::FourBar;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let (a, b, c, d) = (v("a"), v("b"), v("c"), v("d"));
    let t2 = 1.0_f64;
    let (ax, ay) = (a * t2.cos(), a * t2.sin());
    let (ex, ey) = (d - ax, -ay);
    let dist = (ex * ex + ey * ey).sqrt();
    let along = (b * b - c * c + dist * dist) / (2.0 * dist);
    let h = (b * b - along * along).sqrt();
    let branch = |sign: f64| {
        let bx = ax + along * ex / dist - sign * h * ey / dist;
        let by = ay + along * ey / dist + sign * h * ex / dist;
        [t2, (by - ay).atan2(bx - ax), by.atan2(bx - d)]
    };
    let (open, crossed) = (branch(1.0), branch(-1.0));
    // The model file's values are near the open branch.
    assert!(
        (open[1] - 0.65).abs() < 0.1 && (open[2] - 1.78).abs() < 0.1,
        "{open:?}"
    );
    let held = vec!["th2".to_string()];
    let nudge = |q: [f64; 3]| vec![q[0], q[1] + 0.03, q[2] - 0.02];
    let ao = assemble(&model, &p, &nudge(open), &[1.0, 0.0, 0.0], &held).unwrap();
    let ac = assemble(&model, &p, &nudge(crossed), &[1.0, 0.0, 0.0], &held).unwrap();
    for (got, want) in [(&ao.q, open), (&ac.q, crossed)] {
        for i in 0..3 {
            let diff = (got[i] - want[i] + std::f64::consts::PI)
                .rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            assert!(diff.abs() < 1e-10, "{got:?} vs {want:?}");
        }
    }
    assert!(ao.residual <= 1e-12 && ao.velocity_residual <= 1e-12);
    assert_eq!(ao.solved, vec!["th3".to_string(), "th4".to_string()]);
    assert_eq!(ao.branch.dependent, ao.solved);
    assert_eq!(ao.branch.sign, -ac.branch.sign);
    let (t3, t4) = (ao.q[1], ao.q[2]);
    assert!(close(
        ao.qd[1],
        a * (t4 - t2).sin() / (b * (t3 - t4).sin()),
        1e-10
    ));
    assert!(close(
        ao.qd[2],
        a * (t2 - t3).sin() / (c * (t4 - t3).sin()),
        1e-10
    ));
    assert!(matches!(
        ao.branch.check(&model, &p, &ao.q).unwrap(),
        BranchCheck::Same { .. }
    ));
    assert!(matches!(
        ao.branch.check(&model, &p, &ac.q).unwrap(),
        BranchCheck::Flipped { .. }
    ));
    assert!(matches!(
        ac.branch.check(&model, &p, &ao.q).unwrap(),
        BranchCheck::Flipped { .. }
    ));
}

/// Bad requests get typed errors: an unknown held name, every coordinate held off the loop,
/// and a four-bar whose coupler is too long to close, which says which joint misses.
#[test]
fn assembly_refuses_what_cannot_close() {
    let model = four_bar::FourBar;
    let mut p = model.params();
    let q = [1.0, 0.65, 1.78];
    let err = assemble(&model, &p, &q, &[0.0; 3], &["th9".to_string()]).unwrap_err();
    assert!(
        matches!(err, AnalysisError::UnknownCoordinate { .. }),
        "{err}"
    );
    let all: Vec<String> = ["th2", "th3", "th4"].map(String::from).to_vec();
    let err = assemble(&model, &p, &q, &[0.0; 3], &all).unwrap_err();
    assert!(matches!(err, AnalysisError::AssemblyFailed { .. }), "{err}");
    p.set("b", 2.0).unwrap();
    let err = assemble(&model, &p, &q, &[0.0; 3], &["th2".to_string()]).unwrap_err();
    assert!(err.to_string().contains("coupler_rocker"), "{err}");
    let err = assemble(&model, &p, &[f64::NAN, 0.0, 0.0], &[0.0; 3], &[]).unwrap_err();
    assert!(matches!(err, AnalysisError::NotFinite { .. }), "{err}");
}

/// The four-bar with its crank pinned at its reference angle: the pin carries the torque of
/// the spring and of gravity about the crank, `dV/dθ₂ = k_t (θ₂ − 1) + g Σ m dy_G/dθ₂` by
/// Freudenstein's velocity ratios (every link 1 kg), and nothing else can move.
#[test]
fn a_pinned_crank_carries_the_mechanisms_gravity_torque() {
    let model = four_bar::FourBar;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let (a, b, c, k_t, g) = (v("a"), v("b"), v("c"), v("k_t"), v("g"));
    let options = EquilibriumOptions::default().pin("th2");
    let e = find_equilibrium(&model, &p, &options).unwrap();
    let (t2, t3, t4) = (e.q[0], e.q[1], e.q[2]);
    assert_eq!(t2, model.info().coordinates[0].default);
    let w3 = a * (t4 - t2).sin() / (b * (t3 - t4).sin());
    let w4 = a * (t2 - t3).sin() / (c * (t4 - t3).sin());
    let torque = k_t * (t2 - 1.0)
        + g * (0.5 * a * t2.cos()
            + a * t2.cos()
            + 0.5 * b * t3.cos() * w3
            + 0.5 * c * t4.cos() * w4);
    assert!(torque.abs() > 0.1, "a torque to check: {torque}");
    assert!(
        close(e.pinned[0].residual, torque, 1e-10),
        "{} vs {torque}",
        e.pinned[0].residual
    );
    assert!(e.is_unique() && e.constraint_residual <= 1e-10);
    assert!(!e.is_free_equilibrium(1e-6));
}

/// A double pendulum of two point masses written as loops (`x₁² + y₁² = l²` and
/// `(x₂ − x₁)² + (y₂ − y₁)² = l²`) with a generalized force `Q_x₂ = −k x₁` on the lower mass,
/// pushed by the upper one's sideways position: a static force that is no potential, so the
/// reduced stiffness is not symmetric and the modes take the general eigenproblem. Hand
/// derivation in the angles `θ₁, θ₂` of the rods from the vertical, hanging straight down
/// (`δx₁ = l δθ₁`, `δx₂ = l (δθ₁ + δθ₂)`, `δy = 0`):
///
/// ```text
/// M = m l² [2 1; 1 1],   K = [2 m g l + k l²  0; k l²  m g l]
/// ```
///
/// (the force's virtual work `−k x₁ δx₂ = −k l² θ₁ (δθ₁ + δθ₂)`), so `ω²` solves
/// `ω⁴ m² l⁴ − (K₁₁ + 2 K₂₂ − K₂₁) m l² ω² + K₁₁ K₂₂ = 0` and the shape has
/// `θ₂ / θ₁ = (K₁₁ − 2 m l² ω²) / (m l² ω²)`. Both the partitioned linearization's modes and
/// the orthonormal reduction's eigenvalues agree, and the symmetric part of `K` alone would not.
#[test]
fn a_follower_force_on_a_loop_model_takes_the_general_eigenproblem() {
    let text = "model Follower \"a double pendulum of point masses on rods, pushed sideways\"\n\
        param m = 1 kg\nparam l = 1 m\nparam g = 9.81 m/s^2\nparam k = 5 N/m\n\
        coord x1 = 0 m\ncoord y1 = -1 m\ncoord x2 = 0 m\ncoord y2 = -2 m\ngravity g\n\
        body upper {\n  mass m\n  inertia 0 [kg*m^2]\n  pose free(x1, y1)\n  angle 0\n}\n\
        body lower {\n  mass m\n  inertia 0 [kg*m^2]\n  pose free(x2, y2)\n  angle 0\n}\n\
        constraint rod1 x1^2 + y1^2 = l^2\n\
        constraint rod2 (x2 - x1)^2 + (y2 - y1)^2 = l^2\n\
        generalized push on x2 -k * x1\n";
    let model = EvaluatedModel::compile(text).unwrap_or_else(|e| panic!("{:?}", e[0]));
    let p = model.params();
    let (m, l, g, k) = (1.0, 1.0, 9.81, 5.0);
    let (k11, k21, k22) = (2.0 * m * g * l + k * l * l, k * l * l, m * g * l);
    let roots = |k21: f64, k12: f64| {
        // det(K − w M) with M = m l² [2 1; 1 1]: (K₁₁ − 2a)(K₂₂ − a) − (K₁₂ − a)(K₂₁ − a), a = m l² w.
        let (b, c) = (k11 + 2.0 * k22 - k21 - k12, k11 * k22 - k12 * k21);
        let d = (b * b - 4.0 * c).sqrt();
        let a = m * l * l;
        [(b - d) / (2.0 * a), (b + d) / (2.0 * a)]
    };
    let exact = roots(k21, 0.0);
    let symmetric = roots(k21 / 2.0, k21 / 2.0);
    assert!((exact[0] - symmetric[0]).abs() > 1e-2 * exact[0]);

    let e = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    assert!(
        e.q.iter()
            .zip([0.0, -1.0, 0.0, -2.0])
            .all(|(a, b)| (a - b).abs() < 1e-10)
    );
    let lin = Linearization::at_equilibrium(&model, &p, &e).unwrap();
    let map = lin.loops.as_ref().expect("a loop model");
    assert!(map.asymmetry > 0.01, "{}", map.asymmetry);
    let modes = undamped_modes(&lin).unwrap();
    assert_eq!(modes.modes.len(), 2);
    for (mode, w) in modes.modes.iter().zip(exact) {
        assert!(
            close(mode.omega_squared, w, 1e-9),
            "{} vs {w}",
            mode.omega_squared
        );
        let (x1, x2) = (mode.shape[0], mode.shape[2]);
        let ratio = (x2 - x1) / x1;
        let expected = (k11 - 2.0 * m * l * l * w) / (m * l * l * w);
        assert!(close(ratio, expected, 1e-7), "{ratio} vs {expected}");
        assert!(constraint_rate(&model, &p, &e.q, &mode.shape) < 1e-12);
    }

    let ce = constrained_equilibrium(&model, &p, &e.q, &[], 1e-10, 50).unwrap();
    let red = ReducedLinearization::at(&model, &p, &ce, &[]).unwrap();
    assert!(red.asymmetry() > 0.01);
    let w = red.eigenvalues().unwrap();
    for (a, b) in w.iter().zip(exact) {
        assert!(close(*a, b, 1e-9), "{a} vs {b}");
    }
}

//! Statics and small vibrations of models with closed loops (`mbody::core::constrained`),
//! against the same mechanism as a tree and against hand derivations.

use mbody::core::constrained::{ReducedLinearization, constrained_equilibrium, null_space};
use mbody::core::{Model, Parameters, State};

mod pendulum {
    mbody::model!("models/pendulum.mbd");
}
mod pendulum_loop {
    mbody::model!("models/pendulum_loop.mbd");
}
mod slider_crank {
    mbody::model!("models/slider_crank.mbd");
}
mod horst_link {
    mbody::model!("models/horst_link.mbd");
}

fn reference<M: Model>(m: &M) -> Vec<f64> {
    m.info().coordinates.iter().map(|c| c.default).collect()
}

/// The pendulum written as a free bar held by a pin joint hangs where the tree pendulum hangs
/// and swings at its frequency, to 1e-10; the multipliers are the joint force, the bar's
/// weight, by the free body of the bar.
#[test]
fn a_tree_written_as_a_loop_has_the_same_equilibrium_and_frequency() {
    let model = pendulum_loop::PendulumLoop;
    let p = model.params();
    let info = model.info();
    assert_eq!(info.equation_count(), 2);
    assert_eq!((info.independent_constraints, info.mobility()), (2, 1));
    let summary = info.structure_summary();
    assert!(summary.contains("loop hinge (2): closes bar"), "{summary}");
    // The bar alone is a free body: three coordinates in the tree, one degree of freedom.
    assert!(
        summary.contains("3 coordinates in the tree (3 x 1 - 0 = 3)")
            && summary.contains("1 closed loop, 2 constraint equations, 2 independent")
            && summary.contains("(3 - 2 = 1)"),
        "{summary}"
    );
    let e = constrained_equilibrium(&model, &p, &reference(&model), &[], 1e-12, 50).unwrap();
    let (m, l, g, r_g) = (
        p.get("m").unwrap(),
        p.get("l").unwrap(),
        p.get("g").unwrap(),
        p.get("r_g").unwrap(),
    );
    assert!(
        e.q[0].abs() < 1e-10 && (e.q[1] + l).abs() < 1e-10,
        "{:?}",
        e.q
    );
    assert!(e.q[2].abs() < 1e-10, "{:?}", e.q);
    // M q̈ + Φ_qᵀ λ = Q at rest: Φ_qᵀ λ = (0, −m g, 0), so λ = (0, −m g) and the pin pushes
    // the bar up with its weight, −Φ_qᵀ λ = (0, m g, 0).
    assert!(
        e.lambda[0].abs() < 1e-9 && (e.lambda[1] + m * g).abs() < 1e-9,
        "{:?}",
        e.lambda
    );

    let tree = pendulum::Pendulum;
    let tp = tree.params();
    let te = constrained_equilibrium(&tree, &tp, &reference(&tree), &[], 1e-12, 50).unwrap();
    assert!(te.q[0].abs() < 1e-10);
    let w_tree = ReducedLinearization::at(&tree, &tp, &te, &[])
        .unwrap()
        .eigenvalues()
        .unwrap();
    let lin = ReducedLinearization::at(&model, &p, &e, &[]).unwrap();
    assert_eq!(lin.basis.ncols(), 1);
    assert!(lin.asymmetry() < 1e-12);
    let w = lin.eigenvalues().unwrap();
    let closed = m * g * l / (m * r_g * r_g + m * l * l);
    assert!(
        (w_tree[0] - closed).abs() < 1e-10 * closed,
        "{w_tree:?} vs {closed}"
    );
    assert!((w[0] - closed).abs() < 1e-10 * closed, "{w:?} vs {closed}");
}

/// The sprung slider-crank rests with the piston at the spring's free position, on the
/// slider-crank formula, and vibrates at ω² = k x'(θ)² / J(θ), with J the generalized mass of
/// the one-coordinate mechanism derived by hand.
#[test]
fn the_slider_crank_rests_and_vibrates_as_the_hand_derivation_says() {
    let model = slider_crank::SliderCrank;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let (r, l, m_c, m_r, m_p, k, x0) = (
        v("r"),
        v("l"),
        v("m_c"),
        v("m_r"),
        v("m_p"),
        v("k"),
        v("x0"),
    );
    let e = constrained_equilibrium(&model, &p, &reference(&model), &[], 1e-12, 50).unwrap();
    let th = e.q[0];
    let x = r * th.cos() + (l * l - r * r * th.sin().powi(2)).sqrt();
    assert!(
        (e.q[2] - x).abs() < 1e-12 && (x - x0).abs() < 1e-10,
        "{:?}",
        e.q
    );
    // Everything at rest: no spring force is left, so no joint force either.
    assert!(e.lambda.iter().all(|l| l.abs() < 1e-8), "{:?}", e.lambda);

    let phi = (-r * th.sin() / l).asin();
    assert!((e.q[1] - phi).abs() < 1e-12);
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
    let closed = k * dx * dx / j;
    let lin = ReducedLinearization::at(&model, &p, &e, &[]).unwrap();
    let w = lin.eigenvalues().unwrap();
    assert_eq!(w.len(), 1);
    assert!((w[0] - closed).abs() < 1e-10 * closed, "{w:?} vs {closed}");
    // The basis spans the motions that keep Φ = 0 to first order.
    let n = 3;
    let mut jac = vec![0.0; 2 * n];
    model
        .constraint_jacobian(&p, &State::configuration(&e.q), &mut (), &mut jac)
        .unwrap();
    let basis = null_space(&jac, 2, n);
    let jm = nalgebra::DMatrix::from_column_slice(2, n, &jac);
    assert!((jm * basis).amax() < 1e-14);
}

/// An iteration that stops with the loops open says so beside the largest residual forces, also
/// when five forces are larger in number than the residual's length (the Horst-link bike's
/// seatstay turned 0.05 rad off its loop: about 2 cm open, forces of tens to thousands of N).
#[test]
fn a_stop_with_the_loops_open_names_the_constraint_residual() {
    let model = horst_link::HorstLink;
    let p = model.params();
    let mut start = reference(&model);
    let ss = model.info().coordinate_index("th_ss").unwrap();
    start[ss] += 0.05;
    let err = constrained_equilibrium(&model, &p, &start, &[0.0, 0.0], 1e-10, 0).unwrap_err();
    let mbody::core::AnalysisError::NoConvergence { dominant, .. } = &err else {
        panic!("{err}");
    };
    let forces: Vec<f64> = dominant.iter().take(5).map(|d| d.1.abs()).collect();
    assert_eq!(forces.len(), 5, "{err}");
    let (name, open) = dominant.last().unwrap();
    assert_eq!(name, "row-scaled constraint residual (loops open)", "{err}");
    assert!(*open > 1e-3 && *open < 0.1, "{err}");
    assert!(forces.iter().all(|f| f > open), "{err}");
    assert!(err.to_string().contains("loops open"), "{err}");
}

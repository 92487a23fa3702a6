//! The equilibrium of a loop model whose bordered Newton iteration stalls from the written start
//! (a linkage-driven single pivot, `tests/fixtures/linkage_single_pivot.mbd`): found after the
//! model has settled by its own damped motion, and checked as a rest independently, by the
//! static balance evaluated from the model's functions and by a run from it that stays put.

use mbody::core::constrained::bordered_newton;
use mbody::core::{
    EquilibriumOptions, Model, Parameters, Profile, RoadInput, SampleGrid, SimulationOptions,
    State, find_equilibrium, simulate,
};

mbody::model!("tests/fixtures/linkage_single_pivot.mbd");

fn written(m: &LinkageSinglePivot) -> Vec<f64> {
    m.info().coordinates.iter().map(|c| c.default).collect()
}

#[test]
fn a_linkage_that_stalls_newton_rests_where_its_motion_settles() {
    let model = LinkageSinglePivot;
    let info = model.info();
    let n = info.coordinates.len();
    let u = [0.0, 0.0];
    // The file's soft shock (the bike sinks deep), a stiff one (it rests near the start), and a
    // short soft one whose motion still creeps after the 10 s of the settling run (Newton from
    // its end converges).
    for (free_length, rate) in [(0.26, 8e4), (0.30, 3e5), (0.20, 8e4)] {
        let mut p = model.params();
        p.set("L_sh", free_length).unwrap();
        p.set("k_sh", rate).unwrap();
        let start = written(&model);
        assert!(
            bordered_newton(&model, &p, &start, &u, &[0], 1e-10, 100).is_err(),
            "the first iteration converges: this test no longer exercises the settling"
        );
        let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default().pin("x_f"))
            .unwrap_or_else(|e| panic!("L_sh {free_length}, k_sh {rate}: {e}"));
        assert_eq!(eq.q[0], start[0], "the pin holds x_f at its start value");
        // The static balance of the free coordinates and the loop, from the model's functions.
        let (mut qs, mut jac, mut phi) = (vec![0.0; n], vec![0.0; 2 * n], vec![0.0; 2]);
        let rest = State::at_rest(0.0, &eq.q, &u);
        model
            .static_forces(&p, &rest, &mut model.scratch(), &mut qs)
            .unwrap();
        let config = State::configuration(&eq.q);
        model
            .constraint_jacobian(&p, &config, &mut model.scratch(), &mut jac)
            .unwrap();
        model
            .constraints(&p, &config, &mut model.scratch(), &mut phi)
            .unwrap();
        assert!(
            eq.settled,
            "the equilibrium says it came from the settling run"
        );
        for i in 0..n {
            let r = qs[i] - jac[2 * i] * eq.lambda[0] - jac[2 * i + 1] * eq.lambda[1];
            // The reported per-coordinate residual is −(Q_static − Φ_qᵀ λ), the pin's included.
            assert!(
                (eq.static_residual[i] + r).abs() <= 1e-9 * (1.0 + r.abs()),
                "{}: reported {} against {}",
                info.coordinates[i].name,
                eq.static_residual[i],
                -r
            );
            if i > 0 {
                assert!(r.abs() < 1e-8, "{}: residual {r}", info.coordinates[i].name);
            }
        }
        assert!(phi.iter().all(|f| f.abs() < 1e-10), "loop open by {phi:?}");
        // Both tires push.
        let (mut defl, still) = (vec![0.0; 2], vec![0.0; n]);
        let at = State::new(0.0, &eq.q, &still, &u, &u);
        model
            .contact_deflections(&p, &at, &mut model.scratch(), &mut defl)
            .unwrap();
        assert!(defl.iter().all(|&d| d > 0.0), "deflections {defl:?}");
        // Released at the rest, the model stays there.
        let road = RoadInput::new(vec![Profile::Zero, Profile::Zero]).unwrap();
        let options = SimulationOptions {
            grid: SampleGrid {
                t_end: 1.0,
                dt: 0.01,
            },
            ..Default::default()
        };
        let run = simulate(&model, &p, &eq.q, &still, &road, &options).unwrap();
        let moved = (0..run.history.len())
            .map(|k| {
                (0..n)
                    .map(|i| (run.history.q[(i, k)] - eq.q[i]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(
            moved < 1e-6,
            "L_sh {free_length}: the rest moved by {moved}"
        );
    }
}

/// Where the first Newton stalls and the settling run cannot be made (an input held away from
/// zero is no road at rest), the error says both.
#[test]
fn a_stall_that_cannot_settle_says_why() {
    let model = LinkageSinglePivot;
    let p = model.params();
    let options = EquilibriumOptions::default()
        .pin("x_f")
        .inputs(vec![0.01, 0.0]);
    let start = written(&model);
    assert!(bordered_newton(&model, &p, &start, &[0.01, 0.0], &[0], 1e-10, 100).is_err());
    let e = find_equilibrium(&model, &p, &options).expect_err("no settling with an input held");
    assert!(
        matches!(
            &e,
            mbody::core::AnalysisError::LoopEquilibriumNotFound { newton, .. }
                if matches!(**newton, mbody::core::AnalysisError::NoConvergence { .. })
        ),
        "{e:?}"
    );
    let said = e.to_string();
    assert!(said.starts_with("equilibrium not found: after"), "{said}");
    assert!(
        said.contains("was not released: the inputs are not zero"),
        "{said}"
    );
}

//! Honest verdicts of the runtime on bad parameters: an equilibrium that holds only with a
//! contact pulling is said to be off the ground, with its force; a diverging simulation stops
//! early with the reason; the settled state is solved directly or on the complement of the
//! zero-stiffness directions.

#[macro_use]
mod common;

use common::{Adapt, CHAIN, ChainParams, SPRING_MASS, Simple, SpringMassParams, info, sym};
use mbody_core::{
    AnalysisError, CoordinateRange, Divergence, DivergenceLimits, EquilibriumOptions, Model,
    ModelInfo, Outcome, ParamError, Parameters, Profile, RoadInput, SampleGrid, SettledState,
    SimulationOptions, SizeError, State, Symbol, check_len, find_equilibrium, linearize,
    settled_state, simulate, validate_parameters,
};
use nalgebra::{DMatrix, DVector};
use std::sync::LazyLock;

// A mass `m` at height `y` on a unilateral contact spring `k` to the road `u`: deflection
// `δ = u − y`, force `k δ` while `δ > 0`, under gravity `g` along −y. With every contact
// closed the static root is `y = u − m g / k`: for `g > 0` the spring is compressed by
// `m g / k` and pushes `m g`; for `g < 0` it is stretched, `δ = m g / k < 0`, and would pull
// with `m |g|`.

params!(PadParams {
    m: 2.0,
    k: 1e4,
    g: 9.81
});

static PAD_INFO: LazyLock<ModelInfo> = LazyLock::new(|| ModelInfo {
    contacts: vec!["pad".into()],
    ..info(
        "pad",
        vec![
            Symbol {
                si_unit: "kg".into(),
                ..sym("m", 2.0)
            },
            sym("k", 1e4),
            sym("g", 9.81),
        ],
        vec![sym("y", 0.0)],
        vec![sym("u", 0.0)],
    )
});

struct Pad;

fn on(d: f64) -> f64 {
    if d > 0.0 { 1.0 } else { 0.0 }
}

fn sizes(q: &[f64], u: &[f64], out: usize, n: usize) -> Result<(), SizeError> {
    check_len("q", q.len(), 1)?;
    check_len("u", u.len(), 1)?;
    check_len("out", out, n)
}

impl Model for Pad {
    type Params = PadParams;
    type Scratch = ();
    fn params(&self) -> PadParams {
        PadParams::default()
    }
    fn scratch(&self) {}
    fn info(&self) -> &ModelInfo {
        &PAD_INFO
    }
    fn mass_matrix(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        sizes(q, &[0.0], out.len(), 1)?;
        out[0] = p.m;
        Ok(())
    }
    fn forces(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        let d = u[0] - q[0];
        out[0] = -p.m * p.g + on(d) * p.k * d;
        Ok(())
    }
    fn static_forces(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = -p.m * p.g + p.k * (u[0] - q[0]);
        Ok(())
    }
    fn forces_dq(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = -on(u[0] - q[0]) * p.k;
        Ok(())
    }
    fn forces_dqd(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = 0.0;
        Ok(())
    }
    fn forces_du(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = on(u[0] - q[0]) * p.k;
        Ok(())
    }
    fn forces_dud(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = 0.0;
        Ok(())
    }
    fn kinetic_energy(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let qd = s.qd;
        sizes(q, &[0.0], qd.len(), 1)?;
        Ok(0.5 * p.m * qd[0] * qd[0])
    }
    fn potential_energy(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, 1, 1)?;
        Ok(p.m * p.g * q[0] + 0.5 * p.k * (u[0] - q[0]).powi(2))
    }
    fn dissipation(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, 1, 1)?;
        Ok(0.0)
    }
    fn stiffness(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = p.k;
        Ok(())
    }
    fn points(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        sizes(q, &[0.0], out.len(), 0)
    }
    fn contact_deflections(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        sizes(q, u, out.len(), 1)?;
        out[0] = u[0] - q[0];
        Ok(())
    }
    fn contact_deflections_dq(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        sizes(s.q, s.u, out.len(), 1)?;
        out[0] = -1.0;
        Ok(())
    }
    fn contact_deflections_du(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        sizes(s.q, s.u, out.len(), 1)?;
        out[0] = 1.0;
        Ok(())
    }
    fn contact_laws(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        sizes(s.q, s.u, out.len(), 3)?;
        let d = s.u[0] - s.q[0];
        out.copy_from_slice(&[p.k * d, 0.5 * p.k * d * d, 0.0]);
        Ok(())
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn an_equilibrium_on_the_ground_is_said_to_be_one() {
    let p = PadParams::default();
    let eq = find_equilibrium(&Pad, &p, &EquilibriumOptions::default()).expect("equilibrium");
    assert!(eq.on_ground(), "{:?}", eq.contacts);
    assert_eq!(eq.ground_note(), None);
    assert_eq!(eq.contacts.len(), 1);
    let c = &eq.contacts[0];
    assert!(rel(c.deflection, p.m * p.g / p.k) < 1e-9, "{c:?}");
    // Closed: the law at rest, pushing with the weight.
    let force = c.force.expect("the law of a closed contact");
    assert!(rel(force, p.m * p.g) < 1e-9, "force {force}");
    assert!(!c.in_tension());
}

#[test]
fn an_equilibrium_with_the_contact_pulling_is_not_on_the_ground() {
    let mut p = PadParams::default();
    p.set("g", -9.81).expect("finite");
    let eq = find_equilibrium(&Pad, &p, &EquilibriumOptions::default()).expect("a static root");
    assert!(!eq.on_ground());
    let off = eq.off_ground();
    assert_eq!(off.len(), 1);
    assert_eq!(off[0].name, "pad");
    // δ = m g / k < 0, and the law would pull with m |g| (force m g < 0).
    assert!(
        rel(off[0].deflection, p.m * p.g / p.k) < 1e-9,
        "{:?}",
        off[0]
    );
    let force = off[0].force.expect("the force of a lifted contact");
    assert!(rel(force, p.m * p.g) < 1e-6, "force {force}");
    let note = eq.ground_note().expect("a note");
    assert!(note.contains("not an equilibrium on the ground"), "{note}");
    assert!(note.contains("`pad`") && note.contains("pull"), "{note}");
    assert!(note.contains("1.9620e1 N"), "{note}");
}

/// `y = δ0 cosh(λ t)`, `λ = sqrt(−k/m)`, for the unstable spring from rest at `δ0`.
fn unstable() -> (SpringMassParams, f64) {
    let p = SpringMassParams {
        m: 2.0,
        k: -800.0,
        c: 0.0,
        g: 0.0,
    };
    let lambda = (-p.k / p.m).sqrt();
    (p, lambda)
}

fn long_run(divergence: DivergenceLimits, max_steps: usize) -> mbody_core::Simulation {
    let (p, _) = unstable();
    let road = RoadInput::new(vec![Profile::Zero]).expect("road");
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 1e3,
            dt: 1e-2,
        },
        max_steps,
        divergence,
        ..Default::default()
    };
    simulate(&SPRING_MASS, &p, &[1e-3], &[0.0], &road, &options).expect("a typed outcome")
}

#[test]
fn a_diverging_run_stops_when_a_coordinate_leaves_its_bounds() {
    let (_, lambda) = unstable();
    let s = long_run(
        DivergenceLimits {
            ranges: vec![CoordinateRange {
                coordinate: "y".into(),
                min: -1.0,
                max: 1.0,
            }],
            max_kinetic_energy: None,
        },
        10_000_000,
    );
    let t_star = (1.0_f64 / 1e-3).acosh() / lambda;
    match &s.outcome {
        Outcome::Stopped {
            time,
            reason: Divergence::OutOfRange {
                coordinate, value, ..
            },
        } => {
            assert_eq!(*coordinate, "y");
            assert!(*value > 1.0);
            assert!(
                *time >= t_star * (1.0 - 1e-3) && *time <= t_star + 1e-2,
                "{time} {t_star}"
            );
        }
        o => panic!("expected a stop out of range, got {o:?}"),
    }
    // Bounded by construction: a handful of steps, not the 10⁷ budget.
    assert!(s.stats.steps < 5_000, "{} steps", s.stats.steps);
    let k = s.history.len();
    assert!(k >= 2 && s.history.t[k - 1] <= t_star + 1e-2);
    assert_eq!(s.history.q.ncols(), k);
    assert!(s.outcome.to_string().contains("diverged"));
}

#[test]
fn a_diverging_run_stops_when_its_kinetic_energy_passes_the_bound() {
    let (p, lambda) = unstable();
    let s = long_run(
        DivergenceLimits {
            ranges: Vec::new(),
            max_kinetic_energy: Some(1.0),
        },
        10_000_000,
    );
    // T = ½ m (δ0 λ sinh λt)² = 1 J.
    let t_star = ((2.0 / p.m).sqrt() / (1e-3 * lambda)).asinh() / lambda;
    match &s.outcome {
        Outcome::Stopped {
            time,
            reason: Divergence::KineticEnergy { energy, limit },
        } => {
            assert_eq!(*limit, 1.0);
            assert!(*energy > 1.0);
            assert!(
                *time >= t_star * (1.0 - 1e-3) && *time <= t_star + 1e-2,
                "{time} {t_star}"
            );
        }
        o => panic!("expected a stop by kinetic energy, got {o:?}"),
    }
    assert!(s.stats.steps < 5_000, "{} steps", s.stats.steps);
}

#[test]
fn the_step_budget_stops_a_run_with_its_reason() {
    let s = long_run(DivergenceLimits::default(), 50);
    assert!(matches!(
        s.outcome,
        Outcome::Stopped {
            reason: Divergence::StepLimit { steps: 50 },
            ..
        }
    ));
    assert!(s.stats.steps <= 50);
    assert_eq!(s.contacts.len(), 0);
}

#[test]
fn settled_state_of_a_regular_stiffness() {
    // m ÿ + c ẏ + k y = k u + c u̇: a unit step of u settles at y = 1.
    let p = SpringMassParams {
        g: 0.0,
        ..Default::default()
    };
    let lin = linearize(&SPRING_MASS, &p, &[0.0], &[0.0]).expect("linearize");
    match settled_state(&lin, 1e-8, &[]).expect("settled") {
        SettledState::Settled {
            per_input,
            residual,
        } => {
            assert_eq!(per_input.len(), 1);
            assert!((per_input[0][0] - 1.0).abs() < 1e-12);
            assert!(residual < 1e-12);
        }
        s => panic!("{s:?}"),
    }
    // Without the spring the step drives the free motion (the damper drags the mass along).
    let p0 = SpringMassParams { k: 0.0, ..p };
    let lin = linearize(&SPRING_MASS, &p0, &[0.0], &[0.0]).expect("linearize");
    match settled_state(&lin, 1e-8, &[]).expect("an answer") {
        SettledState::Drifts { direction } => assert_eq!(direction.components[0].0, "y"),
        s => panic!("{s:?}"),
    }
}

// Two masses joined by a spring and a damper whose length the input sets:
// V = ½ k (x2 − x1 − u)², D = ½ c (ẋ2 − ẋ1 − u̇)². The translation (1, 1) has zero stiffness
// and the step leaves it alone, so the momentum m1 ẋ1 + m2 ẋ2 stays 0 and the settled state is
// x2 − x1 = 1, m1 x1 + m2 x2 = 0: x1 = −m2 / (m1 + m2), x2 = m1 / (m1 + m2).

params!(StrutParams {
    m1: 1.0,
    m2: 3.0,
    k: 500.0,
    c: 10.0
});

static STRUT_INFO: LazyLock<ModelInfo> = LazyLock::new(|| {
    info(
        "strut",
        vec![
            sym("m1", 1.0),
            sym("m2", 3.0),
            sym("k", 500.0),
            sym("c", 10.0),
        ],
        vec![sym("x1", 0.0), sym("x2", 0.0)],
        vec![sym("u", 0.0)],
    )
});

struct StrutSpec;

impl Simple for StrutSpec {
    type Params = StrutParams;
    fn info(&self) -> &ModelInfo {
        &STRUT_INFO
    }
    fn mass(&self, p: &StrutParams) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[p.m1, 0.0, 0.0, p.m2])
    }
    fn damping(&self, p: &StrutParams) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[p.c, -p.c, -p.c, p.c])
    }
    fn damping_input(&self, _p: &StrutParams) -> DMatrix<f64> {
        // q̇ − E u̇ with C (q̇ − E u̇) = c (ẋ1 − ẋ2 + u̇, ẋ2 − ẋ1 − u̇): E = (0, 1).
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0])
    }
    fn potential(&self, p: &StrutParams, q: &[f64], u: &[f64]) -> f64 {
        0.5 * p.k * (q[1] - q[0] - u[0]).powi(2)
    }
    fn gradient(&self, p: &StrutParams, q: &[f64], u: &[f64]) -> DVector<f64> {
        let s = q[1] - q[0] - u[0];
        DVector::from_column_slice(&[-p.k * s, p.k * s])
    }
    fn hessian(&self, p: &StrutParams, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[p.k, -p.k, -p.k, p.k])
    }
    fn hessian_qu(&self, p: &StrutParams, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 1, &[p.k, -p.k])
    }
}

#[test]
fn settled_state_on_the_complement_of_a_free_translation() {
    let p = StrutParams::default();
    let lin = linearize(&Adapt(StrutSpec), &p, &[0.0, 0.0], &[0.0]).expect("linearize");
    // Least-norm on the complement, or with either mass held while the other is solved: the
    // momentum fixes the same answer.
    for held in [&[][..], &[0], &[1]] {
        match settled_state(&lin, 1e-8, held).expect("settled") {
            SettledState::Settled {
                per_input,
                residual,
            } => {
                let total = p.m1 + p.m2;
                let d = &per_input[0];
                assert!((d[0] + p.m2 / total).abs() < 1e-12, "{d}");
                assert!((d[1] - p.m1 / total).abs() < 1e-12, "{d}");
                assert!(residual < 1e-12);
            }
            s => panic!("{s:?}"),
        }
    }
}

#[test]
fn parameters_are_validated_by_their_unit_and_the_mass_matrix() {
    assert_eq!(validate_parameters(&Pad, &PadParams::default()), Ok(()));
    for m in [0.0, -2.0] {
        let p = PadParams {
            m,
            ..Default::default()
        };
        let e = validate_parameters(&Pad, &p).expect_err("a mass must be positive");
        assert_eq!(
            e,
            AnalysisError::NonPhysicalParameter {
                name: "m".into(),
                value: m,
                unit: "kg".into(),
                requirement: "a mass must be positive (greater than 0)",
            }
        );
        let text = e.to_string();
        assert!(
            text.contains(&format!("is {m} kg")) && text.contains("greater than 0)"),
            "{text}"
        );
    }
    // A negative stiffness is a physical (unstable) model, not an invalid one.
    let p = PadParams {
        k: -1.0,
        ..Default::default()
    };
    assert_eq!(validate_parameters(&Pad, &p), Ok(()));
    let p = PadParams {
        g: f64::NAN,
        ..Default::default()
    };
    assert!(matches!(
        validate_parameters(&Pad, &p),
        Err(AnalysisError::NotFinite { .. })
    ));
    // Without units to go by, the mass matrix is checked.
    let p = ChainParams {
        m2: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        validate_parameters(&CHAIN, &p),
        Err(AnalysisError::MassMatrixNotPositiveDefinite {
            coordinate,
            ..
        }) if coordinate == "x2"
    ));
}

//! The evaluated model (instruction tapes, `mbody_compiler::EvaluatedModel`) against the generated
//! code (`mbody::model!`), for every model in `models/`, both through the same calls of the
//! `mbody::core::Model` trait: the same `ModelInfo` field by field, the same argument checks,
//! and every function at seeded random states and parameters to 1e-12 relative in the Frobenius
//! norm of its output.
//!
//! The one field that may differ is `source`: the generated code's is the file as named in the
//! macro call, and a model compiled from text has no name until it is given one
//! (`EvaluatedModel::with_source`; `<inline>` before, as for `model!` on inline text).

mod zoo_files;
use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::{Model, ModelInfo, Parameters, SizeError, State};
use mbody_compiler::{EvaluatedModel, FOREIGN_PARAMS, Function};

mod bicycle_suspension {
    mbody::model!("models/bicycle_suspension.mbd");
}
mod cart_pendulum {
    mbody::model!("models/cart_pendulum.mbd");
}
mod bicycle_suspension_linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}
mod cart_pendulum_inverted {
    mbody::model!("models/cart_pendulum_inverted.mbd");
}
mod double_pendulum {
    mbody::model!("models/double_pendulum.mbd");
}
mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod half_car {
    mbody::model!("models/half_car.mbd");
}
mod half_car_wheels {
    mbody::model!("models/half_car_wheels.mbd");
}
mod horst_link {
    mbody::model!("models/horst_link.mbd");
}
mod mudbike {
    mbody::model!("models/mudbike.mbd");
}
mod ostrad_adagio {
    mbody::model!("models/ostrad_adagio.mbd");
}
mod pendulum {
    mbody::model!("models/pendulum.mbd");
}
mod radical {
    mbody::model!("models/radical.mbd");
}
mod pendulum_loop {
    mbody::model!("models/pendulum_loop.mbd");
}
mod quarter_car {
    mbody::model!("models/quarter_car.mbd");
}
mod rolling_disk {
    mbody::model!("models/rolling_disk.mbd");
}
mod slider_crank {
    mbody::model!("models/slider_crank.mbd");
}
mod two_mass_chain {
    mbody::model!("models/two_mass_chain.mbd");
}

/// The model files this test covers.
const COVERED: &[&str] = &[
    "bicycle_suspension.mbd",
    "bicycle_suspension_linkage.mbd",
    "cart_pendulum.mbd",
    "cart_pendulum_inverted.mbd",
    "double_pendulum.mbd",
    "four_bar.mbd",
    "half_car.mbd",
    "half_car_wheels.mbd",
    "horst_link.mbd",
    "mudbike.mbd",
    "ostrad_adagio.mbd",
    "pendulum.mbd",
    "pendulum_loop.mbd",
    "quarter_car.mbd",
    "radical.mbd",
    "rolling_disk.mbd",
    "slider_crank.mbd",
    "two_mass_chain.mbd",
];

fn text(file: &str) -> String {
    let path = format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// splitmix64: a seeded stream of uniform numbers in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// One function of any model through the `Model` trait, its output as a vector of `len`; the
/// geometric stiffness with the multipliers `lambda`.
fn call<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    f: Function,
    (s, lambda): (&State, &[f64]),
    scratch: &mut M::Scratch,
    len: usize,
) -> Result<Vec<f64>, SizeError> {
    let mut out = vec![0.0; len];
    let o = &mut out;
    let scalar = match f {
        Function::MassMatrix => model.mass_matrix(p, s, scratch, o).map(|()| None),
        Function::Forces => model.forces(p, s, scratch, o).map(|()| None),
        Function::StaticForces => model.static_forces(p, s, scratch, o).map(|()| None),
        Function::ForcesDq => model.forces_dq(p, s, scratch, o).map(|()| None),
        Function::ForcesDqd => model.forces_dqd(p, s, scratch, o).map(|()| None),
        Function::ForcesDu => model.forces_du(p, s, scratch, o).map(|()| None),
        Function::ForcesDud => model.forces_dud(p, s, scratch, o).map(|()| None),
        Function::LinearDamping => model.linear_damping(p, s, scratch, o).map(|()| None),
        Function::LinearForcesDud => model.linear_forces_dud(p, s, scratch, o).map(|()| None),
        Function::KineticEnergy => model.kinetic_energy(p, s, scratch).map(Some),
        Function::PotentialEnergy => model.potential_energy(p, s, scratch).map(Some),
        Function::Dissipation => model.dissipation(p, s, scratch).map(Some),
        Function::Stiffness => model.stiffness(p, s, scratch, o).map(|()| None),
        Function::Points => model.points(p, s, scratch, o).map(|()| None),
        Function::ContactDeflections => model.contact_deflections(p, s, scratch, o).map(|()| None),
        Function::ContactDeflectionsDq => model
            .contact_deflections_dq(p, s, scratch, o)
            .map(|()| None),
        Function::ContactDeflectionsDu => model
            .contact_deflections_du(p, s, scratch, o)
            .map(|()| None),
        Function::ContactLaws => model.contact_laws(p, s, scratch, o).map(|()| None),
        Function::Constraints => model.constraints(p, s, scratch, o).map(|()| None),
        Function::ConstraintJacobian => model.constraint_jacobian(p, s, scratch, o).map(|()| None),
        Function::VelocityProduct => model.velocity_product(p, s, scratch, o).map(|()| None),
        Function::GeometricStiffness => model
            .geometric_stiffness(p, s, lambda, scratch, o)
            .map(|()| None),
        Function::MassMatrixDp => model.mass_matrix_dp(p, s, scratch, o).map(|()| None),
        Function::StaticForcesDp => model.static_forces_dp(p, s, scratch, o).map(|()| None),
        Function::StiffnessDp => model.stiffness_dp(p, s, scratch, o).map(|()| None),
        Function::DampingDp => model.damping_dp(p, s, scratch, o).map(|()| None),
        Function::MassMatrixRate => model.mass_matrix_rate(p, s, scratch, o).map(|()| None),
        Function::StiffnessRate => model.stiffness_rate(p, s, scratch, o).map(|()| None),
        Function::DampingRate => model.damping_rate(p, s, scratch, o).map(|()| None),
        Function::ConstraintsDp => model.constraints_dp(p, s, scratch, o).map(|()| None),
        Function::ConstraintJacobianDp => model
            .constraint_jacobian_dp(p, s, scratch, o)
            .map(|()| None),
        Function::GeometricStiffnessDp => model
            .geometric_stiffness_dp(p, s, lambda, scratch, o)
            .map(|()| None),
        Function::ConstraintJacobianRate => model
            .constraint_jacobian_rate(p, s, scratch, o)
            .map(|()| None),
        Function::GeometricStiffnessRate => model
            .geometric_stiffness_rate(p, s, lambda, scratch, o)
            .map(|()| None),
    }?;
    Ok(match scalar {
        Some(v) => vec![v],
        None => out,
    })
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The two `ModelInfo`s, field by field (so that a difference names its field), then whole.
fn same_info(file: &str, g: &ModelInfo, e: &ModelInfo) {
    assert_eq!(e.name, g.name, "{file}: name");
    assert_eq!(e.description, g.description, "{file}: description");
    assert_eq!(e.source, g.source, "{file}: source");
    assert_eq!(e.params, g.params, "{file}: params");
    assert_eq!(e.coordinates, g.coordinates, "{file}: coordinates");
    assert_eq!(e.inputs, g.inputs, "{file}: inputs");
    assert_eq!(e.bodies, g.bodies, "{file}: bodies");
    assert_eq!(e.constraints, g.constraints, "{file}: constraints");
    assert_eq!(e.points, g.points, "{file}: points");
    assert_eq!(e.drawings, g.drawings, "{file}: drawings");
    assert_eq!(e.contacts, g.contacts, "{file}: contacts");
    assert_eq!(e.energy_terms, g.energy_terms, "{file}: energy terms");
    assert_eq!(e.op_counts, g.op_counts, "{file}: operation counts");
    assert_eq!(e.loops, g.loops, "{file}: loops");
    assert_eq!(
        e.independent_constraints, g.independent_constraints,
        "{file}: independent constraints"
    );
    assert_eq!(e.param_kinds, g.param_kinds, "{file}: parameter kinds");
    assert_eq!(e, g, "{file}: the whole ModelInfo");
}

/// Every function of `model` against the tapes of its file's text.
fn agree<M: ParameterDerivatives>(model: &M, file: &str, seed: u64) {
    assert!(COVERED.contains(&file), "{file} is not in COVERED");
    let unnamed = EvaluatedModel::compile(&text(file)).unwrap_or_else(|e| {
        panic!("{file}: {}", e[0].render(file, &text(file)));
    });
    assert_eq!(unnamed.info().source, "<inline>");
    let info = model.info();
    let tape = unnamed.with_source(&info.source);
    assert_eq!(info.source, format!("models/{file}"));
    same_info(file, info, tape.info());
    assert_eq!(info.op_counts.len(), Function::ALL.len());
    for (f, count) in Function::ALL.iter().zip(&info.op_counts) {
        assert_eq!(count.function, f.name());
        assert_eq!(
            tape.operations(*f),
            count.operations,
            "{file}: {}",
            f.name()
        );
    }
    let defaults = model.params().values();
    assert_eq!(tape.params().values(), defaults, "{file}: defaults");

    let (n, m) = (info.coordinates.len(), info.inputs.len());
    let mut rng = Rng(seed);
    let mut scratch = model.scratch();
    let mut tape_scratch = tape.scratch();
    for trial in 0..5 {
        // Trial 0 is the file's parameters; the others scale every parameter by 1 ± 10 %.
        let mut p = model.params();
        let mut tp = tape.params();
        if trial > 0 {
            for sym in &info.params {
                let v = sym.default * (1.0 + 0.1 * rng.next());
                p.set(&sym.name, v).unwrap();
                tp.set(&sym.name, v).unwrap();
            }
        }
        let q: Vec<f64> = info
            .coordinates
            .iter()
            .map(|c| c.default + 0.05 * rng.next())
            .collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        let u: Vec<f64> = info
            .inputs
            .iter()
            .map(|c| c.default + 0.02 * rng.next())
            .collect();
        let ud: Vec<f64> = (0..m).map(|_| rng.next()).collect();
        let t = 1.0 + rng.next();
        let s = State::new(t, &q, &qd, &u, &ud);
        let r = info.equation_count();
        let lambda: Vec<f64> = (0..r).map(|_| 100.0 * rng.next()).collect();
        let sl = (&s, lambda.as_slice());
        for f in Function::ALL {
            let len = tape.output_len(f);
            let want = call(model, &p, f, sl, &mut scratch, len)
                .unwrap_or_else(|e| panic!("{file}: generated {}: {e}", f.name()));
            let got = call(&tape, &tp, f, sl, &mut tape_scratch, len)
                .unwrap_or_else(|e| panic!("{file}: tape {}: {e}", f.name()));
            let what = format!("{file}, trial {trial}, {}", f.name());
            assert!(
                want.iter().all(|x| x.is_finite()),
                "{what}: generated {want:?}"
            );
            assert!(got.iter().all(|x| x.is_finite()), "{what}: tape {got:?}");
            let diff: Vec<f64> = got.iter().zip(&want).map(|(a, b)| a - b).collect();
            assert!(
                norm(&diff) <= 1e-12 * norm(&want),
                "{what}: |tape - generated| = {:e}, |generated| = {:e}",
                norm(&diff),
                norm(&want)
            );
            if f.is_scalar() {
                let v = tape.eval_scalar(f, &tp, &s, &mut tape_scratch).unwrap();
                assert_eq!(v, got[0], "{what}: eval_scalar");
            }
        }
        // A multiplier too many is refused alike.
        let extra: Vec<f64> = lambda.iter().copied().chain([0.0]).collect();
        let f = Function::GeometricStiffness;
        let len = tape.output_len(f);
        let g = call(model, &p, f, (&s, &extra), &mut scratch, len).unwrap_err();
        let e = call(&tape, &tp, f, (&s, &extra), &mut tape_scratch, len).unwrap_err();
        assert_eq!(e, g, "{file}: lambda");
        assert_eq!((g.argument, g.expected, g.found), ("lambda", r, r + 1));
        // The argument checks agree: a `q` one too long, an `out` one too short.
        let long: Vec<f64> = q.iter().copied().chain([0.0]).collect();
        let bad = State { q: &long, ..s };
        for f in Function::ALL {
            let len = tape.output_len(f);
            let g = call(model, &p, f, (&bad, &lambda), &mut scratch, len).unwrap_err();
            let e = call(&tape, &tp, f, (&bad, &lambda), &mut tape_scratch, len).unwrap_err();
            assert_eq!(e, g, "{file}: {}", f.name());
            assert_eq!((g.argument, g.expected, g.found), ("q", n, n + 1));
            if !f.is_scalar() {
                let g = call(model, &p, f, sl, &mut scratch, len + 1).unwrap_err();
                let e = call(&tape, &tp, f, sl, &mut tape_scratch, len + 1).unwrap_err();
                assert_eq!((g.argument, g.expected, g.found), ("out", len, len + 1));
                assert_eq!(e, g, "{file}: {}", f.name());
            }
        }
    }
}

#[test]
fn every_model_file_is_covered() {
    assert_eq!(zoo_files::names(), COVERED);
}

#[test]
fn bicycle_suspension() {
    agree(
        &bicycle_suspension::BicycleSuspension,
        "bicycle_suspension.mbd",
        1,
    );
}

#[test]
fn bicycle_suspension_linkage() {
    agree(
        &bicycle_suspension_linkage::BicycleSuspensionLinkage,
        "bicycle_suspension_linkage.mbd",
        18,
    );
}

#[test]
fn cart_pendulum() {
    agree(&cart_pendulum::CartPendulum, "cart_pendulum.mbd", 2);
}

#[test]
fn cart_pendulum_inverted() {
    agree(
        &cart_pendulum_inverted::CartPendulumInverted,
        "cart_pendulum_inverted.mbd",
        3,
    );
}

#[test]
fn double_pendulum() {
    agree(&double_pendulum::DoublePendulum, "double_pendulum.mbd", 4);
}

#[test]
fn half_car() {
    agree(&half_car::HalfCar, "half_car.mbd", 5);
}

#[test]
fn half_car_wheels() {
    agree(&half_car_wheels::HalfCarWheels, "half_car_wheels.mbd", 6);
}

#[test]
fn horst_link() {
    agree(&horst_link::HorstLink, "horst_link.mbd", 17);
}

#[test]
fn mudbike() {
    agree(&mudbike::MudBike, "mudbike.mbd", 7);
}

#[test]
fn ostrad_adagio() {
    agree(&ostrad_adagio::OstradAdagio, "ostrad_adagio.mbd", 12);
}

#[test]
fn radical() {
    agree(&radical::Radical, "radical.mbd", 13);
}

#[test]
fn pendulum() {
    agree(&pendulum::Pendulum, "pendulum.mbd", 8);
}

#[test]
fn quarter_car() {
    agree(&quarter_car::QuarterCar, "quarter_car.mbd", 9);
}

#[test]
fn rolling_disk() {
    agree(&rolling_disk::Disk, "rolling_disk.mbd", 10);
}

#[test]
fn four_bar() {
    agree(&four_bar::FourBar, "four_bar.mbd", 14);
}

#[test]
fn pendulum_loop() {
    agree(&pendulum_loop::PendulumLoop, "pendulum_loop.mbd", 15);
}

#[test]
fn slider_crank() {
    agree(&slider_crank::SliderCrank, "slider_crank.mbd", 16);
}

#[test]
fn two_mass_chain() {
    agree(&two_mass_chain::Chain, "two_mass_chain.mbd", 11);
}

/// One scratch shared by two models, used in turn: each evaluation gets its own model's constants.
#[test]
fn a_scratch_follows_the_model_it_is_used_with() {
    let a = EvaluatedModel::compile(&text("quarter_car.mbd")).unwrap();
    let b = EvaluatedModel::compile(&text("mudbike.mbd")).unwrap();
    let (pa, pb) = (a.params(), b.params());
    let qa: Vec<f64> = a.info().coordinates.iter().map(|c| c.default).collect();
    let qb: Vec<f64> = b.info().coordinates.iter().map(|c| c.default).collect();
    let mass = |m: &EvaluatedModel, p, q: &[f64], scratch: &mut mbody_compiler::Scratch| {
        let mut out = vec![0.0; m.output_len(Function::MassMatrix)];
        m.mass_matrix(p, &State::configuration(q), scratch, &mut out)
            .unwrap();
        out
    };
    let (mut own_a, mut own_b, mut shared) = (a.scratch(), b.scratch(), a.scratch());
    let ma = mass(&a, &pa, &qa, &mut own_a);
    let mb = mass(&b, &pb, &qb, &mut own_b);
    for _ in 0..2 {
        assert_eq!(mass(&a, &pa, &qa, &mut shared), ma);
        assert_eq!(mass(&b, &pb, &qb, &mut shared), mb);
    }
    // Another model's parameters are refused, not read in the wrong order.
    let mut out = vec![0.0; a.output_len(Function::MassMatrix)];
    let e = a
        .mass_matrix(&pb, &State::configuration(&qa), &mut shared, &mut out)
        .unwrap_err();
    assert_eq!(
        e,
        SizeError {
            argument: FOREIGN_PARAMS,
            expected: pa.values().len(),
            found: pb.values().len(),
        }
    );
    assert!(e.to_string().contains("other parameter names"), "{e}");
}

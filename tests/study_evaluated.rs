//! Every model of `models/` through the whole study twice, as the generated code and as the
//! evaluated model compiled from the same file at run time: `study::run` and the step responses
//! with the options of `tests/study_zoo.rs` (steps at several speeds, comfort at a named point,
//! the nonlinear run), and their JSON compared value by value. Strings, keys, array lengths and
//! booleans are identical; numbers agree to 1e-12 relative, or 1e-12 absolute where both are
//! that close to zero. This is what the command line's `report --json` of a model file gives
//! against the compiled example.

mod common;

mod zoo_files;
use common::agree::{Count, same, study_json};
use common::study::zoo_options as options;
use mbody::core::Model;
use mbody::study::StudyOptions;
use mbody_compiler::EvaluatedModel;

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;

mbody::model!("models/mudbike.mbd");
mbody::model!("models/pendulum.mbd");
mbody::model!("models/rolling_disk.mbd");
mbody::model!("models/two_mass_chain.mbd");
mbody::model!("models/bicycle_suspension.mbd");
mbody::model!("models/quarter_car.mbd");
mbody::model!("models/half_car.mbd");
mbody::model!("models/half_car_wheels.mbd");
mbody::model!("models/double_pendulum.mbd");
mbody::model!("models/cart_pendulum.mbd");
mbody::model!("models/cart_pendulum_inverted.mbd");
mbody::model!("models/ostrad_adagio.mbd");
mbody::model!("models/radical.mbd");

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

/// The generated `model` and the evaluated model of `file` through the same study.
fn agree<M: mbody::core::derivatives::ParameterDerivatives>(
    model: &M,
    file: &str,
    options: &StudyOptions,
) -> Count {
    assert!(COVERED.contains(&file), "{file} is not in COVERED");
    let path = format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let evaluated = EvaluatedModel::compile(&text)
        .unwrap_or_else(|e| panic!("{}", e[0].render(file, &text)))
        .with_source(&model.info().source);
    let generated = study_json(model, options);
    let mut count = Count::default();
    same(
        file,
        &study_json(&evaluated, options),
        &generated,
        &mut count,
    );
    let dof = model.info().dof();
    assert!(
        generated["equilibrium"]
            .as_object()
            .is_some_and(|e| e.len() == dof),
        "{file}: the equilibrium is in the JSON"
    );
    assert!(
        count.numbers > 10 * dof,
        "{file}: {} numbers",
        count.numbers
    );
    count
}

/// A study with the nonlinear run: some of the numbers compared are the run's.
fn with_nonlinear(file: &str, count: Count) {
    assert!(count.nonlinear > 0, "{file}: no nonlinear run compared");
}

#[test]
fn every_model_file_is_covered() {
    assert_eq!(zoo_files::names(), COVERED);
}

#[test]
fn vehicles() {
    let quarter = options(None, Some("r"), "chassis", &[]);
    with_nonlinear(
        "quarter_car",
        agree(&QuarterCar, "quarter_car.mbd", &quarter),
    );
    let half = options(
        Some(("car.front_axle", "car.rear_axle")),
        None,
        "car.seat",
        &[],
    );
    agree(&HalfCar, "half_car.mbd", &half);
    let wheels = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r"),
        "car.seat",
        &[],
    );
    with_nonlinear(
        "half_car_wheels",
        agree(&HalfCarWheels, "half_car_wheels.mbd", &wheels),
    );
    let bicycle = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r_w"),
        "rider",
        &[],
    );
    with_nonlinear(
        "bicycle_suspension",
        agree(&BicycleSuspension, "bicycle_suspension.mbd", &bicycle),
    );
}

#[test]
fn the_mud_bike() {
    let mut o = mudbike_study::options();
    o.speeds = vec![1.0, 5.0];
    o.step.grid.t_end = 1.0;
    with_nonlinear("mudbike", agree(&MudBike, "mudbike.mbd", &o));
}

mod four_bar {
    mbody::model!("models/four_bar.mbd");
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

mod bicycle_suspension_linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}

/// Models with closed loops go through the same study (equilibrium with the joint forces, the
/// linearization in the independent directions, modes, damped poles, linear responses, and for
/// the Horst-link bike on the road the nonlinear run of the constrained equations): both
/// implementations give the same numbers. The other loop models have no road inputs, so no
/// step case and no nonlinear run.
#[test]
fn models_with_loops_agree() {
    fn loop_options<M: Model>(model: &M) -> StudyOptions {
        options(None, None, &model.info().points[0].name, &[])
    }
    for (file, count) in [
        (
            "four_bar.mbd",
            agree(
                &four_bar::FourBar,
                "four_bar.mbd",
                &loop_options(&four_bar::FourBar),
            ),
        ),
        (
            "pendulum_loop.mbd",
            agree(
                &pendulum_loop::PendulumLoop,
                "pendulum_loop.mbd",
                &loop_options(&pendulum_loop::PendulumLoop),
            ),
        ),
        (
            "slider_crank.mbd",
            agree(
                &slider_crank::SliderCrank,
                "slider_crank.mbd",
                &loop_options(&slider_crank::SliderCrank),
            ),
        ),
    ] {
        assert_eq!(count.nonlinear, 0, "{file}: a nonlinear run without inputs");
    }
    let bike = options(
        Some(("front_tire", "rear_tire")),
        Some("r_tire"),
        "rider",
        &["th_tF"],
    );
    with_nonlinear(
        "horst_link",
        agree(&horst_link::HorstLink, "horst_link.mbd", &bike),
    );
    let linkage = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r_w"),
        "rider",
        &[],
    );
    with_nonlinear(
        "bicycle_suspension_linkage",
        agree(
            &bicycle_suspension_linkage::BicycleSuspensionLinkage,
            "bicycle_suspension_linkage.mbd",
            &linkage,
        ),
    );
}

#[test]
fn the_papers_bicycles() {
    let o = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r_fw"),
        "frame.seat",
        &[],
    );
    with_nonlinear(
        "ostrad_adagio",
        agree(&OstradAdagio, "ostrad_adagio.mbd", &o),
    );
    with_nonlinear("radical", agree(&Radical, "radical.mbd", &o));
}

#[test]
fn models_without_inputs() {
    let o = |point| options(None, None, point, &[]);
    agree(&Pendulum, "pendulum.mbd", &o("bar"));
    agree(&Disk, "rolling_disk.mbd", &o("disk"));
    agree(&Chain, "two_mass_chain.mbd", &o("a"));
    agree(&DoublePendulum, "double_pendulum.mbd", &o("lower.tip"));
    agree(&CartPendulum, "cart_pendulum.mbd", &o("bar.tip"));
    agree(
        &CartPendulumInverted,
        "cart_pendulum_inverted.mbd",
        &o("bar.tip"),
    );
}

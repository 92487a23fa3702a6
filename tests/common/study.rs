//! Study fixtures shared by the tests: the options of the zoo's studies, the mud bike's
//! linearization about its pinned equilibrium and its reference numbers, and the ideal road
//! step's exact response.

use mbody::core::{
    EquilibriumOptions, Linearization, Model, Profile, ResponseOptions, RoadClass, RoadInput,
    SampleGrid, Weighting, find_equilibrium, horizontal_distance, linear_response,
};
use mbody::study::{ComfortStudy, StepOptions, StudyOptions};

/// The speeds of the zoo's studies.
pub const SPEEDS: [f64; 3] = [1.0, 5.0, 10.0];
/// The step height of the zoo's studies.
pub const Y: f64 = 0.05;

/// Study options for a zoo model: steps of [`Y`] at [`SPEEDS`] over 1.5 s (the enveloped step
/// and the nonlinear run when a tire radius is named), comfort at `point` on roads A and C.
pub fn zoo_options(
    wheelbase: Option<(&str, &str)>,
    tire_radius: Option<&str>,
    point: &str,
    pinned: &[&str],
) -> StudyOptions {
    StudyOptions {
        pinned: pinned.iter().map(|s| s.to_string()).collect(),
        wheelbase_points: wheelbase.map(|(a, b)| (a.into(), b.into())),
        speeds: SPEEDS.to_vec(),
        step_height: Y,
        step: StepOptions {
            grid: SampleGrid {
                t_end: 1.5,
                dt: 1e-3,
            },
            tire_radius: tire_radius.map(str::to_string),
            ..StepOptions::default()
        },
        kinematics: None,
        comfort: Some(ComfortStudy::new(
            point,
            &[RoadClass::A, RoadClass::C],
            Weighting::Wk,
        )),
    }
}

/// The mud bike's linearization about its equilibrium with the front tire's rotation pinned
/// (the rolling direction makes `K` singular), and its wheelbase between the tire centres.
pub fn mudbike_linearization<M: Model>(model: &M, p: &M::Params) -> (Linearization, f64) {
    let eq = find_equilibrium(model, p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    let lin = Linearization::at_equilibrium(model, p, &eq).expect("linearization");
    let wb = horizontal_distance(model, p, lin.q0.as_slice(), "front_tire", "rear_tire")
        .expect("wheelbase");
    (lin, wb)
}

/// The exact linear response of `lin` to the ideal road step of height `y` under the front
/// input at 0 and the rear one `wheelbase / v` later, on the grid `t_end`, `dt`.
pub fn ideal_step(
    lin: &Linearization,
    y: f64,
    wheelbase: f64,
    v: f64,
    t_end: f64,
    dt: f64,
) -> mbody::core::TimeHistory {
    let step = Profile::Step {
        height: y,
        time: 0.0,
    };
    let road = RoadInput::front_rear(&step, wheelbase, v).expect("road");
    let options = ResponseOptions {
        grid: SampleGrid { t_end, dt },
        ..Default::default()
    };
    linear_response(lin, &road, None, &options).expect("response")
}

/// The assignment's reference numbers of the mud bike (specs/mudbike.md), six significant
/// digits: the equilibrium of the coordinates it gives, the nonzero eigenvalues of `K` (SI),
/// the natural frequencies (Hz) above the rolling mode's zero, the wheelbase (m).
pub mod mudbike_spec {
    pub const EQUILIBRIUM: [(&str, f64); 9] = [
        ("x_f", 0.434572),
        ("y_f", 0.457254),
        ("th_f", 0.0644581),
        ("s", 0.495762),
        ("beta", 0.538483),
        ("th_B", -3.399378),
        ("th_tB", -3.399378),
        ("y_tF", 0.244049),
        ("y_tB", 0.244574),
    ];
    pub const STIFFNESS_EIGENVALUES: [f64; 10] = [
        636.39, 2363.85, 3554.27, 3788.05, 42394.8, 46786.6, 73560.1, 129615.0, 211944.0, 256160.0,
    ];
    pub const FREQUENCIES_HZ: [f64; 10] = [
        2.99839, 4.14311, 14.2357, 15.7985, 19.8411, 32.2352, 32.5619, 41.2063, 72.0986, 77.9561,
    ];
    pub const WHEELBASE: f64 = 0.849845;
}

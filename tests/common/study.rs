//! Study fixtures shared by the tests: the options of the zoo's studies and the mud bike's
//! linearization about its pinned equilibrium.

use mbody::core::{
    EquilibriumOptions, Linearization, Model, RoadClass, SampleGrid, Weighting, find_equilibrium,
    horizontal_distance,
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

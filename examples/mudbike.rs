//! The mud bike end to end: `cargo run --release --example mudbike [-- --help]`.
//!
//! Parts 1–3 of the Engineering Dynamics assignment on the model of `models/mudbike.mbd`:
//! structure, energies and equations; equilibrium with the front tire's rotation pinned,
//! stiffness and stability; mass matrix, undamped and damped modes; the responses to a 0.1 m
//! step at 1, 5 and 10 m/s with the rear wheel lagging (exact linear, and the nonlinear model
//! with the enveloped step); the rider's ISO 2631-1 ride comfort on ISO 8608 roads of classes A
//! to D at the same speeds. Prints a summary (or JSON with `--json`) and writes an HTML report
//! with SVG and PNG figures and the step histories as CSV to `target/mudbike/`.
//! All the work is in [`mbody::study`]; this file only names the model and its choices.

use std::process::ExitCode;

use mbody::core::{CoordinateRange, DistanceLimit, RoadClass, WarningLimits, Weighting};
use mbody::study::{ComfortStudy, StepOptions, StudyOptions, cli};

mbody::model!("models/mudbike.mbd");

/// The step responses (specs/mudbike.md, "The step in the nonlinear model"): the enveloped step
/// of the tire radius `r_tire`, and the limits beyond which the nonlinear model means nothing:
/// lift-off, a contact deflection beyond 0.05 m, a tire ring further than the 0.1 m between
/// ring and rim (r_tire − r_wheel) from its rim's centre, a frame pitch beyond ±0.5 rad.
fn step_options() -> StepOptions {
    let ring = |side: &str| DistanceLimit {
        a: format!("{side}_rim"),
        b: format!("{side}_tire"),
        max: 0.1,
    };
    StepOptions {
        tire_radius: Some("r_tire".into()),
        limits: WarningLimits {
            distances: vec![ring("front"), ring("rear")],
            ranges: vec![CoordinateRange {
                coordinate: "th_f".into(),
                min: -0.5,
                max: 0.5,
            }],
            ..WarningLimits::default()
        },
        ..StepOptions::default()
    }
}

fn main() -> ExitCode {
    let defaults = cli::Defaults {
        program: "mudbike".into(),
        out_dir: "target/mudbike".into(),
        options: StudyOptions {
            // The rolling mode makes K singular: pin the front tire's rotation (spec).
            pinned: vec!["th_tF".into()],
            wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
            speeds: vec![1.0, 5.0, 10.0],
            step_height: 0.1,
            step: step_options(),
            // The rider's ride comfort on good to poor roads at the step speeds.
            comfort: Some(ComfortStudy::new(
                "rider",
                &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D],
                Weighting::Wk,
            )),
        },
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = cli::main(
        &MudBike,
        &defaults,
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code.clamp(0, 255) as u8)
}

//! The whole study of the README's quarter car: `cargo run --release --example quarter_car`.
use std::process::ExitCode;

use mbody::cli;
use mbody::core::{RoadClass, Weighting};
use mbody::study::{ComfortStudy, StepOptions, StudyOptions};

mbody::model!("models/quarter_car.mbd");

fn main() -> ExitCode {
    let options = StudyOptions {
        speeds: vec![5.0, 20.0], // the step cases (m/s)
        step_height: 0.05,       // m
        // The tire radius parameter: the step as the tire envelopes it, and the nonlinear run.
        step: StepOptions {
            tire_radius: Some("r".into()),
            ..StepOptions::default()
        },
        // The ISO 2631-1 ride comfort of a point of the model on ISO 8608 roads.
        comfort: Some(ComfortStudy::new(
            "chassis",
            &[RoadClass::A, RoadClass::B, RoadClass::C],
            Weighting::Wk,
        )),
        ..StudyOptions::default()
    };
    let defaults = cli::Defaults {
        program: "quarter_car".into(),
        out_dir: "target/quarter_car".into(),
        options,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = cli::main(
        &QuarterCar,
        &defaults,
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code.clamp(0, 255) as u8)
}

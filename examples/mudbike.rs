//! The mud bike end to end: `cargo run --release --example mudbike [-- --help]`.
//!
//! Parts 1–3 of the Engineering Dynamics assignment on the model of `models/mudbike.mbd`:
//! structure, energies and equations; equilibrium with the front tire's rotation pinned,
//! stiffness and stability; mass matrix, undamped and damped modes. Prints a summary (or JSON
//! with `--json`) and writes an HTML report with SVG and PNG figures to `target/mudbike/`.
//! All the work is in [`mbody::study`]; this file only names the model and its choices.

use std::process::ExitCode;

use mbody::study::{StudyOptions, cli};

mbody::model!("models/mudbike.mbd");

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

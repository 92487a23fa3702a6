//! A second model on the explorer page: `cargo run --release --example pendulum_serve [-- --port N]`.
//!
//! The compound pendulum of the closed-form tests (`tests/closed_form.rs`). Nothing in
//! [`mbody::serve`] knows either model: this file is the one line of serving it needs, plus the
//! model and its (empty) study choices.

use std::process::ExitCode;

use mbody::study::StudyOptions;

mbody::model!("models/pendulum.mbd");

fn main() -> ExitCode {
    // No pinned coordinates, no step cases: the pendulum has no inputs.
    let study = StudyOptions {
        pinned: Vec::new(),
        wheelbase_points: None,
        speeds: Vec::new(),
        step_height: 0.0,
        ..StudyOptions::default()
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = mbody::serve::main(
        &Pendulum,
        &study,
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code.clamp(0, 255) as u8)
}

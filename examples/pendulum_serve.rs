//! A second model on the explorer page: `cargo run --release --example pendulum_serve [-- --port N]`.
//!
//! The compound pendulum of the closed-form tests (`tests/closed_form.rs`). Nothing in
//! [`mbody::serve`] knows either model: this file is the one line of serving it needs, plus the
//! model and its (empty) study choices.

use std::process::ExitCode;

use mbody::study::StudyOptions;

mbody::model!(
    "model Pendulum \"a compound pendulum: a bar pinned at a point above its centre\"
param m = 3 kg \"mass\"
param r_g = 0.2 m \"radius of gyration about the centre\"
param l = 0.5 m \"pivot to centre of mass\"
param g = 9.81 m/s^2
coord th = 0.3 rad \"angle from the downward vertical\"
gravity g
body bar {
  mass m
  inertia m * r_g^2
  point pivot = [0, l]
  pose pin([0, l], [0, 0])
  angle th
}
draw line bar.pivot, bar
"
);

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

//! A Horst-link full-suspension bike end to end: `cargo run --release --example
//! full_suspension [-- --help]`.
//!
//! The four-bar rear suspension of `models/horst_link.mbd` on a kinematic bench (the frame
//! held at its static attitude, the chainstay moved through 140 mm of wheel travel): axle
//! path, leverage and motion ratio, wheel rate, anti-squat, chain growth and pedal kickback in
//! the 32/51 and 32/10 gears; the equilibrium with the joint forces of the closed loop; the
//! undamped and damped modes; the responses to a 0.05 m step at 1, 5 and 10 m/s with the rear
//! wheel lagging; the rider's ISO 2631-1 ride comfort on ISO 8608 roads of classes A to D.
//! Prints a summary (or JSON with `--json`) and writes an HTML report with SVG and PNG figures
//! to `target/full_suspension/`; `serve` starts the model's page. The command line is the mud
//! bike's ([`mbody::cli`]); `examples/support/full_suspension_study.rs` holds the choices.

use std::process::ExitCode;

use mbody::cli;
use mbody::core::Model;

#[path = "support/full_suspension_study.rs"]
mod full_suspension_study;

mbody::model!("models/horst_link.mbd");

fn main() -> ExitCode {
    let defaults = cli::Defaults {
        program: "full_suspension".into(),
        out_dir: "target/full_suspension".into(),
        options: full_suspension_study::options(HorstLink.info()),
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = cli::main(
        &HorstLink,
        &defaults,
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code.clamp(0, 255) as u8)
}

//! The mud bike end to end: `cargo run --release --example mudbike [-- --help]`.
//!
//! Parts 1–3 of the Engineering Dynamics assignment on the model of `models/mudbike.mbd`:
//! structure, energies and equations; equilibrium with the front tire's rotation pinned,
//! stiffness and stability; mass matrix, undamped and damped modes; the responses to a 0.1 m
//! step at 1, 5 and 10 m/s with the rear wheel lagging (exact linear, and the nonlinear model
//! with the enveloped step); the rider's ISO 2631-1 ride comfort on ISO 8608 roads of classes A
//! to D at the same speeds. Prints a summary (or JSON with `--json`) and writes an HTML report
//! with SVG and PNG figures and the step histories as CSV to `target/mudbike/`.
//! All the work is in [`mbody::study`]; this file names the model, and
//! `examples/support/mudbike_study.rs` its choices.
//!
//! `-- optimize [--help]` minimizes the rider's `a_w` over the suspension damping subject to a
//! bound on the RMS tire deflection (`examples/support/mudbike_optimize.rs`). `-- sweep
//! --vary NAME=LO:HI[:N]... [--help]` runs a design of cases on every core and `-- sensitivity
//! [--json]` the exact derivatives by every parameter, the commands of `mbody sweep` and
//! `mbody sensitivity` on the generated model ([`mbody::cli::studies`]).

use std::process::ExitCode;

use mbody::cli;

#[path = "support/mudbike_optimize.rs"]
mod mudbike_optimize;
#[path = "support/mudbike_study.rs"]
mod mudbike_study;

mbody::model!("models/mudbike.mbd");

/// The model file that `model!` compiled: its SHA-256 names the model in a sweep's tables.
const MODEL_TEXT: &str = include_str!("../models/mudbike.mbd");

fn main() -> ExitCode {
    let defaults = cli::Defaults {
        program: "mudbike".into(),
        out_dir: "target/mudbike".into(),
        options: mudbike_study::options(),
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(code) = cli::studies(
        &MudBike,
        MODEL_TEXT,
        "mudbike",
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    ) {
        return ExitCode::from(code.clamp(0, 255) as u8);
    }
    if args.first().map(String::as_str) == Some("optimize") {
        let code = mudbike_optimize::main(
            &MudBike,
            &args[1..],
            &mut std::io::stdout(),
            &mut std::io::stderr(),
        );
        return ExitCode::from(code.clamp(0, 255) as u8);
    }
    let code = cli::main(
        &MudBike,
        &defaults,
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    if matches!(args.first().map(String::as_str), Some("--help" | "-h")) {
        println!(
            "mudbike optimize [--vary NAME=LO:HI]... minimizes the rider's a_w over the damping \
             (optimize --help tells more)\n\
             mudbike sweep --vary NAME[=LO:HI[:N]]... runs a design of cases on every core, CSV, \
             JSON or Parquet (sweep --help tells more)\n\
             mudbike sensitivity [--json] prints the exact derivatives of the equilibrium, the \
             frequencies and the poles by every parameter (sensitivity --help tells more)"
        );
    }
    ExitCode::from(code.clamp(0, 255) as u8)
}

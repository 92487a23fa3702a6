//! The 2002 paper's two bicycles end to end: `cargo run --release --example
//! bicycle_suspension [-- --help]`.
//!
//! Waechter, Riess and Zacharias (2002) compare the Ostrad Adagio recumbent
//! (`models/ostrad_adagio.mbd`) and the Radical city bicycle (`models/radical.mbd`). For each:
//! the static wheel loads, spring deflections, motion ratios and wheel rates beside Table 3;
//! the section 3.4.1 estimates with the paper's `k i` and the physical `k i²`; the undamped
//! modes beside Table 4; and the rides over the paper's four surfaces at its speeds: the
//! saddle's ISO 2631-1 `Wk` and the handlebar's ISO 5349-1 `Wh` weighted accelerations, their
//! spectra, the wheel load variation and the lift-off time, from the linear and the nonlinear
//! model on the same road, with the frequency-domain `a_w` beside them. Prints a summary (or
//! JSON with `--json`) and writes an HTML report with SVG figures to
//! `target/bicycle_suspension/`; `serve --bike NAME` starts one bicycle's page. The work is in
//! `examples/support/bicycle_*.rs`.

use std::process::ExitCode;

#[path = "support/bicycle_cli.rs"]
mod bicycle_cli;
#[path = "support/bicycle_paper.rs"]
mod bicycle_paper;
#[path = "support/bicycle_report.rs"]
mod bicycle_report;
#[path = "support/bicycle_ride.rs"]
mod bicycle_ride;
#[path = "support/bicycle_study.rs"]
mod bicycle_study;

mbody::model!("models/ostrad_adagio.mbd");
mbody::model!("models/radical.mbd");

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = bicycle_cli::main(
        &OstradAdagio,
        &Radical,
        &args,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code.clamp(0, 255) as u8)
}

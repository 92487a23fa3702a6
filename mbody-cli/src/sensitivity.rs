//! `mbody sensitivity FILE [--set NAME=VALUE]... [--pin NAME]... [--json]`: the exact first
//! derivatives, with respect to every parameter, of the static equilibrium, the undamped natural
//! frequencies, the exact damped poles and, with closed loops, the joints' multipliers of a model
//! file. The command is [`mbody::cli::sensitivity`], run here on the model evaluated from the
//! file (which has the compiler's parameter derivatives), as the examples run it on their
//! generated models (`mudbike sensitivity …`).

use crate::args::{Parsed, Usage, rest};
use crate::exit::{Code, Stdout};
use crate::report::{code, load};
use mbody::cli::args::Form;
use mbody::cli::sensitivity::{self, Options};

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str =
    "exact derivatives of the equilibrium, frequencies and damped poles by every parameter";

/// `mbody sensitivity --help`.
pub fn help() -> String {
    sensitivity::help("mbody sensitivity", Form::File)
}

/// Reads the arguments after `sensitivity`.
pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
    let usage = sensitivity::usage("mbody sensitivity", Form::File);
    let args = rest(parser, "sensitivity", &usage)?;
    Options::parse(&args, Form::File).map_err(|m| Usage::new("sensitivity", usage, m))
}

/// Runs the derivatives of the model file and prints them.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let file = options
        .file()
        .expect("a model file, which Form::File requires");
    let model = match load(file, "sensitivity") {
        Ok(m) => m,
        Err(c) => return c,
    };
    code(sensitivity::run(
        &model,
        "mbody sensitivity",
        options,
        out,
        &mut std::io::stderr(),
    ))
}

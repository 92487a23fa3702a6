//! `mbody sweep FILE --vary NAME[=LO:HI[:N]]... [OPTIONS]`: a design of cases over parameters of a
//! model file, every case through the modal analyses on all cores, as one CSV table (and JSON);
//! `--shard I/N` runs one of `N` contiguous slices of the design, `--resume` the cases a table
//! does not hold yet, `mbody sweep --merge` joins the shards' tables.
//!
//! The command is [`mbody::cli::sweep`], which the examples run on their generated models
//! (`mudbike sweep …`): its options, its run on any model, its tables and their merge. This
//! module reads the model file, evaluates it, and hands the file's bytes over for the SHA-256
//! that a table's sidecar records.

use crate::args::{Parsed, Usage, rest};
use crate::exit::{Code, Stdout, error_line};
use crate::report::{code, load};
use mbody::cli::args::Form;
use mbody::cli::sweep::{self, Options};

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str =
    "a design of cases over parameters, all cores, CSV and JSON; shards, resume, merge";

/// `mbody sweep --help`.
pub fn help() -> String {
    sweep::help("mbody sweep", Form::File)
}

/// Reads the arguments after `sweep`.
pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
    let usage = sweep::usage("mbody sweep", Form::File);
    let args = rest(parser, "sweep", &usage)?;
    Options::parse(&args, Form::File).map_err(|m| Usage::new("sweep", usage, m))
}

/// Runs the sweep of the model file, or the merge.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let mut err = std::io::stderr();
    match options {
        Options::Run(r) => {
            let file = r.file().expect("a model file, which Form::File requires");
            let model = match load(file, "sweep") {
                Ok(m) => m,
                Err(c) => return c,
            };
            let text = match std::fs::read(file) {
                Ok(t) => t,
                Err(e) => {
                    error_line(&format!(
                        "mbody sweep: cannot read `{}`: {e}",
                        file.display()
                    ));
                    return Code::Usage;
                }
            };
            code(sweep::run_design(
                &model,
                &text,
                "mbody sweep",
                r,
                out,
                &mut err,
            ))
        }
        Options::Merge { files, out: to } => code(sweep::merge(
            files,
            to.as_deref(),
            "mbody sweep",
            out,
            &mut err,
        )),
    }
}

//! `mbody optimize FILE.mbd --vary NAME[=LO:HI]... --comfort POINT [...]`: the parameters,
//! within their bounds, that minimize the ISO 2631-1 `a_w` of a point on an ISO 8608 road
//! subject to a bound on the contacts' RMS deflection, on the model evaluated from the file
//! (which has the compiler's parameter derivatives). The command line, the output and the exit
//! codes are [`mbody::cli::optimize`]'s, the one the mud bike example runs on its generated
//! model; a model file has no defaults, so `--vary` and `--comfort` are needed (and
//! `--wheelbase` for a model of two inputs).

use crate::args::{Parsed, Usage, rest};
use crate::exit::{Code, Stdout, error_line};
use crate::report::{code, load};
use mbody::cli::optimize::{Defaults, main};
use std::path::PathBuf;

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str =
    "the parameters that minimize a point's a_w on a road, with a tire deflection bound";

const USAGE: &str = "mbody optimize FILE.mbd --vary NAME[=LO:HI]... --comfort POINT [OPTIONS]";

const PROGRAM: &str = "mbody optimize FILE.mbd";

/// `mbody optimize --help`.
pub const HELP: &str = "\
Minimizes the ISO 2631-1 weighted RMS acceleration a_w of a point of a model file on an ISO 8608
road over the chosen parameters within their bounds, subject to a bound on the contacts' RMS
deflection, by SLSQP on exact gradients (models with closed loops too). `mbody optimize FILE.mbd
--help` lists the options with the file's model in view; they are:

usage: mbody optimize FILE.mbd --vary NAME[=LO:HI]... --comfort POINT [--road C] [--speed V]
       [--wheelbase FRONT,REAR] [--pin NAME]... [--max-tire-deflection M | --no-bound]
       [--contact NAME]... [--set NAME=VALUE]... [--panels N] [--order N]
       [--max-evaluations N] [--json]

  --vary NAME=LO:HI        a design variable and its bounds (SI), repeatable; NAME alone takes
                           the range the model declares
  --comfort POINT          the point whose vertical a_w is minimized (body.point)
  --road C, --speed V      ISO 8608 road class A to E (default C) and speed in m/s (default 5)
  --wheelbase FRONT,REAR   the points whose horizontal distance delays the second input
                           (needed by a model of two inputs)
  --pin NAME               hold a coordinate (a rolling wheel's angle), repeatable
  --max-tire-deflection M  bound every contact's RMS deflection (m); default no bound
  --no-bound               no deflection bound
  --contact NAME           bound this contact only, repeatable
  --set NAME=VALUE         set a parameter (SI); the start is the parameters' values
  --panels N, --order N    Gauss-Legendre panels per band piece and nodes per panel (4, 8)
  --max-evaluations N      most evaluations of the model (default 200)
  --json                   one JSON object
  -h, --help               this text

exit codes:
  0  done
  1  the model has errors, or an analysis failed on the way
  2  the command line is wrong (an unknown option, parameter, point or contact, bounds outside
     a declared range, no --vary or --comfort), the problem has no answer (an infeasible bound,
     gradients that cannot be computed such as a free rolling direction not pinned), or the
     file cannot be read";

/// The options of one `mbody optimize`: the file and the rest for [`mbody::cli::optimize`].
#[derive(Debug)]
pub struct Options {
    file: PathBuf,
    args: Vec<String>,
}

impl Options {
    /// Reads the arguments after `optimize`: the first that is no option (nor an option's
    /// value) is the file.
    pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
        let wrong = |m: String| Usage::new("optimize", USAGE, m);
        let all = rest(parser, "optimize", USAGE)?;
        let flags = ["--json", "--no-bound", "--help", "-h"];
        let (mut file, mut args) = (None, Vec::new());
        let mut it = all.into_iter();
        while let Some(a) = it.next() {
            if a == "-h" || a == "--help" {
                if file.is_none() {
                    return Ok(Parsed::Help);
                }
                args.push(a);
            } else if a.starts_with('-') {
                let flag = flags.contains(&a.as_str());
                args.push(a);
                if !flag && let Some(v) = it.next() {
                    args.push(v);
                }
            } else if file.is_none() {
                file = Some(PathBuf::from(a));
            } else {
                return Err(wrong(format!(
                    "`{a}`: one model file at a time (an option's value follows its option)"
                )));
            }
        }
        let file = file.ok_or_else(|| wrong("no model file given: name a `.mbd` file".into()))?;
        Ok(Parsed::Run(Options { file, args }))
    }
}

/// Runs the optimization of the file.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let model = match load(&options.file, "optimize") {
        Ok(m) => m,
        Err(c) => return c,
    };
    let defaults = Defaults::none(PROGRAM);
    let (mut text, mut errors) = (Vec::new(), Vec::new());
    let c = main(&model, &defaults, &options.args, &mut text, &mut errors);
    if !errors.is_empty() {
        let message = String::from_utf8_lossy(&errors);
        let message = message.trim_end().trim_start_matches("error: ");
        error_line(&format!("mbody optimize: {message}"));
    }
    code(c).max(out.emit(&String::from_utf8_lossy(&text)))
}

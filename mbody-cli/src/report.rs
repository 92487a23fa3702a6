//! `mbody report FILE [OPTIONS]`: the whole study of a model file, run on the model evaluated
//! from the file's text, with the options and outputs of the examples' command line
//! ([`mbody::cli::report`]): structure and energies, equilibrium, stiffness and stability,
//! undamped and damped modes, step responses, ride comfort where a point is named; an HTML
//! report with SVG and PNG figures and the step histories as CSV; a summary or one JSON object.
//!
//! A model file fixes none of the study's choices that an example fixes in Rust, so they are
//! options with the defaults of [`defaults`]: no pinned coordinate, no wheelbase, no tire radius
//! (no enveloped step, no nonlinear run), no comfort study. `--set` values are SI.

use crate::diagnostics;
use crate::exit::{Code, Stdout, error_line};
use crate::input;
use mbody::cli::Defaults;
use mbody::study::{StepOptions, StudyOptions};
use mbody_core::{Model, ModelInfo, validate_parameters};
use std::path::{Path, PathBuf};

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str = "the whole study of a model file: an HTML report, a summary or JSON";

/// `mbody report --help` (the study's options follow it, with the model's parameters, once the
/// file is read: `mbody report FILE --help`).
pub const HELP: &str = "\
Runs the whole study of a model file: structure and energies, equilibrium, stiffness and
stability, undamped and damped modes, step responses (and the nonlinear run with
--tire-radius), ride comfort (with --comfort); writes an HTML report with its figures (SVG
and PNG) and the step histories (CSV), and prints a summary or, with --json, one JSON object.

usage: mbody report FILE.mbd [OPTIONS]

`mbody report FILE.mbd --help` lists the options with that model's parameters. Defaults for a
model file: steps of 0.05 m at 1, 5 and 10 m/s over 3 s at 1 ms, no pinned coordinate, no
wheelbase, no tire radius, no comfort study, output in FILE-report/ in the current
directory. --set values are SI (metres, kilograms, seconds, radians, newtons), whatever unit
the model file writes a parameter in.

exit codes:
  0  done (an unstable model is reported as unstable)
  1  the model has errors (shown as `mbody check` shows them), or an analysis or the writing
     of the report failed
  2  the command line is wrong (an unknown option, parameter, point or coordinate, a value
     that is not a number, parameters that describe no physical model), or the file cannot be
     read as model text";

/// The options of one `mbody report`: the file and the study's command line after it.
#[derive(Debug)]
pub struct Options {
    /// The model file.
    file: PathBuf,
    /// The arguments after the file, for [`mbody::cli::report`].
    args: Vec<String>,
}

const USAGE: &str = "mbody report FILE.mbd [OPTIONS]";

impl Options {
    /// Reads the arguments after `report`.
    pub fn parse(
        parser: &mut lexopt::Parser,
    ) -> Result<crate::args::Parsed<Options>, crate::args::Usage> {
        let mut args = crate::args::rest(parser, "report", USAGE)?;
        match args.first().map(String::as_str) {
            None => Err(crate::args::Usage::new(
                "report",
                USAGE,
                "no model file given: name a `.mbd` file first",
            )),
            Some("-h" | "--help") => Ok(crate::args::Parsed::Help),
            Some(a) if a.starts_with('-') => Err(crate::args::Usage::new(
                "report",
                USAGE,
                format!(
                    "`{a}` before the model file: the file comes first, `mbody report FILE.mbd {a} …`"
                ),
            )),
            Some(_) => {
                let file = PathBuf::from(args.remove(0));
                Ok(crate::args::Parsed::Run(Options { file, args }))
            }
        }
    }
}

/// The study options of a model file (see the module docs).
pub fn defaults(file: &Path) -> Defaults {
    let stem = file
        .file_stem()
        .map_or("model".into(), |s| s.to_string_lossy().into_owned());
    Defaults {
        program: format!("mbody report {}", file.display()),
        out_dir: PathBuf::from(format!("{stem}-report")),
        options: StudyOptions {
            pinned: Vec::new(),
            wheelbase_points: None,
            speeds: vec![1.0, 5.0, 10.0],
            step_height: 0.05,
            step: StepOptions::default(),
            kinematics: None,
            comfort: None,
        },
    }
}

/// Compiles the model file at `path` to the evaluated model: diagnostics and [`Code::Failed`]
/// where it has errors, [`Code::Usage`] where it cannot be read. `subcommand` names the
/// messages.
pub fn load(path: &Path, subcommand: &str) -> Result<mbody_compiler::EvaluatedModel, Code> {
    let file = path.to_string_lossy();
    let text = input::read(path).map_err(|e| {
        error_line(&format!("mbody {subcommand}: {e}"));
        Code::Usage
    })?;
    match mbody_compiler::EvaluatedModel::compile_in(&text, input::directory(path)) {
        Ok(m) => Ok(m.with_source(&file)),
        Err(errors) => {
            error_line(&diagnostics::human(&file, &text, &errors));
            Err(Code::Failed)
        }
    }
}

/// The model's parameters with the `--set` values applied and checked as a physical model's,
/// or what is wrong with them (the message a usage error shows).
pub fn parameters(
    model: &mbody_compiler::EvaluatedModel,
    set: &[(String, f64)],
) -> Result<<mbody_compiler::EvaluatedModel as Model>::Params, String> {
    let mut p = model.params();
    mbody::cli::apply_sets(&mut p, set)?;
    validate_parameters(model, &p).map_err(|e| format!("--set: {e}"))?;
    Ok(p)
}

/// The indices of the `--pin` coordinates, in the order named, or the message for a name that
/// is no coordinate.
pub fn pins(info: &ModelInfo, names: &[String]) -> Result<Vec<usize>, String> {
    names
        .iter()
        .map(|name| {
            info.coordinate_index(name).ok_or_else(|| {
                format!(
                    "--pin: no coordinate is named `{name}`; the coordinates are {}",
                    info.coordinate_names().join(", ")
                )
            })
        })
        .collect()
}

/// The exit code of the examples' command line.
pub fn code(c: i32) -> Code {
    match c {
        0 => Code::Ok,
        2 => Code::Usage,
        _ => Code::Failed,
    }
}

/// Runs the study of the file.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let path = &options.file;
    let model = match load(path, "report") {
        Ok(m) => m,
        Err(c) => return c,
    };
    let (mut text, mut errors) = (Vec::new(), Vec::new());
    let c = mbody::cli::report(
        &model,
        &defaults(path),
        &options.args,
        &mut text,
        &mut errors,
    );
    if !errors.is_empty() {
        error_line(String::from_utf8_lossy(&errors).trim_end());
    }
    code(c).max(out.emit(&String::from_utf8_lossy(&text)))
}

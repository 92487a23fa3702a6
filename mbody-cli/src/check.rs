//! `mbody check FILE...`: each model file through the compiler's parse and check, the stages the
//! build runs before it writes code. A clean file gets one line (model, degrees of freedom,
//! inputs, parameters) on standard output; a file with errors gets them on standard error as the
//! build prints them, or as JSON lines on standard output (`--message-format json`).

use crate::args::{Parsed, Usage, lexopt_error};
use crate::diagnostics;
use crate::exit::{Code, Stdout, error_line};
use crate::input;
use mbody_core::Model;
use std::path::{Path, PathBuf};

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str = "check model files: their errors located as the build prints them";

const USAGE: &str = "mbody check [--message-format human|json] FILE.mbd...";

/// `mbody check --help`.
pub const HELP: &str = "\
Checks model files as the build does (syntax, names, units, structure, the equations of
motion), without compiling Rust.

usage: mbody check [--message-format human|json] FILE.mbd...

options:
  --message-format human   (the default) errors on standard error, each as the build prints
                           it: `error: FILE:LINE:COLUMN: message`, the line, a caret under the
                           offending text and a hint where there is one; the first 50 per file.
                           A valid model gets one line on standard output: its name, degrees of
                           freedom and coordinates, inputs and parameters.
  --message-format json    one JSON object per line on standard output for each error: file,
                           line, column, end_line, end_column (1-based; columns count characters;
                           the end is just past the span), severity, message, hints (an array)
                           and rendered (the human text). A valid model writes nothing there.
  -h, --help               this text

exit codes:
  0  every file is a valid model
  1  a model has errors
  2  the command line is wrong, or a file cannot be read as model text (missing, a directory,
     binary, not UTF-8, larger than 4 MiB); the other files are still checked";

/// How errors are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Human,
    Json,
}

/// The options of one `mbody check`.
#[derive(Debug)]
pub struct Options {
    format: Format,
    files: Vec<PathBuf>,
}

impl Options {
    /// Reads the options after `check`.
    pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
        use lexopt::Arg::{Long, Short, Value};
        let wrong = |e| lexopt_error("check", USAGE, e);
        let mut format = Format::Human;
        let mut files = Vec::new();
        while let Some(arg) = parser.next().map_err(wrong)? {
            match arg {
                Short('h') | Long("help") => return Ok(Parsed::Help),
                Long("message-format") => {
                    let value = parser.value().map_err(wrong)?;
                    format = match value.to_str() {
                        Some("human") => Format::Human,
                        Some("json") => Format::Json,
                        _ => {
                            return Err(Usage::new(
                                "check",
                                USAGE,
                                format!(
                                    "unknown message format `{}`: use `human` or `json`",
                                    value.to_string_lossy()
                                ),
                            ));
                        }
                    };
                }
                Value(file) => files.push(PathBuf::from(file)),
                other => return Err(wrong(other.unexpected())),
            }
        }
        if files.is_empty() {
            return Err(Usage::new(
                "check",
                USAGE,
                "no model file given: name one or more `.mbd` files",
            ));
        }
        Ok(Parsed::Run(Options { format, files }))
    }
}

/// Checks every file; the code is the worst of any file's.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let mut code = Code::Ok;
    for path in &options.files {
        let file = path.to_string_lossy();
        let file_code = match input::read(path) {
            Err(e) => {
                error_line(&format!("mbody check: {e}"));
                Code::Usage
            }
            Ok(text) => check_text(&file, input::directory(path), &text, options.format, out),
        };
        code = code.max(file_code);
    }
    code
}

/// Checks the model `text` of `file`, whose tables' files are read from `dir`.
fn check_text(file: &str, dir: &Path, text: &str, format: Format, out: &mut Stdout) -> Code {
    let checked =
        mbody_compiler::parse_in(text, dir).and_then(|syntax| mbody_compiler::check(text, &syntax));
    match checked {
        Ok(model) => {
            for far in model.far_assembly_moves() {
                error_line(&far_move(file, text, &far));
            }
            let line = summary(file, &model.evaluated());
            match format {
                Format::Human => out.emit(&format!("{line}\n")),
                Format::Json => {
                    error_line(&line);
                    Code::Ok
                }
            }
        }
        Err(errors) => match format {
            Format::Human => {
                error_line(&diagnostics::human(file, text, &errors));
                Code::Failed
            }
            Format::Json => {
                let lines: String = errors
                    .iter()
                    .map(|d| diagnostics::json(file, text, d) + "\n")
                    .collect();
                out.emit(&lines).max(Code::Failed)
            }
        },
    }
}

/// The warning for a coordinate the loops' assembly moved far from its written value, located
/// at the coordinate's declaration.
pub fn far_move(file: &str, text: &str, far: &mbody_compiler::FarMove) -> String {
    let (line, col) = mbody_compiler::line_col(text, far.span.start);
    let degrees = if far.unit == "rad" {
        format!(" ({:.0}°)", (far.assembled - far.written).to_degrees())
    } else {
        String::new()
    };
    format!(
        "warning: {file}:{line}:{col}: closing the loops moved `{}` from {:.4} to {:.4} {}{degrees}; \
         if that is not the configuration meant, mark the coordinates that must keep their \
         written values `held` (the frame's attitude, say) or write the coordinates nearer to \
         closing the loops (the assembly changes all coordinates that are not held by the least \
         amount, the frame's too)",
        far.name, far.written, far.assembled, far.unit
    )
}

/// `FILE: ok, model NAME, N degrees of freedom (q1, q2, …), M inputs, P parameters`. A tree's
/// coordinates are minimal (every body's pose is a function of them), so its degrees of freedom
/// are its coordinates; closed loops take away their independent equations.
fn summary(file: &str, model: &mbody_compiler::EvaluatedModel) -> String {
    let info = model.info();
    let names = |vars: &[mbody_core::Symbol]| -> String {
        vars.iter()
            .map(|v| v.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let count =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let inputs = &info.inputs;
    let coordinates = if info.loops.is_empty() {
        names(&info.coordinates)
    } else {
        format!(
            "{}: {}, less {} independent loop equations",
            count(info.coordinates.len(), "coordinate", "coordinates"),
            names(&info.coordinates),
            info.independent_constraints
        )
    };
    format!(
        "{file}: ok, model {}, {} ({}), {}{}, {}",
        info.name,
        count(info.mobility(), "degree of freedom", "degrees of freedom"),
        coordinates,
        count(inputs.len(), "input", "inputs"),
        if inputs.is_empty() {
            String::new()
        } else {
            format!(" ({})", names(inputs))
        },
        count(info.params.len(), "parameter", "parameters"),
    )
}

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
use mbody::study::{KinematicOptions, ShockSpring, StepOptions, StudyOptions};
use mbody_core::kinematics::Travel;
use mbody_core::{Model, validate_parameters};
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

--kinematics frame=BODY,driver=COORDINATE,travel=FROM:TO:POSITIONS,axle=POINT,shock=EYE:EYE,
             rate=PARAMETER,free-length=PARAMETER
    the suspension's kinematic sweep about the equilibrium: BODY held as the bench's ground,
    COORDINATE driven from FROM to TO (SI) in POSITIONS positions, the axle's path and wheel
    travel, the shock's length between its eyes, motion and leverage ratios and the wheel
    rate of its coil (rate N/m, free length m: parameters of the model); the drivetrain's
    curves (anti-squat, chain growth) are for a study written in Rust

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
    /// The arguments after the file but `--kinematics`, for [`mbody::cli::report`].
    args: Vec<String>,
    /// The suspension's kinematic sweep of `--kinematics`.
    kinematics: Option<KinematicOptions>,
}

/// The form of `--kinematics`, for its messages.
const KINEMATICS_FORM: &str = "frame=BODY,driver=COORDINATE,travel=FROM:TO:POSITIONS,\
axle=POINT,shock=EYE:EYE,rate=PARAMETER,free-length=PARAMETER";

/// The keys of `--kinematics`, in the order of [`KINEMATICS_FORM`].
const KINEMATICS_KEYS: [&str; 7] = [
    "frame",
    "driver",
    "travel",
    "axle",
    "shock",
    "rate",
    "free-length",
];

/// The sweep of a `--kinematics` value (see [`HELP`]), or what is wrong with its form. The
/// names are checked against the model by the study, which says which ones it has.
pub fn kinematics(value: &str) -> Result<KinematicOptions, String> {
    let mut found: [Option<&str>; 7] = [None; 7];
    for part in value.split(',').map(str::trim) {
        let Some((key, v)) = part.split_once('=') else {
            return Err(format!(
                "--kinematics: `{part}` is no KEY=VALUE; the form is {KINEMATICS_FORM}"
            ));
        };
        let (key, v) = (key.trim(), v.trim());
        let Some(k) = KINEMATICS_KEYS.iter().position(|x| *x == key) else {
            return Err(format!(
                "--kinematics: unknown key `{key}`; the keys are {}",
                KINEMATICS_KEYS.join(", ")
            ));
        };
        if v.is_empty() {
            return Err(format!("--kinematics: `{key}` has no value"));
        }
        if found[k].replace(v).is_some() {
            return Err(format!("--kinematics: `{key}` is given twice"));
        }
    }
    let missing: Vec<&str> = KINEMATICS_KEYS
        .iter()
        .zip(&found)
        .filter(|(_, v)| v.is_none())
        .map(|(k, _)| *k)
        .collect();
    let [
        Some(frame),
        Some(driver),
        Some(travel),
        Some(axle),
        Some(shock),
        Some(rate),
        Some(free),
    ] = found
    else {
        return Err(format!(
            "--kinematics: {} missing; the form is {KINEMATICS_FORM}",
            missing.join(", ")
        ));
    };
    let t: Vec<&str> = travel.split(':').map(str::trim).collect();
    let number = |x: &str| x.parse::<f64>().ok().filter(|v| v.is_finite());
    let travel = match t.as_slice() {
        [from, to, positions] => match (number(from), number(to), positions.parse::<usize>()) {
            (Some(from), Some(to), Ok(positions)) => Travel {
                from,
                to,
                positions,
            },
            _ => {
                return Err(format!(
                    "--kinematics: travel needs FROM:TO:POSITIONS (the driver's first and last \
                     values, SI, and a whole number of positions), got `{travel}`"
                ));
            }
        },
        _ => {
            return Err(format!(
                "--kinematics: travel needs FROM:TO:POSITIONS, got `{travel}`"
            ));
        }
    };
    let eyes = match shock
        .split(':')
        .map(str::trim)
        .collect::<Vec<_>>()
        .as_slice()
    {
        [a, b] if !a.is_empty() && !b.is_empty() => (a.to_string(), b.to_string()),
        _ => {
            return Err(format!(
                "--kinematics: shock needs EYE:EYE (two point names), got `{shock}`"
            ));
        }
    };
    Ok(KinematicOptions {
        frame: frame.to_string(),
        driver: driver.to_string(),
        travel,
        axle: axle.to_string(),
        shock: ShockSpring {
            eyes,
            rate: rate.to_string(),
            free_length: free.to_string(),
        },
        chain: None,
    })
}

/// Takes `--kinematics VALUE` (or `--kinematics=VALUE`) out of `args`: its sweep, or what is
/// wrong (no value, given twice, a bad form).
fn take_kinematics(args: &mut Vec<String>) -> Result<Option<KinematicOptions>, String> {
    let mut out = None;
    let mut i = 0;
    while i < args.len() {
        let (flag, inline) = crate::args::split_flag(&args[i], &["--set"]);
        if flag != "--kinematics" {
            // A `--set NAME=VALUE` pair is one option: its value is no flag.
            i += if flag == "--set" { 2 } else { 1 };
            continue;
        }
        args.remove(i);
        let value = match inline {
            Some(v) => v,
            None if i < args.len() => args.remove(i),
            None => return Err(format!("--kinematics needs {KINEMATICS_FORM}")),
        };
        if out.replace(kinematics(&value)?).is_some() {
            return Err("--kinematics is given twice: one sweep per report".into());
        }
    }
    Ok(out)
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
                let kinematics = take_kinematics(&mut args)
                    .map_err(|m| crate::args::Usage::new("report", USAGE, m))?;
                Ok(crate::args::Parsed::Run(Options {
                    file,
                    args,
                    kinematics,
                }))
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
/// messages. The warnings of `mbody check` (a coordinate the loops' assembly moved far) go to
/// standard error, so that every subcommand that reads the file says them.
pub fn load(path: &Path, subcommand: &str) -> Result<mbody_compiler::EvaluatedModel, Code> {
    let file = path.to_string_lossy();
    let text = input::read(path).map_err(|e| {
        error_line(&format!("mbody {subcommand}: {e}"));
        Code::Usage
    })?;
    let checked = mbody_compiler::parse_in(&text, input::directory(path))
        .and_then(|syntax| mbody_compiler::check(&text, &syntax));
    match checked {
        Ok(checked) => {
            for far in checked.far_assembly_moves() {
                error_line(&crate::check::far_move(&file, &text, &far));
            }
            Ok(checked.evaluated().with_source(&file))
        }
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

/// The indices of the `--pin` coordinates ([`mbody::cli::args::pins`]).
pub use mbody::cli::args::pins;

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
    let mut defaults = defaults(path);
    defaults.options.kinematics = options.kinematics.clone();
    let c = mbody::cli::report(&model, &defaults, &options.args, &mut text, &mut errors);
    if !errors.is_empty() {
        error_line(String::from_utf8_lossy(&errors).trim_end());
    }
    code(c).max(out.emit(&String::from_utf8_lossy(&text)))
}

//! The command line of a study example: `[--speed V]... [--step H] [--t-end T] [--dt D]
//! [--set NAME=VALUE]... [--out DIR] [--json] [--help]` and the study choices that a model file
//! leaves open (`--pin`, `--wheelbase`, `--tire-radius`, `--comfort`, `--roads`,
//! `--max-distance`, `--range`: each replaces the example's choice), or `serve [--port N]` for
//! the model's web page ([`crate::serve::main`]).
//!
//! [`main`] parses the arguments, runs the [`Study`](crate::study::Study) (every analysis,
//! the step responses included: [`run`]), writes the report files and prints the summary
//! (or, with `--json`, one JSON object) to `out`; [`report`] is the same without `serve`, for a
//! program that has its own subcommands (`mbody report`). Parameter values of `--set` are SI. Errors go to `err`; the exit
//! code is 0 on success, 2 for a bad command line (an unknown option or parameter, a value that
//! is not a number, parameters that describe no physical model, such as a zero mass, checked by
//! [`validate_parameters`] as the page does: the message says what is valid) and 1 when the
//! analysis or writing fails. Nothing panics on bad input.
//!
//! The design studies are commands of their own, shared with the `mbody` command, which runs
//! them on a model file: [`sweep`] (a design of cases on all cores, CSV, JSON and Parquet
//! tables, shards, resume, merge) and [`sensitivity`] (exact derivatives by every parameter);
//! [`studies`] runs them on an example's compiled model (`mudbike sweep …`,
//! `mudbike sensitivity …`), with [`args`] and [`table`] what they share.
//!
//! It sits above [`crate::study`] and [`crate::serve`] (neither knows of it) and is built with the
//! `serve` feature.

pub mod args;
pub mod optimize;
#[cfg(feature = "parquet")]
mod parquet_table;
pub mod sensitivity;
pub mod sweep;
pub mod table;

use std::io::Write;
use std::path::PathBuf;

use mbody_core::{
    AnalysisError, CoordinateRange, DistanceLimit, Model, ParamError, Parameters, RoadClass,
    Weighting, validate_parameters,
};

use crate::study::{ComfortStudy, StudyError, StudyOptions, run};
use mbody_core::derivatives::ParameterDerivatives;

/// What the example fixes: its name, the default output directory and the study options.
#[derive(Debug, Clone, PartialEq)]
pub struct Defaults {
    /// The program name for the usage text.
    pub program: String,
    /// Where the files go without `--out`.
    pub out_dir: PathBuf,
    /// The study options; `--speed` and `--step` override its speeds and step height.
    pub options: StudyOptions,
}

/// A parsed command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Args {
    /// Speeds given with `--speed` (empty: the defaults).
    pub speeds: Vec<f64>,
    /// `--step`.
    pub step: Option<f64>,
    /// `--t-end`: the end of the step responses' grid (s).
    pub t_end: Option<f64>,
    /// `--dt`: the sample interval of the step responses (s).
    pub dt: Option<f64>,
    /// `--set` pairs in order.
    pub set: Vec<(String, f64)>,
    /// `--pin NAME`, repeatable (empty: the defaults' pinned coordinates).
    pub pin: Vec<String>,
    /// `--wheelbase FRONT,REAR`: the points whose horizontal distance is the wheelbase.
    pub wheelbase: Option<(String, String)>,
    /// `--tire-radius NAME`: the parameter of the enveloped step's tire radius.
    pub tire_radius: Option<String>,
    /// `--comfort POINT`: the point whose ride comfort is studied.
    pub comfort: Option<String>,
    /// `--roads A,B,...`: the road classes of the comfort study (empty: the defaults').
    pub roads: Vec<RoadClass>,
    /// `--max-distance A,B,MAX`, repeatable: distance limits of the nonlinear run.
    pub max_distance: Vec<DistanceLimit>,
    /// `--range COORDINATE,MIN,MAX`, repeatable: coordinate ranges of the nonlinear run.
    pub range: Vec<CoordinateRange>,
    /// `--out`.
    pub out: Option<PathBuf>,
    /// `--json`.
    pub json: bool,
    /// `--help`.
    pub help: bool,
}

/// The usage text of [`report`].
pub fn usage<M: Model>(model: &M, defaults: &Defaults) -> String {
    let names: Vec<&str> = model
        .info()
        .params
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    let speeds: Vec<String> = defaults
        .options
        .speeds
        .iter()
        .map(|v| v.to_string())
        .collect();
    format!(
        "usage: {p} [--speed V]... [--step H] [--t-end T] [--dt D] [--set NAME=VALUE]...\n\
         {pad} [--pin NAME]... [--wheelbase F,R] [--tire-radius P] [--comfort POINT]\n\
         {pad} [--roads A,B,...] [--max-distance A,B,MAX]... [--range Q,MIN,MAX]...\n\
         {pad} [--out DIR] [--json]\n\n\
         Analyses the {m} model: structure and energies, equilibrium, stiffness and stability,\n\
         undamped and damped modes, step responses; writes an HTML report and its figures\n\
         (SVG and PNG) and the step histories (CSV).\n\n\
         --speed V         step-case speed in m/s, repeatable (default {s})\n\
         --step H          step height in m (default {h})\n\
         --t-end T         length of the step responses in s (default {t})\n\
         --dt D            their sample interval in s (default {d})\n\
         --set NAME=VALUE  set a model parameter, in SI units (metres, kilograms, seconds,\n\
         \x20                 radians, newtons), whatever unit the model file writes it in;\n\
         \x20                 parameters: {names}\n\
         --pin NAME        pin a coordinate in the equilibrium search, repeatable (a rolling\n\
         \x20                 wheel's angle, which makes K singular){pin}\n\
         --wheelbase F,R   the front and rear points whose horizontal distance at equilibrium\n\
         \x20                 delays the rear input of a two-input model{wb}\n\
         --tire-radius P   the parameter of the tire radius: the enveloped step and the\n\
         \x20                 nonlinear run{tr}\n\
         --comfort POINT   the ride comfort (ISO 2631-1, Wk) at a point{cp}\n\
         --roads A,B,...   its ISO 8608 road classes (default {roads})\n\
         --max-distance A,B,MAX  warn when two points of the nonlinear run are further apart\n\
         \x20                 than MAX m, repeatable\n\
         --range Q,MIN,MAX warn when coordinate Q of the nonlinear run leaves [MIN, MAX] (SI),\n\
         \x20                 repeatable\n\
         --out DIR         output directory (default {o})\n\
         --json            print one JSON object instead of the summary\n\
         --help            print this text\n",
        p = defaults.program,
        pad = " ".repeat(7 + defaults.program.len()),
        t = defaults.options.step.grid.t_end,
        d = defaults.options.step.grid.dt,
        m = model.info().name,
        s = speeds.join(" "),
        h = defaults.options.step_height,
        names = names.join(", "),
        pin = default_of(&defaults.options.pinned.join(" ")),
        wb = default_of(
            &defaults
                .options
                .wheelbase_points
                .as_ref()
                .map(|(f, r)| format!("{f},{r}"))
                .unwrap_or_default()
        ),
        tr = default_of(defaults.options.step.tire_radius.as_deref().unwrap_or("")),
        cp = default_of(
            defaults
                .options
                .comfort
                .as_ref()
                .map_or("", |c| c.point.as_str())
        ),
        roads = road_list(
            defaults
                .options
                .comfort
                .as_ref()
                .map_or(DEFAULT_ROADS, |c| c.classes.as_slice())
        ),
        o = defaults.out_dir.display()
    )
}

/// The road classes of `--comfort` when neither `--roads` nor the defaults name any.
const DEFAULT_ROADS: &[RoadClass] = &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D];

/// ` (default X)`, or ` (default none)`.
fn default_of(value: &str) -> String {
    if value.is_empty() {
        " (default none)".to_string()
    } else {
        format!(" (default {value})")
    }
}

/// `A,B,C`.
fn road_list(classes: &[RoadClass]) -> String {
    let letters: Vec<String> = classes.iter().map(|c| format!("{c:?}")).collect();
    letters.join(",")
}

/// The parts of a comma-separated option value, `count` of them.
fn parts<'a>(
    option: &str,
    form: &str,
    text: &'a str,
    count: usize,
) -> Result<Vec<&'a str>, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != count || parts.iter().any(|p| p.is_empty()) {
        return Err(format!("{option} needs {form}, got `{text}`"));
    }
    Ok(parts)
}

/// `--roads A,C`.
fn roads(text: &str) -> Result<Vec<RoadClass>, String> {
    text.split(',')
        .map(|c| match c.trim() {
            "A" | "a" => Ok(RoadClass::A),
            "B" | "b" => Ok(RoadClass::B),
            "C" | "c" => Ok(RoadClass::C),
            "D" | "d" => Ok(RoadClass::D),
            "E" | "e" => Ok(RoadClass::E),
            other => Err(format!(
                "--roads: `{other}` is no ISO 8608 road class: use letters A to E, such as `A,C`"
            )),
        })
        .collect()
}

fn number(option: &str, text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{option} needs a finite number, got `{text}`")),
    }
}

/// Parses the arguments (without the program name).
pub fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args {
        speeds: Vec::new(),
        step: None,
        t_end: None,
        dt: None,
        set: Vec::new(),
        pin: Vec::new(),
        wheelbase: None,
        tire_radius: None,
        comfort: None,
        roads: Vec::new(),
        max_distance: Vec::new(),
        range: Vec::new(),
        out: None,
        json: false,
        help: false,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) if f.starts_with("--") && f != "--set" => (f, Some(v.to_string())),
            _ => (arg.as_str(), None),
        };
        let mut value = |name: &str| -> Result<String, String> {
            match &inline {
                Some(v) => Ok(v.clone()),
                None => it
                    .next()
                    .cloned()
                    .ok_or_else(|| format!("{name} needs a value")),
            }
        };
        match flag {
            "--speed" => a.speeds.push(number("--speed", &value("--speed")?)?),
            "--step" => a.step = Some(number("--step", &value("--step")?)?),
            "--t-end" => a.t_end = Some(number("--t-end", &value("--t-end")?)?),
            "--dt" => a.dt = Some(number("--dt", &value("--dt")?)?),
            "--out" => a.out = Some(PathBuf::from(value("--out")?)),
            "--set" => {
                let v = match it.next() {
                    Some(v) => v.clone(),
                    None => return Err("--set needs NAME=VALUE".into()),
                };
                let (name, val) = v
                    .split_once('=')
                    .ok_or_else(|| format!("--set needs NAME=VALUE, got `{v}`"))?;
                a.set.push((
                    name.trim().to_string(),
                    number(&format!("--set {name}"), val)?,
                ));
            }
            "--pin" => a.pin.push(value("--pin")?),
            "--wheelbase" => {
                let v = value("--wheelbase")?;
                let p = parts("--wheelbase", "FRONT,REAR (two point names)", &v, 2)?;
                a.wheelbase = Some((p[0].to_string(), p[1].to_string()));
            }
            "--tire-radius" => a.tire_radius = Some(value("--tire-radius")?),
            "--comfort" => a.comfort = Some(value("--comfort")?),
            "--roads" => a.roads = roads(&value("--roads")?)?,
            "--max-distance" => {
                let v = value("--max-distance")?;
                let p = parts("--max-distance", "A,B,MAX (two points and metres)", &v, 3)?;
                a.max_distance.push(DistanceLimit {
                    a: p[0].to_string(),
                    b: p[1].to_string(),
                    max: number("--max-distance", p[2])?,
                });
            }
            "--range" => {
                let v = value("--range")?;
                let p = parts("--range", "COORDINATE,MIN,MAX", &v, 3)?;
                a.range.push(CoordinateRange {
                    coordinate: p[0].to_string(),
                    min: number("--range", p[1])?,
                    max: number("--range", p[2])?,
                });
            }
            "--json" => a.json = true,
            "--help" | "-h" => a.help = true,
            other => {
                return Err(format!(
                    "unknown option `{other}`; the options are --speed, --step, --t-end, --dt, \
                     --set, --pin, --wheelbase, --tire-radius, --comfort, --roads, \
                     --max-distance, --range, --out, --json, --help"
                ));
            }
        }
    }
    Ok(a)
}

/// Applies `--set` pairs to parameters; the error lists the valid names.
pub fn apply_sets<P: Parameters>(p: &mut P, sets: &[(String, f64)]) -> Result<(), String> {
    for (name, v) in sets {
        p.set(name, *v).map_err(|e| match e {
            ParamError::Unknown { .. } => format!("--set: {e}"),
            ParamError::NotFinite { .. } => format!("--set: {e}"),
        })?;
    }
    Ok(())
}

/// The design studies of a program's compiled model: `sweep …` ([`sweep::main`]) and
/// `sensitivity …` ([`sensitivity::main`]) when `args` starts with one of them, as
/// `{program} sweep` and `{program} sensitivity` in messages; `None` for any other command line.
/// `model_text` is the model file that `model` was compiled from (`include_str!` of the file the
/// `model!` macro names): its SHA-256 identifies the model in a sweep's tables, the same as
/// `mbody sweep` records for the file. Returns the exit code.
pub fn studies<M: ParameterDerivatives>(
    model: &M,
    model_text: &str,
    program: &str,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Option<i32> {
    match args.first().map(String::as_str) {
        Some("sweep") => Some(sweep::main(
            model,
            model_text.as_bytes(),
            &format!("{program} sweep"),
            &args[1..],
            out,
            err,
        )),
        Some("sensitivity") => Some(sensitivity::main(
            model,
            &format!("{program} sensitivity"),
            &args[1..],
            out,
            err,
        )),
        _ => None,
    }
}

/// Runs the example's command line (see the module docs); returns the exit code.
pub fn main<M: ParameterDerivatives>(
    model: &M,
    defaults: &Defaults,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    if args.first().map(String::as_str) == Some("serve") {
        return crate::serve::main(model, &defaults.options, &args[1..], out, err);
    }
    if matches!(args.first().map(String::as_str), Some("--help" | "-h")) {
        let _ = write!(
            out,
            "{}\n{} serve [--port N] serves a page to explore the model (serve --help tells more)\n",
            usage(model, defaults),
            defaults.program
        );
        return 0;
    }
    report(model, defaults, args, out, err)
}

/// The study options of `defaults` with the choices of the command line.
pub fn study_options(defaults: &StudyOptions, parsed: &Args) -> StudyOptions {
    let mut options = defaults.clone();
    if !parsed.speeds.is_empty() {
        options.speeds = parsed.speeds.clone();
    }
    if let Some(h) = parsed.step {
        options.step_height = h;
    }
    if let Some(t) = parsed.t_end {
        options.step.grid.t_end = t;
    }
    if let Some(d) = parsed.dt {
        options.step.grid.dt = d;
    }
    if !parsed.pin.is_empty() {
        options.pinned = parsed.pin.clone();
    }
    if let Some(w) = &parsed.wheelbase {
        options.wheelbase_points = Some(w.clone());
    }
    if let Some(r) = &parsed.tire_radius {
        options.step.tire_radius = Some(r.clone());
    }
    if let Some(point) = &parsed.comfort {
        let classes = options
            .comfort
            .as_ref()
            .map_or(DEFAULT_ROADS.to_vec(), |c| c.classes.clone());
        options.comfort = Some(ComfortStudy::new(point, &classes, Weighting::Wk));
    }
    if let Some(c) = &mut options.comfort
        && !parsed.roads.is_empty()
    {
        c.classes = parsed.roads.clone();
    }
    if !parsed.max_distance.is_empty() {
        options.step.limits.distances = parsed.max_distance.clone();
    }
    if !parsed.range.is_empty() {
        options.step.limits.ranges = parsed.range.clone();
    }
    options
}

/// Runs the study's command line without `serve` (see the module docs); returns the exit code.
pub fn report<M: ParameterDerivatives>(
    model: &M,
    defaults: &Defaults,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let parsed = match parse(args) {
        Ok(a) => a,
        Err(e) => {
            let _ = writeln!(err, "error: {e}\n\n{}", usage(model, defaults));
            return 2;
        }
    };
    if parsed.help {
        let _ = write!(out, "{}", usage(model, defaults));
        return 0;
    }
    let mut p = model.params();
    if let Err(e) = apply_sets(&mut p, &parsed.set) {
        let _ = writeln!(err, "error: {e}");
        return 2;
    }
    if let Err(e) = validate_parameters(model, &p) {
        let _ = writeln!(err, "error: --set: {e}");
        return 2;
    }
    if !parsed.roads.is_empty() && parsed.comfort.is_none() && defaults.options.comfort.is_none() {
        let _ = writeln!(
            err,
            "error: --roads needs --comfort POINT: the road classes are those of the comfort study"
        );
        return 2;
    }
    let options = study_options(&defaults.options, &parsed);
    if let Some(v) = options.speeds.iter().find(|v| **v <= 0.0) {
        let _ = writeln!(err, "error: --speed must be positive, got {v}");
        return 2;
    }
    if let Err(e) = options.step.grid.intervals() {
        let _ = writeln!(err, "error: --t-end/--dt: {e}");
        return 2;
    }
    let study = match run(model, &p, &options) {
        Ok(s) => s,
        Err(e) => {
            let _ = writeln!(err, "error: {e}");
            return study_error_code(&e);
        }
    };
    let dir = parsed
        .out
        .clone()
        .unwrap_or_else(|| defaults.out_dir.clone());
    let files = match study.write_files(&dir) {
        Ok(f) => f,
        Err(e) => {
            let _ = writeln!(err, "error: {e}");
            return 1;
        }
    };
    if parsed.json {
        let mut j = study.to_json();
        j["files"] = files.iter().map(|f| f.display().to_string()).collect();
        let _ = writeln!(out, "{j}");
    } else {
        let _ = write!(out, "{}", study.summary());
        let _ = writeln!(
            out,
            "\nwrote {} files to {} (open {})",
            files.len(),
            dir.display(),
            dir.join("report.html").display()
        );
    }
    0
}

/// The exit code of a failed study: 2 where an option names what the model does not have (a
/// point, a coordinate, a parameter) or is invalid, 1 where an analysis of a valid request failed.
fn study_error_code(e: &StudyError) -> i32 {
    match e {
        StudyError::Option(_)
        | StudyError::Analysis(
            AnalysisError::UnknownCoordinate { .. }
            | AnalysisError::UnknownPoint { .. }
            | AnalysisError::InvalidOption { .. },
        ) => 2,
        _ => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn parses_options() {
        let a = parse(&s(&[
            "--speed",
            "2",
            "--speed=3",
            "--set",
            "k=1e3",
            "--json",
            "--t-end=0.5",
        ]))
        .expect("ok");
        assert_eq!(a.t_end, Some(0.5));
        assert_eq!(a.speeds, vec![2.0, 3.0]);
        assert_eq!(a.set, vec![("k".to_string(), 1e3)]);
        assert!(a.json);
        assert!(parse(&s(&["--speed", "fast"])).is_err());
        assert!(parse(&s(&["--set", "k"])).is_err());
        assert!(parse(&s(&["--bogus"])).is_err());
        assert!(parse(&s(&["--step"])).is_err());
        let a = parse(&s(&[
            "--pin",
            "th",
            "--wheelbase=front, rear",
            "--comfort",
            "seat",
            "--roads",
            "a,C",
            "--max-distance",
            "a,b,0.1",
            "--range=th,-0.5,0.5",
        ]))
        .expect("ok");
        assert_eq!(a.pin, vec!["th".to_string()]);
        assert_eq!(a.wheelbase, Some(("front".into(), "rear".into())));
        assert_eq!(a.roads, vec![RoadClass::A, RoadClass::C]);
        assert_eq!(a.max_distance[0].max, 0.1);
        assert_eq!((a.range[0].min, a.range[0].max), (-0.5, 0.5));
        assert!(parse(&s(&["--wheelbase", "front"])).is_err());
        assert!(parse(&s(&["--roads", "A,F"])).is_err());
        assert!(parse(&s(&["--range", "th,x,1"])).is_err());
        assert!(parse(&s(&["--max-distance", "a,,1"])).is_err());
    }

    #[test]
    fn options_replace_the_defaults() {
        let defaults = StudyOptions {
            pinned: vec!["x".into()],
            wheelbase_points: None,
            speeds: vec![1.0],
            step_height: 0.1,
            step: crate::study::StepOptions::default(),
            kinematics: None,
            comfort: None,
        };
        let a = parse(&s(&[
            "--pin",
            "y",
            "--comfort",
            "seat",
            "--tire-radius",
            "r",
        ]))
        .expect("ok");
        let o = study_options(&defaults, &a);
        assert_eq!(o.pinned, vec!["y".to_string()]);
        assert_eq!(o.step.tire_radius.as_deref(), Some("r"));
        let c = o.comfort.expect("comfort");
        assert_eq!(
            (c.point.as_str(), c.classes.as_slice()),
            ("seat", DEFAULT_ROADS)
        );
        let o = study_options(&defaults, &parse(&s(&[])).expect("ok"));
        assert_eq!(o, defaults);
    }
}

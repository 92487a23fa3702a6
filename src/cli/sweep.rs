//! `sweep --vary NAME[=LO:HI[:N]]... [OPTIONS]`: a design of cases over parameters of a model,
//! every case through the modal analyses on all cores, as one CSV table (and JSON); `--shard
//! I/N` runs one of `N` contiguous slices of the design, `--resume` the cases a table does not
//! hold yet, `sweep --merge` joins the shards' tables. The same command for every model: `mbody
//! sweep FILE.mbd …` runs it on the model evaluated from a file ([`Form::File`]), an example
//! (`mudbike sweep …`) on its generated model ([`Form::Compiled`]); [`Options::parse`] reads the
//! command line, [`run_design`] runs a design on any [`Model`], [`merge`] needs no model.
//!
//! The design and each case are those of [`mbody_core::design`] and [`mbody_core::sweep`]: a
//! case is a pure function of the design, its seed and its index, so a shard or a resumed run
//! computes the same numbers as one run of the whole design. The table is written in chunks of
//! cases in index order, each chunk flushed once it is done, so a run that is stopped leaves
//! whole rows (and at most one unfinished line, which `--resume` drops). Shards are contiguous
//! blocks of case indices in order ([`mbody_core::design::Design::shard`]), so the shards'
//! tables, concatenated in shard order without their repeated headers, are the table of one run;
//! `--merge` does the same for tables in any order, checking that they belong to one design and
//! hold every case once.
//!
//! The columns (`--results` picks the groups): `case`, each factor `NAME [SI unit]`, `error`
//! (empty, or why the case failed), `q0_COORD [SI unit]` (equilibrium), `mode_r_hz` (modes),
//! `mode_r_zeta` (damping: modal damping ratios of the undamped modes), `pole_r_hz`,
//! `pole_r_zeta` (poles: natural frequency and damping ratio of the exact damped poles), `r` up
//! to the degrees of freedom, empty where a case has fewer, `step_peak_COORD [SI unit]`,
//! `step_time_COORD [s]` (steps: the signed peak of each coordinate's ideal-step response and its
//! time), `a_w [m/s^2]`, `rms [m/s^2]` (comfort: ISO 2631-1 weighted and unweighted RMS
//! acceleration of a point on an ISO 8608 road). With the default results the table is that of
//! [`mbody_core::sweep::write_csv`] byte for byte. The sidecar records the SHA-256 of the model
//! text (the file's bytes; for a compiled model, the file it was compiled from), so a table is
//! never resumed or merged from another model text, and a table of an example's model and one of
//! `mbody sweep` on the same file are of the same model.

use super::args::{EXIT_FAILED, EXIT_OK, EXIT_USAGE, Form, Parsed, pins, set_pair, split_flag};
use super::args::{emit, no_file, usage_error};
use super::table::{self, Rows};
use mbody_core::design::{Design, Factor, Sampling};
use mbody_core::sweep::{CaseResult, SweepComfort, SweepOptions, SweepStep, sweep};
use mbody_core::{ComfortOptions, EquilibriumOptions, Model, ModelInfo, Parameters, RoadClass};
use serde_json::{Map, Value, json};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The options of a run after the model, as the usage line words them, wrapped into lines.
const RUN_OPTIONS: &[&str] = &[
    "--vary NAME[=LO:HI[:N]]...",
    "[--sampling grid|halton|sobol|lhs|mc]",
    "[--cases N]",
    "[--seed S]",
    "[--results LIST]",
    "[--step INPUT=HEIGHT]",
    "[--t-end T]",
    "[--comfort POINT [--road X] [--speed V] [--wheelbase F,R]]",
    "[--set NAME=VALUE]...",
    "[--pin NAME]...",
    "[--threads N]",
    "[--shard I/N]",
    "[--out FILE.csv [--resume]]",
    "[--parquet FILE]",
    "[--json]",
];

/// The width of the help text's lines.
const WIDTH: usize = 92;

/// `command` (`mbody sweep`) and what names the model in `form`.
fn head(command: &str, form: Form) -> String {
    match form {
        Form::File => format!("{command} FILE.mbd"),
        Form::Compiled => command.to_string(),
    }
}

/// The usage lines of `command`, each on one line, for a usage error.
pub fn usage(command: &str, form: Form) -> String {
    format!(
        "{} {}\n       {command} --merge FILE.csv... [--out FILE.csv]",
        head(command, form),
        RUN_OPTIONS.join(" ")
    )
}

/// The usage lines of the help text: the run's options wrapped under its first line.
fn wrapped_usage(command: &str, form: Form) -> String {
    let first = format!("usage: {} ", head(command, form));
    let indent = " ".repeat(format!("usage: {command} ").len());
    let mut lines = vec![first.trim_end().to_string()];
    for (k, option) in RUN_OPTIONS.iter().enumerate() {
        let line = lines.last_mut().expect("a first line");
        if k == 0 || line.len() + 1 + option.len() <= WIDTH {
            line.push(' ');
            line.push_str(option);
        } else {
            lines.push(format!("{indent}{option}"));
        }
    }
    format!(
        "{}\n       {command} --merge FILE.csv... [--out FILE.csv]",
        lines.join("\n")
    )
}

/// The help text of `command` (`mbody sweep`, `mudbike sweep`) in `form`.
pub fn help(command: &str, form: Form) -> String {
    let model = match form {
        Form::File => "a model file",
        Form::Compiled => "the model",
    };
    format!(
        "\
Runs a design of cases over parameters of {model}: each case sets its factors' values,
checks that they describe a physical model, and computes the static equilibrium, the
undamped modes and their damping ratios and, with --results, the exact damped poles, the
peaks of a step response and the ride comfort. A case that fails records its error and the
sweep goes on. Cases run on every core; a case is a pure function of the design, its seed
and its index.

{usage}

options:
  --vary NAME=LO:HI[:N]  a factor over [LO, HI] (SI), with N levels in a grid (default 5);
                         `--vary NAME` takes the range the model file declares (in [lo, hi])
  --sampling S           grid (full factorial, the default), halton (the Halton sequence,
                         extensible), sobol (the Owen-scrambled Sobol sequence, extensible,
                         up to 65536 cases and 256 factors), lhs (Latin hypercube), mc
                         (Monte Carlo)
  --cases N              the number of cases of halton, sobol, lhs and mc
  --seed S               the seed of sobol (below 2^32), lhs and mc (default 0)
  --results LIST         comma-separated groups of columns: equilibrium, modes, damping,
                         poles, steps, comfort (default modes,damping)
  --step INPUT=HEIGHT    steps: the input that steps and its height, SI (default the first
                         input, 0.1)
  --t-end T              steps: the window of the step response, s (default 3)
  --comfort POINT        comfort: the point whose vertical acceleration is weighted (ISO
                         2631-1 Wk, 0.5 to 80 Hz); needed for comfort
  --road X               comfort: the ISO 8608 road class, A to E (default B)
  --speed V              comfort: the speed, m/s (default 5)
  --wheelbase F,R        comfort: the front and rear points whose horizontal distance at each
                         case's equilibrium delays the second of two inputs
  --set NAME=VALUE       a parameter of every case, SI (a factor overrides it)
  --pin NAME             hold a coordinate in the equilibrium search (a rolling wheel's
                         angle), repeatable
  --threads N            worker threads (default: one per core)
  --shard I/N            run only shard I of N (0 <= I < N): the I-th of N contiguous blocks
                         of case indices, for a Slurm job array or GNU parallel
  --out FILE.csv         write the table to FILE.csv and the design, columns and units to
                         FILE.csv.json (default: the table on standard output)
  --parquet FILE         also write the table as an Apache Parquet file: typed columns named
                         as the header without units, the units and the sweep's .json in its
                         key-value metadata; the shards' files are one dataset{parquet}
  --resume               keep the cases FILE.csv holds already (of the same design), drop an
                         unfinished last line, run the rest
  --json                 print the cases as one JSON object on standard output instead of
                         the table (with --out, the table still goes to the file)
  --merge FILE.csv...    join the tables of shards of one design (each with its .json) into
                         the table of one run, checking that every case is there once
  -h, --help             this text

The columns: case, each factor `NAME [SI unit]`, error (empty, or why the case failed), then
q0_COORD [SI unit] (equilibrium), mode_r_hz (modes), mode_r_zeta (damping), pole_r_hz and
pole_r_zeta (poles), r up to the degrees of freedom, empty where a case has fewer, then
step_peak_COORD [SI unit] and step_time_COORD [s] (steps: the signed largest deviation of each
coordinate after an ideal step and its time), a_w [m/s^2] and rms [m/s^2] (comfort: the
weighted and the unweighted RMS acceleration). The .json beside a table records the SHA-256
of the model's text{text}; --resume and --merge refuse a table of another model text. The
shards' tables concatenated in shard order without their headers are the table of one run.
A progress line goes to standard error when it is a terminal.

exit codes:
  0  done (failed cases are rows with their error)
  1  the model has errors, a merge misses cases, or a table could not be written
  2  the command line is wrong (an unknown option, parameter or coordinate, a range with
     LO >= HI, N = 0, a shard that does not exist, a table of another design or model text
     to resume or merge){file}",
        usage = wrapped_usage(command, form),
        parquet = if cfg!(feature = "parquet") {
            ""
        } else {
            "\n                         (this build has no Parquet writer: build with the\n                         cargo feature `parquet`)"
        },
        text = match form {
            Form::File => " (the file's bytes, as `sha256sum` prints it)",
            Form::Compiled => " (the bytes of the model file it was compiled from)",
        },
        file = match form {
            Form::File => ", or the file cannot be read",
            Form::Compiled => "",
        },
    )
}

/// A factor as the command line gives it.
#[derive(Debug, Clone, PartialEq)]
struct Vary {
    name: String,
    range: Option<(f64, f64)>,
    levels: Option<usize>,
}

/// How the design places its cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Grid,
    Halton,
    Sobol,
    Lhs,
    Mc,
}

/// The groups of columns of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Results {
    equilibrium: bool,
    modes: bool,
    damping: bool,
    poles: bool,
    steps: bool,
    comfort: bool,
}

/// The step response and the ride comfort of `--results steps,comfort`.
#[derive(Debug, Clone, PartialEq)]
struct Response {
    /// `--step NAME=HEIGHT`: the input and its step height (SI); `None`: the first input.
    step: Option<(String, f64)>,
    /// `--t-end T` (s).
    t_end: f64,
    /// `--comfort POINT`.
    point: Option<String>,
    /// `--road X`.
    road: RoadClass,
    /// `--speed V` (m/s).
    speed: f64,
    /// `--wheelbase FRONT,REAR`.
    wheelbase: Option<(String, String)>,
}

/// The step height without `--step` (m, the study's), and the window without `--t-end` (s).
const STEP_HEIGHT: f64 = 0.1;
const T_END: f64 = 3.0;

/// Sample intervals per second of the step window, where each peak is located before Newton's
/// refinement.
const PEAK_SAMPLES_PER_S: f64 = 1000.0;

/// The longest step window (s): its sample grid stays within
/// [`mbody::core::sensitivity::response::MAX_PEAK_SAMPLES`].
const MAX_T_END: f64 = 1000.0;

/// The options of one run of a design.
#[derive(Debug)]
pub struct Run {
    /// The model file ([`Form::File`]); `None` for a compiled model.
    file: Option<PathBuf>,
    vary: Vec<Vary>,
    kind: Kind,
    cases: Option<usize>,
    seed: Option<u64>,
    results: Results,
    response: Response,
    set: Vec<(String, f64)>,
    pin: Vec<String>,
    threads: Option<usize>,
    shard: Option<(usize, usize)>,
    out: Option<PathBuf>,
    /// `--parquet FILE`; always `None` without the `parquet` feature, whose absence the parser
    /// reports.
    #[cfg_attr(not(feature = "parquet"), allow(dead_code))]
    parquet: Option<PathBuf>,
    resume: bool,
    json: bool,
}

impl Run {
    /// The model file of [`Form::File`] (`None` for a compiled model).
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }
}

/// The options of one sweep.
#[derive(Debug)]
pub enum Options {
    /// Run a design.
    Run(Box<Run>),
    /// Merge tables into `out` (standard output if `None`).
    Merge {
        /// The tables.
        files: Vec<PathBuf>,
        /// Where the merged table goes.
        out: Option<PathBuf>,
    },
}

fn wrong(m: impl Into<String>) -> String {
    m.into()
}

/// A finite number, or an error naming `what`.
fn number(text: &str, what: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(wrong(format!("{what} needs a finite number, got `{text}`"))),
    }
}

/// A count of at least 1, or an error naming `what`.
fn count(text: &str, what: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(wrong(format!(
            "{what} needs a whole number of at least 1, got `{text}`"
        ))),
    }
}

/// `NAME`, `NAME=LO:HI` or `NAME=LO:HI:N`.
fn vary(text: &str) -> Result<Vary, String> {
    let (name, spec) = match text.split_once('=') {
        None => (text, None),
        Some((n, s)) => (n, Some(s)),
    };
    let name = name.trim().to_string();
    if name.is_empty() {
        return Err(wrong(format!(
            "--vary needs NAME, NAME=LO:HI or NAME=LO:HI:N, got `{text}`"
        )));
    }
    let Some(spec) = spec else {
        return Ok(Vary {
            name,
            range: None,
            levels: None,
        });
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let (lo, hi, levels) = match parts.as_slice() {
        [lo, hi] => (lo, hi, None),
        [lo, hi, n] => (lo, hi, Some(count(n, &format!("--vary {name}: N"))?)),
        _ => {
            return Err(wrong(format!(
                "--vary {name} needs LO:HI or LO:HI:N after `=`, got `{spec}`"
            )));
        }
    };
    let (lo, hi) = (
        number(lo, &format!("--vary {name}: LO"))?,
        number(hi, &format!("--vary {name}: HI"))?,
    );
    if lo >= hi {
        return Err(wrong(format!(
            "--vary {name}: the range needs LO < HI, got [{lo}, {hi}]"
        )));
    }
    Ok(Vary {
        name,
        range: Some((lo, hi)),
        levels,
    })
}

/// `I/N` with `0 <= I < N`.
fn shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || {
        wrong(format!(
            "--shard needs I/N, shard I (from 0) of N shards with 0 <= I < N, got `{text}`"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n) = (
        i.trim().parse::<usize>().map_err(|_| bad())?,
        n.trim().parse::<usize>().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

fn results(text: &str) -> Result<Results, String> {
    let mut r = Results {
        equilibrium: false,
        modes: false,
        damping: false,
        poles: false,
        steps: false,
        comfort: false,
    };
    for g in text.split(',').map(str::trim) {
        match g {
            "equilibrium" => r.equilibrium = true,
            "modes" => r.modes = true,
            "damping" => r.damping = true,
            "poles" => r.poles = true,
            "steps" => r.steps = true,
            "comfort" => r.comfort = true,
            other => {
                return Err(wrong(format!(
                    "--results: no group `{other}`: the groups are equilibrium, modes, damping, \
                     poles, steps, comfort"
                )));
            }
        }
    }
    Ok(r)
}

impl Options {
    /// Reads the arguments after `sweep`; the error is what is wrong with them (for
    /// [`usage_error`]).
    pub fn parse(args: &[String], form: Form) -> Result<Parsed<Options>, String> {
        let mut args = args.iter().cloned();
        let mut files = Vec::new();
        let (mut vary_list, mut set, mut pin) = (Vec::new(), Vec::new(), Vec::new());
        let (mut kind, mut cases, mut seed, mut res) = (None, None, None, None);
        let (mut threads, mut shard_spec, mut out, mut parquet) = (None, None, None, None);
        let (mut resume, mut json, mut merge) = (false, false, false);
        let (mut step, mut t_end, mut point, mut road, mut speed, mut wheelbase) =
            (None, None, None, None, None, None);
        while let Some(a) = args.next() {
            let (flag, inline) = split_flag(&a, &["--set", "--vary"]);
            let mut value = |name: &str| {
                inline
                    .clone()
                    .or_else(|| args.next())
                    .ok_or_else(|| wrong(format!("{name} needs a value")))
            };
            match flag.as_str() {
                "-h" | "--help" => return Ok(Parsed::Help),
                "--vary" => vary_list.push(vary(&value("--vary")?)?),
                "--set" => set.push(set_pair(&value("--set")?).map_err(wrong)?),
                "--pin" => pin.push(value("--pin")?),
                "--sampling" => {
                    kind = Some(match value("--sampling")?.as_str() {
                        "grid" => Kind::Grid,
                        "halton" => Kind::Halton,
                        "lhs" => Kind::Lhs,
                        "mc" => Kind::Mc,
                        "sobol" => Kind::Sobol,
                        other => {
                            return Err(wrong(format!(
                                "--sampling: no sampling `{other}`: the samplings are grid, \
                                 halton, sobol, lhs and mc"
                            )));
                        }
                    });
                }
                "--cases" => cases = Some(count(&value("--cases")?, "--cases")?),
                "--seed" => {
                    let v = value("--seed")?;
                    seed = Some(v.trim().parse::<u64>().map_err(|_| {
                        wrong(format!(
                            "--seed needs a whole number from 0 to {}, got `{v}`",
                            u64::MAX
                        ))
                    })?);
                }
                "--results" => res = Some(results(&value("--results")?)?),
                "--threads" => threads = Some(count(&value("--threads")?, "--threads")?),
                "--shard" => shard_spec = Some(shard(&value("--shard")?)?),
                "--out" => out = Some(PathBuf::from(value("--out")?)),
                "--parquet" => {
                    let path = PathBuf::from(value("--parquet")?);
                    if !cfg!(feature = "parquet") {
                        return Err(wrong(
                            "--parquet: this program was built without the cargo feature \
                             `parquet`; build it with `--features parquet`, or write the CSV \
                             table with --out",
                        ));
                    }
                    parquet = Some(path);
                }
                "--step" => {
                    let v = value("--step")?;
                    let (name, h) = set_pair(&v)
                        .map_err(|_| wrong(format!("--step needs INPUT=HEIGHT, got `{v}`")))?;
                    step = Some((name, h));
                }
                "--t-end" => {
                    let t = number(&value("--t-end")?, "--t-end")?;
                    if t <= 0.0 || t > MAX_T_END {
                        return Err(wrong(format!(
                            "--t-end needs a time above 0 and at most {MAX_T_END} s (the peaks \
                             are located on a 1 ms grid), got {t}"
                        )));
                    }
                    t_end = Some(t);
                }
                "--comfort" => point = Some(value("--comfort")?),
                "--road" => {
                    road = Some(match value("--road")?.trim() {
                        "A" => RoadClass::A,
                        "B" => RoadClass::B,
                        "C" => RoadClass::C,
                        "D" => RoadClass::D,
                        "E" => RoadClass::E,
                        other => {
                            return Err(wrong(format!(
                                "--road: `{other}` is no ISO 8608 road class: use a letter A to E"
                            )));
                        }
                    });
                }
                "--speed" => {
                    let v = number(&value("--speed")?, "--speed")?;
                    if v <= 0.0 {
                        return Err(wrong(format!("--speed needs a positive speed, got {v}")));
                    }
                    speed = Some(v);
                }
                "--wheelbase" => {
                    let v = value("--wheelbase")?;
                    match v.split_once(',') {
                        Some((f, r)) if !f.trim().is_empty() && !r.trim().is_empty() => {
                            wheelbase = Some((f.trim().to_string(), r.trim().to_string()));
                        }
                        _ => {
                            return Err(wrong(format!(
                                "--wheelbase needs FRONT,REAR, two point names, got `{v}`"
                            )));
                        }
                    }
                }
                "--resume" | "--json" | "--merge" if inline.is_some() => {
                    return Err(wrong(format!("{flag} takes no value")));
                }
                "--resume" => resume = true,
                "--json" => json = true,
                "--merge" => merge = true,
                o if o.starts_with('-') && o != "-" => {
                    return Err(wrong(format!(
                        "unknown option `{o}`: the options are --vary, --sampling, --cases, \
                         --seed, --results, --step, --t-end, --comfort, --road, --speed, \
                         --wheelbase, --set, --pin, --threads, --shard, --out, --parquet, \
                         --resume, --json, --merge, --help"
                    )));
                }
                f => files.push(PathBuf::from(f)),
            }
        }
        if merge {
            let run_only = !vary_list.is_empty()
                || !set.is_empty()
                || !pin.is_empty()
                || kind.is_some()
                || cases.is_some()
                || seed.is_some()
                || res.is_some()
                || step.is_some()
                || t_end.is_some()
                || point.is_some()
                || road.is_some()
                || speed.is_some()
                || wheelbase.is_some()
                || threads.is_some()
                || shard_spec.is_some()
                || parquet.is_some()
                || resume
                || json;
            if run_only {
                return Err(wrong(
                    "--merge takes only the tables and --out: the design is in their .json files",
                ));
            }
            if files.is_empty() {
                return Err(wrong("--merge needs the tables to merge: FILE.csv..."));
            }
            return Ok(Parsed::Run(Options::Merge { files, out }));
        }
        let file = match (form, files.as_slice()) {
            (Form::Compiled, []) => None,
            (Form::Compiled, [f, ..]) => return Err(no_file(&f.to_string_lossy())),
            (Form::File, []) => return Err(wrong("no model file given: name a `.mbd` file")),
            (Form::File, [f]) => Some(f.clone()),
            (Form::File, _) => return Err(wrong("one model file at a time")),
        };
        if vary_list.is_empty() {
            return Err(wrong(
                "no factor given: --vary NAME=LO:HI[:N], or --vary NAME for the range the model \
                 file declares",
            ));
        }
        let kind = kind.unwrap_or(Kind::Grid);
        match kind {
            Kind::Grid => {
                if cases.is_some() {
                    return Err(wrong(
                        "--cases is for halton, sobol, lhs and mc: a grid has the product of its \
                         factors' levels (--vary NAME=LO:HI:N)",
                    ));
                }
            }
            _ => {
                if let Some(v) = vary_list.iter().find(|v| v.levels.is_some()) {
                    return Err(wrong(format!(
                        "--vary {}: levels (:N) are for a grid; give --cases for a sampled \
                         design",
                        v.name
                    )));
                }
                if cases.is_none() {
                    return Err(wrong("a sampled design needs --cases N"));
                }
            }
        }
        if seed.is_some() && !matches!(kind, Kind::Sobol | Kind::Lhs | Kind::Mc) {
            return Err(wrong(
                "--seed is for sobol, lhs and mc: grid and halton designs are not random",
            ));
        }
        let results = res.unwrap_or(Results {
            equilibrium: false,
            modes: true,
            damping: true,
            poles: false,
            steps: false,
            comfort: false,
        });
        if !results.steps && (step.is_some() || t_end.is_some()) {
            return Err(wrong(
                "--step and --t-end are for the step peaks: add steps to --results",
            ));
        }
        if !results.comfort
            && (point.is_some() || road.is_some() || speed.is_some() || wheelbase.is_some())
        {
            return Err(wrong(
                "--comfort, --road, --speed and --wheelbase are for the ride comfort: add \
                 comfort to --results",
            ));
        }
        if results.comfort && point.is_none() {
            return Err(wrong(
                "--results comfort needs --comfort POINT, the point whose acceleration is weighted",
            ));
        }
        if resume && out.is_none() {
            return Err(wrong("--resume needs --out FILE.csv, the table to resume"));
        }
        Ok(Parsed::Run(Options::Run(Box::new(Run {
            file,
            vary: vary_list,
            kind,
            cases,
            seed,
            results,
            response: Response {
                step,
                t_end: t_end.unwrap_or(T_END),
                point,
                road: road.unwrap_or(RoadClass::B),
                speed: speed.unwrap_or(5.0),
                wheelbase,
            },
            set,
            pin,
            threads,
            shard: shard_spec,
            out,
            parquet,
            resume,
            json,
        }))))
    }
}

/// Runs `sweep` on the model compiled into a program (`mudbike sweep …`): reads `args` (after
/// `sweep`), prints the help or a usage error, or runs the design or the merge. `command` names
/// the program's sweep in messages (`mudbike sweep`); `model_text` is the model file the model
/// was compiled from, whose SHA-256 the tables record. Returns the exit code.
pub fn main<M: Model>(
    model: &M,
    model_text: &[u8],
    command: &str,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    match Options::parse(args, Form::Compiled) {
        Err(m) => {
            let _ = writeln!(
                err,
                "{}",
                usage_error(command, &usage(command, Form::Compiled), &m)
            );
            EXIT_USAGE
        }
        Ok(Parsed::Help) => emit(
            out,
            err,
            command,
            &format!("{}\n", help(command, Form::Compiled)),
        ),
        Ok(Parsed::Run(Options::Run(r))) => run_design(model, model_text, command, &r, out, err),
        Ok(Parsed::Run(Options::Merge { files, out: to })) => {
            merge(&files, to.as_deref(), command, out, err)
        }
    }
}

/// Where a run's errors go, with the command that names them.
struct Log<'a> {
    command: &'a str,
    err: &'a mut dyn Write,
}

impl Log<'_> {
    /// Writes `m` as an error of the command; the run ends with `code`.
    fn fail(&mut self, code: i32, m: impl AsRef<str>) -> i32 {
        let _ = writeln!(self.err, "{}: {}", self.command, m.as_ref());
        code
    }
}

/// The columns of the table: names (as the header writes them) and units.
struct Columns {
    header: Vec<String>,
    units: Vec<String>,
    names: Vec<String>,
}

impl Columns {
    fn new(info: &ModelInfo, design: &Design, r: Results) -> Columns {
        let mut c = Columns {
            header: Vec::new(),
            units: Vec::new(),
            names: Vec::new(),
        };
        let mut push = |name: String, unit: &str, header: String| {
            c.names.push(name);
            c.units.push(unit.to_string());
            c.header.push(header);
        };
        push("case".into(), "", "case".into());
        for f in design.factors() {
            let unit = info
                .params
                .iter()
                .find(|s| s.name == f.name)
                .map_or("", |s| s.si_unit.as_str());
            push(f.name.clone(), unit, format!("{} [{unit}]", f.name));
        }
        push("error".into(), "", "error".into());
        if r.equilibrium {
            for s in &info.coordinates {
                let name = format!("q0_{}", s.name);
                push(name.clone(), &s.si_unit, format!("{name} [{}]", s.si_unit));
            }
        }
        let n = info.dof();
        for k in 1..=n {
            if r.modes {
                push(format!("mode_{k}_hz"), "Hz", format!("mode_{k}_hz"));
            }
            if r.damping {
                push(format!("mode_{k}_zeta"), "1", format!("mode_{k}_zeta"));
            }
        }
        if r.poles {
            for k in 1..=n {
                push(format!("pole_{k}_hz"), "Hz", format!("pole_{k}_hz"));
                push(format!("pole_{k}_zeta"), "1", format!("pole_{k}_zeta"));
            }
        }
        if r.steps {
            for s in &info.coordinates {
                let peak = format!("step_peak_{}", s.name);
                push(peak.clone(), &s.si_unit, format!("{peak} [{}]", s.si_unit));
                let time = format!("step_time_{}", s.name);
                push(time.clone(), "s", format!("{time} [s]"));
            }
        }
        if r.comfort {
            push("a_w".into(), "m/s^2", "a_w [m/s^2]".into());
            push("rms".into(), "m/s^2", "rms [m/s^2]".into());
        }
        c
    }

    /// The fields of the row of `case`.
    fn row(&self, case: &CaseResult, n: usize, r: Results) -> Vec<String> {
        let num = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
        let mut row = vec![case.index.to_string()];
        row.extend(case.values.iter().map(f64::to_string));
        match &case.outcome {
            Err(e) => {
                row.push(e.clone());
                row.resize(self.header.len(), String::new());
            }
            Ok(o) => {
                row.push(String::new());
                if r.equilibrium {
                    row.extend((0..n).map(|k| num(o.equilibrium.get(k).copied())));
                }
                for k in 0..n {
                    let m = o.modes.get(k);
                    if r.modes {
                        row.push(num(m.map(|m| m.frequency_hz)));
                    }
                    if r.damping {
                        row.push(num(m.and_then(|m| m.damping_ratio)));
                    }
                }
                if r.poles {
                    for k in 0..n {
                        let p = o.poles.get(k);
                        row.push(num(p.map(|p| p.0)));
                        row.push(num(p.map(|p| p.1)));
                    }
                }
                if r.steps {
                    for k in 0..n {
                        let p = o.step_peaks.get(k);
                        row.push(num(p.map(|p| p.value)));
                        row.push(num(p.map(|p| p.time)));
                    }
                }
                if r.comfort {
                    row.push(num(o.comfort.map(|c| c.weighted_rms)));
                    row.push(num(o.comfort.map(|c| c.rms)));
                }
            }
        }
        row
    }
}

/// The step and comfort options of the sweep, their names checked against the model.
fn responses(
    info: &ModelInfo,
    r: &Run,
) -> Result<(Option<SweepStep>, Option<SweepComfort>), String> {
    let rs = &r.response;
    let names = |v: &[String]| v.join(", ");
    let step = if r.results.steps {
        let inputs: Vec<String> = info.inputs.iter().map(|s| s.name.clone()).collect();
        let (input, height) = match &rs.step {
            None if inputs.is_empty() => {
                return Err("--results steps: the model has no inputs to step".into());
            }
            None => (0, STEP_HEIGHT),
            Some((name, h)) => match inputs.iter().position(|i| i == name) {
                Some(k) => (k, *h),
                None => {
                    return Err(format!(
                        "--step: no input is named `{name}`; the inputs are: {}",
                        names(&inputs)
                    ));
                }
            },
        };
        Some(SweepStep {
            input,
            height,
            t_end: rs.t_end,
            samples: ((rs.t_end * PEAK_SAMPLES_PER_S).ceil() as usize).max(2),
        })
    } else {
        None
    };
    let comfort = match (&rs.point, r.results.comfort) {
        (Some(point), true) => {
            let points: Vec<String> = info.points.iter().map(|p| p.name.clone()).collect();
            for p in std::iter::once(point).chain(rs.wheelbase.iter().flat_map(|(f, b)| [f, b])) {
                if !points.contains(p) {
                    return Err(format!(
                        "no point is named `{p}`; the points are: {}",
                        names(&points)
                    ));
                }
            }
            let delays = match (info.inputs.len(), &rs.wheelbase) {
                (0, _) => {
                    return Err(
                        "--results comfort: the model has no inputs, no road to ride".into(),
                    );
                }
                (1, None) => vec![0.0],
                (2, Some(_)) => Vec::new(),
                (m, None) => {
                    return Err(format!(
                        "--results comfort: the model has {m} inputs; for two (front and rear \
                         road) give --wheelbase FRONT,REAR, the points whose horizontal distance \
                         delays the rear"
                    ));
                }
                (m, Some(_)) => {
                    return Err(format!(
                        "--wheelbase delays the second of two inputs; the model has {m}"
                    ));
                }
            };
            Some(SweepComfort {
                options: ComfortOptions {
                    point: point.clone(),
                    road: rs.road,
                    speed: rs.speed,
                    delays,
                    samples: 2,
                    ..ComfortOptions::default()
                },
                wheelbase: rs.wheelbase.clone(),
            })
        }
        _ => None,
    };
    Ok((step, comfort))
}

/// The sampling of the command line.
fn sampling(r: &Run) -> Sampling {
    let n = r.cases.unwrap_or(0);
    let seed = r.seed.unwrap_or(0);
    match r.kind {
        Kind::Grid => Sampling::Grid(r.vary.iter().map(|v| v.levels.unwrap_or(5)).collect()),
        Kind::Halton => Sampling::Halton(n),
        Kind::Sobol => Sampling::Sobol { count: n, seed },
        Kind::Lhs => Sampling::LatinHypercube { count: n, seed },
        Kind::Mc => Sampling::MonteCarlo { count: n, seed },
    }
}

/// The description of the sweep that its sidecar holds.
fn meta(info: &ModelInfo, base: &[f64], design: &Design, run: &Run, columns: &Columns) -> Value {
    let factors: Vec<Value> = design
        .factors()
        .iter()
        .zip(&columns.units[1..])
        .map(|(f, u)| json!({"name": f.name, "unit": u, "low": f.low, "high": f.high}))
        .collect();
    let sampling = match design.sampling() {
        Sampling::Grid(levels) => json!({"kind": "grid", "levels": levels}),
        Sampling::Halton(n) => json!({"kind": "halton", "cases": n}),
        Sampling::Sobol { count, seed } => {
            json!({"kind": "sobol", "cases": count, "seed": seed})
        }
        Sampling::LatinHypercube { count, seed } => {
            json!({"kind": "lhs", "cases": count, "seed": seed})
        }
        Sampling::MonteCarlo { count, seed } => json!({"kind": "mc", "cases": count, "seed": seed}),
    };
    let parameters: Map<String, Value> = info
        .params
        .iter()
        .zip(base)
        .map(|(s, v)| (s.name.clone(), json!(v)))
        .collect();
    let columns: Vec<Value> = (0..columns.names.len())
        .map(|k| {
            json!({
                "name": columns.names[k],
                "unit": columns.units[k],
                "header": columns.header[k],
            })
        })
        .collect();
    let mut meta = json!({
        "mbody_sweep": 1,
        "model": info.name,
        "parameters": parameters,
        "pinned": run.pin,
        "factors": factors,
        "sampling": sampling,
        "cases": design.len(),
        "columns": columns,
        "shard": run.shard.map(|(i, n)| json!([i, n])),
    });
    let rs = &run.response;
    if run.results.steps {
        meta["step"] = json!({
            "input": rs.step.as_ref().map_or_else(
                || info.inputs.first().map(|s| s.name.clone()),
                |s| Some(s.0.clone()),
            ),
            "height": rs.step.as_ref().map_or(STEP_HEIGHT, |s| s.1),
            "t_end": rs.t_end,
        });
    }
    if run.results.comfort {
        meta["comfort"] = json!({
            "point": rs.point,
            "road": format!("{:?}", rs.road),
            "speed": rs.speed,
            "wheelbase": rs.wheelbase.as_ref().map(|(f, b)| json!([f, b])),
        });
    }
    meta
}

/// The progress line on standard error, when it is a terminal and the sweep takes over a
/// second: cases done of all, and cases per second.
struct Progress<'a> {
    command: &'a str,
    on: bool,
    total: usize,
    start: Instant,
    last: Mutex<Instant>,
    done: AtomicUsize,
    shown: std::sync::atomic::AtomicBool,
}

impl Progress<'_> {
    fn new(command: &str, total: usize) -> Progress<'_> {
        let now = Instant::now();
        Progress {
            command,
            on: std::io::stderr().is_terminal(),
            total,
            start: now,
            last: Mutex::new(now),
            done: AtomicUsize::new(0),
            shown: std::sync::atomic::AtomicBool::new(false),
        }
    }

    fn case_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if !self.on || self.start.elapsed() < Duration::from_secs(1) {
            return;
        }
        let Ok(mut last) = self.last.try_lock() else {
            return;
        };
        if last.elapsed() < Duration::from_millis(200) && done < self.total {
            return;
        }
        *last = Instant::now();
        self.shown.store(true, Ordering::Relaxed);
        let rate = done as f64 / self.start.elapsed().as_secs_f64();
        let _ = write!(
            std::io::stderr().lock(),
            "\r{}: {done}/{} cases, {rate:.0} cases/s ",
            self.command,
            self.total
        );
    }

    fn end(&self) {
        if self.shown.load(Ordering::Relaxed) {
            let _ = writeln!(std::io::stderr().lock());
        }
    }
}

/// Where the table goes: a file (appended to, flushed after each chunk), standard output, or
/// nowhere (`--json` without `--out`: the JSON alone goes to standard output).
enum Sink<'a> {
    File(std::fs::File, &'a Path),
    Stdout(&'a mut dyn Write),
    Nowhere,
}

impl Sink<'_> {
    fn write(&mut self, text: &str) -> Result<(), String> {
        match self {
            Sink::File(f, path) => f
                .write_all(text.as_bytes())
                .and_then(|()| f.flush())
                .map_err(|e| format!("cannot write `{}`: {e}", path.display())),
            Sink::Stdout(out) => super::args::write_out(*out, text)
                .map_err(|e| format!("cannot write to standard output: {e}")),
            Sink::Nowhere => Ok(()),
        }
    }
}

/// The cases of `todo` (ascending) as contiguous ranges of at most `chunk` cases.
fn chunks(todo: &[usize], chunk: usize) -> Vec<std::ops::Range<usize>> {
    let mut out: Vec<std::ops::Range<usize>> = Vec::new();
    for &i in todo {
        match out.last_mut() {
            Some(r) if r.end == i && r.len() < chunk => r.end += 1,
            _ => out.push(i..i + 1),
        }
    }
    out
}

/// Runs the design of `r` on `model`, whose text (the model file's bytes) is `model_text`:
/// writes the table and its sidecar, the Parquet file, the JSON, and the errors and the closing
/// line to `err`, each message headed by `command` (`mbody sweep`). Returns the exit code.
pub fn run_design<M: Model>(
    model: &M,
    model_text: &[u8],
    command: &str,
    r: &Run,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let mut log = Log { command, err };
    let info = model.info();
    let mut base = model.params();
    if let Err(e) = super::apply_sets(&mut base, &r.set) {
        return log.fail(EXIT_USAGE, e);
    }
    if let Err(e) = pins(info, &r.pin) {
        return log.fail(EXIT_USAGE, e);
    }
    let mut factors = Vec::new();
    for v in &r.vary {
        let factor = match v.range {
            None => Factor::declared(info, &v.name),
            Some(_) if !info.params.iter().any(|s| s.name == v.name) => {
                Err(mbody_core::design::DesignError::UnknownParameter {
                    name: v.name.clone(),
                    valid: info.params.iter().map(|s| s.name.clone()).collect(),
                })
            }
            Some((lo, hi)) => Factor::new(&v.name, lo, hi),
        };
        match factor {
            Ok(f) => factors.push(f),
            Err(e) => return log.fail(EXIT_USAGE, format!("--vary: {e}")),
        }
    }
    let design = match Design::new(factors, sampling(r)) {
        Ok(d) => d,
        Err(e) => return log.fail(EXIT_USAGE, format!("the design: {e}")),
    };
    let cases = match r.shard {
        Some((i, n)) => match design.shard(i, n) {
            Ok(c) => c,
            Err(e) => return log.fail(EXIT_USAGE, format!("--shard: {e}")),
        },
        None => 0..design.len(),
    };
    let columns = Columns::new(info, &design, r.results);
    let mut meta = meta(info, &base.values(), &design, r, &columns);
    meta["model_sha256"] = json!(sha256(model_text));
    let mut equilibrium = EquilibriumOptions::default();
    for name in &r.pin {
        equilibrium = equilibrium.pin(name);
    }
    let (step, comfort) = match responses(info, r) {
        Ok(s) => s,
        Err(e) => return log.fail(EXIT_USAGE, e),
    };
    let options = SweepOptions {
        equilibrium,
        damped: r.results.poles,
        threads: r.threads,
        step,
        comfort,
    };
    let mut rows: Vec<(usize, Vec<String>)> = Vec::new();
    let mut resumed = false;
    let mut sink = match &r.out {
        None if r.json => Sink::Nowhere,
        None => Sink::Stdout(out),
        Some(path) => {
            let existing = if r.resume && path.exists() {
                match previous(path, &meta, &columns.header, design.len()) {
                    Ok(p) => Some(p),
                    Err(e) => return log.fail(EXIT_USAGE, format!("--resume: {e}")),
                }
            } else {
                None
            };
            let side = table::sidecar_path(path);
            let text = format!("{meta:#}\n");
            if let Err(e) = std::fs::write(&side, text) {
                return log.fail(
                    EXIT_FAILED,
                    format!("cannot write `{}`: {e}", side.display()),
                );
            }
            let file = std::fs::OpenOptions::new()
                .create(true)
                .write(true)
                .truncate(existing.is_none())
                .open(path)
                .and_then(|f| {
                    if let Some(p) = &existing {
                        f.set_len(p.complete as u64)?;
                    }
                    Ok(f)
                });
            let mut file = match file {
                Ok(f) => f,
                Err(e) => {
                    return log.fail(
                        EXIT_FAILED,
                        format!("cannot write `{}`: {e}", path.display()),
                    );
                }
            };
            if let Some(p) = existing {
                // A run stopped before its header leaves an empty table: it starts afresh.
                resumed = p.complete > 0;
                rows = p.rows;
                if let Err(e) = std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0)) {
                    return log.fail(
                        EXIT_FAILED,
                        format!("cannot write `{}`: {e}", path.display()),
                    );
                }
            }
            Sink::File(file, path)
        }
    };
    if !resumed && let Err(e) = sink.write(&table::line(&columns.header)) {
        return log.fail(EXIT_FAILED, e);
    }
    let done: std::collections::HashSet<usize> = rows.iter().map(|(i, _)| *i).collect();
    let todo: Vec<usize> = cases.clone().filter(|i| !done.contains(i)).collect();
    let threads = r
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let progress = Progress::new(command, todo.len());
    let n = info.dof();
    for range in chunks(&todo, (64 * threads).max(256)) {
        let results = match sweep(model, &base, &design, range, &options, &|_| {
            progress.case_done()
        }) {
            Ok(r) => r,
            Err(e) => return log.fail(EXIT_USAGE, e),
        };
        let mut text = String::new();
        for c in &results {
            let row = columns.row(c, n, r.results);
            text.push_str(&table::line(&row));
            rows.push((c.index, row));
        }
        if let Err(e) = sink.write(&text) {
            progress.end();
            return log.fail(EXIT_FAILED, e);
        }
    }
    progress.end();
    drop(sink);
    let in_shard = |i: &usize| cases.contains(i);
    if resumed && rows.windows(2).any(|w| w[0].0 > w[1].0) {
        rows.sort_by_key(|(i, _)| *i);
        let path = r.out.as_deref().expect("a resumed table has a file");
        if let Err(e) = write_table(path, &columns.header, &rows) {
            return log.fail(EXIT_FAILED, e);
        }
    }
    #[cfg(feature = "parquet")]
    if let Some(path) = &r.parquet {
        let mut sorted = rows.clone();
        sorted.sort_by_key(|(i, _)| *i);
        let factors = design.factors().len();
        let written = super::parquet_table::write(
            path,
            &columns.names,
            &columns.units,
            factors,
            &sorted,
            &meta,
        );
        if let Err(e) = written {
            return log.fail(EXIT_FAILED, e);
        }
    }
    let failed = rows
        .iter()
        .filter(|(i, row)| in_shard(i) && !row[design.factors().len() + 1].is_empty())
        .count();
    if let Some(path) = &r.out {
        let _ = writeln!(
            log.err,
            "{command}: {} cases ({} run now, {failed} failed) in {}",
            rows.len(),
            todo.len(),
            path.display()
        );
    }
    if r.json {
        let text = format!("{}\n", to_json(&meta, &columns, &rows));
        return emit(out, log.err, command, &text);
    }
    EXIT_OK
}

/// The SHA-256 of a model file's bytes in hexadecimal, as `sha256sum` prints it.
fn sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Why the sidecar `theirs` of `path` is of another model text than `ours` (of `what`), if it
/// is.
fn other_model(path: &Path, theirs: &Value, ours: &Value, what: &str) -> Option<String> {
    let key = "model_sha256";
    (theirs[key] != ours[key]).then(|| {
        format!(
            "`{}` was written from another model text than {what}: SHA-256 {}, not {}",
            path.display(),
            theirs[key].as_str().unwrap_or("not recorded"),
            ours[key].as_str().unwrap_or("not recorded"),
        )
    })
}

/// The rows of a table to resume, checked against this sweep.
fn previous(path: &Path, meta: &Value, header: &[String], cases: usize) -> Result<Rows, String> {
    let theirs = table::read_sidecar(path)?;
    if let Some(e) = other_model(path, &theirs, meta, "this model file") {
        return Err(format!(
            "{e}: resume with the model file that began it, or write a new --out"
        ));
    }
    if theirs != *meta {
        return Err(format!(
            "`{}` holds another sweep (its `{}` differs from this command line's design, \
             parameters or columns): resume with the command line that began it, or write a \
             new --out",
            path.display(),
            table::sidecar_path(path).display()
        ));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    table::read_rows(path, &text, header, cases)
}

/// Writes the header and `rows` to `path` through a temporary file beside it.
fn write_table(
    path: &Path,
    header: &[String],
    rows: &[(usize, Vec<String>)],
) -> Result<(), String> {
    let mut text = table::line(header);
    for (_, row) in rows {
        text.push_str(&table::line(row));
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// The cases as one JSON object: the sweep's description and one object per case keyed by the
/// column names (`null` for an empty field).
fn to_json(meta: &Value, columns: &Columns, rows: &[(usize, Vec<String>)]) -> Value {
    let cases: Vec<Value> = rows
        .iter()
        .map(|(_, row)| {
            let o: Map<String, Value> = columns
                .names
                .iter()
                .zip(row)
                .map(|(name, f)| {
                    let v = if f.is_empty() {
                        Value::Null
                    } else if name == "error" {
                        json!(f)
                    } else if name == "case" {
                        json!(f.parse::<u64>().unwrap_or_default())
                    } else {
                        f.parse::<f64>().map_or_else(|_| json!(f), |x| json!(x))
                    };
                    (name.clone(), v)
                })
                .collect();
            Value::Object(o)
        })
        .collect();
    json!({ "sweep": meta, "cases": cases })
}

/// `sweep --merge`: joins the tables `files` (each with its sidecar) into the table of one run,
/// written to `to` with its sidecar, or to `out`. Errors go to `err`, headed by `command`.
/// Returns the exit code.
pub fn merge(
    files: &[PathBuf],
    to: Option<&Path>,
    command: &str,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let mut log = Log { command, err };
    let mut design: Option<(Value, Vec<String>, usize)> = None;
    let mut rows: std::collections::BTreeMap<usize, Vec<String>> = Default::default();
    for path in files {
        let meta = match table::read_sidecar(path) {
            Ok(m) => m,
            Err(e) => return log.fail(EXIT_USAGE, format!("--merge: {e}")),
        };
        let header: Vec<String> = meta["columns"]
            .as_array()
            .map(|c| {
                c.iter()
                    .map(|c| c["header"].as_str().unwrap_or_default().to_string())
                    .collect()
            })
            .unwrap_or_default();
        let cases = meta["cases"].as_u64().unwrap_or(0) as usize;
        let this = table::design_of(&meta);
        if let Some((d, _, _)) = &design
            && let Some(e) = other_model(path, &meta, d, &format!("`{}`", files[0].display()))
        {
            return log.fail(EXIT_USAGE, format!("--merge: {e}"));
        }
        match &design {
            None => design = Some((this, header.clone(), cases)),
            Some((d, _, _)) if *d != this => {
                return log.fail(
                    EXIT_USAGE,
                    format!(
                        "--merge: `{}` is of another design than `{}` (their .json files differ \
                         beyond the shard)",
                        path.display(),
                        files[0].display()
                    ),
                );
            }
            Some(_) => {}
        }
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => {
                return log.fail(
                    EXIT_USAGE,
                    format!("--merge: cannot read `{}`: {e}", path.display()),
                );
            }
        };
        let read = match table::read_rows(path, &text, &header, cases) {
            Ok(r) => r,
            Err(e) => return log.fail(EXIT_USAGE, format!("--merge: {e}")),
        };
        if read.complete != text.len() {
            return log.fail(
                EXIT_FAILED,
                format!(
                    "--merge: `{}` ends in an unfinished row: finish it with --resume first",
                    path.display()
                ),
            );
        }
        for (i, row) in read.rows {
            if let Some(old) = rows.get(&i)
                && *old != row
            {
                return log.fail(
                    EXIT_USAGE,
                    format!(
                        "--merge: case {i} differs between the tables (`{}` and an earlier one)",
                        path.display()
                    ),
                );
            }
            rows.insert(i, row);
        }
    }
    let Some((mut meta, header, cases)) = design else {
        return log.fail(EXIT_USAGE, "--merge needs the tables to merge");
    };
    if rows.len() != cases {
        let missing: Vec<String> = (0..cases)
            .filter(|i| !rows.contains_key(i))
            .take(10)
            .map(|i| i.to_string())
            .collect();
        return log.fail(
            EXIT_FAILED,
            format!(
                "--merge: the tables hold {} of the design's {cases} cases; missing {}{}: run \
                 the shards that hold them (or --resume them)",
                rows.len(),
                missing.join(", "),
                if cases - rows.len() > missing.len() {
                    ", …"
                } else {
                    ""
                }
            ),
        );
    }
    let rows: Vec<(usize, Vec<String>)> = rows.into_iter().collect();
    match to {
        None => {
            let mut text = table::line(&header);
            for (_, row) in &rows {
                text.push_str(&table::line(row));
            }
            emit(out, log.err, command, &text)
        }
        Some(path) => {
            meta["shard"] = Value::Null;
            if let Err(e) = std::fs::write(table::sidecar_path(path), format!("{meta:#}\n")) {
                return log.fail(
                    EXIT_FAILED,
                    format!("cannot write the .json of `{}`: {e}", path.display()),
                );
            }
            match write_table(path, &header, &rows) {
                Ok(()) => EXIT_OK,
                Err(e) => log.fail(EXIT_FAILED, e),
            }
        }
    }
}

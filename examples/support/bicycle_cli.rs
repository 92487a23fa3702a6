//! The command line of `examples/bicycle_suspension.rs`:
//!
//! ```text
//! bicycle_suspension [--bike NAME] [--surface NAME]... [--length M] [--seed N] [--scale F]
//!                    [--out DIR] [--json] [--help]
//! bicycle_suspension serve --bike NAME [--port N]
//! ```
//!
//! [`main`] runs the study of both bicycles (or the one `--bike` names) on the paper's four
//! surfaces (or those `--surface` names), writes the report files and prints the summary, or
//! with `--json` one JSON object with a key per bicycle; `serve` starts the model's page
//! ([`mbody::serve::main`]). Exit code 0 on success, 2 for a bad command line (the message says
//! what is valid), 1 when an analysis or writing fails.

use std::io::Write;
use std::path::PathBuf;

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::{RoadClass, Surface, Weighting};
use mbody::study::{ComfortStudy, StepOptions, StudyOptions};
use serde_json::{Value, json};

use super::bicycle_paper::{OSTRAD_ADAGIO, RADICAL};
use super::bicycle_report::{surface_key, to_json, write_files};
use super::bicycle_study::{Bike, BikeStudy, RideChoice, speed, study};

/// The two bicycles, in the paper's order.
pub static BIKES: [Bike; 2] = [
    Bike {
        key: "ostrad_adagio",
        name: "Ostrad Adagio",
        paper: &OSTRAD_ADAGIO,
    },
    Bike {
        key: "radical",
        name: "Radical",
        paper: &RADICAL,
    },
];

/// The road length of the paper's profiles (m).
pub const LENGTH: f64 = 20.0;
/// The longest road accepted (m): the runs' time grows with it.
pub const MAX_LENGTH: f64 = 1000.0;
/// The largest road scale accepted: ISO 8608's classes step by 2 in height, so the
/// cobblestones' class D times 4 is class F (very poor), beyond any bicycle path.
pub const MAX_SCALE: f64 = 4.0;
/// The shortest road accepted (m): a pass at the paper's highest speed, 7.5 m/s, must last
/// longer than the running RMS's 1 s and hold a Welch segment of 8192 samples at 8 kHz.
pub const MIN_LENGTH: f64 = 10.0;
/// The road's default seed.
pub const SEED: u64 = 2002;

/// A parsed command line (not `serve`).
#[derive(Debug, Clone, PartialEq)]
pub struct Args {
    pub bike: Option<usize>,
    pub surfaces: Vec<Surface>,
    pub length: f64,
    pub seed: u64,
    pub scale: f64,
    pub out: Option<PathBuf>,
    pub json: bool,
    pub help: bool,
}

/// The usage text.
pub fn usage() -> String {
    let bikes: Vec<&str> = BIKES.iter().map(|b| b.key).collect();
    let surfaces: Vec<&str> = Surface::ALL.iter().map(|s| surface_key(*s)).collect();
    format!(
        "usage: bicycle_suspension [options]\n\
         \x20      bicycle_suspension serve --bike NAME [--port N]\n\n\
         The 2002 paper's two bicycles (Waechter, Riess, Zacharias): Table 3, section 3.4.1 and\n\
         Table 4 beside the paper, and rides over its four surfaces (linear and nonlinear model\n\
         on the same seeded ISO 8608 road, and the frequency domain).\n\n\
         options:\n\
         \x20 --bike NAME      only this bicycle: {bikes}\n\
         \x20 --surface NAME   a surface, repeatable (default all four): {surfaces}\n\
         \x20 --length M       road length in m, {MIN_LENGTH} to {MAX_LENGTH} (default {LENGTH}, the paper's profiles)\n\
         \x20 --seed N         the road's seed, a whole number (default {SEED})\n\
         \x20 --scale F        road heights times F, 0 to {MAX_SCALE} (default 1)\n\
         \x20 --out DIR        where the report goes (default target/bicycle_suspension)\n\
         \x20 --json           print one JSON object (a key per bicycle) instead of the summary\n\
         \x20 --help           this text\n\n\
         serve --bike NAME [--port N] serves the model's page (serve --help tells more)\n",
        bikes = bikes.join(", "),
        surfaces = surfaces.join(", "),
    )
}

fn bike_index(name: &str) -> Result<usize, String> {
    BIKES.iter().position(|b| b.key == name).ok_or_else(|| {
        let valid: Vec<&str> = BIKES.iter().map(|b| b.key).collect();
        format!(
            "--bike: unknown bicycle `{name}`; valid: {}",
            valid.join(", ")
        )
    })
}

fn surface(name: &str) -> Result<Surface, String> {
    Surface::ALL
        .iter()
        .copied()
        .find(|s| surface_key(*s) == name)
        .ok_or_else(|| {
            let valid: Vec<&str> = Surface::ALL.iter().map(|s| surface_key(*s)).collect();
            format!(
                "--surface: unknown surface `{name}`; valid: {}",
                valid.join(", ")
            )
        })
}

fn number(flag: &str, v: &str, what: &str) -> Result<f64, String> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("{flag}: `{v}` is not a number; expected {what}"))
}

/// Parses the options (not `serve`).
pub fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args {
        bike: None,
        surfaces: Vec::new(),
        length: LENGTH,
        seed: SEED,
        scale: 1.0,
        out: None,
        json: false,
        help: false,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f, Some(v.to_string())),
            _ => (arg.as_str(), None),
        };
        let mut value = || {
            inline
                .clone()
                .or_else(|| it.next().cloned())
                .ok_or_else(|| format!("{flag} needs a value"))
        };
        match flag {
            "--help" | "-h" => a.help = true,
            "--json" => a.json = true,
            "--bike" => a.bike = Some(bike_index(&value()?)?),
            "--surface" => a.surfaces.push(surface(&value()?)?),
            "--length" => {
                let v = value()?;
                let what = format!("a length in m from {MIN_LENGTH} to {MAX_LENGTH}");
                let l = number(flag, &v, &what)?;
                if !(MIN_LENGTH..=MAX_LENGTH).contains(&l) {
                    return Err(format!("--length: {l} m; expected {what}"));
                }
                a.length = l;
            }
            "--seed" => {
                let v = value()?;
                a.seed = v.trim().parse().map_err(|_| {
                    format!("--seed: `{v}` is not a whole number from 0 to {}", u64::MAX)
                })?;
            }
            "--scale" => {
                let v = value()?;
                let what = format!("a factor from 0 to {MAX_SCALE}");
                let s = number(flag, &v, &what)?;
                if !(0.0..=MAX_SCALE).contains(&s) {
                    return Err(format!("--scale: {s}; expected {what}"));
                }
                a.scale = s;
            }
            "--out" => a.out = Some(PathBuf::from(value()?)),
            _ => return Err(format!("unknown option `{arg}`")),
        }
        if inline.is_some() && matches!(flag, "--help" | "-h" | "--json") {
            return Err(format!("{flag} takes no value"));
        }
    }
    Ok(a)
}

/// The page's study options for `bike`: the rolling coordinate pinned, the wheelbase between
/// the wheels, steps at the old asphalt's speed, the saddle's comfort on classes B to D.
pub fn page_options(bike: &Bike) -> StudyOptions {
    StudyOptions {
        pinned: vec!["x_cf".into()],
        wheelbase_points: Some(("front_wheel".into(), "rear_wheel".into())),
        speeds: vec![speed(bike.paper, Surface::OldAsphalt)],
        step_height: 0.02,
        step: StepOptions::default(),
        comfort: Some(ComfortStudy::new(
            "frame.seat",
            &[RoadClass::B, RoadClass::C, RoadClass::D],
            Weighting::Wk,
        )),
        kinematics: None,
    }
}

fn serve<O: ParameterDerivatives, R: ParameterDerivatives>(
    ostrad: &O,
    radical: &R,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let mut rest = Vec::new();
    let mut bike = None;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let name = match arg.split_once('=') {
            Some(("--bike", v)) => Some(v.to_string()),
            _ if arg == "--bike" => Some(it.next().cloned().unwrap_or_default()),
            _ => None,
        };
        match name {
            Some(n) => match bike_index(&n) {
                Ok(i) => bike = Some(i),
                Err(e) => {
                    let _ = writeln!(err, "error: serve {e}");
                    return 2;
                }
            },
            None => rest.push(arg.clone()),
        }
    }
    if rest.iter().any(|a| a == "--help" || a == "-h") && bike.is_none() {
        let _ = write!(out, "{}", usage());
        return 0;
    }
    let Some(i) = bike else {
        let _ = writeln!(
            err,
            "error: serve needs --bike NAME, one of: {}",
            BIKES.iter().map(|b| b.key).collect::<Vec<_>>().join(", ")
        );
        return 2;
    };
    let options = page_options(&BIKES[i]);
    if i == 0 {
        mbody::serve::main(ostrad, &options, &rest, out, err)
    } else {
        mbody::serve::main(radical, &options, &rest, out, err)
    }
}

/// Runs the command line (see the module docs); returns the exit code.
pub fn main<O: ParameterDerivatives, R: ParameterDerivatives>(
    ostrad: &O,
    radical: &R,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    if args.first().map(String::as_str) == Some("serve") {
        return serve(ostrad, radical, &args[1..], out, err);
    }
    let a = match parse(args) {
        Ok(a) => a,
        Err(e) => {
            let _ = writeln!(err, "error: {e}\n\n{}", usage());
            return 2;
        }
    };
    if a.help {
        let _ = write!(out, "{}", usage());
        return 0;
    }
    let choice = RideChoice {
        surfaces: if a.surfaces.is_empty() {
            Surface::ALL.to_vec()
        } else {
            a.surfaces.clone()
        },
        length: a.length,
        seed: a.seed,
        scale: a.scale,
    };
    let mut studies: Vec<BikeStudy> = Vec::new();
    for (i, bike) in BIKES.iter().enumerate() {
        if a.bike.is_some_and(|b| b != i) {
            continue;
        }
        let result = if i == 0 {
            study(ostrad, bike, &choice)
        } else {
            study(radical, bike, &choice)
        };
        match result {
            Ok(s) => studies.push(s),
            Err(e) => {
                let _ = writeln!(err, "error: {}: {e}", bike.name);
                return 1;
            }
        }
    }
    let mut j = serde_json::Map::new();
    for st in &studies {
        j.insert(st.bike.key.into(), to_json(st));
    }
    j.insert("notes".into(), json!(super::bicycle_report::NOTES.to_vec()));
    let mut j = Value::Object(j);
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("target/bicycle_suspension"));
    let files = match write_files(&studies, &j, &dir) {
        Ok(f) => f,
        Err(e) => {
            let _ = writeln!(err, "error: writing the report: {e}");
            return 1;
        }
    };
    if a.json {
        j["files"] = files.iter().map(|f| f.display().to_string()).collect();
        let _ = writeln!(out, "{j}");
    } else {
        let _ = write!(out, "{}", super::bicycle_report::summary(&studies));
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

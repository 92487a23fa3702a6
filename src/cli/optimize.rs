//! `optimize`: the parameters, within their bounds, that minimize the ISO 2631-1 `a_w` of a
//! point on an ISO 8608 road subject to a bound on the contacts' RMS deflection
//! ([`mbody_core::optimize`], SLSQP on exact gradients), for any model: the command line of
//! `mbody optimize FILE.mbd` (on the model evaluated from the file) and of the mud bike
//! example's `optimize` (on the generated model, with its choices as [`Defaults`]).
//!
//! `[--vary NAME[=LO:HI]]... [--comfort POINT] [--road C] [--speed V] [--wheelbase F,R]
//! [--pin NAME]... [--max-tire-deflection M | --no-bound] [--contact NAME]... [--set NAME=VALUE]...
//! [--panels N] [--order N] [--max-evaluations N] [--json] [--help]`; an option the defaults
//! fill may be left out, the others are needed (a model file has no defaults).
//!
//! **What the bound applies to.** `--max-tire-deflection M` bounds the RMS deflection deviation
//! of every contact the model declares (`contact NAME deflection ...`), each its own
//! constraint; `--contact NAME` (repeatable) bounds the named ones only. A bound on a model
//! without contacts, a `--contact` that names none of them or one given with `--no-bound` is
//! a usage error; the printed result lists every bounded contact's RMS deflection.
//!
//! Prints the start and the optimum (the design, `a_w`, the bounded contacts' RMS deflections),
//! the gradient and the KKT residual at the optimum, the active constraints with their
//! multipliers, the iterations and the evaluations; `--json` prints the same as one object.
//! Exit code 0 done, 2 a bad command line or a problem without an answer (an unknown parameter
//! or contact, bounds outside a declared range, a model whose gradients cannot be computed
//! such as a free rolling direction that is not pinned, an infeasible bound: the message says
//! which), 1 an analysis failed on the way.

use std::io::Write;

use mbody_core::derivatives::ParameterDerivatives;
use mbody_core::optimize::{
    Active, DesignProblem, Evaluation, OptimizeError, OptimizeOptions, Optimum, Variable,
};
use mbody_core::{AnalysisError, RoadClass, validate_parameters};
use serde_json::{Value, json};

/// What a program fixes for its model: the values of the options left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Defaults {
    /// The command for the usage text (`mbody optimize FILE.mbd`, `mudbike optimize`).
    pub program: String,
    /// The design variables without `--vary` (empty: `--vary` is needed).
    pub vary: Vec<Variable>,
    /// The point without `--comfort` (`None`: `--comfort` is needed).
    pub comfort: Option<String>,
    /// The wheelbase points without `--wheelbase`.
    pub wheelbase: Option<(String, String)>,
    /// The pinned coordinates without `--pin`.
    pub pin: Vec<String>,
    /// The deflection bound without `--max-tire-deflection` or `--no-bound` (m; `None`: no
    /// bound).
    pub bound: Option<f64>,
    /// The road class without `--road`.
    pub road: RoadClass,
    /// The speed without `--speed` (m/s).
    pub speed: f64,
}

impl Defaults {
    /// No choice made: `--vary` and `--comfort` needed, no bound unless asked, class C at
    /// 5 m/s.
    pub fn none(program: &str) -> Self {
        Defaults {
            program: program.to_string(),
            vary: Vec::new(),
            comfort: None,
            wheelbase: None,
            pin: Vec::new(),
            bound: None,
            road: RoadClass::C,
            speed: 5.0,
        }
    }
}

/// A parsed `optimize` command line.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeArgs {
    /// The variables (`--vary`, or the defaults').
    pub vary: Vec<Variable>,
    /// The point whose `a_w` is minimized (`--comfort`).
    pub comfort: String,
    /// `--wheelbase FRONT,REAR`.
    pub wheelbase: Option<(String, String)>,
    /// `--pin`.
    pub pin: Vec<String>,
    /// `--road`.
    pub road: RoadClass,
    /// `--speed`.
    pub speed: f64,
    /// `--max-tire-deflection`, `None` with `--no-bound`.
    pub bound: Option<f64>,
    /// `--contact`: the bounded contacts (empty: all).
    pub contacts: Vec<String>,
    /// `--set` pairs.
    pub set: Vec<(String, f64)>,
    /// `--panels`.
    pub panels: usize,
    /// `--order`: nodes per panel.
    pub order: usize,
    /// `--max-evaluations`.
    pub max_evaluations: usize,
    /// `--json`.
    pub json: bool,
    /// `--help`.
    pub help: bool,
}

fn variables_text(vary: &[Variable]) -> String {
    vary.iter()
        .map(|v| match v.bounds {
            Some((lo, hi)) => format!("{}={lo}:{hi}", v.name),
            None => v.name.clone(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The usage text.
pub fn usage(d: &Defaults) -> String {
    let default = |text: Option<String>| match text {
        Some(t) => format!("default {t}"),
        None => "needed".to_string(),
    };
    let vary = default((!d.vary.is_empty()).then(|| variables_text(&d.vary)));
    let comfort = default(d.comfort.clone());
    let wheelbase = default(d.wheelbase.as_ref().map(|(f, r)| format!("{f},{r}")));
    let pin = if d.pin.is_empty() {
        "default none".to_string()
    } else {
        format!("default {}", d.pin.join(", "))
    };
    let bound = match d.bound {
        Some(b) => format!("default {b}"),
        None => "default no bound".to_string(),
    };
    format!(
        "usage: {program} [--vary NAME[=LO:HI]]... [--comfort POINT] [--road C] [--speed V]\n\
         \x20      [--wheelbase FRONT,REAR] [--pin NAME]... [--max-tire-deflection M | --no-bound]\n\
         \x20      [--contact NAME]... [--set NAME=VALUE]... [--panels N] [--order N]\n\
         \x20      [--max-evaluations N] [--json]\n\n\
         Minimizes the ISO 2631-1 weighted RMS acceleration a_w (Wk, 0.5 to 80 Hz) of a point's\n\
         vertical motion on an ISO 8608 road over the chosen parameters within their bounds,\n\
         subject to each bounded contact's RMS deflection <= a bound, by SLSQP on exact\n\
         gradients (a second road input delayed by the wheelbase over the speed).\n\n\
         --vary NAME=LO:HI        a design variable and its bounds (SI), repeatable; NAME alone\n\
         \x20                        takes the range the model declares ({vary})\n\
         --comfort POINT          the point whose a_w is minimized, as the study names it\n\
         \x20                        (body.point) ({comfort})\n\
         --road C                 ISO 8608 road class A to E (default {road:?})\n\
         --speed V                speed in m/s (default {speed})\n\
         --wheelbase FRONT,REAR   the points whose horizontal distance at each design's\n\
         \x20                        equilibrium delays the second input; needed by a model of\n\
         \x20                        two inputs ({wheelbase})\n\
         --pin NAME               hold a coordinate in the equilibrium and its shift (a rolling\n\
         \x20                        wheel's angle), repeatable ({pin})\n\
         --max-tire-deflection M  the bound on each bounded contact's RMS deflection in m\n\
         \x20                        ({bound})\n\
         --no-bound               no deflection bound\n\
         --contact NAME           bound this contact only, repeatable (default every contact\n\
         \x20                        of the model)\n\
         --set NAME=VALUE         set a model parameter (SI); the start is the parameters' values\n\
         --panels N, --order N    Gauss-Legendre panels per piece of the band and nodes per\n\
         \x20                        panel (default 4 and 8)\n\
         --max-evaluations N      most evaluations of the model (default 200)\n\
         --json                   print one JSON object\n\n\
         exit codes: 0 done, 1 an analysis failed, 2 a bad command line or a problem without an\n\
         answer (the message says which)\n",
        program = d.program,
        road = d.road,
        speed = d.speed,
    )
}

fn number(option: &str, text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{option} needs a finite number, got `{text}`")),
    }
}

fn count(option: &str, text: &str) -> Result<usize, String> {
    text.trim()
        .parse::<usize>()
        .map_err(|_| format!("{option} needs a whole number, got `{text}`"))
}

/// `NAME=LO:HI` or `NAME`.
fn variable(text: &str) -> Result<Variable, String> {
    let Some((name, range)) = text.split_once('=') else {
        return Ok(Variable {
            name: text.trim().to_string(),
            bounds: None,
        });
    };
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| format!("--vary needs NAME=LO:HI or NAME, got `{text}`"))?;
    Ok(Variable {
        name: name.trim().to_string(),
        bounds: Some((number("--vary LO", lo)?, number("--vary HI", hi)?)),
    })
}

fn road(text: &str) -> Result<RoadClass, String> {
    match text.trim() {
        "A" | "a" => Ok(RoadClass::A),
        "B" | "b" => Ok(RoadClass::B),
        "C" | "c" => Ok(RoadClass::C),
        "D" | "d" => Ok(RoadClass::D),
        "E" | "e" => Ok(RoadClass::E),
        other => Err(format!(
            "--road: `{other}` is no ISO 8608 road class: use a letter A to E"
        )),
    }
}

/// Parses the arguments after `optimize` (and the file), the defaults filling what is left out.
pub fn parse(args: &[String], defaults: &Defaults) -> Result<OptimizeArgs, String> {
    let (mut vary, mut comfort, mut wheelbase, mut pin) = (Vec::new(), None, None, Vec::new());
    let mut a = OptimizeArgs {
        vary: Vec::new(),
        comfort: String::new(),
        wheelbase: None,
        pin: Vec::new(),
        road: defaults.road,
        speed: defaults.speed,
        bound: defaults.bound,
        contacts: Vec::new(),
        set: Vec::new(),
        panels: 4,
        order: 8,
        max_evaluations: 200,
        json: false,
        help: false,
    };
    let mut no_bound = false;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| -> Result<String, String> {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{name} needs a value"))
        };
        match arg.as_str() {
            "--vary" => vary.push(variable(&value("--vary")?)?),
            "--comfort" => comfort = Some(value("--comfort")?.trim().to_string()),
            "--road" => a.road = road(&value("--road")?)?,
            "--speed" => a.speed = number("--speed", &value("--speed")?)?,
            "--wheelbase" => {
                let v = value("--wheelbase")?;
                let (f, r) = v
                    .split_once(',')
                    .ok_or_else(|| format!("--wheelbase needs FRONT,REAR, got `{v}`"))?;
                wheelbase = Some((f.trim().to_string(), r.trim().to_string()));
            }
            "--pin" => pin.push(value("--pin")?.trim().to_string()),
            "--max-tire-deflection" => {
                a.bound = Some(number(
                    "--max-tire-deflection",
                    &value("--max-tire-deflection")?,
                )?)
            }
            "--no-bound" => no_bound = true,
            "--contact" => a.contacts.push(value("--contact")?.trim().to_string()),
            "--set" => {
                let v = value("--set")?;
                let (name, val) = v
                    .split_once('=')
                    .ok_or_else(|| format!("--set needs NAME=VALUE, got `{v}`"))?;
                a.set.push((
                    name.trim().to_string(),
                    number(&format!("--set {name}"), val)?,
                ));
            }
            "--panels" => a.panels = count("--panels", &value("--panels")?)?,
            "--order" => a.order = count("--order", &value("--order")?)?,
            "--max-evaluations" => {
                a.max_evaluations = count("--max-evaluations", &value("--max-evaluations")?)?
            }
            "--json" => a.json = true,
            "--help" | "-h" => a.help = true,
            other => {
                return Err(format!(
                    "unknown option `{other}`; the options are --vary, --comfort, --road, \
                     --speed, --wheelbase, --pin, --max-tire-deflection, --no-bound, \
                     --contact, --set, --panels, --order, --max-evaluations, --json, --help"
                ));
            }
        }
    }
    if a.help {
        return Ok(a);
    }
    if no_bound {
        if args.iter().any(|x| x == "--max-tire-deflection") {
            return Err(
                "--no-bound and --max-tire-deflection contradict each other: give one".into(),
            );
        }
        if !a.contacts.is_empty() {
            return Err("--contact names a bounded contact, but --no-bound bounds none".into());
        }
        a.bound = None;
    }
    if !a.contacts.is_empty() && a.bound.is_none() {
        return Err(
            "--contact names a bounded contact: give the bound with --max-tire-deflection M".into(),
        );
    }
    a.vary = if vary.is_empty() {
        defaults.vary.clone()
    } else {
        vary
    };
    if a.vary.is_empty() {
        return Err(
            "no design variable: name one with --vary NAME=LO:HI (or NAME for its declared range)"
                .into(),
        );
    }
    a.comfort = comfort
        .or_else(|| defaults.comfort.clone())
        .ok_or_else(|| {
            "no comfort point: name the point whose a_w is minimized with --comfort POINT"
                .to_string()
        })?;
    a.wheelbase = wheelbase.or_else(|| defaults.wheelbase.clone());
    a.pin = if pin.is_empty() {
        defaults.pin.clone()
    } else {
        pin
    };
    Ok(a)
}

/// The problem of `args`.
pub fn options(args: &OptimizeArgs) -> OptimizeOptions {
    let mut o = OptimizeOptions::new(args.vary.clone(), &args.comfort, args.road, args.speed);
    o.objective.wheelbase = args.wheelbase.clone();
    o.pinned = args.pin.clone();
    o.max_tire_deflection = args.bound;
    o.contacts = args.contacts.clone();
    o.panels = args.panels;
    o.order = args.order;
    o.max_evaluations = args.max_evaluations;
    o
}

fn design(names: &[String], x: &[f64]) -> String {
    names
        .iter()
        .zip(x)
        .map(|(n, v)| format!("{n} = {v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn tires(contacts: &[String], s: &[f64]) -> String {
    if contacts.is_empty() {
        return "none bounded".to_string();
    }
    contacts
        .iter()
        .zip(s)
        .map(|(c, v)| format!("{c} {:.6} mm", v * 1e3))
        .collect::<Vec<_>>()
        .join(", ")
}

fn active_name(o: &Optimum, a: &Active) -> String {
    match a {
        Active::Lower(i) => format!("{} at its lower bound {}", o.names[*i], o.bounds[*i].0),
        Active::Upper(i) => format!("{} at its upper bound {}", o.names[*i], o.bounds[*i].1),
        Active::TireDeflection(c) => format!(
            "{}'s RMS deflection at the bound {} m",
            o.contacts[*c],
            o.max_tire_deflection.unwrap_or(f64::NAN)
        ),
    }
}

/// The summary text of an optimum.
pub fn summary(o: &Optimum, args: &OptimizeArgs, seconds: f64) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "Minimize the a_w (Wk) of {} on an ISO 8608 class {:?} road at {} m/s{}\n",
        args.comfort,
        args.road,
        args.speed,
        match o.max_tire_deflection {
            Some(b) => format!(
                ", the RMS deflection of {} <= {} mm",
                o.contacts.join(", "),
                b * 1e3
            ),
            None => String::new(),
        }
    ));
    for (n, (lo, hi)) in o.names.iter().zip(&o.bounds) {
        s.push_str(&format!("  {n} in [{lo}, {hi}]\n"));
    }
    for (label, e) in [("start", &o.start), ("optimum", &o.optimum)] {
        s.push_str(&format!(
            "{label:>8}: {}\n          a_w {:.6} m/s², RMS tire deflection {}\n",
            design(&o.names, &e.values),
            e.weighted_rms,
            tires(&o.contacts, &e.tire_rms)
        ));
    }
    if let Some(g) = &o.optimum.gradient {
        let d: Vec<String> = o
            .names
            .iter()
            .zip(&g.weighted_rms)
            .map(|(n, d)| format!("d a_w/d {n} = {d:.4e}"))
            .collect();
        s.push_str(&format!("gradient at the optimum: {}\n", d.join(", ")));
    }
    s.push_str(&format!(
        "KKT residual {:.2e} (scaled: relative a_w per unit fraction of the ranges)\n",
        o.kkt_residual
    ));
    let active: Vec<String> = o.active.iter().map(|a| active_name(o, a)).collect();
    s.push_str(&format!(
        "active constraints: {}\n",
        if active.is_empty() {
            "none".to_string()
        } else {
            active.join("; ")
        }
    ));
    if !o.multipliers.is_empty() {
        let m: Vec<String> = o.multipliers.iter().map(|m| format!("{m:.4e}")).collect();
        s.push_str(&format!("tire multipliers (scaled): {}\n", m.join(", ")));
    }
    s.push_str(&format!(
        "{} iterations, {} evaluations ({}), {} + {} fixed nodes; adaptive a_w at the optimum \
         {:.6} m/s²; {:.2} s\n",
        o.iterations,
        o.evaluations,
        o.status,
        o.nodes.0,
        o.nodes.1,
        o.adaptive_weighted_rms,
        seconds
    ));
    s
}

/// The JSON object of an optimum.
pub fn to_json(o: &Optimum, args: &OptimizeArgs, seconds: f64) -> Value {
    let eval = |e: &Evaluation| {
        let values: serde_json::Map<String, Value> = o
            .names
            .iter()
            .cloned()
            .zip(e.values.iter().map(|v| json!(v)))
            .collect();
        let tire_rms: serde_json::Map<String, Value> = o
            .contacts
            .iter()
            .cloned()
            .zip(e.tire_rms.iter().map(|v| json!(v)))
            .collect();
        json!({
            "values": values,
            "a_w": e.weighted_rms,
            "tire_rms": tire_rms,
            "gradient": e.gradient.as_ref().map(|g| json!({
                "a_w": g.weighted_rms,
                "tire_rms": g.tire_rms,
            })),
        })
    };
    let active: Vec<Value> = o
        .active
        .iter()
        .map(|a| match a {
            Active::Lower(i) => json!({"kind": "lower", "parameter": o.names[*i]}),
            Active::Upper(i) => json!({"kind": "upper", "parameter": o.names[*i]}),
            Active::TireDeflection(c) => {
                json!({"kind": "tire_deflection", "contact": o.contacts[*c]})
            }
        })
        .collect();
    let variables: Vec<Value> = o
        .names
        .iter()
        .zip(&o.bounds)
        .map(|(n, b)| json!({"name": n, "lo": b.0, "hi": b.1}))
        .collect();
    json!({
        "objective": {
            "point": args.comfort,
            "weighting": "Wk",
            "road": format!("{:?}", args.road),
            "speed": args.speed,
        },
        "variables": variables,
        "max_tire_deflection": o.max_tire_deflection,
        "contacts": o.contacts,
        "start": eval(&o.start),
        "optimum": eval(&o.optimum),
        "adaptive_a_w": o.adaptive_weighted_rms,
        "kkt_residual": o.kkt_residual,
        "active": active,
        "multipliers": o.multipliers,
        "iterations": o.iterations,
        "evaluations": o.evaluations,
        "status": o.status,
        "nodes": [o.nodes.0, o.nodes.1],
        "seconds": seconds,
    })
}

/// Runs `optimize` on `model` (see the module docs) with the arguments after the subcommand
/// (and the file); returns the exit code.
pub fn main<M: ParameterDerivatives>(
    model: &M,
    defaults: &Defaults,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let parsed = match parse(args, defaults) {
        Ok(a) => a,
        Err(e) => {
            let _ = writeln!(err, "error: {e}\n\n{}", usage(defaults));
            return 2;
        }
    };
    if parsed.help {
        let _ = write!(out, "{}", usage(defaults));
        return 0;
    }
    let mut p = model.params();
    if let Err(e) = crate::cli::apply_sets(&mut p, &parsed.set) {
        let _ = writeln!(err, "error: {e}");
        return 2;
    }
    if let Err(e) = validate_parameters(model, &p) {
        let _ = writeln!(err, "error: --set: {e}");
        return 2;
    }
    let t = std::time::Instant::now();
    let result = DesignProblem::new(model, &p, &options(&parsed)).and_then(|d| d.minimize());
    let seconds = t.elapsed().as_secs_f64();
    match result {
        Ok(o) => {
            let text = if parsed.json {
                format!("{}\n", to_json(&o, &parsed, seconds))
            } else {
                summary(&o, &parsed, seconds)
            };
            let _ = write!(out, "{text}");
            0
        }
        Err(e) => {
            let _ = writeln!(err, "error: {e}");
            match e {
                // A point or coordinate the model lacks is the command line's fault.
                OptimizeError::Analysis(
                    AnalysisError::UnknownPoint { .. } | AnalysisError::UnknownCoordinate { .. },
                ) => 2,
                OptimizeError::Analysis(_) | OptimizeError::Optimizer { .. } => 1,
                _ => 2,
            }
        }
    }
}

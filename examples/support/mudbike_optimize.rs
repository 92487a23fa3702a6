//! `mudbike optimize`: the suspension damping that minimizes the rider's ISO 2631-1 `a_w` on an
//! ISO 8608 road, subject to a bound on the RMS tire deflection ([`mbody::core::optimize`]).
//!
//! `optimize [--vary NAME=LO:HI]... [--road C] [--speed V] [--max-tire-deflection M | --no-bound]
//! [--set NAME=VALUE]... [--panels N] [--order N] [--max-evaluations N] [--json] [--help]`.
//! Prints the start and the optimum (the design, `a_w`, every tire's RMS deflection), the KKT
//! residual at the optimum, the active constraints with their multipliers, the iterations and the
//! evaluations; `--json` prints the same as one object. Exit code 0 done, 2 a bad command line or
//! a problem without an answer (an unknown parameter, empty bounds, an infeasible bound: the
//! message says which), 1 an analysis failed.

use std::io::Write;

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::optimize::{
    Active, DesignProblem, OptimizeError, OptimizeOptions, Optimum, Variable,
};
use mbody::core::{Parameters, RoadClass, validate_parameters};
use serde_json::{Value, json};

/// The design variables without `--vary`: the front suspension's and the rear arm's damping.
pub const DEFAULT_VARY: [(&str, f64, f64); 2] = [("c_sus", 500.0, 2e4), ("c_arm", 100.0, 5e3)];

/// The RMS tire deflection bound without `--max-tire-deflection` (m): the rear tire's at the
/// model's own damping (2.5407 mm on class C at 5 m/s), so that the damping may not buy comfort
/// with a larger rear tire deflection.
pub const DEFAULT_BOUND: f64 = 0.00254;

/// A parsed `optimize` command line.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeArgs {
    /// The variables (`--vary`, or [`DEFAULT_VARY`]).
    pub vary: Vec<Variable>,
    /// `--road`.
    pub road: RoadClass,
    /// `--speed`.
    pub speed: f64,
    /// `--max-tire-deflection`, `None` with `--no-bound`.
    pub bound: Option<f64>,
    /// `--set` pairs.
    pub set: Vec<(String, f64)>,
    /// `--panels`, `--order`, `--max-evaluations`.
    pub panels: usize,
    /// Nodes per panel.
    pub order: usize,
    /// Most evaluations.
    pub max_evaluations: usize,
    /// `--json`.
    pub json: bool,
    /// `--help`.
    pub help: bool,
}

/// The usage text.
pub fn usage() -> String {
    let vary: Vec<String> = DEFAULT_VARY
        .iter()
        .map(|(n, lo, hi)| format!("{n}={lo}:{hi}"))
        .collect();
    format!(
        "usage: mudbike optimize [--vary NAME=LO:HI]... [--road C] [--speed V]\n\
         \x20                      [--max-tire-deflection M | --no-bound] [--set NAME=VALUE]...\n\
         \x20                      [--panels N] [--order N] [--max-evaluations N] [--json]\n\n\
         Minimizes the rider's ISO 2631-1 weighted RMS acceleration a_w (Wk, 0.5 to 80 Hz) on an\n\
         ISO 8608 road over the chosen parameters within their bounds, subject to every tire's\n\
         RMS deflection <= a bound, by SLSQP on exact gradients (the rear input delayed by the\n\
         wheelbase over the speed, the front tire's rotation pinned).\n\n\
         --vary NAME=LO:HI        a design variable and its bounds (SI), repeatable; NAME alone\n\
         \x20                        takes the range the model declares (default {vary})\n\
         --road C                 ISO 8608 road class A to E (default C)\n\
         --speed V                speed in m/s (default 5)\n\
         --max-tire-deflection M  the bound on every tire's RMS deflection in m (default {b})\n\
         --no-bound               no tire deflection bound\n\
         --set NAME=VALUE         set a model parameter (SI); the start is the parameters' values\n\
         --panels N, --order N    Gauss-Legendre panels per piece of the band and nodes per\n\
         \x20                        panel (default 4 and 8)\n\
         --max-evaluations N      most evaluations of the model (default 200)\n\
         --json                   print one JSON object\n",
        vary = vary.join(" "),
        b = DEFAULT_BOUND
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

/// Parses the arguments after `optimize`.
pub fn parse(args: &[String]) -> Result<OptimizeArgs, String> {
    let mut a = OptimizeArgs {
        vary: Vec::new(),
        road: RoadClass::C,
        speed: 5.0,
        bound: Some(DEFAULT_BOUND),
        set: Vec::new(),
        panels: 4,
        order: 8,
        max_evaluations: 200,
        json: false,
        help: false,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| -> Result<String, String> {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{name} needs a value"))
        };
        match arg.as_str() {
            "--vary" => a.vary.push(variable(&value("--vary")?)?),
            "--road" => {
                a.road = match value("--road")?.trim() {
                    "A" | "a" => RoadClass::A,
                    "B" | "b" => RoadClass::B,
                    "C" | "c" => RoadClass::C,
                    "D" | "d" => RoadClass::D,
                    "E" | "e" => RoadClass::E,
                    other => {
                        return Err(format!(
                            "--road: `{other}` is no ISO 8608 road class: use a letter A to E"
                        ));
                    }
                }
            }
            "--speed" => a.speed = number("--speed", &value("--speed")?)?,
            "--max-tire-deflection" => {
                a.bound = Some(number(
                    "--max-tire-deflection",
                    &value("--max-tire-deflection")?,
                )?)
            }
            "--no-bound" => a.bound = None,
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
                    "unknown option `{other}`; the options are --vary, --road, --speed, \
                     --max-tire-deflection, --no-bound, --set, --panels, --order, \
                     --max-evaluations, --json, --help"
                ));
            }
        }
    }
    if a.vary.is_empty() {
        a.vary = DEFAULT_VARY
            .iter()
            .map(|(n, lo, hi)| Variable {
                name: n.to_string(),
                bounds: Some((*lo, *hi)),
            })
            .collect();
    }
    Ok(a)
}

/// The options of the mud bike's problem: the rider on `args`' road and speed, the rear input
/// delayed by the tires' wheelbase, the front tire's rotation pinned.
pub fn options(args: &OptimizeArgs) -> OptimizeOptions {
    let mut o = OptimizeOptions::new(args.vary.clone(), "rider", args.road, args.speed);
    o.objective.wheelbase = Some(("front_tire".into(), "rear_tire".into()));
    o.pinned = vec!["th_tF".into()];
    o.max_tire_deflection = args.bound;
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
pub fn summary(o: &Optimum, road: RoadClass, speed: f64, seconds: f64) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "Minimize the rider's a_w (Wk) on an ISO 8608 class {road:?} road at {speed} m/s{}\n",
        match o.max_tire_deflection {
            Some(b) => format!(", every tire's RMS deflection <= {} mm", b * 1e3),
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
pub fn to_json(o: &Optimum, road: RoadClass, speed: f64, seconds: f64) -> Value {
    let eval = |e: &mbody::core::optimize::Evaluation| {
        json!({
            "values": o.names.iter().cloned().zip(e.values.iter().map(|v| json!(v))).collect::<serde_json::Map<String, Value>>(),
            "a_w": e.weighted_rms,
            "tire_rms": o.contacts.iter().cloned().zip(e.tire_rms.iter().map(|v| json!(v))).collect::<serde_json::Map<String, Value>>(),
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
    json!({
        "objective": {"point": "rider", "weighting": "Wk", "road": format!("{road:?}"), "speed": speed},
        "variables": o.names.iter().zip(&o.bounds).map(|(n, b)| json!({"name": n, "lo": b.0, "hi": b.1})).collect::<Vec<_>>(),
        "max_tire_deflection": o.max_tire_deflection,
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

/// Runs `optimize` (see the module docs); returns the exit code.
pub fn main<M: ParameterDerivatives>(
    model: &M,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let parsed = match parse(args) {
        Ok(a) => a,
        Err(e) => {
            let _ = writeln!(err, "error: {e}\n\n{}", usage());
            return 2;
        }
    };
    if parsed.help {
        let _ = write!(out, "{}", usage());
        return 0;
    }
    let mut p = model.params();
    for (name, v) in &parsed.set {
        if let Err(e) = p.set(name, *v) {
            let _ = writeln!(err, "error: --set: {e}");
            return 2;
        }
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
            if parsed.json {
                let _ = writeln!(out, "{}", to_json(&o, parsed.road, parsed.speed, seconds));
            } else {
                let _ = write!(out, "{}", summary(&o, parsed.road, parsed.speed, seconds));
            }
            0
        }
        Err(e) => {
            let _ = writeln!(err, "error: {e}");
            match e {
                OptimizeError::Analysis(_) | OptimizeError::Optimizer { .. } => 1,
                _ => 2,
            }
        }
    }
}

//! `sensitivity [--set NAME=VALUE]... [--pin NAME]... [--json]`: the exact first derivatives,
//! with respect to every parameter, of the static equilibrium, the undamped natural frequencies,
//! the exact damped poles and, for a model with closed loops, the joints' multipliers
//! ([`mbody_core::sensitivity`], on any model with the compiler's parameter derivatives: the
//! model evaluated from a file for `mbody sensitivity FILE.mbd` ([`Form::File`]), an example's
//! generated model for `mudbike sensitivity` ([`Form::Compiled`])).
//!
//! The equilibrium moves with the parameter and moves `M`, `C`, `K` with it; for a simple
//! elastic mode `dω²/dp = φᵀ(dK − ω² dM)φ` (`φᵀMφ = 1`) and `df/dp = dω²/dp / (4π ω)`; for a
//! simple damped pole `ds/dp = −yᵀ(s² dM + s dC + dK)x / yᵀ(2sM + C)x`. Of the pole `s = σ + iω_d`,
//! with `r = |s|`, the natural frequency `f_n = r/2π` and the damping ratio `ζ = −σ/r` have
//!
//! ```text
//! dr = (σ dσ + ω_d dω_d) / r,    dζ = −dσ / r + σ dr / r².
//! ```
//!
//! With closed loops (`M q̈ + Φ_qᵀ λ = Q`, `Φ(q) = 0`) the equilibrium's shift comes from the
//! bordered system of [`mbody_core::sensitivity::loops`], which gives the multipliers' shift
//! `dλ/dp` with it: one row per loop equation (a pin's `x` and `y`, a slider's or a
//! constraint's one), the force that the joint's first body takes being `−λ` (a pin's in N).
//!
//! Where a parameter declares a range `[lo, hi]`, `(hi − lo) df/dp` is the change of the frequency
//! across the range to first order (Hz), comparable between parameters of different units; a
//! parameter without a range has no normalized value. Repeated roots (within
//! [`mbody_core::sensitivity::REPEATED_GAP`]) have no derivative and are marked; rigid modes
//! are left out.

use super::args::{EXIT_FAILED, EXIT_USAGE, Form, Parsed, pins, set_pair, split_flag};
use super::args::{emit, no_file, usage_error};
use mbody_core::derivatives::ParameterDerivatives;
use mbody_core::sensitivity::{FrequencySensitivity, PoleSensitivity, sensitivities};
use mbody_core::{
    EquilibriumOptions, Linearization, LoopInfo, LoopKind, ModeKind, Parameters, find_equilibrium,
    undamped_modes, validate_parameters,
};
use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The usage line of `command` (`mbody sensitivity`) in `form`.
pub fn usage(command: &str, form: Form) -> String {
    match form {
        Form::File => format!("{command} FILE.mbd [--set NAME=VALUE]... [--pin NAME]... [--json]"),
        Form::Compiled => format!("{command} [--set NAME=VALUE]... [--pin NAME]... [--json]"),
    }
}

/// The help text of `command` (`mbody sensitivity`, `mudbike sensitivity`) in `form`.
pub fn help(command: &str, form: Form) -> String {
    let model = match form {
        Form::File => "a model file",
        Form::Compiled => "the model",
    };
    format!(
        "\
Differentiates, exactly and with respect to every parameter, the static equilibrium (inputs at
0), the natural frequencies of the undamped modes and the exact damped poles of {model},
the equilibrium's shift moving M, C and K with it. Prints tables in SI units: d f / d p of each
elastic mode (Hz per SI unit of the parameter) and, for parameters that declare a range
`in [lo, hi]`, (hi - lo) d f / d p (Hz across the range, comparable between parameters); the
equilibrium shift d q0 / d p; the damped poles' natural frequency and damping ratio
derivatives; with closed loops, the joints' multipliers' shift d lambda / d p (a pin's force
on its first body is -lambda). Repeated roots have no derivative and are marked; rigid modes
are left out.

usage: {usage}

options:
  --set NAME=VALUE  set a parameter, SI, whatever unit the file writes it in
  --pin NAME        hold a coordinate in the equilibrium search and its shift (a rolling
                    wheel's angle, which makes K singular), repeatable
  --json            one JSON object: parameters, coordinates, equilibrium_shift (rows
                    coordinates, columns parameters), modes and poles with their derivatives,
                    one entry per parameter, and joint_multipliers (one per loop equation)
  -h, --help        this text

exit codes:
  0  done
  1  the model has errors, or the equilibrium or the derivatives failed (a stiffness singular
     along a direction that is not pinned, static forces that are not all potentials in a
     model with closed loops)
  2  the command line is wrong (an unknown option, parameter or coordinate, a value that is
     not a number, parameters that describe no physical model){file}",
        usage = usage(command, form),
        file = match form {
            Form::File => ", or the file cannot be read",
            Form::Compiled => "",
        },
    )
}

/// The options of one sensitivity run.
#[derive(Debug)]
pub struct Options {
    file: Option<PathBuf>,
    set: Vec<(String, f64)>,
    pin: Vec<String>,
    json: bool,
}

impl Options {
    /// Reads the arguments after `sensitivity`; the error is what is wrong with them (for
    /// [`usage_error`]).
    pub fn parse(args: &[String], form: Form) -> Result<Parsed<Options>, String> {
        let mut args = args.iter().cloned();
        let (mut file, mut set, mut pin, mut json) = (None, Vec::new(), Vec::new(), false);
        while let Some(a) = args.next() {
            let (flag, inline) = split_flag(&a, &["--set"]);
            let mut value = |name: &str| {
                inline
                    .clone()
                    .or_else(|| args.next())
                    .ok_or_else(|| format!("{name} needs a value"))
            };
            match flag.as_str() {
                "-h" | "--help" => return Ok(Parsed::Help),
                "--set" => set.push(set_pair(&value("--set")?)?),
                "--pin" => pin.push(value("--pin")?),
                "--json" if inline.is_none() => json = true,
                "--json" => return Err("--json takes no value".into()),
                o if o.starts_with('-') => {
                    return Err(format!(
                        "unknown option `{o}`: the options are --set, --pin, --json, --help"
                    ));
                }
                f if form == Form::Compiled => return Err(no_file(f)),
                f if file.is_none() => file = Some(PathBuf::from(f)),
                _ => return Err("one model file at a time".into()),
            }
        }
        if form == Form::File && file.is_none() {
            return Err("no model file given: name a `.mbd` file".into());
        }
        Ok(Parsed::Run(Options {
            file,
            set,
            pin,
            json,
        }))
    }

    /// The model file of [`Form::File`] (`None` for a compiled model).
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }
}

/// Runs `sensitivity` on the model compiled into a program (`mudbike sensitivity …`): reads
/// `args` (after `sensitivity`), prints the help or a usage error, or runs. `command` names it
/// in messages. Returns the exit code.
pub fn main<M: ParameterDerivatives>(
    model: &M,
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
        Ok(Parsed::Run(options)) => run(model, command, &options, out, err),
    }
}

/// `(d f_n, d ζ)` of the pole `s` for its derivative `ds` (see the module docs).
fn pole_derivatives(s: mbody_core::Complex<f64>, ds: mbody_core::Complex<f64>) -> (f64, f64) {
    let r = s.norm();
    let dr = (s.re * ds.re + s.im * ds.im) / r;
    (
        dr / (2.0 * std::f64::consts::PI),
        -ds.re / r + s.re * dr / (r * r),
    )
}

/// Runs the derivatives on `model` and prints them to `out`; errors go to `err`, headed by
/// `command` (`mbody sensitivity`). Returns the exit code.
pub fn run<M: ParameterDerivatives>(
    model: &M,
    command: &str,
    options: &Options,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let mut fail = |code: i32, m: String| {
        let _ = writeln!(err, "{command}: {m}");
        code
    };
    let mut p = model.params();
    let checked = super::apply_sets(&mut p, &options.set)
        .and_then(|()| validate_parameters(model, &p).map_err(|e| format!("--set: {e}")));
    if let Err(e) = checked {
        return fail(EXIT_USAGE, e);
    }
    let info = model.info();
    let pinned = match pins(info, &options.pin) {
        Ok(k) => k,
        Err(e) => return fail(EXIT_USAGE, e),
    };
    let mut eq_options = EquilibriumOptions::default();
    for name in &options.pin {
        eq_options = eq_options.pin(name);
    }
    let computed = find_equilibrium(model, &p, &eq_options)
        .and_then(|eq| Linearization::at_equilibrium(model, &p, &eq))
        .and_then(|lin| {
            let s = sensitivities(model, &p, &lin, &pinned)?;
            let f = s.frequencies(&lin)?;
            let poles = s.poles(&lin)?;
            let modes = undamped_modes(&lin)?;
            Ok((lin, s, f, poles, modes))
        });
    let (lin, sens, freqs, poles, modes) = match computed {
        Ok(c) => c,
        Err(e) => return fail(EXIT_FAILED, e.to_string()),
    };
    let kinds: Vec<ModeKind> = modes.modes.iter().map(|m| m.kind).collect();
    let values = p.values();
    let result = Tables {
        info,
        values: &values,
        lin: &lin,
        sens: &sens,
        freqs: &freqs,
        poles: &poles,
        kinds: &kinds,
        pinned: &options.pin,
    };
    let text = if options.json {
        format!("{}\n", result.json())
    } else {
        result.text()
    };
    emit(out, err, command, &text)
}

/// The derivatives with what names them.
struct Tables<'a> {
    info: &'a mbody_core::ModelInfo,
    values: &'a [f64],
    lin: &'a Linearization,
    sens: &'a mbody_core::sensitivity::Sensitivities,
    freqs: &'a [FrequencySensitivity],
    poles: &'a [PoleSensitivity],
    kinds: &'a [ModeKind],
    pinned: &'a [String],
}

fn loop_kind_name(k: LoopKind) -> &'static str {
    match k {
        LoopKind::Pin => "pin",
        LoopKind::Slider => "slider",
        LoopKind::Constraint => "constraint",
    }
}

fn kind_name(k: ModeKind) -> &'static str {
    match k {
        ModeKind::Elastic => "elastic",
        ModeKind::Rigid => "rigid",
        ModeKind::Unstable => "unstable",
    }
}

/// A table cell of a number.
fn cell(x: f64) -> String {
    // `+ 0.0` writes a negative zero as 0.
    format!("{:>12.4e}", x + 0.0)
}

impl Tables<'_> {
    /// The loop equations' multipliers, one per row of `Φ` in order: a label (`j.x`, `j.y` of
    /// a pin, the joint's name for a slider or a constraint), its joint, the pin's component,
    /// `λ` and `dλ/dp` (one per parameter). Empty for a tree model.
    #[allow(clippy::type_complexity)]
    fn multipliers(&self) -> Vec<(String, &LoopInfo, Option<&'static str>, f64, Vec<f64>)> {
        let Some(loops) = &self.sens.loops else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for l in &self.info.loops {
            for e in 0..l.equations {
                let row = l.first + e;
                let component = match (l.kind, e) {
                    (LoopKind::Pin, 0) => Some("x"),
                    (LoopKind::Pin, _) => Some("y"),
                    _ => None,
                };
                let label = component.map_or_else(|| l.name.clone(), |c| format!("{}.{c}", l.name));
                let d = loops.multipliers.row(row).iter().copied().collect();
                out.push((label, l, component, loops.lambda[row], d));
            }
        }
        out
    }

    fn frequency_hz(f: &FrequencySensitivity) -> f64 {
        f.omega_squared.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
    }

    fn json(&self) -> Value {
        let params: Vec<Value> = self
            .info
            .params
            .iter()
            .zip(self.values)
            .map(|(s, v)| {
                json!({
                    "name": s.name,
                    "unit": s.si_unit,
                    "value": v,
                    "range": s.range.map(|(lo, hi)| json!([lo, hi])),
                })
            })
            .collect();
        let coordinates: Vec<Value> = self
            .info
            .coordinates
            .iter()
            .zip(&self.lin.q0)
            .map(|(s, q)| json!({"name": s.name, "unit": s.si_unit, "q0": q}))
            .collect();
        let shift: Vec<Vec<f64>> = (0..self.sens.equilibrium.nrows())
            .map(|i| self.sens.equilibrium.row(i).iter().copied().collect())
            .collect();
        let normalized = |d: &[f64]| -> Vec<Option<f64>> {
            d.iter()
                .zip(&self.sens.range_scale)
                .map(|(v, s)| s.map(|s| v * s))
                .collect()
        };
        let modes: Vec<Value> = self
            .freqs
            .iter()
            .map(|f| {
                let kind = self.kinds[f.mode];
                let elastic = kind == ModeKind::Elastic && !f.repeated;
                json!({
                    "mode": f.mode + 1,
                    "kind": kind_name(kind),
                    "omega_squared": f.omega_squared,
                    "frequency_hz": (kind == ModeKind::Elastic).then(|| Self::frequency_hz(f)),
                    "repeated": f.repeated,
                    "d_omega_squared": (!f.repeated).then_some(&f.d_omega_squared),
                    "d_frequency_hz": elastic.then_some(&f.d_frequency_hz),
                    "normalized_d_frequency_hz": elastic.then(|| normalized(&f.d_frequency_hz)),
                })
            })
            .collect();
        let poles: Vec<Value> = self
            .poles
            .iter()
            .map(|ps| {
                let s = ps.pole;
                let d: Vec<(f64, f64)> = ps
                    .d_pole
                    .iter()
                    .map(|&ds| pole_derivatives(s, ds))
                    .collect();
                let given = |v: Vec<f64>| (!ps.repeated).then_some(v);
                json!({
                    "re": s.re,
                    "im": s.im,
                    "natural_frequency_hz": s.norm() / (2.0 * std::f64::consts::PI),
                    "damping_ratio": -s.re / s.norm(),
                    "repeated": ps.repeated,
                    "d_re": given(ps.d_pole.iter().map(|z| z.re).collect()),
                    "d_im": given(ps.d_pole.iter().map(|z| z.im).collect()),
                    "d_natural_frequency_hz": given(d.iter().map(|x| x.0).collect()),
                    "d_damping_ratio": given(d.iter().map(|x| x.1).collect()),
                })
            })
            .collect();
        let multipliers: Vec<Value> = self
            .multipliers()
            .into_iter()
            .map(|(label, loop_info, component, lambda, d)| {
                json!({
                    "label": label,
                    "joint": loop_info.name,
                    "kind": loop_kind_name(loop_info.kind),
                    "component": component,
                    "lambda": lambda,
                    "d_lambda": d,
                })
            })
            .collect();
        json!({
            "model": self.info.name,
            "pinned": self.pinned,
            "parameters": params,
            "coordinates": coordinates,
            "equilibrium_shift": shift,
            "modes": modes,
            "poles": poles,
            "joint_multipliers": multipliers,
        })
    }

    /// One table: a row per parameter, a column per `heads`, `value(k, c)` the cell of
    /// parameter `k` in column `c` (`None`: "repeated"); only the rows that `keep` admits.
    fn table(
        &self,
        s: &mut String,
        heads: &[String],
        value: impl Fn(usize, usize) -> Option<f64>,
        keep: impl Fn(usize) -> bool,
    ) {
        // A column is as wide as its head, at least a number's 12 characters.
        let widths: Vec<usize> = heads.iter().map(|h| h.chars().count().max(12)).collect();
        s.push_str(&format!("  {:<12} {:<10}", "parameter", "unit"));
        for h in heads {
            s.push_str(&format!(" {h:>12}"));
        }
        s.push('\n');
        for (k, sym) in self
            .info
            .params
            .iter()
            .enumerate()
            .filter(|(k, _)| keep(*k))
        {
            s.push_str(&format!("  {:<12} {:<10}", sym.name, sym.si_unit));
            for (c, &w) in widths.iter().enumerate() {
                let text = value(k, c).map_or("repeated".to_string(), cell);
                s.push_str(&format!(" {:>w$}", text.trim_start()));
            }
            s.push('\n');
        }
    }

    fn text(&self) -> String {
        let mut s = format!(
            "{}: exact derivatives at the equilibrium{}, per SI unit of each parameter\n",
            self.info.name,
            if self.pinned.is_empty() {
                String::new()
            } else {
                format!(" (pinned: {})", self.pinned.join(", "))
            }
        );
        let elastic: Vec<&FrequencySensitivity> = self
            .freqs
            .iter()
            .filter(|f| self.kinds[f.mode] == ModeKind::Elastic)
            .collect();
        let heads: Vec<String> = elastic
            .iter()
            .map(|f| format!("{:.4} Hz", Self::frequency_hz(f)))
            .collect();
        let d = |f: &FrequencySensitivity, k: usize| f.d_frequency_hz.get(k).copied();
        s.push_str("\nnatural frequencies, d f / d p (Hz per unit):\n");
        self.table(&mut s, &heads, |k, c| d(elastic[c], k), |_| true);
        let ranged = |k: usize| self.sens.range_scale[k].is_some();
        if (0..self.info.params.len()).any(ranged) {
            s.push_str("\nacross the declared ranges, (hi - lo) d f / d p (Hz):\n");
            self.table(
                &mut s,
                &heads,
                |k, c| Some(d(elastic[c], k)? * self.sens.range_scale[k]?),
                ranged,
            );
        }
        for f in self
            .freqs
            .iter()
            .filter(|f| self.kinds[f.mode] != ModeKind::Elastic)
        {
            s.push_str(&format!(
                "mode {} is {} (omega^2 = {:.4e} 1/s^2): its d omega^2 / d p is in --json\n",
                f.mode + 1,
                kind_name(self.kinds[f.mode]),
                f.omega_squared
            ));
        }
        let coords: Vec<String> = self
            .info
            .coordinates
            .iter()
            .map(|c| format!("{} [{}]", c.name, c.si_unit))
            .collect();
        s.push_str("\nequilibrium shift, d q0 / d p (coordinate unit per unit):\n");
        self.table(
            &mut s,
            &coords,
            |k, c| Some(self.sens.equilibrium[(c, k)]),
            |_| true,
        );
        if !self.poles.is_empty() {
            let heads: Vec<String> = self
                .poles
                .iter()
                .map(|p| format!("{:.4} Hz", p.pole.norm() / (2.0 * std::f64::consts::PI)))
                .collect();
            let pd = |c: usize, k: usize| {
                let p = &self.poles[c];
                p.d_pole.get(k).map(|&ds| pole_derivatives(p.pole, ds))
            };
            s.push_str("\ndamped poles, natural frequency |s|/2pi: d f_n / d p (Hz per unit):\n");
            self.table(&mut s, &heads, |k, c| pd(c, k).map(|x| x.0), |_| true);
            s.push_str("\ndamped poles, damping ratio -Re s/|s|: d zeta / d p (per unit):\n");
            self.table(&mut s, &heads, |k, c| pd(c, k).map(|x| x.1), |_| true);
        }
        let multipliers = self.multipliers();
        if !multipliers.is_empty() {
            s.push_str(
                "\njoint multipliers lambda at the equilibrium (a pin's force on its first body \
                 is -lambda, N):\n",
            );
            for (label, _, _, lambda, _) in &multipliers {
                s.push_str(&format!("  {label:<24} {}\n", cell(*lambda)));
            }
            let heads: Vec<String> = multipliers.iter().map(|m| m.0.clone()).collect();
            s.push_str("\njoint multipliers' shift, d lambda / d p (SI per unit):\n");
            self.table(&mut s, &heads, |k, c| Some(multipliers[c].4[k]), |_| true);
        }
        s
    }
}

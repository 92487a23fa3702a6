//! Sweeps: every case of a [`Design`] through the modal analyses, on all cores.
//!
//! A case sets its factors' values on a copy of the base parameters, checks that they describe
//! a physical model ([`validate_parameters`]: finite, inside every declared range, positive
//! masses, positive definite `M`), and computes the static equilibrium, the linearization about
//! it, the undamped modes (frequencies `ω_r/2π`, modal damping ratios `ζ_r = x_rᵀCx_r / 2ω_r` of
//! the mass-normalized shapes) and the exact damped poles (natural frequencies `|λ|/2π` and
//! damping ratios `−Re λ/|λ|` of the oscillatory pairs), and on request the peaks of an ideal
//! step response ([`step_peak_value`]: the signed largest deviation of every coordinate after a
//! step of one input, located on a sample grid and refined by Newton's method, and its time) and
//! the ISO 2631-1 ride comfort on an ISO 8608 road ([`comfort()`]: the weighted RMS acceleration
//! `a_w` of a point and its unweighted RMS), the second input delayed by the wheelbase over the
//! speed where the wheelbase is the horizontal distance of two points at the case's equilibrium.
//! A case that fails records its error and
//! the sweep goes on. Cases run in parallel on a rayon thread pool; each is a pure function of the
//! design, its index and the base parameters, so a sweep gives the same numbers on one thread or
//! many, and a shard ([`Design::shard`]) the same as the whole design restricted to it.
//!
//! [`write_csv`] writes one row per case (RFC 4180: a header line, comma-separated, an error
//! message quoted), factor columns named with their SI unit.

use std::io::{self, Write};
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::comfort::{ComfortOptions, comfort};
use crate::design::Design;
use crate::equilibrium::{EquilibriumOptions, find_equilibrium};
use crate::linearize::Linearization;
use crate::model::{Model, Parameters};
use crate::modes::{ModeKind, damped_modes, undamped_modes};
use crate::response::PointJacobian;
use crate::sensitivity::response::{StepPeakOptions, step_peak_value};
use crate::validate::validate_parameters;

/// What a sweep computes, beyond the equilibrium and the undamped modes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepOptions {
    /// The equilibrium search of every case (pinned coordinates, tolerances).
    pub equilibrium: EquilibriumOptions,
    /// Also the exact damped poles.
    pub damped: bool,
    /// Worker threads; `None`: one per core.
    pub threads: Option<usize>,
    /// Also the peaks of a step response of every coordinate.
    pub step: Option<SweepStep>,
    /// Also the ride comfort.
    pub comfort: Option<SweepComfort>,
}

/// The step response of [`SweepOptions::step`]: an ideal step of one input, followed over a
/// window.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStep {
    /// The input that steps (its index).
    pub input: usize,
    /// The step height (the input's SI unit).
    pub height: f64,
    /// The end of the window (s).
    pub t_end: f64,
    /// Sample intervals over the window for locating each peak.
    pub samples: usize,
}

/// The ride comfort of [`SweepOptions::comfort`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepComfort {
    /// The point, road, speed, weighting and band; its delays are used as they are unless
    /// `wheelbase` is given.
    pub options: ComfortOptions,
    /// The front and rear points whose horizontal distance `L` at the case's equilibrium makes
    /// the delays `[0, L / v]` of a model with two inputs (front and rear road).
    pub wheelbase: Option<(String, String)>,
}

/// The peak of one coordinate's step response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CasePeak {
    /// The time of the peak (s).
    pub time: f64,
    /// The signed deviation from equilibrium at the peak (SI).
    pub value: f64,
}

/// The ride comfort of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseComfort {
    /// The ISO 2631-1 weighted RMS acceleration `a_w` (m/s²).
    pub weighted_rms: f64,
    /// The unweighted RMS acceleration over the band (m/s²).
    pub rms: f64,
}

/// One undamped mode of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseMode {
    /// Its kind.
    pub kind: ModeKind,
    /// `ω/2π` (Hz) of an elastic mode, 0 otherwise.
    pub frequency_hz: f64,
    /// `ζ = xᵀCx / 2ω` of an elastic mode.
    pub damping_ratio: Option<f64>,
}

/// The results of a case that could be computed.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutputs {
    /// The equilibrium coordinates (SI).
    pub equilibrium: Vec<f64>,
    /// The undamped modes, ascending in `ω²`.
    pub modes: Vec<CaseMode>,
    /// The oscillatory damped poles as (natural frequency Hz, damping ratio), ascending; empty
    /// unless [`SweepOptions::damped`].
    pub poles: Vec<(f64, f64)>,
    /// The step-response peak of every coordinate; empty unless [`SweepOptions::step`].
    pub step_peaks: Vec<CasePeak>,
    /// The ride comfort, if [`SweepOptions::comfort`].
    pub comfort: Option<CaseComfort>,
}

/// One case: its index, its factor values (SI) and its results or why there are none.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The case index in the design.
    pub index: usize,
    /// The factor values, in the order of the design's factors.
    pub values: Vec<f64>,
    /// The results, or the error that stopped the case.
    pub outcome: Result<CaseOutputs, String>,
}

/// Runs case `index` of `design` (see the module docs).
pub fn run_case<M: Model>(
    model: &M,
    base: &M::Params,
    design: &Design,
    index: usize,
    options: &SweepOptions,
) -> CaseResult {
    let values = design.case(index).unwrap_or_default();
    let outcome = (|| {
        let values = design.case(index).map_err(|e| e.to_string())?;
        let mut p = base.clone();
        for (f, v) in design.factors().iter().zip(values) {
            p.set(&f.name, v).map_err(|e| e.to_string())?;
        }
        validate_parameters(model, &p).map_err(|e| e.to_string())?;
        let eq = find_equilibrium(model, &p, &options.equilibrium).map_err(|e| e.to_string())?;
        let lin = Linearization::at_equilibrium(model, &p, &eq).map_err(|e| e.to_string())?;
        let modes = undamped_modes(&lin).map_err(|e| e.to_string())?;
        let poles = if options.damped {
            damped_modes(&lin)
                .map_err(|e| e.to_string())?
                .oscillatory
                .iter()
                .map(|p| (p.natural_frequency_hz, p.damping_ratio))
                .collect()
        } else {
            Vec::new()
        };
        let step_peaks = match &options.step {
            None => Vec::new(),
            Some(st) => (0..lin.dof())
                .map(|k| {
                    let mut output = vec![0.0; lin.dof()];
                    output[k] = 1.0;
                    let o = StepPeakOptions {
                        input: st.input,
                        height: st.height,
                        output,
                        t_end: st.t_end,
                        samples: st.samples,
                    };
                    step_peak_value(&lin, &o)
                        .map(|p| CasePeak {
                            time: p.time,
                            value: p.value,
                        })
                        .map_err(|e| format!("the step response: {e}"))
                })
                .collect::<Result<_, _>>()?,
        };
        let comfort = match &options.comfort {
            None => None,
            Some(c) => Some(case_comfort(model, &p, &lin, c)?),
        };
        Ok(CaseOutputs {
            equilibrium: eq.q.clone(),
            modes: modes
                .modes
                .iter()
                .map(|m| CaseMode {
                    kind: m.kind,
                    frequency_hz: m.frequency_hz,
                    damping_ratio: m.damping_ratio,
                })
                .collect(),
            poles,
            step_peaks,
            comfort,
        })
    })();
    CaseResult {
        index,
        values,
        outcome,
    }
}

/// The ride comfort of one case at its linearization (see the module docs).
fn case_comfort<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    c: &SweepComfort,
) -> Result<CaseComfort, String> {
    let fail = |e: String| format!("the ride comfort: {e}");
    let points = PointJacobian::of(model, p, lin.q0.as_slice()).map_err(|e| fail(e.to_string()))?;
    let mut options = c.options.clone();
    if let Some((front, rear)) = &c.wheelbase {
        let x = |name: &String| {
            points
                .points
                .iter()
                .position(|q| q == name)
                .map(|k| points.p0[2 * k])
                .ok_or_else(|| {
                    fail(format!(
                        "no point is named `{name}` (the wheelbase's); the points are: {}",
                        points.points.join(", ")
                    ))
                })
        };
        if lin.inputs.len() != 2 {
            return Err(fail(format!(
                "a wheelbase delays the second of two inputs (front, rear); this model has {}",
                lin.inputs.len()
            )));
        }
        let wheelbase = (x(front)? - x(rear)?).abs();
        options.delays = vec![0.0, wheelbase / options.speed];
    }
    let r = comfort(lin, &points, &options).map_err(|e| fail(e.to_string()))?;
    Ok(CaseComfort {
        weighted_rms: r.weighted_rms,
        rms: r.rms,
    })
}

/// Runs the cases `cases` of `design` in parallel, in index order; `progress` is called with
/// the number of cases done after each one (from the worker threads).
pub fn sweep<M: Model>(
    model: &M,
    base: &M::Params,
    design: &Design,
    cases: Range<usize>,
    options: &SweepOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<CaseResult>, String> {
    if cases.end > design.len() {
        return Err(format!(
            "cases {}..{} are not all in the design of {} cases",
            cases.start,
            cases.end,
            design.len()
        ));
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        if n == 0 {
            return Err("a sweep needs at least one thread".into());
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build().map_err(|e| e.to_string())?;
    let done = AtomicUsize::new(0);
    Ok(pool.install(|| {
        cases
            .into_par_iter()
            .map(|i| {
                let r = run_case(model, base, design, i, options);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                r
            })
            .collect()
    }))
}

/// A CSV field: as it is, or quoted with its quotes doubled where it holds a comma, a quote or
/// a line break (RFC 4180).
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Writes `results` of a sweep of `model` over `design` as CSV (see the module docs): columns
/// `case`, each factor `name [SI unit]`, `error`, then per undamped mode `r` (of `n`)
/// `mode_r_hz`, `mode_r_zeta` and per damped pole `pole_r_hz`, `pole_r_zeta` (empty where a
/// case has fewer or no value). Numbers are written in Rust's shortest round-trip form.
pub fn write_csv<M: Model>(
    model: &M,
    design: &Design,
    results: &[CaseResult],
    out: &mut dyn Write,
) -> io::Result<()> {
    let info = model.info();
    let n = info.dof();
    let poles = results
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok().map(|o| o.poles.len()))
        .max()
        .unwrap_or(0);
    let mut header = vec!["case".to_string()];
    for f in design.factors() {
        let unit = info
            .params
            .iter()
            .find(|s| s.name == f.name)
            .map_or("", |s| s.si_unit.as_str());
        header.push(field(&format!("{} [{unit}]", f.name)));
    }
    header.push("error".into());
    for r in 1..=n {
        header.push(format!("mode_{r}_hz"));
        header.push(format!("mode_{r}_zeta"));
    }
    for r in 1..=poles {
        header.push(format!("pole_{r}_hz"));
        header.push(format!("pole_{r}_zeta"));
    }
    writeln!(out, "{}", header.join(","))?;
    for r in results {
        let mut row = vec![r.index.to_string()];
        row.extend(r.values.iter().map(f64::to_string));
        match &r.outcome {
            Err(e) => {
                row.push(field(e));
                row.extend(std::iter::repeat_n(String::new(), 2 * (n + poles)));
            }
            Ok(o) => {
                row.push(String::new());
                for k in 0..n {
                    let m = o.modes.get(k);
                    row.push(m.map_or(String::new(), |m| m.frequency_hz.to_string()));
                    row.push(
                        m.and_then(|m| m.damping_ratio)
                            .map_or(String::new(), |z| z.to_string()),
                    );
                }
                for k in 0..poles {
                    let p = o.poles.get(k);
                    row.push(p.map_or(String::new(), |p| p.0.to_string()));
                    row.push(p.map_or(String::new(), |p| p.1.to_string()));
                }
            }
        }
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

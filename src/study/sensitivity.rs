//! Which parameters matter most: the study's results differentiated by every parameter,
//! normalized by each parameter's range and ranked, with a table and a tornado chart each.
//!
//! **Derivatives.** [`compute`] takes the exact first derivatives of [`mbody_core::sensitivity`]
//! (the equilibrium's shift `dq0/dp` moving `M`, `C` and `K` with the parameter) of
//!
//! - every simple elastic mode's natural frequency, `df/dp = φᵀ (dK − ω² dM) φ / (4π ω)`
//!   (`φᵀ M φ = 1`);
//! - its modal damping ratio `ζ = φᵀ C φ / (2 ω)`, with Nelson's eigenvector derivatives,
//!   `dζ = (2 dφᵀ C φ + φᵀ dC φ) / (2 ω) − ζ dω / ω`;
//! - when [`ComfortStudy::sensitivities`] asks for it, the ISO 2631-1 `a_w` of the comfort
//!   point at every comfort speed on the road class of the spectrum plot
//!   ([`ComfortStudy::plot_class`]), on fixed quadrature nodes
//!   ([`mbody_core::sensitivity::comfort::comfort_total_sensitivity`]: [`COMFORT_PANELS`]
//!   panels of [`COMFORT_ORDER`] Gauss–Legendre nodes between the resonance features). The
//!   point's vertical acceleration is `cᵀ δq̈` with `c` the point Jacobian's row at the
//!   equilibrium, and `c` moves with the parameter and the equilibrium too: with `y = cᵀ X` on
//!   each node, `d|y|² = 2 Re(ȳ (cᵀ dX + dcᵀ X))`, `dc/dp` by Richardson-extrapolated central
//!   differences of the point Jacobian along `(e_k, dq0/dp_k)`, and the rear input's delay
//!   moves with the wheelbase. A model with closed loops takes the same on its reduced model,
//!   the partitioning basis' derivative included ([`mbody_core::sensitivity::loops`]).
//!
//! Rigid and unstable modes have no frequency or damping ratio and are left out; a repeated root
//! has no derivative of one member and is listed as repeated.
//!
//! **Normalized by the range.** With the range `[lo, hi]` of parameter `p_k`, to first order a
//! result `X` changes by
//!
//! ```text
//! ΔX⁻ = dX/dp_k (lo − p_k),   ΔX⁺ = dX/dp_k (hi − p_k),   ΔX = ΔX⁺ − ΔX⁻ = dX/dp_k (hi − lo)
//! ```
//!
//! when `p_k` goes to the bottom, to the top, and across its range: in the result's own unit
//! (Hz, 1, m/s²), comparable between parameters of any unit. An elasticity
//! `(p/X) dX/dp` ("per cent per per cent") is not: a position or an angle has an arbitrary zero
//! and a parameter may default to zero. The range is the one the model declares
//! (`param k = 1e5 N/m in [2e4, 5e5]`); a parameter that declares none is given the assumed
//! range `p ± 10 % |p|` ([`ASSUMED_FRACTION`]), marked as assumed in every table, chart and in
//! the JSON, so that a model without declarations still has a ranking; one that declares none
//! and is zero has no scale and is not ranked (the report counts and names them).
//!
//! **Ranking.** Parameters are ranked by `|ΔX|`, largest first (declaration order among
//! equals), and the first [`TOP`] are kept ([`Ranking::top`]); every parameter's derivative is
//! kept as well ([`Ranking::derivatives`]).
//!
//! **What is not computed is said.** A model with closed loops takes the bordered formulation
//! ([`mbody_core::sensitivity::loops`]) for every result here, `a_w` included; a free
//! zero-stiffness direction (a rolling wheel that is not pinned) leaves the equilibrium's shift
//! undetermined, and static forces of a model with loops that are no potentials leave `K`'s
//! derivative unknown: then [`SensitivityAnalysis::not_computed`] holds the one sentence the report
//! and the page show, and the rest of the study is unaffected.
//!
//! **Cost.** For the 33 parameters of the mud bike the frequency and damping derivatives take a
//! few milliseconds; `a_w` costs a complex solve and its adjoint per quadrature node and speed
//! (see [`COMFORT_PANELS`]), so it is computed only on request.

use mbody_core::derivatives::ParameterDerivatives;
use mbody_core::sensitivity::comfort::{OutputMotion, comfort_total_sensitivity};
use mbody_core::sensitivity::{
    ComfortOutput, FixedNodes, Sensitivities, input_derivatives, sensitivities,
};
use mbody_core::{
    AnalysisError, Linearization, ModeKind, ModelInfo, PointJacobian, RoadClass, UndampedModes,
    resonance_features,
};
use serde_json::{Value, json};

use super::comfort::{ComfortAnalysis, class_name};
use super::mode_title;
use crate::report::{Bar, Block, Table, Tornado, sig};

/// How many parameters each ranking keeps.
pub const TOP: usize = 8;

/// The half-width of the range assumed for a parameter that declares none, as a fraction of its
/// value's magnitude.
pub const ASSUMED_FRACTION: f64 = 0.1;

/// Panels per piece of the comfort band (between two resonance features) of the `a_w`
/// derivatives' fixed quadrature.
pub const COMFORT_PANELS: usize = 4;

/// Gauss–Legendre nodes per panel of the `a_w` derivatives' fixed quadrature.
pub const COMFORT_ORDER: usize = 8;

/// Why the `a_w` sensitivities of a comfort study that does not ask for them are left out.
pub const NOT_ASKED: &str = "they cost a complex solve and its adjoint per quadrature node and \
                             speed, so the comfort study computes them only when its \
                             `sensitivities` option asks";

/// Width of the tornado charts (px).
pub const CHART_WIDTH: f64 = 620.0;

/// Where a parameter's range comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeSource {
    /// The model declares it (`in [lo, hi]`).
    Declared,
    /// The model declares none: `p ± 10 % |p|` ([`ASSUMED_FRACTION`]).
    Assumed,
}

/// The range a parameter is normalized by (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterRange {
    /// Bottom.
    pub lo: f64,
    /// Top.
    pub hi: f64,
    /// Declared or assumed.
    pub source: RangeSource,
}

/// A result whose sensitivities are ranked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// The natural frequency of an undamped mode (index into the study's modes), Hz.
    Frequency {
        /// The mode (0-based).
        mode: usize,
    },
    /// The modal damping ratio `φᵀ C φ / (2 ω)` of an undamped mode.
    DampingRatio {
        /// The mode (0-based).
        mode: usize,
    },
    /// The comfort point's `a_w` at one speed on one road class, m/s².
    Comfort {
        /// Speed (m/s).
        speed: f64,
        /// The road class.
        class: RoadClass,
    },
}

/// One ranked parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// The parameter (index in declaration order).
    pub parameter: usize,
    /// `dX/dp` (result unit per SI unit of the parameter).
    pub derivative: f64,
    /// `ΔX⁻`: the change of the result at the bottom of the range.
    pub low: f64,
    /// `ΔX⁺`: the change at the top.
    pub high: f64,
}

impl Entry {
    /// `ΔX = ΔX⁺ − ΔX⁻`, the change across the range.
    pub fn change(&self) -> f64 {
        self.high - self.low
    }
}

/// The ranked sensitivities of one result.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// The result.
    pub quantity: Quantity,
    /// Its value at the study's parameters.
    pub value: f64,
    /// `dX/dp_k` for every parameter, in declaration order.
    pub derivatives: Vec<f64>,
    /// The parameters with a range, by `|ΔX|` largest first, at most [`TOP`].
    pub top: Vec<Entry>,
}

/// The sensitivities of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityAnalysis {
    /// Each parameter's range, `None` for one at zero without a declared range.
    pub ranges: Vec<Option<ParameterRange>>,
    /// The rankings: per elastic mode its frequency then its damping ratio, then `a_w` per
    /// speed (empty when not computed).
    pub rankings: Vec<Ranking>,
    /// The elastic modes (0-based) whose root is repeated: no derivative.
    pub repeated: Vec<usize>,
    /// Why nothing was computed (an unpinned zero-stiffness direction, say).
    pub not_computed: Option<String>,
    /// Why there are no `a_w` sensitivities although comfort is studied ([`NOT_ASKED`] when the
    /// comfort study does not ask for them).
    pub comfort_note: Option<String>,
}

/// The range of each parameter of `info` with values `values` (see the module docs).
pub fn ranges(info: &ModelInfo, values: &[f64]) -> Vec<Option<ParameterRange>> {
    info.params
        .iter()
        .zip(values)
        .map(|(s, &v)| match s.range {
            Some((lo, hi)) => Some(ParameterRange {
                lo,
                hi,
                source: RangeSource::Declared,
            }),
            None if v != 0.0 => Some(ParameterRange {
                lo: v - ASSUMED_FRACTION * v.abs(),
                hi: v + ASSUMED_FRACTION * v.abs(),
                source: RangeSource::Assumed,
            }),
            None => None,
        })
        .collect()
}

/// The ranking of `quantity` of value `value` from its derivatives `d` (see the module docs).
pub fn rank(
    quantity: Quantity,
    value: f64,
    d: Vec<f64>,
    values: &[f64],
    ranges: &[Option<ParameterRange>],
) -> Ranking {
    let mut all: Vec<Entry> = d
        .iter()
        .zip(values)
        .zip(ranges)
        .enumerate()
        .filter_map(|(k, ((&dk, &p), r))| {
            r.map(|r| Entry {
                parameter: k,
                derivative: dk,
                low: dk * (r.lo - p),
                high: dk * (r.hi - p),
            })
        })
        .collect();
    // A stable sort keeps the declaration order among equal changes.
    all.sort_by(|a, b| b.change().abs().total_cmp(&a.change().abs()));
    all.truncate(TOP);
    Ranking {
        quantity,
        value,
        derivatives: d,
        top: all,
    }
}

/// The sensitivities of the study of `model` at `p` about `lin` (module docs), with the
/// coordinates `pinned` held in the equilibrium's shift; the `a_w` sensitivities at the cases of
/// `comfort` when its options ask for them, the rear input delayed by the wheelbase between the
/// points `wheelbase`.
pub(super) fn compute<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    modes: &UndampedModes,
    pinned: &[String],
    comfort: Option<&ComfortAnalysis>,
    wheelbase: Option<&(String, String)>,
) -> SensitivityAnalysis {
    let info = model.info();
    let values = mbody_core::Parameters::values(p);
    let ranges = ranges(info, &values);
    let mut out = SensitivityAnalysis {
        ranges,
        rankings: Vec::new(),
        repeated: Vec::new(),
        not_computed: None,
        comfort_note: None,
    };
    let pins: Vec<usize> = pinned
        .iter()
        .filter_map(|n| info.coordinate_index(n))
        .collect();
    let sens = match sensitivities(model, p, lin, &pins) {
        Ok(s) => s,
        Err(e) => {
            out.not_computed = Some(reason(&e));
            return out;
        }
    };
    if let Err(e) = modal(&mut out, &sens, lin, modes, &values) {
        out.rankings.clear();
        out.not_computed = Some(reason(&e));
        return out;
    }
    match comfort {
        Some(c) if c.options.sensitivities => {
            match comfort_rankings(model, p, lin, &sens, c, wheelbase, &out.ranges) {
                Ok(Ok(r)) => out.rankings.extend(r),
                Ok(Err(why)) => out.comfort_note = Some(why),
                Err(e) => out.comfort_note = Some(e.to_string()),
            }
        }
        Some(_) => out.comfort_note = Some(NOT_ASKED.into()),
        None => {}
    }
    out
}

/// The one sentence of an analysis error that stops the sensitivities.
fn reason(e: &AnalysisError) -> String {
    match e {
        AnalysisError::SingularStiffness { directions, .. } if !directions.is_empty() => {
            let dirs: Vec<String> = directions
                .iter()
                .map(|d| {
                    let parts: Vec<String> = d
                        .iter()
                        .take(3)
                        .map(|(n, v)| format!("{n} {}", sig(*v, 3)))
                        .collect();
                    format!("[{}]", parts.join(", "))
                })
                .collect();
            format!(
                "K has no stiffness along {} (a free rolling or rigid direction), so \
                 the equilibrium's shift with the parameters is undetermined: pin that coordinate",
                dirs.join(" and ")
            )
        }
        e => e.to_string(),
    }
}

/// The frequency and damping-ratio rankings of the elastic modes.
fn modal(
    out: &mut SensitivityAnalysis,
    sens: &Sensitivities,
    lin: &Linearization,
    modes: &UndampedModes,
    values: &[f64],
) -> Result<(), AnalysisError> {
    let freqs = sens.frequencies(lin)?;
    let damping = sens.modal_damping(lin)?;
    for f in &freqs {
        let m = &modes.modes[f.mode];
        if m.kind != ModeKind::Elastic {
            continue;
        }
        if f.repeated {
            out.repeated.push(f.mode);
            continue;
        }
        out.rankings.push(rank(
            Quantity::Frequency { mode: f.mode },
            m.frequency_hz,
            f.d_frequency_hz.clone(),
            values,
            &out.ranges,
        ));
        if let Some(d) = damping.iter().find(|d| d.mode == f.mode && !d.repeated) {
            out.rankings.push(rank(
                Quantity::DampingRatio { mode: f.mode },
                d.damping_ratio,
                d.d_damping_ratio.clone(),
                values,
                &out.ranges,
            ));
        }
    }
    Ok(())
}

/// The `a_w` rankings, one per comfort speed, or why there are none.
fn comfort_rankings<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    sens: &Sensitivities,
    analysis: &ComfortAnalysis,
    wheelbase: Option<&(String, String)>,
    ranges: &[Option<ParameterRange>],
) -> Result<Result<Vec<Ranking>, String>, AnalysisError> {
    let values = &mbody_core::Parameters::values(p);
    let o = &analysis.options;
    if let Some(why) = &analysis.not_computed {
        return Ok(Err(format!("the ride comfort is not computed ({why})")));
    }
    let Some(class) = o.plot_class() else {
        return Ok(Err("no road class is studied".into()));
    };
    let points = PointJacobian::of(model, p, lin.q0.as_slice())?;
    let Some(k) = points.points.iter().position(|n| *n == o.point) else {
        return Err(AnalysisError::UnknownPoint {
            name: o.point.clone(),
            valid: points.points.clone(),
        });
    };
    let output: Vec<f64> = points.jacobian.row(2 * k + 1).iter().copied().collect();
    let moving = output_derivatives(model, p, lin, sens, k, ranges)?;
    let d_output: Vec<Vec<f64>> = moving.iter().map(|m| m.row.clone()).collect();
    // The wheelbase |x_rear − x_front| at the equilibrium moves the rear input's delay.
    let d_wheelbase: Option<Vec<f64>> = wheelbase.and_then(|(front, rear)| {
        let at = |name: &str| points.points.iter().position(|n| n == name);
        let (i, j) = (at(front)?, at(rear)?);
        let sign = (points.p0[2 * j] - points.p0[2 * i]).signum();
        Some(
            moving
                .iter()
                .map(|m| sign * (m.positions[2 * j] - m.positions[2 * i]))
                .collect(),
        )
    });
    let inputs = input_derivatives(model, p, lin, sens)?;
    let nodes = FixedNodes::new(
        o.band,
        &resonance_features(lin)?,
        COMFORT_PANELS,
        COMFORT_ORDER,
    )?;
    let mut out = Vec::new();
    for case in &analysis.cases {
        let out_case = ComfortOutput {
            output: output.clone(),
            road: class,
            speed: case.speed,
            delays: case.delays.clone(),
            weighting: o.weighting,
        };
        // dτ/dp_k of each input: the second one's is d(wheelbase)/dp_k / v.
        let d_delays: Vec<Vec<f64>> = (0..values.len())
            .map(|k| {
                (0..case.delays.len())
                    .map(|i| match (&d_wheelbase, i) {
                        (Some(d), 1) => d[k] / case.speed,
                        _ => 0.0,
                    })
                    .collect()
            })
            .collect();
        let motion = OutputMotion {
            d_output: d_output.clone(),
            d_delays,
        };
        let c = comfort_total_sensitivity(lin, sens, &inputs, &out_case, &motion, &nodes)?;
        out.push(rank(
            Quantity::Comfort {
                speed: case.speed,
                class,
            },
            c.weighted_rms,
            c.d_weighted_rms,
            values,
            ranges,
        ));
    }
    Ok(Ok(out))
}

/// The derivatives by one parameter of the comfort point's row of the point Jacobian and of the
/// points' positions ([`output_derivatives`]).
struct Moving {
    /// `dc/dp_k`, one per coordinate.
    row: Vec<f64>,
    /// The points' positions' derivatives, `x, y` pairs.
    positions: Vec<f64>,
}

/// `dc/dp_k` of the comfort point's vertical row `c` of the point Jacobian (row `2 point + 1`),
/// and the derivatives of every point's position (`x, y` pairs), moving with the parameter and
/// with the equilibrium's shift `dq0/dp_k`: Richardson's
/// extrapolation of central differences, `(4 D(h/2) − D(h)) / 3`, along `(e_k, dq0/dp_k)` with
/// `h` a thousandth of the parameter's range (of 1 for a parameter without one).
fn output_derivatives<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    sens: &Sensitivities,
    point: usize,
    ranges: &[Option<ParameterRange>],
) -> Result<Vec<Moving>, AnalysisError> {
    let values = mbody_core::Parameters::values(p);
    let names = &model.info().params;
    let row = |k: usize, t: f64| -> Result<Vec<f64>, AnalysisError> {
        // The row, then the points' positions.
        let mut pp = p.clone();
        mbody_core::Parameters::set(&mut pp, &names[k].name, values[k] + t).map_err(|e| {
            AnalysisError::InvalidOption {
                option: "parameter",
                value: e.to_string(),
                expected: "a parameter the model has",
            }
        })?;
        let q: Vec<f64> = lin
            .q0
            .iter()
            .enumerate()
            .map(|(i, q)| q + t * sens.equilibrium[(i, k)])
            .collect();
        let j = PointJacobian::of(model, &pp, &q)?;
        Ok(j.jacobian
            .row(2 * point + 1)
            .iter()
            .chain(j.p0.iter())
            .copied()
            .collect())
    };
    let n = lin.q0.len();
    (0..names.len())
        .map(|k| {
            let h = 1e-3 * ranges[k].map_or(1.0, |r| r.hi - r.lo);
            let central = |h: f64| -> Result<Vec<f64>, AnalysisError> {
                let (a, b) = (row(k, h)?, row(k, -h)?);
                Ok(a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect())
            };
            let (coarse, fine) = (central(h)?, central(h / 2.0)?);
            let mut d: Vec<f64> = fine
                .iter()
                .zip(&coarse)
                .map(|(f, c)| (4.0 * f - c) / 3.0)
                .collect();
            let positions = d.split_off(n);
            Ok(Moving { row: d, positions })
        })
        .collect()
}

/// The unit of a quantity's changes.
fn unit(q: Quantity) -> &'static str {
    match q {
        Quantity::Frequency { .. } => "Hz",
        Quantity::DampingRatio { .. } => "1",
        Quantity::Comfort { .. } => "m/s^2",
    }
}

impl SensitivityAnalysis {
    /// The title of a ranking: the result and its value.
    pub fn title(&self, modes: &UndampedModes, r: &Ranking) -> String {
        match r.quantity {
            Quantity::Frequency { mode } => {
                format!(
                    "{}, natural frequency",
                    mode_title(mode, &modes.modes[mode])
                )
            }
            Quantity::DampingRatio { mode } => format!(
                "{}, modal damping ratio {}",
                mode_title(mode, &modes.modes[mode]),
                sig(r.value, 3)
            ),
            Quantity::Comfort { speed, class } => format!(
                "a_w at {speed} m/s on class {} road: {} m/s^2",
                class_name(class),
                sig(r.value, 4)
            ),
        }
    }

    /// The symbol of a ranking's result in its table's headings.
    fn symbol(q: Quantity) -> &'static str {
        match q {
            Quantity::Frequency { .. } => "f",
            Quantity::DampingRatio { .. } => "zeta",
            Quantity::Comfort { .. } => "a_w",
        }
    }

    /// The table of one ranking: the parameters, their values, ranges, derivatives and the
    /// changes at the range's ends and across it.
    pub fn table(&self, info: &ModelInfo, values: &[f64], title: &str, r: &Ranking) -> Table {
        let (x, u) = (Self::symbol(r.quantity), unit(r.quantity));
        let mut t = Table::new(
            title,
            &[
                "rank",
                "parameter",
                "value (SI)",
                "range (SI)",
                &format!("d{x}/dp per SI unit"),
                &format!("{x} change at bottom ({u})"),
                &format!("at top ({u})"),
                &format!("across the range ({u})"),
            ],
        );
        for (i, e) in r.top.iter().enumerate() {
            let s = &info.params[e.parameter];
            let range = self.ranges[e.parameter].map_or(String::new(), |g| {
                let what = match g.source {
                    RangeSource::Declared => "",
                    RangeSource::Assumed => " assumed",
                };
                format!("[{}, {}] {}{what}", sig(g.lo, 4), sig(g.hi, 4), s.si_unit)
            });
            t.row([
                (i + 1).to_string(),
                s.name.clone(),
                format!("{} {}", sig(values[e.parameter], 4), s.si_unit),
                range,
                sig(e.derivative, 4),
                sig(e.low, 3),
                sig(e.high, 3),
                sig(e.change(), 3),
            ]);
        }
        t
    }

    /// The tornado chart of one ranking (`None` when it ranks no parameter).
    pub fn chart(&self, info: &ModelInfo, title: &str, r: &Ranking) -> Option<Tornado> {
        if r.top.is_empty() {
            return None;
        }
        let bars = r
            .top
            .iter()
            .map(|e| Bar {
                label: info.params[e.parameter].name.clone(),
                low: e.low,
                high: e.high,
                assumed: self.ranges[e.parameter].is_some_and(|g| g.source == RangeSource::Assumed),
            })
            .collect();
        Some(Tornado {
            title: title.to_string(),
            axis: format!(
                "change of {} ({}) to first order",
                Self::symbol(r.quantity),
                unit(r.quantity)
            ),
            bars,
        })
    }

    /// The file stem of a ranking's chart: `sensitivity_mode_02_frequency`,
    /// `sensitivity_mode_02_damping`, `sensitivity_comfort_5ms`.
    pub fn stem(r: &Ranking) -> String {
        match r.quantity {
            Quantity::Frequency { mode } => format!("sensitivity_mode_{:02}_frequency", mode + 1),
            Quantity::DampingRatio { mode } => format!("sensitivity_mode_{:02}_damping", mode + 1),
            Quantity::Comfort { speed, .. } => format!("sensitivity_comfort_{speed}ms"),
        }
    }

    /// Every ranking's chart with its file stem ([`Self::stem`]), rankings without a parameter
    /// left out.
    pub fn charts(&self, info: &ModelInfo, modes: &UndampedModes) -> Vec<(String, Tornado)> {
        self.rankings
            .iter()
            .filter_map(|r| {
                let chart = self.chart(info, &self.title(modes, r), r)?;
                Some((Self::stem(r), chart))
            })
            .collect()
    }

    /// The parameters that declare no range and are zero: not ranked.
    pub fn unranked<'a>(&self, info: &'a ModelInfo) -> Vec<&'a str> {
        info.params
            .iter()
            .zip(&self.ranges)
            .filter(|(_, r)| r.is_none())
            .map(|(s, _)| s.name.as_str())
            .collect()
    }

    /// The sentences that say how the ranges were taken, which parameters are not ranked and
    /// which modes have no derivative.
    pub fn sentences(&self, info: &ModelInfo) -> Vec<String> {
        let mut s = Vec::new();
        if let Some(why) = &self.not_computed {
            s.push(format!(
                "The parameter sensitivities are not computed: {why}."
            ));
            return s;
        }
        let declared = self
            .ranges
            .iter()
            .filter(|r| r.is_some_and(|g| g.source == RangeSource::Declared))
            .count();
        let assumed = self
            .ranges
            .iter()
            .filter(|r| r.is_some_and(|g| g.source == RangeSource::Assumed))
            .count();
        s.push(format!(
            "Each result's exact derivative by each parameter (the equilibrium's shift moving M, \
             C and K) is multiplied by the parameter's range: the bars and the last columns are \
             the first-order changes of the result when the parameter goes to the bottom and to \
             the top of its range, in the result's unit; the {TOP} largest changes across the \
             range are shown. {declared} parameter{} declare{} a range; {assumed} declare{} none \
             and are given ±{}% of their value (marked \"assumed\", hatched in the charts).",
            if declared == 1 { "" } else { "s" },
            if declared == 1 { "s" } else { "" },
            if assumed == 1 { "s" } else { "" },
            ASSUMED_FRACTION * 100.0
        ));
        let unranked = self.unranked(info);
        if !unranked.is_empty() {
            s.push(format!(
                "{} parameter{} declare{} no range and {} zero, so {} no scale and {} not \
                 ranked: {} (declare `in [lo, hi]` to rank {}).",
                unranked.len(),
                if unranked.len() == 1 { "" } else { "s" },
                if unranked.len() == 1 { "s" } else { "" },
                if unranked.len() == 1 { "is" } else { "are" },
                if unranked.len() == 1 { "has" } else { "have" },
                if unranked.len() == 1 { "is" } else { "are" },
                unranked.join(", "),
                if unranked.len() == 1 { "it" } else { "them" },
            ));
        }
        if !self.repeated.is_empty() {
            let list: Vec<String> = self.repeated.iter().map(|m| (m + 1).to_string()).collect();
            s.push(format!(
                "Mode{} {} {} a repeated root: the derivative of one member of the pair is not \
                 defined, so {} not ranked.",
                if list.len() == 1 { "" } else { "s" },
                list.join(", "),
                if list.len() == 1 { "is" } else { "are" },
                if list.len() == 1 { "it is" } else { "they are" },
            ));
        }
        if let Some(why) = &self.comfort_note {
            s.push(format!("The a_w sensitivities are not computed: {why}."));
        }
        s
    }

    /// The report's blocks: the sentences, then per ranking its chart and table.
    pub fn blocks(&self, info: &ModelInfo, values: &[f64], modes: &UndampedModes) -> Vec<Block> {
        let mut b = vec![Block::Heading(1, "Parameter sensitivities".into())];
        let sentences = self.sentences(info);
        if self.not_computed.is_some() {
            b.extend(sentences.into_iter().map(Block::Note));
            return b;
        }
        b.extend(sentences.into_iter().map(Block::Paragraph));
        for r in &self.rankings {
            let title = self.title(modes, r);
            if let Some(chart) = self.chart(info, &title, r) {
                match chart.to_svg(CHART_WIDTH) {
                    Ok(svg) => b.push(Block::Figure {
                        svg: svg.finish(),
                        caption: format!("{title}: the parameters that move it most"),
                    }),
                    Err(e) => b.push(Block::Note(e.to_string())),
                }
            }
            b.push(Block::Table(self.table(info, values, &title, r)));
        }
        b
    }

    /// The JSON of the sensitivities (the `sensitivities` key of the study's JSON).
    pub fn to_json(&self, info: &ModelInfo, values: &[f64], modes: &UndampedModes) -> Value {
        let ranges: Vec<Value> = info
            .params
            .iter()
            .zip(&self.ranges)
            .map(|(s, r)| {
                json!({
                    "parameter": s.name,
                    "range": r.map(|g| json!([g.lo, g.hi])),
                    "assumed": r.map(|g| g.source == RangeSource::Assumed),
                })
            })
            .collect();
        let rankings: Vec<Value> = self
            .rankings
            .iter()
            .map(|r| {
                let (kind, mode, speed, class) = match r.quantity {
                    Quantity::Frequency { mode } => ("frequency", Some(mode + 1), None, None),
                    Quantity::DampingRatio { mode } => {
                        ("damping_ratio", Some(mode + 1), None, None)
                    }
                    Quantity::Comfort { speed, class } => {
                        ("comfort", None, Some(speed), Some(class_name(class)))
                    }
                };
                let title = self.title(modes, r);
                let t = self.table(info, values, &title, r);
                json!({
                    "kind": kind,
                    "mode": mode,
                    "speed": speed,
                    "road_class": class,
                    "title": title,
                    "value": r.value,
                    "unit": unit(r.quantity),
                    "derivatives": r.derivatives,
                    "top": r.top.iter().map(|e| json!({
                        "parameter": info.params[e.parameter].name,
                        "derivative": e.derivative,
                        "low": e.low,
                        "high": e.high,
                        "change": e.change(),
                    })).collect::<Vec<_>>(),
                    "table": {"title": t.title, "header": t.header, "rows": t.rows},
                })
            })
            .collect();
        json!({
            "not_computed": self.not_computed,
            "sentences": self.sentences(info),
            "ranges": ranges,
            "unranked": self.unranked(info),
            "repeated_modes": self.repeated.iter().map(|m| m + 1).collect::<Vec<_>>(),
            "comfort_not_computed": self.comfort_note,
            "rankings": rankings,
        })
    }
}

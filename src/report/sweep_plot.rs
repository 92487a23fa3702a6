//! Plots of a sweep's table: results over one or two factors of a grid, and against each factor
//! of a sample.
//!
//! A [`SweepTable`] is what a sweep wrote: its factors (names, units, ranges `[low, high]`), its
//! result columns (names, units), its sampling and, per case, the factors' values and either the
//! results (`NaN` where a case has no value, such as a mode beyond its degrees of freedom) or
//! the error that stopped it. [`SweepTable::layout`] picks the plot that the design calls for:
//!
//! * a grid with one factor of more than one level: a line plot of each result against that
//!   factor ([`SweepTable::line_plot`]), a marker at each case, the line broken where a case
//!   failed (a cross at the bottom of the plot) or has no value;
//! * a full-factorial grid with two such factors: a heat map of each result over them
//!   ([`SweepTable::heat_map`]). Case `i` of a grid with level counts `n_0, n_1, …` is at level
//!   `k_j = ⌊i / (n_0 ⋯ n_{j-1})⌋ mod n_j` of factor `j`, whose value is
//!   `low_j + (high_j − low_j) k_j / (n_j − 1)`, so the cell of level `k` is centred on that
//!   value and is one level step `(high − low)/(n − 1)` wide: the axis runs from half a step
//!   below `low` to half a step above `high`. A cell's colour is viridis at
//!   `t = (v − v_min)/(v_max − v_min)` over the finite values of the result: viridis rises
//!   monotonically in lightness, so lighter is larger. Failed cells are grey with a cross;
//!   cells that the table does not hold (a shard, an unfinished run) stay blank;
//! * a sample (Halton, Sobol, Latin hypercube, Monte Carlo), or a grid of more than two
//!   factors: for each result a matrix of small scatter panels, one per factor
//!   ([`SweepTable::scatter`]), the failed cases as crosses at the bottom of each panel.
//!
//! Every axis is linear, `p = p_0 + (v − v_0)(p_1 − p_0)/(v_1 − v_0)`, with ticks at 1, 2 or 5
//! times a power of ten ([`nice_ticks`]). Each drawn case is a group whose `data-` attributes
//! hold its case index and its values in shortest round-trip form (`data-case`, `data-x`,
//! `data-y`, `data-value`, `data-failed`), and each tick a group with its value (`data-tick-x`,
//! `data-tick-y`, `data-tick-colour`), so a reader can map the drawing back to the numbers.
//! Non-finite values are never drawn as numbers. [`SweepTable::page`] assembles the plots of
//! the chosen result columns (by default every column that holds a number, at most
//! [`MAX_RESULTS`]) into a self-contained HTML page, with the design and the count of cases and
//! failures in its header and the failed cases listed.

use std::fmt;

use super::html::{Block, HtmlReport};
use super::plot::{PALETTE, nice_ticks, tick_label};
use super::svg::{Anchor, Style, Svg};
use super::table::Table;
use super::{ReportError, sig};

/// The most result columns that [`SweepTable::page`] plots when none are named.
pub const MAX_RESULTS: usize = 16;
/// The most cases that a scatter panel draws (the first by case index; the first cases of a
/// Halton or Sobol sequence, and any cases of a Latin hypercube or Monte Carlo sample, cover the
/// ranges evenly).
pub const MAX_SCATTER_CASES: usize = 5000;
/// The most factors that get a scatter panel each.
pub const MAX_PANELS: usize = 12;
/// The most failed cases that the page lists.
pub const MAX_FAILURES_LISTED: usize = 50;

/// The colour of a drawn case.
const CASE: &str = PALETTE[0];
/// The colour of a failed case's cross.
const FAILED: &str = "#b71c1c";
/// The fill of a failed heat-map cell.
const FAILED_FILL: &str = "#d9d9d9";
/// The colour of a case without a value.
const MISSING: &str = "#888888";

/// Viridis (van der Walt and Smith, matplotlib's default map) at `t = 0, 1/9, …, 1`.
const VIRIDIS: [[u8; 3]; 10] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x28, 0x78],
    [0x3e, 0x49, 0x89],
    [0x31, 0x68, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x1f, 0x9e, 0x89],
    [0x35, 0xb7, 0x79],
    [0x6e, 0xce, 0x58],
    [0xb5, 0xde, 0x2b],
    [0xfd, 0xe7, 0x25],
];

/// The colour of viridis at `t` in `[0, 1]` (clamped), interpolated linearly between its ten
/// anchors, as `#rrggbb`.
pub fn viridis(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let k = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - k as f64;
    let c: Vec<u8> = (0..3)
        .map(|j| {
            let (a, b) = (f64::from(VIRIDIS[k][j]), f64::from(VIRIDIS[k + 1][j]));
            (a + f * (b - a)).round() as u8
        })
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// A factor of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFactor {
    /// The parameter's name.
    pub name: String,
    /// Its SI unit (empty for none).
    pub unit: String,
    /// The bottom of its range.
    pub low: f64,
    /// The top of its range.
    pub high: f64,
}

/// A result column of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultColumn {
    /// The column's name (`mode_1_hz`).
    pub name: String,
    /// Its unit (`Hz`; `1` or empty for none).
    pub unit: String,
}

/// How the sweep placed its cases.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepSampling {
    /// A full-factorial grid with these level counts, one per factor.
    Grid(Vec<usize>),
    /// A sample: `halton`, `sobol`, `lhs` or `mc`, with its seed where it has one.
    Samples {
        /// The sampling's name.
        kind: String,
        /// Its seed.
        seed: Option<u64>,
    },
}

/// One case of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCase {
    /// The case index in the design.
    pub index: usize,
    /// The factors' values.
    pub factors: Vec<f64>,
    /// The result columns' values (`NaN` where the case has none), or the case's error.
    pub outcome: Result<Vec<f64>, String>,
}

/// A sweep's table as the plots read it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// The model's name.
    pub model: String,
    /// The factors, in the design's order.
    pub factors: Vec<SweepFactor>,
    /// The result columns, in the table's order.
    pub results: Vec<ResultColumn>,
    /// The sampling.
    pub sampling: SweepSampling,
    /// The number of cases in the design (the table may hold fewer: a shard, a stopped run).
    pub design_cases: usize,
    /// The cases the table holds.
    pub cases: Vec<SweepCase>,
}

/// Why a sweep's table cannot be plotted.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepPlotError {
    /// The table contradicts itself (what is wrong).
    Inconsistent(String),
    /// A result column that the table does not have.
    UnknownResult {
        /// The name asked for.
        name: String,
        /// The table's result columns.
        valid: Vec<String>,
    },
    /// No result column holds a finite number.
    NoNumericResults {
        /// The cases in the table.
        cases: usize,
        /// Of which failed.
        failed: usize,
        /// The first error, if any case failed.
        first_error: Option<String>,
    },
    /// A result column asked for holds no finite number.
    NoValues {
        /// The column.
        name: String,
    },
}

impl fmt::Display for SweepPlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepPlotError::Inconsistent(m) => write!(f, "the sweep's table is inconsistent: {m}"),
            SweepPlotError::UnknownResult { name, valid } => write!(
                f,
                "no result column `{name}` in this table; its result columns are {}",
                valid.join(", ")
            ),
            SweepPlotError::NoNumericResults {
                cases,
                failed,
                first_error,
            } => {
                if *cases == 0 {
                    write!(f, "the table holds no case: nothing to plot")
                } else {
                    write!(
                        f,
                        "no result column holds a number: {failed} of the table's {cases} cases \
                         failed"
                    )?;
                    if let Some(e) = first_error {
                        write!(f, " (the first: {e})")?;
                    }
                    Ok(())
                }
            }
            SweepPlotError::NoValues { name } => write!(
                f,
                "the result column `{name}` holds no finite number in any case: nothing to plot"
            ),
        }
    }
}

impl std::error::Error for SweepPlotError {}

impl From<SweepPlotError> for ReportError {
    fn from(e: SweepPlotError) -> Self {
        ReportError::Data(e.to_string())
    }
}

/// The plot that a design calls for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Lines of each result against this factor.
    Lines {
        /// The factor's index.
        factor: usize,
    },
    /// Heat maps of each result over two factors.
    HeatMap {
        /// The factor along the horizontal axis.
        x: usize,
        /// The factor along the vertical axis.
        y: usize,
    },
    /// Scatter panels of each result against each factor.
    Scatter,
}

/// The result columns to plot, and what was left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Indices into [`SweepTable::results`].
    pub columns: Vec<usize>,
    /// Columns with numbers that the default cap left out.
    pub left_out: Vec<String>,
    /// Columns without any finite number (not plotted).
    pub without_values: Vec<String>,
}

/// One figure of the page.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// A file name stem for it (the result column's name, with characters other than letters,
    /// digits, `_` and `-` as `_`).
    pub name: String,
    /// Its caption.
    pub caption: String,
    /// The picture.
    pub svg: Svg,
}

/// The plots of a table and the page that holds them.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPage {
    /// The figures, one per plotted result column.
    pub figures: Vec<Figure>,
    /// The notes of the page (columns left out, cases not drawn).
    pub notes: Vec<String>,
    /// The self-contained HTML page.
    pub html: String,
}

/// A linear map from values `[v0, v1]` to positions `[p0, p1]`.
#[derive(Debug, Clone, Copy)]
struct Axis {
    v0: f64,
    v1: f64,
    p0: f64,
    p1: f64,
}

impl Axis {
    fn at(&self, v: f64) -> f64 {
        self.p0 + (v - self.v0) * (self.p1 - self.p0) / (self.v1 - self.v0)
    }

    fn ticks(&self, target: usize) -> (Vec<f64>, f64) {
        let (lo, hi) = (self.v0.min(self.v1), self.v0.max(self.v1));
        let t = nice_ticks(lo, hi, target);
        let step = if t.len() > 1 { t[1] - t[0] } else { hi - lo };
        (t, step)
    }
}

/// The smallest and largest of the finite `values`.
fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |r, v| match r {
            None => Some((v, v)),
            Some((a, b)) => Some((a.min(v), b.max(v))),
        })
}

/// `[lo, hi]` widened by `frac` of its width on each side; a range of (nearly) zero width is
/// first opened to a tenth of its magnitude, or to ±1 about zero.
fn padded((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let (lo, hi) = if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    };
    let pad = frac * (hi - lo);
    (lo - pad, hi + pad)
}

/// A number for a `data-` attribute: its shortest round-trip form.
fn data(v: f64) -> String {
    v.to_string()
}

/// An axis label: the name and, unless it has none, the unit.
fn label(name: &str, unit: &str) -> String {
    if unit.is_empty() || unit == "1" {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

/// A cross of half-size `r` at `(x, y)`.
fn cross(svg: &mut Svg, x: f64, y: f64, r: f64, colour: &str) {
    let s = Style::stroke(colour, 1.6);
    svg.line(x - r, y - r, x + r, y + r, &s);
    svg.line(x - r, y + r, x + r, y - r, &s);
}

/// The grid lines, tick labels, frame and axis labels of a plot area.
fn frame(svg: &mut Svg, xa: &Axis, ya: &Axis, x_label: &str, y_label: &str, small: bool) {
    let (top, bottom) = (ya.p1.min(ya.p0), ya.p1.max(ya.p0));
    let (left, right) = (xa.p0.min(xa.p1), xa.p0.max(xa.p1));
    let grid = Style::stroke("#dddddd", 1.0);
    let font = if small { 10.0 } else { 11.0 };
    let (xt, xstep) = xa.ticks(if small { 4 } else { 7 });
    for t in xt {
        svg.group(&[("tick-x", data(t))]);
        let x = xa.at(t);
        svg.line(x, top, x, bottom, &grid);
        let text = tick_label(t, xstep);
        svg.text(x, bottom + 14.0, font, Anchor::Middle, "#333", &text);
        svg.end_group();
    }
    let (yt, ystep) = ya.ticks(if small { 4 } else { 6 });
    for t in yt {
        svg.group(&[("tick-y", data(t))]);
        let y = ya.at(t);
        svg.line(left, y, right, y, &grid);
        let text = tick_label(t, ystep);
        svg.text(left - 5.0, y + 4.0, font, Anchor::End, "#333", &text);
        svg.end_group();
    }
    svg.rect(
        left,
        top,
        right - left,
        bottom - top,
        &Style::stroke("#444", 1.0),
    );
    let size = if small { 11.0 } else { 12.0 };
    svg.text(
        (left + right) / 2.0,
        bottom + if small { 30.0 } else { 36.0 },
        size,
        Anchor::Middle,
        "black",
        x_label,
    );
    svg.vertical_text(
        left - if small { 44.0 } else { 56.0 },
        (top + bottom) / 2.0,
        size,
        "black",
        y_label,
    );
}

/// `n` of something, with its noun in the singular or plural.
fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// A file name stem for a column name.
fn stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl SweepTable {
    /// Checks that the table is consistent: at least one factor, finite ranges, a level count
    /// per factor of a grid whose product is the design's size, and each case with as many
    /// factor values and results as the table has columns, its index within the design.
    pub fn validate(&self) -> Result<(), SweepPlotError> {
        let bad = |m: String| Err(SweepPlotError::Inconsistent(m));
        if self.factors.is_empty() {
            return bad("it has no factor".into());
        }
        for f in &self.factors {
            if !(f.low.is_finite() && f.high.is_finite() && f.low <= f.high) {
                return bad(format!(
                    "the factor `{}` has the range [{}, {}], not a finite interval",
                    f.name, f.low, f.high
                ));
            }
        }
        if let SweepSampling::Grid(levels) = &self.sampling {
            if levels.len() != self.factors.len() || levels.contains(&0) {
                return bad(format!(
                    "a grid needs one level count of at least 1 per factor: {} factors, levels \
                     {levels:?}",
                    self.factors.len()
                ));
            }
            let product = levels
                .iter()
                .try_fold(1usize, |n, &l| n.checked_mul(l))
                .unwrap_or(usize::MAX);
            if product != self.design_cases {
                return bad(format!(
                    "a grid of levels {levels:?} has {product} cases, the design says {}",
                    self.design_cases
                ));
            }
        }
        for c in &self.cases {
            if c.index >= self.design_cases {
                return bad(format!(
                    "case {} is beyond the design's {} cases",
                    c.index, self.design_cases
                ));
            }
            if c.factors.len() != self.factors.len() {
                return bad(format!(
                    "case {} has {} factor values for {} factors",
                    c.index,
                    c.factors.len(),
                    self.factors.len()
                ));
            }
            if let Ok(v) = &c.outcome
                && v.len() != self.results.len()
            {
                return bad(format!(
                    "case {} has {} results for {} result columns",
                    c.index,
                    v.len(),
                    self.results.len()
                ));
            }
        }
        Ok(())
    }

    /// The number of failed cases in the table.
    pub fn failed(&self) -> usize {
        self.cases.iter().filter(|c| c.outcome.is_err()).count()
    }

    /// The plot the design calls for: lines over the one factor of a grid that has more than
    /// one level (or over the first factor when none has), a heat map over two such factors,
    /// else scatter panels.
    pub fn layout(&self) -> Layout {
        match &self.sampling {
            SweepSampling::Grid(levels) => {
                let active: Vec<usize> = (0..levels.len()).filter(|&j| levels[j] > 1).collect();
                match active.as_slice() {
                    [] => Layout::Lines { factor: 0 },
                    [j] => Layout::Lines { factor: *j },
                    [x, y] => Layout::HeatMap { x: *x, y: *y },
                    _ => Layout::Scatter,
                }
            }
            SweepSampling::Samples { .. } => Layout::Scatter,
        }
    }

    /// The finite values of result column `k` over the cases that ran.
    fn values(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        self.cases
            .iter()
            .filter_map(move |c| c.outcome.as_ref().ok().map(|v| v[k]))
            .filter(|v| v.is_finite())
    }

    /// The index of the result column `name`.
    fn column(&self, name: &str) -> Result<usize, SweepPlotError> {
        self.results
            .iter()
            .position(|r| r.name == name)
            .ok_or_else(|| SweepPlotError::UnknownResult {
                name: name.to_string(),
                valid: self.results.iter().map(|r| r.name.clone()).collect(),
            })
    }

    /// The result columns to plot: those `names` (each must exist and hold a number), or by
    /// default every column that holds a number, the first [`MAX_RESULTS`] of them.
    pub fn select(&self, names: Option<&[String]>) -> Result<Selection, SweepPlotError> {
        let holds = |k: usize| self.values(k).next().is_some();
        let without_values: Vec<String> = (0..self.results.len())
            .filter(|&k| !holds(k))
            .map(|k| self.results[k].name.clone())
            .collect();
        match names {
            Some(names) => {
                let mut columns = Vec::new();
                for n in names {
                    let k = self.column(n)?;
                    if !holds(k) {
                        return Err(SweepPlotError::NoValues { name: n.clone() });
                    }
                    if !columns.contains(&k) {
                        columns.push(k);
                    }
                }
                Ok(Selection {
                    columns,
                    left_out: Vec::new(),
                    without_values: Vec::new(),
                })
            }
            None => {
                let numeric: Vec<usize> = (0..self.results.len()).filter(|&k| holds(k)).collect();
                if numeric.is_empty() {
                    return Err(SweepPlotError::NoNumericResults {
                        cases: self.cases.len(),
                        failed: self.failed(),
                        first_error: self
                            .cases
                            .iter()
                            .find_map(|c| c.outcome.as_ref().err().cloned()),
                    });
                }
                Ok(Selection {
                    columns: numeric.iter().take(MAX_RESULTS).copied().collect(),
                    left_out: numeric
                        .iter()
                        .skip(MAX_RESULTS)
                        .map(|&k| self.results[k].name.clone())
                        .collect(),
                    without_values,
                })
            }
        }
    }

    /// Checks the table and that result column `k` exists and holds a number.
    fn plottable(&self, k: usize) -> Result<&ResultColumn, SweepPlotError> {
        self.validate()?;
        let r = self.results.get(k).ok_or_else(|| {
            SweepPlotError::Inconsistent(format!(
                "result column {k} asked for, the table has {}",
                self.results.len()
            ))
        })?;
        if self.values(k).next().is_none() {
            return Err(SweepPlotError::NoValues {
                name: r.name.clone(),
            });
        }
        Ok(r)
    }

    /// The horizontal axis range of factor `j`: its range and every case's value, padded.
    fn factor_range(&self, j: usize) -> (f64, f64) {
        let f = &self.factors[j];
        let vals = self.cases.iter().map(|c| c.factors[j]);
        let (lo, hi) = finite_range(vals.chain([f.low, f.high])).unwrap_or((f.low, f.high));
        padded((lo, hi), 0.04)
    }

    /// The line plot of result column `result` against factor `factor` (640 x 380).
    pub fn line_plot(&self, factor: usize, result: usize) -> Result<Svg, SweepPlotError> {
        let r = self.plottable(result)?;
        let f = self
            .factors
            .get(factor)
            .ok_or_else(|| SweepPlotError::Inconsistent(format!("factor {factor} asked for")))?;
        let (width, height) = (640.0, 380.0);
        let (left, right, top, bottom) = (80.0, 24.0, 52.0, 58.0);
        let (x0, x1) = self.factor_range(factor);
        let (y0, y1) = padded(
            finite_range(self.values(result)).unwrap_or((0.0, 1.0)),
            0.06,
        );
        let xa = Axis {
            v0: x0,
            v1: x1,
            p0: left,
            p1: width - right,
        };
        let ya = Axis {
            v0: y0,
            v1: y1,
            p0: height - bottom,
            p1: top,
        };
        let mut order: Vec<&SweepCase> = self
            .cases
            .iter()
            .filter(|c| c.factors[factor].is_finite())
            .collect();
        order.sort_by(|a, b| {
            a.factors[factor]
                .total_cmp(&b.factors[factor])
                .then(a.index.cmp(&b.index))
        });
        let failed = order.iter().filter(|c| c.outcome.is_err()).count();
        let missing = order
            .iter()
            .filter(|c| c.outcome.as_ref().is_ok_and(|v| !v[result].is_finite()))
            .count();
        let mut svg = Svg::new(width, height);
        svg.text(
            width / 2.0,
            20.0,
            14.0,
            Anchor::Middle,
            "black",
            &format!("{} against {}", label(&r.name, &r.unit), f.name),
        );
        svg.text(
            width / 2.0,
            38.0,
            11.0,
            Anchor::Middle,
            "#555",
            &self.counts_line(order.len(), failed, missing),
        );
        frame(
            &mut svg,
            &xa,
            &ya,
            &label(&f.name, &f.unit),
            &label(&r.name, &r.unit),
            false,
        );
        let pts: Vec<(f64, f64)> = order
            .iter()
            .map(|c| match &c.outcome {
                Ok(v) if v[result].is_finite() => (xa.at(c.factors[factor]), ya.at(v[result])),
                _ => (f64::NAN, f64::NAN),
            })
            .collect();
        svg.polyline(&pts, &Style::stroke(CASE, 1.6));
        let radius = if order.len() > 60 { 1.8 } else { 3.2 };
        let base = height - bottom - 8.0;
        for c in &order {
            let x = c.factors[factor];
            match &c.outcome {
                Ok(v) if v[result].is_finite() => {
                    svg.group(&[
                        ("case", c.index.to_string()),
                        ("x", data(x)),
                        ("value", data(v[result])),
                    ]);
                    svg.circle(xa.at(x), ya.at(v[result]), radius, &Style::fill(CASE, 1.0));
                }
                Ok(_) => {
                    svg.group(&[
                        ("case", c.index.to_string()),
                        ("x", data(x)),
                        ("missing", "1".into()),
                    ]);
                    svg.circle(xa.at(x), base, 3.0, &Style::stroke(MISSING, 1.2));
                }
                Err(e) => {
                    svg.group(&[
                        ("case", c.index.to_string()),
                        ("x", data(x)),
                        ("failed", "1".into()),
                        ("error", e.clone()),
                    ]);
                    cross(&mut svg, xa.at(x), base, 4.0, FAILED);
                }
            }
            svg.end_group();
        }
        legend(&mut svg, width - right - 150.0, top + 14.0, failed, missing);
        Ok(svg)
    }

    /// `N cases, F failed, M without a value`.
    fn counts_line(&self, cases: usize, failed: usize, missing: usize) -> String {
        let mut s = count(cases, "case", "cases");
        if failed > 0 {
            s += &format!(", {failed} failed");
        }
        if missing > 0 {
            s += &format!(", {missing} without a value");
        }
        s
    }

    /// The heat map of result column `result` over factors `x` (horizontal) and `y` (vertical)
    /// of a grid (640 x 440).
    pub fn heat_map(&self, x: usize, y: usize, result: usize) -> Result<Svg, SweepPlotError> {
        let r = self.plottable(result)?;
        let SweepSampling::Grid(levels) = &self.sampling else {
            return Err(SweepPlotError::Inconsistent(
                "a heat map needs a full-factorial grid".into(),
            ));
        };
        if x >= levels.len() || y >= levels.len() || x == y {
            return Err(SweepPlotError::Inconsistent(format!(
                "a heat map over factors {x} and {y} of a grid of {} factors",
                levels.len()
            )));
        }
        let (width, height) = (640.0, 440.0);
        let (left, right, top, bottom) = (80.0, 120.0, 52.0, 74.0);
        let stride = |j: usize| levels[..j].iter().product::<usize>();
        let (sx, sy) = (stride(x), stride(y));
        let (fx, fy) = (&self.factors[x], &self.factors[y]);
        // Half a level step beyond the range at each end: a cell per level, centred on it.
        // A factor of one level, or of a zero-width range, gets a cell a tenth of its value wide
        // (or 1 wide about zero).
        let half = |f: &SweepFactor, n: usize| {
            let h = 0.5 * (f.high - f.low) / n.saturating_sub(1).max(1) as f64;
            if h > 0.0 {
                h
            } else if f.low == 0.0 {
                0.5
            } else {
                0.05 * f.low.abs()
            }
        };
        let (hx, hy) = (half(fx, levels[x]), half(fy, levels[y]));
        let xa = Axis {
            v0: fx.low - hx,
            v1: fx.high + hx,
            p0: left,
            p1: width - right,
        };
        let ya = Axis {
            v0: fy.low - hy,
            v1: fy.high + hy,
            p0: height - bottom,
            p1: top,
        };
        let level_value = |f: &SweepFactor, n: usize, k: usize| {
            if n > 1 {
                f.low + (f.high - f.low) * k as f64 / (n - 1) as f64
            } else {
                0.5 * (f.low + f.high)
            }
        };
        let (c0, c1) = {
            let (a, b) = finite_range(self.values(result)).unwrap_or((0.0, 1.0));
            if b > a { (a, b) } else { padded((a, b), 0.0) }
        };
        let colour_t = |v: f64| (v - c0) / (c1 - c0);
        let failed = self.failed();
        let missing = self
            .cases
            .iter()
            .filter(|c| c.outcome.as_ref().is_ok_and(|v| !v[result].is_finite()))
            .count();
        let mut svg = Svg::new(width, height);
        svg.text(
            width / 2.0,
            20.0,
            14.0,
            Anchor::Middle,
            "black",
            &format!(
                "{} over {} and {}",
                label(&r.name, &r.unit),
                fx.name,
                fy.name
            ),
        );
        let absent = self.design_cases - self.cases.len().min(self.design_cases);
        let mut counts = self.counts_line(self.cases.len(), failed, missing);
        if absent > 0 {
            counts += &format!(", {absent} not in the table (blank)");
        }
        svg.text(width / 2.0, 38.0, 11.0, Anchor::Middle, "#555", &counts);
        let (cw, ch) = (
            (xa.at(fx.low + hx) - xa.at(fx.low - hx)).abs(),
            (ya.at(fy.low + hy) - ya.at(fy.low - hy)).abs(),
        );
        for c in &self.cases {
            let (kx, ky) = ((c.index / sx) % levels[x], (c.index / sy) % levels[y]);
            let (vx, vy) = (
                level_value(fx, levels[x], kx),
                level_value(fy, levels[y], ky),
            );
            let (px, py) = (xa.at(vx) - cw / 2.0, ya.at(vy) - ch / 2.0);
            let mut attrs = vec![
                ("case", c.index.to_string()),
                ("x", data(c.factors[x])),
                ("y", data(c.factors[y])),
            ];
            match &c.outcome {
                Ok(v) if v[result].is_finite() => {
                    attrs.push(("value", data(v[result])));
                    svg.group(&attrs);
                    let fill = viridis(colour_t(v[result]));
                    let mut style = Style::fill(&fill, 1.0);
                    style.stroke = fill.clone();
                    style.width = 0.5;
                    svg.rect(px, py, cw, ch, &style);
                }
                Ok(_) => {
                    attrs.push(("missing", "1".into()));
                    svg.group(&attrs);
                    svg.rect(px, py, cw, ch, &Style::fill("#f2f2f2", 1.0));
                    let mid = py + ch / 2.0;
                    svg.line(
                        px + cw * 0.3,
                        mid,
                        px + cw * 0.7,
                        mid,
                        &Style::stroke(MISSING, 1.2),
                    );
                }
                Err(e) => {
                    attrs.push(("failed", "1".into()));
                    attrs.push(("error", e.clone()));
                    svg.group(&attrs);
                    svg.rect(px, py, cw, ch, &Style::fill(FAILED_FILL, 1.0));
                    let r = 0.3 * cw.min(ch).min(24.0);
                    cross(&mut svg, px + cw / 2.0, py + ch / 2.0, r, FAILED);
                }
            }
            svg.end_group();
        }
        frame(
            &mut svg,
            &xa,
            &ya,
            &label(&fx.name, &fx.unit),
            &label(&fy.name, &fy.unit),
            false,
        );
        // The colour bar: 64 bands from c0 (bottom) to c1 (top), with its own nice ticks.
        let (bx, bw) = (width - right + 22.0, 16.0);
        let (b_top, b_bottom) = (top, height - bottom);
        let ba = Axis {
            v0: c0,
            v1: c1,
            p0: b_bottom,
            p1: b_top,
        };
        let bands = 64;
        let band_h = (b_bottom - b_top) / bands as f64;
        for s in 0..bands {
            let t = (s as f64 + 0.5) / bands as f64;
            let fill = viridis(t);
            let mut style = Style::fill(&fill, 1.0);
            style.stroke = fill.clone();
            style.width = 0.5;
            svg.rect(bx, b_bottom - (s + 1) as f64 * band_h, bw, band_h, &style);
        }
        svg.rect(bx, b_top, bw, b_bottom - b_top, &Style::stroke("#444", 1.0));
        let (bt, bstep) = ba.ticks(6);
        for t in bt {
            svg.group(&[("tick-colour", data(t))]);
            let p = ba.at(t);
            svg.line(bx + bw, p, bx + bw + 4.0, p, &Style::stroke("#444", 1.0));
            let text = tick_label(t, bstep);
            svg.text(bx + bw + 7.0, p + 4.0, 11.0, Anchor::Start, "#333", &text);
            svg.end_group();
        }
        svg.vertical_text(
            width - 10.0,
            (b_top + b_bottom) / 2.0,
            12.0,
            "black",
            &label(&r.name, &r.unit),
        );
        let ly = height - 12.0;
        if failed > 0 {
            svg.rect(left, ly - 10.0, 12.0, 12.0, &Style::fill(FAILED_FILL, 1.0));
            cross(&mut svg, left + 6.0, ly - 4.0, 3.5, FAILED);
            svg.text(
                left + 18.0,
                ly,
                11.0,
                Anchor::Start,
                "#222",
                &format!("failed ({failed})"),
            );
        }
        if missing > 0 {
            svg.rect(
                left + 140.0,
                ly - 10.0,
                12.0,
                12.0,
                &Style::fill("#f2f2f2", 1.0),
            );
            svg.text(
                left + 158.0,
                ly,
                11.0,
                Anchor::Start,
                "#222",
                &format!("no value ({missing})"),
            );
        }
        Ok(svg)
    }

    /// The scatter panels of result column `result` against each factor (up to
    /// [`MAX_PANELS`], three to a row, 300 x 230 each), of the first [`MAX_SCATTER_CASES`]
    /// cases by index.
    pub fn scatter(&self, result: usize) -> Result<Svg, SweepPlotError> {
        let r = self.plottable(result)?;
        let mut cases: Vec<&SweepCase> = self.cases.iter().collect();
        cases.sort_by_key(|c| c.index);
        cases.truncate(MAX_SCATTER_CASES);
        let panels = self.factors.len().min(MAX_PANELS);
        let cols = panels.min(3);
        let rows = panels.div_ceil(cols);
        let (pw, ph, head) = (300.0, 230.0, 48.0);
        let (width, height) = (pw * cols as f64, head + ph * rows as f64);
        let failed = cases.iter().filter(|c| c.outcome.is_err()).count();
        let missing = cases
            .iter()
            .filter(|c| c.outcome.as_ref().is_ok_and(|v| !v[result].is_finite()))
            .count();
        let finite = cases.iter().filter_map(|c| match &c.outcome {
            Ok(v) => Some(v[result]),
            Err(_) => None,
        });
        let (y0, y1) = padded(finite_range(finite).unwrap_or((0.0, 1.0)), 0.06);
        let mut svg = Svg::new(width, height);
        svg.text(
            width / 2.0,
            20.0,
            14.0,
            Anchor::Middle,
            "black",
            &format!("{} against each factor", label(&r.name, &r.unit)),
        );
        let mut counts = self.counts_line(cases.len(), failed, missing);
        if cases.len() < self.cases.len() {
            counts += &format!(" (the first {} of {} drawn)", cases.len(), self.cases.len());
        }
        svg.text(width / 2.0, 38.0, 11.0, Anchor::Middle, "#555", &counts);
        let radius = if cases.len() > 500 { 1.6 } else { 2.6 };
        for j in 0..panels {
            let (ox, oy) = (pw * (j % cols) as f64, head + ph * (j / cols) as f64);
            let (l, rt, t, b) = (ox + 62.0, ox + pw - 12.0, oy + 10.0, oy + ph - 44.0);
            let (x0, x1) = self.factor_range(j);
            let xa = Axis {
                v0: x0,
                v1: x1,
                p0: l,
                p1: rt,
            };
            let ya = Axis {
                v0: y0,
                v1: y1,
                p0: b,
                p1: t,
            };
            let f = &self.factors[j];
            svg.group(&[("panel", f.name.clone())]);
            frame(
                &mut svg,
                &xa,
                &ya,
                &label(&f.name, &f.unit),
                &label(&r.name, &r.unit),
                true,
            );
            for c in &cases {
                let x = c.factors[j];
                if !x.is_finite() {
                    continue;
                }
                match &c.outcome {
                    Ok(v) if v[result].is_finite() => {
                        svg.group(&[
                            ("case", c.index.to_string()),
                            ("x", data(x)),
                            ("value", data(v[result])),
                        ]);
                        svg.circle(xa.at(x), ya.at(v[result]), radius, &Style::fill(CASE, 0.6));
                    }
                    Ok(_) => {
                        svg.group(&[
                            ("case", c.index.to_string()),
                            ("x", data(x)),
                            ("missing", "1".into()),
                        ]);
                        svg.circle(xa.at(x), b - 6.0, 2.5, &Style::stroke(MISSING, 1.0));
                    }
                    Err(_) => {
                        svg.group(&[
                            ("case", c.index.to_string()),
                            ("x", data(x)),
                            ("failed", "1".into()),
                        ]);
                        cross(&mut svg, xa.at(x), b - 6.0, 3.0, FAILED);
                    }
                }
                svg.end_group();
            }
            svg.end_group();
        }
        Ok(svg)
    }

    /// A sentence on the design: its sampling, size and factors with their ranges.
    fn design_sentence(&self) -> String {
        let factors: Vec<String> = self
            .factors
            .iter()
            .map(|f| {
                format!(
                    "{} from {} to {}",
                    label(&f.name, &f.unit),
                    sig(f.low, 6),
                    sig(f.high, 6)
                )
            })
            .collect();
        let over = factors.join(", ");
        match &self.sampling {
            SweepSampling::Grid(levels) => {
                let l: Vec<String> = levels.iter().map(usize::to_string).collect();
                format!(
                    "A full-factorial grid of {} levels ({}) over {over}.",
                    l.join(" × "),
                    count(self.design_cases, "case", "cases")
                )
            }
            SweepSampling::Samples { kind, seed } => {
                let name = match kind.as_str() {
                    "halton" => "the Halton sequence",
                    "sobol" => "the scrambled Sobol sequence",
                    "lhs" => "a Latin hypercube",
                    "mc" => "a Monte Carlo sample",
                    other => other,
                };
                let seed = seed.map_or(String::new(), |s| format!(", seed {s}"));
                format!(
                    "{} of {name}{seed} over {over}.",
                    count(self.design_cases, "case", "cases")
                )
            }
        }
    }

    /// The figures of the chosen result columns (see [`SweepTable::select`]) and the page that
    /// holds them: a header with the model, the design, the cases and failures, the failed
    /// cases listed (the first [`MAX_FAILURES_LISTED`]) and the figures.
    pub fn page(&self, names: Option<&[String]>) -> Result<SweepPage, SweepPlotError> {
        self.validate()?;
        let selection = self.select(names)?;
        let layout = self.layout();
        let mut figures = Vec::new();
        let mut used: Vec<String> = Vec::new();
        for &k in &selection.columns {
            let r = &self.results[k];
            let svg = match layout {
                Layout::Lines { factor } => self.line_plot(factor, k)?,
                Layout::HeatMap { x, y } => self.heat_map(x, y, k)?,
                Layout::Scatter => self.scatter(k)?,
            };
            let mut name = stem(&r.name);
            while used.contains(&name) {
                name.push('_');
            }
            used.push(name.clone());
            let caption = match layout {
                Layout::Lines { factor } => format!(
                    "{} against {}: a marker per case, the line broken where a case failed \
                     (crosses) or has no value",
                    label(&r.name, &r.unit),
                    self.factors[factor].name
                ),
                Layout::HeatMap { x, y } => format!(
                    "{} over {} and {}: a cell per case of the grid, viridis from the smallest \
                     value (dark) to the largest (light); failed cells grey with a cross",
                    label(&r.name, &r.unit),
                    self.factors[x].name,
                    self.factors[y].name
                ),
                Layout::Scatter => format!(
                    "{} against each factor: a dot per case, failed cases as crosses at the \
                     bottom of each panel",
                    label(&r.name, &r.unit)
                ),
            };
            figures.push(Figure { name, caption, svg });
        }
        let mut notes = Vec::new();
        if !selection.left_out.is_empty() {
            notes.push(format!(
                "Plotted the first {MAX_RESULTS} result columns that hold numbers; left out: {} \
                 (name them with --results).",
                selection.left_out.join(", ")
            ));
        }
        if !selection.without_values.is_empty() {
            notes.push(format!(
                "No case has a value in {}: not plotted.",
                selection.without_values.join(", ")
            ));
        }
        if layout == Layout::Scatter && self.cases.len() > MAX_SCATTER_CASES {
            notes.push(format!(
                "The scatter panels draw the first {MAX_SCATTER_CASES} of the table's {} cases \
                 by index.",
                self.cases.len()
            ));
        }
        if self.factors.len() > MAX_PANELS && layout == Layout::Scatter {
            notes.push(format!(
                "Scatter panels for the first {MAX_PANELS} of the {} factors.",
                self.factors.len()
            ));
        }
        if self.cases.len() < self.design_cases {
            notes.push(format!(
                "The table holds {} of the design's {} cases (a shard or an unfinished run).",
                self.cases.len(),
                self.design_cases
            ));
        }
        let html = self.html(layout, &figures, &notes);
        Ok(SweepPage {
            figures,
            notes,
            html,
        })
    }

    /// The page of `figures`.
    fn html(&self, layout: Layout, figures: &[Figure], notes: &[String]) -> String {
        let mut page = HtmlReport::new(&format!("Sweep of {}", self.model));
        page.paragraph(&self.design_sentence());
        let failed = self.failed();
        let mut counts = Table::new("Cases", &["", "count"]);
        counts.row(["in the design".to_string(), self.design_cases.to_string()]);
        counts.row(["in the table".to_string(), self.cases.len().to_string()]);
        counts.row(["ran".to_string(), (self.cases.len() - failed).to_string()]);
        counts.row(["failed".to_string(), failed.to_string()]);
        page.push(Block::Table(counts));
        let kind = match layout {
            Layout::Lines { factor } => format!(
                "Line plots of each result against {}.",
                self.factors[factor].name
            ),
            Layout::HeatMap { x, y } => format!(
                "Heat maps of each result over {} and {}.",
                self.factors[x].name, self.factors[y].name
            ),
            Layout::Scatter => "Scatter plots of each result against each factor.".to_string(),
        };
        page.paragraph(&kind);
        for n in notes {
            page.push(Block::Note(n.clone()));
        }
        page.push(Block::Gallery(
            figures
                .iter()
                .map(|f| (f.svg.finish(), f.caption.clone()))
                .collect(),
        ));
        if failed > 0 {
            let mut header: Vec<String> = vec!["case".into()];
            header.extend(self.factors.iter().map(|f| label(&f.name, &f.unit)));
            header.push("error".into());
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            let mut t = Table::new("Failed cases", &header);
            for c in self
                .cases
                .iter()
                .filter(|c| c.outcome.is_err())
                .take(MAX_FAILURES_LISTED)
            {
                let mut row = vec![c.index.to_string()];
                row.extend(c.factors.iter().map(|&v| sig(v, 6)));
                row.push(c.outcome.as_ref().err().cloned().unwrap_or_default());
                t.row(row);
            }
            page.heading(1, "Failed cases");
            page.push(Block::Table(t));
            if failed > MAX_FAILURES_LISTED {
                page.push(Block::Note(format!(
                    "The first {MAX_FAILURES_LISTED} of {failed} failed cases; the table's error \
                     column holds them all."
                )));
            }
        }
        page.to_html()
    }
}

/// The legend of a line plot: a case's marker, and crosses and open circles where there are.
fn legend(svg: &mut Svg, x: f64, y: f64, failed: usize, missing: usize) {
    svg.circle(x + 6.0, y - 4.0, 3.2, &Style::fill(CASE, 1.0));
    svg.text(x + 16.0, y, 11.0, Anchor::Start, "#222", "case");
    let mut y = y;
    if failed > 0 {
        y += 15.0;
        cross(svg, x + 6.0, y - 4.0, 4.0, FAILED);
        svg.text(
            x + 16.0,
            y,
            11.0,
            Anchor::Start,
            "#222",
            &format!("failed ({failed})"),
        );
    }
    if missing > 0 {
        y += 15.0;
        svg.circle(x + 6.0, y - 4.0, 3.0, &Style::stroke(MISSING, 1.2));
        svg.text(
            x + 16.0,
            y,
            11.0,
            Anchor::Start,
            "#222",
            &format!("no value ({missing})"),
        );
    }
}

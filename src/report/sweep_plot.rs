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
//! The whole plot is a group whose `data-result` names its result column. Non-finite values
//! are never drawn as numbers. [`SweepTable::page`] assembles the plots of
//! the chosen result columns (by default every column that holds a number, at most
//! [`MAX_RESULTS`]) into a self-contained HTML page, with the design and the count of cases and
//! failures in its header and the failed cases listed.

use std::fmt;

use super::ReportError;
use super::html::{Block, HtmlReport};
use super::plot::{PALETTE, nice_ticks, tick_label};
use super::svg::{Anchor, Style, Svg};
use super::table::Table;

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
    let c = viridis_rgb(t).map(|c| c.round() as u8);
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Viridis at `t` (clamped to `[0, 1]`, `0` if not finite) as red, green and blue from 0 to
/// 255 before rounding to whole levels.
fn viridis_rgb(t: f64) -> [f64; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let k = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - k as f64;
    [0, 1, 2].map(|j| {
        let (a, b) = (f64::from(VIRIDIS[k][j]), f64::from(VIRIDIS[k + 1][j]));
        a + f * (b - a)
    })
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

/// How a plot area's frame is drawn.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Frame {
    /// Grid lines across the area, full-size labels.
    Grid,
    /// Grid lines across a small panel, small labels.
    Panel,
    /// Tick marks outside the area only (over a heat map's cells), full-size labels.
    Marks,
}

/// The grid lines (or tick marks), tick labels, frame and axis labels of a plot area.
fn frame(svg: &mut Svg, xa: &Axis, ya: &Axis, x_label: &str, y_label: &str, kind: Frame) {
    let small = kind == Frame::Panel;
    let (top, bottom) = (ya.p1.min(ya.p0), ya.p1.max(ya.p0));
    let (left, right) = (xa.p0.min(xa.p1), xa.p0.max(xa.p1));
    let (grid, marks) = if kind == Frame::Marks {
        (Style::stroke("#444", 1.0), true)
    } else {
        (Style::stroke("#dddddd", 1.0), false)
    };
    let font = if small { 10.0 } else { 11.0 };
    let (xt, xstep) = xa.ticks(if small { 4 } else { 7 });
    for t in xt {
        svg.group(&[("tick-x", data(t))]);
        let x = xa.at(t);
        if marks {
            svg.line(x, bottom, x, bottom + 4.0, &grid);
        } else {
            svg.line(x, top, x, bottom, &grid);
        }
        let text = tick_label(t, xstep);
        svg.text(x, bottom + 14.0, font, Anchor::Middle, "#333", &text);
        svg.end_group();
    }
    let (yt, ystep) = ya.ticks(if small { 4 } else { 6 });
    for t in yt {
        svg.group(&[("tick-y", data(t))]);
        let y = ya.at(t);
        if marks {
            svg.line(left - 4.0, y, left, y, &grid);
        } else {
            svg.line(left, y, right, y, &grid);
        }
        let text = tick_label(t, ystep);
        let gap = if marks { 7.0 } else { 5.0 };
        svg.text(left - gap, y + 4.0, font, Anchor::End, "#333", &text);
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
        svg.group(&[("result", r.name.clone())]);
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
            Frame::Grid,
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
        svg.end_group();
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
        svg.group(&[("result", r.name.clone())]);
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
            Frame::Marks,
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
        svg.end_group();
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
        svg.group(&[("result", r.name.clone())]);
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
                Frame::Panel,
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
        svg.end_group();
        Ok(svg)
    }

    /// A sentence on the design: its sampling, size and factors with their ranges (numbers in
    /// the shortest form that reads back as the same value, as the table writes them).
    fn design_sentence(&self) -> String {
        let factors: Vec<String> = self
            .factors
            .iter()
            .map(|f| format!("{} from {} to {}", label(&f.name, &f.unit), f.low, f.high))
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
                row.extend(c.factors.iter().map(|&v| v.to_string()));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg_to_png;
    use std::collections::BTreeMap;

    /// A drawn element: its tag, its attributes and the `data-` attributes of the groups
    /// around it (without the `data-` prefix).
    struct Element {
        tag: String,
        attrs: BTreeMap<String, String>,
        data: BTreeMap<String, String>,
    }

    fn unescape(s: &str) -> String {
        s.replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&#39;", "'")
            .replace("&amp;", "&")
    }

    fn attributes(tag: &str) -> BTreeMap<String, String> {
        let mut out = BTreeMap::new();
        let mut rest = tag;
        while let Some(eq) = rest.find("=\"") {
            let name = rest[..eq]
                .rsplit(' ')
                .next()
                .unwrap_or_default()
                .to_string();
            let value_start = eq + 2;
            let end = rest[value_start..].find('"').expect("a closing quote") + value_start;
            out.insert(name, unescape(&rest[value_start..end]));
            rest = &rest[end + 1..];
        }
        out
    }

    /// The document's elements in order (its own reader: tags are `<…>`, text is escaped).
    fn elements(doc: &str) -> Vec<Element> {
        let mut stack: Vec<BTreeMap<String, String>> = vec![BTreeMap::new()];
        let mut out = Vec::new();
        let mut rest = doc;
        while let Some(start) = rest.find('<') {
            let end = rest[start..].find('>').expect("a closed tag") + start;
            let tag = &rest[start + 1..end];
            rest = &rest[end + 1..];
            if tag.starts_with("/g") {
                stack.pop();
            } else if tag.starts_with("g ") || tag == "g" {
                let mut data = stack.last().cloned().unwrap_or_default();
                for (k, v) in attributes(tag) {
                    if let Some(k) = k.strip_prefix("data-") {
                        data.insert(k.to_string(), v);
                    }
                }
                stack.push(data);
            } else if !tag.starts_with('/') {
                let name = tag.split([' ', '/']).next().unwrap_or_default().to_string();
                out.push(Element {
                    tag: name,
                    attrs: attributes(tag),
                    data: stack.last().cloned().unwrap_or_default(),
                });
            }
        }
        assert_eq!(stack.len(), 1, "every group is closed");
        out
    }

    fn num(e: &Element, key: &str) -> f64 {
        e.attrs[key].parse().expect("a number")
    }

    /// The linear map from screen position back to value, fitted through the first and last
    /// tick lines whose group holds `key` (among elements `pick` selects).
    fn inverse(
        els: &[Element],
        key: &str,
        coord: &str,
        pick: impl Fn(&Element) -> bool,
    ) -> impl Fn(f64) -> f64 {
        let ticks: Vec<(f64, f64)> = els
            .iter()
            .filter(|e| e.tag == "line" && pick(e))
            .filter_map(|e| Some((num(e, coord), e.data.get(key)?.parse::<f64>().ok()?)))
            .collect();
        assert!(ticks.len() >= 2, "at least two {key} ticks");
        let ((p0, v0), (p1, v1)) = (ticks[0], ticks[ticks.len() - 1]);
        move |p| v0 + (p - p0) * (v1 - v0) / (p1 - p0)
    }

    fn one_factor() -> SweepTable {
        let n = 7;
        let cases = (0..n)
            .map(|i| {
                let k = 1.0 + 3.0 * i as f64 / (n - 1) as f64;
                let outcome = match i {
                    5 => Err("equilibrium not found".to_string()),
                    3 => Ok(vec![k * k, f64::NAN]),
                    _ => Ok(vec![k * k, if i == 1 { f64::INFINITY } else { -k }]),
                };
                SweepCase {
                    index: i,
                    factors: vec![k],
                    outcome,
                }
            })
            .collect();
        SweepTable {
            model: "Test".into(),
            factors: vec![SweepFactor {
                name: "k".into(),
                unit: "N/m".into(),
                low: 1.0,
                high: 4.0,
            }],
            results: vec![
                ResultColumn {
                    name: "y".into(),
                    unit: "m".into(),
                },
                ResultColumn {
                    name: "z".into(),
                    unit: "1".into(),
                },
            ],
            sampling: SweepSampling::Grid(vec![n]),
            design_cases: n,
            cases,
        }
    }

    /// Relative luminance (sRGB, ITU-R BT.709 weights) of channels from 0 to 255.
    fn luminance(c: [f64; 3]) -> f64 {
        let lin = |v: f64| {
            let v = v / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
    }

    fn hex(h: &str) -> [f64; 3] {
        [0, 1, 2].map(|j| f64::from(u8::from_str_radix(&h[1 + 2 * j..3 + 2 * j], 16).unwrap()))
    }

    #[test]
    fn viridis_rises_in_lightness() {
        assert_eq!(viridis(0.0), "#440154");
        assert_eq!(viridis(1.0), "#fde725");
        assert_eq!(viridis(f64::NAN), "#440154");
        let l: Vec<f64> = (0..=1000)
            .map(|k| luminance(viridis_rgb(k as f64 / 1000.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "the map rises strictly");
        // Rounded to whole levels, a step of a hundredth of the range still rises (a step
        // of one level in one channel can undo a thousandth's rise).
        let l: Vec<f64> = (0..=100)
            .map(|k| luminance(hex(&viridis(k as f64 / 100.0))))
            .collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "the colours rise");
        assert!(l[100] > 10.0 * l[0]);
    }

    #[test]
    fn a_line_plot_draws_each_case_where_its_value_is() {
        let t = one_factor();
        assert_eq!(t.layout(), Layout::Lines { factor: 0 });
        let doc = t.line_plot(0, 0).expect("svg").finish();
        let els = elements(&doc);
        let fx = inverse(&els, "tick-x", "x1", |_| true);
        let fy = inverse(&els, "tick-y", "y1", |_| true);
        let dots: Vec<&Element> = els
            .iter()
            .filter(|e| e.tag == "circle" && e.data.contains_key("value"))
            .collect();
        assert_eq!(dots.len(), 6);
        for d in dots {
            let case: usize = d.data["case"].parse().unwrap();
            let c = &t.cases[case];
            let v = c.outcome.as_ref().unwrap()[0];
            assert_eq!(d.data["value"].parse::<f64>().unwrap(), v);
            assert_eq!(d.data["x"].parse::<f64>().unwrap(), c.factors[0]);
            // Positions are written to 0.01 px over a plot 536 px wide, 270 px high.
            assert!(
                (fx(num(d, "cx")) - c.factors[0]).abs() < 0.01 * 3.24 / 536.0,
                "{case}"
            );
            assert!((fy(num(d, "cy")) - v).abs() < 0.01 * 16.9 / 270.0, "{case}");
        }
        let failed: Vec<&Element> = els
            .iter()
            .filter(|e| e.tag == "line" && e.data.contains_key("failed"))
            .collect();
        assert_eq!(failed.len(), 2, "one cross of two lines");
        assert_eq!(failed[0].data["case"], "5");
        assert_eq!(failed[0].data["error"], "equilibrium not found");
        // The line breaks at the failed case: two runs, cases 0-4 and 6 (a single point, so
        // no polyline).
        let lines: Vec<&Element> = els.iter().filter(|e| e.tag == "polyline").collect();
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].attrs["points"].split(' ').count(), 5);
        assert!(doc.contains("7 cases, 1 failed"));
    }

    #[test]
    fn non_finite_values_are_gaps_not_numbers() {
        let t = one_factor();
        let doc = t.line_plot(0, 1).expect("svg").finish();
        assert!(!doc.contains("NaN") && !doc.contains("inf"), "{doc}");
        let els = elements(&doc);
        let missing = els
            .iter()
            .filter(|e| e.tag == "circle" && e.data.contains_key("missing"))
            .count();
        assert_eq!(missing, 2, "the NaN and the infinite value");
        assert!(doc.contains("2 without a value"));
        svg_to_png(&doc, 1.0).expect("resvg reads it");
        let mut s = t.clone();
        s.sampling = SweepSampling::Samples {
            kind: "mc".into(),
            seed: Some(3),
        };
        let doc = s.scatter(1).expect("svg").finish();
        assert!(!doc.contains("NaN") && !doc.contains("inf"));
        svg_to_png(&doc, 1.0).expect("resvg reads it");
    }

    fn two_factors(failing: &[usize]) -> SweepTable {
        let (nx, ny) = (4, 3);
        let cases = (0..nx * ny)
            .map(|i| {
                let (kx, ky) = (i % nx, i / nx);
                let (x, y) = (10.0 * kx as f64 / 3.0, -1.0 + ky as f64);
                let v = (x - 4.0).powi(2) + 5.0 * y;
                SweepCase {
                    index: i,
                    factors: vec![x, y],
                    outcome: if failing.contains(&i) {
                        Err(format!("case {i} failed"))
                    } else {
                        Ok(vec![v])
                    },
                }
            })
            .collect();
        SweepTable {
            model: "Grid".into(),
            factors: vec![
                SweepFactor {
                    name: "a".into(),
                    unit: "kg".into(),
                    low: 0.0,
                    high: 10.0,
                },
                SweepFactor {
                    name: "b".into(),
                    unit: "m".into(),
                    low: -1.0,
                    high: 1.0,
                },
            ],
            results: vec![ResultColumn {
                name: "v".into(),
                unit: "J".into(),
            }],
            sampling: SweepSampling::Grid(vec![nx, ny]),
            design_cases: nx * ny,
            cases,
        }
    }

    #[test]
    fn heat_map_cells_sit_on_their_levels_coloured_in_value_order() {
        let t = two_factors(&[2, 7]);
        assert_eq!(t.layout(), Layout::HeatMap { x: 0, y: 1 });
        let doc = t.heat_map(0, 1, 0).expect("svg").finish();
        let els = elements(&doc);
        let fx = inverse(&els, "tick-x", "x1", |_| true);
        let fy = inverse(&els, "tick-y", "y1", |_| true);
        let cells: Vec<&Element> = els
            .iter()
            .filter(|e| e.tag == "rect" && e.data.contains_key("case"))
            .collect();
        assert_eq!(cells.len(), 12);
        for c in &cells {
            let case = &t.cases[c.data["case"].parse::<usize>().unwrap()];
            let (cx, cy) = (
                num(c, "x") + num(c, "width") / 2.0,
                num(c, "y") + num(c, "height") / 2.0,
            );
            assert!((fx(cx) - case.factors[0]).abs() < 0.02 * 13.33 / 440.0);
            assert!((fy(cy) - case.factors[1]).abs() < 0.02 * 3.0 / 314.0);
        }
        let mut coloured: Vec<(f64, String)> = cells
            .iter()
            .filter_map(|c| Some((c.data.get("value")?.parse().ok()?, c.attrs["fill"].clone())))
            .collect();
        assert_eq!(coloured.len(), 10);
        coloured.sort_by(|a, b| a.0.total_cmp(&b.0));
        let lum: Vec<f64> = coloured.iter().map(|c| luminance(hex(&c.1))).collect();
        assert!(lum.windows(2).all(|w| w[1] > w[0]), "lighter is larger");
        assert_eq!(coloured[0].1, "#440154");
        assert_eq!(coloured[9].1, "#fde725");
        let failed = cells
            .iter()
            .filter(|c| c.data.contains_key("failed"))
            .count();
        assert_eq!(failed, t.failed());
        // The colour bar's ticks lie within the values' range and map linearly.
        let bar = inverse(&els, "tick-colour", "y1", |_| true);
        let top = els
            .iter()
            .filter(|e| e.tag == "rect" && e.attrs["fill"] == "#fde725" && e.data.is_empty())
            .count();
        assert_eq!(
            top, 0,
            "the bar's bands are band centres, never the end colour"
        );
        // The bar's top (y = 52) is the largest value, to the 0.01 px of the written ticks.
        let span = coloured[9].0 - coloured[0].0;
        assert!((bar(52.0) - coloured[9].0).abs() < 0.01 * span / 314.0);
        assert!((bar(366.0) - coloured[0].0).abs() < 0.01 * span / 314.0);
        assert!(doc.contains("12 cases, 2 failed"));
    }

    #[test]
    fn heat_map_gaps_are_marked_and_absent_cells_counted() {
        let mut t = two_factors(&[3]);
        t.cases[5].outcome = Ok(vec![f64::NAN]);
        t.cases.retain(|c| c.index != 8 && c.index != 9);
        let doc = t.heat_map(0, 1, 0).expect("svg").finish();
        assert!(!doc.contains("NaN"));
        let els = elements(&doc);
        let cases: Vec<usize> = els
            .iter()
            .filter(|e| e.tag == "rect" && e.data.contains_key("case"))
            .map(|e| e.data["case"].parse().unwrap())
            .collect();
        assert_eq!(cases, [0, 1, 2, 3, 4, 5, 6, 7, 10, 11]);
        let marked = |key: &str| {
            els.iter()
                .filter(|e| e.tag == "rect" && e.data.contains_key(key))
                .map(|e| e.data["case"].clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(marked("failed"), ["3"]);
        assert_eq!(marked("missing"), ["5"]);
        assert!(doc.contains("10 cases, 1 failed, 1 without a value, 2 not in the table"));
        svg_to_png(&doc, 1.0).expect("resvg reads it");
    }

    #[test]
    fn a_scatter_has_a_panel_per_factor() {
        let mut t = two_factors(&[4]);
        t.sampling = SweepSampling::Samples {
            kind: "sobol".into(),
            seed: Some(1),
        };
        assert_eq!(t.layout(), Layout::Scatter);
        let doc = t.scatter(0).expect("svg").finish();
        let els = elements(&doc);
        for (j, f) in t.factors.iter().enumerate() {
            let in_panel = |e: &Element| e.data.get("panel") == Some(&f.name);
            let fx = inverse(&els, "tick-x", "x1", in_panel);
            let fy = inverse(&els, "tick-y", "y1", in_panel);
            let dots: Vec<&Element> = els
                .iter()
                .filter(|e| e.tag == "circle" && in_panel(e) && e.data.contains_key("value"))
                .collect();
            assert_eq!(dots.len(), 11);
            for d in dots {
                let case = &t.cases[d.data["case"].parse::<usize>().unwrap()];
                let v = case.outcome.as_ref().unwrap()[0];
                assert!((fx(num(d, "cx")) - case.factors[j]).abs() < 1e-4 * 10.0);
                assert!((fy(num(d, "cy")) - v).abs() < 1e-4 * 30.0);
            }
            let crosses = els
                .iter()
                .filter(|e| e.tag == "line" && in_panel(e) && e.data.contains_key("failed"))
                .count();
            assert_eq!(crosses, 2);
        }
    }

    #[test]
    fn selection_names_what_exists() {
        let t = one_factor();
        let e = t.select(Some(&["w".to_string()])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "no result column `w` in this table; its result columns are y, z"
        );
        let mut wide = t.clone();
        wide.results = (0..20)
            .map(|k| ResultColumn {
                name: format!("r{k}"),
                unit: String::new(),
            })
            .collect();
        for c in &mut wide.cases {
            if let Ok(v) = &mut c.outcome {
                *v = (0..20)
                    .map(|k| if k == 19 { f64::NAN } else { k as f64 })
                    .collect();
            }
        }
        let s = wide.select(None).expect("a selection");
        assert_eq!(s.columns, (0..MAX_RESULTS).collect::<Vec<_>>());
        assert_eq!(s.left_out, ["r16", "r17", "r18"]);
        assert_eq!(s.without_values, ["r19"]);
        assert!(matches!(
            wide.select(Some(&["r19".to_string()])),
            Err(SweepPlotError::NoValues { .. })
        ));
        let page = wide.page(None).expect("a page");
        assert_eq!(page.figures.len(), MAX_RESULTS);
        assert!(page.html.contains("left out: r16, r17, r18"));
        let mut failed = t;
        for c in &mut failed.cases {
            c.outcome = Err("no equilibrium".into());
        }
        let e = failed.page(None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "no result column holds a number: 7 of the table's 7 cases failed (the first: no \
             equilibrium)"
        );
    }

    #[test]
    fn the_page_counts_cases_and_lists_failures() {
        let t = two_factors(&[2, 7, 11]);
        let page = t.page(None).expect("a page");
        assert_eq!(page.figures.len(), 1);
        assert_eq!(page.figures[0].name, "v");
        let html = &page.html;
        assert!(
            html.contains("<td>failed</td><td class=\"num\">3</td>"),
            "{html}"
        );
        assert!(html.contains("<td>in the design</td><td class=\"num\">12</td>"));
        assert!(html.contains("A full-factorial grid of 4 × 3 levels (12 cases)"));
        assert!(html.contains("<td>case 7 failed</td>"));
        assert!(html.contains("Heat maps of each result over a and b."));
        let png = svg_to_png(&page.figures[0].svg.finish(), 1.0).expect("a PNG");
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn an_inconsistent_table_is_an_error() {
        let mut t = two_factors(&[]);
        t.sampling = SweepSampling::Grid(vec![4, 4]);
        assert!(matches!(t.validate(), Err(SweepPlotError::Inconsistent(_))));
        let mut t = two_factors(&[]);
        t.cases[0].factors.pop();
        assert!(t.page(None).is_err());
        let mut t = two_factors(&[]);
        t.factors[0].high = f64::NAN;
        assert!(t.heat_map(0, 1, 0).is_err());
        assert!(two_factors(&[]).heat_map(0, 0, 0).is_err());
    }
}

//! `mbody plot TABLE.csv [--out FILE.html] [--results LIST] [--png DIR]`: the plots of a sweep's
//! table on one self-contained HTML page.
//!
//! The table is read as `mbody sweep --out` (or `--merge`) wrote it, through [`mbody::cli::table`]:
//! its `.json` sidecar gives the model, the factors with their units and ranges, the sampling and
//! the columns; the rows give, per case, the factors' values and either the results or the
//! error. [`mbody::report::sweep_plot`] draws them: a line plot of each result over a grid of
//! one factor, a heat map over a full-factorial grid of two, scatter panels against each factor
//! for samples (Halton, Sobol, Latin hypercube, Monte Carlo) and grids of more factors. An empty
//! result field is a case without that value (a mode beyond its degrees of freedom); `NaN` and
//! infinite values are read as the same and never drawn.

use crate::args::{Parsed, Usage, rest, split_flag};
use crate::exit::{Code, Stdout, error_line};
use mbody::cli::table;
use mbody::report::sweep_plot::{
    Layout, ResultColumn, SweepCase, SweepFactor, SweepPlotError, SweepSampling, SweepTable,
};
use mbody::report::{write_figure, write_file};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str =
    "plots of a sweep's table (lines, heat maps, scatter panels) on one HTML page";

const USAGE: &str = "mbody plot TABLE.csv [--out FILE.html] [--results LIST] [--png DIR]";

/// `mbody plot --help`.
pub const HELP: &str = "\
Plots the table of a sweep (`mbody sweep ... --out TABLE.csv`, or a `--merge`d table), read
with the TABLE.csv.json beside it, on one self-contained HTML page: a header with the model,
the design, the count of cases and of failed cases, the failed cases listed with their errors,
then one figure per result column:
  a grid over one factor   a line plot of the result against the factor, a marker per case,
                           the line broken where a case failed (a cross) or has no value;
  a grid over two factors  a heat map over the two factors, a cell per case, coloured by
                           viridis (dark: smallest, light: largest) with a colour bar;
                           failed cells grey with a cross;
  a sample (halton, sobol, lhs, mc) or a grid over more factors
                           scatter panels of the result against each factor (the first 12
                           factors, the first 5000 cases), failed cases as crosses.

usage: mbody plot TABLE.csv [--out FILE.html] [--results LIST] [--png DIR]

options:
  --out FILE.html  the page (default: TABLE.html beside the table)
  --results LIST   comma-separated result columns to plot, as the table's .json names them
                   (mode_1_hz, a_w, q0_z_s, ...); default: every column that holds a number,
                   the first 16, the page saying which were left out
  --png DIR        also write each figure as DIR/COLUMN.svg and DIR/COLUMN.png
  -h, --help       this text

exit codes:
  0  done
  1  no result column holds a number (every case failed), or a file could not be written
  2  the command line is wrong (an unknown option, a result column the table does not have),
     or the table cannot be read as a sweep's (missing, no .json beside it, another kind of
     file, rows that do not fit its columns)";

/// The options of one `mbody plot`.
#[derive(Debug)]
pub struct Options {
    table: PathBuf,
    out: Option<PathBuf>,
    results: Option<Vec<String>>,
    png: Option<PathBuf>,
}

fn wrong(m: impl Into<String>) -> Usage {
    Usage::new("plot", USAGE, m)
}

impl Options {
    /// Reads the arguments after `plot`.
    pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
        let args = rest(parser, "plot", USAGE)?;
        let mut it = args.iter();
        let (mut table, mut out, mut results, mut png) = (None, None, None, None);
        while let Some(a) = it.next() {
            let (flag, inline) = split_flag(a, &[]);
            let mut value = |what: &str| {
                inline
                    .clone()
                    .or_else(|| it.next().cloned())
                    .ok_or_else(|| wrong(format!("{flag} needs {what}")))
            };
            match flag.as_str() {
                "-h" | "--help" => return Ok(Parsed::Help),
                "--out" => out = Some(PathBuf::from(value("a file name for the page")?)),
                "--png" => png = Some(PathBuf::from(value("a directory for the pictures")?)),
                "--results" => {
                    let list = value("a comma-separated list of result columns")?;
                    let names: Vec<String> = list
                        .split(',')
                        .map(|s| s.trim().to_string())
                        .filter(|s| !s.is_empty())
                        .collect();
                    if names.is_empty() {
                        return Err(wrong(format!(
                            "--results needs at least one result column, got `{list}`"
                        )));
                    }
                    results = Some(names);
                }
                o if o.starts_with('-') && o.len() > 1 => {
                    return Err(wrong(format!(
                        "unknown option `{o}`: the options are --out, --results, --png, --help"
                    )));
                }
                _ if table.is_none() => table = Some(PathBuf::from(a)),
                _ => return Err(wrong("one table at a time")),
            }
        }
        match table {
            Some(table) => Ok(Parsed::Run(Options {
                table,
                out,
                results,
                png,
            })),
            None => Err(wrong(
                "no table given: name the CSV file that `mbody sweep --out FILE.csv` wrote",
            )),
        }
    }
}

/// Why a table cannot be plotted, and the exit code it ends with.
#[derive(Debug)]
enum PlotError {
    /// The table or its sidecar cannot be read as a sweep's (exit 2).
    Table(String),
    /// The plots cannot be made from it (exit 1 or 2, as [`code`](PlotError::code) says).
    Plot(SweepPlotError),
    /// An output could not be written (exit 1).
    Write(String),
}

impl PlotError {
    fn code(&self) -> Code {
        match self {
            PlotError::Table(_) => Code::Usage,
            PlotError::Plot(SweepPlotError::NoNumericResults { .. }) => Code::Failed,
            PlotError::Plot(_) => Code::Usage,
            PlotError::Write(_) => Code::Failed,
        }
    }

    fn message(&self) -> String {
        match self {
            PlotError::Table(m) | PlotError::Write(m) => m.clone(),
            PlotError::Plot(e) => e.to_string(),
        }
    }
}

/// Plots the table.
pub fn run(options: &Options, _out: &mut Stdout) -> Code {
    match plot(options) {
        Ok(summary) => {
            error_line(&format!("mbody plot: {summary}"));
            Code::Ok
        }
        Err(e) => {
            error_line(&format!("mbody plot: {}", e.message()));
            e.code()
        }
    }
}

/// The page's file without `--out`: the table's with the extension `.html`.
fn default_out(table: &Path) -> PathBuf {
    table.with_extension("html")
}

fn plot(options: &Options) -> Result<String, PlotError> {
    let path = &options.table;
    let sweep = read(path)?;
    let page = sweep
        .page(options.results.as_deref())
        .map_err(PlotError::Plot)?;
    let out = options.out.clone().unwrap_or_else(|| default_out(path));
    if out == *path {
        return Err(PlotError::Table(format!(
            "the page would overwrite the table `{}`: give --out another file",
            path.display()
        )));
    }
    write_file(&out, page.html.as_bytes()).map_err(|e| PlotError::Write(e.to_string()))?;
    if let Some(dir) = &options.png {
        for f in &page.figures {
            write_figure(dir, &f.name, &f.svg).map_err(|e| PlotError::Write(e.to_string()))?;
        }
    }
    let kind = match sweep.layout() {
        Layout::Lines { .. } => ("line plot", "line plots"),
        Layout::HeatMap { .. } => ("heat map", "heat maps"),
        Layout::Scatter => ("scatter plot", "scatter plots"),
    };
    let n = page.figures.len();
    Ok(format!(
        "{n} {} of {} cases ({} failed) in {}{}",
        if n == 1 { kind.0 } else { kind.1 },
        sweep.cases.len(),
        sweep.failed(),
        out.display(),
        options
            .png
            .as_ref()
            .map_or(String::new(), |d| format!(", pictures in {}", d.display()))
    ))
}

/// A string field of a JSON object, or what is missing.
fn text_of<'a>(v: &'a Value, key: &str, what: &str) -> Result<&'a str, String> {
    v[key]
        .as_str()
        .ok_or_else(|| format!("{what} has no text `{key}`"))
}

/// A number field of a JSON object, or what is missing.
fn number_of(v: &Value, key: &str, what: &str) -> Result<f64, String> {
    v[key]
        .as_f64()
        .ok_or_else(|| format!("{what} has no number `{key}`"))
}

/// The sweep's table at `path`, with its sidecar.
fn read(path: &Path) -> Result<SweepTable, PlotError> {
    let side = table::sidecar_path(path);
    let meta = table::read_sidecar(path).map_err(|e| {
        PlotError::Table(format!(
            "{e}; `mbody plot` reads a table that `mbody sweep --out FILE.csv` (or `--merge`) \
             wrote, with FILE.csv.json beside it"
        ))
    })?;
    let not_ours = |why: String| {
        PlotError::Table(format!(
            "`{}` is not the description of a sweep's table ({why}): give the CSV file that \
             `mbody sweep --out` wrote",
            side.display()
        ))
    };
    if meta["mbody_sweep"].as_u64() != Some(1) {
        return Err(not_ours("no `\"mbody_sweep\": 1`".into()));
    }
    let parsed = || -> Result<_, String> {
        let model = text_of(&meta, "model", "it")?.to_string();
        let factors = meta["factors"]
            .as_array()
            .ok_or("it has no list of `factors`")?
            .iter()
            .map(|f| {
                Ok(SweepFactor {
                    name: text_of(f, "name", "a factor")?.to_string(),
                    unit: text_of(f, "unit", "a factor")?.to_string(),
                    low: number_of(f, "low", "a factor")?,
                    high: number_of(f, "high", "a factor")?,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let columns = meta["columns"]
            .as_array()
            .ok_or("it has no list of `columns`")?
            .iter()
            .map(|c| {
                Ok((
                    text_of(c, "name", "a column")?.to_string(),
                    text_of(c, "unit", "a column")?.to_string(),
                    text_of(c, "header", "a column")?.to_string(),
                ))
            })
            .collect::<Result<Vec<_>, String>>()?;
        let s = &meta["sampling"];
        let kind = text_of(s, "kind", "its `sampling`")?;
        let sampling = match kind {
            "grid" => SweepSampling::Grid(
                s["levels"]
                    .as_array()
                    .ok_or("its grid has no `levels`")?
                    .iter()
                    .map(|l| {
                        l.as_u64()
                            .map(|l| l as usize)
                            .ok_or("a level count is not a count")
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            "halton" | "sobol" | "lhs" | "mc" => SweepSampling::Samples {
                kind: kind.to_string(),
                seed: s["seed"].as_u64(),
            },
            other => {
                return Err(format!(
                    "its sampling `{other}` is none of grid, halton, sobol, lhs, mc"
                ));
            }
        };
        let cases = meta["cases"].as_u64().ok_or("it has no count of `cases`")? as usize;
        Ok((model, factors, columns, sampling, cases))
    };
    let (model, factors, columns, sampling, design_cases) = parsed().map_err(not_ours)?;
    let nf = factors.len();
    let names: Vec<&str> = columns.iter().map(|c| c.0.as_str()).collect();
    let expected_start: Vec<&str> = std::iter::once("case")
        .chain(factors.iter().map(|f| f.name.as_str()))
        .chain(["error"])
        .collect();
    if design_cases == 0 {
        return Err(not_ours("its design has no case".into()));
    }
    if names.len() < nf + 2 || names[..nf + 2] != expected_start[..] {
        return Err(not_ours(format!(
            "its columns start `{}`, a sweep's start with `{}`",
            names
                .iter()
                .take(nf + 2)
                .copied()
                .collect::<Vec<_>>()
                .join(","),
            expected_start.join(",")
        )));
    }
    let results: Vec<ResultColumn> = columns[nf + 2..]
        .iter()
        .map(|(name, unit, _)| ResultColumn {
            name: name.clone(),
            unit: unit.clone(),
        })
        .collect();
    let header: Vec<String> = columns.iter().map(|c| c.2.clone()).collect();
    let text = std::fs::read_to_string(path).map_err(|e| {
        PlotError::Table(format!(
            "cannot read `{}` as text: {e}; give the CSV table (a Parquet file's table is the \
             CSV beside it)",
            path.display()
        ))
    })?;
    let rows = table::read_rows(path, &text, &header, design_cases).map_err(PlotError::Table)?;
    if text.is_empty() {
        return Err(PlotError::Table(format!(
            "`{}` is empty: not yet a table of the sweep that `{}` describes",
            path.display(),
            side.display()
        )));
    }
    let mut cases: BTreeMap<usize, SweepCase> = BTreeMap::new();
    for (index, fields) in rows.rows {
        let field_number = |k: usize| -> Result<f64, PlotError> {
            let f = fields[k].trim();
            if f.is_empty() {
                return Ok(f64::NAN);
            }
            f.parse::<f64>().map_err(|_| {
                PlotError::Table(format!(
                    "the row of case {index} in `{}`: `{}` in the column `{}` is not a number",
                    path.display(),
                    fields[k],
                    header[k]
                ))
            })
        };
        let values = (1..=nf).map(field_number).collect::<Result<Vec<_>, _>>()?;
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(PlotError::Table(format!(
                "the row of case {index} in `{}`: the factor `{}` has no finite value (`{}`)",
                path.display(),
                factors[k].name,
                fields[k + 1]
            )));
        }
        let error = &fields[nf + 1];
        let outcome = if error.is_empty() {
            Ok((nf + 2..header.len())
                .map(field_number)
                .collect::<Result<Vec<_>, _>>()?)
        } else {
            Err(error.clone())
        };
        let case = SweepCase {
            index,
            factors: values,
            outcome,
        };
        if cases.insert(index, case).is_some() {
            return Err(PlotError::Table(format!(
                "`{}` holds case {index} twice",
                path.display()
            )));
        }
    }
    Ok(SweepTable {
        model,
        factors,
        results,
        sampling,
        design_cases,
        cases: cases.into_values().collect(),
    })
}

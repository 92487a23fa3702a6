//! The points of a `table` declaration: written in the model file or read from a CSV file next
//! to it, scaled to SI by the declared units and checked, every error located at the
//! declaration (a CSV file's errors name its line).
//!
//! A table needs at least two points, finite, with strictly increasing abscissae; at most
//! [`MAX_POINTS`] of them, and a file of at most [`MAX_FILE_BYTES`]. A CSV file holds one point
//! a line, `x, y` (a comma, or else white space, between them), in the declared units; blank
//! lines and lines starting with `#` are skipped, and a first line that is not two numbers is
//! taken as a header.

use crate::ast::{TableData, TableDecl};
use crate::diag::{Diagnostic, Span};
use std::path::{Path, PathBuf};

/// Most points of one table.
pub const MAX_POINTS: usize = 100_000;

/// Largest table file read.
pub const MAX_FILE_BYTES: u64 = 8 << 20;

/// A table's points in SI units and, for a table read from a file, the file's absolute path.
pub struct Points {
    pub points: Vec<(f64, f64)>,
    pub file: Option<PathBuf>,
}

/// Reads and checks the points of `decl`, scaling `x` by `fx` and `y` by `fy` to SI. `dir` is the
/// model file's directory; without one a table cannot be read from a file.
pub fn points(
    decl: &TableDecl,
    dir: Option<&Path>,
    fx: f64,
    fy: f64,
) -> Result<Points, Diagnostic> {
    let name = &decl.name.name;
    let (raw, file, at): (Vec<(f64, f64, Span)>, _, _) = match &decl.data {
        TableData::Points(p) => (p.clone(), None, decl.span),
        TableData::File(f, at) => {
            let Some(dir) = dir else {
                return Err(Diagnostic::new(
                    *at,
                    format!("table `{name}` is read from `{f}`, but this model text has no file to read it next to"),
                )
                .with_hint("compile the model from its file (`mbody::model!(\"path.mbd\")`, `mbody_compiler::parse_in`, `EvaluatedModel::compile_in`), or write the points in the model"));
            };
            let path = std::path::absolute(dir.join(f)).unwrap_or_else(|_| dir.join(f));
            let text = read(&path).map_err(|e| Diagnostic::new(*at, e))?;
            let p = csv(&text).map_err(|(line, e)| {
                Diagnostic::new(*at, format!("table `{name}`: {f}:{line}: {e}"))
                    .with_hint("a table file has one point `x, y` a line, in the declared units")
            })?;
            return check(name, p.into_iter(), fx, fy, *at, Some(f)).map(|points| Points {
                points,
                file: Some(path),
            });
        }
    };
    let p = raw.into_iter().map(|(x, y, s)| (s, x, y));
    check(name, p, fx, fy, at, None).map(|points| Points { points, file })
}

/// Where a point is: its span in the model, or its line in a file.
trait Place: Copy {
    /// A diagnostic about this point.
    fn error(self, at: Span, file: Option<&str>, msg: String) -> Diagnostic;
}

impl Place for Span {
    fn error(self, _: Span, _: Option<&str>, msg: String) -> Diagnostic {
        Diagnostic::new(self, msg)
    }
}

impl Place for usize {
    fn error(self, at: Span, file: Option<&str>, msg: String) -> Diagnostic {
        Diagnostic::new(at, format!("{}:{self}: {msg}", file.unwrap_or("")))
    }
}

/// The points scaled to SI, checked: enough of them, finite, increasing.
fn check<P: Place>(
    name: &str,
    raw: impl Iterator<Item = (P, f64, f64)>,
    fx: f64,
    fy: f64,
    at: Span,
    file: Option<&str>,
) -> Result<Vec<(f64, f64)>, Diagnostic> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (place, x, y) in raw {
        if out.len() == MAX_POINTS {
            return Err(place.error(
                at,
                file,
                format!("table `{name}` has more than {MAX_POINTS} points"),
            ));
        }
        let (sx, sy) = (x * fx, y * fy);
        if !sx.is_finite() || !sy.is_finite() {
            return Err(place.error(
                at,
                file,
                format!("the point ({x}, {y}) of table `{name}` is not finite in SI units"),
            ));
        }
        if let Some(&(prev, _)) = out.last()
            && sx <= prev
        {
            return Err(place
                .error(
                    at,
                    file,
                    format!(
                        "the abscissa {x} of table `{name}` does not increase: the point before is at {}",
                        prev / fx
                    ),
                )
                .with_hint("the points of a table are in increasing order of x, each x once"));
        }
        out.push((sx, sy));
    }
    if out.len() < 2 {
        let msg = format!(
            "table `{name}` has {} point{}; an interpolated law needs at least 2",
            out.len(),
            if out.len() == 1 { "" } else { "s" }
        );
        return Err(Diagnostic::new(at, msg));
    }
    Ok(out)
}

/// The text of a table file, refusing anything but a regular file (a pipe or a device could
/// block the build), a file too large, or one not UTF-8.
fn read(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let shown = path.display();
    let meta =
        std::fs::metadata(path).map_err(|e| format!("cannot read table file `{shown}`: {e}"))?;
    if !meta.is_file() {
        return Err(format!(
            "cannot read table file `{shown}`: it is not a regular file"
        ));
    }
    let file =
        std::fs::File::open(path).map_err(|e| format!("cannot read table file `{shown}`: {e}"))?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read table file `{shown}`: {e}"))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!(
            "table file `{shown}` is larger than {} MiB",
            MAX_FILE_BYTES >> 20
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let line = e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        format!("table file `{shown}` is not UTF-8 text (line {line})")
    })
}

/// A point of a file: its line number, `x` and `y`.
type Line = (usize, f64, f64);

/// The points of a CSV text with their line numbers, or the first bad line and what is wrong.
fn csv(text: &str) -> Result<Vec<Line>, (usize, String)> {
    let mut out = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = if line.contains(',') {
            line.split(',').map(str::trim).collect()
        } else {
            line.split_whitespace().collect()
        };
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        match numbers.as_slice() {
            [Some(x), Some(y)] => {
                for (v, f) in [(x, fields[0]), (y, fields[1])] {
                    if !v.is_finite() {
                        return Err((i + 1, format!("`{f}` is not a finite number")));
                    }
                }
                out.push((i + 1, *x, *y));
            }
            // A first line of words is a header.
            _ if first && numbers.iter().all(Option::is_none) => {}
            _ => {
                let shown: String = line.chars().take(40).collect();
                return Err((
                    i + 1,
                    format!("expected two numbers `x, y`, found `{shown}`"),
                ));
            }
        }
        first = false;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_lines_headers_comments_and_errors() {
        let p = csv("deflection, force\n# measured 2024\n0, 0\n\n0.5 ,10\n1\t25\n").unwrap();
        assert_eq!(p, vec![(3, 0.0, 0.0), (5, 0.5, 10.0), (6, 1.0, 25.0)]);
        assert_eq!(csv("0, 0\n1, x\n").unwrap_err().0, 2);
        assert_eq!(csv("0, 0\n1, 2, 3\n").unwrap_err().0, 2);
        assert!(csv("0, 0\n1, inf\n").unwrap_err().1.contains("finite"));
        assert_eq!(csv("x, y\nx, y\n").unwrap_err().0, 2);
        assert!(csv("").unwrap().is_empty());
    }
}

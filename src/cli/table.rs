//! The table of a sweep on disk: CSV rows (RFC 4180) and the JSON sidecar that says which design
//! they belong to, read back for `--resume` and `--merge`.
//!
//! A table file `F` holds a header line and one row per case, each row starting with its case
//! index; `F.json` beside it (the sidecar) holds the design (model, base parameters, factors with
//! units and ranges, sampling, seed, pinned coordinates, results), the columns with their units,
//! and the shard. Two files belong to the same sweep when their sidecars are equal but for the
//! shard, and a row is the same case when its index is: a case is a pure function of the design
//! and its index, so rows of shards merge into the table of one run.

use serde_json::Value;
use std::path::{Path, PathBuf};

/// A CSV field: as it is, or quoted with its quotes doubled where it holds a comma, a quote or a
/// line break (RFC 4180), as `mbody_core::sweep::write_csv` writes it.
pub fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// One CSV line of `fields`, with its line break.
pub fn line(fields: &[String]) -> String {
    let mut s = fields
        .iter()
        .map(|f| field(f))
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    s
}

/// A record of a CSV text: its fields and the byte offset just past its line break.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The fields, unquoted.
    pub fields: Vec<String>,
    /// The end of the record in the text, its line break included.
    pub end: usize,
}

/// The complete records of `text` (RFC 4180: quoted fields may hold commas, quotes and line
/// breaks). A last record without its line break, or inside an unclosed quote, is incomplete
/// (a run stopped while writing it) and is left out; text after a closing quote is an error.
pub fn records(text: &str) -> Result<Vec<Record>, String> {
    let mut out = Vec::new();
    let (mut fields, mut cur, mut quoted, mut after_quote) =
        (Vec::new(), String::new(), false, false);
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if quoted {
            if c == '"' {
                if chars.peek().map(|&(_, d)| d) == Some('"') {
                    cur.push('"');
                    chars.next();
                } else {
                    quoted = false;
                    after_quote = true;
                }
            } else {
                cur.push(c);
            }
            continue;
        }
        match c {
            '"' if cur.is_empty() && !after_quote => quoted = true,
            ',' => {
                fields.push(std::mem::take(&mut cur));
                after_quote = false;
            }
            '\r' if chars.peek().map(|&(_, d)| d) == Some('\n') => {}
            '\n' => {
                fields.push(std::mem::take(&mut cur));
                after_quote = false;
                out.push(Record {
                    fields: std::mem::take(&mut fields),
                    end: i + 1,
                });
            }
            _ if after_quote => {
                return Err(format!(
                    "a character after a closing quote at byte {i}: not a table of mbody sweep"
                ));
            }
            _ => cur.push(c),
        }
    }
    Ok(out)
}

/// The sidecar of the table file `path`: `path` with `.json` appended.
pub fn sidecar_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".json");
    PathBuf::from(s)
}

/// The sidecar of `path`, parsed.
pub fn read_sidecar(path: &Path) -> Result<Value, String> {
    let side = sidecar_path(path);
    let text = std::fs::read_to_string(&side).map_err(|e| {
        format!(
            "cannot read `{}`, the description of the sweep in `{}`: {e}",
            side.display(),
            path.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| format!("`{}` is not JSON: {e}", side.display()))
}

/// `meta` without its shard: what two tables of the same sweep share.
pub fn design_of(meta: &Value) -> Value {
    let mut m = meta.clone();
    if let Some(o) = m.as_object_mut() {
        o.remove("shard");
    }
    m
}

/// The rows of a table file, checked against the header and the sidecar's case count: each row's
/// case index and its line, in file order, and the byte length of the complete rows.
#[derive(Debug)]
pub struct Rows {
    /// `(case index, fields)` per complete row.
    pub rows: Vec<(usize, Vec<String>)>,
    /// The bytes of the header and the complete rows (the rest is an unfinished row).
    pub complete: usize,
}

/// Reads the table `text` of the file `path`, whose header must be `header` and whose case
/// indices must lie below `cases`.
pub fn read_rows(path: &Path, text: &str, header: &[String], cases: usize) -> Result<Rows, String> {
    let records = records(text).map_err(|e| format!("`{}`: {e}", path.display()))?;
    let Some(first) = records.first() else {
        return Ok(Rows {
            rows: Vec::new(),
            complete: 0,
        });
    };
    if first.fields != header {
        return Err(format!(
            "`{}` has other columns than this sweep: its header is `{}`, this sweep's `{}`",
            path.display(),
            first.fields.join(","),
            header.join(",")
        ));
    }
    let mut rows = Vec::new();
    for (k, r) in records.iter().enumerate().skip(1) {
        let index = r.fields[0].parse::<usize>().ok().filter(|&i| i < cases);
        match index {
            Some(i) if r.fields.len() == header.len() => rows.push((i, r.fields.clone())),
            _ => {
                return Err(format!(
                    "line {} of `{}` is not a row of this sweep: {} fields, the case `{}` (this \
                     sweep has {} columns and cases 0 to {})",
                    k + 1,
                    path.display(),
                    r.fields.len(),
                    r.fields[0],
                    header.len(),
                    cases - 1
                ));
            }
        }
    }
    Ok(Rows {
        rows,
        complete: records.last().map_or(0, |r| r.end),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_read_back_as_written() {
        let rows = [
            vec!["0".to_string(), "1.5".into(), String::new()],
            vec!["1".into(), "a, \"quoted\"\nerror".into(), "x\r\ny".into()],
        ];
        let text: String = rows.iter().map(|r| line(r)).collect();
        let back = records(&text).expect("parses");
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].fields, rows[0]);
        assert_eq!(back[1].fields, rows[1]);
        assert_eq!(back[1].end, text.len());
    }

    #[test]
    fn an_unfinished_last_row_is_left_out() {
        let text = "case,x\n0,1\n1,2";
        let r = records(text).expect("parses");
        assert_eq!(r.len(), 2);
        assert_eq!(r[1].end, "case,x\n0,1\n".len());
        assert!(records("\"a\"b\n").is_err());
    }
}

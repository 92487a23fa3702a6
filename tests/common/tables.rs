//! Reading the tables of the terminal summary and of the HTML report back as numbers.
//!
//! A table of the summary is its title line, a header row, a rule of dashes and its rows,
//! columns set apart by at least two spaces; a table of the HTML report is a `<table>` with its
//! title as `<caption>`. [`Shown`] is a displayed number with the rounding its digits imply:
//! a value agrees with it when it is within half a unit of the last digit shown.

/// A table read back: its header and rows of cell texts.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl ReadTable {
    /// A table whose every row has a cell per heading, and at least one row.
    fn checked(title: &str, header: Vec<String>, rows: Vec<Vec<String>>) -> Self {
        for r in &rows {
            assert_eq!(
                r.len(),
                header.len(),
                "`{title}`: row {r:?} against {header:?}"
            );
        }
        assert!(!rows.is_empty(), "`{title}` has no rows");
        ReadTable { header, rows }
    }

    /// The column headed `name`.
    pub fn column(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column `{name}` in {:?}", self.header))
    }

    /// The row whose first cell is `key`.
    pub fn row(&self, key: &str) -> &[String] {
        self.rows
            .iter()
            .find(|r| r[0] == key)
            .unwrap_or_else(|| panic!("no row `{key}` in {:?}", self.rows))
    }
}

fn split_cells(line: &str) -> Vec<String> {
    line.trim()
        .split("  ")
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(str::to_string)
        .collect()
}

/// The summary's table titled exactly `title`. Every row has as many cells as the header.
pub fn text_table(summary: &str, title: &str) -> ReadTable {
    let lines: Vec<&str> = summary.lines().collect();
    let at = lines
        .iter()
        .position(|l| *l == title)
        .unwrap_or_else(|| panic!("the summary has no table `{title}`"));
    let mut header = split_cells(lines[at + 1]);
    assert!(
        lines[at + 2].trim().chars().all(|c| c == '-'),
        "`{title}`: no rule under the header"
    );
    let rows: Vec<Vec<String>> = lines[at + 3..]
        .iter()
        .take_while(|l| !l.trim().is_empty())
        .map(|l| split_cells(l))
        .collect();
    // A matrix's corner heading is empty.
    if rows.first().is_some_and(|r| r.len() == header.len() + 1) {
        header.insert(0, String::new());
    }
    ReadTable::checked(title, header, rows)
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// The cells between each `<tag ...>` and `</tag>` of `html`.
fn cells(html: &str, tag: &str) -> Vec<String> {
    let (open, close) = (format!("<{tag}"), format!("</{tag}>"));
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        if !after.starts_with(['>', ' ']) {
            rest = after;
            continue;
        }
        let start = after.find('>').expect("a closed tag") + 1;
        let end = after.find(&close).expect("a closing tag");
        out.push(unescape(&after[start..end]));
        rest = &after[end + close.len()..];
    }
    out
}

/// The report's table captioned exactly `title`.
pub fn html_table(html: &str, title: &str) -> ReadTable {
    let mut rest = html;
    let table = loop {
        let at = rest
            .find("<caption>")
            .unwrap_or_else(|| panic!("the report has no table `{title}`"));
        let after = &rest[at + "<caption>".len()..];
        let end = after.find("</caption>").expect("a closed caption");
        let close = after.find("</table>").expect("a closed table");
        if unescape(&after[..end]) == title {
            break &after[end..close];
        }
        rest = &after[close..];
    };
    let (head, body) = table.split_once("<tbody>").expect("a body");
    let header = cells(head, "th");
    let rows: Vec<Vec<String>> = body.split("<tr>").skip(1).map(|r| cells(r, "td")).collect();
    ReadTable::checked(title, header, rows)
}

/// A number as displayed: its value and half a unit of its last digit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown {
    pub value: f64,
    pub half_unit: f64,
    /// Significant digits shown (leading zeros not counted).
    pub digits: usize,
}

impl Shown {
    /// Parses `1.5`, `-0.25`, `−3`, `4.712e-4`, `16.0%`; `None` for anything else (`-`, text).
    pub fn parse(text: &str) -> Option<Shown> {
        let t = text.trim().replace('−', "-");
        let (t, scale) = match t.strip_suffix('%') {
            Some(p) => (p.to_string(), 0.01),
            None => (t, 1.0),
        };
        let value: f64 = t.parse().ok()?;
        let (mantissa, exponent) = match t.split_once(['e', 'E']) {
            Some((m, e)) => (m, e.parse::<i32>().ok()?),
            None => (t.as_str(), 0),
        };
        let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
        let digits = mantissa
            .chars()
            .filter(char::is_ascii_digit)
            .skip_while(|&c| c == '0')
            .count();
        Some(Shown {
            value: value * scale,
            half_unit: 0.5 * 10f64.powi(exponent - decimals) * scale,
            digits,
        })
    }

    /// Whether `x` rounds to this display (with a relative allowance of 1e-12 for the
    /// decimal conversion).
    pub fn agrees(&self, x: f64) -> bool {
        (x - self.value).abs() <= self.half_unit * (1.0 + 1e-9) + 1e-12 * x.abs()
    }
}

/// The cell `text` shows `x` within its rounding, with at least `digits` significant digits
/// unless it shows `x` exactly (a zero, a ratio of exactly 1).
#[track_caller]
pub fn assert_shows(what: &str, text: &str, x: f64, digits: usize) {
    let s = Shown::parse(text).unwrap_or_else(|| panic!("{what}: `{text}` is not a number"));
    assert!(
        s.agrees(x),
        "{what}: `{text}` does not show {x:e} (±{:e})",
        s.half_unit
    );
    assert!(
        s.digits >= digits || s.value == x,
        "{what}: `{text}` shows {} significant digits, fewer than {digits}",
        s.digits
    );
}

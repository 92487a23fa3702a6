//! Tables for the terminal and for HTML.
//!
//! A [`Table`] is a title, a header row and rows of already formatted cells. [`Table::to_text`]
//! aligns the columns for a fixed-width terminal (numbers right-aligned, text left-aligned);
//! [`Table::to_html`] writes an escaped `<table>`.

use super::svg::escape;

/// A table of formatted cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The caption.
    pub title: String,
    /// Column headings.
    pub header: Vec<String>,
    /// Rows; a short row is padded with empty cells.
    pub rows: Vec<Vec<String>>,
}

fn looks_numeric(s: &str) -> bool {
    let t = s.trim();
    !t.is_empty()
        && t.chars().next().is_some_and(|c| {
            c.is_ascii_digit() || ((c == '-' || c == '+' || c == '−') && t.chars().count() > 1)
        })
        && t.chars().all(|c| {
            c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+' | '−' | ' ' | '%')
        })
}

impl Table {
    /// An empty table with a title and column headings.
    pub fn new(title: &str, header: &[&str]) -> Self {
        Table {
            title: title.to_string(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }

    fn columns(&self) -> usize {
        self.rows
            .iter()
            .map(Vec::len)
            .chain([self.header.len()])
            .max()
            .unwrap_or(0)
    }

    /// The table as aligned plain text, title first.
    pub fn to_text(&self) -> String {
        let n = self.columns();
        let cell = |r: &[String], j: usize| r.get(j).cloned().unwrap_or_default();
        let mut widths = vec![0; n];
        for r in std::iter::once(&self.header).chain(&self.rows) {
            for (j, w) in widths.iter_mut().enumerate() {
                *w = (*w).max(cell(r, j).chars().count());
            }
        }
        let numeric: Vec<bool> = (0..n)
            .map(|j| {
                let cells: Vec<String> = self.rows.iter().map(|r| cell(r, j)).collect();
                cells.iter().any(|c| !c.is_empty())
                    && cells.iter().all(|c| c.is_empty() || looks_numeric(c))
            })
            .collect();
        let line = |r: &[String]| {
            let parts: Vec<String> = (0..n)
                .map(|j| {
                    let c = cell(r, j);
                    let pad = widths[j] - c.chars().count();
                    if numeric[j] {
                        format!("{}{c}", " ".repeat(pad))
                    } else {
                        format!("{c}{}", " ".repeat(pad))
                    }
                })
                .collect();
            format!("  {}", parts.join("  ").trim_end())
        };
        let mut s = String::new();
        if !self.title.is_empty() {
            s += &self.title;
            s.push('\n');
        }
        if !self.header.is_empty() {
            s += &line(&self.header);
            s.push('\n');
            let total: usize = widths.iter().sum::<usize>() + 2 * n.saturating_sub(1);
            s += &format!("  {}\n", "-".repeat(total));
        }
        for r in &self.rows {
            s += &line(r);
            s.push('\n');
        }
        s
    }

    /// The table as an HTML `<table>` with a caption.
    pub fn to_html(&self) -> String {
        let n = self.columns();
        let mut s = String::from("<table>\n");
        if !self.title.is_empty() {
            s += &format!("<caption>{}</caption>\n", escape(&self.title));
        }
        if !self.header.is_empty() {
            s += "<thead><tr>";
            for j in 0..n {
                let h = self.header.get(j).map(String::as_str).unwrap_or("");
                s += &format!("<th>{}</th>", escape(h));
            }
            s += "</tr></thead>\n";
        }
        s += "<tbody>\n";
        for r in &self.rows {
            s += "<tr>";
            for j in 0..n {
                let c = r.get(j).map(String::as_str).unwrap_or("");
                let class = if looks_numeric(c) {
                    " class=\"num\""
                } else {
                    ""
                };
                s += &format!("<td{class}>{}</td>", escape(c));
            }
            s += "</tr>\n";
        }
        s += "</tbody></table>\n";
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligns_and_escapes() {
        let mut t = Table::new("T", &["name", "value"]);
        t.row(["a", "1.5"]);
        t.row(["long<name>", "-22.25"]);
        let text = t.to_text();
        assert!(text.contains("  a              1.5\n"), "{text}");
        assert!(t.to_html().contains("long&lt;name&gt;"));
    }
}

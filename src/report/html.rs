//! A self-contained HTML report: headings, paragraphs, tables, inline SVG figures, preformatted
//! text and a list of symbol definitions, with its style sheet inline, so one file holds it all.

use super::svg::escape;
use super::table::Table;

/// One block of a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 1 to 3.
    Heading(u8, String),
    /// A paragraph of plain text (escaped).
    Paragraph(String),
    /// A table.
    Table(Table),
    /// A figure: an SVG document inlined as it is, with a caption.
    Figure {
        /// The SVG document.
        svg: String,
        /// The caption.
        caption: String,
    },
    /// Figures side by side (wrapping), each with its caption.
    Gallery(Vec<(String, String)>),
    /// Preformatted text (formulas, matrices).
    Pre(String),
    /// A list of symbols and what they mean.
    Symbols(Vec<(String, String)>),
    /// A highlighted note (a result not computed, a warning).
    Note(String),
}

/// A report under construction.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HtmlReport {
    /// The page title and first heading.
    pub title: String,
    /// The blocks in order.
    pub blocks: Vec<Block>,
}

const STYLE: &str = "body{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;\
line-height:1.45;color:#222}h1{border-bottom:2px solid #1f3b73}h2{margin-top:2em;\
border-bottom:1px solid #ccc}table{border-collapse:collapse;margin:1em 0;font-size:.9em}\
caption{text-align:left;font-weight:bold;padding:.3em 0}th,td{border:1px solid #ccc;\
padding:.2em .5em;text-align:left}td.num{text-align:right;font-family:monospace}\
pre{background:#f6f6f6;padding:.8em;overflow-x:auto}figure{margin:1em 0;display:inline-block;\
vertical-align:top}figcaption{font-size:.9em;color:#444;max-width:40em}\
.note{background:#fff4e0;border-left:4px solid #e69500;padding:.6em 1em}\
dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}dt{font-family:monospace}\
dd{margin:0}";

impl HtmlReport {
    /// An empty report.
    pub fn new(title: &str) -> Self {
        HtmlReport {
            title: title.to_string(),
            blocks: Vec::new(),
        }
    }

    /// Appends a block.
    pub fn push(&mut self, block: Block) {
        self.blocks.push(block);
    }

    /// Appends a heading.
    pub fn heading(&mut self, level: u8, text: &str) {
        self.push(Block::Heading(level, text.to_string()));
    }

    /// Appends a paragraph.
    pub fn paragraph(&mut self, text: &str) {
        self.push(Block::Paragraph(text.to_string()));
    }

    /// The whole page.
    pub fn to_html(&self) -> String {
        let mut s = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>{t}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{t}</h1>\n",
            t = escape(&self.title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(level, text) => {
                    let l = (*level).clamp(1, 3) + 1;
                    s += &format!("<h{l}>{}</h{l}>\n", escape(text));
                }
                Block::Paragraph(text) => s += &format!("<p>{}</p>\n", escape(text)),
                Block::Table(t) => s += &t.to_html(),
                Block::Figure { svg, caption } => {
                    s += &format!(
                        "<figure>\n{svg}<figcaption>{}</figcaption>\n</figure>\n",
                        escape(caption)
                    );
                }
                Block::Gallery(figures) => {
                    s += "<div>\n";
                    for (svg, caption) in figures {
                        s += &format!(
                            "<figure>\n{svg}<figcaption>{}</figcaption>\n</figure>\n",
                            escape(caption)
                        );
                    }
                    s += "</div>\n";
                }
                Block::Pre(text) => s += &format!("<pre>{}</pre>\n", escape(text)),
                Block::Symbols(list) => {
                    s += "<dl>\n";
                    for (sym, meaning) in list {
                        s += &format!("<dt>{}</dt><dd>{}</dd>\n", escape(sym), escape(meaning));
                    }
                    s += "</dl>\n";
                }
                Block::Note(text) => s += &format!("<p class=\"note\">{}</p>\n", escape(text)),
            }
        }
        s += "</body>\n</html>\n";
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_page() {
        let mut r = HtmlReport::new("R & D");
        r.heading(1, "Part <1>");
        r.push(Block::Symbols(vec![("q".into(), "coordinates".into())]));
        let html = r.to_html();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<title>R &amp; D</title>") && html.contains("Part &lt;1&gt;"));
        assert!(html.trim_end().ends_with("</html>"));
    }
}

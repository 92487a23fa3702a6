//! Diagnostics: byte spans into the model text, and errors rendered the way rustc renders its own,
//! `file:line:column: message`, the offending line and a caret under the span.

use std::fmt::Write;

/// A byte range `start..end` of the model text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// Byte offset of the first character.
    pub start: usize,
    /// Byte offset just past the last character.
    pub end: usize,
}

impl Span {
    /// The span `start..end`.
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

/// One error in a model file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// Where in the model text.
    pub span: Span,
    /// What is wrong.
    pub message: String,
    /// What would be right, where the compiler can tell.
    pub hint: Option<String>,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn new(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            span,
            message: message.into(),
            hint: None,
        }
    }

    /// The error with a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// `file:line:col: message`, the line, a caret under the span, and the hint.
    pub fn render(&self, file: &str, text: &str) -> String {
        let start = floor_char_boundary(text, self.span.start.min(text.len()));
        let (line, col) = line_col(text, start);
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let line_text = &text[line_start..line_end];
        let end = floor_char_boundary(text, self.span.end.clamp(start, line_end));
        let width = text[start..end].chars().count().max(1);
        let gutter = line.to_string().len();
        let mut s = String::new();
        let _ = writeln!(s, "{file}:{line}:{col}: {}", self.message);
        let _ = writeln!(s, "{:gutter$} |", "");
        let _ = writeln!(s, "{line} | {line_text}");
        let _ = write!(
            s,
            "{:gutter$} | {}{}",
            "",
            " ".repeat(col - 1),
            "^".repeat(width)
        );
        if let Some(h) = &self.hint {
            let _ = write!(s, "\n{:gutter$} = hint: {h}", "");
        }
        s
    }
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// One-based line and column (in characters) of byte offset `at`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = floor_char_boundary(text, at.min(text.len()));
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The result of a compiler stage that can report many errors.
pub type Result<T> = std::result::Result<T, Vec<Diagnostic>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_file_line_column_and_caret() {
        let text = "param a = 1 kg\nparam b = 2 qq \"x\"\n";
        let d = Diagnostic::new(Span::new(27, 29), "unknown unit `qq`").with_hint("try kg");
        assert_eq!(line_col(text, d.span.start), (2, 13));
        let r = d.render("m.mbd", text);
        assert_eq!(
            r,
            "m.mbd:2:13: unknown unit `qq`\n  |\n2 | param b = 2 qq \"x\"\n  |             ^^\n  = hint: try kg"
        );
    }

    #[test]
    fn spans_past_the_end_and_inside_characters_do_not_panic() {
        let text = "a = 35°";
        let d = Diagnostic::new(Span::new(6, 100), "x");
        assert!(d.render("f", text).contains("1:7"));
        let d = Diagnostic::new(Span::new(7, 3), "x");
        assert!(d.render("f", text).starts_with("f:1:7"));
    }
}

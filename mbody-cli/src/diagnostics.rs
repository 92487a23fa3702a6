//! A model's errors, written for people (`error: ` and [`Diagnostic::render`]: the text that
//! `mbody::model!` gives rustc, so the same lines as the build, and at most
//! [`mbody_compiler::MAX_ERRORS`] of them like the build) or for programs (one JSON object per
//! line, every error).
//!
//! In JSON, `line` and `column` locate the first character of the error's span and `end_line`,
//! `end_column` the position just past its last: 1-based, columns counted in characters (Unicode
//! scalar values, as [`mbody_compiler::line_col`] counts them), the end exclusive.

use mbody_compiler::{Diagnostic, MAX_ERRORS, line_col};

/// The errors of the model `file` (as named to the user) with text `text`, as the build shows
/// them: each `error: ` and its rendering, then a blank line; past [`MAX_ERRORS`], one line with
/// the count of the rest.
pub fn human(file: &str, text: &str, errors: &[Diagnostic]) -> String {
    let mut s = String::new();
    for d in errors.iter().take(MAX_ERRORS) {
        s.push_str("error: ");
        s.push_str(&d.render(file, text));
        s.push_str("\n\n");
    }
    if errors.len() > MAX_ERRORS {
        s.push_str(&format!(
            "error: {file}: and {} more errors\n\n",
            errors.len() - MAX_ERRORS
        ));
    }
    let n = errors.len();
    s.push_str(&format!(
        "error: `{file}` is not a valid model: {n} error{}",
        if n == 1 { "" } else { "s" }
    ));
    s
}

/// The errors of a served model's file as [`human`] shows them, from the renderings that the
/// page gets: the first [`MAX_ERRORS`] (the source passes one more when there are more, since
/// it does not count the rest).
pub fn served(file: &str, errors: &[mbody::serve::Diagnostic]) -> String {
    let mut s = String::new();
    for d in errors.iter().take(MAX_ERRORS) {
        s.push_str("error: ");
        s.push_str(&d.rendered);
        s.push_str("\n\n");
    }
    let n = errors.len();
    if n > MAX_ERRORS {
        s.push_str(&format!("error: {file}: and more errors\n\n"));
        s.push_str(&format!(
            "error: `{file}` is not a valid model: more than {MAX_ERRORS} errors"
        ));
    } else {
        s.push_str(&format!(
            "error: `{file}` is not a valid model: {n} error{}",
            if n == 1 { "" } else { "s" }
        ));
    }
    s
}

/// One error as one line of JSON: `file`, `line`, `column`, `end_line`, `end_column`,
/// `severity` (`"error"`), `message`, `hints` (an array, empty where the compiler has none) and
/// `rendered` (the text [`human`] shows for it).
pub fn json(file: &str, text: &str, d: &Diagnostic) -> String {
    let start = d.span.start.min(text.len());
    let end = d.span.end.clamp(start, text.len());
    let (line, column) = line_col(text, start);
    let (end_line, end_column) = line_col(text, end);
    serde_json::json!({
        "file": file,
        "line": line,
        "column": column,
        "end_line": end_line,
        "end_column": end_column,
        "severity": "error",
        "message": d.message,
        "hints": d.hint.iter().collect::<Vec<_>>(),
        "rendered": d.render(file, text),
    })
    .to_string()
}

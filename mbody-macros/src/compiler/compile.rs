//! The compiler pipeline: text → syntax tree → checked model on one graph → equations → checks →
//! Rust items. Every stage reports all the errors it can find before the pipeline stops.

use crate::compiler::diag::{Diagnostic, Result};
use crate::compiler::generate::{Source, generate};
use crate::compiler::{checks, equations, lower, syntax};
use proc_macro2::TokenStream;

/// Words that cannot name a generated Rust item or field.
const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
];

/// Compiles model text into Rust items.
pub fn compile(text: &str, source: &Source) -> Result<TokenStream> {
    let file = syntax::parse(text)?;
    let mut errors = Vec::new();
    let rust_names = file
        .model
        .iter()
        .map(|m| &m.0)
        .chain(file.params.iter().map(|p| &p.name));
    for name in rust_names {
        if RUST_KEYWORDS.contains(&name.name.as_str()) {
            errors.push(Diagnostic::new(
                name.span,
                format!(
                    "`{}` is a Rust keyword and cannot name a model or parameter",
                    name.name
                ),
            ));
        }
    }
    let mut model = match lower::lower(text, &file) {
        Ok(m) => m,
        Err(mut e) => {
            errors.append(&mut e);
            return Err(errors);
        }
    };
    if !errors.is_empty() {
        return Err(errors);
    }
    let eq = equations::derive(&mut model);
    checks::check(&model, &eq, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(generate(&model, &eq, source))
}

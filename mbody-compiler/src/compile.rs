//! The compiler pipeline: text → syntax tree → checked model on one graph → equations → checks →
//! Rust items. Every stage reports all the errors it can find before the pipeline stops.

use crate::diag::{Diagnostic, Result, Span};
#[cfg(feature = "model")]
use crate::evaluated::EvaluatedModel;
use crate::generate::{Source, generate};
use crate::{ast, checks, equations, lower, syntax};
use proc_macro2::TokenStream;
use std::path::{Path, PathBuf};

/// Words that cannot name a generated Rust item or field.
const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
];

/// A parsed model file: the syntax tree, not yet checked.
pub struct Syntax {
    file: ast::File,
    /// The model file's directory, where `table ... from "file.csv"` is read.
    dir: Option<PathBuf>,
}

impl Syntax {
    /// The data files the model reads (its tables' CSV files), named relative to the model
    /// file's directory, in the order declared; none for text parsed without a directory. A
    /// page that follows the model file watches these too.
    pub fn data_files(&self) -> Vec<PathBuf> {
        let Some(dir) = &self.dir else {
            return Vec::new();
        };
        self.file
            .tables
            .iter()
            .filter_map(|t| match &t.data {
                ast::TableData::File(f, _) => Some(dir.join(f)),
                ast::TableData::Points(_) => None,
            })
            .collect()
    }
}

/// A checked model: names resolved, dimensions and structure checked, equations derived on one
/// expression graph. All that is left is to write it out.
pub struct Checked {
    model: lower::Model,
    equations: equations::Equations,
}

/// Parses model text. Syntax errors are reported several at a time, each located. A model
/// parsed so has no directory: a table read from a file is an error at [`check`]; see
/// [`parse_in`].
pub fn parse(text: &str) -> Result<Syntax> {
    syntax::parse(text).map(|file| Syntax { file, dir: None })
}

/// Parses model text whose tables are read from files named relative to `dir`, the model file's
/// directory (at [`check`]).
pub fn parse_in(text: &str, dir: &Path) -> Result<Syntax> {
    syntax::parse(text).map(|file| Syntax {
        file,
        dir: Some(dir.to_path_buf()),
    })
}

/// Resolves names, checks units and structure, and derives the equations of motion of a parsed
/// model. `text` is the text that `syntax` was parsed from. Closed loops (`join`, `constraint`)
/// are assembled and their rank examined; their constraint equations join the outputs.
pub fn check(text: &str, syntax: &Syntax) -> Result<Checked> {
    let file = &syntax.file;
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
    let mut model = match lower::lower(text, file, syntax.dir.as_deref()) {
        Ok(m) => m,
        Err(mut e) => {
            errors.append(&mut e);
            return Err(errors);
        }
    };
    if !errors.is_empty() {
        return Err(errors);
    }
    let equations = equations::derive(&mut model);
    checks::check(&model, &equations, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(Checked { model, equations })
}

/// A coordinate that the assembly of the closed loops moved far from its written value: by more
/// than [`FAR_MOVE`] in the assembly's dimensionless units (a radian, or the model's size `L`).
#[derive(Debug, Clone, PartialEq)]
pub struct FarMove {
    /// The coordinate's name.
    pub name: String,
    /// Its written value, SI.
    pub written: f64,
    /// Its assembled value, SI.
    pub assembled: f64,
    /// Its SI unit: `rad` for an angle (a dimensionless coordinate), else such as `m`.
    pub unit: String,
    /// Where it is declared.
    pub span: Span,
}

/// The dimensionless move (radians, or lengths over the model's size) beyond which the
/// assembly's change of a coordinate is worth a warning: half a radian.
pub const FAR_MOVE: f64 = 0.5;

impl Checked {
    /// The coordinates the loops' assembly moved by more than [`FAR_MOVE`] (none for a tree):
    /// a closed configuration far from the one written, which the user may not have meant (the
    /// minimum-norm assembly may turn the frame rather than the links).
    pub fn far_assembly_moves(&self) -> Vec<FarMove> {
        let lp = &self.model.loops;
        lp.moved
            .iter()
            .filter(|&&(j, d)| (d / lp.coord_scale[j]).abs() > FAR_MOVE)
            .map(|&(j, _)| {
                let c = &self.model.coords[j];
                FarMove {
                    name: c.name.clone(),
                    written: lp.written[j],
                    assembled: lp.assembled[j],
                    unit: if c.dim == crate::units::Dim::NONE {
                        "rad".into()
                    } else {
                        c.dim.to_string()
                    },
                    span: c.span,
                }
            })
            .collect()
    }

    /// The checked model: its symbols, bodies and elements.
    #[cfg(test)]
    pub(crate) fn model(&self) -> &lower::Model {
        &self.model
    }

    /// The Rust items of the model: its type, parameter struct, metadata and `Model` impl.
    pub fn tokens(&self, source: &Source) -> TokenStream {
        generate(&self.model, &self.equations, source)
    }

    /// The model evaluated at run time: one instruction tape per function.
    #[cfg(feature = "model")]
    pub fn evaluated(&self) -> EvaluatedModel {
        EvaluatedModel::new(&self.model, &self.equations)
    }
}

/// Compiles model text into Rust items: [`parse`], [`check`], [`Checked::tokens`]. Tables are
/// read from files next to `source.path`, if the model has a file.
pub fn compile(text: &str, source: &Source) -> Result<TokenStream> {
    let dir = source.path.and_then(|p| Path::new(p).parent());
    let syntax = match dir {
        Some(dir) => parse_in(text, dir)?,
        None => parse(text)?,
    };
    Ok(check(text, &syntax)?.tokens(source))
}

//! The mbody model compiler, as a plain library: model text → syntax tree → checked model on one
//! hash-consed expression graph → equations of motion → Rust tokens.
//!
//! The stages are [`parse`] ([`Syntax`]), [`check`] ([`Checked`]: names, units, structure,
//! Lagrange's equations and their derivatives) and [`Checked::tokens`]; [`compile`] runs them all and
//! [`expand`] is what `mbody::model!` does with its argument. `EvaluatedModel` (cargo feature
//! `model`) is the second back end: the same graph outputs as instruction tapes, evaluated at
//! run time from the model text (`Checked::evaluated`, `EvaluatedModel::compile`), implementing
//! `mbody_core::Model`. Both back ends walk one list of functions, [`Function`], and describe
//! the model from one `ModelInfo` source (`info.rs`). Every error is a [`Diagnostic`]
//! located in the model text; [`Diagnostic::render`] writes it the way rustc writes its own.
//!
//! On any text the compiler returns tokens or located errors in bounded time and stack: it runs
//! inside rustc, on rustc's stack. Operator chains are parsed with explicit stacks; brackets
//! (64), expression trees (200 levels) and resolution through definitions (400) are bounded;
//! the graph algorithms never recurse on the depth of an expression. `tests/hostile.rs` holds
//! it to that on a 1 MiB stack with a deadline per input.
//!
//! ```
//! let text = "model Osc \"a mass on a spring\"
//! param k = 800 N/m
//! coord x = 0 m
//! body b { mass 2 [kg]  inertia 1 [kg*m^2]  pose free(0 [m], x)  angle 0 }
//! spring s on x k k
//! ";
//! let source = mbody_compiler::Source { name: "osc.mbd", path: None };
//! let tokens = mbody_compiler::compile(text, &source).expect("a valid model");
//! assert!(tokens.to_string().contains("struct Osc"));
//!
//! let bad = "model M \"m\"\nparam k = 1 furlong\n";
//! let errors = mbody_compiler::compile(bad, &source).unwrap_err();
//! let unit = errors.iter().find(|e| e.message.contains("furlong")).expect("a unit error");
//! assert!(unit.render("m.mbd", bad).starts_with("m.mbd:2:13: unknown unit `furlong`"));
//! ```

#![warn(missing_docs)]

mod assemble;
mod ast;
mod checks;
mod compile;
mod diag;
mod diff;
mod emit;
mod equations;
#[cfg(feature = "model")]
mod evaluated;
mod fit;
mod functions;
mod generate;
mod graph;
mod info;
mod loops;
mod lower;
mod pchip;
mod svd;
mod syntax;
mod tables;
#[cfg(feature = "model")]
mod tape;
#[cfg(test)]
mod tests;
mod units;

pub use compile::{Checked, FAR_MOVE, FarMove, Syntax, check, compile, parse, parse_in};
pub use diag::{Diagnostic, Result, Span, line_col};
#[cfg(feature = "model")]
pub use evaluated::{EvaluatedModel, FOREIGN_PARAMS, Params, Scratch};
pub use functions::{Arg, Function};
pub use generate::Source;

use quote::quote;

/// Most errors that one expansion shows; the rest are counted in one more.
pub const MAX_ERRORS: usize = 50;

/// Expands `model!(...)`: reads the model file or inline text, compiles it, and turns each error
/// into a `compile_error!` that shows the file, line, column and the offending line.
pub fn expand(input: proc_macro2::TokenStream) -> proc_macro2::TokenStream {
    let lit: syn::LitStr = match syn::parse2(input) {
        Ok(l) => l,
        Err(e) => {
            let msg = format!(
                "{e}: `model!` takes one string literal, a model file path such as \"models/car.mbd\" or the model text"
            );
            return quote! { ::core::compile_error!(#msg); };
        }
    };
    let value = lit.value();
    let is_path = !value.contains('\n') && value.trim_end().ends_with(".mbd");
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let (text, name, path) = if is_path {
        let full = std::path::Path::new(&dir).join(value.trim());
        match std::fs::read_to_string(&full) {
            Ok(t) => (t, value.clone(), Some(full.display().to_string())),
            Err(e) => {
                let msg = format!("cannot read model file `{}`: {e}", full.display());
                return quote::quote_spanned! { lit.span() => ::core::compile_error!(#msg); };
            }
        }
    } else {
        (value.clone(), "<inline>".to_string(), None)
    };
    let source = generate::Source {
        name: &name,
        path: path.as_deref(),
    };
    // Model text inside the macro reads its tables' files relative to the crate's manifest.
    let compiled = match path {
        Some(_) => compile(&text, &source),
        None => parse_in(&text, std::path::Path::new(&dir))
            .and_then(|syntax| Ok(check(&text, &syntax)?.tokens(&source))),
    };
    match compiled {
        Ok(t) => t,
        Err(errors) => {
            let track = path
                .as_ref()
                .map(|p| quote! { const _: &str = include_str!(#p); });
            let mut shown: Vec<String> = errors
                .iter()
                .take(MAX_ERRORS)
                .map(|d| d.render(&name, &text))
                .collect();
            if errors.len() > MAX_ERRORS {
                shown.push(format!(
                    "{name}: and {} more errors",
                    errors.len() - MAX_ERRORS
                ));
            }
            let errs = shown.iter().map(|msg| {
                quote::quote_spanned! { lit.span() => ::core::compile_error!(#msg); }
            });
            quote! { #track #(#errs)* }
        }
    }
}

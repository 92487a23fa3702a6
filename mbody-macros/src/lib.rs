//! The mbody model compiler.
//!
//! [`model!`] reads a model file (or inline model text), checks it — syntax, names, dimensions,
//! structure — derives its equations of motion symbolically and expands to a model type that
//! implements `mbody::core::Model`. Errors name the model file, line and column and show the line.
//!
//! The stages are ordinary modules over `proc_macro2`, each unit-tested with `cargo test`:
//! [`syntax`] (pest grammar) → [`lower`] (names, units, kinematics on one expression [`graph`]) →
//! [`equations`] (Lagrange, with [`diff`]erentiation) → [`checks`] → [`generate`] and [`emit`].

mod ast;
mod checks;
mod compile;
mod diag;
mod diff;
mod emit;
mod equations;
mod generate;
mod graph;
mod lower;
mod syntax;
mod units;

use proc_macro::TokenStream;
use quote::quote;

/// Compiles a model: `model!("models/mudbike.mbd")` (a path relative to the calling crate's
/// manifest directory) or `model!("model Name \"...\" ...")` with the model text inline (any
/// literal with a line break, or not ending in `.mbd`, is model text).
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    expand(input.into()).into()
}

fn expand(input: proc_macro2::TokenStream) -> proc_macro2::TokenStream {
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
    let (text, name, path) = if is_path {
        let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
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
    match compile::compile(&text, &source) {
        Ok(t) => t,
        Err(errors) => {
            let track = path
                .as_ref()
                .map(|p| quote! { const _: &str = include_str!(#p); });
            let errs = errors.iter().map(|d| {
                let msg = d.render(&name, &text);
                quote::quote_spanned! { lit.span() => ::core::compile_error!(#msg); }
            });
            quote! { #track #(#errs)* }
        }
    }
}

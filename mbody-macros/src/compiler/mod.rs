//! The compiler pipeline, as ordinary modules over `proc_macro2` so that every stage is
//! unit-tested and benchmarked without a compiler session:
//! [`syntax`] (pest grammar) → [`lower`] (names, units, kinematics on one expression [`graph`]) →
//! [`equations`] (Lagrange, with [`diff`]erentiation) → [`checks`] → [`generate`] and [`emit`].

pub mod ast;
pub mod checks;
pub mod compile;
pub mod diag;
pub mod diff;
pub mod emit;
pub mod equations;
pub mod generate;
pub mod graph;
pub mod lower;
pub mod syntax;
#[cfg(test)]
mod tests;
pub mod units;

use quote::quote;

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

//! The mbody model compiler.
//!
//! [`model!`] reads a model file (or inline model text), checks it — syntax, names, dimensions,
//! structure — derives its equations of motion symbolically and expands to a model type that
//! implements `mbody::core::Model`. Errors name the model file, line and column and show the line.
//! The stages live in the `compiler` module, one file each.

mod compiler;

use proc_macro::TokenStream;

/// Compiles a model: `model!("models/mudbike.mbd")` (a path relative to the calling crate's
/// manifest directory) or `model!("model Name \"...\" ...")` with the model text inline (any
/// literal with a line break, or not ending in `.mbd`, is model text).
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    compiler::expand(input.into()).into()
}

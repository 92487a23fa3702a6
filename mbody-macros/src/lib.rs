//! `mbody::model!`: the procedural-macro shim over the model compiler, the `mbody-compiler`
//! crate, which reads, checks and compiles the model and turns each error into a located
//! `compile_error!`.

use proc_macro::TokenStream;

/// Compiles a model: `model!("models/mudbike.mbd")` (a path relative to the calling crate's
/// manifest directory) or `model!("model Name \"...\" ...")` with the model text inline (any
/// literal with a line break, or not ending in `.mbd`, is model text).
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    mbody_compiler::expand(input.into()).into()
}

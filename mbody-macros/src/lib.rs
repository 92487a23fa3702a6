//! placeholder
mod ast;
mod diag;
mod syntax;
use proc_macro::TokenStream;
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream { input }

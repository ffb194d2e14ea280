//! The `transfer_function!` procedural macro of tauwatch.
//!
//! Pipeline: `ast` parses the declarations, `rational` does the rational-function algebra in
//! `s` (polynomials whose coefficients are exact polynomials in the parameters), `valid` checks
//! the result and reports mistakes spanned on the offending tokens, `expand` writes the code.
//! See the `observer-core` documentation of `transfer_function!` for the language.

mod ast;
mod design;
mod expand;
mod rational;
mod valid;

use proc_macro::TokenStream;

/// Declares filters by their Laplace transfer function F(s); see `observer_core::transfer_function`.
#[proc_macro]
pub fn transfer_function(input: TokenStream) -> TokenStream {
    let decls = syn::parse_macro_input!(input as ast::Declarations);
    expand::expand(&decls).into()
}

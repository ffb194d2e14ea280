//! `transfer_function!` rejects bad declarations with errors spanned on the offending token
//! (issue 2; the design functions of issue 10: `design_*.rs`). One case per file in `tests/ui/`,
//! named for the mistake; the `.stderr` files hold
//! the exact messages, which are the macro's own and so stable across compiler versions.

#[test]
fn transfer_function_rejects_bad_declarations() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}

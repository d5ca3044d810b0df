//! A wrong #[derive(FmuModel)] attribute is a compile error at the attribute or the field, saying
//! what is allowed: each file in derive_errors/ must fail with exactly its .stderr.

#[test]
fn wrong_attributes_are_compile_errors_that_say_what_is_allowed() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/derive_errors/*.rs");
}

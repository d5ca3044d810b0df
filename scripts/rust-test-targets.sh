# The Rust test targets of scripts/test.sh and scripts/repeat.sh (sourced by both): every unit
# test, integration test, benchmark (run once, as a test) and example of the workspace. Not
# `--all-targets`: its `--lib` builds the test harness of every library, also of those whose
# [lib] says `test = false` (ten FMU crates without unit tests: their own cold build each).
rust_test_targets=(--workspace --tests --benches --examples)

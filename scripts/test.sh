#!/usr/bin/env bash
# Runs every test of the project on a fresh machine: the Rust tests, the examples that reproduce the
# paper, and (once the FMU exists) the Python tests through fmpy in a venv of pinned packages.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --workspace --all-targets
cargo test --workspace --doc
# The paper's results: prints every quantity and writes the plots.
cargo run --release -p fmu-core --example paper -- target/paper

#!/usr/bin/env bash
# Runs every benchmark and prints the medians the README quotes: criterion (fmu-core's exact step,
# fmi2DoStep through the C ABI), then fmpy's whole-simulation time and the FMU's share of it, then
# the full-vehicle ride study's whole sweep (five runs).
set -euo pipefail
cd "$(dirname "$0")/.."
python=$(bash scripts/venv.sh)
export PYTHON="$python"
cargo run --release -q -p cargo-fmu -- build > /dev/null
cargo bench --workspace --benches -- "$@"
"$python" - <<'PY'
import json, pathlib
for est in sorted(pathlib.Path("target/criterion").glob("*/new/estimates.json")):
    median = json.loads(est.read_text())["median"]["point_estimate"]
    print(f"median {est.parent.parent.name}: {median:.2f} ns")
PY
"$python" scripts/bench_fmpy.py
cargo build --release -q --example ride
for _ in 1 2 3 4 5; do
    target/release/examples/ride | sed -n 's/^23 settings in \([0-9.]*\) s.*/\1/p'
done | sort -n | sed -n '3s/.*/median ride sweep (23 settings): & s/p'

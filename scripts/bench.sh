#!/usr/bin/env bash
# Runs every benchmark and prints the medians the README quotes: criterion (fmu-core's exact step,
# fmi2DoStep through the C ABI), then fmpy's whole-simulation time and the FMU's share of it.
set -euo pipefail
cd "$(dirname "$0")/.."
python=$(bash scripts/venv.sh)
export PYTHON="$python"
cargo run --release -q -p fmu-export -- package > /dev/null
cargo bench --workspace --benches -- "$@"
"$python" - <<'PY'
import json, pathlib
for est in sorted(pathlib.Path("target/criterion").glob("*/new/estimates.json")):
    median = json.loads(est.read_text())["median"]["point_estimate"]
    print(f"median {est.parent.parent.name}: {median:.2f} ns")
PY
"$python" scripts/bench_fmpy.py

#!/usr/bin/env bash
# Runs every criterion benchmark and prints each one's median, as quoted in the README.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --workspace --benches -- "$@"
python3 - <<'PY'
import json, pathlib
for est in sorted(pathlib.Path("target/criterion").glob("*/new/estimates.json")):
    median = json.loads(est.read_text())["median"]["point_estimate"]
    print(f"median {est.parent.parent.name}: {median:.2f} ns")
PY

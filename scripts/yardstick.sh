#!/usr/bin/env bash
# ZenerQuarterCar's fmi2DoStep against the C yardstick (tests/c/euler_vdp.c: an FMU binary of the
# Modelica Reference FMUs' kind, VanDerPol by Euler at a fixed 10 ms step) and against its own
# physics alone, all three in each run of tests/benches/do_step.rs; ROUNDS runs (default 5), and
# the median over them of criterion's medians (the machine is shared and noisy: only figures of
# the same runs compare).
#
#   bash scripts/yardstick.sh [ROUNDS]
#
# Needs the packaged FMUs (cargo run --release -p cargo-fmu -- build).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
python=$(bash scripts/venv.sh)
export PYTHON="$python"
results=$(mktemp)
trap 'rm -f "$results"' EXIT
for round in $(seq "$rounds"); do
    echo "round $round of $rounds" >&2
    cargo bench -q -p fmu-host-tests --bench do_step > /dev/null 2>&1
    for name in fmi2DoStep_body_free_1ms zener_physics_step_body_free_1ms c_euler_vanderpol_fmi2DoStep_1ms; do
        "$python" -c 'import json, sys; print(sys.argv[1], json.load(open(sys.argv[2]))["median"]["point_estimate"])' \
            "$name" "target/criterion/$name/new/estimates.json" >> "$results"
    done
done
"$python" - "$results" "$rounds" <<'PY'
import collections, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    name, value = line.split()
    runs[name].append(float(value))
step, physics, c = (statistics.median(runs[n]) for n in (
    "fmi2DoStep_body_free_1ms", "zener_physics_step_body_free_1ms", "c_euler_vanderpol_fmi2DoStep_1ms"))
ratios = sorted(a / b for a, b in zip(runs["fmi2DoStep_body_free_1ms"], runs["c_euler_vanderpol_fmi2DoStep_1ms"]))
print(f"medians of {sys.argv[2]} runs of tests/benches/do_step.rs:")
print(f"  ZenerQuarterCar fmi2DoStep (body free, 1 ms)   {step:.1f} ns")
print(f"  its physics alone (QuarterCar::step_zoh)       {physics:.1f} ns")
print(f"  the FMI layers above it (the difference)       {step - physics:.1f} ns")
print(f"  the C yardstick's whole fmi2DoStep (1 ms)      {c:.1f} ns")
print(f"  fmi2DoStep / yardstick: {step / c:.2f} (target <= 1.3: {'met' if step <= 1.3 * c else 'not met'}; "
      f"run by run {ratios[0]:.2f} to {ratios[-1]:.2f})")
print(f"  the physics alone / yardstick: {physics / c:.2f}")
PY

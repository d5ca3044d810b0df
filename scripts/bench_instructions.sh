#!/usr/bin/env bash
# What VanDerPol.fmu executes against the textbook, counted, not timed: `bash
# scripts/bench_instructions.sh [FMU]` runs tests/benches/derived.rs --cold H fmu-first (one whole
# run of the FMU over 20 s, one of the textbook Dormand-Prince) under valgrind's callgrind at each
# communication step H of the README's table, and prints the instructions per communication step
# of all that fmi2DoStep executes (the FMU's layers, its solver and the model, libm's included)
# and of the textbook's run (its loop and libm's pow), and their ratio, then the FMU's own
# instructions per step by function (named where the build is unstripped). The counts do not depend
# on the machine's phase or load (docs/speed.md, "A phase changes within a process"): they show
# how much more work the FMU's step does, which a slow phase makes the processor pay for. FMU is
# another build of VanDerPol (default: the packaged one, target/fmu/VanDerPol.fmu). Needs
# valgrind (Debian's package; scripts/test.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: bash scripts/bench_instructions.sh [FMU]"
if [ $# -gt 1 ]; then
    echo "$usage" >&2
    exit 2
fi
fmu=()
if [ $# -eq 1 ]; then
    [ -f "$1" ] || { echo "bench_instructions.sh: no file '$1'; $usage" >&2; exit 2; }
    fmu=(--fmu "$1")
fi
for tool in valgrind callgrind_annotate; do
    command -v "$tool" >/dev/null 2>&1 || { echo "bench_instructions.sh: $tool is not on PATH (apt install valgrind)" >&2; exit 2; }
done
python=$(bash scripts/venv.sh)
export PYTHON="$python"   # tests/build.rs finds the FMI headers in this venv's fmpy
bench=$(cargo bench -q -p fmu-host-tests --bench derived --no-run --message-format=json |
    "$python" -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "derived" and m.get("executable"):
        print(m["executable"])')
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "step: instructions per communication step, fmi2DoStep (inclusive) and textbook, ratio"
for h in 0.001 0.01 0.1; do
    valgrind -q --tool=callgrind --callgrind-out-file="$work/out" "$bench" --cold "$h" fmu-first "${fmu[@]}" > /dev/null
    callgrind_annotate --inclusive=yes --threshold=100 "$work/out" | "$python" -c '
import re, sys
h = float(sys.argv[1])
steps = round(20.0 / h)
found = {}
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+) \([\d. %]+\)\s+\S*?:(fmi2DoStep|derived::textbook_run) \[", line)
    if m and m.group(2) not in found:
        found[m.group(2)] = int(m.group(1).replace(",", "")) / steps
if len(found) != 2:
    sys.exit(f"bench_instructions.sh: callgrind_annotate names {sorted(found)}, not fmi2DoStep and derived::textbook_run")
fmu, book = found["fmi2DoStep"], found["derived::textbook_run"]
print(f"{h:g}: {fmu:.0f} {book:.0f} {fmu / book:.2f}")' "$h"
    # Where the FMU's instructions go, by function (its own, not its callees'): named in an
    # unstripped build (CARGO_PROFILE_FMU_RELEASE_STRIP=none), the exported ones alone otherwise.
    callgrind_annotate --inclusive=no --threshold=100 "$work/out" | "$python" -c '
import re, sys
steps = round(20.0 / float(sys.argv[1]))
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+) \([\d. %]+\)\s+\S*?:(.*) \[(.*)\]$", line)
    if m and "/binaries/linux64/" in m.group(3):
        n = int(m.group(1).replace(",", "")) / steps
        if n >= 5:
            print(f"    {n:5.0f}  {m.group(2)[:100]}")' "$h"
done

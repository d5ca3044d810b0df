#!/usr/bin/env bash
# VanDerPol.fmu against the textbook in fresh processes: `bash scripts/bench_processes.sh [N]
# [STEP]` runs N processes (default 40) of tests/benches/derived.rs --paired STEP 15 --instance
# (default step 0.001 s: 15 interleaved warm whole runs of each, the median of their ratios) and
# prints, for each process, sorted by the first: the FMU / textbook ratio, fmu-export's Instance
# run in the benchmark's own executable / textbook, and the stack's offset within its page; then
# how many processes are above 1.2. A process runs the FMU either at about the textbook's cost or
# some 1.4 times it, the whole process long (docs/speed.md).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-40}
step=${2:-0.001}
cargo bench -q -p fmu-host-tests --bench derived --no-run
for _ in $(seq "$n"); do
    cargo bench -q -p fmu-host-tests --bench derived -- --paired "$step" 15 --instance |
        sed -n -E 's%^paired/(ratio|instance_ratio|stack_offset)/[^ ]* %%p' | paste -sd ' '
done | python3 -c '
import sys
rows = sorted(tuple(float(x) for x in line.split()) for line in sys.stdin)
print("FMU / textbook, Instance / textbook, stack offset")
for fmu, instance, offset in rows:
    print(f"{fmu:.2f} {instance:.2f} {offset:g}")
print(f"{sum(r[0] > 1.2 for r in rows)} of {len(rows)} processes above 1.2")'

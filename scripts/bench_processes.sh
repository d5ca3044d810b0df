#!/usr/bin/env bash
# VanDerPol.fmu against the textbook in fresh processes: `bash scripts/bench_processes.sh [N]
# [STEP]` runs N processes (default 40) of tests/benches/derived.rs --paired STEP 15 --instance
# (default step 0.001 s: 15 interleaved warm whole runs of each, the median of their ratios), each
# pinned to one processor, the processors in turns (taskset), and prints, for each process, sorted
# by the first: the FMU / textbook ratio, fmu-export's Instance run in the benchmark's own
# executable / textbook, the stack's offset within its page, the processor and the time the
# hypervisor took from that processor while the process ran (/proc/stat's steal, in 10 ms ticks);
# then how many processes are above 1.2, on each processor. A process runs the FMU either at about the
# textbook's cost or some 1.4 times it, the whole process long (docs/speed.md).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-40}
step=${2:-0.001}
cpus=$(nproc)
cargo bench -q -p fmu-host-tests --bench derived --no-run
steal() { awk -v c="cpu$1" '$1 == c { print $9 }' /proc/stat; }
for k in $(seq "$n"); do
    cpu=$((k % cpus))
    before=$(steal "$cpu")
    result=$(taskset -c "$cpu" cargo bench -q -p fmu-host-tests --bench derived -- --paired "$step" 15 --instance |
        sed -n -E 's%^paired/(ratio|instance_ratio|stack_offset)/[^ ]* %%p' | paste -sd ' ')
    echo "$result $cpu $(($(steal "$cpu") - before))"
done | python3 -c '
import collections, sys
rows = sorted(tuple(float(x) for x in line.split()) for line in sys.stdin)
print("FMU / textbook, Instance / textbook, stack offset, processor, steal")
for fmu, instance, offset, cpu, stolen in rows:
    print(f"{fmu:.2f} {instance:.2f} {offset:g} {cpu:g} {stolen:g}")
slow, runs = collections.Counter(), collections.Counter()
for fmu, _, _, cpu, _ in rows:
    runs[int(cpu)] += 1
    slow[int(cpu)] += fmu > 1.2
each = ", ".join(f"processor {c}: {slow[c]} of {runs[c]}" for c in sorted(runs))
print(f"{sum(slow.values())} of {len(rows)} processes above 1.2 ({each})")'

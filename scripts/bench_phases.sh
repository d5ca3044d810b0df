#!/usr/bin/env bash
# When VanDerPol.fmu runs slow, within one process: `bash scripts/bench_phases.sh [N] [ROUNDS]
# [STEP] [FMU...]` runs N processes (default 6, each pinned to a processor, the processors in
# turns) of tests/benches/derived.rs --phases STEP ROUNDS (default 40 rounds at 0.001 s: each round
# 5 interleaved pairs of whole runs of the FMU and the textbook, 5 runs of fmu-export's Instance,
# a register-only multiply-add chain, the instances on other heap pages each round), and prints a
# line per process, a mark per round in time order (S: the FMU above 1.2 times the textbook, f:
# not), then the medians of the slow and the fast rounds: FMU / textbook, Instance / textbook,
# the textbook's run, the chain's, and one call and its return nested 4, 12, 28 and 60 deep.
# Each further FMU (another build of VanDerPol) runs N processes too, the builds in turns, and is
# summed up on its own, its rounds also split by the Instance's ratio (slow above 1.05: the same
# code in every process, so a mark of the phase that does not depend on the build).
# docs/speed.md reads them.
set -euo pipefail
n=${1:-6}
rounds=${2:-40}
step=${3:-0.001}
builds=("packaged")
# Each further FMU by its absolute path: named relative to where the script is started, and the
# benchmark runs in its package's folder (tests/).
for fmu in "${@:4}"; do
    [ -f "$fmu" ] || { echo "bench_phases.sh: no file '$fmu'" >&2; exit 2; }
    builds+=("$(realpath "$fmu")")
done
cd "$(dirname "$0")/.."
cpus=$(nproc)
cargo bench -q -p fmu-host-tests --bench derived --no-run
for k in $(seq "$n"); do
    for build in "${builds[@]}"; do
        fmu=()
        [ "$build" = packaged ] || fmu=(--fmu "$build")
        echo "$build $(taskset -c "$((k % cpus))" cargo bench -q -p fmu-host-tests --bench derived -- \
            --phases "$step" "$rounds" "${fmu[@]}" | sed -n -E 's%^phases/[0-9]+ %%p' | paste -sd ' ')"
    done
done | python3 -c '
import collections, statistics, sys
kinds = collections.defaultdict(lambda: {"S": [], "f": []})
order = []
for line in sys.stdin:
    build, *rest = line.split()
    values = [float(x) for x in rest]
    rounds = [values[i:i + 9] for i in range(0, len(values), 9)]
    marks = ["S" if r[1] > 1.2 else "f" for r in rounds]
    print(build, "".join(marks))
    order += [build] if build not in order else []
    for mark, r in zip(marks, rounds):
        kinds[build][mark].append(r)
def summary(name, rs):
    if rs:
        m = [statistics.median(r[i] for r in rs) for i in range(1, 9)]
        calls = "/".join(f"{x:.2f}" for x in m[4:])
        print(f"  {name}: {len(rs)}, {m[0]:.2f}, {m[1]:.2f}, {m[2] / 1e6:.3f}, {m[3] / 1e6:.3f}, {calls}")
for build in order:
    print(f"{build}: rounds, FMU / textbook, Instance / textbook, textbook ms, chain ms, "
          "ns a call at depth 4/12/28/60 (medians)")
    everything = kinds[build]["S"] + kinds[build]["f"]
    summary("slow (the FMU above 1.2)", kinds[build]["S"])
    summary("fast", kinds[build]["f"])
    if len(order) > 1:
        summary("slow by the Instance (above 1.05)", [r for r in everything if r[2] > 1.05])
        summary("fast by the Instance", [r for r in everything if r[2] <= 1.05])'

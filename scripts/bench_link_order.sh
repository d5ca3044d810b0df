#!/usr/bin/env bash
# A cold process's first run of VanDerPol.fmu linked plainly and linked in the order of its first
# run (cargo-fmu/src/link_order.rs), beside the textbook's first run in the same process:
# `bash scripts/bench_link_order.sh [ROUNDS] [FMU...]` builds both (x86_64 Linux only, into
# target/link-order/), then runs ROUNDS rounds (default 25) of one fresh process per build,
# communication step and order (tests/benches/derived.rs --cold), the builds in turns, and prints
# the medians over the processes. Each further FMU (another build of VanDerPol, such as one of an
# earlier commit) runs in the same rounds and gets a row of its own. About two minutes; x86_64
# Linux only.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-25}
others=("${@:2}")
out="$PWD/target/link-order"
cargo build -q --release -p cargo-fmu
for variant in plain ordered; do
    # Linked again with or without the order: cargo links a crate again only when it builds it.
    cargo clean -q --profile fmu-release -p van-der-pol
    order=on
    [ "$variant" = plain ] && order=off
    (cd examples/van-der-pol &&
        CARGO_FMU_LINK_ORDER=$order ../../target/release/cargo-fmu build --platforms x86_64-linux \
            --out "$out/$variant" 2>&1 | grep -i "laid out\|not ordered" || true)
done
cargo bench -q -p fmu-host-tests --bench derived --no-run
results=$out/results.txt
: > "$results"
builds=("$out/plain/VanDerPol.fmu" "$out/ordered/VanDerPol.fmu" "${others[@]}")
for _ in $(seq "$rounds"); do
    for k in "${!builds[@]}"; do
        variant=plain
        [ "$k" = 1 ] && variant=ordered
        [ "$k" -gt 1 ] && variant="other$((k - 1))"
        for h in 0.001 0.01 0.1; do
            for order in fmu-first textbook-first; do
                cargo bench -q -p fmu-host-tests --bench derived -- --cold "$h" "$order" \
                    --fmu "${builds[$k]}" | sed "s/^/$variant /" >> "$results"
            done
        done
    done
done
python3 - "$results" "$rounds" "${others[@]}" <<'PY'
import collections, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    variant, name, value = line.split()
    runs[(variant, name)].append(float(value))
print(f"| VanDerPol's first run in a cold process ({2 * int(sys.argv[2])} processes each), communication step | linked plainly: the FMU (page faults) | its first fmi2Instantiate (faults) | FMU / textbook | linked in the order of its first run: the FMU (faults) | its first fmi2Instantiate (faults) | FMU / textbook | the textbook (faults) |")
print("|---|---|---|---|---|---|---|---|")
for h in ["0.001", "0.01", "0.1"]:
    cells = []
    for variant in ["plain", "ordered"]:
        m = lambda what: statistics.median(runs[(variant, f"cold/{what}/{h}")])
        ratios = [f / b for f, b in zip(runs[(variant, f"cold/fmu/{h}")], runs[(variant, f"cold/textbook/{h}")])]
        cells += [f"{m('fmu') / 1e6:.3f} ms ({m('faults/fmu'):g})",
                  f"{m('instantiate') / 1e6:.3f} ms ({m('faults/instantiate'):g})",
                  f"{statistics.median(ratios):.2f}"]
    book = statistics.median(runs[("ordered", f"cold/textbook/{h}")] + runs[("plain", f"cold/textbook/{h}")])
    faults = statistics.median(runs[("ordered", f"cold/faults/textbook/{h}")] + runs[("plain", f"cold/faults/textbook/{h}")])
    print(f"| {float(h) * 1e3:g} ms | " + " | ".join(cells) + f" | {book / 1e6:.3f} ms ({faults:g}) |")
others = sys.argv[3:]
if others:
    print()
    print("| the same rounds: build | FMU / textbook at 1 ms | 10 ms | 100 ms | its first fmi2Instantiate at 100 ms (faults) |")
    print("|---|---|---|---|---|")
    for variant, label in [("ordered", "linked in the order of its first run (this checkout)")] + [
            (f"other{k + 1}", path) for k, path in enumerate(others)]:
        ratios = [statistics.median([f / b for f, b in zip(runs[(variant, f"cold/fmu/{h}")], runs[(variant, f"cold/textbook/{h}")])])
                  for h in ["0.001", "0.01", "0.1"]]
        m = lambda what: statistics.median(runs[(variant, f"cold/{what}/0.1")])
        print(f"| {label} | " + " | ".join(f"{r:.2f}" for r in ratios)
              + f" | {m('instantiate') / 1e6:.3f} ms ({m('faults/instantiate'):g}) |")
PY

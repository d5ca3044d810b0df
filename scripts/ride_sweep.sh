#!/usr/bin/env bash
# The ride study's whole sweep (23 settings x 60 s at 0.25 ms, 2 threads) on this tree and on
# other commits, alternately in one run (the machine is noisy: only figures of one run compare),
# with lift-off and stops (the default since issue 16) and with the linear tyre (`--no-contacts`;
# a tree from before issue 16 knows only that model). Prints the medians over the rounds of the
# sweep's own printed (wall) time and of the CPU time it took, per tree and model, each over the
# first commit's linear-tyre sweep (the CPU time: the shared machine's other load moves the wall
# time most), and every round's figures.
#
#   bash scripts/ride_sweep.sh [COMMIT...]      (default: 55c5645, the last before lift-off)
#
# Each commit is checked out in target/bench/ride-COMMIT (a git worktree with its own target
# folder: its FMUs, Linux only, and its ride example are built on first use, a few minutes each).
# ROUNDS (default 3) sets the number of rounds.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${ROUNDS:-3}
commits=("$@")
[ ${#commits[@]} -gt 0 ] || commits=(55c5645)
trees=()
for c in "${commits[@]}"; do
    want=$(git rev-parse --verify "$c^{commit}")
    dir=target/bench/ride-$c
    if [ "$(git -C "$dir" rev-parse HEAD 2> /dev/null || true)" != "$want" ]; then
        git worktree remove --force "$dir" 2> /dev/null || rm -rf "$dir"
        git worktree prune
        git worktree add --detach "$dir" "$want" > /dev/null
    fi
    # The C hosts' build script of the tests crate looks for fmpy's headers in .venv.
    [ -e "$dir/.venv" ] || ln -s "$PWD/.venv" "$dir/.venv"
    trees+=("$dir")
done
trees+=(.)
bash scripts/venv.sh > /dev/null
for tree in "${trees[@]}"; do
    echo "building the FMUs and the ride study in $tree" >&2
    (cd "$tree" &&
        { cargo run --release -q -p cargo-fmu -- build --platforms x86_64-linux > /dev/null 2>&1 ||
            cargo run --release -q -p cargo-fmu -- build > /dev/null; } &&
        cargo build --release -q --example ride)
done
results=$(mktemp)
out=$(mktemp -d)
trap 'rm -rf "$results" "$out"' EXIT
# One sweep of the ride study in tree $1 with the options that follow: its output in $out/text,
# the CPU time it took (user and system seconds) in $out/cpu.
sweep() {
    local tree=$1
    shift
    { TIMEFORMAT='%3U %3S'; time "$tree/target/release/examples/ride" "$@" > "$out/text" 2> /dev/null; } 2> "$out/cpu"
}
for round in $(seq "$rounds"); do
    for tree in "${trees[@]}"; do
        echo "round $round of $rounds: $tree" >&2
        old=false
        for model in linear contacts; do
            args=(--out "$out" --fmus "$tree/target/fmu")
            [ "$model" = linear ] && args+=(--no-contacts)
            $old && continue
            if ! sweep "$tree" "${args[@]}"; then
                # Before issue 16: no such option, and the linear tyre its only model.
                old=true
                sweep "$tree" --out "$out" --fmus "$tree/target/fmu"
            fi
            seconds=$(sed -n 's/^23 settings in \([0-9.]*\) s.*/\1/p' "$out/text")
            read -r user system < "$out/cpu"
            echo "$tree $model $seconds $(python3 -c "print($user + $system)")" >> "$results"
        done
    done
done
python3 - "$results" "${trees[0]}" <<'PY'
import collections, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    tree, model, wall, cpu = line.split()
    runs[(tree, model)].append((float(wall), float(cpu)))
name = lambda tree: "this tree" if tree == "." else tree.removeprefix("target/bench/ride-")
first = [statistics.median(x[k] for x in runs[(sys.argv[2], "linear")]) for k in (0, 1)]
print(f"medians of {max(len(v) for v in runs.values())} alternating rounds: the sweep's own time "
      f"(wall, 2 threads) and the CPU time it took (user + system); ratio = over "
      f"{name(sys.argv[2])}'s linear-tyre sweep")
print("| tree | lift-off and stops: wall | CPU | ratio (CPU) | linear tyre (`--no-contacts`): wall | CPU | ratio (CPU) |")
print("|---|---|---|---|---|---|---|")
for tree in dict.fromkeys(t for t, _ in runs):
    cells = []
    for model in ("contacts", "linear"):
        v = runs.get((tree, model))
        if v:
            wall, cpu = (statistics.median(x[k] for x in v) for k in (0, 1))
            cells += [f"{wall:.2f} s", f"{cpu:.2f} s", f"{cpu / first[1]:.2f}"]
        else:
            cells += ["-", "-", "-"]
    print(f"| {name(tree)} | " + " | ".join(cells) + " |")
print()
for (tree, model), v in runs.items():
    print(f"{name(tree)}, {model}: wall {' '.join(f'{w:.1f}' for w, _ in v)} s, "
          f"CPU {' '.join(f'{c:.1f}' for _, c in v)} s")
PY

#!/usr/bin/env bash
# Runs every benchmark on this tree and on a baseline commit, side by side in one run (the machine
# is shared and noisy: only a ratio measured in the same run means anything), and prints the table
# of the book's Speed page (docs/speed.md): the median of each criterion benchmark (the median over the rounds
# of criterion's medians), the ride study's whole sweep, and after/before ratios. Then fmpy's
# whole-simulation time on this tree.
#
#   bash scripts/bench.sh [BASELINE]
#
# BASELINE defaults to 22b4e74, the last commit before the speed work of issue 14; 55c5645 is the
# last before tyre lift-off and the stops (issue 16). It is checked
# out in target/bench/baseline (a git worktree with its own target folder, built on first use:
# a few minutes). BENCH_ROUNDS (default 3) sets how many times each side runs, alternately.
set -euo pipefail
cd "$(dirname "$0")/.."
python=$(bash scripts/venv.sh)
export PYTHON="$python"
baseline=${1:-22b4e74}
rounds=${BENCH_ROUNDS:-3}
base=target/bench/baseline
want=$(git rev-parse --verify "$baseline^{commit}") || {
    echo "bench.sh: no commit $baseline in this clone (a shallow clone? git fetch --unshallow)" >&2
    exit 1
}
if [ "$(git -C "$base" rev-parse HEAD 2>/dev/null || true)" != "$want" ]; then
    git worktree remove --force "$base" 2>/dev/null || rm -rf "$base"
    git worktree prune
    git worktree add --detach "$base" "$want" > /dev/null
fi

build() {
    (cd "$1" && cargo run --release -q -p cargo-fmu -- build > /dev/null &&
        cargo bench -q --workspace --benches --no-run 2> /dev/null &&
        cargo build --release -q --example ride)
}
echo "building the baseline ($baseline) and this tree" >&2
build "$base"
build .

results=$(mktemp)
trap 'rm -f "$results"' EXIT
for round in $(seq "$rounds"); do
    for side in before after; do
        tree=.
        [ "$side" = before ] && tree=$base
        echo "round $round of $rounds: $side" >&2
        # Only this round's results: a benchmark that no longer exists leaves none behind.
        rm -rf "$tree/target/criterion"
        (cd "$tree" && cargo bench -q --workspace --benches > /dev/null 2>&1)
        "$python" - "$tree" "$side" >> "$results" <<'PY'
import json, pathlib, sys
tree, side = sys.argv[1:]
root = pathlib.Path(tree, "target/criterion")
# A benchmark of a group is named by its path: vanderpol_20s/fmu/0.001.
for est in sorted(root.glob("**/new/estimates.json")):
    median = json.loads(est.read_text())["median"]["point_estimate"]
    print(side, est.parent.parent.relative_to(root).as_posix(), median)
PY
        seconds=$("$tree/target/release/examples/ride" | sed -n 's/^23 settings in \([0-9.]*\) s.*/\1/p')
        echo "$side ride_sweep_23_settings $seconds" >> "$results"
        # The linear tyre without stops: `--no-contacts` since issue 16; a tree from before knows
        # no other model and no such option.
        linear=$("$tree/target/release/examples/ride" --no-contacts 2> /dev/null ||
            "$tree/target/release/examples/ride")
        seconds=$(echo "$linear" | sed -n 's/^23 settings in \([0-9.]*\) s.*/\1/p')
        echo "$side ride_sweep_23_settings_linear_tyre $seconds" >> "$results"
        # The derived VanDerPol against the textbook in interleaved pairs (the target's measure),
        # and its first run in a cold process beside the textbook's first run in the same process,
        # each order once a round (tests/benches/derived.rs --paired, --cold).
        if [ "$side" = after ]; then
            for h in 0.001 0.01 0.1; do
                cargo bench -q -p fmu-host-tests --bench derived -- --paired "$h" 201 |
                    sed "s/^/$side /" >> "$results"
                for order in fmu-first textbook-first; do
                    cargo bench -q -p fmu-host-tests --bench derived -- --cold "$h" "$order" |
                        sed "s/^/$side /" >> "$results"
                    # The same with the library's pages mapped beforehand: what the faults cost.
                    cargo bench -q -p fmu-host-tests --bench derived -- --cold "$h" "$order" --populated |
                        sed "s/^/populated /" >> "$results"
                done
            done
        fi
    done
done

"$python" - "$results" "$baseline" <<'PY'
import collections, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    side, name, value = line.split()
    runs[(name, side)].append(float(value))
rows = [
    ("exact_step_body_free_1ms", "one exact step of fmu-core's body-free model (5 states, 1 ms)", "ns", None),
    ("fmi2DoStep_body_free_1ms", "fmi2DoStep of ZenerQuarterCar.fmu through the C ABI, body free, 1 ms", "ns", 10),
    ("zener_physics_step_body_free_1ms", "the same step's physics alone, in the same binary (fmu-core's QuarterCar::step_zoh)", "ns", None),
    ("c_euler_vanderpol_fmi2DoStep_1ms", "the yardstick: fmi2DoStep of a C FMU of the Reference FMUs' kind (tests/c/euler_vdp.c: VanDerPol, Euler at 10 ms), 1 ms", "ns", None),
    ("host_step_set1_do_get2", "fmi2SetReal + fmi2DoStep + fmi2GetReal (fmpy's calls per step)", "ns", 40),
    ("map_step_random_road_1ms_setting_0", "1 ms step with the damper map, class C road, setting 0", "ns", 150),
    ("map_step_random_road_1ms_setting_11", "the same, setting 11", "ns", 150),
    ("map_step_random_road_1ms_setting_22", "the same, setting 22", "ns", 150),
    ("contact_step_random_road_1ms_map_setting_0", "1 ms step with the damper map, tyre lift-off and stops engaging often, setting 0", "ns", None),
    ("contact_step_random_road_1ms_map_setting_11", "the same, setting 11", "ns", None),
    ("contact_step_random_road_1ms_linear", "the same with the linear damper", "ns", None),
    ("ride_sweep_23_settings", "the ride study's sweep, 23 settings x 60 s at 0.25 ms, 2 threads (since issue 16 with tyre lift-off and stops)", "s", None),
    ("ride_sweep_23_settings_linear_tyre", "the same with the linear tyre and no stops (`--no-contacts`)", "s", 4),
    ("layer_1_exact_stepper", "profile 1: the exact stepper: product, input check, cache lookup (ExactStepper::step_zoh)", "ns", None),
    ("layer_2_quarter_car_step", "profile 2: + the finite-state check and the damper's branch (QuarterCar::step_zoh)", "ns", None),
    ("layer_3_model_do_step", "profile 3: + the binding's input handling (FmuModel::do_step)", "ns", None),
    ("layer_4_instance_do_step", "profile 4: + the FMI rules of the step (Instance::do_step)", "ns", None),
]
known = {name for name, *_ in rows}
rows += [(name, name, "ns", None) for name, _ in sorted(runs)
         if name not in known and not name.startswith(("cold/", "paired/"))]
rounds = max(len(v) for v in runs.values())
print(f"medians of {rounds} alternating rounds; before = {sys.argv[2]}, after = this tree")
print("| what | before | after | after/before | target |")
print("|---|---|---|---|---|")
seen = set()
for name, what, unit, target in rows:
    if name in seen or (name, "after") not in runs:
        continue
    seen.add(name)
    after = statistics.median(runs[(name, "after")])
    before = runs.get((name, "before"))
    fmt = (lambda v: f"{v:.1f} {unit}") if unit == "ns" else (lambda v: f"{v:.2f} {unit}")
    b = fmt(statistics.median(before)) if before else "-"
    ratio = f"{after / statistics.median(before):.2f}" if before else "-"
    goal = f"<= {target} {unit}: {'met' if after <= target else 'not met'}" if target else ""
    print(f"| {what} (`{name}`) | {b} | {fmt(after)} | {ratio} | {goal} |")
# The derived models against their floor (tests/benches/derived.rs), this tree's medians.
after = {name: statistics.median(v) for (name, side), v in runs.items() if side == "after"}
# The exact step against the C yardstick, both medians of this tree's rounds (issue 32's target).
exact, c_fmu = after.get("fmi2DoStep_body_free_1ms"), after.get("c_euler_vanderpol_fmi2DoStep_1ms")
if exact and c_fmu:
    verdict = "met" if exact <= 1.3 * c_fmu else "not met"
    print()
    print(f"ZenerQuarterCar's fmi2DoStep / the C yardstick's: {exact:.1f} / {c_fmu:.1f} ns = "
          f"{exact / c_fmu:.2f} (target <= 1.3: {verdict})")
    physics = after.get("zener_physics_step_body_free_1ms")
    if physics:
        print(f"of which the physics {physics:.1f} ns and the FMI layers above it "
              f"{exact - physics:.1f} ns: {(exact - physics) / c_fmu:.2f} of the yardstick's whole call")
runs_of = sorted({name.rsplit("/", 2)[0] + "/" + name.rsplit("/", 1)[1]
                  for name in after
                  if name.count("/") == 2 and not name.startswith(("cold/", "paired/"))})
if runs_of:
    print()
    print("| whole run, communication step | the FMU | the solver crate alone | textbook | FMU / crate | FMU / textbook (target <= 1.2) |")
    print("|---|---|---|---|---|---|")
    for key in runs_of:
        group, h = key.split("/")
        fmu, crate, book = (after.get(f"{group}/{w}/{h}") for w in ("fmu", "crate", "textbook"))
        if fmu is None:
            continue
        ms = lambda v: f"{v / 1e6:.3f} ms" if v is not None else "-"
        ratio = lambda v: f"{fmu / v:.2f}" if v else "-"
        print(f"| {group} at {h} s | {ms(fmu)} | {ms(crate)} | {ms(book)} | {ratio(crate)} | {ratio(book)} |")
# The FMU against the textbook in interleaved pairs (--paired above): medians over the rounds.
paired = sorted({name.rsplit("/", 1)[1] for name in after if name.startswith("paired/ratio/")},
                key=float)
if paired:
    print()
    print("| VanDerPol, 20 s, in interleaved pairs, communication step | the FMU | textbook | FMU / textbook, median of the pairs (target <= 1.2) |")
    print("|---|---|---|---|")
    for h in paired:
        fmu, book, r = (after[f"paired/{w}/{h}"] for w in ("fmu", "textbook", "ratio"))
        verdict = "met" if r <= 1.2 else "not met"
        print(f"| {h} s | {fmu / 1e6:.3f} ms | {book / 1e6:.3f} ms | {r:.2f}: {verdict} |")
# The first run in a cold process (bench.sh's --cold runs above): medians over the processes.
cold = sorted({name.rsplit("/", 1)[1] for name in after if name.startswith("cold/fmu/")}, key=float)
if cold:
    print()
    populated = {name: statistics.median(runs[(name, "populated")])
                 for name, side in runs if side == "populated"}
    print("| VanDerPol's first run in a cold process, communication step | the FMU (page faults) | of which its first fmi2Instantiate (faults) | textbook (faults) | FMU / textbook (target <= 1.2) | the same with the library's pages mapped beforehand: FMU, its instantiate, FMU / textbook |")
    print("|---|---|---|---|---|---|")
    for h in cold:
        def part(table, what):
            return table.get(f"cold/{what}/{h}", float("nan")), table.get(f"cold/faults/{what}/{h}", float("nan"))
        (fmu, f_fmu), (first, f_first), (book, f_book) = (part(after, w) for w in ("fmu", "instantiate", "textbook"))
        (p_fmu, _), (p_first, _), (p_book, _) = (part(populated, w) for w in ("fmu", "instantiate", "textbook"))
        print(f"| {h} s | {fmu / 1e6:.3f} ms ({f_fmu:.0f}) | {first / 1e6:.3f} ms ({f_first:.0f}) | "
              f"{book / 1e6:.3f} ms ({f_book:.0f}) | {fmu / book:.2f} | "
              f"{p_fmu / 1e6:.3f} ms, {p_first / 1e6:.3f} ms, {p_fmu / p_book:.2f} |")
# Where the derived VanDerPol's run goes (tests/benches/derived.rs, vanderpol_profile), per
# communication step of the 20 s run: the parts are differences of the whole runs above.
profile = sorted({name.rsplit("/", 1)[1] for name in after
                  if name.startswith("vanderpol_profile/instance/")}, key=float)
if profile:
    print()
    print("| VanDerPol, per communication step | the equations alone | + the textbook's arithmetic = the textbook | + fmu-export's solver and instance above it | + the C ABI = the FMU | instance's life (no step) |")
    print("|---|---|---|---|---|---|")
    for h in profile:
        n = 20.0 / float(h)
        eq, inst = (after[f"vanderpol_profile/{w}/{h}"] for w in ("equations", "instance"))
        book, fmu = (after.get(f"vanderpol_20s/{w}/{h}") for w in ("textbook", "fmu"))
        life = after.get("vanderpol_profile/lifecycle")
        ns = lambda v: f"{v / n:.1f} ns"
        print(f"| {h} s | {ns(eq)} | {ns(book - eq)} = {ns(book)} | {ns(inst - book)} | "
              f"{ns(fmu - inst)} = {ns(fmu)} | {life / 1e3:.1f} us |")
PY
"$python" scripts/bench_fmpy.py

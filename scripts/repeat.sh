#!/usr/bin/env bash
# Runs every Rust test binary of the workspace again and again, to show that no test depends on
# timing, scheduling or what other threads do: each binary RUNS times (default 3), and each one
# whose sources count allocations, spawn threads, read the process's memory or time, or sleep
# SENSITIVE_RUNS times (default 50). Each run is a fresh process started as `cargo test` starts
# it (the package's folder as working directory, every test of the binary on the harness's
# threads), two binaries at a time (REPEAT_JOBS=1: one). Prints one line per binary and, for a
# binary that failed, the run and the tail of its output; exits 1 if any run failed.
#
#   bash scripts/repeat.sh            # 3 runs of everything, 50 of the sensitive binaries
#   bash scripts/repeat.sh 1 200      # a longer hunt for flakes
#
# Needs what the tests need: the packaged FMUs (cargo run --release -p cargo-fmu -- build) and
# PYTHON naming the venv's python (bash scripts/venv.sh), as scripts/test.sh sets them up.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
sensitive_runs=${2:-50}
python=${PYTHON:-python3}

list=$(mktemp)
trap 'rm -f "$list" "$list".report' EXIT
source scripts/rust-test-targets.sh
cargo test "${rust_test_targets[@]}" --no-run --message-format=json 2>/dev/null \
    | "$python" -c '
import json, pathlib, re, sys
# What makes a test sensitive to timing or to other threads.
pattern = re.compile(r"allocation_counter|global_allocator|thread::(spawn|scope)|/proc/self|Instant::now|sleep\(")
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") != "compiler-artifact" or not m.get("executable") or not m["profile"]["test"]:
        continue
    src = pathlib.Path(m["target"]["src_path"])
    # A library or binary target: every file of its crate; a test target: its file.
    files = src.parent.rglob("*.rs") if set(m["target"]["kind"]) & {"lib", "bin", "cdylib", "rlib"} else [src]
    sensitive = any(pattern.search(f.read_text(errors="replace")) for f in files)
    package = pathlib.Path(m["manifest_path"]).parent
    kind = m["target"]["kind"][0]
    print(m["executable"], package, int(sensitive), f"{package.name}/{kind}/" + m["target"]["name"])
' > "$list"

# What cargo test puts on the library path: the toolchain's libstd (a proc-macro crate's test
# binary links it dynamically) and the build's own dependencies.
host=$(rustc -vV | sed -n "s/^host: //p")
LD_LIBRARY_PATH="$(rustc --print sysroot)/lib/rustlib/$host/lib:$PWD/target/debug/deps${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export LD_LIBRARY_PATH

# Two binaries at a time (REPEAT_JOBS), each binary's runs one after another: the machine's cores
# busy (the binaries alone took 73 s of wall and 58 s of CPU time in CI, one core idle), and each
# test run beside another binary's load, which a test must not mind either.
one_binary() {
    local exe=$1 package=$2 sensitive=$3 name=$4 n=$runs start=$SECONDS out
    [ "$sensitive" = 1 ] && n=$sensitive_runs
    [ "$n" -gt 0 ] || return 0
    out=$(mktemp)
    for i in $(seq "$n"); do
        if ! (cd "$package" && CARGO_MANIFEST_DIR="$package" timeout 600 "$exe") > "$out" 2>&1; then
            # One write, so that the two jobs' reports do not interleave.
            printf 'FLAKE %s: run %s of %s failed\n%s\n' "$name" "$i" "$n" "$(tail -30 "$out" | sed 's/^/    /')"
            rm -f "$out"
            return 1
        fi
    done
    rm -f "$out"
    printf 'ok    %s: %s of %s runs passed (%s s)%s\n' "$name" "$n" "$n" "$((SECONDS - start))" \
        "$([ "$sensitive" = 1 ] && echo ", sensitive")"
}
export -f one_binary
export runs sensitive_runs
# The summary is read from the reports: the runs of the binaries that passed ("ok NAME: N of N
# ..."), and the binaries that failed ("FLAKE ...").
xargs -P "${REPEAT_JOBS:-2}" -L 1 bash -c 'one_binary "$@"' one_binary < "$list" | tee "$list.report" || true
total=$(awk '$1 == "ok" { total += $3 } END { print total + 0 }' "$list.report")
failed=$(grep -c '^FLAKE ' "$list.report" || true)
echo "repeat: $total runs of $(wc -l < "$list") test binaries, $failed binaries failed"
[ "$failed" = 0 ]

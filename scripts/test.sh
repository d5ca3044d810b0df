#!/usr/bin/env bash
# Runs every test on a fresh machine with the Rust toolchain and Python 3: the pinned Python venv,
# valgrind (from Debian, if missing), the FMUs, the Rust tests (unit, fmu-host on our FMUs, C-ABI hosts in Rust and C, the
# call matrix, the FMI 2.0 and FMI 3.0 C hosts under valgrind, many instances and threads, ten million steps, property
# tests of serialized states, the doc test), every test binary run again (scripts/repeat.sh), the
# reproducibility of the archives, FullVehicle.ssp and the cross-check folders, the paper's example, the ride
# study, the fmpy tests (fmu-host on FMUs from pythonfmu and fmpy among them, FullVehicle.ssp in fmpy and libcosim, the
# cross-check folders in fmpy's validator and simulator, ride campaigns on a LocalCluster and on a Dask scheduler
# with two workers on loopback), and a bounded fuzzing run (FUZZ_SECONDS, default 60; 0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."

# Each stage's wall time and the CPU time of its programs (user + system, from bash's `times`),
# printed as the next one starts and at the end (the figures of docs/test-suite.md): CPU near twice the wall
# time means both cores were busy, near the wall time that one of them waited.
times_file=$(mktemp)
children_cpu() {   # sets cpu; `times` in this shell, as a subshell's would count only its own children
    times > "$times_file"
    cpu=$(awk 'NR == 2 { for (i = 1; i <= NF; i++) { split($i, ms, "m"); sub("s", "", ms[2]); cpu += ms[1] * 60 + ms[2] } }
               END { printf "%d", cpu }' "$times_file")
}
stage_name="" stage_start=$SECONDS stage_cpu=0
stage() {
    children_cpu
    [ -z "$stage_name" ] || echo "   ($stage_name: $((SECONDS - stage_start)) s, CPU $((cpu - stage_cpu)) s)"
    stage_name=$1 stage_start=$SECONDS stage_cpu=$cpu
    [ -z "$1" ] || echo "== $1"
}
# A fuzz build still running in the background (a failed stage ends the script) is stopped, and
# its log removed.
fuzz_build= fuzz_log=
stop_fuzz_build() {
    if [ -n "$fuzz_build" ] && kill -0 "$fuzz_build" 2>/dev/null; then
        pkill -TERM -P "$fuzz_build" || true
        kill "$fuzz_build" 2>/dev/null || true
    fi
    [ -z "$fuzz_log" ] || rm -f "$fuzz_log"
}
trap 'stop_fuzz_build; stage ""; echo "   (scripts/test.sh: $SECONDS s in all, CPU $cpu s)"; rm -f "$times_file"' EXIT

# valgrind runs the C hosts; Chromium (headless) opens the book and the FMUs' documentation pages
# (tests/python/test_browser.py).
debian=()
command -v valgrind >/dev/null 2>&1 || debian+=(valgrind)
command -v chromium >/dev/null 2>&1 || debian+=(chromium)
if [ ${#debian[@]} -gt 0 ]; then
    stage "installing ${debian[*]} (apt)"
    SUDO=$(command -v sudo || true)
    $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends "${debian[@]}" >/dev/null
fi

stage "the platforms' toolchains (scripts/toolchains.sh)"
bash scripts/toolchains.sh

python=$(bash scripts/venv.sh)
export PYTHON="$python"   # tests/build.rs finds the FMI 2.0 and 3.0 headers inside this venv's fmpy

# FMU_REQUIRE_PLATFORMS=1 (CI) makes every platform's binaries obligatory, FMU_REQUIRE_WINDOWS=1
# the win64 binaries and their Wine tests.
windows=()
if [ "${FMU_REQUIRE_PLATFORMS:-}" = 1 ]; then
    windows=(--require-platforms)
elif [ "${FMU_REQUIRE_WINDOWS:-}" = 1 ]; then
    windows=(--require-windows)
fi

stage "building the FMUs"
cargo run --release -p cargo-fmu -- build "${windows[@]}"

stage "Rust tests"
source scripts/rust-test-targets.sh
cargo test "${rust_test_targets[@]}"
# The doc tests of the libraries that do not opt out: `--workspace --doc` ignores `doctest = false`
# and built the nine FMU crates without doc tests for nothing (60 s of CI).
mapfile -t doctested < <(cargo metadata --no-deps --format-version 1 | "$python" -c '
import json, sys
for package in json.load(sys.stdin)["packages"]:
    if any(t["doctest"] and {"lib", "rlib", "proc-macro"} & set(t["kind"]) for t in package["targets"]):
        print("-p"); print(package["name"])')
cargo test --doc "${doctested[@]}"

# The fuzz target builds beside the stages from here to the fuzzing, at the lowest priority, on
# what they leave idle: the test binaries that run one at a time, the reproducibility rebuild's
# links, the fmpy tests' two workers (CPU 881 s in 616 s in CI's run of 13d4bb5). Started before
# the fmpy tests only, about 100 s of its build were left for the fuzzing stage (157 and 170 s in
# the clean-clone runs of d533f10 and e7e2783); started before the FMUs' build, it was done by the
# fmpy tests, but the Rust tests beside it took 526 s (CPU 885 s) against 408 s (784), one run
# each (1acbb6d's and e7e2783's). The fuzz crate has a target folder of its own (fuzz/target), so no cargo
# waits for the other's lock.
if [ "${FUZZ_SECONDS:-60}" != 0 ]; then
    fuzz_log=$(mktemp)
    nice -n 19 bash scripts/fuzz.sh --build > "$fuzz_log" 2>&1 &
    fuzz_build=$!
fi

# Every test binary again, the ones that count allocations, spawn threads or read memory or time
# many times: a test that passes only sometimes fails here. REPEAT_RUNS=10 REPEAT_SENSITIVE_RUNS=200
# (or bash scripts/repeat.sh 10 200) hunts longer.
stage "every test binary again (a flaky test fails here)"
bash scripts/repeat.sh "${REPEAT_RUNS:-2}" "${REPEAT_SENSITIVE_RUNS:-20}"

stage "two builds give byte-identical FMUs"
# Every platform of two FMUs is built again from clean (each platform of each FMU is a build of
# its own, so all of them again would double the build's time): the flagship, on the
# hand-written table, and Room, derived. The other archives are written again from their binaries.
fmu_crates=(-p zener-quarter-car -p room)
cargo clean --profile fmu-release "${fmu_crates[@]}"
for target in x86_64-pc-windows-gnu aarch64-unknown-linux-gnu x86_64-apple-darwin aarch64-apple-darwin; do
    if [ -d "target/$target" ]; then
        cargo clean --profile fmu-release --target "$target" "${fmu_crates[@]}"
    fi
done

cargo run --release -p cargo-fmu -- build --out target/fmu-rebuild "${windows[@]}" > /dev/null
for f in target/fmu/*.fmu target/fmu/fmi3/*.fmu target/fmu/*.ssp; do
    cmp "$f" "target/fmu-rebuild/${f#target/fmu/}"
    echo "identical: ${f#target/fmu/}"
done
# The cross-check references are the FMUs' runs: the same bytes again.
diff -r target/fmu/cross-check target/fmu-rebuild/cross-check
echo "identical: cross-check/ (every reference, input and option file)"

stage "the paper's results"
cargo run --release -p paper --example paper -- target/paper
cargo run --release -p paper --example damper -- fmus/zener-quarter-car/resources/damper_map.csv target/damper

stage "the full-vehicle ride study (every damper setting)"
cargo run --release --example ride

stage "fmpy tests"
# On every core (pytest-xdist): the tests that share a costly fixture stay on one worker
# (tests/python/conftest.py), the others go one at a time to whichever worker is free. The slowest
# twenty are named at the end: where the stage's time goes.
"$python" -m pytest -q -n logical --dist loadgroup --durations=20 tests/python

stage "fuzzing the C ABI"
if [ -n "$fuzz_build" ] && ! wait "$fuzz_build"; then
    tail -40 "$fuzz_log"
    echo "building the fuzz target failed (scripts/fuzz.sh --build)"
    exit 1
fi
fuzz_build=
rm -f "$fuzz_log"
fuzz_log=
bash scripts/fuzz.sh "${FUZZ_SECONDS:-60}"

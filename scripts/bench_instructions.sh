#!/usr/bin/env bash
# What VanDerPol.fmu executes against the textbook, counted, not timed: `bash
# scripts/bench_instructions.sh [FMU | --cdylib LTO]` runs tests/benches/derived.rs --cold H
# fmu-first (one whole run of the FMU over 20 s, one of the textbook Dormand-Prince) under
# valgrind's callgrind at each communication step H of the README's table, and prints the
# instructions per communication step of all that fmi2DoStep executes (the FMU's layers, its solver
# and the model, libm's included) and of the textbook's run (its loop and libm's pow), and their
# ratio, then the FMU's own instructions per step by function (named where the build is
# unstripped). The counts do not depend on the machine's phase or load (docs/speed.md, "A phase
# changes within a process"): they show how much more work the FMU's step does, which a slow phase
# makes the processor pay for. FMU is another build of VanDerPol (default: the packaged one,
# target/fmu/VanDerPol.fmu). `--cdylib LTO` builds VanDerPol's library as the cdylib alone (`cargo
# rustc --crate-type cdylib`, the profile fmu-release with `lto = LTO`: fat, thin or off, in
# target/bench/cdylib) and counts the packaged archive with that library in its place (left as
# target/bench/cdylib/VanDerPol-LTO.fmu, for scripts/bench_phases.sh to time): what the
# profile's LTO would give, which a library that is also an rlib does not get (docs/speed.md, "The
# FMUs' libraries are linked without LTO"). Needs valgrind (Debian's package; scripts/test.sh
# installs it).
set -euo pipefail
# An FMU named relative to where the script is started, before it goes to the repository's root.
if [ $# -eq 1 ] && [ -f "$1" ]; then
    set -- "$(realpath "$1")"
fi
cd "$(dirname "$0")/.."
usage="usage: bash scripts/bench_instructions.sh [FMU | --cdylib fat|thin|off]"
python=$(bash scripts/venv.sh)
export PYTHON="$python"   # tests/build.rs finds the FMI headers in this venv's fmpy
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fmu=()
case "$#:${1:-}" in
    0:) ;;
    2:--cdylib)
        case "$2" in fat|thin|off) ;; *) echo "bench_instructions.sh: LTO '$2' is none of fat, thin, off; $usage" >&2; exit 2 ;; esac
        CARGO_TARGET_DIR=target/bench/cdylib CARGO_PROFILE_FMU_RELEASE_LTO="$2" \
            cargo rustc -q --profile fmu-release -p van-der-pol --lib --crate-type cdylib
        # The packaged archive with this library, stamped as the packaged one is (fmu-export's
        # identity stamp: instantiate compares it with the description).
        "$python" - target/fmu/VanDerPol.fmu target/bench/cdylib/fmu-release/libvan_der_pol.so "target/bench/cdylib/VanDerPol-$2.fmu" <<'PY'
import sys, zipfile
packaged, library, out = sys.argv[1:]
marker, length = b"fmu-export:identity:v1\0\x7f", 24 + 1 + 1 + 64 + 1 + 64
with zipfile.ZipFile(packaged) as z:
    members = {info.filename: z.read(info) for info in z.infolist()}
linux = next(n for n in members if n.startswith("binaries/linux64/"))
old, new = members[linux], bytearray(open(library, "rb").read())
at, to = old.find(marker), new.find(marker)
assert at >= 0 and to >= 0 and new.find(marker, to + 1) < 0, "the identity stamp is not found once"
new[to:to + length] = old[at:at + length]
members[linux] = bytes(new)
with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
    for name, data in members.items():
        z.writestr(name, data)
PY
        fmu=(--fmu "target/bench/cdylib/VanDerPol-$2.fmu") ;;
    1:--cdylib) echo "$usage" >&2; exit 2 ;;
    1:*)
        [ -f "$1" ] || { echo "bench_instructions.sh: no file '$1'; $usage" >&2; exit 2; }
        fmu=(--fmu "$1") ;;
    *) echo "$usage" >&2; exit 2 ;;
esac
for tool in valgrind callgrind_annotate; do
    command -v "$tool" >/dev/null 2>&1 || { echo "bench_instructions.sh: $tool is not on PATH (apt install valgrind)" >&2; exit 2; }
done
bench=$(cargo bench -q -p fmu-host-tests --bench derived --no-run --message-format=json |
    "$python" -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "derived" and m.get("executable"):
        print(m["executable"])')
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

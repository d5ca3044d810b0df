"""The aarch64 Linux binaries, run: the FMI 2.0 and FMI 3.0 C hosts of the Linux tests, cross-built
for aarch64 with zig against fmpy's headers, drive ZenerQuarterCar's aarch64-linux library under
qemu-user (with Debian's aarch64 C library) through the same scenarios as on x86_64: the step
response, the FMU state round trip, every hostile call, and (FMI 3.0) the whole call matrix; the
values they print equal the x86_64 build's, driven the same way.

FMI 2.0 names no folder for aarch64 Linux (fmpy on aarch64 Linux looks into linux64, where the
x86_64 library is), so the FMI 2.0 host drives the library of the FMI 3.0 archive: the same
binary, which exports both standards' functions.

These tests need qemu-aarch64 (Debian: qemu-user), the aarch64 C library (libc6-arm64-cross) and
zig (scripts/toolchains.sh installs all three); without them they are skipped, unless
FMU_REQUIRE_PLATFORMS=1 (as in CI), where a missing piece fails them."""
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import fmpy
import pytest
from fmpy import read_model_description

import reference as ref
from conftest import FMU_DIR

ROOT = pathlib.Path(__file__).resolve().parents[2]
HEADERS = pathlib.Path(fmpy.__file__).parent / "c-code"
SYSROOT = pathlib.Path("/usr/aarch64-linux-gnu")
ZIG = ROOT / ".toolchain" / "bin" / "python"
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O1", "-I", str(HEADERS)]
NAMES3 = ["road.z", "hub.z", "body.z", "hub.a", "c_s", "body_fixed"]


def unavailable(why):
    if os.environ.get("FMU_REQUIRE_PLATFORMS") == "1":
        pytest.fail(why)
    pytest.skip(why)


@pytest.fixture(scope="module")
def hosts(tmp_path_factory):
    """The two C hosts, built for aarch64 (zig cc) and for this machine (cc), and the FMU's
    extracted FMI 3.0 archive."""
    if shutil.which("qemu-aarch64") is None:
        unavailable("qemu-aarch64 is missing (apt-get install qemu-user, or bash scripts/toolchains.sh)")
    if not (SYSROOT / "lib" / "ld-linux-aarch64.so.1").is_file():
        unavailable("the aarch64 C library is missing (apt-get install libc6-arm64-cross)")
    if not ZIG.is_file():
        unavailable("zig is missing (bash scripts/toolchains.sh)")
    fmu = FMU_DIR / "fmi3" / "ZenerQuarterCar.fmu"
    folder = tmp_path_factory.mktemp("aarch64")
    with zipfile.ZipFile(fmu) as z:
        if "binaries/aarch64-linux/ZenerQuarterCar.so" not in z.namelist():
            unavailable(f"{fmu} has no aarch64-linux binary: build with zig installed (bash scripts/toolchains.sh)")
        z.extractall(folder / "fmu")
    built = {}
    for source, name in [("host.c", "c_host"), ("host3.c", "c_host3")]:
        arm = folder / f"{name}-aarch64"
        subprocess.run([str(ZIG), "-m", "ziglang", "cc", "-target", "aarch64-linux-gnu.2.17", *FLAGS,
                        str(ROOT / "tests" / "c" / source), "-o", str(arm), "-ldl", "-lm"], check=True)
        native = folder / f"{name}-x86_64"
        subprocess.run(["cc", *FLAGS, str(ROOT / "tests" / "c" / source), "-o", str(native), "-ldl", "-lm"],
                       check=True)
        built[name] = (arm, native)
    return folder, built


def run(program, args, aarch64):
    runner = ["qemu-aarch64", "-L", str(SYSROOT)] if aarch64 else []
    p = subprocess.run([*runner, str(program), *args], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert re.search(r"\d+ passed, 0 failed", p.stdout), p.stdout[-3000:]
    return p.stdout


def printed(out):
    return {k: float(v) for k, v in re.findall(r"^(hub\.z|body\.z) (\S+)$", out, re.M)}


def check_values(arm, native):
    """The step response of both builds: the Linux tests' exact solution and tolerance (1e-8 m),
    and the two architectures equal to the bit (the values are printed with 17 digits)."""
    want = ref.step_response(ref.TABLE_1, False, [1.0])[0]
    a, n = printed(arm), printed(native)
    assert set(a) == {"hub.z", "body.z"} and set(n) == set(a)
    for k, i in [("hub.z", 0), ("body.z", 3)]:
        assert abs(a[k] - want[i]) < 1e-8, (k, a[k], want[i])
        assert a[k] == n[k], (k, a[k], n[k])


def test_the_fmi2_c_host_drives_the_aarch64_library_under_qemu(hosts):
    folder, built = hosts
    md = read_model_description(str(FMU_DIR / "ZenerQuarterCar.fmu"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = folder / "fmu"
    args = lambda binary: [str(binary), md.guid, (fmu / "resources").as_uri(),
                           *[str(vr[n]) for n in ["road.z", "hub.z", "body.z"]]]
    arm_out = run(built["c_host"][0], args(fmu / "binaries/aarch64-linux/ZenerQuarterCar.so"), True)
    native_out = run(built["c_host"][1], args(fmu / "binaries/x86_64-linux/ZenerQuarterCar.so"), False)
    check_values(arm_out, native_out)
    # Every check the host makes passed on both, the same number of them.
    count = lambda out: re.search(r"(\d+) passed, 0 failed", out).group(1)
    assert count(arm_out) == count(native_out)


def test_the_fmi3_c_host_drives_the_aarch64_library_under_qemu(hosts):
    folder, built = hosts
    md = read_model_description(str(FMU_DIR / "fmi3" / "ZenerQuarterCar.fmu"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = folder / "fmu"
    args = lambda binary: [str(binary), md.guid, str(fmu / "resources") + "/",
                           *[str(vr[n]) for n in NAMES3], str(FMU_DIR / "call-matrix-fmi3.md")]
    arm_out = run(built["c_host3"][0], args(fmu / "binaries/aarch64-linux/ZenerQuarterCar.so"), True)
    native_out = run(built["c_host3"][1], args(fmu / "binaries/x86_64-linux/ZenerQuarterCar.so"), False)
    assert "call matrix: 70 functions, 770 cells" in arm_out, arm_out[-3000:]
    check_values(arm_out, native_out)
    count = lambda out: re.search(r"(\d+) passed, 0 failed", out).group(1)
    assert count(arm_out) == count(native_out)


RUNNER = f"qemu-aarch64 -L {SYSROOT}"
TARGET = "aarch64-unknown-linux-gnu.2.17"
ZIGBUILD = str(ROOT / ".toolchain" / "bin" / "cargo-zigbuild")


def zig_env():
    """cargo-zigbuild finds the pip-installed zig (`python3 -m ziglang`) in its own venv, first on
    PATH, and cargo runs the aarch64 test programs under qemu."""
    return dict(os.environ, PATH=f"{ROOT / '.toolchain' / 'bin'}{os.pathsep}{os.environ['PATH']}",
                CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER=RUNNER)


def test_fmu_host_for_aarch64_passes_its_fmi3_tests_under_qemu(hosts):
    """fmu-host built for aarch64, its AAPCS64 logger trampoline among it: its unit tests (the
    variadic logger called with 22 arguments, past the register save areas, formatted by glibc's
    vsnprintf for aarch64) and its FMI 3.0 tests on the packaged FMUs' aarch64-linux libraries pass
    under qemu. The one FMI 3.0 test that compares with the FMI 2.0 archive is left out: FMI 2.0
    has no aarch64 folder."""
    p = subprocess.run([ZIGBUILD, "test", "--target", TARGET,
                        "-p", "fmu-host", "--lib", "--test", "fmi3", "--",
                        "--skip", "co_simulation_gives_the_fmi2_fmus_numbers_to_the_bit"],
                       cwd=ROOT, capture_output=True, text=True, env=zig_env(), timeout=1800)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-4000:]
    results = re.findall(r"test result: ok\. (\d+) passed; 0 failed", out)
    assert len(results) == 2 and all(int(n) > 0 for n in results), out[-4000:]
    assert "formats_every_kind_of_argument_in_registers_and_on_the_stack ... ok" in out, out[-4000:]


FMI3_FMUS = ["ZenerQuarterCar", "ZenerCorner", "VehicleBody", "IsoRoad", "DampedOscillator", "ExactOscillator",
             "Dahlquist", "VanDerPol", "BouncingBall", "Robertson", "Room"]


def test_every_fmu_runs_on_aarch64_as_on_x86_64(hosts):
    """fmu-host's simulate example, built for aarch64, runs every FMU's FMI 3.0 archive (its
    aarch64-linux library) through its default experiment in Co-Simulation, every output at every
    communication point (printed in Rust's shortest exact form), under qemu; the same example built
    for this machine runs the x86_64-linux library. They agree to the bit, but for IsoRoad, whose
    road is a sum of sines: there within 1e-14 m (seen: 8.9e-16), since glibc's sin is other code on
    aarch64 and may round the other way in the last bit. (Rust neither fuses a*b+c into one
    instruction nor reorders floating-point arithmetic, so nothing else differs.)"""
    import numpy as np
    # The dev profile, whose dependencies the test above built for aarch64 already (one build of
    # them for this platform per run); the FMUs' code, which does the work, is the archives'.
    p = subprocess.run([ZIGBUILD, "build", "--target", TARGET,
                        "-p", "fmu-host", "--example", "simulate", "--message-format=json"],
                       cwd=ROOT, capture_output=True, text=True, env=zig_env())
    assert p.returncode == 0, p.stderr[-3000:]
    import json
    [arm] = [a["executable"] for a in map(json.loads, filter(lambda l: l.startswith("{"), p.stdout.splitlines()))
             if a.get("reason") == "compiler-artifact" and a.get("executable")]
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "fmu-host", "--example", "simulate"], cwd=ROOT,
                   check=True)
    native = ROOT / "target" / "release" / "examples" / "simulate"
    worst = {}
    for name in FMI3_FMUS:
        fmu = str(FMU_DIR / "fmi3" / f"{name}.fmu")
        a = subprocess.run(["qemu-aarch64", "-L", str(SYSROOT), arm, fmu], capture_output=True, text=True,
                           timeout=900)
        n = subprocess.run([str(native), fmu], capture_output=True, text=True, timeout=900)
        assert a.returncode == 0 and n.returncode == 0, (name, a.stderr[-2000:], n.stderr[-2000:])
        header_a, *rows_a = a.stdout.splitlines()
        header_n, *rows_n = n.stdout.splitlines()
        assert header_a == header_n and len(rows_a) == len(rows_n) > 10, name
        va = np.array([[float(x) for x in r.split(",")] for r in rows_a])
        vn = np.array([[float(x) for x in r.split(",")] for r in rows_n])
        bound = 1e-14 if name == "IsoRoad" else 0.0
        assert np.all(np.abs(va - vn) <= bound), (name, np.max(np.abs(va - vn)))
        worst[name] = float(np.max(np.abs(va - vn)))
    print("largest difference aarch64 - x86_64 per FMU:", worst)

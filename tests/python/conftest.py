import os
import ctypes
import pathlib
import shutil
import subprocess
import zipfile

import pytest
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage
from fmpy.logging import addLoggerProxy

import reference as ref
from author import ROOT, cargo

FMU_DIR = pathlib.Path(__file__).resolve().parents[2] / "target" / "fmu"


# fmpy 0.3.32's native logger proxy forwards every message, those of the instances made with fmpy's
# default callbacks too, to the Python logger registered last (simulate_fmu(logger=...), a test's
# own callbacks). Once that logger is garbage, the next message of any instance jumps into freed
# memory: a test that logs to a list of its own would crash a later test that logs nothing. After
# each test the proxy forwards to fmpy's own printing logger again, which lives for the session.
# (addLoggerProxy puts the proxy into the callbacks it is given: they get the printing logger back
# before each call, or the proxy would forward to itself.)
_PRINTING_LOGGER = fmi2CallbackLoggerTYPE(printLogMessage)
_SESSION_CALLBACKS = fmi2CallbackFunctions()


@pytest.fixture(autouse=True)
def _logger_proxy_points_at_a_live_logger():
    yield
    _SESSION_CALLBACKS.logger = _PRINTING_LOGGER
    addLoggerProxy(ctypes.byref(_SESSION_CALLBACKS))


# The tests run on pytest-xdist's workers (scripts/test.sh: -n logical --dist loadgroup), one test at a
# time to whichever worker is free, except where tests share a fixture that is costly to make: the
# tests of these files stay together on one worker, so it is made once. The author's crate (made by
# `cargo fmu new`, built for every platform once and again for each model written into it) serves
# two files; the Wine prefix is set up once; the aarch64 hosts and pythonfmu's FMUs are built once.
_TOGETHER = {
    "test_cargo_fmu.py": "author",
    "test_domains.py": "author",
    "test_windows.py": "wine",
    "test_aarch64.py": "aarch64",
    "test_fmu_host.py": "foreign",
}


def pytest_xdist_make_scheduler(config, log):
    """--dist loadgroup with the groups above. Not xdist_group marks: pytest-xdist 3.8 groups by a
    suffix it writes into each test's node id, which pytest 9 no longer reads back (the node id is
    built from the test's path), so marked tests were shared out like any other and the costly
    fixtures made on both workers."""
    if config.getvalue("dist") != "loadgroup":
        return None
    from xdist.scheduler import LoadScopeScheduling

    class Together(LoadScopeScheduling):
        """Each test its own unit of work, but the tests of a group one unit, run by one worker."""

        def _split_scope(self, nodeid):
            file = nodeid.split("::", 1)[0].rsplit("/", 1)[-1]
            return _TOGETHER.get(file, nodeid)

    return Together(config, log)


def pytest_collection_modifyitems(items):
    # The author's tests first: the longest group starts on the first worker while the others share
    # out the rest.
    items.sort(key=lambda item: _TOGETHER.get(item.path.name) != "author")


def made_once(tmp_path_factory, what):
    """Fails if another pytest worker of this run made `what` already: the scheduler above keeps
    the tests that share it on one worker, and a second copy would cost minutes (or, for the
    author's crate, which links into this repository's target folder, race with the first)."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker is None:
        return
    mark = tmp_path_factory.getbasetemp().parent / f"made-{what}"
    try:
        with open(mark, "x") as f:
            f.write(worker)
    except FileExistsError:
        pytest.fail(f"{what} is made a second time, on {worker}, after {mark.read_text()}: the "
                    f"tests that share it must stay on one worker (conftest.py's scheduler)")


def _fmu(name):
    path = FMU_DIR / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release -p cargo-fmu -- build` first")
    return str(path)


@pytest.fixture(scope="session")
def simulate():
    """fmu-host's `simulate` example: the project's Rust host, as the tests drive it."""
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "fmu-host", "--example", "simulate"],
                   cwd=ROOT, check=True)
    return str(ROOT / "target" / "release" / "examples" / "simulate")


def built(tmp_path_factory, builder, source):
    """The FMU of foreign/SOURCE.py, built by the exporter's own builder (pythonfmu, pythonfmu3)."""
    import sys
    out = tmp_path_factory.mktemp(builder)
    here = pathlib.Path(__file__).resolve().parent
    subprocess.run([sys.executable, "-m", builder, "build", "-f", str(here / "foreign" / f"{source}.py"),
                    "-d", str(out)], check=True, capture_output=True)
    return str(out / f"{source}.fmu")


@pytest.fixture(scope="session")
def pythonfmu_oscillator(tmp_path_factory):
    """pythonfmu's Oscillator (FMI 2.0 Co-Simulation, foreign/Oscillator.py): a step with k < 0
    is refused with Discard."""
    return built(tmp_path_factory, "pythonfmu", "Oscillator")


@pytest.fixture(scope="session")
def masses(tmp_path_factory):
    """pythonfmu3's Masses (FMI 3.0 Co-Simulation, foreign/Masses.py): arrays."""
    return built(tmp_path_factory, "pythonfmu3", "Masses")


def c_fmu(tmp_path_factory, name, sources, description, link=()):
    """NAME.fmu: the C sources of tests/c compiled against fmpy's FMI headers into its x86_64
    Linux binary (linked with the extra flags LINK), packed with the description
    tests/c/DESCRIPTION (of either standard)."""
    import fmpy
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.fail(f"no C compiler (cc) to build {sources}")
    folder = tmp_path_factory.mktemp(name)
    headers = pathlib.Path(fmpy.__file__).parent / "c-code"
    binary = folder / f"{name}.so"
    subprocess.run([compiler, "-std=c99", "-shared", "-fPIC", "-O1", "-I", str(headers),
                    *[str(ROOT / "tests" / "c" / s) for s in sources], "-o", str(binary), "-lm", *link],
                   check=True)
    fmu = folder / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(ROOT / "tests" / "c" / description, "modelDescription.xml")
        fmi2 = 'fmiVersion="2.0"' in (ROOT / "tests" / "c" / description).read_text()
        z.write(binary, f"binaries/{'linux64' if fmi2 else 'x86_64-linux'}/{name}.so")
    return str(fmu)


@pytest.fixture(scope="session")
def every_type(tmp_path_factory):
    """EveryType.fmu: tests/c/every_type3.c (an FMI 3.0 Co-Simulation FMU in C with an input and
    an output of every numeric type, Boolean and Binary) with tests/c/every_type3.xml."""
    return c_fmu(tmp_path_factory, "EveryType", ["every_type3.c", "stubs3.c"], "every_type3.xml")


@pytest.fixture(scope="session")
def limiter(tmp_path_factory):
    """Limiter.fmu: tests/c/limiter2.c (FMI 2.0 Co-Simulation, y integrates the held input u and
    the FMU asks to terminate where y reaches `limit`) with tests/c/limiter2.xml."""
    return c_fmu(tmp_path_factory, "Limiter", ["limiter2.c"], "limiter2.xml")


@pytest.fixture(scope="session")
def limiter_aborting_at_exit(tmp_path_factory):
    """Limiter.fmu whose library stays mapped when closed (-z nodelete) and aborts in its ELF
    destructor at process exit (tests/c/abort_at_exit.c): pythonfmu3's binaries' bug, every time."""
    return c_fmu(tmp_path_factory, "Limiter", ["limiter2.c", "abort_at_exit.c"], "limiter2.xml",
                 link=["-Wl,-z,nodelete"])


@pytest.fixture(scope="session")
def sized(tmp_path_factory):
    """Sized.fmu: tests/c/sized3.c (FMI 3.0 Co-Simulation, an output array of n elements, n a
    structural parameter set only in Configuration Mode) with tests/c/sized3.xml."""
    return c_fmu(tmp_path_factory, "Sized", ["sized3.c", "stubs3.c"], "sized3.xml")


@pytest.fixture(scope="session")
def partitions(tmp_path_factory):
    """Partitions.fmu: tests/c/scheduled3.c (FMI 3.0 Scheduled Execution: the model partitions of
    a constant, a fixed and a countdown clock, an output clock) with tests/c/scheduled3.xml."""
    return c_fmu(tmp_path_factory, "Partitions", ["scheduled3.c", "stubs3.c"], "scheduled3.xml")


@pytest.fixture(scope="session")
def ticker(tmp_path_factory):
    """Ticker.fmu: tests/c/clocks3.c (FMI 3.0 Model Exchange, a periodic input clock and an output
    clock) with tests/c/clocks3.xml."""
    return c_fmu(tmp_path_factory, "Ticker", ["clocks3.c"], "clocks3.xml")


@pytest.fixture(scope="session")
def unruly(tmp_path_factory):
    """Unruly.fmu: tests/c/unruly3.c (FMI 3.0 Model Exchange, der(x) = -x, then the fault asked
    for: NaN, Fatal, Error or a request to terminate) with tests/c/unruly3.xml."""
    return c_fmu(tmp_path_factory, "Unruly", ["unruly3.c"], "unruly3.xml")


@pytest.fixture(scope="session")
def zqc():
    return _fmu("ZenerQuarterCar")


@pytest.fixture(scope="session")
def oscillator():
    """The oscillator on the low-level table, stepped exactly."""
    return _fmu("ExactOscillator")


@pytest.fixture(scope="session")
def damped():
    """The same oscillator through the derive and the built-in solver."""
    return _fmu("DampedOscillator")


@pytest.fixture(scope="session")
def dahlquist():
    return _fmu("Dahlquist")


@pytest.fixture(scope="session")
def vanderpol():
    return _fmu("VanDerPol")


@pytest.fixture(scope="session")
def bouncingball():
    return _fmu("BouncingBall")


@pytest.fixture(scope="session")
def robertson():
    return _fmu("Robertson")


@pytest.fixture(scope="session")
def corner():
    return _fmu("ZenerCorner")


@pytest.fixture(scope="session")
def body():
    return _fmu("VehicleBody")


@pytest.fixture(scope="session")
def road():
    return _fmu("IsoRoad")


@pytest.fixture(scope="session")
def full_vehicle():
    """FullVehicle.ssp, the SSP package `cargo fmu build` writes beside the FMUs."""
    path = FMU_DIR / "FullVehicle.ssp"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release -p cargo-fmu -- build` first")
    return str(path)


@pytest.fixture(scope="session")
def ride_binary():
    path = FMU_DIR.parent / "release" / "examples" / "ride"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release --example ride` first")
    return str(path)


@pytest.fixture(scope="session")
def shipped_map(zqc):
    """The damper map inside ZenerQuarterCar.fmu, read by the tests' own parser."""
    with zipfile.ZipFile(zqc) as z:
        return ref.read_map(z.read("resources/damper_map.csv").decode())


# An author outside this repository (author.py): cargo fmu installed, and one crate made by
# `cargo fmu new` that the tests write their models into, built once with its dependencies.
@pytest.fixture(scope="session")
def cargo_fmu(tmp_path_factory):
    """cargo fmu installed into a folder of its own, and an environment whose PATH finds it."""
    root = tmp_path_factory.mktemp("install")
    # Built in the repository's target folder, where the README's build command has built it
    # already: installed from what is there, not compiled again.
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target"))
    subprocess.run(["cargo", "install", "--quiet", "--locked", "--path", str(ROOT / "cargo-fmu"),
                    "--root", str(root)], check=True, env=env)
    env = {k: v for k, v in os.environ.items() if not k.startswith("CARGO_TARGET_DIR")}
    env["PATH"] = f"{root / 'bin'}{os.pathsep}{env['PATH']}"
    # The author's zig and cargo-zigbuild, pip-installed into a venv on PATH: scripts/toolchains.sh's.
    toolchain = ROOT / ".toolchain" / "bin"
    if toolchain.is_dir():
        env["PATH"] = f"{toolchain}{os.pathsep}{env['PATH']}"
    return env


UNIFIED = """num-traits = "0.2"
num-complex = "0.4"
approx = { version = "0.5", default-features = false, features = ["std"] }
"""


@pytest.fixture(scope="session")
def new_crate(cargo_fmu, tmp_path_factory):
    """`cargo fmu new my-model` in an empty folder: one crate, built once with its dependencies, for
    every model the tests write into it
    (their own sources, as an author would; the template is kept beside it as template.rs)."""
    made_once(tmp_path_factory, "the author's crate")
    folder = tmp_path_factory.mktemp("author")
    code, out = cargo(cargo_fmu, folder, "fmu", "new", "my-model")
    assert code == 0, out
    crate = folder / "my-model"
    # author.build compiles in this repository's target folder, where the README's build command
    # compiled every crate below fmu-export for every platform. The crate finds them there only
    # if it resolves the same versions (this repository's Cargo.lock: a fresh resolution takes
    # the newest of each, autocfg 1.5.2 instead of 1.5.1, and everything above it compiles
    # again) with the same features (three of fmu-export's dependencies get `std` from fmu-core's
    # nalgebra in the workspace: UNIFIED names them). What still compiles again for every
    # platform is fmu-export and model-description: cargo hashes a path dependency's place
    # relative to the workspace that builds it, so theirs differ from the repository's own.
    shutil.copyfile(ROOT / "Cargo.lock", crate / "Cargo.lock")
    manifest = crate / "Cargo.toml"
    text = manifest.read_text()
    assert "[dependencies]\n" in text, text
    manifest.write_text(text.replace("[dependencies]\n", "[dependencies]\n" + UNIFIED, 1))
    # The model `cargo fmu new` wrote, for a test that builds it after others wrote theirs.
    (folder / "template.rs").write_text((crate / "src" / "lib.rs").read_text())
    return crate


def mdbook():
    """scripts/toolchains.sh's mdBook, or one on PATH."""
    ours = ROOT / ".toolchain" / "bin" / "mdbook"
    found = str(ours) if ours.is_file() else shutil.which("mdbook")
    if found is None:
        pytest.fail("no mdbook: bash scripts/toolchains.sh installs it into .toolchain/bin")
    return found


@pytest.fixture(scope="session")
def book(tmp_path_factory):
    out = tmp_path_factory.mktemp("book")
    p = subprocess.run([mdbook(), "build", str(ROOT / "docs"), "--dest-dir", str(out)], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    # mdBook reports what it could not do (a missing file, a broken include) as a warning and
    # goes on; a page with one is a broken page.
    warnings = [line for line in p.stderr.splitlines() if "WARN" in line or "ERROR" in line]
    assert warnings == [], "\n".join(warnings)
    return out

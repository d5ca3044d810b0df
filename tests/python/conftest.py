import pathlib
import zipfile

import pytest

import reference as ref

FMU_DIR = pathlib.Path(__file__).resolve().parents[2] / "target" / "fmu"


def _fmu(name):
    path = FMU_DIR / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release -p cargo-fmu -- build` first")
    return str(path)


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

"""The pictures on ZenerQuarterCar's and ZenerCorner's documentation pages, which `cargo fmu build` draws from the
packaged FMU (cargo-fmu/src/pictures.rs): the numbers they plot against the reference's own
computations (the exact step through scipy's matrix exponential; the transfer functions from the
impedances of the two masses' equations), both archives carrying them, and the book showing the
same files."""
import csv
import zipfile

import numpy as np
import pytest

import reference as ref
from conftest import FMU_DIR, ROOT

MODELS = ["ZenerQuarterCar", "ZenerCorner"]


def pictures(model):
    return FMU_DIR / f"{model}.pictures"


def columns(model, name):
    with open(pictures(model) / f"{name}.csv", newline="") as f:
        rows = list(csv.reader(f))
    return {key: np.array([float(r[k]) for r in rows[1:]]) for k, key in enumerate(rows[0])}


@pytest.mark.parametrize("model", MODELS)
def test_the_step_response_is_the_exact_response_to_a_10_mm_road_step(model):
    data = columns(model, "step-response")
    t = data["time"]
    # The default experiment: 2 s in steps of 1 ms, the values at t = 0 first.
    assert len(t) == 2001 and t[0] == 0.0 and t[-1] == pytest.approx(2.0)
    # The corner's body inputs stay 0: the quarter car with its body held, the paper's rig.
    body_fixed = model == "ZenerCorner"
    x = ref.step_response(ref.TABLE_1, body_fixed, t)
    drawn = [("hub.z", 0), ("mount.z", 2)] + ([] if body_fixed else [("body.z", 3)])
    assert sorted(data) == sorted(["time"] + [name for name, _ in drawn])
    for name, state in drawn:
        assert np.max(np.abs(data[name] - x[:, state])) < 1e-10, name
    if not body_fixed:
        assert data["body.z"].max() > 0.013  # the overshoot the picture shows


def test_the_frequency_response_is_the_transmissibility_of_the_two_masses():
    data = columns("ZenerQuarterCar", "frequency-response")
    f = data["frequency"]
    assert len(f) == 200 and f[0] == pytest.approx(0.1) and f[-1] == pytest.approx(100.0)
    assert np.allclose(np.diff(np.log(f)), np.log(1000.0) / 199)
    hub, body = ref.hub_body_transfer(ref.TABLE_1, False, 2 * np.pi * f)
    assert np.max(np.abs(data["hub.z"] / np.abs(hub) - 1)) < 1e-9
    assert np.max(np.abs(data["body.z"] / np.abs(body) - 1)) < 1e-9
    # The body's resonance near 1.4 Hz, the hub's near 20 Hz.
    assert 1.0 < f[np.argmax(data["body.z"])] < 2.0 and 10.0 < f[np.argmax(data["hub.z"])] < 25.0


def test_the_corners_frequency_response_is_that_of_the_hub_on_the_rig():
    data = columns("ZenerCorner", "frequency-response")
    f = data["frequency"]
    omega = 2 * np.pi * f
    hub, _ = ref.hub_body_transfer(ref.TABLE_1, True, omega)
    # The massless node divides the hub's motion between the spring-damper pair and the mount.
    z_s = ref.TABLE_1["k_s"] + 1j * omega * ref.TABLE_1["c_s"]
    z_tm = ref.TABLE_1["k_tm"] + 1j * omega * ref.TABLE_1["c_tm"]
    assert np.max(np.abs(data["hub.z"] / np.abs(hub) - 1)) < 1e-9
    assert np.max(np.abs(data["mount.z"] / np.abs(hub * z_s / (z_s + z_tm)) - 1)) < 1e-9


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("fmi", ["", "fmi3"])
def test_both_archives_show_the_pictures_and_carry_their_numbers(model, fmi):
    with zipfile.ZipFile(FMU_DIR / fmi / f"{model}.fmu") as z:
        page = z.read("documentation/index.html").decode()
        for name in ["step-response", "frequency-response"]:
            assert f'<img src="{name}.svg"' in page
            for ext in ["svg", "csv"]:
                assert z.read(f"documentation/{name}.{ext}") == (pictures(model) / f"{name}.{ext}").read_bytes()


def test_the_book_shows_the_pictures_the_build_draws():
    """docs/ keeps copies (the book cannot reach target/): they must be what the build drew."""
    page = (ROOT / "docs" / "quarter-car.md").read_text()
    for name in ["step-response", "frequency-response"]:
        copy = ROOT / "docs" / f"quarter-car-{name}.svg"
        assert f"](quarter-car-{name}.svg)" in page
        drawn = pictures("ZenerQuarterCar") / f"{name}.svg"
        assert copy.read_bytes() == drawn.read_bytes(), f"{copy} is not what `cargo fmu build` drew: cp {drawn} {copy}"

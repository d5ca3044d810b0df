"""cargo fmu as an engineer outside this repository uses it: installed with `cargo install --path`,
`cargo fmu new` in an empty folder, `cargo fmu build` offline, `cargo fmu check`, and the FMU through
fmpy against the closed form; then a two-state model of their own in the same crate."""
import os
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]

OSCILLATOR = '''//! A mass on a spring with viscous damping, written outside the fmu-export repository.

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// A mass on a spring with viscous damping: m x'' + c x' + k x = 0
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(model_identifier = "MyModel", stop_time = 10.0, step_size = 1e-2)]
pub struct Oscillator {
    /// Displacement, x(0) = 0.1 m
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// Velocity
    #[variable(causality = output, state, unit = "m/s", der_unit = "m/s2")]
    v: f64,
    /// Mass
    #[variable(causality = parameter, unit = "kg")]
    m: f64,
    /// Viscous damping
    #[variable(causality = parameter, unit = "N.s/m")]
    c: f64,
    /// Spring stiffness
    #[variable(causality = parameter, unit = "N/m")]
    k: f64,
    /// Undamped natural frequency, sqrt(k / m) / (2 pi)
    #[variable(causality = calculated_parameter, unit = "Hz")]
    f_n: f64,
}

impl Default for Oscillator {
    fn default() -> Self {
        Oscillator { x: 0.1, v: 0.0, m: 1.0, c: 0.4, k: 4.0, f_n: 0.0 }
    }
}

impl Continuous for Oscillator {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = self.v;
        der[1] = -(self.c * self.v + self.k * self.x) / self.m;
    }

    fn outputs(&mut self) {
        self.f_n = (self.k / self.m).sqrt() / std::f64::consts::TAU;
    }
}

export_fmu!(Oscillator);
'''


@pytest.fixture(scope="module")
def cargo_fmu(tmp_path_factory):
    """cargo fmu installed into a folder of its own, and an environment whose PATH finds it."""
    root = tmp_path_factory.mktemp("install")
    # Its own target folder under target/, so that a second run does not build it again.
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target" / "cargo-fmu-install"))
    subprocess.run(["cargo", "install", "--quiet", "--locked", "--path", str(ROOT / "cargo-fmu"),
                    "--root", str(root)], check=True, env=env)
    env = {k: v for k, v in os.environ.items() if not k.startswith("CARGO_TARGET_DIR")}
    env["PATH"] = f"{root / 'bin'}{os.pathsep}{env['PATH']}"
    return env


def cargo(env, cwd, *args):
    r = subprocess.run(["cargo", *args], cwd=cwd, env=env, capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def test_cargo_fmu_new_build_check_and_simulate_outside_the_repository(cargo_fmu, tmp_path):
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "new", "my-model")
    assert code == 0, out
    crate = tmp_path / "my-model"
    assert (crate / "Cargo.toml").is_file() and (crate / "src" / "lib.rs").is_file()
    # It builds with what this machine has: no registry is asked.
    offline = dict(cargo_fmu, CARGO_NET_OFFLINE="true")
    # CI insists on the win64 binaries here too (FMU_REQUIRE_WINDOWS=1), as for this repository's.
    windows = ["--require-windows"] if os.environ.get("FMU_REQUIRE_WINDOWS") == "1" else []
    code, out = cargo(offline, crate, "fmu", "build", *windows)
    assert code == 0, out
    fmu = crate / "target" / "fmu" / "MyModel.fmu"
    assert fmu.is_file(), out
    fmu3 = crate / "target" / "fmu" / "fmi3" / "MyModel.fmu"
    code, out = cargo(cargo_fmu, crate, "fmu", "check", str(fmu), str(fmu3))
    assert code == 0 and out.startswith(f"ok: {fmu}: FMI 2.0 MyModel"), out
    assert f"ok: {fmu3}: FMI 3.0 MyModel" in out, out
    if windows:
        assert "platforms: linux64, win64\n" in out, out
        assert out.rstrip().endswith("platforms: x86_64-linux, x86_64-windows"), out
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    # The FMI 3.0 archive of the same build gives the same numbers, bit for bit.
    for fmi_type in ["CoSimulation", "ModelExchange"]:
        a = simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=1e-2)
        b = simulate_fmu(str(fmu3), fmi_type=fmi_type, output_interval=1e-2)
        assert all(np.array_equal(a[n], b[n]) for n in a.dtype.names)
    # The template: a first-order lag following u = 1 with tau = 1 s, y = 1 - exp(-t).
    for fmi_type, kwargs, bound in [("CoSimulation", {}, 1e-8), ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]:
        r = simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=1e-2, **kwargs)
        assert r["time"][-1] == pytest.approx(5.0)
        assert np.max(np.abs(r["y"] - (1 - np.exp(-r["time"])))) < bound
    # Its tau is above 0 (`min = 0.0, min_exclusive`): a set of 0 is refused, and the run with it.
    with pytest.raises(Exception):
        simulate_fmu(str(fmu), start_values={"tau": 0.0}, output_interval=1e-2)

    # A two-state model of the author's own, in the same crate.
    (crate / "src" / "lib.rs").write_text(OSCILLATOR)
    code, out = cargo(offline, crate, "fmu", "build", *windows)
    assert code == 0, out
    md = read_model_description(str(fmu))
    assert [v.name for v in md.modelVariables] == ["x", "v", "m", "c", "k", "f_n", "der(x)", "der(v)"]
    assert validate_fmu(str(fmu)) == []
    wd = np.sqrt(4.0 - 0.2 ** 2)
    for fmi_type, kwargs, bound in [("CoSimulation", {}, 1e-8), ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]:
        r = simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=1e-2, **kwargs)
        t = r["time"]
        exact = 0.1 * np.exp(-0.2 * t) * (np.cos(wd * t) + 0.2 / wd * np.sin(wd * t))
        assert np.max(np.abs(r["x"] - exact)) < bound
    # The calculated parameter follows the parameters the host sets.
    r = simulate_fmu(str(fmu), start_values={"k": 9.0, "m": 4.0}, stop_time=0.1, output=["f_n"])
    assert np.all(r["f_n"] == np.sqrt(9.0 / 4.0) / (2 * np.pi))


def test_cargo_fmu_says_what_is_wrong(cargo_fmu, tmp_path):
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "new", "My Model")
    assert code != 0 and "is not a crate name for an FMU" in out, out
    (tmp_path / "taken").mkdir()
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "new", "taken")
    assert code != 0 and "exists already" in out, out
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "check", str(ROOT / "README.md"))
    assert code != 0 and "not a zip archive" in out, out
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "frobnicate")
    assert code != 0 and "unknown command 'frobnicate'" in out, out

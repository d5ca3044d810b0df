"""fmu-host, the project's Rust host, on FMUs that this project did not make, driven by its
`simulate` example (fmu-host/examples/simulate.rs) and checked against fmpy running the same FMU
and against the test's own computation:
- a pythonfmu FMU (FMI 2.0 Co-Simulation; pythonfmu's C++ binary embeds Python and runs
  foreign/Oscillator.py), built here with pythonfmu's own builder;
- a pythonfmu3 FMU (FMI 3.0 Co-Simulation, its variables arrays: foreign/Masses.py), built with
  pythonfmu3's builder;
- fmpy's container FMU (FMI 2.0 and FMI 3.0: fmpy's C binary serves both) holding the full
  vehicle, built by fmpy's container tooling as in test_ride."""
import os
import pathlib
import subprocess
import sys
import sysconfig
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from test_ride import container

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def oscillator(pythonfmu_oscillator):
    """In this module, the oscillator is pythonfmu's (conftest's own is the exporter's)."""
    return pythonfmu_oscillator


def python_host_env():
    """pythonfmu's binary takes Python's C API from the process: a host that is not Python preloads
    libpython (pythonfmu's README says so), and finds this environment's packages (numpy, for
    pythonfmu3's arrays) on PYTHONPATH."""
    lib = pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    assert lib.exists(), f"{lib}: pythonfmu's FMUs need the Python shared library"
    return dict(os.environ, LD_PRELOAD=str(lib), PYTHONPATH=os.pathsep.join(sys.path[1:]))


def run(simulate, fmu, *args, env=None, check=True):
    p = subprocess.run([simulate, fmu, *args], capture_output=True, text=True, env=env)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def table(stdout):
    lines = stdout.strip().splitlines()
    return lines[0].split(","), np.array([[float(x) for x in line.split(",")] for line in lines[1:]])


START = {"k": 9.0, "substeps": 3, "damped": True, "label": "spring"}
SETS = [a for name, value in START.items() for a in ("--set", f"{name}={str(value).lower()}")]


def euler(k, substeps, damped, h, steps):
    """The oscillator's recurrence, computed here from its equations."""
    x, v, rows = 1.0, 0.0, [(1.0, 0.0)]
    for _ in range(steps):
        for _ in range(substeps):
            v += h / substeps * (-k * x - (0.5 * v if damped else 0.0))
            x += h / substeps * v
        rows.append((x, v))
    return np.array(rows)


def test_a_pythonfmu_fmu_runs_as_fmpy_runs_it_and_as_its_equations_say(simulate, oscillator):
    p = run(simulate, oscillator, "--stop", "0.5", "--step", "0.01", *SETS, env=python_host_env())
    names, rust = table(p.stdout)
    assert names == ["time", "x", "v"]
    fmpy = simulate_fmu(oscillator, stop_time=0.5, step_size=0.01, output_interval=0.01,
                        start_values=START, output=["x", "v"])
    assert len(fmpy) == len(rust) == 51
    assert np.array_equal(rust[:, 0], fmpy["time"])
    # fmpy's communication steps are differences of its time grid, which differ from 0.01 by
    # rounding: a few ulps apart. The host steps by exactly 0.01, as the recurrence here does.
    np.testing.assert_allclose(rust[:, 1], fmpy["x"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rust[:, 2], fmpy["v"], rtol=0, atol=1e-14)
    assert np.array_equal(rust[:, 1:], euler(9.0, 3, True, 0.01, 50))


def test_the_foreign_fmus_log_lines_reach_the_host_formatted(simulate, oscillator):
    p = run(simulate, oscillator, "--stop", "0.03", "--step", "0.01", "--log", *SETS, env=python_host_env())
    lines = [line for line in p.stderr.splitlines() if "stepped to" in line]
    assert lines == [f"[OK] logAll: spring stepped to {t:.3f} s" for t in (0.01, 0.02, 0.03)], p.stderr


def test_a_foreign_fmus_refusal_is_an_error_with_its_log_line(simulate, oscillator):
    # pythonfmu answers a failed step with fmi2Discard and forwards messages only with loggingOn.
    p = run(simulate, oscillator, "--set", "k=-1", "--log", env=python_host_env(), check=False)
    assert p.returncode == 1
    line = "[Error] logStatusError: k = -1.0 is negative: the oscillator would diverge"
    assert f"simulate: fmi2DoStep returned Discard\n  {line}\n" in p.stderr, p.stderr


def test_the_host_refuses_wrong_values_before_the_foreign_fmu_sees_them(simulate, oscillator):
    p = run(simulate, oscillator, "--set", "substeps=2.5", env=python_host_env(), check=False)
    assert p.returncode == 1 and 'simulate: --set substeps=2.5: "2.5" is not of type Integer' in p.stderr, p.stderr
    p = run(simulate, oscillator, "--output", "y", env=python_host_env(), check=False)
    assert p.returncode == 1 and 'simulate: Oscillator has no variable named "y"' in p.stderr, p.stderr


MASSES = {"k": [1.0, 4.0, 9.0], "damped": [False, True, False], "substeps": [3, 5, 7]}
MASS_SETS = [a for name, values in MASSES.items()
             for a in ("--set", f"{name}={' '.join(str(v).lower() for v in values)}")]


def test_a_pythonfmu3_fmus_arrays_are_read_and_set_whole(simulate, masses):
    p = run(simulate, masses, "--stop", "0.5", "--step", "0.01", *MASS_SETS, env=python_host_env())
    names, rust = table(p.stdout)
    # An array output is a column per element, named as FMI 2.0 names elements.
    assert names == ["time", "x[1]", "x[2]", "x[3]", "v[1]", "v[2]", "v[3]"]
    fmpy = simulate_fmu(masses, stop_time=0.5, step_size=0.01, output_interval=0.01, output=["x", "v"],
                        start_values={name: np.array(values) for name, values in MASSES.items()})
    assert fmpy["x"].shape == (51, 3) and len(rust) == 51
    np.testing.assert_allclose(rust[:, 1:4], fmpy["x"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rust[:, 4:7], fmpy["v"], rtol=0, atol=1e-14)
    # Each element as its own oscillator's recurrence, from the values set as a whole array.
    for i in range(3):
        expected = euler(MASSES["k"][i], MASSES["substeps"][i], MASSES["damped"][i], 0.01, 50)
        assert np.array_equal(rust[:, [1 + i, 4 + i]], expected), i


def test_the_host_refuses_an_array_of_the_wrong_length_before_the_fmu_sees_it(simulate, masses):
    p = run(simulate, masses, "--set", "k=1 4", env=python_host_env(), check=False)
    assert p.returncode == 1
    assert ("simulate: fmi3SetFloat64: 1 value reference stands for 3 values (an array's reference for "
            "each of its elements), but 2 values were given") in p.stderr, p.stderr


def test_the_simulate_example_ends_with_its_own_exit_code_when_the_fmus_library_would_crash_at_exit(
        simulate, limiter_aborting_at_exit):
    """tests/c/abort_at_exit.c aborts at process exit, as pythonfmu3's Masses.fmu above does now
    and then: the example ends its process without the loaded libraries' finalizers."""
    p = run(simulate, limiter_aborting_at_exit, "--set", "u=1", "--step", "0.125", check=False)
    assert p.returncode == 0, (p.returncode, p.stderr)
    assert table(p.stdout)[1][-1].tolist() == [1.0, 1.0], p.stdout


@pytest.mark.parametrize("fmi_version", ["2.0", "3.0"])
def test_fmpys_container_runs_as_fmpy_runs_it(simulate, corner, body, tmp_path, fmi_version):
    step = 1e-3
    fmu = container(corner, body, tmp_path, step, setting=11, fmi_version=fmi_version)
    with zipfile.ZipFile(fmu) as z:
        assert f'fmiVersion="{fmi_version}"' in z.read("modelDescription.xml").decode()
    outputs = ["heave.z", "pitch.angle", "fl.hub.z", "rr.tyre.force"]
    args = ["--stop", "0.3", "--step", str(step), "--set", "fl.road.z=0.02", "--set", "rl.road.z=0.01"]
    p = run(simulate, fmu, *args, *[a for o in outputs for a in ("--output", o)])
    names, rust = table(p.stdout)
    assert names == ["time", *outputs]
    fmpy = simulate_fmu(fmu, stop_time=0.3, step_size=step, output_interval=step,
                        start_values={"fl.road.z": 0.02, "rl.road.z": 0.01}, output=outputs)
    assert len(fmpy) == len(rust) == 301
    for i, name in enumerate(outputs):
        assert np.array_equal(rust[:, 1 + i], fmpy[name]), name
    assert rust[-1, 1] > 1e-3, "the body rose on the raised road"

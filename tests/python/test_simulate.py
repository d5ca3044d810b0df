"""`cargo fmu simulate` (cargo-fmu/src/simulate.rs over fmu_host::simulation), installed as an author
installs it and run as a user runs it, against fmpy's simulate_fmu on the same FMUs: every type of
FMI 3.0 (tests/c/every_type3.c), Model Exchange integrated by the host against fmpy's CVode, input
tables (ramps, steps, held values; a jump between output points a communication point of its
own, tests/c/limiter2.c), clocks (tests/c/clocks3.c), FMUs that end the run with Discard (with and
without FMI 2.0's fmi2Terminated, tests/c/limiter2.c), NaN, Error, Fatal or a request to terminate
(tests/c/unruly3.c), an array sized by a structural parameter set in Configuration Mode
(tests/c/sized3.c), Scheduled Execution (tests/c/scheduled3.c), the plot, and the refusals."""
import csv
import io
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import FMU_DIR
from test_fmu_host import MASS_SETS, MASSES, python_host_env


# What a host other than Python needs to load pythonfmu's FMUs, on top of cargo fmu's PATH.
PYTHON_HOST = {k: v for k, v in python_host_env().items() if k in ("LD_PRELOAD", "PYTHONPATH")}


def simulate(env, fmu, *args, check=True, extra_env=None):
    run_env = dict(env, **(extra_env or {}))
    p = subprocess.run(["cargo", "fmu", "simulate", str(fmu), *args], capture_output=True,
                       text=True, env=run_env)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def columns(stdout):
    """The CSV as {name: [text, ...]}."""
    rows = list(csv.reader(io.StringIO(stdout)))
    return {name: [row[k] for row in rows[1:]] for k, name in enumerate(rows[0])}


def numbers(stdout):
    return {name: np.array([float(x) for x in values]) for name, values in columns(stdout).items()}


def path(name, standard):
    return str(FMU_DIR / name if standard == "fmi2" else FMU_DIR / "fmi3" / name)


EXTREMES = {
    "Float32": [np.finfo(np.float32).tiny, np.finfo(np.float32).max],
    "Float64": [-1e308, 5e-324],
    "Int8": [-128, 127], "UInt8": [0, 255], "Int16": [-32768, 32767], "UInt16": [0, 65535],
    "Int32": [-2**31, 2**31 - 1], "UInt32": [0, 2**32 - 1],
    "Int64": [-2**63, 2**63 - 1], "UInt64": [0, 2**64 - 1],
    "Boolean": [False, True],
}


@pytest.mark.parametrize("k", [0, 1])
def test_every_type_of_fmi3_is_set_and_recorded_as_fmpy_does(cargo_fmu, every_type, k):
    sets = [a for t, v in EXTREMES.items()
            for a in ("--set", f"{t}_input={str(v[k]).lower() if t == 'Boolean' else str(v[k])}")]
    blob = ["00ff10", "c0ffee"][k]
    p = simulate(cargo_fmu, every_type, "--stop", "1", "--output-interval", "0.5", *sets,
                 "--set", f"Binary_input={blob}")
    ours = columns(p.stdout)
    # Every output, in the description's order, each column of its own type.
    assert list(ours) == ["time"] + [f"{t}_output" for t in EXTREMES] + ["Binary_output"], list(ours)
    assert ours["time"] == ["0.0", "0.5", "1.0"]
    assert ours["Binary_output"] == [blob] * 3
    fmpy = simulate_fmu(every_type, start_values={f"{t}_input": v[k] for t, v in EXTREMES.items()},
                        stop_time=1.0, output_interval=0.5)
    for t, values in EXTREMES.items():
        # fmpy reads back what it set (tests/tests/every_type.rs checks fmu-host the same way) ...
        column = fmpy[f"{t}_output"]
        assert all(column == values[k]), (t, column)
        text = ours[f"{t}_output"]
        if t == "Boolean":
            got = [x == "1" for x in text]
        elif t.startswith("Float"):
            got = [np.float32(x) if t == "Float32" else float(x) for x in text]
        else:
            got = [int(x) for x in text]  # every integer exact, UInt64's top bit and Int64's sign too
        # ... and cargo fmu simulate records the same.
        assert got == list(column), (t, text, column)


def test_an_input_table_of_every_numeric_type_reaches_the_fmu_as_fmpys_does(cargo_fmu, every_type, tmp_path):
    rows = [(0.0, 0.5, -3, 7, True), (0.4, 1.5, -3, 7, True), (0.4, 2.5, 100, 2**64 - 2, False),
            (1.0, 4.0, 127, 2**64 - 1, True)]
    table = tmp_path / "in.csv"
    table.write_text("time,Float32_input,Int8_input,UInt64_input,Boolean_input\n"
                     + "".join(f"{t},{f},{i},{u},{int(b)}\n" for t, f, i, u, b in rows))
    p = simulate(cargo_fmu, every_type, "--stop", "1", "--output-interval", "0.1", "--input", str(table))
    ours = columns(p.stdout)
    signals = np.array(rows, dtype=[("time", np.float64), ("Float32_input", np.float32),
                                    ("Int8_input", np.int8), ("UInt64_input", np.uint64),
                                    ("Boolean_input", np.bool_)])
    fmpy = simulate_fmu(every_type, stop_time=1.0, output_interval=0.1, input=signals)
    assert len(ours["time"]) == len(fmpy) == 11
    # Float32 linear between rows (a step at 0.4), the others held; both hosts set them at the
    # start of each step, so the outputs are the inputs at the step's start.
    assert np.allclose([np.float32(x) for x in ours["Float32_output"]], fmpy["Float32_output"], rtol=1e-6)
    assert [int(x) for x in ours["Int8_output"]] == list(fmpy["Int8_output"])
    assert [int(x) for x in ours["UInt64_output"]] == [int(x) for x in fmpy["UInt64_output"]]
    assert [x == "1" for x in ours["Boolean_output"]] == list(fmpy["Boolean_output"])
    # The table's own values, independently of either host: linear 0.5 -> 1.5 over [0, 0.4],
    # the output at 0.2 the input set at the step's start, 0.1.
    assert np.float32(ours["Float32_output"][2]) == pytest.approx(0.5 + 0.1 / 0.4, rel=1e-6)


ME_CASES = [("BouncingBall.fmu", 3.0, 0.05, ["h", "v"]), ("VanDerPol.fmu", 20.0, 0.1, ["x0", "x1"]),
            ("Dahlquist.fmu", 10.0, 0.1, ["x"]), ("Room.fmu", 6000.0, 10.0, ["T", "heater"])]


def on_grid(result, times):
    """fmpy's rows at the output points: at an event fmpy records a row before and one after it,
    the last row of each time is the one after."""
    rows = []
    for t in times:
        i = np.flatnonzero(np.isclose(result["time"], t, rtol=0, atol=1e-9))
        assert len(i), t
        rows.append(result[i[-1]])
    return np.array(rows, dtype=result.dtype)


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
@pytest.mark.parametrize("name,stop,interval,outputs", ME_CASES)
def test_model_exchange_integrated_by_the_host_matches_fmpys_cvode(cargo_fmu, standard, name, stop, interval,
                                                                  outputs):
    fmu = path(name, standard)
    p = simulate(cargo_fmu, fmu, "--interface", "me", "--stop", str(stop), "--output-interval",
                 str(interval), "--tolerance", "1e-9")
    ours = numbers(p.stdout)
    assert "in Model Exchange:" in p.stderr, p.stderr
    fmpy = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=stop, output_interval=interval,
                        relative_tolerance=1e-9, output=outputs)
    assert np.allclose(ours["time"], np.arange(len(ours["time"])) * interval, rtol=0, atol=1e-9)
    theirs = on_grid(fmpy, ours["time"])
    for o in outputs:
        scale = max(1.0, float(np.max(np.abs(theirs[o]))))
        error = np.max(np.abs(ours[o] - theirs[o]))
        assert error < 1e-5 * scale, (o, error, np.argmax(np.abs(ours[o] - theirs[o])))


def test_the_bouncing_balls_state_events_fall_where_its_closed_form_puts_them(cargo_fmu):
    """Free fall from 1 m at g = -9.81, each bounce leaving at e = 0.7 of the speed: the n-th
    impact at t1 (1 + 2 e + ... + 2 e^(n-1)), t1 = sqrt(2 / 9.81), in a run that records at each
    millisecond; the host's events land there to the solver's tolerance."""
    p = simulate(cargo_fmu, path("BouncingBall.fmu", "fmi2"), "--interface", "me", "--stop", "2",
                 "--output-interval", "0.001", "--tolerance", "1e-10")
    ours = numbers(p.stdout)
    t1 = (2 / 9.81) ** 0.5
    impacts = [t1 * (1 + 2 * sum(0.7 ** j for j in range(1, n))) for n in range(1, 5)]
    v = ours["v"]
    rises = ours["time"][1:][(v[:-1] < 0) & (v[1:] > 0)]
    assert len(rises) >= 4, rises
    for expected, row_after in zip(impacts, rises):
        assert expected < row_after <= expected + 0.001 + 1e-9, (expected, row_after)
    # Between impacts the ball is in free fall: h at a row from the closed form of the first arc.
    t = ours["time"][ours["time"] < t1 - 1e-3]
    assert np.allclose(ours["h"][: len(t)], 1 - 9.81 / 2 * t ** 2, rtol=0, atol=1e-8)


FORCE = [(0.0, 0.0), (1.0, 2.0), (1.0, -1.0), (2.0, -1.0), (3.0, 1.0)]


def force_table(tmp_path):
    table = tmp_path / "force.csv"
    table.write_text("time,F\n" + "".join(f"{t},{f}\n" for t, f in FORCE))
    return table


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
def test_a_ramped_and_stepped_input_drives_the_oscillator_in_co_simulation_as_fmpys_does(
        cargo_fmu, tmp_path, standard):
    """Both hosts set the table's value at each communication point (after a step in the table
    there: fmpy's after_event) and hold it over the step."""
    fmu = path("DampedOscillator.fmu", standard)
    p = simulate(cargo_fmu, fmu, "--stop", "4", "--output-interval", "0.01", "--input", str(force_table(tmp_path)))
    ours = numbers(p.stdout)
    signals = np.array(FORCE, dtype=[("time", np.float64), ("F", np.float64)])
    fmpy = simulate_fmu(fmu, stop_time=4.0, output_interval=0.01, input=signals)
    assert len(fmpy) == len(ours["time"]) == 401
    for o in ("x", "v", "a"):
        assert np.max(np.abs(ours[o] - fmpy[o])) < 1e-9, o


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
def test_model_exchange_sees_the_input_ramp_within_each_step_and_the_step_as_an_event(
        cargo_fmu, tmp_path, standard):
    """In Model Exchange the host sets a continuous input at every evaluation of the derivatives
    (fmpy holds it over each output interval), so the run follows the ODE with the table's
    piecewise-linear force: m x'' + c x' + k x = F(t), integrated here by scipy piece by piece."""
    from fmpy import read_model_description
    from scipy.integrate import solve_ivp
    fmu = path("DampedOscillator.fmu", standard)
    starts = {v.name: float(v.start) for v in read_model_description(fmu).modelVariables
              if v.name in ("x", "v", "m", "c", "k")}
    m, c, k = starts["m"], starts["c"], starts["k"]
    p = simulate(cargo_fmu, fmu, "--interface", "me", "--stop", "4", "--output-interval", "0.01",
                 "--tolerance", "1e-10", "--input", str(force_table(tmp_path)))
    ours = numbers(p.stdout)
    assert "in Model Exchange" in p.stderr and " 0 events" not in p.stderr, p.stderr
    y, grid, reference = [starts["x"], starts["v"]], ours["time"], {}
    pieces = [(0.0, 1.0, 0.0, 2.0), (1.0, 2.0, -1.0, -1.0), (2.0, 3.0, -1.0, 1.0), (3.0, 4.0, 1.0, 1.0)]
    for t0, t1, f0, f1 in pieces:
        force = (lambda t, t0=t0, t1=t1, f0=f0, f1=f1: f0 + (f1 - f0) * (t - t0) / (t1 - t0))
        sol = solve_ivp(lambda t, s: [s[1], (force(t) - c * s[1] - k * s[0]) / m], (t0, t1), y,
                        method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
        for t in grid[(grid >= t0) & (grid <= t1)]:
            reference[round(t, 6)] = sol.sol(t)
        y = sol.y[:, -1]
    expected = np.array([reference[round(t, 6)] for t in grid])
    assert np.max(np.abs(ours["x"] - expected[:, 0])) < 1e-7
    assert np.max(np.abs(ours["v"] - expected[:, 1])) < 1e-7


def test_a_held_integer_input_steps_the_damper_at_an_input_event(cargo_fmu, tmp_path):
    """ZenerCorner's damper.setting is a discrete Integer input: held between rows, its change a
    time event of Model Exchange at which the host enters event mode, as the road's step at a
    repeated time is (fmpy does the same; the road is stepped, not ramped, because fmpy holds a
    continuous input over each output interval)."""
    table = tmp_path / "road.csv"
    rows = [(0, 0, 11), (0.25, 0, 11), (0.25, 0.01, 11), (0.5, 0.01, 0), (1, 0.01, 0)]
    table.write_text("time,road.z,damper.setting\n" + "".join(f"{t},{z},{s}\n" for t, z, s in rows))
    fmu = path("ZenerCorner.fmu", "fmi2")
    outputs = ["tyre.force", "mount.force"]
    p = simulate(cargo_fmu, fmu, "--interface", "me", "--stop", "1", "--output-interval", "0.001",
                 "--tolerance", "1e-9", "--input", str(table), *[a for o in outputs for a in ("--output", o)])
    ours = numbers(p.stdout)
    assert "events" in p.stderr and " 0 events" not in p.stderr, p.stderr
    signals = np.array(rows, dtype=[("time", np.float64), ("road.z", np.float64), ("damper.setting", np.int32)])
    fmpy = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=1.0, output_interval=0.001,
                        relative_tolerance=1e-8, input=signals, output=outputs)
    theirs = on_grid(fmpy, ours["time"])
    for o in outputs:
        scale = max(1.0, float(np.max(np.abs(theirs[o]))))
        assert np.max(np.abs(ours[o] - theirs[o])) < 1e-5 * scale, o


def test_an_fmus_discard_ends_the_run_cleanly_with_its_message(cargo_fmu, pythonfmu_oscillator):
    """pythonfmu's Oscillator refuses a step with Discard where k < 0."""
    oscillator = pythonfmu_oscillator
    p = simulate(cargo_fmu, oscillator, "--set", "k=-1", "--log", extra_env=PYTHON_HOST)
    rows = columns(p.stdout)
    assert rows["time"] == ["0.0"], rows
    assert "Oscillator ended at t = 0: the step from t = 0: fmi2DoStep returned Discard" in p.stderr, p.stderr
    p = simulate(cargo_fmu, oscillator, "--interface", "me", extra_env=PYTHON_HOST, check=False)
    assert p.returncode == 1 and "Oscillator has no Model Exchange interface" in p.stderr, p.stderr


# u of tests/c/limiter2.c: held values that jump between the output points (0.25, and 0.55 by a
# repeated time) and on one (0.8).
HELD_U = [(0.0, 1.0), (0.25, 2.0), (0.55, 2.0), (0.55, -1.0), (0.8, 0.5), (1.0, 0.5)]


def held_u_integral(t):
    """The closed form of y = the integral of HELD_U's u from 0."""
    return np.where(t < 0.25, t, np.where(t < 0.55, 0.25 + 2 * (t - 0.25),
                    np.where(t < 0.8, 0.85 - (t - 0.55), 0.6 + 0.5 * (t - 0.8))))


def test_a_jump_of_a_held_input_between_output_points_is_a_communication_point_as_fmpy_makes_it(
        cargo_fmu, limiter, tmp_path):
    """An FMU that takes steps of any size gets a communication point (and a row) where a held
    input jumps: the integral of the table is exact, as its closed form and fmpy have it."""
    table = tmp_path / "u.csv"
    table.write_text("time,u\n" + "".join(f"{t},{u}\n" for t, u in HELD_U))
    ours = numbers(simulate(cargo_fmu, limiter, "--input", str(table)).stdout)
    expected_times = sorted({round(0.1 * k, 10) for k in range(11)} | {0.25, 0.55})
    assert np.allclose(ours["time"], expected_times, rtol=0, atol=1e-12), ours["time"]
    assert np.max(np.abs(ours["y"] - held_u_integral(ours["time"]))) < 1e-12
    signals = np.array(HELD_U, dtype=[("time", np.float64), ("u", np.float64)])
    fmpy = simulate_fmu(limiter, input=signals, output=["y"])
    assert np.array_equal(fmpy["time"], ours["time"]), fmpy["time"]
    assert np.max(np.abs(fmpy["y"] - ours["y"])) < 1e-15


def test_an_fmi2_discard_with_fmi2terminated_ends_the_run_at_the_last_successful_time(cargo_fmu, limiter):
    """FMI 2.0's request to stop inside a step: Discard, fmi2Terminated true, and the values at
    fmi2LastSuccessfulTime, a row of their own, as fmpy records them."""
    p = simulate(cargo_fmu, limiter, "--set", "u=1", "--set", "limit=0.33")
    ours = numbers(p.stdout)
    assert np.allclose(ours["time"], [0, 0.1, 0.2, 0.3, 0.33], rtol=0, atol=1e-12), ours["time"]
    assert np.max(np.abs(ours["y"] - ours["time"])) < 1e-12 and ours["y"][-1] == 0.33
    assert ("Limiter ended at t = 0.33: the step from t = 0.30000000000000004: fmi2DoStep returned "
            "Discard (the FMU logged nothing), and fmi2Terminated is true") in p.stderr, p.stderr
    fmpy = simulate_fmu(limiter, start_values={"u": 1, "limit": 0.33}, output=["y"])
    assert np.array_equal(fmpy["time"], ours["time"]) and np.array_equal(fmpy["y"], ours["y"]), fmpy
    # A Discard without fmi2Terminated refuses the step only: the run ends before it.
    p = simulate(cargo_fmu, limiter, "--set", "u=1", "--set", "limit=0.33", "--set", "refuse=1")
    assert np.allclose(numbers(p.stdout)["time"], [0, 0.1, 0.2, 0.3], rtol=0, atol=1e-12), p.stdout
    assert ("Limiter ended at t = 0.30000000000000004: the step from t = 0.30000000000000004: "
            "fmi2DoStep returned Discard (the FMU logged nothing)\n") in p.stderr, p.stderr


def test_a_run_ends_with_its_own_exit_code_when_the_fmus_library_would_crash_the_process_at_exit(
        cargo_fmu, limiter_aborting_at_exit):
    """The library of this FMU aborts in its finalizer when the process exits, as pythonfmu3's
    do now and then; cargo fmu ends the process without running it, after writing every row."""
    p = simulate(cargo_fmu, limiter_aborting_at_exit, "--set", "u=1", check=False)
    assert p.returncode == 0, (p.returncode, p.stderr)
    assert np.allclose(numbers(p.stdout)["y"], np.linspace(0, 1, 11), rtol=0, atol=1e-12), p.stdout
    p = simulate(cargo_fmu, limiter_aborting_at_exit, "--set", "nothing=1", check=False)
    assert p.returncode == 1 and "nothing" in p.stderr, (p.returncode, p.stderr)


@pytest.mark.parametrize("n", [1, 3, 8])
def test_a_structural_parameter_set_in_configuration_mode_sizes_its_array(cargo_fmu, sized, n):
    """tests/c/sized3.c: y[i] = i t, its n elements a column each; the FMU takes n only in
    Configuration Mode (3, the start, also when set)."""
    ours = numbers(simulate(cargo_fmu, sized, "--set", f"n={n}").stdout)
    assert list(ours) == ["time"] + [f"y[{i}]" for i in range(1, n + 1)] + ["dot"], list(ours)
    assert np.array_equal(ours["time"], [0, 0.25, 0.5, 0.75, 1.0])
    for i in range(1, n + 1):
        assert np.array_equal(ours[f"y[{i}]"], i * ours["time"]), i


def test_an_array_input_from_the_table_is_interpolated_element_by_element_as_fmpy_sets_it(
        cargo_fmu, sized, tmp_path):
    """fmpy's input format for an array: its elements space-separated in one cell. u of
    tests/c/sized3.c from (1 2 3) at 0 to (3 2 1) at 1, linearly: dot = sum of i u[i] = 14 - 4 t
    at the time the input was set, the start of the step before each row (Co-Simulation); with
    n = 2 the table must give two values a row."""
    from fmpy.util import read_csv
    table = tmp_path / "u.csv"
    table.write_text('"time","u"\n0,1 2 3\n1,3 2 1\n')
    ours = numbers(simulate(cargo_fmu, sized, "--input", str(table), "--output", "dot").stdout)
    set_at = np.concatenate([[0.0], ours["time"][:-1]])
    assert np.max(np.abs(ours["dot"] - (14 - 4 * set_at))) < 1e-12, ours
    fmpy = simulate_fmu(sized, input=read_csv(table), output=["dot"])
    assert np.array_equal(fmpy["time"], ours["time"]) and np.max(np.abs(fmpy["dot"] - ours["dot"])) < 1e-12, fmpy
    p = simulate(cargo_fmu, sized, "--input", str(table), "--set", "n=2", check=False)
    assert p.returncode == 1 and "input u: the table gives 3 values a row, the variable has 2" in p.stderr, p.stderr
    table.write_text("time,u\n0,1 2 3\n1,3 2\n")
    p = simulate(cargo_fmu, sized, "--input", str(table), check=False)
    assert p.returncode == 1 and "line 3 of the input file: u has 2 values, 3 in the first row" in p.stderr, p.stderr


def test_a_structural_parameter_the_fmu_refuses_fails_the_run_with_its_message(cargo_fmu, sized):
    p = simulate(cargo_fmu, sized, "--set", "n=9", check=False)
    assert p.returncode == 1 and "fmi3SetUInt64: n = 9 is not 1 to 8" in p.stderr, p.stderr
    # Unset, n is its start: three columns, as fmpy (which has no Configuration Mode) records them.
    ours = numbers(simulate(cargo_fmu, sized).stdout)
    fmpy = simulate_fmu(sized, output=["y"])
    assert np.array_equal(fmpy["y"], np.stack([ours[f"y[{i}]"] for i in (1, 2, 3)], axis=1))


def partition_schedule(stop):
    """tests/c/scheduled3.c's ticks by its own rules: (time, priority, clock) in activation order."""
    fast = [0.05 + 0.1 * k for k in range(int(stop / 0.1) + 1) if 0.05 + 0.1 * k <= stop + 1e-12]
    slow = [0.25 * k for k in range(int(stop / 0.25) + 1)]
    later = [fast[k] + 0.02 for k in range(3, len(fast), 4) if fast[k] + 0.02 <= stop + 1e-12]
    ticks = [(t, 0, "fast") for t in fast] + [(t, 1, "slow") for t in slow] + [(t, 2, "later") for t in later]
    return sorted(ticks, key=lambda x: (round(x[0], 9), x[1]))


def test_scheduled_execution_activates_each_partition_at_its_clocks_ticks_in_priority_order(
        cargo_fmu, partitions, tmp_path):
    """Scheduled Execution of tests/c/scheduled3.c: the constant clock at the description's
    interval and shift, the fixed one at the FMU's, the countdown one where the FMU sets it (a
    clock update), the output clock's ticks listed; two clocks that tick together (0.25, 0.75 s)
    activated by priority; a held input set before each activation. Checked against the
    schedule's closed form and against fmpy's FMU3ScheduledExecution driven by that schedule."""
    table = tmp_path / "u.csv"
    table.write_text("time,u\n0,1\n0.4,1\n0.4,3\n1,3\n")
    p = simulate(cargo_fmu, partitions, "--input", str(table))
    ours = numbers(p.stdout)
    times = np.arange(11) * 0.1
    assert np.allclose(ours["time"], times, rtol=0, atol=1e-12), ours["time"]
    schedule = partition_schedule(1.0)
    u = lambda t: 1.0 if t < 0.4 - 1e-12 else 3.0
    for n, t_out in enumerate(ours["time"]):
        due = [(t, c) for t, _, c in schedule if t <= t_out + 1e-12]
        count = lambda name: sum(1 for _, c in due if c == name)
        assert ours["fast_ticks"][n] == count("fast") and ours["slow_ticks"][n] == count("slow"), n
        assert ours["later_ticks"][n] == count("later"), n
        assert ours["sum"][n] == pytest.approx(sum(u(t) for t, c in due if c == "fast"), abs=1e-12)
        seen = [sum(1 for s, d in due if d == "fast" and s <= t + 1e-9) for t, c in due if c == "slow"]
        assert ours["fast_seen"][n] == seen[-1], (n, seen)
    later = [t for t, _, c in schedule if c == "later"]
    assert f"output clock done ticked {len(later)} times: " in p.stderr, p.stderr
    listed = p.stderr.split("ticked 2 times: ")[1].split("\n")[0].split(", ")
    assert np.allclose([float(x) for x in listed], later, rtol=0, atol=1e-12), listed

    # fmpy as the host, activating the same schedule through its low-level class.
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3ScheduledExecution
    md = read_model_description(partitions)
    fmu = FMU3ScheduledExecution(guid=md.guid, unzipDirectory=extract(partitions),
                                 modelIdentifier=md.scheduledExecution.modelIdentifier, instanceName="fmpy")
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0, stopTime=1.0)
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = ["fast_ticks", "slow_ticks", "later_ticks", "fast_seen"]
    k = 0
    for n, t_out in enumerate(times):
        while k < len(schedule) and schedule[k][0] <= t_out + 1e-12:
            t, _, clock = schedule[k]
            fmu.setFloat64([vr["u"]], [u(t)])
            fmu.activateModelPartition(vr[clock], t)
            k += 1
        theirs = fmu.getInt32([vr[o] for o in outputs])
        assert list(theirs) == [ours[o][n] for o in outputs], (n, theirs)
        assert fmu.getFloat64([vr["sum"]])[0] == pytest.approx(ours["sum"][n], abs=1e-12)
    fmu.terminate()
    fmu.freeInstance()


def test_an_unknown_reference_in_the_description_is_a_warning_and_the_run_goes_on(cargo_fmu, sized, tmp_path):
    """tests/c/sized3.c's archive with its ModelStructure naming a value reference no variable
    has: fmpy refuses the FMU; the run goes on with the variables there are and says what is
    wrong."""
    import zipfile
    from fmpy.validation import validate_fmu
    broken = tmp_path / "Sized.fmu"
    with zipfile.ZipFile(sized) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'<Output valueReference="4"/>', b'<Output valueReference="99"/>')
            dst.writestr(item, data)
    assert validate_fmu(str(broken)), "fmpy finds it invalid"
    p = simulate(cargo_fmu, broken, "--output", "y")
    assert numbers(p.stdout)["y[3]"][-1] == 3.0, p.stdout
    assert ("warning: " + str(broken) + ": the model description breaks a rule of its standard (the run "
            "went on): Output valueReference 99 names no variable") in p.stderr, p.stderr


def test_an_fmus_error_fails_the_run_naming_the_call_and_what_the_fmu_logged(cargo_fmu):
    p = simulate(cargo_fmu, path("ExactOscillator.fmu", "fmi2"), "--set", "k=-1", check=False)
    assert p.returncode == 1, p.stderr
    assert ("ExactOscillator.fmu: fmi2SetReal returned Error\n  [Error] logStatusError: fmi2SetReal: "
            "'k' = -1 is outside its range (0, inf)") in p.stderr, p.stderr


@pytest.mark.parametrize("args,message", [
    (["--set", "h=high"], 'start value h=high: "high" is not a value of its type (a Real)'),
    (["--set", "nothing=1"], 'the model has no variable named "nothing"'),
    (["--output", "nothing"], 'the model has no variable named "nothing"'),
    (["--stop", "-1"], "the run from 0 to -1: the stop time must be finite and after the start"),
    (["--output-interval", "0"], "the output interval 0 must be a positive number"),
    (["--tolerance", "x"], '--tolerance "x" is not a number'),
    (["--interface", "hybrid"],
     '--interface "hybrid": cs (Co-Simulation), me (Model Exchange) or se (Scheduled Execution)'),
    (["--frobnicate"], "unknown option '--frobnicate'"),
])
def test_a_wrong_request_is_refused_naming_the_value_and_the_rule(cargo_fmu, args, message):
    p = simulate(cargo_fmu, path("BouncingBall.fmu", "fmi2"), *args, check=False)
    assert p.returncode == 1 and message in p.stderr, p.stderr


def test_an_input_that_is_no_value_of_its_variable_is_refused_before_the_run(cargo_fmu, tmp_path):
    table = tmp_path / "bad.csv"
    table.write_text("time,damper.setting\n0,11\n1,2.5\n")
    p = simulate(cargo_fmu, path("ZenerCorner.fmu", "fmi2"), "--input", str(table), check=False)
    assert p.returncode == 1 and "input damper.setting: 2.5 (row 2 of the table) is no Integer" in p.stderr, p.stderr
    table.write_text("time,m_u\n0,30\n")
    p = simulate(cargo_fmu, path("ZenerCorner.fmu", "fmi2"), "--input", str(table), check=False)
    assert p.returncode == 1 and "input m_u: the variable's causality is parameter, not input" in p.stderr, p.stderr
    p = simulate(cargo_fmu, tmp_path / "none.fmu", check=False)
    assert p.returncode == 1 and "none.fmu" in p.stderr, p.stderr


def test_the_books_command_runs_as_written_and_the_ball_falls_as_its_closed_form_says(cargo_fmu):
    import re
    import shlex
    from author import ROOT
    import docs
    command = re.search(r"^cargo fmu simulate target/fmu/BouncingBall\.fmu .*$",
                        docs.section("cargo fmu simulate target/fmu/BouncingBall.fmu "), re.M).group(0)
    p = subprocess.run(shlex.split(command), capture_output=True, text=True, env=cargo_fmu, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    ours = numbers(p.stdout)
    assert len(ours["time"]) == 21
    # Before the first impact at sqrt(2 / 9.81) = 0.4515 s: h = 1 - 9.81 t^2 / 2, v = -9.81 t.
    before = ours["time"] < 0.45
    t = ours["time"][before]
    assert np.allclose(ours["h"][before], 1 - 9.81 / 2 * t ** 2, rtol=0, atol=1e-8)
    assert np.allclose(ours["v"][before], -9.81 * t, rtol=0, atol=1e-8)
    # After it, rising at 0.7 of the impact speed: at 0.5 s, v = 0.7 sqrt(2 9.81) - 9.81 (0.5 - t1).
    t1 = (2 / 9.81) ** 0.5
    assert ours["v"][5] == pytest.approx(0.7 * 9.81 * t1 - 9.81 * (0.5 - t1), abs=1e-7)


def test_the_plot_draws_each_output_in_its_panel_and_is_the_same_bytes_every_time(cargo_fmu, tmp_path):
    from PIL import Image
    pictures = []
    for k in range(2):
        picture = tmp_path / f"ball{k}.png"
        simulate(cargo_fmu, path("BouncingBall.fmu", "fmi3"), "--interface", "me", "--stop", "3",
                 "--output-interval", "0.01", "--plot", str(picture))
        pictures.append(picture.read_bytes())
    assert pictures[0] == pictures[1]
    image = Image.open(tmp_path / "ball0.png").convert("RGB")
    assert image.size == (960, 2 * 170)  # a panel per output: h and v
    pixels = np.array(image)
    blue = (pixels[:, :, 2] > 200) & (pixels[:, :, 0] < 60) & (pixels[:, :, 1] < 60)
    rows = np.flatnonzero(blue.any(axis=1))
    assert rows.min() < 170 < rows.max(), "a curve in each panel"
    # In h's panel the curve is highest at the start (h = 1) and lowest at the first impact.
    columns = np.flatnonzero(blue[:170].any(axis=0))
    top_at = lambda x: np.flatnonzero(blue[:170, x]).min()
    left, impact = columns.min(), columns.min() + int(0.45 / 3 * (columns.max() - columns.min()))
    assert top_at(left + 1) < top_at(impact) - 60, (top_at(left + 1), top_at(impact))


@pytest.mark.parametrize("interface", ["me", "cs"])
@pytest.mark.parametrize("period", [0.1, 0.2, 0.0375])
def test_an_input_clock_ticks_where_the_fmu_schedules_it_and_its_output_clock_is_listed(
        cargo_fmu, ticker, period, interface):
    """tests/c/clocks3.c: the FMU tells the input clock tick's interval (its parameter period) and
    shift (offset, 0.05 s); the host activates tick at 0.05 + k period, the FMU counts the ticks
    and ticks its output clock third at every third of them: in Model Exchange, and in
    Co-Simulation with Event Mode, whose steps end at each tick (0.0375 s puts ticks between the
    output points). fmpy's simulate_fmu does not drive clocks, so the reference is the schedule's
    closed form."""
    p = simulate(cargo_fmu, ticker, "--set", f"period={period}", "--output-interval", "0.01",
                 "--interface", interface)
    ours = numbers(p.stdout)
    assert list(ours) == ["time", "count", "thirds"], list(ours)  # the clock third is no column
    t = ours["time"]
    assert len(t) == 101 and t[-1] == 1.0  # the default experiment: 1 s in steps of 0.01 s
    # Recorded after an event at an output point: a tick at 0.05 is counted at 0.05.
    expected = np.where(t >= 0.05 - 1e-12, np.floor((t - 0.05) / period + 1e-9) + 1, 0)
    assert np.array_equal(ours["count"], expected), (ours["count"], expected)
    assert np.array_equal(ours["thirds"], expected // 3)
    ticks = [0.05 + period * (3 * j - 1) for j in range(1, 40) if 0.05 + period * (3 * j - 1) <= 1.0 + 1e-12]
    line = next(l for l in p.stderr.splitlines() if "output clock third" in l)
    listed = [float(x) for x in line.split(": ")[-1].split(", ")]
    assert f"ticked {len(ticks)} times" in line and np.allclose(listed, ticks, rtol=0, atol=1e-12), line


@pytest.mark.parametrize("fault,message", [
    (1, "the FMU's derivatives at t = 0.5"),
    (2, "fmi3GetContinuousStateDerivatives returned Fatal\n  [Fatal] logStatusError: the model is beyond repair"),
    (3, "fmi3GetContinuousStateDerivatives returned Error\n  [Error] logStatusError: the derivative cannot be computed here"),
])
def test_an_fmu_that_gives_nan_fatal_or_error_fails_the_run_cleanly_with_what_it_said(cargo_fmu, unruly, fault,
                                                                                      message):
    """tests/c/unruly3.c: der(x) = -x until t = 0.5, then the fault. The run stops with the reason
    and exit status 1, no crash; after Fatal the host makes no further call, not even
    fmi3FreeInstance (the FMU aborts the process on any: a host that made one would die of
    SIGABRT here)."""
    p = simulate(cargo_fmu, unruly, "--set", f"fault={fault}", check=False)
    assert p.returncode == 1, (p.returncode, p.stderr)
    assert message in p.stderr, p.stderr
    assert p.stdout == "", p.stdout  # nothing half-written: the run failed


def test_an_fmu_that_asks_to_terminate_at_its_time_event_ends_the_run_there(cargo_fmu, unruly):
    p = simulate(cargo_fmu, unruly, "--set", "fault=4", "--tolerance", "1e-10")
    ours = numbers(p.stdout)
    # The rows up to the event at 0.5 (an output point: the default experiment steps 0.05 s).
    assert np.allclose(ours["time"], np.arange(11) * 0.05, rtol=0, atol=1e-12), ours["time"]
    assert np.allclose(ours["x"], np.exp(-ours["time"]), rtol=0, atol=1e-9)
    assert "Unruly ended at t = 0.5: the FMU asked to terminate in an event iteration at t = 0.5" in p.stderr, p.stderr


def test_a_pythonfmu3_fmus_array_outputs_are_a_column_per_element_as_fmpy_gives_them(cargo_fmu, masses):
    p = simulate(cargo_fmu, masses, "--stop", "0.5", "--output-interval", "0.01", *MASS_SETS,
                 extra_env=PYTHON_HOST)
    ours = numbers(p.stdout)
    assert list(ours)[:7] == ["time", "x[1]", "x[2]", "x[3]", "v[1]", "v[2]", "v[3]"], list(ours)
    fmpy = simulate_fmu(masses, stop_time=0.5, step_size=0.01, output_interval=0.01, output=["x", "v"],
                        start_values={name: np.array(values) for name, values in MASSES.items()})
    assert fmpy["x"].shape == (51, 3) and len(ours["time"]) == 51
    for i in range(3):
        assert np.array_equal(ours[f"x[{i + 1}]"], fmpy["x"][:, i]), i
        assert np.array_equal(ours[f"v[{i + 1}]"], fmpy["v"][:, i]), i


def test_the_solvers_absolute_tolerance_scales_with_the_states_nominal(cargo_fmu, unruly):
    """tests/c/unruly3.c with fault 0: x = scale exp(-t), its nominal `scale`. The host's absolute
    tolerance is the relative one times the nominal (as fmpy's CVode has it), so a state of 1e-8
    is integrated exactly as one of 1, scaled: the same relative errors (with an absolute
    tolerance of 1e-6 the error control would not see a state of 1e-8, and take steps of a whole
    output interval)."""
    relative = []
    for scale in (1.0, 1e-8):
        p = simulate(cargo_fmu, unruly, "--set", f"scale={scale}", "--stop", "10", "--output-interval", "1",
                     "--tolerance", "1e-6")
        ours = numbers(p.stdout)
        relative.append(ours["x"] / (scale * np.exp(-ours["time"])) - 1)
    assert np.allclose(relative[0], relative[1], rtol=0, atol=1e-12), relative
    # Where the state is well above the absolute tolerance (t <= 3), the relative one holds.
    assert np.max(np.abs(relative[1][:4])) < 1e-5, relative[1]

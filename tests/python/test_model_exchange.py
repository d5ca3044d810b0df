"""Model Exchange through fmpy: CVode integrating the FMU's derivatives, stopping at the damper map's
kinks through the event indicators, against the FMU's own exact Co-Simulation stepping (two
different algorithms over the same equations), and against the test's own scipy solution of the
linear model."""
import re

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import reference as ref

STOP = 0.5
DT = 1e-3
P = ref.TABLE_1


def road_step(height=0.01):
    return np.array([(0.0, height), (STOP, height)], dtype=[("time", np.float64), ("road.z", np.float64)])


def run(fmu, fmi_type, start_values, outputs=("hub.z", "damper.velocity")):
    kwargs = dict(relative_tolerance=1e-10) if fmi_type == "ModelExchange" else {}
    r = simulate_fmu(fmu, fmi_type=fmi_type, stop_time=STOP, output_interval=DT, input=road_step(),
                     start_values=start_values, output=list(outputs), **kwargs)
    # Model Exchange also records the event instants; keep one row per time, then the grid.
    t, first = np.unique(r["time"], return_index=True)
    grid = np.arange(0.0, STOP + DT / 2, DT)
    return grid, {n: np.interp(grid, t, r[n][first]) for n in outputs}, r


def test_both_interfaces_are_declared(zqc, oscillator):
    for path, states, indicators in [(zqc, ["hub.z", "hub.v", "mount.z", "body.z", "body.v"], 6),
                                     (oscillator, ["x", "v"], 0)]:
        md = read_model_description(path)
        assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
        assert md.modelExchange.providesDirectionalDerivative and md.coSimulation.providesDirectionalDerivative
        assert md.coSimulation.canInterpolateInputs and md.coSimulation.maxOutputDerivativeOrder >= 1
        assert [d.variable.derivative.name for d in md.derivatives] == states
        assert md.numberOfEventIndicators == indicators
        assert all(d.variable.name == f"der({d.variable.derivative.name})" for d in md.derivatives)


@pytest.mark.parametrize("use_map", [False, True])
@pytest.mark.parametrize("body_fixed", [False, True])
def test_model_exchange_matches_co_simulation(zqc, use_map, body_fixed):
    start = {"damper.use_map": use_map, "body_fixed": body_fixed}
    _, me, raw = run(zqc, "ModelExchange", start)
    _, cs, _ = run(zqc, "CoSimulation", start)
    assert np.max(np.abs(me["hub.z"] - cs["hub.z"])) < 1e-7
    if use_map:
        # The kinks were events: the damper velocity crossed zero and a knee on the way.
        v = cs["damper.velocity"]
        assert np.any(v > 0.12) and np.any(v < 0.0)
        assert len(raw) > len(cs["hub.z"]), "CVode stopped at the kinks (extra event rows)"


def test_model_exchange_matches_the_scipy_solution(zqc):
    grid, me, _ = run(zqc, "ModelExchange", {"body_fixed": False}, outputs=("hub.z",))
    exact = ref.step_response(ref.TABLE_1, False, grid)[:, 0]
    assert np.max(np.abs(me["hub.z"] - exact)) < 1e-7


def test_the_oscillator_in_model_exchange(oscillator):
    start = {"x0": 0.1, "c": 0.4, "k": 4.0, "m": 1.0}
    r = simulate_fmu(oscillator, fmi_type="ModelExchange", stop_time=5.0, output_interval=0.01,
                     relative_tolerance=1e-10, start_values=start, output=["x"])
    wd = np.sqrt(4.0 - 0.2 ** 2)
    exact = 0.1 * np.exp(-0.2 * r["time"]) * (np.cos(wd * r["time"]) + 0.2 / wd * np.sin(wd * r["time"]))
    assert np.max(np.abs(r["x"] - exact)) < 1e-8


# fmpy 0.3.32 sets the inputs only where CVode evaluates the event indicators (its root function)
# and at the output points, not in the right-hand side: between two of those evaluations the FMU
# sees the input held, so an input that varies in time lags by up to one solver step. CVode's error
# test sees that lag as an error it cannot reduce, and below 1e-7 it gives up ("mxstep steps
# taken"). The README recommends this tolerance for inputs that vary in time.
VARYING_RTOL = 1e-6
T_VARYING = 1.0


def varying_roads():
    t = np.arange(0.0, T_VARYING + DT / 2, DT)
    return t, {
        "ramp": 0.02 * t,
        "sine": 0.01 * np.sin(2 * np.pi * 5 * t),
        "class C road": ref.iso8608_road("C", 20.0, T_VARYING + DT, DT, seed=1)[:len(t)],
    }


def model_exchange_on(fmu, t, y, rtol, start_values, logger=None):
    signal = np.array(list(zip(t, y)), dtype=[("time", np.float64), ("road.z", np.float64)])
    r = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=t[-1], output_interval=DT, input=signal,
                     relative_tolerance=rtol, start_values=start_values, output=["hub.z"], logger=logger)
    times, first = np.unique(r["time"], return_index=True)
    return np.interp(t, times, r["hub.z"][first])


@pytest.mark.parametrize("use_map", [False, True])
@pytest.mark.parametrize("road", ["ramp", "sine", "class C road"])
def test_time_varying_inputs_at_the_recommended_tolerance(zqc, shipped_map, use_map, road):
    t, roads = varying_roads()
    y = roads[road]
    me = model_exchange_on(zqc, t, y, VARYING_RTOL, {"damper.use_map": use_map})
    # fmpy interpolates the samples linearly: the reference is the exact response to that road,
    # computed here from the equations (a matrix exponential; Radau with the map).
    if use_map:
        exact = ref.nonlinear_interpolated_response(P, False, shipped_map[11], t, y, rtol=1e-8)
    else:
        exact = ref.first_order_hold_response(P, False, t, y)[:, 0]
    error = np.max(np.abs(me - exact))
    # The lag of a held input, about one CVode step of a few 0.1 ms, costs at most a few 1e-3 of
    # the response here (worst seen 2.5e-3, the class C road with the map).
    assert error < 5e-3 * np.max(np.abs(exact)), (error, np.max(np.abs(exact)))


def test_tighter_tolerances_give_up_on_time_varying_inputs(zqc):
    # Why the README does not recommend 1e-10 there: with fmpy 0.3.32 CVode stops.
    t, roads = varying_roads()
    with pytest.raises(Exception, match="mxstep|CVode"):
        model_exchange_on(zqc, t[:101], roads["sine"][:101], 1e-10, {})


def setting_signal(changes):
    """road.z a 10 mm step at 0, damper.setting from `changes`: [(time, setting), ...]."""
    rows = [(0.0, 0.01, changes[0][1])]
    for k in range(1, len(changes)):
        t, s = changes[k]
        rows += [(t, 0.01, changes[k - 1][1]), (t, 0.01, s)]
    rows.append((STOP, 0.01, changes[-1][1]))
    return np.array(rows, dtype=[("time", np.float64), ("road.z", np.float64), ("damper.setting", np.int32)])


@pytest.mark.parametrize("changes", [[(0.0, 11)], [(0.0, 11), (0.2, 20), (0.35, 3)]],
                         ids=["constant", "changing"])
def test_damper_setting_in_fmpy_model_exchange_input(zqc, changes):
    signal = setting_signal(changes)
    logged = []
    logger = lambda env, name, status, category, message: logged.append((status, message.decode()))
    me = simulate_fmu(zqc, fmi_type="ModelExchange", stop_time=STOP, output_interval=DT, input=signal,
                      relative_tolerance=1e-8, start_values={"damper.use_map": True},
                      output=["hub.z", "damper.setting"], logger=logger)
    cs = simulate_fmu(zqc, stop_time=STOP, output_interval=DT, input=signal,
                      start_values={"damper.use_map": True}, output=["hub.z", "damper.setting"])
    times, first = np.unique(me["time"], return_index=True)
    hub = np.interp(cs["time"], times, me["hub.z"][first])
    # Each change took effect at its instant, as in Co-Simulation.
    assert np.max(np.abs(hub - cs["hub.z"])) < 1e-7
    for t, s in changes:
        after = me["damper.setting"][me["time"] > t + 1e-9][0]
        assert after == s, (t, s, after)
    # fmpy sets every input wherever CVode evaluates the event indicators. At the instant of a
    # change it sets the new value in event mode, then the one before in its root function: that
    # is what the setting had before the event there, no change. Where CVode evaluates past the
    # instant before the event (its step ended beyond it, by a rounding error of fmpy's time grid
    # at 0.35 here), fmpy sets the value after the change in continuous-time mode: not set, a
    # warning, and fmpy sets it again in event mode. Nothing is refused with an error.
    assert [m for status, m in logged if status > 1] == []
    for m in (m for status, m in logged if status == 1):
        assert re.fullmatch(r"fmi2SetInteger: 'damper.setting' \(Input, Discrete\) = \d+ not set in state "
                            r"ContinuousTimeMode at t = [0-9.e-]+ \(it stays \d+\): discrete inputs and "
                            r"tunable parameters change only in event mode \(fmi2EnterEventMode\); "
                            r"nothing of this call was set", m), m

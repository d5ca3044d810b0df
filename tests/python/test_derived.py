"""Dahlquist.fmu and VanDerPol.fmu, written with #[derive(FmuModel)] and stepped in Co-Simulation by
the built-in solver, through fmpy in both interfaces: against the closed form and against scipy's
DOP853 at a tolerance far tighter than the FMU's, both computed here."""
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

# (interface, options, bound): in Co-Simulation the built-in solver at its relative tolerance 1e-8
# per step (seen: 2e-10 after 100 steps); in Model Exchange fmpy's CVode at 1e-10 (seen: 1.3e-7).
INTERFACES = [("CoSimulation", {}, 1e-8), ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]


def test_the_derived_fmus_validate_and_are_named_as_the_reference_fmus(dahlquist, vanderpol, bouncingball):
    for path, names in [(dahlquist, ["x", "der(x)", "k"]), (vanderpol, ["x0", "der(x0)", "x1", "der(x1)", "mu"]),
                        (bouncingball, ["h", "der(h)", "v", "der(v)", "g", "e", "v_min"])]:
        assert validate_fmu(path) == []
        md = read_model_description(path)
        assert sorted(v.name for v in md.modelVariables) == sorted(names)
        assert all(v.unit for v in md.modelVariables if v.type == "Real")
        assert all(v.description for v in md.modelVariables)
        assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
        assert md.modelExchange is not None


@pytest.mark.parametrize("fmi_type,kwargs,bound", INTERFACES)
@pytest.mark.parametrize("k", [1.0, 3.5])
def test_dahlquist_decays_as_exp_minus_k_t(dahlquist, fmi_type, kwargs, bound, k):
    r = simulate_fmu(dahlquist, fmi_type=fmi_type, output_interval=0.1, start_values={"k": k}, **kwargs)
    assert r["time"][-1] == pytest.approx(10.0)
    assert np.max(np.abs(r["x"] - np.exp(-k * r["time"]))) < bound


def van_der_pol_reference(times, mu=1.0):
    f = lambda t, x: [x[1], mu * (1 - x[0] ** 2) * x[1] - x[0]]
    r = solve_ivp(f, (0.0, times[-1]), [2.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12,
                  dense_output=True)
    assert r.success
    return r.sol(times)


@pytest.mark.parametrize("fmi_type,kwargs,bound", INTERFACES)
@pytest.mark.parametrize("mu", [1.0, 2.5])
def test_van_der_pol_follows_its_limit_cycle(vanderpol, fmi_type, kwargs, bound, mu):
    r = simulate_fmu(vanderpol, fmi_type=fmi_type, output_interval=1e-2, start_values={"mu": mu}, **kwargs)
    assert r["time"][-1] == pytest.approx(20.0)
    x = van_der_pol_reference(r["time"], mu)
    # The limit cycle's fast phases amplify errors: ten times the Dahlquist bound.
    assert np.max(np.abs(r["x0"] - x[0])) < 10 * bound
    assert np.max(np.abs(r["x1"] - x[1])) < 10 * bound
    # On the limit cycle x0 swings between about -2 and 2.
    assert np.max(r["x0"][r["time"] > 10]) == pytest.approx(2.0, abs=0.05)


def test_a_serialized_state_of_a_derived_model_continues_bit_for_bit(vanderpol):
    md = read_model_description(vanderpol)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(vanderpol)
    try:
        def start():
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="VanDerPol")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            return fmu

        def run(fmu, t0, steps):
            for k in range(steps):
                fmu.doStep(t0 + k * 0.01, 0.01)
            return fmu.getReal([vr["x0"], vr["x1"]])

        a = start()
        run(a, 0.0, 100)
        saved = a.serializeFMUstate(a.getFMUstate())
        straight = run(a, 1.0, 100)
        b = start()
        b.setFMUstate(b.deSerializeFMUstate(saved))
        assert run(b, 1.0, 100) == straight
        for fmu in (a, b):
            fmu.terminate()
            fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def bounce_times(g=9.81, e=0.7, h0=1.0, v_min=0.1):
    """The instants the ball leaves the ground, in closed form: the first impact after sqrt(2 h0 / g),
    then flights of 2 v / g with v shrinking by e at each bounce, until a bounce leaves it below v_min."""
    times = [np.sqrt(2 * h0 / g)]
    v = g * times[0]
    while e * v >= v_min:
        v *= e
        times.append(times[-1] + 2 * v / g)
    return np.array(times)


def bounces_seen(r, g=9.81):
    """The bounce instants recovered from the samples: after a bounce the ball flies ballistically,
    so a sample (h, v) taken tau after it has h = v tau + g tau^2 / 2 (v the present velocity)."""
    out = []
    for i in range(1, len(r)):
        if r["v"][i] > r["v"][i - 1] + 1e-9 and r["v"][i] > 0:
            h, v = r["h"][i], r["v"][i]
            tau = (-v + np.sqrt(v * v + 2 * g * h)) / g
            out.append(r["time"][i] - tau)
    return np.array(out)


@pytest.mark.parametrize("fmi_type,kwargs", [(f, k) for f, k, _ in INTERFACES])
def test_the_bouncing_ball_bounces_at_the_right_times_and_comes_to_rest(bouncingball, fmi_type, kwargs):
    r = simulate_fmu(bouncingball, fmi_type=fmi_type, output_interval=1e-2, **kwargs)
    want = bounce_times()
    seen = bounces_seen(r)
    # Two bounces within one output interval show as the later one; all others are seen.
    assert len(seen) >= len(want) - 2, (seen, want)
    nearest = np.array([want[np.argmin(np.abs(want - t))] for t in seen])
    assert len(set(nearest)) == len(seen)
    # The built-in solver locates each crossing inside its step (seen: 2e-12 s), CVode through the
    # event indicator (seen: 7e-9 s).
    assert np.max(np.abs(seen - nearest)) < 1e-6
    # Between bounces the flight is the closed-form parabola.
    flying = (r["time"] > 0.6) & (r["time"] < 1.0)
    t = r["time"][flying] - want[0]
    v1 = 0.7 * 9.81 * want[0]
    assert np.max(np.abs(r["h"][flying] - (v1 * t - 9.81 / 2 * t * t))) < 1e-6
    # The last bounce left it slower than v_min: at rest on the ground.
    assert r["h"][-1] == 0.0 and r["v"][-1] == 0.0

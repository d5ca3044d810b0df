"""ZenerQuarterCar.fmu and ExactOscillator.fmu through fmpy, as an outside user would run them.
References come from reference.py (numpy/scipy from the equations), never from the project's code."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import reference as ref

P = ref.TABLE_1


def test_validate_fmu_finds_no_problem(zqc, oscillator):
    assert validate_fmu(zqc) == []
    assert validate_fmu(oscillator) == []


def test_model_description_contract(zqc):
    md = read_model_description(zqc)
    assert md.guid and md.coSimulation.modelIdentifier == "ZenerQuarterCar"
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    names = {v.name: v for v in md.modelVariables}
    for n in ["m_u", "m_s", "k_s", "k_t", "k_tm", "c_t", "c_tm", "body_fixed", "c_s", "road.z", "road.v",
              "hub.z", "hub.v", "hub.a", "body.z", "body.v", "body.a", "mount.z", "spring.compression",
              "damper.velocity", "damper.force", "mount.force", "tyre.force", "analysis.c_opt_closed_form",
              "analysis.c_opt_exact", "analysis.zeta_hub_max", "analysis.f_hub", "analysis.zeta_hub",
              "analysis.f_body", "analysis.zeta_body", "analysis.f_crossover", "analysis.T_crossover",
              "analysis.T_static"]:
        assert n in names, n
    assert names["c_s"].variability == "tunable" and names["k_s"].variability == "fixed"
    assert names["road.z"].causality == "input" and float(names["road.z"].start) == 0.0
    assert all(v.unit for v in md.modelVariables if v.type == "Real")
    e = md.defaultExperiment
    assert (float(e.startTime), float(e.stopTime), float(e.stepSize)) == (0.0, 2.0, 1e-3)


def step_input(stop, y0=0.01):
    return np.array([(0.0, y0, 0.0), (stop, y0, 0.0)],
                    dtype=[("time", np.float64), ("road.z", np.float64), ("road.v", np.float64)])


@pytest.mark.parametrize("body_fixed", [True, False])
@pytest.mark.parametrize("dt", [1e-4, 1e-3, 1e-2])
def test_step_response_matches_the_exact_solution(zqc, body_fixed, dt):
    stop = 2.0
    r = simulate_fmu(zqc, stop_time=stop, output_interval=dt, input=step_input(stop),
                     start_values={"body_fixed": body_fixed}, output=["hub.z", "body.z"])
    want = ref.step_response(P, body_fixed, r["time"])
    assert len(r) == round(stop / dt) + 1
    np.testing.assert_allclose(r["hub.z"], want[:, 0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(r["body.z"], want[:, 3], rtol=0, atol=1e-8)
    assert abs(r["hub.z"]).max() > 5e-3, "the test sees a real response"


def amplitude(t, y, f):
    """Amplitude of the f-Hz component of y by least squares (sine, cosine, offset)."""
    w = 2 * np.pi * f
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return np.hypot(a, b)


FREQUENCIES = np.geomspace(1.0, 50.0, 14)


def check_frequency_response(fmu, body_fixed, frequencies):
    """The amplitudes of hub and body over a sine road at each frequency, against the transfer
    functions of the linear model (reference.py), within 1 %."""
    dt = 2e-4
    settle, window = (1.5, 1.0) if body_fixed else (5.0, 2.0)
    stop = settle + window
    y0 = 0.005
    for f in frequencies:
        w = 2 * np.pi * f
        t = np.arange(0.0, stop + dt / 2, dt)
        road = np.zeros(len(t), dtype=[("time", np.float64), ("road.z", np.float64), ("road.v", np.float64)])
        road["time"], road["road.z"], road["road.v"] = t, y0 * np.sin(w * t), y0 * w * np.cos(w * t)
        r = simulate_fmu(fmu, stop_time=stop, output_interval=dt, input=road,
                         start_values={"body_fixed": body_fixed}, output=["hub.z", "body.z"])
        keep = r["time"] >= settle
        hub, body = ref.hub_body_transfer(P, body_fixed, w)
        got = amplitude(r["time"][keep], r["hub.z"][keep], f) / y0
        assert got == pytest.approx(abs(hub), rel=0.01), f"hub at {f:.2f} Hz"
        if not body_fixed:
            got = amplitude(r["time"][keep], r["body.z"][keep], f) / y0
            assert got == pytest.approx(abs(body), rel=0.01), f"body at {f:.2f} Hz"


@pytest.mark.parametrize("body_fixed", [True, False])
def test_frequency_response_matches_the_transfer_functions(zqc, body_fixed):
    check_frequency_response(zqc, body_fixed, FREQUENCIES)


def read_values(fmu, start_values, names):
    r = simulate_fmu(fmu, stop_time=1e-3, output_interval=1e-3, start_values=start_values, output=names)
    return {n: r[n][-1] for n in names}


@pytest.mark.parametrize("body_fixed", [True, False])
@pytest.mark.parametrize("c_s", [1500.0, 3000.0])
def test_analysis_values_equal_an_independent_computation(zqc, body_fixed, c_s):
    names = ["analysis.c_opt_closed_form", "analysis.c_opt_exact", "analysis.zeta_hub_max", "analysis.f_hub",
             "analysis.zeta_hub", "analysis.f_body", "analysis.zeta_body", "analysis.f_crossover",
             "analysis.T_crossover", "analysis.T_static"]
    got = read_values(zqc, {"body_fixed": body_fixed, "c_s": c_s}, names)
    p = dict(P, c_s=c_s)
    c_opt, zeta_max = ref.exact_optimum(p, body_fixed)
    hub, body = ref.modes(p, body_fixed)
    f_x, t_x = ref.cross_over(p)
    assert got["analysis.c_opt_closed_form"] == pytest.approx(ref.eq13_corrected(p), rel=1e-12)
    assert got["analysis.c_opt_exact"] == pytest.approx(c_opt, rel=1e-6)
    assert got["analysis.zeta_hub_max"] == pytest.approx(zeta_max, rel=1e-9)
    assert got["analysis.f_hub"] == pytest.approx(hub[0], rel=1e-9)
    assert got["analysis.zeta_hub"] == pytest.approx(hub[1], rel=1e-9)
    assert got["analysis.f_body"] == pytest.approx(body[0] if body else 0.0, rel=1e-9)
    assert got["analysis.zeta_body"] == pytest.approx(body[1] if body else 0.0, rel=1e-9)
    assert got["analysis.f_crossover"] == pytest.approx(f_x, rel=1e-9)
    assert got["analysis.T_crossover"] == pytest.approx(t_x, rel=1e-9)
    K = P["k_s"] + P["k_tm"]
    assert got["analysis.T_static"] == pytest.approx(1 / (1 + P["k_tm"] * P["k_s"] / (P["k_t"] * K)), rel=1e-12)


def slave(zqc, name):
    md = read_model_description(zqc)
    from fmpy import extract
    unzipdir = extract(zqc)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setReal([vr["road.z"]], [0.01])
    fmu.exitInitializationMode()
    return fmu, vr


def run(fmu, vr, start, n, h=1e-3):
    out = []
    for k in range(start, start + n):
        fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        out.append(fmu.getReal([vr["hub.z"], vr["body.z"], vr["mount.z"], vr["hub.v"]]))
    return np.array(out)


def test_fmu_state_and_serialization_continue_bit_identically(zqc):
    fmu, vr = slave(zqc, "state")
    run(fmu, vr, 0, 200)
    state = fmu.getFMUState()
    data = fmu.serializeFMUState(state)
    straight = run(fmu, vr, 200, 300)
    fmu.setFMUState(state)
    assert np.array_equal(run(fmu, vr, 200, 300), straight)
    restored = fmu.deSerializeFMUstate(data)
    fmu.setFMUState(restored)
    assert np.array_equal(run(fmu, vr, 200, 300), straight)
    fmu.freeFMUState(state)
    fmu.freeFMUState(restored)
    other, vr2 = slave(zqc, "other")
    other.setFMUState(other.deSerializeFMUstate(data))
    assert np.array_equal(run(other, vr2, 200, 300), straight)
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()


def test_oscillator_step_response(oscillator):
    m, c, k, force = 1.0, 0.4, 4.0, 2.0
    stop = 10.0
    inp = np.array([(0.0, force), (stop, force)], dtype=[("time", np.float64), ("F", np.float64)])
    r = simulate_fmu(oscillator, stop_time=stop, output_interval=0.01, input=inp, output=["x"])
    w = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = w * np.sqrt(1 - zeta**2)
    t = r["time"]
    want = force / k * (1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t)))
    np.testing.assert_allclose(r["x"], want, rtol=0, atol=1e-12)

"""Dahlquist.fmu, VanDerPol.fmu, BouncingBall.fmu and DampedOscillator.fmu, written with
#[derive(FmuModel)] and stepped in Co-Simulation by the built-in solver, through fmpy in both
interfaces: against the closed form and against scipy's DOP853 at a tolerance far tighter than the
FMU's, both computed here."""
import shutil
from ctypes import c_double

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from host import LoggingHost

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


@pytest.mark.parametrize("fixture,name,states,h", [("vanderpol", "VanDerPol", ["x0", "x1"], 0.01),
                                                   ("robertson", "Robertson", ["y1", "y2", "y3"], 0.04)])
def test_a_serialized_state_of_a_derived_model_continues_bit_for_bit(request, fixture, name, states, h):
    """Dormand-Prince carries its step size and derivative in the state, Radau IIA its whole
    integration (step, Jacobian, collocation polynomial): restored in another instance, in memory
    or from bytes, the run goes on as the first one does, to the bit."""
    path = request.getfixturevalue(fixture)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(path)
    try:
        def start():
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=name)
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            return fmu

        def run(fmu, t0, steps):
            for k in range(steps):
                fmu.doStep(t0 + k * h, h)
            return fmu.getReal([vr[s] for s in states])

        a = start()
        run(a, 0.0, 100)
        state = a.getFMUstate()
        saved = a.serializeFMUstate(state)
        straight = run(a, 100 * h, 100)
        b = start()
        b.setFMUstate(b.deSerializeFMUstate(saved))
        assert run(b, 100 * h, 100) == straight
        # The state in memory, set back into the first instance.
        a.setFMUstate(state)
        assert run(a, 100 * h, 100) == straight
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
    # event indicator (seen: 5e-9 s).
    assert np.max(np.abs(seen - nearest)) < 1e-6
    # Between bounces the flight is the closed-form parabola.
    flying = (r["time"] > 0.6) & (r["time"] < 1.0)
    t = r["time"][flying] - want[0]
    v1 = 0.7 * 9.81 * want[0]
    assert np.max(np.abs(r["h"][flying] - (v1 * t - 9.81 / 2 * t * t))) < 1e-6
    # The last bounce left it slower than v_min: at rest on the ground.
    assert r["h"][-1] == 0.0 and r["v"][-1] == 0.0


def oscillator_closed_form(t, m, c, k, force, x0, v0=0.0):
    """x(t) of m x'' + c x' + k x = F (underdamped) from (x0, v0), F applied from t = 0."""
    w = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = w * np.sqrt(1 - zeta ** 2)
    a = x0 - force / k
    b = (v0 + zeta * w * a) / wd
    return force / k + np.exp(-zeta * w * t) * (a * np.cos(wd * t) + b * np.sin(wd * t))


def test_the_derived_oscillator_validates_and_declares_what_its_author_gave(damped):
    assert validate_fmu(damped) == []
    md = read_model_description(damped)
    v = {s.name: s for s in md.modelVariables}
    assert sorted(v) == sorted(["x", "der(x)", "v", "der(v)", "a", "F", "m", "c", "k", "note"])
    assert all(s.unit for s in md.modelVariables if s.type == "Real")
    assert v["a"].initial == "calculated" and v["a"].start is None
    assert v["note"].type == "String" and v["note"].start == "mass-spring-damper"
    # Exact Jacobians declared (the author gave them), and with them output derivatives (x and v
    # are states, a has the exact partials); F is a continuous input, ramped by the solver.
    assert md.coSimulation.providesDirectionalDerivative and md.modelExchange.providesDirectionalDerivative
    assert md.coSimulation.canInterpolateInputs and md.coSimulation.maxOutputDerivativeOrder == 1
    # The tolerance the author chose is the default experiment's, and the solver has its category.
    assert float(md.defaultExperiment.tolerance) == 1e-10
    assert "logSolver" in [c.name for c in md.logCategories]
    # Narrowed dependencies: der(x) = v depends on v alone.
    der_x = next(d for d in md.derivatives if d.variable.name == "der(x)")
    assert [d.name for d in der_x.dependencies] == ["v"]
    a = next(o for o in md.outputs if o.variable.name == "a")
    assert [d.name for d in a.dependencies] == ["x", "v", "F"]


# The built-in solver at the author's 1e-10 (seen: 4e-11); CVode's global error at 1e-10 (seen: 1.3e-8).
@pytest.mark.parametrize("fmi_type,kwargs,bound", [("CoSimulation", {}, 1e-9),
                                                   ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-7)])
def test_the_derived_oscillator_follows_the_closed_form(damped, fmi_type, kwargs, bound):
    m, c, k, force, x0 = 2.0, 0.3, 5.0, 1.5, 0.1
    stop = 10.0
    inp = np.array([(0.0, force), (stop, force)], dtype=[("time", np.float64), ("F", np.float64)])
    r = simulate_fmu(damped, fmi_type=fmi_type, stop_time=stop, output_interval=0.01, input=inp,
                     start_values={"m": m, "c": c, "k": k, "x": x0}, output=["x", "v", "a"], **kwargs)
    t = r["time"]
    assert np.max(np.abs(r["x"] - oscillator_closed_form(t, m, c, k, force, x0))) < bound
    # a is computed from the states by the author's outputs(): the equation of motion holds.
    assert np.max(np.abs(r["a"] - (force - c * r["v"] - k * r["x"]) / m)) < 1e-12


def test_the_derived_and_the_hand_written_oscillator_agree(damped, oscillator):
    start = {"m": 1.0, "c": 0.4, "k": 4.0}
    inp = np.array([(0.0, 2.0), (10.0, 2.0)], dtype=[("time", np.float64), ("F", np.float64)])
    a = simulate_fmu(damped, stop_time=10.0, output_interval=0.01, input=inp, start_values=start, output=["x", "a"])
    b = simulate_fmu(oscillator, stop_time=10.0, output_interval=0.01, input=inp, start_values=start,
                     output=["x", "a"])
    assert np.max(np.abs(a["x"] - b["x"])) < 1e-9
    assert np.max(np.abs(a["a"] - b["a"])) < 1e-8


def test_the_derived_and_the_hand_written_oscillator_ramp_inputs_and_differentiate_outputs_alike(
        damped, oscillator):
    """A force ramped by fmi2SetRealInputDerivatives in each step, and the output derivatives at
    each point: the derived oscillator (the built-in solver, the author's partial derivatives)
    against the hand-written one (an exact stepper for a ramped force, its own output_rate)."""
    runs = []
    for path, identifier in [(damped, "DampedOscillator"), (oscillator, "ExactOscillator")]:
        md = read_model_description(path)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        unzipped = extract(path)
        try:
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=identifier)
            fmu.instantiate()
            fmu.setupExperiment(tolerance=1e-10, startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            h, rows = 0.05, []
            outputs = [vr["x"], vr["v"], vr["a"]]
            for k in range(100):
                t = k * h
                fmu.setReal([vr["F"]], [np.sin(t)])
                fmu.setRealInputDerivatives([vr["F"]], [1], [(np.sin(t + h) - np.sin(t)) / h])
                rows.append(list(fmu.getRealOutputDerivatives(outputs, [1, 1, 1])))
                fmu.doStep(t, h)
                rows[-1] += fmu.getReal(outputs)
            fmu.terminate()
            fmu.freeInstance()
        finally:
            shutil.rmtree(unzipped, ignore_errors=True)
        runs.append(np.array(rows))
    derived, exact = runs
    assert np.max(np.abs(derived - exact)) < 1e-8, np.max(np.abs(derived - exact), axis=0)
    # The force's ramp matters: held over each step, x would be far off.
    assert np.max(np.abs(exact[:, 5])) > 0.1


def test_the_derived_oscillators_directional_derivatives_are_the_authors_exact_ones(damped):
    m, c, k = 2.0, 0.3, 5.0
    md = read_model_description(damped)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(damped)
    try:
        fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="DampedOscillator")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vr["m"], vr["c"], vr["k"]], [m, c, k])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        fmu.setContinuousStates((c_double * 2)(0.3, -0.2), 2)
        unknowns = [vr["der(x)"], vr["der(v)"], vr["a"]]
        columns = {"x": [0.0, -k / m, -k / m], "v": [1.0, -c / m, -c / m], "F": [0.0, 1 / m, 1 / m]}
        for known, want in columns.items():
            got = fmu.getDirectionalDerivative(unknowns, [vr[known]], [1.0])
            assert np.allclose(got, want, rtol=1e-15, atol=0), (known, got, want)
        # The computed output followed the states the host set.
        assert fmu.getReal([vr["a"]])[0] == pytest.approx((0.0 - c * -0.2 - k * 0.3) / m, rel=1e-15)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def solver_run(path, **kwargs):
    """simulate_fmu with every log line kept: (result, [(category, message)])."""
    lines = []
    logger = lambda env, name, status, category, message: lines.append((category.decode(), message.decode()))
    r = simulate_fmu(path, debug_logging=True, logger=logger, **kwargs)
    return r, lines


def accepted_steps(lines):
    out = [int(m.split(": ")[1].split(" steps accepted")[0]) for c, m in lines if c == "logSolver"]
    return np.array(out)


def test_the_built_in_solver_takes_the_tolerance_of_fmi2SetupExperiment_and_logs_its_work(vanderpol):
    # Communication steps of 0.5 s: long enough for the tolerance, not the step, to set the error.
    loose, loose_log = solver_run(vanderpol, relative_tolerance=1e-4, output_interval=0.5)
    tight, tight_log = solver_run(vanderpol, relative_tolerance=1e-11, output_interval=0.5)
    x = van_der_pol_reference(tight["time"])
    loose_error = np.max(np.abs(loose["x0"] - x[0]))
    tight_error = np.max(np.abs(tight["x0"] - x[0]))
    assert tight_error < 1e-8 < 1e-5 < loose_error < 1e-2, (tight_error, loose_error)
    # One logSolver line per communication step, naming the solver's work.
    steps_loose, steps_tight = accepted_steps(loose_log), accepted_steps(tight_log)
    assert len(steps_loose) == len(steps_tight) == 40
    assert steps_tight.sum() > 3 * steps_loose.sum() > 0
    line = next(m for c, m in tight_log if c == "logSolver")
    assert line.startswith("the step from t = 0 over 0.5 s: ") and "rejected" in line and "evaluations" in line


def test_no_solver_lines_without_debug_logging_and_a_wrong_tolerance_is_refused(vanderpol):
    lines = []
    logger = lambda env, name, status, category, message: lines.append((category.decode(), message.decode()))
    simulate_fmu(vanderpol, stop_time=0.1, output_interval=1e-2, logger=logger)
    assert lines == []
    for bad, written in [(0.0, "0"), (-1e-6, "-0.000001"), (1.0, "1"), (float("nan"), "NaN")]:
        host = LoggingHost(vanderpol, name="tolerance")
        with pytest.raises(FMICallException):
            host.slave.setupExperiment(tolerance=bad, startTime=0.0)
        want = f"fmi2SetupExperiment: tolerance {written} must be a relative tolerance: finite, > 0 and < 1"
        assert want in host.messages, host.messages
        host.slave.freeInstance()


def robertson_reference(times):
    f = lambda t, y: [-0.04 * y[0] + 1e4 * y[1] * y[2], 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2,
                      3e7 * y[1] ** 2]
    r = solve_ivp(f, (0.0, times[-1]), [1.0, 0.0, 0.0], method="Radau", rtol=1e-13, atol=1e-18, t_eval=times)
    assert r.success
    return r.y


# The implicit built-in solver at the default 1e-8 with 0.4 s steps (seen: 1.7e-10 in y1, 2.7e-13 in
# y2; 5.7e-9 and 1.1e-11 when it was the crate's Radau5, restarted at each point) and with 4 s steps
# (seen: 8.0e-10, 7.0e-14; the crate's 2.5e-7, 1.8e-11); CVode at 1e-10 (seen: 7e-10, 3.5e-14).
@pytest.mark.parametrize("fmi_type,kwargs,bound,bound_fast", [
    ("CoSimulation", {}, 2e-9, 1e-11),
    ("CoSimulation", {"output_interval": 4.0}, 1e-8, 1e-11),
    ("ModelExchange", {"relative_tolerance": 1e-10}, 5e-9, 1e-12)])
def test_the_stiff_robertson_kinetics_match_scipys_radau(robertson, fmi_type, kwargs, bound, bound_fast):
    assert validate_fmu(robertson) == []
    r = simulate_fmu(robertson, fmi_type=fmi_type, **kwargs)
    assert r["time"][-1] == pytest.approx(40.0)
    y = robertson_reference(r["time"])
    assert np.max(np.abs(r["y1"] - y[0])) < bound and np.max(np.abs(r["y3"] - y[2])) < bound
    assert np.max(np.abs(r["y2"] - y[1])) < bound_fast
    # The reactions conserve the total, and the computed output says so.
    assert np.max(np.abs(r["total"] - 1.0)) < 1e-14


def test_the_implicit_solver_takes_the_stiff_model_in_few_steps(robertson):
    r, lines = solver_run(robertson)
    steps = accepted_steps(lines)
    assert len(steps) == 100
    # Explicit Dormand-Prince would be held to its stability limit, |h lambda| < 3.3, by the fast
    # mode (|lambda| from 2.2e3 to 3.4e3 1/s after the transient, from the Jacobian along scipy's
    # solution): about 3.5e4 steps over 40 s. Radau IIA takes about one per 0.4 s step, carrying its
    # step size across the points (seen: 136 in all; 805 when it started afresh at each point).
    assert steps.sum() < 2000, steps.sum()


def solver_work(lines):
    """(accepted, rejected, evaluations) of each communication step's logSolver line."""
    out = []
    for c, m in lines:
        if c == "logSolver":
            words = m.split(": ")[1].split(", ")
            out.append([int(w.split(" ")[0]) for w in words[:3]])
    return np.array(out)


@pytest.mark.parametrize("h", [1e-4, 1e-3, 1e-2, 0.1, 1.0])
def test_the_solver_carries_its_step_and_derivative_across_communication_points(vanderpol, h):
    """At every communication step from 1e-4 to 1 s, the run stays an error-controlled integration
    at the tolerance (against scipy's DOP853 at 1e-13), each step after the first starts from the
    derivative the last one ended with (six evaluations a Dormand-Prince step, none to restart),
    and a host that reads the outputs after every step gets the same bits as one that does not."""
    stop = 2.0 if h < 1e-3 else 20.0
    r, lines = solver_run(vanderpol, stop_time=stop, output_interval=h)
    x = van_der_pol_reference(r["time"])
    assert np.max(np.abs(r["x0"] - x[0])) < 1e-6 and np.max(np.abs(r["x1"] - x[1])) < 1e-6
    work = solver_work(lines)
    assert len(work) == round(stop / h)
    accepted, rejected, evaluations = work[1:].T
    assert np.array_equal(evaluations, 6 * (accepted + rejected)), work[:5]
    # Two first-step evaluations only at the start: the derivative there and HINIT's second one.
    assert work[0][2] == 6 * (work[0][0] + work[0][1]) + 2
    # Read after every step or only at the end: the same bits.
    md = read_model_description(vanderpol)
    vr = [v.valueReference for v in md.modelVariables if v.name in ("x0", "x1")]
    unzipped = extract(vanderpol)
    try:
        ends = []
        for read_every_step in (True, False):
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="VanDerPol")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            for k in range(round(stop / h)):
                fmu.doStep(k * h, h)
                if read_every_step:
                    fmu.getReal(vr)
            ends.append(fmu.getReal(vr))
            fmu.terminate()
            fmu.freeInstance()
        assert ends[0] == ends[1]
        assert np.max(np.abs(np.array(ends[0]) - x[:, -1])) < 1e-6
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)

"""Models of other engineering domains, as their authors meet the exporter: written into the crate
`cargo fmu new` made outside this repository (conftest.py's `new_crate`), built with
`cargo fmu build` offline, and run through fmpy in Co-Simulation and Model Exchange, FMI 2.0 and
3.0, against closed forms. The units each archive declares are checked against this file's own
SI exponents, written out from the SI definitions, not from the exporter's parser."""
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from scipy.linalg import expm
from fmpy.validation import validate_fmu

from author import ROOT, build

GUIDE = (ROOT / "docs" / "export-your-own-model.md").read_text()


def guide_example(name):
    """The Rust block of the guide that follows `<!-- example:NAME -->`: what the guide shows is
    what is built."""
    after = GUIDE[GUIDE.index(f"<!-- example:{name} -->"):]
    return after[after.index("```rust\n") + len("```rust\n"):after.index("```\n\n")]


ELECTROTHERMAL = guide_example("electrothermal")

# Each unit as the SI defines it: exponents of kg, m, s, A, K, mol, cd, rad, the factor to SI and
# the offset.
SI = {
    "V": (dict(kg=1, m=2, s=-3, A=-1), 1.0, 0.0),           # W/A
    "K": (dict(K=1), 1.0, 0.0),
    "kJ": (dict(kg=1, m=2, s=-2), 1e3, 0.0),                # 1000 N.m
    "mA": (dict(A=1), 1e-3, 0.0),
    "F": (dict(kg=-1, m=-2, s=4, A=2), 1.0, 0.0),           # C/V = A.s/(W/A)
    "Ohm": (dict(kg=1, m=2, s=-3, A=-2), 1.0, 0.0),         # V/A
    "J/K": (dict(kg=1, m=2, s=-2, K=-1), 1.0, 0.0),
    "W/(m2.K)": (dict(kg=1, s=-3, K=-1), 1.0, 0.0),         # kg.m2.s-3 / (m2.K)
    "m2": (dict(m=2), 1.0, 0.0),
    "degC": (dict(K=1), 1.0, 273.15),                       # T/K = t/degC + 273.15
    "V/s": (dict(kg=1, m=2, s=-4, A=-1), 1.0, 0.0),
    "K/s": (dict(K=1, s=-1), 1.0, 0.0),
    "kW": (dict(kg=1, m=2, s=-3), 1e3, 0.0),
    "s": (dict(s=1), 1.0, 0.0),
}
BASE = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"]

P = dict(v0=400.0, c=0.01, r=100.0, c_th=50.0, g=50.0 * 0.02, t_amb=293.15, t0=293.15)


def electrothermal(t, p=P):
    """v = v0 exp(-t/RC); the heat P(t) = v0^2/R exp(-2t/RC) through the first-order thermal mass,
    theta' = -theta/tau_th + P(t)/c_th, solved for theta = T - t_amb."""
    tau_e = p["r"] * p["c"]
    tau_2, tau_th = tau_e / 2, p["c_th"] / p["g"]
    p0 = p["v0"] ** 2 / p["r"]
    v = p["v0"] * np.exp(-t / tau_e)
    forced = p0 / p["c_th"] / (1 / tau_th - 1 / tau_2) * (np.exp(-t / tau_2) - np.exp(-t / tau_th))
    theta = (p["t0"] - p["t_amb"]) * np.exp(-t / tau_th) + forced
    heat = p["c"] * p["v0"] ** 2 / 2 * (1 - np.exp(-t / tau_2)) / 1e3
    return dict(v=v, T=p["t_amb"] + theta, heat=heat, i=v / p["r"] * 1e3)


def unit_definitions(fmu):
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return root, {u.get("name"): u for u in root.iter("Unit")}


def test_an_electrothermal_model_declares_its_units_and_matches_its_closed_form(cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, ELECTROTHERMAL)
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    for path, time_unit in [(fmu, set()), (fmu3, {"s"})]:
        root, units = unit_definitions(path)
        used = {v.get("unit") for v in root.iter() if v.get("unit") is not None}
        assert set(units) == used == set(SI) - {"s"} | time_unit, (path, sorted(units))
        for name, unit in units.items():
            exponents, factor, offset = SI[name]
            base = unit.find("BaseUnit")
            got = {b: int(base.get(b, "0")) for b in BASE}
            assert got == {b: exponents.get(b, 0) for b in BASE}, (name, got)
            assert float(base.get("factor", "1")) == pytest.approx(factor, rel=1e-15), name
            assert float(base.get("offset", "0")) == offset, name
        # T is shown in degC by default: a display unit of K, T/degC = T/K - 273.15.
        [temperature] = [v for v in root.iter() if v.get("name") == "T"]
        shown = temperature if temperature.get("displayUnit") else temperature.find("Real")
        assert shown.get("displayUnit") == "degC"
        [degc] = [d for d in units["K"].iter("DisplayUnit") if d.get("name") == "degC"]
        assert float(degc.get("factor", "1")) == 1.0 and float(degc.get("offset")) == -273.15
    for path in (fmu, fmu3):
        for fmi_type, kwargs, rtol in [("CoSimulation", {}, 1e-9),
                                       ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]:
            r = simulate_fmu(str(path), fmi_type=fmi_type, output_interval=0.01,
                             output=["v", "T", "heat", "i"], **kwargs)
            exact = electrothermal(r["time"])
            for name, x in exact.items():
                scale = np.max(np.abs(x))
                err = np.max(np.abs(r[name] - x)) / scale
                assert err < rtol, (path.parent.name, fmi_type, name, err)
    # fmpy converts a start given in a display unit with the factor and offset the archive
    # declares: 30 degC is 303.15 K.
    for path in (fmu, fmu3):
        r = simulate_fmu(str(path), start_values={"T": (30.0, "degC")}, stop_time=1.0, output=["T"])
        assert r["T"][0] == pytest.approx(303.15, abs=1e-12), path
    # The air at 40 degC (313.15 K): the body starts colder than the air and warms towards it.
    r = simulate_fmu(str(fmu), start_values={"t_amb": 40.0}, output_interval=0.01, output=["T"])
    exact = electrothermal(r["time"], dict(P, t_amb=313.15))["T"]
    assert np.max(np.abs(r["T"] - exact)) < 1e-7


ROOM = guide_example("room")


def test_the_guides_enumeration_example_is_examples_room():
    assert ROOM == (ROOT / "examples" / "room" / "src" / "lib.rs").read_text()
ROOM_P = dict(p_heat=2000.0, c=500e3, g=50.0, t_out=273.15, t_set=293.15, band=1.0, t0=288.15)
MODES = {"Off": 1, "Boost": 2, "Thermostat": 3}
HEATER = {"Idle": 10, "Heating": 20}


def room(t, mode, p=ROOM_P):
    """c T' = p_heat heating - g (T - t_out): exponentials towards t_out + p_heat/g (heating) or
    t_out, the thermostat switching where one reaches its level (at t = 0 too)."""
    tau, on, off = p["c"] / p["g"], p["t_set"] - p["band"] / 2, p["t_set"] + p["band"] / 2
    heating = {"Off": False, "Boost": True, "Thermostat": p["t0"] <= on}[mode]
    temperature, heater = np.empty_like(t), np.empty(len(t), dtype=int)
    start, x, switches = 0.0, p["t0"], []
    while True:
        target = p["t_out"] + (p["p_heat"] / p["g"] if heating else 0.0)
        end = np.inf
        if mode == "Thermostat":
            level = off if heating else on
            end = start + tau * np.log((x - target) / (level - target))
        piece = (t >= start) & (t < end)
        temperature[piece] = target + (x - target) * np.exp(-(t[piece] - start) / tau)
        heater[piece] = HEATER["Heating" if heating else "Idle"]
        if end > t[-1]:
            return temperature, heater, np.array(switches)
        start, x, heating = end, level, not heating
        switches.append(end)


def test_an_enumeration_switched_model_in_every_mode_both_interfaces_and_standards(cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, ROOM, "Room")
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    # The types, their items (values and descriptions) and the variables that declare them.
    items = {"Mode": [("Off", "1", "Never on"), ("Boost", "2", "On all the time"),
                      ("Thermostat", "3", "On at or below t_set - band/2, off at or above t_set + band/2")],
             "Heater": [("Idle", "10", "Not heating"), ("Heating", "20", "Heating at full power")]}
    for path, type_element in [(fmu, "SimpleType"), (fmu3, "EnumerationType")]:
        with zipfile.ZipFile(path) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        types = {t.get("name"): t for t in root.find("TypeDefinitions").iter(type_element)}
        assert set(types) == {"Mode", "Heater"}
        assert types["Mode"].get("description") == "How the heater is run"
        for name, expected in items.items():
            got = [(i.get("name"), i.get("value"), i.get("description")) for i in types[name].iter("Item")]
            assert got == expected, (path, got)
        declared = {e.get("declaredType"): e.get("start") for e in root.iter("Enumeration")
                    if e.get("declaredType")}
        assert declared == {"Mode": "3", "Heater": "10"}, declared
    for mode, value in MODES.items():
        for path in (fmu, fmu3):
            for fmi_type, kwargs, bound in [("CoSimulation", {}, 1e-8),
                                            ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]:
                r = simulate_fmu(str(path), fmi_type=fmi_type, output_interval=10.0, start_values={"mode": value},
                                 output=["T", "heater"], **kwargs)
                # Event instants appear twice in a Model Exchange result: the values after them count.
                t, last = np.unique(r["time"][::-1], return_index=True)
                last = len(r) - 1 - last
                temperature, heater, switches = room(t, mode)
                what = (mode, path.parent.name, fmi_type)
                assert np.max(np.abs(r["T"][last] - temperature)) < bound, what
                # The heater as the closed form has it, but at the instants a solver located a
                # switch at (within 1 ms of the exact one: on either side of it).
                away = np.all(np.abs(t[:, None] - switches[None, :]) > 1e-3, axis=1) if len(switches) else True
                assert np.array_equal(r["heater"][last][away], heater[away]), what
    # The thermostat switches: otherwise the run above could pass without the events.
    _, heater, switches = room(np.arange(0.0, 6000.0, 10.0), "Thermostat")
    assert np.count_nonzero(np.diff(heater)) >= 4 and len(switches) >= 4


def test_a_value_that_is_no_item_is_refused_with_the_items(cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, ROOM, "Room")
    for path, setter in [(fmu, "fmi2SetInteger"), (fmu3, "fmi3SetInt64")]:
        lines = []

        def logger(*args):
            message = args[-1]
            lines.append(message.decode() if isinstance(message, bytes) else message)
        with pytest.raises(Exception):
            simulate_fmu(str(path), start_values={"mode": 7}, stop_time=10.0, logger=logger)
        refusal = [m for m in lines if "no item" in m]
        assert refusal and refusal[0].startswith(setter), lines
        assert ("'mode' = 7 is refused: it is no item of the enumeration Mode: Off = 1, Boost = 2, "
                "Thermostat = 3") in refusal[0], refusal


ROD = guide_example("rod")


def rod_exact(t, c=(50.0,) * 4 + (80.0,) * 4, g=2.0, t_left=373.15, t0=np.full(8, 293.15)):
    """The linear system c T' = g (L T + b): T(t) = T_ss + expm(A t) (T0 - T_ss) with T_ss = t_left
    everywhere (the only steady state with an insulated right end)."""
    n = len(c)
    a = np.zeros((n, n))
    for i in range(n):
        a[i, i] = -2.0 if i < n - 1 else -1.0
        if i > 0:
            a[i, i - 1] = 1.0
        if i < n - 1:
            a[i, i + 1] = 1.0
    a *= g / np.array(c)[:, None]
    return np.array([t_left + expm(a * s) @ (np.asarray(t0) - t_left) for s in t])


def test_an_array_state_is_a_row_per_element_and_matches_the_matrix_exponential(cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, ROD)
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    elements = [f"T[{i}]" for i in range(1, 9)]
    # FMI 2.0: a scalar per element, named by the structured convention.
    md = read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables]
    assert names == elements + ["t_mean"] + [f"c[{i}]" for i in range(1, 9)] + ["g", "t_left"] + \
        [f"der({e})" for e in elements], names
    starts = {v.name: v.start for v in md.modelVariables}
    assert [float(starts[f"c[{i}]"]) for i in range(1, 9)] == [50.0] * 4 + [80.0] * 4
    # t_mean depends on every element (depends_on = "T").
    [mean] = [u for u in md.outputs if u.variable.name == "t_mean"]
    assert {d.name for d in mean.dependencies} >= set(elements)
    # FMI 3.0: one array variable per field, with its Dimension, one start per element, and one
    # array derivative; ModelStructure names the arrays.
    md3 = read_model_description(str(fmu3))
    shapes = [(v.name, v.shape) for v in md3.modelVariables if v.name != "time"]
    assert shapes == [("T", (8,)), ("t_mean", ()), ("c", (8,)), ("g", ()), ("t_left", ()), ("der(T)", (8,))]
    by_name = {v.name: v for v in md3.modelVariables}
    assert by_name["c"].start == "50 50 50 50 80 80 80 80" and by_name["T"].start == " ".join(["293.15"] * 8)
    assert by_name["der(T)"].derivative is by_name["T"] and by_name["T"].unit == "K"
    assert by_name["der(T)"].unit == "K/s" and by_name["T"].displayUnit == "degC"
    assert [u.variable.name for u in md3.derivatives] == ["der(T)"] and md3.numberOfContinuousStates == 8
    [mean3] = [u for u in md3.outputs if u.variable.name == "t_mean"]
    assert "T" in {d.name for d in mean3.dependencies}
    for path in (fmu, fmu3):
        for fmi_type, kwargs, bound in [("CoSimulation", {}, 1e-7),
                                        ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-5)]:
            output = elements + ["t_mean"] if path == fmu else ["T", "t_mean"]
            r = simulate_fmu(str(path), fmi_type=fmi_type, output_interval=1.0, output=output, **kwargs)
            exact = rod_exact(r["time"])
            got = np.column_stack([r[e] for e in elements]) if path == fmu else r["T"]
            assert got.shape == exact.shape
            err = np.max(np.abs(got - exact))
            assert err < bound, (path.parent.name, fmi_type, err)
            assert np.max(np.abs(r["t_mean"] - exact.mean(axis=1))) < bound
    # A hotter far end and a lighter last lump: each element of its own in FMI 2.0, the whole
    # array at once in FMI 3.0.
    t0 = np.full(8, 293.15)
    t0[7] = 303.15
    c = np.array((50.0,) * 4 + (80.0,) * 3 + (40.0,))
    r = simulate_fmu(str(fmu), start_values={"T[8]": 303.15, "c[8]": 40.0}, output_interval=1.0, output=elements)
    exact = rod_exact(r["time"], c=c, t0=t0)
    assert np.max(np.abs(np.column_stack([r[e] for e in elements]) - exact)) < 1e-7
    r3 = simulate_fmu(str(fmu3), start_values={"T": t0, "c": c}, output_interval=1.0, output=["T"])
    assert np.max(np.abs(r3["T"] - exact)) < 1e-7


def test_the_rust_host_reads_and_sets_an_fmi3_array_whole(cargo_fmu, new_crate, simulate):
    _, fmu3 = build(cargo_fmu, new_crate, ROD)
    t0 = " ".join(["293.15"] * 7 + ["303.15"])
    p = subprocess.run([simulate, str(fmu3), "--stop", "20", "--step", "1", "--set", f"T={t0}",
                        "--output", "T", "--output", "t_mean"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert lines[0] == "time," + ",".join(f"T[{i}]" for i in range(1, 9)) + ",t_mean"
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    t0 = np.array([float(x) for x in t0.split()])
    exact = rod_exact(rows[:, 0], t0=t0)
    assert np.max(np.abs(rows[:, 1:9] - exact)) < 1e-7
    assert np.max(np.abs(rows[:, 9] - exact.mean(axis=1))) < 1e-7
    # The FMU itself refuses what the host passes on: an element out of its bounds (c > 0), with
    # the element's name; and the host refuses a wrong number of values before the FMU sees it.
    p = subprocess.run([simulate, str(fmu3), "--set", "c=50 50 50 50 80 80 80 0"], capture_output=True, text=True)
    assert p.returncode == 1 and "c[8]" in p.stderr and "fmi3SetFloat64" in p.stderr, p.stderr
    p = subprocess.run([simulate, str(fmu3), "--set", "T=300"], capture_output=True, text=True)
    assert p.returncode == 1 and "1 value reference stands for 8 values" in p.stderr, p.stderr


SAMPLED = guide_example("sampled")
SAMPLED_P = dict(tau=0.05, gain=4.0, set_point=1.0, period=0.01, load_time=0.255, load_size=-2.0)


def sampled(t, p=SAMPLED_P, stop=0.5):
    """The plant tau x' = u + load - x is linear with an input constant between events, so from an
    event at t_a, x = c + (x_a - c) exp(-(t - t_a)/tau) with c = u + load. The events: a sample at
    each n * period (u = gain (set_point - x) there, from n = 0) and the load at load_time. Returns
    x, u, load and the sample count at each t, as they are after any event at t."""
    events = sorted([(n * p["period"], "sample") for n in range(int(round(stop / p["period"])) + 1)]
                    + [(p["load_time"], "load")])
    x, u, load, samples, at = 0.0, 0.0, 0.0, 0, 0.0
    after = []  # (instant, x, u, load, samples) after each event
    for instant, what in events:
        c = u + load
        x = c + (x - c) * np.exp(-(instant - at) / p["tau"])
        at = instant
        if what == "sample":
            u, samples = p["gain"] * (p["set_point"] - x), samples + 1
        else:
            load = p["load_size"]
        after.append((instant, x, u, load, samples))
    out = {k: np.empty(len(t)) for k in ("x", "u", "load", "samples")}
    for i, ti in enumerate(t):
        # The last event at or before ti (an instant within 1e-12 s of ti is ti's).
        instant, xa, ua, la, na = [e for e in after if e[0] <= ti + 1e-12][-1]
        c = ua + la
        out["x"][i] = c + (xa - c) * np.exp(-(ti - instant) / p["tau"])
        out["u"][i], out["load"][i], out["samples"][i] = ua, la, na
    return out


def test_a_sampled_controller_and_a_scheduled_load_are_time_events_in_both_interfaces_and_standards(
        cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, SAMPLED)
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    names = ["x", "u", "load", "samples"]
    for path in (fmu, fmu3):
        # Communication steps of one period (each sample at a step's end), of 0.025 s (samples and
        # the load inside the steps) and of 0.1 s.
        for fmi_type, interval, kwargs, bound in [
                ("CoSimulation", 0.01, {}, 1e-9), ("CoSimulation", 0.025, {}, 1e-9),
                ("CoSimulation", 0.1, {}, 1e-9),
                ("ModelExchange", 0.01, {"relative_tolerance": 1e-10}, 1e-6)]:
            r = simulate_fmu(str(path), fmi_type=fmi_type, output_interval=interval, output=names, **kwargs)
            # Event instants appear twice in a Model Exchange result: the values after them count.
            t, last = np.unique(r["time"][::-1], return_index=True)
            last = len(r) - 1 - last
            exact = sampled(t)
            what = (path.parent.name, fmi_type, interval)
            assert np.max(np.abs(r["x"][last] - exact["x"])) < bound, what
            for name in ("u", "load", "samples"):
                assert np.allclose(r[name][last], exact[name], rtol=0, atol=bound * 10), (what, name)
            assert r["samples"][-1] == 51, what  # one at each n * 10 ms, from 0 to 0.5 s
    # The load matters between two samples: the run above could not pass with it at a sample.
    late = sampled(np.array([0.26]), dict(SAMPLED_P, load_time=0.26))["x"]
    assert abs(late[0] - sampled(np.array([0.26]))["x"][0]) > 0.1


LAG = guide_example("lag")


def test_a_derived_model_ramps_its_inputs_and_gives_output_derivatives_as_the_closed_form(
        cargo_fmu, new_crate):
    """u = r t from rest: tau x' = r t - x gives x = r (t - tau) + r tau exp(-t/tau),
    x' = r (1 - exp(-t/tau)), and y = x + gain r t, y' = x' + gain r."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    fmu, fmu3 = build(cargo_fmu, new_crate, LAG)
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    tau, gain, r, h = 0.2, 0.5, 3.0, 0.1
    x = lambda t: r * (t - tau) + r * tau * np.exp(-t / tau)  # noqa: E731
    dx = lambda t: r * (1 - np.exp(-t / tau))  # noqa: E731
    for path, slave in [(fmu, FMU2Slave), (fmu3, FMU3Slave)]:
        md = read_model_description(str(path))
        cs = md.coSimulation
        assert cs.maxOutputDerivativeOrder == 1, path
        if slave is FMU2Slave:
            assert cs.canInterpolateInputs, path
        vr = {v.name: v.valueReference for v in md.modelVariables}
        unzipped = extract(str(path))
        s = slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=cs.modelIdentifier)
        s.instantiate()
        if slave is FMU2Slave:
            s.setupExperiment(tolerance=1e-10, startTime=0.0)
            s.enterInitializationMode()
            get, derivatives = s.getReal, s.getRealOutputDerivatives
        else:
            s.enterInitializationMode(tolerance=1e-10, startTime=0.0)
            get, derivatives = s.getFloat64, s.getOutputDerivatives
        s.exitInitializationMode()
        set_real = s.setReal if slave is FMU2Slave else s.setFloat64
        for k in range(10):
            t = k * h
            set_real([vr["u"]], [r * t])
            if slave is FMU2Slave:
                # The FMU ramps u over the step: the solver sees r t all along, as the closed form.
                s.setRealInputDerivatives([vr["u"]], [1], [r])
                d = derivatives([vr["x"], vr["y"]], [1, 1])
                assert abs(d[0] - dx(t)) < 1e-9 and abs(d[1] - (dx(t) + gain * r)) < 1e-9, (k, d)
            else:
                # FMI 3.0 has no input derivatives: u held over the step, so y' is x' alone.
                d = derivatives([vr["x"], vr["y"]], [1, 1])
                held = (r * t - get([vr["x"]])[0]) / tau
                assert abs(d[0] - held) < 1e-12 and abs(d[1] - held) < 1e-12, (k, d)
            s.doStep(t, h)
            if slave is FMU2Slave:
                got = get([vr["x"], vr["y"], vr["u"]])
                end = t + h
                assert abs(got[0] - x(end)) < 1e-9, (k, got[0] - x(end))
                # The step ends with u at its ramped value, and y computed from it.
                assert abs(got[2] - r * end) < 1e-12 and abs(got[1] - (got[0] + gain * r * end)) < 1e-12
        s.terminate()
        s.freeInstance()
    # Held instead of ramped, the first step alone would be r h^2/(2 tau)-ish off: far above 1e-9.
    held_x = 0.0  # u = 0 held over [0, h] leaves x at 0
    assert abs(held_x - x(h)) > 1e-3

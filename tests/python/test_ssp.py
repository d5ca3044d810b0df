"""FullVehicle.ssp, the ride study's vehicle as an SSP 1.0 package, opened by the two SSP importers
PyPI offers: fmpy's SSP support and the Open Simulation Platform's libcosim (libcosimpy). Both run
the package's road, body and corners and agree with the Rust master of examples/ride to rounding
when the master exchanges values as they do; the package itself validates against the SSP schemas
that ship with fmpy, and its parameter sets agree with the FMUs they parameterize.

What the importers lack, and the tests (and the README's recipes) supply:
- fmpy 0.3.32's simulate_ssp does not apply the SSD's parameter bindings: it takes one parameter set
  as an argument, so the bound sets are read from the package and passed. It starts every
  connector at 0.0 and passes outputs on only after a step: started one step before time 0 with
  the vehicle at rest, its first exchange is the master's at time 0. Its rows hold the values after
  the step of the row's time. It converts a Boolean parameter with `value != 0.0`, so "false"
  would be set true (the package's Booleans are all true).
- libcosim applies a component's first parameter set only, and no set bound to the system: the
  test sets the bound values as initial values through libcosimpy.
"""
import csv
import math
import subprocess
import zipfile

import numpy as np
from lxml import etree
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd, read_ssv
from fmpy.validation import validate_fmu

from host import LoggingHost
from test_ride import BUMP_STOP, CORNERS, REBOUND_STOP, STOP_STIFFNESS, static_tyre_loads

# The study's road (examples/ride/examples/ride.rs): class C (Gd(n0) = 256e-6 m3), 20 m/s, seed
# 2026, 5 mm grid.
ROAD = {"roughness": 256e-6, "speed": 20.0, "duration": 60.0, "dx": 0.005, "seed": 2026}
# The comparisons: three seconds of the study's road, 1 ms steps (the package's default is
# 0.25 ms; the coupling is the same at any step).
DURATION, STEP, SETTING = 3.0, 1e-3, 11
# Compared: states of the body and the corners (outputs that feed through from an input, such as
# tyre.force, are sampled by each importer before or after the inputs change: not comparable).
STATES = [("body", "heave.z"), ("body", "pitch.angle"), ("body", "roll.angle")] + [
    (c, "hub.z") for c in CORNERS] + [(c, "spring.compression") for c in CORNERS]


def master(ride_binary, tmp_path, exchange, step=STEP, duration=DURATION):
    out = tmp_path / f"master-{exchange}-{step}.csv"
    subprocess.run([ride_binary, "--setting", str(SETTING), "--series", str(out), "--duration",
                    str(duration), "--step", str(step), "--settle", "0", "--exchange", exchange],
                   check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {n: data[:, i] for i, n in enumerate(rows[0])}


def column(component, variable):
    """The master's column of a component's variable."""
    return variable if component == "body" else f"{component}.{variable}"


def bound_parameters(ssp):
    """The values of every parameter set the SSD binds, in binding order (later ones override)."""
    ssd = read_ssd(ssp, validate=True)
    values = {}
    for binding in ssd.system.parameterBindings:
        for s in binding.parameterValues:
            for p in s.parameters:
                values[p.name] = (p.type, p.value)
    return values


def test_the_package_is_valid_ssp_and_describes_the_vehicle(full_vehicle, corner, body, road):
    # read_ssd and read_ssv validate against the SSP 1.0 schemas inside fmpy (fmpy/ssp/schema).
    ssd = read_ssd(full_vehicle, validate=True)
    assert ssd.version == "1.0" and ssd.name == "FullVehicle"
    names = {e.name: e for e in ssd.system.elements}
    assert sorted(names) == sorted(["road", "body"] + CORNERS)
    sources = {n: e.source for n, e in names.items()}
    assert sources == {"road": "resources/IsoRoad.fmu", "body": "resources/VehicleBody.fmu",
                       **{c: "resources/ZenerCorner.fmu" for c in CORNERS}}
    with zipfile.ZipFile(full_vehicle) as z:
        listed = z.namelist()
        # The FMUs inside are the ones built beside the package, byte for byte.
        for fmu in [road, body, corner]:
            with open(fmu, "rb") as f:
                assert z.read("resources/" + fmu.rsplit("/", 1)[1]) == f.read()
    ssvs = [n for n in listed if n.endswith(".ssv")]
    for n in ssvs:
        read_ssv(full_vehicle, resource=n, validate=True)
    assert sorted(ssvs) == sorted(["resources/Vehicle.ssv"] + [f"resources/Road-{c}.ssv" for c in "ABCD"]
                                  + [f"resources/Damper-{n:02}.ssv" for n in range(23)])
    # Every connection of the ride study's master, and no other.
    wanted = set()
    for c in CORNERS:
        wanted |= {("road", f"{c}.z", c, "road.z"), ("road", f"{c}.v", c, "road.v"),
                   ("body", f"{c}.z", c, "body.z"), ("body", f"{c}.v", c, "body.v"),
                   (c, "mount.force", "body", f"{c}.force")}
    got = {(k.startElement, k.startConnector, k.endElement, k.endConnector) for k in ssd.system.connections}
    assert got == wanted
    # Connectors carry the FMUs' causalities, types and units, and are the FMUs' own variables.
    descriptions = {"road": road, "body": body, **{c: corner for c in CORNERS}}
    with zipfile.ZipFile(full_vehicle) as z:
        text = z.read("SystemStructure.ssd").decode()
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}
    for element in root.findall("ssd:System/ssd:Elements/ssd:Component", ns):
        n = element.get("name")
        variables = {v.name: v for v in read_model_description(descriptions[n]).modelVariables}
        connectors = element.findall("ssd:Connectors/ssd:Connector", ns)
        # Every output, and every input a connection drives.
        assert {k.get("name") for k in connectors} == {
            v.name for v in variables.values()
            if v.causality == "output" or (v.causality == "input" and any(
                (e, c) == (n, v.name) for _, _, e, c in got))}, n
        for k in connectors:
            v = variables[k.get("name")]
            assert k.get("kind") == v.causality and k.get("description") == v.description
            typed = k.find("ssc:" + v.type, ns)
            assert typed is not None and typed.get("unit") == v.unit, (n, v.name)
    # The default experiment, and the step as libcosim's annotation reads it.
    assert '<ssd:DefaultExperiment startTime="0" stopTime="60">' in text
    assert '<osp:FixedStepAlgorithm baseStepSize="0.00025"/>' in text


def test_the_parameter_sets_are_the_studys_vehicle_and_road(full_vehicle, corner, body):
    values = bound_parameters(full_vehicle)
    loads = static_tyre_loads(corner, body)
    bv = {v.name: v for v in read_model_description(body).modelVariables}
    wheelbase = float(bv["cg_to_front"].start) + float(bv["cg_to_rear"].start)
    for c in CORNERS:
        assert values[f"{c}.tyre.static_load"] == ("Real", repr(loads[c])), c
        assert values[f"{c}.tyre.can_lift"] == ("Boolean", "true")
        assert values[f"{c}.damper.use_map"] == ("Boolean", "true")
        assert values[f"{c}.damper.setting"] == ("Integer", str(SETTING))
        for name, want in [("stop.bump.clearance", BUMP_STOP), ("stop.rebound.clearance", REBOUND_STOP),
                           ("stop.bump.k", STOP_STIFFNESS), ("stop.rebound.k", STOP_STIFFNESS)]:
            assert float(values[f"{c}.{name}"][1]) == want, (c, name)
    assert float(values["road.wheelbase"][1]) == wheelbase
    for name, want in ROAD.items():
        assert float(values[f"road.{name}"][1]) == want, name
    # The other damper sets: one setting each, on all four corners.
    for n in range(23):
        s = read_ssv(full_vehicle, resource=f"resources/Damper-{n:02}.ssv")
        assert {(p.name, p.type, p.value) for p in s.parameters} == {
            (f"{c}.damper.setting", "Integer", str(n)) for c in CORNERS}
    for cls, gd in zip("ABCD", [16e-6, 64e-6, 256e-6, 1024e-6]):
        s = {p.name: p.value for p in read_ssv(full_vehicle, resource=f"resources/Road-{cls}.ssv").parameters}
        assert float(s["road.roughness"]) == gd


def test_the_road_fmu_gives_the_studys_road(road, ride_binary, tmp_path):
    """IsoRoad.fmu and the master's own road (fmu-core's road module in both) give the same
    numbers to the bit at the same times."""
    assert validate_fmu(road) == []
    m = master(ride_binary, tmp_path, "in-order")
    r = simulate_fmu(road, stop_time=DURATION, output_interval=STEP, start_values={"duration": DURATION},
                     output=[f"{c}.{q}" for c in CORNERS for q in "zv"])
    assert len(r) == len(m["time"])
    exact = r["time"] == m["time"]
    assert exact.sum() > len(r) // 2
    for c in CORNERS:
        for q in "zv":
            assert np.max(np.abs(m[f"{c}.road.{q}"])) > 1e-3
            assert np.array_equal(r[f"{c}.{q}"][exact], m[f"{c}.road.{q}"][exact]), (c, q)


def test_fmpy_runs_the_package_as_the_master_exchanges(full_vehicle, corner, body, ride_binary, tmp_path):
    parameters = ParameterSet(name="bound")
    for name, (kind, value) in bound_parameters(full_vehicle).items():
        parameters.parameters.append(Parameter(name=name, type=kind, value=value))
    parameters.parameters.append(Parameter(name="road.duration", type="Real", value=repr(DURATION)))
    r = simulate_ssp(full_vehicle, start_time=-STEP, stop_time=DURATION, step_size=STEP,
                     parameter_set=parameters)
    m = master(ride_binary, tmp_path, "after-step")
    n = len(m["time"])
    # Row i holds the values after the step from time[i]: row 0 is time 0.
    assert abs(r["time"][1]) < 1e-15 and len(r) >= n
    # fmpy adds the step to its time at each step: the FMUs' times drift from k h by a few
    # rounding errors per step (under 3000 * 3 s * 2.2e-16 = 2e-12 s after 3000 steps), which
    # moves the road under the wheels by speed * 2e-12 s, 4e-11 m, against its 20 mm: 2e-9 of it.
    for comp, var in STATES:
        got, want = r[f"{comp}.{var}"][:n], m[column(comp, var)]
        scale = np.max(np.abs(want))
        assert scale > 0
        assert np.max(np.abs(got - want)) <= 2e-9 * scale, (comp, var)
    loads = static_tyre_loads(corner, body)
    assert any((loads[c] + m[f"{c}.tyre.force"] == 0).any() for c in CORNERS), "a wheel leaves the road"


def test_libcosim_runs_the_package_as_the_master_exchanges(full_vehicle, ride_binary, tmp_path):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    steps = round(DURATION / STEP)
    # libcosim's time is an integer count of nanoseconds.
    execution = CosimExecution.from_ssp_file(full_vehicle, step_size=round(STEP * 1e9))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    assert sorted(index) == sorted(["road", "body"] + CORNERS)
    refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for n, i in index.items()}
    values = bound_parameters(full_vehicle)
    values["road.duration"] = ("Real", repr(DURATION))
    for name, (kind, value) in values.items():
        comp, var = name.split(".", 1)
        i, ref = index[comp], refs[comp][var]
        ok = {"Real": lambda: execution.real_initial_value(i, ref, float(value)),
              "Integer": lambda: execution.integer_initial_value(i, ref, int(value)),
              "Boolean": lambda: execution.boolean_initial_value(i, ref, value == "true")}[kind]()
        assert ok, name
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    for comp, var in STATES:
        observer.start_time_series(index[comp], refs[comp][var], CosimVariableType.REAL)
    assert execution.step(steps)
    m = master(ride_binary, tmp_path, "after-step")
    for comp, var in STATES:
        # (time points in ns, step numbers, values)
        times, step_numbers, got = observer.time_series_real_samples(index[comp], refs[comp][var], 1, steps)
        got = np.array(got)
        # Sample k is the state after step k.
        assert list(step_numbers) == list(range(1, steps + 1))
        assert np.allclose(np.array(times) * 1e-9, m["time"][1:], atol=1e-12, rtol=0)
        want = m[column(comp, var)][1:]
        scale = np.max(np.abs(want))
        # Both call the same binaries with the same values at the same times: rounding only.
        assert np.max(np.abs(got - want)) <= 1e-12 * scale, (comp, var)


def test_the_importers_scheme_converges_to_the_studys(ride_binary, tmp_path):
    """The importers read a corner's mount.force before its body inputs are set at the same point
    (the master's after-step exchange); the study reads it after (in-order). The two schemes differ
    by the one-step lag of body.z's feedthrough into mount.force, and the difference vanishes with
    the step: measured here at each halving."""
    differences = []
    for step in [1e-3, 5e-4, 2.5e-4]:
        a, b = (master(ride_binary, tmp_path, e, step=step) for e in ["in-order", "after-step"])
        differences.append(max(np.max(np.abs(a[column(c, v)] - b[column(c, v)])) / np.max(np.abs(a[column(c, v)]))
                               for c, v in STATES))
    assert differences[0] < 2e-3
    for coarse, fine in zip(differences, differences[1:]):
        assert coarse / fine > 3.5, differences  # second order: a quarter at each halving


def test_the_road_refuses_a_grid_too_fine_for_its_length(road):
    """A slip of a digit in dx would ask for billions of points: an error naming the values and
    the limit, at the end of initialization, instead of an exhausted host."""
    host = LoggingHost(road, "road")
    s = host.slave
    s.setupExperiment(startTime=0.0)
    s.setReal([host.vr["dx"]], [1e-7])
    s.enterInitializationMode()
    with pytest.raises(Exception):
        s.exitInitializationMode()
    points = math.ceil((20.0 * 60.0 + 2.7) / 1e-7)
    assert any(f"speed * duration + wheelbase = 1202.7 m on a grid of dx = 0.0000001 m is {points} points: "
               "must be at most 16777216 (2^24); raise dx or shorten duration" in m for m in host.messages), host.messages
    s.freeInstance()

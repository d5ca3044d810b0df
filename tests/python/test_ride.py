"""The vehicle FMUs through fmpy: ZenerCorner and VehicleBody validate and document themselves, and
the full vehicle built as fmpy's container FMU (four corners and the body, fmpy's own master code)
agrees with the Rust master of examples/ride on the same road."""
import copy
import csv
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component, Configuration, Connection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable
from fmpy.validation import validate_fmu

from host import LoggingHost

CORNERS = ["fl", "fr", "rl", "rr"]


def test_vehicle_fmus_validate_and_declare_their_interfaces(corner, body):
    assert validate_fmu(corner) == []
    assert validate_fmu(body) == []
    md = read_model_description(corner)
    v = {x.name: x for x in md.modelVariables}
    for name in ["road.z", "road.v", "body.z", "body.v"]:
        assert v[name].causality == "input" and v[name].unit, name
    for name in ["mount.force", "hub.z", "hub.v", "hub.a", "mount.z", "spring.compression",
                 "damper.velocity", "damper.force", "tyre.force"]:
        assert v[name].causality == "output", name
    for absent in ["m_s", "body_fixed", "body.a"]:
        assert absent not in v
    assert not md.coSimulation.canInterpolateInputs
    assert md.modelExchange is not None
    assert [d.variable.derivative.name for d in md.derivatives] == ["hub.z", "hub.v", "mount.z"]
    mb = read_model_description(body)
    vb = {x.name: x for x in mb.modelVariables}
    for c in CORNERS:
        assert vb[f"{c}.force"].causality == "input" and vb[f"{c}.force"].unit == "N"
        assert vb[f"{c}.z"].causality == "output" and vb[f"{c}.v"].unit == "m/s"
    assert vb["seat.a"].unit == "m/s2" and vb["pitch.angle"].unit == "rad"
    assert all(x.unit for x in mb.modelVariables if x.type == "Real")


def test_corner_model_exchange_matches_co_simulation(corner):
    signals = np.zeros(3, dtype=[("time", float), ("road.z", float), ("road.v", float),
                                 ("body.z", float), ("body.v", float)])
    signals["time"] = [0.0, 1.0, 2.0]
    signals["road.z"] = 0.01
    common = dict(stop_time=1.0, output_interval=1e-3, input=signals, output=["hub.z"],
                  start_values={"damper.use_map": True, "damper.setting": 5})
    cs = simulate_fmu(corner, **common)
    me = simulate_fmu(corner, fmi_type="ModelExchange", relative_tolerance=1e-10, **common)
    # Model Exchange results also hold the events (one row before, one after): keep the last.
    t, last = np.unique(me["time"][::-1], return_index=True)
    me_at_cs = np.interp(cs["time"], t, me["hub.z"][::-1][last])
    assert np.max(np.abs(cs["hub.z"])) > 5e-3
    assert np.max(np.abs(cs["hub.z"] - me_at_cs)) < 1e-7


def run_master(ride_binary, tmp_path, setting, duration, step):
    out = tmp_path / "series.csv"
    subprocess.run([ride_binary, "--setting", str(setting), "--series", str(out),
                    "--duration", str(duration), "--step", str(step), "--settle", "0"],
                   check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))
    names = rows[0]
    data = np.array(rows[1:], dtype=float)
    return {n: data[:, i] for i, n in enumerate(names)}


# The ride master's travel stops (examples/ride/src/master.rs: BUMP_STOP and REBOUND_STOP, m,
# STOP_STIFFNESS, N/m).
BUMP_STOP, REBOUND_STOP, STOP_STIFFNESS = 0.07, 0.08, 3e5
# The master's gravity for the unsprung weight (master::GRAVITY), m/s2.
GRAVITY = 9.80665


def static_tyre_loads(corner, body):
    """Each corner's static tyre load as the master sets it: the body's static corner load plus the
    unsprung weight."""
    host = LoggingHost(body, "loads")
    s = host.slave
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    loads = dict(zip(CORNERS, s.getReal([host.vr[f"{c}.static_load"] for c in CORNERS])))
    s.freeInstance()
    m_u = float({v.name: v for v in read_model_description(corner).modelVariables}["m_u"].start)
    return {c: loads[c] + m_u * GRAVITY for c in CORNERS}


def container(corner, body, tmp_path, step, setting, forces_first=False, fmi_version="2.0"):
    """The full vehicle as fmpy's container: body-to-corner connections first, so that each corner's
    mount.force is read after its body inputs are set, as the Rust master does (`forces_first`
    reverses the order); the corners with tyre lift-off and stops, as the master gives them.
    `fmi_version` "3.0" makes it an FMI 3.0 FMU (the same binary of fmpy's serves both)."""
    corner_md, body_md = read_model_description(corner), read_model_description(body)
    cv = {v.name: v for v in corner_md.modelVariables}
    bv = {v.name: v for v in body_md.modelVariables}
    corners = [Component(name=c, filename=pathlib.Path(corner), modelDescription=corner_md) for c in CORNERS]
    car = Component(name="body", filename=pathlib.Path(body), modelDescription=body_md)
    # fmpy 0.3.32 writes a connection's type as the FMI 2 name ("Real"), which its container binary
    # does not read: connect copies typed with the FMI 3 name it expects.
    def float64(v):
        v = copy.copy(v)
        v.type = "Float64"
        return v

    def connect(a, va, b, vb):
        return Connection(a, [float64(va)], b, [float64(vb)])

    # The container's own variables are typed in its standard's names.
    real, integer = ("Float64", "Int32") if fmi_version == "3.0" else ("Real", "Integer")
    motion, forces = [], []
    for c, comp in zip(CORNERS, corners):
        motion.append(connect(car, bv[f"{c}.z"], comp, cv["body.z"]))
        motion.append(connect(car, bv[f"{c}.v"], comp, cv["body.v"]))
        forces.append(connect(comp, cv["mount.force"], car, bv[f"{c}.force"]))
    connections = forces + motion if forces_first else motion + forces
    mappings = {}
    variables = [ModelVariable(type=real, variability="continuous", causality="independent", name="time")]

    def add(var, targets):
        variables.append(var)
        mappings[var] = targets

    for c, comp in zip(CORNERS, corners):
        for q in ["z", "v"]:
            add(ModelVariable(type=real, variability="continuous", causality="input",
                              name=f"{c}.road.{q}", start="0.0", unit=cv[f"road.{q}"].unit),
                [(comp, cv[f"road.{q}"])])
    add(ModelVariable(type="Boolean", variability="fixed", causality="parameter", initial="exact",
                      name="damper.use_map", start="true"), [(comp, cv["damper.use_map"]) for comp in corners])
    add(ModelVariable(type=integer, variability="discrete", causality="input",
                      name="damper.setting", start=str(setting)), [(comp, cv["damper.setting"]) for comp in corners])
    add(ModelVariable(type="Boolean", variability="fixed", causality="parameter", initial="exact",
                      name="tyre.can_lift", start="true"), [(comp, cv["tyre.can_lift"]) for comp in corners])
    for name, value in [("stop.bump.clearance", BUMP_STOP), ("stop.rebound.clearance", REBOUND_STOP),
                        ("stop.bump.k", STOP_STIFFNESS), ("stop.rebound.k", STOP_STIFFNESS)]:
        add(ModelVariable(type=real, variability="fixed", causality="parameter", initial="exact",
                          name=name, start=repr(value), unit=cv[name].unit), [(comp, cv[name]) for comp in corners])
    loads = static_tyre_loads(corner, body)
    for c, comp in zip(CORNERS, corners):
        add(ModelVariable(type=real, variability="fixed", causality="parameter", initial="exact",
                          name=f"{c}.tyre.static_load", start=repr(loads[c]), unit="N"),
            [(comp, cv["tyre.static_load"])])
    for name in ["heave.z", "pitch.angle", "roll.angle", "seat.a"]:
        add(ModelVariable(type=real, variability="continuous", causality="output", initial="calculated",
                          name=name, unit=bv[name].unit), [(car, bv[name])])
    for c, comp in zip(CORNERS, corners):
        for q in ["hub.z", "tyre.force"]:
            add(ModelVariable(type=real, variability="continuous", causality="output", initial="calculated",
                              name=f"{c}.{q}", unit=cv[q].unit), [(comp, cv[q])])
    units = {u.name: u for u in corner_md.unitDefinitions + body_md.unitDefinitions}
    md = ModelDescription(fmiVersion=fmi_version, modelName="FullVehicle", instantiationToken="{full-vehicle}",
                          unitDefinitions=list(units.values()),
                          defaultExperiment=DefaultExperiment(stopTime="1", stepSize=str(step)),
                          coSimulation=CoSimulation(fixedInternalStepSize=step), modelVariables=variables)
    config = Configuration(parallelDoStep=False, modelDescription=md, components=corners + [car],
                           connections=connections, variableMappings=mappings)
    tag = f"{int(forces_first)}-{fmi_version}"
    unzip = tmp_path / f"container{tag}"
    unzip.mkdir()
    path = tmp_path / f"FullVehicle{tag}.fmu"
    create_container_fmu(config, unzip, path)
    return str(path)


def test_the_container_and_the_rust_master_agree(corner, body, ride_binary, tmp_path):
    """Both exchange the same values at the same points and call the same binaries: they agree to
    rounding (bit for bit on this machine). With the forces read before the body motion is passed
    on, the container is a different (lagging) scheme, and the comparison sees it."""
    step, duration, setting = 1e-3, 3.0, 11
    master = run_master(ride_binary, tmp_path, setting, duration, step)
    loads = static_tyre_loads(corner, body)
    assert any((loads[c] + master[f"{c}.tyre.force"] == 0).any() for c in CORNERS), "a wheel leaves the road"
    names = [f"{c}.road.{q}" for c in CORNERS for q in ["z", "v"]]
    signals = np.zeros(len(master["time"]), dtype=[("time", float)] + [(n, float) for n in names])
    signals["time"] = master["time"]
    for n in names:
        signals[n] = master[n]
    outputs = ["heave.z", "pitch.angle", "roll.angle", "fl.hub.z", "rr.hub.z"]

    def largest_difference(forces_first):
        fmu = container(corner, body, tmp_path, step, setting, forces_first)
        r = simulate_fmu(fmu, stop_time=duration, output_interval=step, input=signals, output=outputs)
        assert len(r) == len(master["time"])
        assert np.allclose(r["time"], master["time"], atol=1e-9)
        worst = 0.0
        for name in outputs:
            scale = np.max(np.abs(master[name]))
            assert scale > 0, name
            worst = max(worst, np.max(np.abs(r[name] - master[name])) / scale)
        return worst

    assert largest_difference(False) <= 1e-12
    assert largest_difference(True) > 1e-6

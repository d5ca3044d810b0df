"""Tyre lift-off and travel stops of ZenerQuarterCar.fmu and ZenerCorner.fmu through fmpy: a drop onto
the road, a kerb that throws the wheel off the road and a pothole that drives the rebound stop, in
Co-Simulation and Model Exchange, with the damper map on and off, against the test's own scipy
solution with event detection (reference.contact_response); the momentum and energy balances across
contact changes; no chattering; the defaults leave the paper's model as it was."""
import pathlib

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import reference as ref
from host import LoggingHost

P = ref.TABLE_1
H = 1e-3
G = 9.81
STATIC_LOAD = (P["m_u"] + P["m_s"]) * G
BUMP, REBOUND, K_STOP = 0.03, 0.02, 2e5
CONTACTS = dict(can_lift=True, static_load=STATIC_LOAD, bump=(BUMP, K_STOP), rebound=(REBOUND, K_STOP))
PARAMETERS = {"tyre.can_lift": True, "stop.bump.clearance": BUMP, "stop.bump.k": K_STOP,
              "stop.rebound.clearance": REBOUND, "stop.rebound.k": K_STOP}
RAISED = 0.05

# Each scenario: the road as (from time, height) pieces, the initial states, the duration.
SCENARIOS = {
    # The car held 50 mm above its equilibrium, at rest, and let go.
    "drop": ([(0.0, 0.0)], {"hub.z": RAISED, "mount.z": RAISED, "body.z": RAISED}, 1.0),
    # A 40 mm kerb, up and down again: the wheel is thrown off the road.
    "kerb": ([(0.0, 0.0), (0.05, 0.04), (0.25, 0.0)], {}, 1.0),
    # A 60 mm deep pothole: the wheel falls into it and the suspension extends onto its stop.
    "pothole": ([(0.0, 0.0), (0.05, -0.06), (0.2, 0.0)], {}, 1.0),
}
STATES = ("hub.z", "hub.v", "mount.z", "body.z", "body.v")


def road_at(road, t):
    """The height from the last piece that has started by t (right-continuous)."""
    return [y for start, y in road if start <= t + 1e-12][-1]


_references = {}


def reference(scenario, use_map, curves):
    """The scenario's states on the 1 ms grid and its switches, solved once for both interfaces."""
    key = (scenario, use_map)
    if key not in _references:
        road, start, duration = SCENARIOS[scenario]
        times = np.arange(round(duration / H) + 1) * H
        x0 = [start.get(n, 0.0) for n in STATES]
        _references[key] = ref.contact_response(P, False, curves[use_map], CONTACTS, road, times, x0=x0)
    return _references[key]


class Host(LoggingHost):
    """One FMU2Slave instance, stepped by hand with the road held over each step."""

    def initialize(self, values):
        s = self.slave
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        for name, v in values.items():
            vr = [self.vr[name]]
            if isinstance(v, bool):
                s.setBoolean(vr, [v])
            elif isinstance(v, int):
                s.setInteger(vr, [v])
            else:
                s.setReal(vr, [float(v)])
        s.exitInitializationMode()

    def run(self, road, duration, reals, booleans=(), h=H):
        rows, flags = [], []
        n = round(duration / h)
        for k in range(n + 1):
            t = k * h
            rows.append(self.slave.getReal([self.vr[r] for r in reals]))
            flags.append(self.slave.getBoolean([self.vr[b] for b in booleans]) if booleans else [])
            if k == n:
                break
            self.slave.setReal([self.vr["road.z"]], [road_at(road, t)])
            self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return np.array(rows), np.array(flags, dtype=bool)


def co_simulation(fmu, scenario, use_map, reals=("hub.z", "body.z"), booleans=(), h=H, extra=None):
    road, start, duration = SCENARIOS[scenario]
    host = Host(fmu, scenario)
    host.initialize({**PARAMETERS, "damper.use_map": use_map, **start, **(extra or {})})
    out = host.run(road, duration, reals, booleans, h)
    host.slave.terminate()
    host.slave.freeInstance()
    return out


def road_table(road, duration):
    """fmpy's input table: a jump is two rows at the same time."""
    rows = []
    for (start, y), (end, _) in zip(road, road[1:] + [(duration, None)]):
        rows += [(start, y), (end, y)]
    return np.array(rows, dtype=[("time", np.float64), ("road.z", np.float64)])


def model_exchange(fmu, scenario, use_map, outputs=("hub.z", "body.z")):
    road, start, duration = SCENARIOS[scenario]
    r = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=duration, output_interval=H,
                     relative_tolerance=1e-10, input=road_table(road, duration),
                     start_values={**PARAMETERS, "damper.use_map": use_map, **start}, output=list(outputs))
    # Event instants are recorded twice (before and after): keep the grid.
    grid = np.arange(0.0, duration + H / 2, H)
    t, last = np.unique(r["time"][::-1], return_index=True)
    last = len(r) - 1 - last
    return grid, {n: np.interp(grid, t, r[n][last]) for n in outputs}


@pytest.fixture(scope="module")
def curves(shipped_map):
    return {False: ref.linear_curve(P["c_s"]), True: shipped_map[11]}


@pytest.mark.parametrize("use_map", [False, True])
@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_co_simulation_matches_the_event_located_reference(zqc, curves, scenario, use_map):
    want, switches = reference(scenario, use_map, curves)
    (got, flags) = co_simulation(zqc, scenario, use_map, booleans=("tyre.contact", "stop.rebound.engaged"))
    kinds = {kind for _, kind in switches}
    assert {"contact", "rebound"} <= kinds, f"the scenario leaves the road and meets the rebound stop: {kinds}"
    assert not flags[:, 0].all() and flags[:, 1].any(), "the FMU says so too"
    err = np.abs(got - want[:, [0, 3]]).max(axis=0)
    assert err.max() < 1e-7, f"hub.z, body.z differ by {err} m"


@pytest.mark.parametrize("use_map", [False, True])
@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_model_exchange_matches_the_event_located_reference(zqc, curves, scenario, use_map):
    grid, me = model_exchange(zqc, scenario, use_map)
    want, _ = reference(scenario, use_map, curves)
    assert len(want) == len(grid)
    for i, name in [(0, "hub.z"), (3, "body.z")]:
        err = np.abs(me[name] - want[:, i]).max()
        assert err < 1e-7, f"{name} differs by {err} m"


def test_momentum_changes_by_the_static_load_while_airborne(zqc):
    """Airborne, the only external dynamic force is -static_load (gravity, in equilibrium
    coordinates): the momentum m_u hub.v + m_s body.v falls at exactly that rate."""
    rows, flags = co_simulation(zqc, "drop", False, reals=("hub.v", "body.v", "tyre.load"),
                                booleans=("tyre.contact",), h=1e-4)
    momentum = P["m_u"] * rows[:, 0] + P["m_s"] * rows[:, 1]
    airborne = ~flags[:, 0]
    assert airborne[0] and airborne.sum() > 100 and not airborne[-1]
    # Steps that start and end airborne: the load is zero at both ends and in between.
    both = airborne[:-1] & airborne[1:]
    rate = np.diff(momentum)[both] / 1e-4
    np.testing.assert_allclose(rate, -STATIC_LOAD, rtol=1e-7)
    assert (rows[airborne, 2] == 0.0).all()


def potential(x, road):
    """Potential energy from the equilibrium's: gravity, springs with their static preloads, the tyre
    while compressed, the stops while engaged (the body free, so the suspension carries m_s g)."""
    x1, _, x2, xb, _ = x.T
    preload = P["m_s"] * G
    s, mount = x1 - x2, x2 - xb
    tyre = STATIC_LOAD / P["k_t"] + road - x1
    v = (P["m_u"] * G * x1 + P["m_s"] * G * xb
         + 0.5 * P["k_s"] * (s + preload / P["k_s"]) ** 2 - 0.5 * P["k_s"] * (preload / P["k_s"]) ** 2
         + 0.5 * P["k_tm"] * (mount + preload / P["k_tm"]) ** 2 - 0.5 * P["k_tm"] * (preload / P["k_tm"]) ** 2
         + 0.5 * P["k_t"] * np.maximum(tyre, 0.0) ** 2 - 0.5 * P["k_t"] * (STATIC_LOAD / P["k_t"]) ** 2)
    v += 0.5 * K_STOP * np.maximum(s - BUMP, 0.0) ** 2 + 0.5 * K_STOP * np.maximum(-s - REBOUND, 0.0) ** 2
    return v


def test_energy_is_kept_across_contact_changes(zqc):
    """The drop: kinetic plus potential energy plus what the shock absorber dissipated stays the
    energy of the raised car, through lift-off, landing, bounces and stop contacts."""
    names = STATES + ("damper.force", "damper.velocity")
    h = 1e-4
    rows, flags = co_simulation(zqc, "drop", False, reals=names, booleans=("tyre.contact",), h=h)
    x = rows[:, :5]
    kinetic = 0.5 * P["m_u"] * x[:, 1] ** 2 + 0.5 * P["m_s"] * x[:, 4] ** 2
    power = rows[:, 5] * rows[:, 6]
    assert (power >= -1e-9).all(), "a shock absorber only dissipates"
    # Simpson's rule over pairs of steps (the power is smooth between the located switches).
    dissipated = np.concatenate([[0.0], np.cumsum(h / 3 * (power[:-2:2] + 4 * power[1:-1:2] + power[2::2]))])
    total = (kinetic + potential(x, 0.0))[::2] + dissipated
    start = total[0]
    # Raised, the car gains m g h and the tyre gives up its static compression's energy.
    raised = (P["m_u"] + P["m_s"]) * G * RAISED - STATIC_LOAD ** 2 / (2 * P["k_t"])
    assert abs(start - raised) < 1e-9 * start
    changes = np.count_nonzero(np.diff(flags[:, 0].astype(int)))
    assert not flags[0, 0] and changes >= 1, "it starts in the air and lands"
    drift = np.abs(total - start).max()
    assert drift < 1e-5 * start, f"energy drifts by {drift} J of {start} J"


def test_no_chattering_on_a_wheel_that_comes_to_rest(zqc):
    """After the drop the wheel lands, bounces a few times and stays down: a handful of contact
    changes, none in the last half of the run; at rest on the road, the contact never opens."""
    for use_map in (False, True):
        _, flags = co_simulation(zqc, "drop", use_map, reals=("hub.z",), booleans=("tyre.contact",))
        changes = np.flatnonzero(np.diff(flags[:, 0].astype(int)))
        assert 1 <= len(changes) <= 10, changes
        assert changes[-1] * H < 0.5
    host = Host(zqc, "rest")
    host.initialize({**PARAMETERS, "damper.use_map": True})
    rows, flags = host.run([(0.0, 0.0)], 2.0, ("hub.z", "tyre.load"), ("tyre.contact",))
    host.slave.freeInstance()
    assert flags.all() and (rows[:, 1] == STATIC_LOAD).all()


def test_model_exchange_events_are_few_at_rest_and_after_landing(zqc):
    r = simulate_fmu(zqc, fmi_type="ModelExchange", stop_time=1.0, output_interval=H,
                     relative_tolerance=1e-10, start_values={**PARAMETERS, "hub.z": RAISED,
                                                             "mount.z": RAISED, "body.z": RAISED},
                     output=["hub.z", "tyre.contact"])
    events = len(r) - len(np.unique(r["time"]))
    assert 2 <= events < 100, events
    late = r["time"] > 0.5
    assert r["tyre.contact"][late].all()


def test_defaults_leave_the_papers_model(zqc):
    md = read_model_description(zqc)
    start = {v.name: v.start for v in md.modelVariables}
    assert start["tyre.can_lift"] == "false" and float(start["g"]) == 9.81
    assert float(start["stop.bump.clearance"]) == 1.0 and float(start["stop.rebound.clearance"]) == 1.0
    assert float(start["stop.bump.k"]) == 0.0 and float(start["stop.rebound.k"]) == 0.0
    # The paper's step response: the linear tyre pulls, the stops stay away.
    times = np.arange(501) * H
    host = Host(zqc, "defaults")
    host.initialize({})
    rows, flags = host.run([(0.0, 0.01)], 0.5, ("hub.z", "tyre.load", "stop.force", "tyre.static_load"),
                           ("tyre.contact", "stop.bump.engaged", "stop.rebound.engaged"))
    host.slave.freeInstance()
    exact = ref.step_response(P, False, times)[:, 0]
    assert np.abs(rows[1:, 0] - exact[1:]).max() < 1e-8
    assert (rows[:, 2] == 0).all() and flags[:, 0].all() and not flags[:, 1:].any()
    np.testing.assert_allclose(rows[:, 3], STATIC_LOAD, rtol=1e-15)


def test_bad_contact_values_are_refused_with_the_rule(zqc):
    host = Host(zqc, "bad")
    s = host.slave
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for name, value in [("stop.bump.clearance", -0.01), ("stop.rebound.k", -1.0), ("g", 0.0),
                        ("rig.preload", -5.0)]:
        with pytest.raises(Exception):
            s.setReal([host.vr[name]], [value])
        assert name in host.messages[-1] and f"{value:g}" in host.messages[-1], host.messages[-1]
    s.freeInstance()


def test_the_rig_preload_sets_the_static_load(zqc):
    host = Host(zqc, "rig")
    host.initialize({"body_fixed": True, "rig.preload": 1000.0})
    load = host.slave.getReal([host.vr["tyre.static_load"]])[0]
    host.slave.freeInstance()
    assert load == pytest.approx(P["m_u"] * G + 1000.0, rel=1e-15)


# The corner on a body held still is the quarter car on the rig (body fixed) with the corner's static
# load: its own three scenarios, the drop being the road falling away 15 mm under a corner at rest
# (50 mm would leave the wheel hanging on its rebound stop above the road).
CORNER_LOAD = P["m_u"] * G + 1500.0
CORNER_SCENARIOS = {
    "drop": ([(0.0, -0.015)], 1.0),
    "kerb": (SCENARIOS["kerb"][0], 1.0),
    "pothole": (SCENARIOS["pothole"][0], 1.0),
}


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("scenario", list(CORNER_SCENARIOS))
def test_the_corner_lifts_and_stops_like_the_quarter_car_on_the_rig(corner, curves, scenario, interface):
    road, duration = CORNER_SCENARIOS[scenario]
    values = {**PARAMETERS, "tyre.static_load": CORNER_LOAD}
    times = np.arange(round(duration / H) + 1) * H
    key = ("corner", scenario)
    if key not in _references:
        k = dict(CONTACTS, static_load=CORNER_LOAD)
        _references[key] = ref.contact_response(P, True, curves[False], k, road, times)
    want, switches = _references[key]
    assert "contact" in {kind for _, kind in switches}, "the wheel leaves the road"
    if interface == "CoSimulation":
        host = Host(corner, "corner")
        host.initialize(values)
        got, flags = host.run(road, duration, ("hub.z", "tyre.load"), ("tyre.contact",))
        host.slave.freeInstance()
        hub = got[:, 0]
        assert (got[:, 1] >= 0).all() and (got[~flags[:, 0], 1] == 0).all(), "airborne, the load is 0"
    else:
        r = simulate_fmu(corner, fmi_type="ModelExchange", stop_time=duration, output_interval=H,
                         relative_tolerance=1e-10, input=road_table(road, duration), start_values=values,
                         output=["hub.z"])
        t, last = np.unique(r["time"][::-1], return_index=True)
        hub = np.interp(times, t, r["hub.z"][len(r) - 1 - last])
    err = np.abs(hub - want[:, 0]).max()
    assert err < 1e-7, f"hub.z differs by {err} m"


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_contact_flags_start_from_the_start_values_in_both_interfaces(zqc, standard, fmi_type):
    """The Booleans are latched from the state: a start off the road, or on a stop, reads so at
    t = 0, after the end of initialization (Co-Simulation) or the host's first event iteration
    (Model Exchange), as the equilibrium start reads on the road and off the stops."""
    path = zqc if standard == "fmi2" else str(pathlib.Path(zqc).parent / "fmi3" / pathlib.Path(zqc).name)
    flags = ["tyre.contact", "stop.bump.engaged", "stop.rebound.engaged"]
    compressed = BUMP + 0.005
    for start, want in [({"hub.z": RAISED, "mount.z": RAISED, "body.z": RAISED}, [False, False, False]),
                        ({"mount.z": -compressed, "body.z": -compressed}, [True, True, False]),
                        ({"mount.z": REBOUND + 0.005, "body.z": REBOUND + 0.005}, [True, False, True]),
                        ({}, [True, False, False])]:
        r = simulate_fmu(path, fmi_type=fmi_type, stop_time=H, output_interval=H, relative_tolerance=1e-10
                         if fmi_type == "ModelExchange" else None, start_values={**PARAMETERS, **start},
                         output=flags)
        assert [bool(r[f][0]) for f in flags] == want, (start, r[0])

"""The adjustable damper of ZenerQuarterCar.fmu through fmpy: the map's curve read back, setting
changes during a run, every bad map, accuracy against scipy's Radau, and the linear limit."""
import pathlib

import numpy as np
import pytest

import reference as ref
from host import LoggingHost

P = ref.TABLE_1
H = 1e-3


class Host(LoggingHost):
    """A quarter car with the damper map, through one logging FMU2Slave instance."""

    def initialize(self, use_map=True, setting=11, body_fixed=True, map_name=None, **reals):
        s = self.slave
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setBoolean([self.vr["damper.use_map"], self.vr["body_fixed"]], [use_map, body_fixed])
        s.setInteger([self.vr["damper.setting"]], [setting])
        if map_name is not None:
            s.setString([self.vr["damper.map"]], [map_name])
        for name, value in reals.items():
            s.setReal([self.vr[name]], [value])
        s.exitInitializationMode()

    def run(self, road, t0=0.0, names=("hub.z",)):
        out = []
        vr_road, vr_out = self.vr["road.z"], [self.vr[n] for n in names]
        for k, y in enumerate(road):
            self.slave.setReal([vr_road], [float(y)])
            self.slave.doStep(currentCommunicationPoint=t0 + k * H, communicationStepSize=H)
            out.append(self.slave.getReal(vr_out))
        return np.array(out)

    def free(self):
        self.slave.freeInstance()


def sine_road(amplitude, f, duration):
    t = np.arange(round(duration / H)) * H
    return amplitude * np.sin(2 * np.pi * f * t)


@pytest.mark.parametrize("setting", [0, 11, 22])
def test_damper_force_follows_the_map(zqc, shipped_map, setting):
    host = Host(zqc)
    host.initialize(setting=setting, body_fixed=True)
    road = np.concatenate([sine_road(0.03, 4.0, 0.5), sine_road(0.01, 18.0, 0.5)])
    v, f = host.run(road, names=("damper.velocity", "damper.force")).T
    host.free()
    curve = shipped_map[setting]
    want = np.array([ref.damper_force(curve, x) for x in v])
    np.testing.assert_allclose(f, want, rtol=1e-9, atol=1e-9)
    knees = (curve["v_comp_knee"], -curve["v_reb_knee"])
    assert (v > knees[0]).any() and (v < knees[1]).any() and ((v > 0) & (v < knees[0])).any(), \
        "the run covers every piece of the curve"


def test_setting_changes_during_a_run(zqc, shipped_map):
    road = sine_road(0.02, 6.0, 0.6)
    names = ("hub.z", "hub.v", "mount.z", "damper.velocity", "damper.force")
    straight = Host(zqc, "straight")
    straight.initialize(setting=11)
    a = straight.run(road[:300], names=names)
    switched = Host(zqc, "switched")
    switched.initialize(setting=11)
    b = switched.run(road[:300], names=names)
    assert np.array_equal(a, b)
    switched.slave.setInteger([switched.vr["damper.setting"]], [0])
    after_set = switched.slave.getReal([switched.vr[n] for n in ("hub.z", "hub.v", "mount.z")])
    assert np.array_equal(after_set, b[-1][:3]), "setting the input changes no state"
    c = switched.run(road[300:], t0=300 * H, names=names)
    d = straight.run(road[300:], t0=300 * H, names=names)
    # From the next step on the force follows the softest curve, and the motion departs.
    force = np.array([ref.damper_force(shipped_map[0], v) for v in c[:, 3]])
    np.testing.assert_allclose(c[:, 4], force, rtol=1e-9, atol=1e-9)
    assert np.abs(c[:, 0] - d[:, 0]).max() > 1e-4
    for h in (straight, switched):
        h.free()


def write_map(tmp_path, text, name="map.csv"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def good_map_text(shipped_map):
    lines = ["setting," + ",".join(ref.MAP_COLUMNS)]
    for s in range(23):
        lines.append(",".join([str(s)] + [repr(shipped_map[s][c]) for c in ref.MAP_COLUMNS]))
    return lines


BAD_MAPS = [
    # (how to break the good map's lines, fragments of the message: line and problem)
    (lambda l: ["setting,c_low"] + l[1:], ["line 1", "header is 'setting,c_low'"]),
    (lambda l: l[:5] + l[6:], ["setting 4 is missing"]),
    (lambda l: l + [l[3]], ["line 25", "setting 2 appears again (first on line 4)"]),
    (lambda l: l[:2] + ["1,-400,0.1,140,600,0.12,210"] + l[3:], ["line 3", "c_comp_low = -400 must be finite and > 0"]),
    (lambda l: l[:2] + ["1,400,0.1,inf,600,0.12,210"] + l[3:], ["line 3", "c_comp_high = inf"]),
    (lambda l: l[:2] + ["1,400,0.1,nan,600,0.12,210"] + l[3:], ["line 3", "c_comp_high = NaN"]),
    (lambda l: l[:2] + ["1,400,0,140,600,0.12,210"] + l[3:], ["line 3", "v_comp_knee = 0"]),
    (lambda l: l[:2] + ["1,400,0.1,140,600,-0.12,210"] + l[3:], ["line 3", "v_reb_knee = -0.12"]),
    (lambda l: l[:2] + ["1,400,0.1,140,600,0.12"] + l[3:], ["line 3", "6 fields, expected 7"]),
]


@pytest.mark.parametrize("case", range(len(BAD_MAPS)))
def test_a_bad_map_fails_initialization_naming_file_line_and_problem(zqc, shipped_map, tmp_path, case):
    breaker, fragments = BAD_MAPS[case]
    path = write_map(tmp_path, "\n".join(breaker(good_map_text(shipped_map))) + "\n")
    host = Host(zqc)
    with pytest.raises(Exception):
        host.initialize(map_name=path)
    message = host.messages[-1]
    assert "fmi2ExitInitializationMode" in message and path in message, message
    for f in fragments:
        assert f in message, message
    host.free()


def test_an_unreadable_map_and_bad_resource_locations(zqc, tmp_path):
    host = Host(zqc)
    missing = str(tmp_path / "nowhere.csv")
    with pytest.raises(Exception):
        host.initialize(map_name=missing)
    assert missing in host.messages[-1] and "cannot be read" in host.messages[-1]
    host.free()
    # A resource location that is no file: URI is refused by fmi2Instantiate.
    bad = Host(zqc, resource_uri="http://example.invalid/resources")
    assert not bad.slave.component
    assert "not a file: URI" in bad.messages[-1]
    # One that points nowhere gives no resources folder: the relative default map cannot be found.
    nowhere = Host(zqc, resource_uri=pathlib.Path(tmp_path, "none").as_uri())
    with pytest.raises(Exception):
        nowhere.initialize()
    assert "damper.map 'damper_map.csv' is relative to the resources folder" in nowhere.messages[-1]
    nowhere.free()


def test_a_good_map_given_by_absolute_path_works(zqc, shipped_map, tmp_path):
    path = write_map(tmp_path, "\n".join(good_map_text(shipped_map)) + "\n")
    (own, shipped) = (Host(zqc, "own"), Host(zqc, "shipped"))
    own.initialize(map_name=path)
    shipped.initialize()
    road = sine_road(0.02, 5.0, 0.2)
    assert np.array_equal(own.run(road), shipped.run(road))
    for h in (own, shipped):
        h.free()


@pytest.mark.parametrize("setting", [0, 11, 22])
def test_step_response_with_the_map_matches_radau(zqc, shipped_map, setting):
    for body_fixed in (True, False):
        host = Host(zqc)
        host.initialize(setting=setting, body_fixed=body_fixed)
        road = np.full(1000, 0.01)
        got = host.run(road)[:, 0]
        host.free()
        want = ref.nonlinear_response(P, body_fixed, shipped_map[setting], road, H)[1:]
        assert np.abs(got - want).max() < 1e-7


@pytest.mark.parametrize("setting", [0, 11, 22])
def test_random_road_with_the_map_matches_radau(zqc, shipped_map, setting):
    road = ref.iso8608_road("C", 20.0, 2.0, H, seed=8608)
    host = Host(zqc)
    host.initialize(setting=setting, body_fixed=False)
    got = host.run(road)[:, 0]
    host.free()
    want = ref.nonlinear_response(P, False, shipped_map[setting], road, H)[1:]
    assert np.abs(got - want).max() < 1e-7
    assert np.abs(want).max() > 5e-3, "a real excursion"


def test_a_linear_map_equals_the_linear_damper(zqc, tmp_path):
    c = 3000.0
    lines = ["setting," + ",".join(ref.MAP_COLUMNS)] + [f"{s},{c},0.1,{c},{c},0.1,{c}" for s in range(23)]
    path = write_map(tmp_path, "\n".join(lines) + "\n")
    road = ref.iso8608_road("C", 20.0, 1.0, H, seed=1)
    mapped, linear = Host(zqc, "mapped"), Host(zqc, "linear")
    mapped.initialize(map_name=path, body_fixed=False)
    linear.initialize(use_map=False, body_fixed=False, c_s=c)
    a, b = mapped.run(road, names=("hub.z", "body.z")), linear.run(road, names=("hub.z", "body.z"))
    assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()
    for h in (mapped, linear):
        h.free()


def test_analysis_uses_the_settings_low_speed_coefficient(zqc, shipped_map):
    host = Host(zqc)
    host.initialize(setting=5, body_fixed=True)
    vr = host.vr
    f5 = host.slave.getReal([vr["analysis.f_hub"]])[0]
    host.slave.setInteger([vr["damper.setting"]], [20])
    f20 = host.slave.getReal([vr["analysis.f_hub"]])[0]
    host.free()
    for setting, f in ((5, f5), (20, f20)):
        curve = shipped_map[setting]
        c_s = 0.5 * (curve["c_comp_low"] + curve["c_reb_low"])
        assert f == pytest.approx(ref.modes(dict(P, c_s=c_s), True)[0][0], rel=1e-9)
    assert f20 > f5


def test_serialized_state_with_the_map_continues_bit_identically(zqc):
    road = ref.iso8608_road("C", 20.0, 0.6, H, seed=3)
    first = Host(zqc, "first")
    first.initialize(setting=4, body_fixed=False)
    first.run(road[:300])
    data = first.slave.serializeFMUstate(first.slave.getFMUstate())
    straight = first.run(road[300:], t0=300 * H, names=("hub.z", "damper.force"))
    second = Host(zqc, "second")
    second.slave.setFMUstate(second.slave.deSerializeFMUstate(data))
    resumed = second.run(road[300:], t0=300 * H, names=("hub.z", "damper.force"))
    assert np.array_equal(straight, resumed)
    for h in (first, second):
        h.free()

"""Ride campaigns on Dask (examples/ride/campaign): the campaign file's rules, the same numbers to the
bit in the Rust sweep, a LocalCluster and a separate `dask scheduler` with two `dask worker`
processes on loopback, a worker killed in the middle of a run, an interrupted runner resumed, and
the book's command. Every process is bounded in time and killed at the end."""
import csv
import itertools
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import psutil
import pytest

import docs

ROOT = pathlib.Path(__file__).resolve().parents[2]
CAMPAIGN_DIR = ROOT / "examples" / "ride" / "campaign"
RUNNER = CAMPAIGN_DIR / "ride_campaign.py"
FMUS = ROOT / "target" / "fmu"
sys.path.insert(0, str(CAMPAIGN_DIR))
import ride_campaign as rc  # noqa: E402

DASK = pathlib.Path(sys.executable).parent / "dask"
METRICS = rc.RESULT_COLUMNS
LADEN = {"body.mass": 1500.0, "body.pitch_inertia": 2250.0}


def write_campaign(path, *, settings, classes=("C",), speeds=(20.0,), seeds=(2026,), duration=20.0,
                   vehicles=None, name="test"):
    lines = [f'name = "{name}"', "[run]", f"duration = {duration!r}", "settle = 2.0", "step = 0.00025",
             "[grid]", f"settings = {list(settings)}", f"classes = {json.dumps(list(classes))}",
             f"speeds = {list(speeds)}", f"seeds = {list(seeds)}"]
    for variant, values in (vehicles or {}).items():
        lines.append(f"[vehicles.{variant}]")
        lines += [f'"{k}" = {v!r}' for k, v in values.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def runner(campaign, out, *args, timeout=300):
    """The runner as a user starts it; its output."""
    proc = subprocess.run([sys.executable, str(RUNNER), str(campaign), "--out", str(out), "--no-progress",
                           *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def table(out):
    with open(pathlib.Path(out) / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def reference(campaign_file, ride_binary):
    """Every task's metrics from its worker command, run here with no Dask: {task: result}."""
    from concurrent.futures import ThreadPoolExecutor
    tasks = rc.tasks(rc.load_campaign(campaign_file, FMUS))
    with ThreadPoolExecutor(2) as pool:
        results = pool.map(lambda t: rc.run_command(t, ride_binary, FMUS), tasks)
    return {t["task"]: r for t, r in zip(tasks, results)}


def assert_same_bits(row, result, where):
    for column in METRICS:
        a, b = float(row[column]), float(result[column])
        assert a == b or (np.isnan(a) and np.isnan(b)), f"{where}: {column} {row[column]} != {result[column]!r}"
        assert row[column] == repr(b), f"{where}: {column} written as {row[column]}, not {b!r}"


class Cluster:
    """`dask scheduler` and `dask worker` processes on 127.0.0.1, the scheduler on a free port (port
    0, the address read from its scheduler file), each worker with one thread and no nanny (so that
    killing one kills it)."""

    def __init__(self, tmp, workers=2):
        self.procs = []
        self.tmp = tmp
        file = tmp / "scheduler.json"
        self.scheduler = self._start("scheduler", [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                                    "--no-dashboard", "--scheduler-file", str(file)])
        deadline = time.monotonic() + 60
        while not file.exists() or not file.read_text().strip():
            assert self.scheduler.poll() is None, (tmp / "scheduler.log").read_text()
            assert time.monotonic() < deadline, "the scheduler wrote no scheduler file in 60 s"
            time.sleep(0.05)
        time.sleep(0.1)
        self.address = json.loads(file.read_text())["address"]
        assert self.address.startswith("tcp://127.0.0.1:")
        self.workers = [self._start(f"w{i}", [str(DASK), "worker", self.address, "--nthreads", "1",
                                              "--no-nanny", "--no-dashboard", "--host", "127.0.0.1",
                                              "--name", f"w{i}", "--local-directory", str(tmp / f"w{i}")])
                        for i in range(workers)]
        from distributed import Client
        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(workers, timeout=60)
            self.names = {w["name"]: a for a, w in client.scheduler_info()["workers"].items()}

    def _start(self, name, argv):
        log = open(self.tmp / f"{name}.log", "w")
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.procs.append(p)
        return p

    def close(self):
        for p in reversed(self.procs):
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(timeout=30)


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    yield c
    c.close()


# ---------------------------------------------------------------------------------------------------
# The campaign file


@pytest.mark.parametrize("text, message", [
    ('[grid]\nsettings = [23]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]',
     "grid.settings: 23 must be an integer 0 to 22"),
    ('[grid]\nsettings = [1]\nclasses = ["E"]\nspeeds = [20]\nseeds = [1]',
     "grid.classes: 'E' must be one of A, B, C, D"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [-20]\nseeds = [1]',
     "grid.speeds = -20: must be a speed in m/s > 0"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [-1]',
     "grid.seeds: -1 must be an integer 0 to 2^64-1"),
    ('[grid]\nsettings = [1, 1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]',
     "grid.settings = [1, 1]: lists a value twice"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]',
     "[grid] needs seeds"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]\nspeed = 3',
     "[grid]: unknown key 'speed' (allowed: settings, classes, speeds, seeds)"),
    ('[run]\nduration = 10.0\nsettle = 10.0\n[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]',
     "run.settle = 10.0: must be a number of seconds >= 0 and < run.duration (10.0)"),
    ('[run]\nexchange = "jacobi"\n[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]',
     "run.exchange = 'jacobi': must be one of in-order, after-step"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]\n[vehicles.x]\n"body.masss" = 1',
     "vehicles.x: 'body.masss' is not a Real parameter of VehicleBody (its Real parameters: mass, "),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]\n[vehicles.x]\n"corner.tyre.static_load" = 1',
     "vehicles.x: 'corner.tyre.static_load' is set by the ride master"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]\n[vehicles.x]\n"mass" = 1',
     "vehicles.x: 'mass' must be body.NAME (VehicleBody) or corner.NAME"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]\n[vehicles.x]\n"body.mass" = "heavy"',
     "vehicles.x.body.mass = 'heavy': must be a finite number"),
    ('[grid]\nsettings = [1]\nclasses = ["C"]\nspeeds = [20]\nseeds = [1]\n[grids]',
     "unknown key 'grids' (allowed: name, run, grid, vehicles)"),
])
def test_a_wrong_campaign_file_is_refused_naming_the_value_and_the_rule(tmp_path, text, message):
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(rc.CampaignError) as e:
        rc.load_campaign(path, FMUS)
    assert message in str(e.value)


@pytest.mark.parametrize("assignment, message", [
    ("body.masss=3", 'body.masss: VehicleBody has no variable named "masss"'),
    ("corner.tyre.static_load=3", "corner.tyre.static_load: set by the master"),
    ("body.heave.z=0.1", "body.heave.z: not a Real parameter of VehicleBody"),
    ("mass=3", "--set mass=3: must be body.NAME=VALUE or corner.NAME=VALUE, VALUE a finite number"),
    ("body.mass=nan", "--set body.mass=nan: must be body.NAME=VALUE or corner.NAME=VALUE"),
    ("body.mass=-3", "'mass' = -3 is outside its range (0, inf)"),
])
def test_the_worker_command_refuses_a_wrong_variant_naming_it(ride_binary, assignment, message):
    proc = subprocess.run([ride_binary, "--setting", "11", "--json", "--duration", "1", "--settle", "0",
                           "--set", assignment], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and message in proc.stderr, proc.stderr
    assert proc.stdout == ""


def test_the_runner_and_the_master_agree_on_what_a_variant_cannot_set():
    source = (ROOT / "examples" / "ride" / "src" / "master.rs").read_text()
    listed = re.search(r"pub const MASTER_SET: \[&str; \d+\] = \[(.*?)\];", source, re.S).group(1)
    assert set(re.findall(r'"([^"]+)"', listed)) == rc.MASTER_SET


def test_yaml_and_toml_give_the_same_tasks(tmp_path):
    toml = write_campaign(tmp_path / "c.toml", settings=[3, 9], classes=["A", "D"], seeds=[5],
                          vehicles={"laden": LADEN})
    yaml = tmp_path / "c.yaml"
    yaml.write_text('name: test\nrun: {duration: 20.0, settle: 2.0, step: 0.00025}\n'
                    'grid: {settings: [3, 9], classes: [A, D], speeds: [20.0], seeds: [5]}\n'
                    'vehicles: {laden: {body.mass: 1500.0, body.pitch_inertia: 2250.0}}\n')
    assert rc.tasks(rc.load_campaign(toml, FMUS)) == rc.tasks(rc.load_campaign(yaml, FMUS))


def test_the_tasks_are_the_grid_each_with_a_stable_id(tmp_path):
    c = rc.load_campaign(write_campaign(tmp_path / "c.toml", settings=[0, 5, 22], classes=["B", "C"],
                                        speeds=[10.0, 40.0], seeds=[1, 2, 3],
                                        vehicles={"unladen": {}, "laden": LADEN}), FMUS)
    tasks = rc.tasks(c)
    grid = set(itertools.product(["unladen", "laden"], [0, 5, 22], ["B", "C"], [10.0, 40.0], [1, 2, 3]))
    assert {(t["variant"], t["setting"], t["class"], t["speed_m/s"], t["seed"]) for t in tasks} == grid
    assert len(tasks) == len(grid) == len({t["task"] for t in tasks})
    assert [t["task"] for t in rc.tasks(c)] == [t["task"] for t in tasks]
    longer = dict(c, duration=30.0)
    assert not {t["task"] for t in rc.tasks(longer)} & {t["task"] for t in tasks}


def test_an_incomplete_last_line_is_dropped_and_a_foreign_table_refused(tmp_path, capsys):
    path = tmp_path / "results.csv"
    path.write_text("task,b\nx1,2\nx3,")
    assert list(rc.read_table(path, ["task", "b"])) == ["x1"]
    assert path.read_text() == "task,b\nx1,2\n"
    assert "dropping an incomplete last line (3 bytes" in capsys.readouterr().err
    with pytest.raises(rc.CampaignError, match="its columns are not this campaign's"):
        rc.read_table(path, ["task", "c"])
    path.write_text("task,b\nx1,2\nx1,3\n")
    with pytest.raises(rc.CampaignError, match="task x1 appears twice"):
        rc.read_table(path, ["task", "b"])


# ---------------------------------------------------------------------------------------------------
# The same numbers everywhere


def test_the_sweep_a_local_cluster_and_a_separate_cluster_give_the_same_bits(cluster, ride_binary, tmp_path):
    settings = [0, 11, 22]
    file = write_campaign(tmp_path / "c.toml", settings=settings, vehicles={"unladen": {}, "laden": LADEN})
    local = runner(file, tmp_path / "local")
    assert "6 tasks, 0 already in" in local.stdout
    # The book's cluster command, with this cluster's address and the test's file and folder.
    shown = re.findall(r"^bash scripts/campaign.sh \S+ --scheduler tcp://SCHEDULER:8786$",
                       docs.section("## On a cluster"), re.M)
    assert shown == ["bash scripts/campaign.sh examples/ride/campaign/example.toml --scheduler tcp://SCHEDULER:8786"]
    argv = shown[0].replace("examples/ride/campaign/example.toml", str(file)).replace(
        "tcp://SCHEDULER:8786", cluster.address).split()
    remote = subprocess.run(argv + ["--out", str(tmp_path / "remote"), "--no-progress"], capture_output=True,
                            text=True, timeout=300, cwd=ROOT)
    assert remote.returncode == 0, remote.stdout + remote.stderr
    # The Rust sweep, in-process threads, for each variant: ride.csv has every number to the bit.
    sweeps = {}
    for variant, values in (("unladen", {}), ("laden", LADEN)):
        sets = [a for k, v in values.items() for a in ("--set", f"{k}={v!r}")]
        subprocess.run([ride_binary, "--duration", "20", "--threads", "2", "--out", str(tmp_path / variant),
                        *sets], check=True, capture_output=True, timeout=300)
        with open(tmp_path / variant / "ride.csv", newline="") as f:
            sweeps[variant] = {int(r["setting"]): r for r in csv.DictReader(f)}
    tasks = {t["task"]: t for t in rc.tasks(rc.load_campaign(file, FMUS))}
    for name, rows in (("LocalCluster", table(tmp_path / "local")), ("scheduler", table(tmp_path / "remote"))):
        assert sorted(r["task"] for r in rows) == sorted(tasks)
        for row in rows:
            t = tasks[row["task"]]
            assert (row["variant"], int(row["setting"]), row["class"], float(row["speed_m/s"]),
                    int(row["seed"])) == (t["variant"], t["setting"], "C", 20.0, 2026)
            assert_same_bits(row, sweeps[t["variant"]][t["setting"]], f"{name}, {t['variant']} {t['setting']}")
            for k, v in LADEN.items():
                start = rc.load_campaign(file, FMUS)["parameters"][k]
                assert float(row[k]) == (v if t["variant"] == "laden" else start)
    workers = {r["worker"] for r in table(tmp_path / "remote")}
    assert workers <= set(cluster.names.values()) and len(workers) == 2, workers


def test_a_killed_worker_leaves_every_task_with_exactly_one_result(cluster, ride_binary, tmp_path):
    file = write_campaign(tmp_path / "c.toml", settings=list(range(0, 23, 2)), duration=5.0)
    expected = reference(file, ride_binary)
    proc = subprocess.Popen([sys.executable, str(RUNNER), str(file), "--out", str(tmp_path / "out"),
                             "--no-progress", "--scheduler", cluster.address],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT)
    try:
        # Freeze the ride process the first worker is running (so that it is caught in the middle
        # of a task, whatever the timing), then kill the worker and that process.
        victim = psutil.Process(cluster.workers[0].pid)
        deadline = time.monotonic() + 120
        frozen = None
        while frozen is None:
            assert time.monotonic() < deadline, "worker w0 started no ride process in 120 s"
            for child in victim.children(recursive=True):
                try:
                    if pathlib.Path(child.exe()).name == "ride":
                        child.suspend()
                        frozen = child
                        break
                except psutil.NoSuchProcess:
                    continue
            time.sleep(0.005)
        argv = frozen.cmdline()
        caught = (int(argv[argv.index("--setting") + 1]), int(argv[argv.index("--seed") + 1]))
        victim.kill()
        frozen.kill()
        out, _ = proc.communicate(timeout=300)
    finally:
        proc.kill()
    assert proc.returncode == 0, out
    rows = table(tmp_path / "out")
    assert sorted(r["task"] for r in rows) == sorted(expected), "not exactly one result per task"
    for row in rows:
        assert_same_bits(row, expected[row["task"]], f"task {row['task']}")
    survivor = cluster.names["w1"]
    again = [r for r in rows if (int(r["setting"]), int(r["seed"])) == caught]
    assert len(again) == 1 and again[0]["worker"] == survivor, (caught, again)


def test_an_interrupted_campaign_resumes_running_only_what_the_table_lacks(ride_binary, tmp_path):
    file = write_campaign(tmp_path / "c.toml", settings=list(range(0, 23, 2)), seeds=[1, 2, 3], duration=10.0)
    total = len(rc.tasks(rc.load_campaign(file, FMUS)))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, str(RUNNER), str(file), "--out", str(out), "--no-progress",
                             "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT)
    try:
        deadline = time.monotonic() + 120
        results = out / "results.csv"
        while not results.exists() or results.read_text().count("\n") < 1 + 5:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "fewer than 5 results in 120 s"
            time.sleep(0.01)
        proc.send_signal(signal.SIGINT)  # Ctrl-C
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, stdout + stderr
    before = results.read_text()
    done = [r["task"] for r in table(out)]
    assert 5 <= len(done) < total, (len(done), total)
    assert f"interrupted: {len(done)} of {total} tasks are in {results}" in stderr
    assert len(set(done)) == len(done)

    # Without --resume nothing is overwritten.
    refused = subprocess.run([sys.executable, str(RUNNER), str(file), "--out", str(out)], capture_output=True,
                             text=True, timeout=120, cwd=ROOT)
    assert refused.returncode == 2 and "exists: --resume completes it" in refused.stderr
    assert results.read_text() == before

    resumed = runner(file, out, "--resume", "--workers", "2")
    assert f"{total} tasks, {len(done)} already in {results}, running {total - len(done)}" in resumed.stdout
    after = results.read_text()
    assert after.startswith(before), "the resumed run changed rows it had"
    rows = table(out)
    tasks = [r["task"] for r in rows]
    assert len(tasks) == len(set(tasks)) == total
    assert set(tasks[len(done):]) == {t["task"] for t in rc.tasks(rc.load_campaign(file, FMUS))} - set(done)
    expected = reference(file, ride_binary)
    for row in rows:
        assert_same_bits(row, expected[row["task"]], f"task {row['task']}")
    again = runner(file, out, "--resume")
    assert f"running 0" in again.stdout and results.read_text() == after


def test_readme_campaign_file_is_a_valid_campaign(tmp_path):
    section = docs.section("## The campaign file")
    path = tmp_path / "shown.toml"
    path.write_text(re.search(r"```toml\n(.*?)```", section, re.S).group(1))
    c = rc.load_campaign(path, FMUS)
    assert c["variants"] == {"unladen": {}, "laden": {"body.mass": 1500.0, "corner.k_t": 400000.0}}
    assert len(rc.tasks(c)) == 5 * 2 * 2 * 2 * 2
    example = rc.load_campaign(CAMPAIGN_DIR / "example.toml", FMUS)
    assert {k: c[k] for k in ("run", "settings", "classes", "speeds", "seeds") if k in c} == \
        {k: example[k] for k in ("run", "settings", "classes", "speeds", "seeds") if k in example}


def pareto(points):
    """The test's own dominance: settings whose (comfort, holding) no other beats in both."""
    keys = list(points)
    p = np.array([points[k] for k in keys])
    keep = [k for k, (c, h) in zip(keys, p)
            if not np.any((p[:, 0] <= c) & (p[:, 1] <= h) & ((p[:, 0] < c) | (p[:, 1] < h)))]
    return sorted(keep)


def test_readme_campaign_command_writes_the_table_the_summary_and_the_plot(ride_binary):
    section = docs.section("## A campaign on this machine")
    command = re.search(r"```sh\n(.*?)\n```", section, re.S).group(1).split("#")[0].strip()
    assert command == "bash scripts/campaign.sh"
    out = ROOT / "target" / "campaign" / "example"
    kept = out.with_name("example.kept-by-test")
    if out.exists():
        shutil.rmtree(kept, ignore_errors=True)
        out.rename(kept)
    try:
        proc = subprocess.run(command.split(), capture_output=True, text=True, timeout=600, cwd=ROOT)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        # It says which binary it builds, and after the README's `cargo run --release --example
        # ride` (scripts/test.sh ran it) that binary is up to date: nothing is compiled again.
        assert "campaign.sh: the ride binary (cargo build --release --example ride)" in proc.stderr
        assert "Compiling" not in proc.stderr, proc.stderr
        campaign = rc.load_campaign(CAMPAIGN_DIR / "example.toml", FMUS)
        tasks = rc.tasks(campaign)
        rows = table(out)
        assert sorted(r["task"] for r in rows) == sorted(t["task"] for t in tasks)
        assert f"{len(tasks)} of {len(tasks)} tasks in {out / 'results.csv'}" in proc.stdout
        with open(out / "summary.csv", newline="") as f:
            summary = list(csv.DictReader(f))
        assert len(summary) == len(campaign["variants"]) * len(campaign["classes"]) * len(campaign["speeds"])
        for s in summary:
            mine = [r for r in rows if (r["variant"], r["class"], float(r["speed_m/s"])) ==
                    (s["variant"], s["class"], float(s["speed_m/s"]))]
            means = {}
            for setting in campaign["settings"]:
                runs = [r for r in mine if int(r["setting"]) == setting]
                assert len(runs) == len(campaign["seeds"])
                means[setting] = (np.mean([float(r["comfort_wk_rms_m/s2"]) for r in runs]),
                                  np.mean([float(r["road_holding_worst"]) for r in runs]))
            assert s["pareto_settings"] == " ".join(map(str, pareto(means))), s
            best = min(means, key=lambda k: means[k][0])
            assert int(s["best_comfort_setting"]) == best
            assert float(s["best_comfort_wk_rms_m/s2"]) == pytest.approx(means[best][0], rel=1e-12)
            assert re.search(rf"^{s['variant']}\s+{s['class']}\s+{float(s['speed_m/s']):g}\s+\d+\s+"
                             rf"{re.escape(s['pareto_settings'])}\s", proc.stdout, re.M), s
        printed = proc.stdout[proc.stdout.index("variant "):].splitlines()[:2 + len(summary)]
        assert printed == re.search(r"```text\n(.*?)```", section, re.S).group(1).splitlines(), \
            "the page shows another summary than the command prints"
        png = (out / "pareto.png").read_bytes()
        assert png.startswith(b"\x89PNG") and len(png) > 20_000
    finally:
        if kept.exists():
            shutil.rmtree(out, ignore_errors=True)
            kept.rename(out)

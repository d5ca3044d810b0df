"""Ride campaigns on Dask: a grid of full-vehicle runs, from a laptop to a cluster.

    python examples/ride/campaign/ride_campaign.py CAMPAIGN.toml [--out DIR] [--scheduler tcp://HOST:PORT]
        [--workers N] [--resume] [--ride PATH] [--fmus DIR] [--no-progress]

The campaign file (TOML, or YAML with the same keys; examples/ride/campaign/example.toml) names the
grid: damper settings, ISO 8608 road classes, speeds, road seeds, vehicle variants (parameter values
for VehicleBody and the four ZenerCorners), and the run's duration, settling time and step. Each
point of the grid is one task: one full-vehicle run of the ride study's master, `ride --setting N
--json` (examples/ride/examples/ride.rs), the very binary `cargo run --example ride` builds, so a
task's numbers are the sweep's to the bit. Dask runs the tasks: a LocalCluster on this machine by
default, or the cluster whose scheduler `--scheduler` names. The ride binary and the two FMUs are
shipped to every worker (a worker plugin), so a worker needs only Python with the pinned dask and
distributed (examples/ride/campaign/requirements.txt) on Linux x86_64.

Every result is appended to DIR/results.csv as it arrives (one row per task: its parameters, its
seed, every ride metric), so an interrupted campaign keeps what finished and `--resume` runs only
the tasks the table lacks. At the end DIR/summary.csv (per variant, road class and speed: the Pareto
settings of comfort against road holding over the seeds' means, and the best of each) and
DIR/pareto.png (one panel per road class and speed) are written from the whole table.
"""

import argparse
import csv
import hashlib
import io
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from distributed import WorkerPlugin

ROOT = Path(__file__).resolve().parents[3]
DEFAULT_RIDE = ROOT / "target" / "release" / "examples" / "ride"
DEFAULT_FMUS = ROOT / "target" / "fmu"
FMU_FILES = ("VehicleBody.fmu", "ZenerCorner.fmu")
CLASSES = ("A", "B", "C", "D")
SETTINGS = range(0, 23)
EXCHANGES = ("in-order", "after-step")
# The corner parameters the ride master sets itself (examples/ride/src/master.rs, MASTER_SET).
MASTER_SET = {"damper.use_map", "damper.setting", "tyre.can_lift", "tyre.static_load",
              "stop.bump.clearance", "stop.rebound.clearance", "stop.bump.k", "stop.rebound.k"}

# The task's own columns, then the variant's parameters, then the metrics `ride --json` prints.
TASK_COLUMNS = ["task", "variant", "setting", "class", "speed_m/s", "seed", "duration_s", "settle_s",
                "step_s", "contacts", "exchange"]
RESULT_COLUMNS = ["c_low_N.s/m", "comfort_wk_rms_m/s2", "road_holding_worst", "travel_rms_max_m",
                  "travel_peak_max_m"] + [
    f"{name}_{corner}{unit}"
    for name, unit in (("tyre_load", ""), ("travel_rms", "_m"), ("travel_peak", "_m"), ("airborne", ""),
                       ("on_stop", ""))
    for corner in ("fl", "fr", "rl", "rr")]
RUN_COLUMNS = ["worker", "run_s"]


class CampaignError(Exception):
    """A campaign file, table or option that breaks a rule; the message names the value and the rule."""


# ---------------------------------------------------------------------------------------------------
# The campaign file


def _fmu_parameters(fmus):
    """{"body": {name: start}, "corner": {name: start}}: the Real parameters of the two FMUs, from
    their modelDescription.xml (start values as the FMUs declare them)."""
    out = {}
    for prefix, file in zip(("body", "corner"), FMU_FILES):
        path = Path(fmus) / file
        if not path.exists():
            raise CampaignError(f"{path} is missing: build the FMUs (cargo run --release -p cargo-fmu -- build)")
        with zipfile.ZipFile(path) as z:
            root = ElementTree.fromstring(z.read("modelDescription.xml"))
        out[prefix] = {
            v.get("name"): float(v.find("Real").get("start"))
            for v in root.iter("ScalarVariable")
            if v.get("causality") == "parameter" and v.find("Real") is not None
            and v.find("Real").get("start") is not None
        }
    return out


def _only(table, allowed, where):
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise CampaignError(f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(allowed)})")


def _number(value, where, rule, test):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not test(value):
        raise CampaignError(f"{where} = {value!r}: must be {rule}")
    return float(value)


def _list(value, where):
    if not isinstance(value, list) or not value:
        raise CampaignError(f"{where} = {value!r}: must be a non-empty list")
    if len(set(map(repr, value))) != len(value):
        raise CampaignError(f"{where} = {value!r}: lists a value twice")
    return value


def load_campaign(path, fmus=DEFAULT_FMUS):
    """Reads and checks a campaign file; returns the campaign as a dict with every default filled."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise CampaignError(f"{path}: {e.strerror}") from None
    try:
        if path.suffix in (".yaml", ".yml"):
            import yaml
            data = yaml.safe_load(text) or {}
        else:
            import tomllib
            data = tomllib.loads(text)
    except Exception as e:  # the parsers' own messages name the line
        raise CampaignError(f"{path}: {e}") from None
    if not isinstance(data, dict):
        raise CampaignError(f"{path}: must be a table of name, run, grid and vehicles")
    _only(data, ("name", "run", "grid", "vehicles"), str(path))
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name or any(c in name for c in "/\\") or name.startswith("."):
        raise CampaignError(f"{path}: name = {name!r}: must be a non-empty string usable as a folder name")

    run = data.get("run", {})
    _only(run, ("duration", "settle", "step", "contacts", "exchange"), f"{path}: [run]")
    duration = _number(run.get("duration", 60.0), "run.duration", "a number of seconds > 0", lambda v: v > 0)
    settle = _number(run.get("settle", 2.0), "run.settle", f"a number of seconds >= 0 and < run.duration "
                     f"({duration})", lambda v: 0 <= v < duration)
    step = _number(run.get("step", 0.00025), "run.step", f"a number of seconds > 0 and <= run.duration "
                   f"({duration})", lambda v: 0 < v <= duration)
    contacts = run.get("contacts", True)
    if not isinstance(contacts, bool):
        raise CampaignError(f"run.contacts = {contacts!r}: must be true or false")
    exchange = run.get("exchange", "in-order")
    if exchange not in EXCHANGES:
        raise CampaignError(f"run.exchange = {exchange!r}: must be one of {', '.join(EXCHANGES)}")

    grid = data.get("grid")
    if not isinstance(grid, dict):
        raise CampaignError(f"{path}: needs a [grid] table with settings, classes, speeds and seeds")
    _only(grid, ("settings", "classes", "speeds", "seeds"), f"{path}: [grid]")
    for key in ("settings", "classes", "speeds", "seeds"):
        if key not in grid:
            raise CampaignError(f"{path}: [grid] needs {key}")
    settings = _list(grid["settings"], "grid.settings")
    for s in settings:
        if isinstance(s, bool) or not isinstance(s, int) or s not in SETTINGS:
            raise CampaignError(f"grid.settings: {s!r} must be an integer 0 to 22 (the damper map's settings)")
    classes = _list(grid["classes"], "grid.classes")
    for c in classes:
        if c not in CLASSES:
            raise CampaignError(f"grid.classes: {c!r} must be one of A, B, C, D (ISO 8608 road classes)")
    speeds = [_number(v, "grid.speeds", "a speed in m/s > 0", lambda x: x > 0)
              for v in _list(grid["speeds"], "grid.speeds")]
    seeds = _list(grid["seeds"], "grid.seeds")
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2 ** 64:
            raise CampaignError(f"grid.seeds: {s!r} must be an integer 0 to 2^64-1 (the road's random seed)")

    known = _fmu_parameters(fmus)
    vehicles = data.get("vehicles", {"default": {}})
    if not isinstance(vehicles, dict) or not vehicles:
        raise CampaignError(f"{path}: vehicles must be tables of parameter values, one per variant")
    variants = {}
    for variant, values in vehicles.items():
        if not isinstance(values, dict):
            raise CampaignError(f"vehicles.{variant} = {values!r}: must be a table of parameter values")
        checked = {}
        for key, value in values.items():
            prefix, _, param = key.partition(".")
            if prefix not in known or not param:
                raise CampaignError(f"vehicles.{variant}: {key!r} must be body.NAME (VehicleBody) or "
                                    f"corner.NAME (all four ZenerCorners)")
            if prefix == "corner" and param in MASTER_SET:
                raise CampaignError(f"vehicles.{variant}: {key!r} is set by the ride master (the damper "
                                    f"setting, the contacts and the static load are the study's)")
            if param not in known[prefix]:
                raise CampaignError(f"vehicles.{variant}: {key!r} is not a Real parameter of "
                                    f"{FMU_FILES[prefix == 'corner'][:-4]} (its Real parameters: "
                                    f"{', '.join(p for p in known[prefix] if p not in MASTER_SET)})")
            checked[key] = _number(value, f"vehicles.{variant}.{key}", "a finite number", lambda v: True)
        variants[str(variant)] = checked
    names = sorted({k for v in variants.values() for k in v})
    return {
        "name": name, "duration": duration, "settle": settle, "step": step, "contacts": contacts,
        "exchange": exchange, "settings": settings, "classes": classes, "speeds": speeds, "seeds": seeds,
        "variants": variants,
        # Each variant parameter's column, with the FMU's start value where a variant leaves it.
        "parameters": {k: known[k.split(".", 1)[0]][k.split(".", 1)[1]] for k in names},
    }


def tasks(campaign):
    """Every task of the campaign, in grid order; each a dict with a stable id (a hash of what the
    run depends on, so that a resumed or extended campaign recognizes the runs it has)."""
    out = []
    for variant, cls, speed, seed, setting in itertools.product(
            campaign["variants"], campaign["classes"], campaign["speeds"], campaign["seeds"],
            campaign["settings"]):
        task = {"variant": variant, "setting": setting, "class": cls, "speed_m/s": speed, "seed": seed,
                "duration_s": campaign["duration"], "settle_s": campaign["settle"],
                "step_s": campaign["step"], "contacts": campaign["contacts"],
                "exchange": campaign["exchange"], "set": campaign["variants"][variant]}
        key = json.dumps(task, sort_keys=True)
        out.append({"task": hashlib.sha256(key.encode()).hexdigest()[:16], **task})
    return out


def command(task, ride, fmus):
    """The worker command of a task: `ride --setting N --json` with the task's road and variant."""
    argv = [str(ride), "--setting", str(task["setting"]), "--json", "--fmus", str(fmus),
            "--class", task["class"], "--speed", repr(task["speed_m/s"]), "--seed", str(task["seed"]),
            "--duration", repr(task["duration_s"]), "--settle", repr(task["settle_s"]),
            "--step", repr(task["step_s"]), "--exchange", task["exchange"], "--threads", "1"]
    if not task["contacts"]:
        argv.append("--no-contacts")
    for key, value in task["set"].items():
        argv += ["--set", f"{key}={value!r}"]
    return argv


def run_command(task, ride, fmus):
    """Runs one task's worker command here; returns the metrics and the variant's parameters as the
    FMUs had them (parsed exactly: the binary prints shortest round-trip numbers)."""
    proc = subprocess.run(command(task, ride, fmus), capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"task {task['task']} (setting {task['setting']}, class {task['class']}, "
                           f"{task['speed_m/s']} m/s, seed {task['seed']}, variant {task['variant']}): "
                           f"{proc.stderr.strip() or f'ride exited with {proc.returncode}'}")
    return json.loads(proc.stdout)


# ---------------------------------------------------------------------------------------------------
# On the workers


class RideKit(WorkerPlugin):
    """A worker plugin that writes the ride binary and the FMUs into the worker's local directory,
    so that workers on other machines need no copy of this repository."""

    name = "ride-kit"

    def __init__(self, ride, fmus):
        self.files = {"ride": Path(ride).read_bytes()}
        for f in FMU_FILES:
            self.files[f] = (Path(fmus) / f).read_bytes()
        digest = hashlib.sha256()
        for name in sorted(self.files):
            digest.update(name.encode() + b"\0" + self.files[name])
        self.folder = "ride-kit-" + digest.hexdigest()[:16]

    def setup(self, worker):
        target = Path(worker.local_directory) / self.folder
        if (target / "ride").exists():
            return
        staging = target.with_name(f"{self.folder}.{os.getpid()}.{id(worker)}")
        staging.mkdir(parents=True, exist_ok=True)
        for name, data in self.files.items():
            (staging / name).write_bytes(data)
        (staging / "ride").chmod(0o755)
        try:
            staging.rename(target)
        except OSError:  # another worker of the same directory was first
            pass



def run_on_worker(task, folder):
    """A Dask task: one run with the kit the plugin left on this worker; the row of the table."""
    from distributed import get_worker
    worker = get_worker()
    kit = Path(worker.local_directory) / folder
    started = time.perf_counter()
    result = run_command(task, kit / "ride", kit)
    return row_of(task, result, worker.address, time.perf_counter() - started)


def row_of(task, result, worker, seconds):
    row = {k: task[k] for k in TASK_COLUMNS}
    row.update({f"param:{k}": v for k, v in result.items() if "." in k})
    row.update({k: result[k] for k in RESULT_COLUMNS})
    row.update({"worker": worker, "run_s": round(seconds, 6)})
    return row


# ---------------------------------------------------------------------------------------------------
# The table


def columns(campaign):
    return TASK_COLUMNS + list(campaign["parameters"]) + RESULT_COLUMNS + RUN_COLUMNS


def read_table(path, expected_columns):
    """The rows of an existing table, {task: row}. A last line without its newline (a runner killed
    while writing) is cut off, with a message; a table of other columns is refused."""
    raw = path.read_bytes()
    if raw and not raw.endswith(b"\n"):
        cut = raw.rfind(b"\n") + 1
        print(f"{path}: dropping an incomplete last line ({len(raw) - cut} bytes: a run interrupted while "
              f"writing; its task runs again)", file=sys.stderr)
        with open(path, "r+b") as f:
            f.truncate(cut)
        raw = raw[:cut]
    reader = csv.DictReader(io.StringIO(raw.decode()))
    if reader.fieldnames is None:
        return {}
    if reader.fieldnames != expected_columns:
        raise CampaignError(f"{path}: its columns are not this campaign's (another campaign's table, or "
                            f"vehicle parameters added or removed): start a new one with --out")
    rows = {}
    for row in reader:
        if row["task"] in rows:
            raise CampaignError(f"{path}: task {row['task']} appears twice")
        rows[row["task"]] = row
    return rows


class Table:
    """results.csv, appended one complete line at a time and flushed to disk, so that whatever
    finished survives the runner."""

    def __init__(self, path, fieldnames):
        self.path = path
        new = not path.exists() or path.stat().st_size == 0
        self.file = open(path, "a", newline="")
        self.fieldnames = fieldnames
        if new:
            self._write(",".join(fieldnames) + "\n")

    def _write(self, text):
        self.file.write(text)
        self.file.flush()
        os.fsync(self.file.fileno())

    def append(self, row):
        line = io.StringIO()
        values = {k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()}
        values.update({k[6:]: values.pop(k) for k in list(values) if k.startswith("param:")})
        csv.DictWriter(line, self.fieldnames, lineterminator="\n").writerow(values)
        self._write(line.getvalue())

    def close(self):
        self.file.close()


# ---------------------------------------------------------------------------------------------------
# Running


def client_for(scheduler, workers):
    """A client of the named scheduler, or of a LocalCluster of `workers` threads (the work is in
    the ride processes each task starts, so threads suffice and start at once)."""
    from distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler, timeout="30s"), None
    cluster = LocalCluster(n_workers=1, threads_per_worker=workers or os.cpu_count() or 1, processes=False,
                           dashboard_address=None)
    return Client(cluster), cluster


# Ctrl-C, or a batch system's SIGTERM, while main() runs. The handler raises KeyboardInterrupt in the
# main thread wherever it is; when that is code of distributed's or tornado's (a finalizer, a
# callback) that swallows it, the run would go on to the end. So it is remembered too, and the loop
# over the results ends the run at the next one.
INTERRUPTED = threading.Event()


def _interrupt(signum, frame):
    INTERRUPTED.set()
    raise KeyboardInterrupt


def run_campaign(campaign, out, scheduler=None, workers=None, resume=False, ride=DEFAULT_RIDE,
                 fmus=DEFAULT_FMUS, progress=True):
    """Runs the tasks results.csv lacks; returns (rows of the whole table, failures)."""
    import cloudpickle
    from distributed import as_completed
    from tqdm import tqdm

    # The tasks and the plugin travel by value, so that the workers need not import this file.
    if __name__ != "__main__":
        cloudpickle.register_pickle_by_value(sys.modules[__name__])

    ride, fmus, out = Path(ride), Path(fmus), Path(out)
    if not ride.exists():
        raise CampaignError(f"{ride} is missing: build it with cargo build --release --example ride")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.csv"
    fieldnames = columns(campaign)
    if path.exists() and path.stat().st_size > 0 and not resume:
        raise CampaignError(f"{path} exists: --resume completes it, or choose another --out (nothing "
                            f"is overwritten)")
    done = read_table(path, fieldnames) if path.exists() else {}
    todo = [t for t in tasks(campaign) if t["task"] not in done]
    total = len(tasks(campaign))
    print(f"campaign {campaign['name']}: {total} tasks, {total - len(todo)} already in {path}, "
          f"running {len(todo)}", flush=True)
    failures = []
    if todo:
        client, cluster = client_for(scheduler, workers)
        table = Table(path, fieldnames)
        bar = tqdm(total=total, initial=total - len(todo), unit="run", disable=not progress,
                   dynamic_ncols=True)
        try:
            kit = RideKit(ride, fmus)
            client.register_plugin(kit, name=kit.name)
            futures = [client.submit(run_on_worker, t, kit.folder, key=f"ride-{t['task']}", pure=False)
                       for t in todo]
            for future in as_completed(futures):
                try:
                    row = future.result()
                except Exception as e:  # the task's own error: reported, the others go on
                    failures.append(str(e))
                    bar.write(f"failed: {e}")
                else:
                    for k, start in campaign["parameters"].items():
                        row.setdefault(f"param:{k}", start)
                    table.append(row)
                bar.update(1)
                future.release()
                if INTERRUPTED.is_set():
                    raise KeyboardInterrupt
            if INTERRUPTED.is_set():
                raise KeyboardInterrupt
        except KeyboardInterrupt:
            bar.close()
            table.close()
            _close(client, cluster)
            have = len(read_table(path, fieldnames))
            print(f"interrupted: {have} of {total} tasks are in {path}; run again with --resume to "
                  f"finish", file=sys.stderr, flush=True)
            raise
        bar.close()
        table.close()
        _close(client, cluster)
    return read_table(path, fieldnames), failures


def _close(client, cluster):
    try:
        client.close()
        if cluster is not None:
            cluster.close()
    except Exception:
        pass


# ---------------------------------------------------------------------------------------------------
# Summary and plots


def pareto(points):
    """The keys of `points` ({key: (comfort, road holding)}) no other point dominates (at least as
    good in both, better in one), sorted."""
    return sorted(k for k, (c, h) in points.items()
                  if not any(oc <= c and oh <= h and (oc < c or oh < h) for oc, oh in points.values()))


def groups(campaign, rows):
    """{(variant, class, speed): {setting: [rows over the seeds]}} for this campaign's tasks."""
    mine = {t["task"] for t in tasks(campaign)}
    out = {}
    for row in rows.values():
        if row["task"] not in mine:
            continue
        key = (row["variant"], row["class"], float(row["speed_m/s"]))
        out.setdefault(key, {}).setdefault(int(row["setting"]), []).append(row)
    return out


def _mean(rows, column):
    return sum(float(r[column]) for r in rows) / len(rows)


SUMMARY_COLUMNS = ["variant", "class", "speed_m/s", "seeds", "pareto_settings", "best_comfort_setting",
                   "best_comfort_wk_rms_m/s2", "best_holding_setting", "best_road_holding_worst",
                   "max_airborne_at_best_comfort"]


def summary(campaign, rows):
    """A row per variant, road class and speed: over the seeds' means, the Pareto settings of
    comfort against road holding and the best setting for each."""
    out = []
    order = {k: i for i, k in enumerate(itertools.product(campaign["variants"], campaign["classes"],
                                                          campaign["speeds"]))}
    for (variant, cls, speed), by_setting in sorted(groups(campaign, rows).items(), key=lambda g: order[g[0]]):
        means = {s: (_mean(rs, "comfort_wk_rms_m/s2"), _mean(rs, "road_holding_worst"))
                 for s, rs in by_setting.items()}
        comfort = min(means, key=lambda s: (means[s][0], s))
        holding = min(means, key=lambda s: (means[s][1], s))
        airborne = max(_mean(by_setting[comfort], f"airborne_{c}") for c in ("fl", "fr", "rl", "rr"))
        out.append({"variant": variant, "class": cls, "speed_m/s": speed,
                    "seeds": min(len(rs) for rs in by_setting.values()),
                    "pareto_settings": " ".join(map(str, pareto(means))),
                    "best_comfort_setting": comfort, "best_comfort_wk_rms_m/s2": means[comfort][0],
                    "best_holding_setting": holding, "best_road_holding_worst": means[holding][1],
                    "max_airborne_at_best_comfort": airborne})
    return out


def write_summary(path, summary_rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, SUMMARY_COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in summary_rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def print_summary(summary_rows):
    print(f"{'variant':<12} {'class':>5} {'speed':>6} {'seeds':>5}  {'Pareto settings':<28} "
          f"{'best comfort':>20} {'best road holding':>20}")
    print(f"{'':<12} {'':>5} {'m/s':>6} {'':>5}  {'':<28} {'setting: Wk m/s2':>20} "
          f"{'setting: rms/static':>20}")
    for r in summary_rows:
        print(f"{r['variant']:<12} {r['class']:>5} {r['speed_m/s']:>6g} {r['seeds']:>5}  "
              f"{r['pareto_settings']:<28} "
              f"{r['best_comfort_setting']:>9}: {r['best_comfort_wk_rms_m/s2']:<9.4f}"
              f"{r['best_holding_setting']:>10}: {r['best_road_holding_worst']:.4f}")


def plot(path, campaign, rows):
    """Comfort against road holding, one panel per road class (rows) and speed (columns), a colour
    per variant, each setting's seed mean labelled, the Pareto front joined."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = groups(campaign, rows)
    classes, speeds = campaign["classes"], campaign["speeds"]
    fig, axes = plt.subplots(len(classes), len(speeds), figsize=(4.5 * len(speeds), 3.8 * len(classes)),
                             squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for (i, cls), (j, speed) in itertools.product(enumerate(classes), enumerate(speeds)):
        ax = axes[i][j]
        for k, variant in enumerate(campaign["variants"]):
            by_setting = data.get((variant, cls, float(speed)), {})
            if not by_setting:
                continue
            means = {s: (_mean(rs, "comfort_wk_rms_m/s2"), _mean(rs, "road_holding_worst"))
                     for s, rs in by_setting.items()}
            colour = colours[k % len(colours)]
            ax.scatter([h for _, h in means.values()], [c for c, _ in means.values()], s=14, color=colour,
                       label=variant)
            for s, (c, h) in means.items():
                ax.annotate(str(s), (h, c), fontsize=7, xytext=(2, 2), textcoords="offset points")
            front = sorted((means[s][1], means[s][0]) for s in pareto(means))
            ax.plot([h for h, _ in front], [c for _, c in front], color=colour, linewidth=1.2)
        ax.set_title(f"class {cls}, {speed:g} m/s", fontsize=10)
        if i == len(classes) - 1:
            ax.set_xlabel("road holding: rms dynamic / static tyre load, worst corner")
        if j == 0:
            ax.set_ylabel("comfort: Wk-weighted seat acc., m/s2 rms")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, title="variant (line: Pareto front)", title_fontsize=8)
    fig.suptitle(f"Ride campaign {campaign['name']}: damper settings, means over "
                 f"{len(campaign['seeds'])} road seed(s), {campaign['duration']:g} s each", fontsize=12)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("campaign", help="the campaign file (TOML or YAML)")
    parser.add_argument("--out", help="the folder of results.csv, summary.csv and pareto.png "
                                      "[target/campaign/NAME]")
    parser.add_argument("--scheduler", help="a running Dask scheduler, tcp://HOST:PORT [a LocalCluster]")
    parser.add_argument("--workers", type=int, help="the LocalCluster's parallel runs [the cores]")
    parser.add_argument("--resume", action="store_true", help="complete an existing results.csv")
    parser.add_argument("--ride", default=DEFAULT_RIDE, help="the ride binary [target/release/examples/ride]")
    parser.add_argument("--fmus", default=DEFAULT_FMUS, help="the folder of VehicleBody.fmu and "
                                                             "ZenerCorner.fmu [target/fmu]")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    # A batch system's stop is an interrupt like Ctrl-C: what finished is in the table.
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        if args.workers is not None and args.workers < 1:
            raise CampaignError(f"--workers {args.workers}: must be at least 1")
        campaign = load_campaign(args.campaign, args.fmus)
        out = Path(args.out) if args.out else ROOT / "target" / "campaign" / campaign["name"]
        started = time.perf_counter()
        rows, failures = run_campaign(campaign, out, args.scheduler, args.workers, args.resume, args.ride,
                                      args.fmus, not args.no_progress)
    except CampaignError as e:
        print(f"ride_campaign: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    mine = {t["task"] for t in tasks(campaign)}
    complete = sum(1 for t in rows if t in mine)
    print(f"{complete} of {len(mine)} tasks in {out / 'results.csv'} ({time.perf_counter() - started:.1f} s)")
    if complete:
        s = summary(campaign, rows)
        write_summary(out / "summary.csv", s)
        plot(out / "pareto.png", campaign, rows)
        print_summary(s)
        print(f"wrote {out / 'summary.csv'} and {out / 'pareto.png'}")
    if failures:
        print(f"{len(failures)} tasks failed (not in the table; --resume retries them):", file=sys.stderr)
        for f in failures:
            print(f"  {f}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

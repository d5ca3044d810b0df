"""What Dask costs a ride campaign: the same runs three ways, alternating, medians of the rounds.

    python examples/ride/campaign/bench.py [--duration S] [--rounds R] [--workers N]

The runs are the ride study's sweep (settings 0 to 22, class C, 20 m/s, seed 2026) of `--duration`
seconds each, run
- in-process: `ride --threads N`, the Rust sweep (each thread loads the FMUs once);
- as worker commands: `ride --setting K --json` per run, N at a time from a thread pool, no Dask
  (each run a process of its own that loads the FMUs);
- as a campaign: the same worker commands through ride_campaign on a LocalCluster of N threads,
  table written, timed from the start of the cluster to the last row, and the cluster's start and
  close alone.
Dask's cost per task is (campaign - cluster start and close - worker commands) * N / runs: what a task
costs a worker beyond its run.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import ride_campaign as rc  # noqa: E402


def campaign(duration):
    return {"name": "bench", "duration": duration, "settle": min(2.0, duration / 2), "step": 0.00025,
            "contacts": True, "exchange": "in-order", "settings": list(range(23)), "classes": ["C"],
            "speeds": [20.0], "seeds": [2026], "variants": {"default": {}}, "parameters": {}}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    a = p.parse_args()
    c = campaign(a.duration)
    tasks = rc.tasks(c)
    times = {"in-process sweep": [], "worker commands": [], "campaign": [], "cluster start and close": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.rounds):
            started = time.perf_counter()
            subprocess.run([str(rc.DEFAULT_RIDE), "--threads", str(a.workers), "--duration", str(a.duration),
                            "--settle", str(c["settle"]), "--out", f"{tmp}/sweep"], check=True,
                           stdout=subprocess.DEVNULL)
            times["in-process sweep"].append(time.perf_counter() - started)

            started = time.perf_counter()
            with ThreadPoolExecutor(a.workers) as pool:
                list(pool.map(lambda t: rc.run_command(t, rc.DEFAULT_RIDE, rc.DEFAULT_FMUS), tasks))
            times["worker commands"].append(time.perf_counter() - started)

            started = time.perf_counter()
            rows, failures = rc.run_campaign(c, f"{tmp}/campaign-{r}", workers=a.workers, progress=False)
            times["campaign"].append(time.perf_counter() - started)
            assert len(rows) == len(tasks) and not failures

            started = time.perf_counter()
            client, cluster = rc.client_for(None, a.workers)
            client.register_plugin(rc.RideKit(rc.DEFAULT_RIDE, rc.DEFAULT_FMUS))
            rc._close(client, cluster)
            times["cluster start and close"].append(time.perf_counter() - started)
    n = len(tasks)
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"{n} runs of {a.duration:g} s (settings 0-22, class C, 20 m/s), {a.workers} at a time, "
          f"medians of {a.rounds} rounds:")
    for k in ("in-process sweep", "worker commands", "campaign"):
        print(f"  {k:<24} {med[k]:7.2f} s  {n / med[k]:6.2f} runs/s   (rounds: "
              f"{', '.join(f'{t:.2f}' for t in times[k])})")
    print(f"  {'cluster start and close':<24} {med['cluster start and close']:7.2f} s")
    per_run = (med["worker commands"] - med["in-process sweep"]) * a.workers / n
    per_task = (med["campaign"] - med["cluster start and close"] - med["worker commands"]) * a.workers / n
    print(f"a worker command's own cost (process start, FMUs loaded, road made): {1e3 * per_run:.0f} ms per run")
    print(f"Dask's cost per task (scheduling, transfer, the table's row): {1e3 * per_task:.0f} ms per task")


if __name__ == "__main__":
    main()

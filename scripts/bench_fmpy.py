"""Times fmpy simulating ZenerQuarterCar.fmu for 10 s at 1 kHz (output_interval 1e-3, road.z input,
hub.z and body.z recorded), and the share of it spent in the FMU's own code: 10 000 times the
criterion median of the same three calls per step (host_step_set1_do_get2 in tests/benches/do_step.rs).
Run by scripts/bench.sh after the criterion benchmarks."""
import json
import pathlib
import statistics
import time

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu

root = pathlib.Path(__file__).resolve().parents[1]
fmu = str(root / "target/fmu/ZenerQuarterCar.fmu")
md = read_model_description(fmu)
unzipdir = extract(fmu)
road = np.array([(0.0, 0.01), (10.0, 0.01)], dtype=[("time", np.float64), ("road.z", np.float64)])
runs = []
for _ in range(5):
    start = time.perf_counter()
    simulate_fmu(unzipdir, model_description=md, stop_time=10.0, output_interval=1e-3, input=road,
                 output=["hub.z", "body.z"], validate=False)
    runs.append(time.perf_counter() - start)
total = statistics.median(runs)
est = root / "target/criterion/host_step_set1_do_get2/new/estimates.json"
per_step = json.loads(est.read_text())["median"]["point_estimate"] * 1e-9
share = 10_000 * per_step / total
print(f"median fmpy simulate_fmu 10 s at 1 kHz: {total * 1e3:.1f} ms (5 runs)")
print(f"median FMU time per step (SetReal + DoStep + GetReal): {per_step * 1e9:.1f} ns")
print(f"share of the FMU's own code: {100 * share:.3f} %")

"""Benchmark: a 4-case study on 2 worker processes against the same in one process.

``main(out_dir)`` writes a small study (creep on a straight track, the
2 x 2 grid mu0 x v_start of tests/test_study.py) and runs it twice from
scratch: serially in this process and on a 2-process pool. The ratio of the
wall times is the study's parallel efficiency on two cores (the goal of
issue 12 is <= 0.55; 0.5 is perfect). It is measured for two case sizes,
a 1 s window (``*_1s``) and a 4 s window (``*_4s``): a study pays a fixed
cost (worker start, each worker's first numba cache loads, the table at the
end) that a short case cannot hide. A fork server that had imported the
package before forking the workers was tried and did not change the pool's
wall time (10.7 s against 9.9 s with spawn, one run each on the quiet
machine), so the workers are spawned.
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

TRACK = """name = "runway"
gauge = 1.1
rail_offset = 0.0
rail_radius = 0.0254
closed = false
[start]
position = [0.0, 0.0, 2.0]
heading_deg = 0.0
[[elements]]
type = "straight"
name = "runway"
length = 80.0
"""

SCENARIO = """name = "bench"
track = "runway.toml"
train = "{train}"
[ride]
s_start = "runway + 20.0"
v_start = 10.0
[window]
t_start = 0.0
duration = 1.0
[contact]
tangential = true
[analysis]
window_s = 0.1
figures = []
"""

STUDY = """name = "bench_study"
scenario = "bench.toml"
[axes]
"train.wheel_types.*.mu0" = [0.3, 0.6]
"ride.v_start" = [8.0, 10.0]
"""


def main(out_dir, quick=False) -> dict:
    from coaster_exudyn.app.execution import run_study
    d = Path(out_dir) / "bench_study"
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    (d / "runway.toml").write_text(TRACK)
    scenario = SCENARIO.format(train=ROOT / "models" / "default.toml")
    study = STUDY
    scenario = scenario.replace("duration = 1.0", "duration = 0.05")   # the window, set below
    if quick:   # 2 cases of 0.05 s: one per worker
        study = study.replace("\"ride.v_start\" = [8.0, 10.0]\n", "")
    (d / "study.toml").write_text(study)
    res = {}
    for window in ((0.05,) if quick else (1.0, 4.0)):
        tag = "" if quick else f"_{window:g}s"
        (d / "bench.toml").write_text(scenario.replace("duration = 0.05", f"duration = {window}"))
        times = {}
        for label, workers in (("serial", 1), ("pool2", 2)):
            t0 = time.perf_counter()
            result, code = run_study(d / "study.toml", d / f"{label}{tag}", workers=workers,
                                     quiet=True, plots=False)
            times[label] = time.perf_counter() - t0
            if code != 0:
                raise RuntimeError(f"{label}: {result.failed}")
        res.update({f"serial_s{tag}": round(times["serial"], 2),
                    f"two_workers_s{tag}": round(times["pool2"], 2),
                    f"two_workers_over_serial{tag}": round(times["pool2"] / times["serial"], 3)})
    return res


if __name__ == "__main__":
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _benchlib
    a = _benchlib.parse_bench_args(__doc__)
    print(main(Path(a.out), quick=a.quick))

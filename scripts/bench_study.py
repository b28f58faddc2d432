"""Benchmark: a 4-case study on 2 worker processes against the same in one process.

``main(out_dir)`` writes a small study (a 1 s window with creep on a
straight track, the 2 x 2 grid mu0 x v_start of tests/test_study.py) and
runs it twice from scratch: serially in this process and on a 2-process
pool. The ratio of the wall times is the study's parallel efficiency on two
cores (the goal is <= 0.55). Each worker process pays its own imports and
numba cache loads once (the first 0.3 s case of a process took 17 s, the
next ones 4 s, in a serial run on the shared machine here), so with the 0.3 s windows of the tests the pool was slower than one process
(ratio 1.8, on a machine shared by ~10 busy processes).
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
    if quick:   # 2 cases of 0.05 s: one per worker
        scenario = scenario.replace("duration = 1.0", "duration = 0.05")
        study = study.replace("\"ride.v_start\" = [8.0, 10.0]\n", "")
    (d / "bench.toml").write_text(scenario)
    (d / "study.toml").write_text(study)
    times = {}
    for label, workers in (("serial", 1), ("pool2", 2)):
        t0 = time.perf_counter()
        result, code = run_study(d / "study.toml", d / label, workers=workers, quiet=True,
                                 plots=False)
        times[label] = time.perf_counter() - t0
        if code != 0:
            raise RuntimeError(f"{label}: {result.failed}")
    return dict(serial_s=round(times["serial"], 2), two_workers_s=round(times["pool2"], 2),
                two_workers_over_serial=round(times["pool2"] / times["serial"], 3))


def _parse_args(argv=None):
    """``[out_dir] [--quick]``: --quick selects the smallest sizes (a smoke
    test of the script, not a measurement)."""
    import argparse
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default="out/bench", help="output directory")
    p.add_argument("--quick", action="store_true", help="smallest sizes (smoke test)")
    return p.parse_args(argv)


if __name__ == "__main__":
    a = _parse_args()
    print(main(Path(a.out), quick=a.quick))

"""Benchmark: ideal-system kinematics of the long train at 1e5 stations.

Reports car-stations per second and the cost relative to evaluating the
track frame at the same number of points (``Track.frame``), the cheapest
thing any consumer of the track does. Target (issue 3): kinematics of the
whole train at most 20 frame evaluations per station.

``output_touch_ratio`` is the floor set by memory alone: writing fresh
arrays of the size of the solution (about 5.5 kB per station for the long
train, 75 times the frame's output) relative to the same frame time; on a
VM every first touch of fresh memory is a page fault.

Frame and kinematics are timed alternately (``rounds`` each) so that both
see the same load: ``ratio_to_frame`` is best against best,
``ratio_to_frame_median`` the median of the per-round ratios. On the shared
two-core machine single ratios move by +-30 % with the other jobs.
``ratio_to_frame_cpu`` is the ratio in process CPU time (all threads: with
several threads it exceeds the wall ratio). The kinematics runs on numba's
threads (stations are independent); the ``*_one_thread`` entries are the
same measurements on one thread.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
N_STATIONS = 100_000


def _timed(fn, clock=time.perf_counter):
    t0 = clock()
    fn()
    return clock() - t0


def _rounds(frame, kin, rounds):
    """Frame and kinematics timed alternately, ``rounds`` times each, so that
    both see the same load on the shared machine; wall and process CPU time."""
    wf, wk, cf, ck = [], [], [], []
    for _ in range(rounds):
        wf.append(_timed(frame))
        wk.append(_timed(kin))
        cf.append(_timed(frame, time.process_time))
        ck.append(_timed(kin, time.process_time))
    return np.array(wf), np.array(wk), np.array(cf), np.array(ck)


def main(out_dir, rounds=5, quick=False) -> dict:
    global N_STATIONS
    if quick:
        N_STATIONS, rounds = 1000, 1
    import numba

    from coaster_exudyn.ideal import solve_kinematics
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train

    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    train = Train.from_file(ROOT / "models" / "long.toml")
    s = np.linspace(0.0, track.length, N_STATIONS, endpoint=False)
    frame = lambda: track.frame(s)
    kin = solve_kinematics(track, train, s)       # compiles (cached) and checks
    n_bytes = sum(a.nbytes for a in vars(kin).values() if isinstance(a, np.ndarray))
    threads = numba.get_num_threads()
    result = {"stations": N_STATIONS, "cars": train.n_cars, "threads": threads,
              "max_residual": float(kin.residual.max()), "output_bytes": n_bytes}
    del kin
    for label, n_threads in (("", threads), ("_one_thread", 1)):
        numba.set_num_threads(n_threads)
        try:
            wf, wk, cf, ck = _rounds(frame, lambda: solve_kinematics(track, train, s), rounds)
        finally:
            numba.set_num_threads(threads)
        result.update({
            f"frame_time_s{label}": float(wf.min()),
            f"kinematics_time_s{label}": float(wk.min()),
            f"car_stations_per_s{label}": train.n_cars * N_STATIONS / float(wk.min()),
            # best against best, and the median of the per-round ratios
            f"ratio_to_frame{label}": float(wk.min() / wf.min()),
            f"ratio_to_frame_median{label}": float(np.median(wk / wf)),
            f"ratio_to_frame_cpu{label}": float(ck.min() / cf.min()),
        })
    t_touch = min(_timed(lambda: np.empty(n_bytes // 8).fill(1.0)) for _ in range(3))
    result["output_touch_ratio"] = t_touch / result["frame_time_s"]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_ideal.json").write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _benchlib
    a = _benchlib.parse_bench_args(__doc__)
    res = main(a.out, quick=a.quick)
    for k, v in res.items():
        print(f"{k:32s} {v}")

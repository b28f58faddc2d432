"""The settle phase: the static solve against the dynamic relaxation it replaced.

``main(out_dir) -> dict``. The default (3 cars) and the long (6 cars) train
at s_z = 150 m on the demo's first drop (the start of ``bench_real``'s
window, d'Alembert loads of the ideal ride with full losses), settled by
``RealRun.settle(method=...)`` with ``"static"`` (the default) and
``"relax"`` (0.6 s of dynamic relaxation), interleaved, best of ``REPEAT``.
Per train (``_3`` / ``_6`` suffix):

- ``settle_s_static``, ``settle_s_relax``: wall time [s] of the settle
  phase alone (the model built before the clock starts);
  ``settle_ratio_relax_over_static``: how many times faster the static
  solve is.
- ``settle_max_dq_m``, ``settle_max_dfn_n``: the largest coordinate [m] and
  wheel normal-force [N] difference of the two settled states (the
  relaxation's distance from the statics after 0.6 s).
- ``rtf_simulate_static``, ``rtf_simulate_relax``: end-to-end real-time
  factor of a ``DURATION`` window of ``simulate()`` with creep, settled
  either way (best of ``REPEAT_RUN``, interleaved);
  ``end_to_end_ratio`` = static / relax; ``settle_share_static``,
  ``settle_share_relax``: the settle's share of that run's wall time.
- ``*_cpu*``: the same in process CPU time, which the other jobs of a
  shared machine move less.

Only ratios within one run mean much on a shared machine.
"""
from __future__ import annotations

import json
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import exudyn as exu
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _benchlib  # noqa: E402

from coaster_exudyn.contact import kernel as contact_kernel  # noqa: E402
from coaster_exudyn.real.builder import RealOptions  # noqa: E402
from coaster_exudyn.real.run import RealRun  # noqa: E402
from coaster_exudyn.real.statics import SETTLE_METHODS  # noqa: E402

S_START = 150.0   # [m] on the first drop (bench_real's window)
DURATION = 2.0    # [s] of the end-to-end runs
REPEAT = 3        # settle phases per method, interleaved; the best counts
REPEAT_RUN = 2    # end-to-end runs per method, interleaved; the best counts


def _settled_state(run):
    """Initial coordinates and the wheels' normal forces [N] at q_t = 0."""
    sd = run.mbs.systemData
    q = np.array(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
    ltg = np.asarray(sd.GetObjectLTGODE2(run.handles.contact_object), int)
    run.handles.contact.forces(q[ltg], np.zeros(len(ltg)))
    return q, run.handles.contact.diag[:, contact_kernel.D_FN].copy()


def _settle_once(model, t_start, method):
    run = RealRun.along_ride(_benchlib.track(), _benchlib.train(model), _benchlib.ride(model), t_start,
                             RealOptions()).build()
    t0, c0 = time.perf_counter(), time.process_time()
    run.settle(method=method)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if run.settle_method != method:
        raise RuntimeError(f"{model}: settled by {run.settle_method!r}, not {method!r}")
    return (wall, cpu) + _settled_state(run)


@contextmanager
def _settle_method(method, walls):
    """``simulate()``'s settle by ``method``, its wall time appended to ``walls``."""
    original = RealRun.settle

    def settle(self, loads="dalembert", *args, **kwargs):
        kwargs.setdefault("method", method)
        t0 = time.perf_counter()
        out = original(self, loads, *args, **kwargs)
        walls.append(time.perf_counter() - t0)
        return out

    RealRun.settle = settle
    try:
        yield
    finally:
        RealRun.settle = original


def main(out_dir="out/bench", quick=False) -> dict:
    global DURATION, REPEAT, REPEAT_RUN
    if quick:   # one of each, 50 ms runs
        DURATION, REPEAT, REPEAT_RUN = 0.05, 1, 1
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res = {"s_start": S_START, "duration": DURATION}
    for model in (("default",) if quick else ("default", "long")):   # quick: 3 cars only
        n = _benchlib.train(model).n_cars
        t_start = _benchlib.time_at(S_START, model)
        best, best_cpu, state = {}, {}, {}
        for _ in range(REPEAT):        # interleaved: each method sees the same load
            for method in SETTLE_METHODS:
                wall, cpu, q, fn = _settle_once(model, t_start, method)
                best[method] = min(best.get(method, np.inf), wall)
                best_cpu[method] = min(best_cpu.get(method, np.inf), cpu)
                state[method] = (q, fn)
        for method in SETTLE_METHODS:
            res[f"settle_s_{method}_{n}"] = best[method]
            res[f"settle_cpu_s_{method}_{n}"] = best_cpu[method]
        res[f"settle_ratio_relax_over_static_{n}"] = best["relax"] / best["static"]
        res[f"settle_ratio_relax_over_static_cpu_{n}"] = best_cpu["relax"] / best_cpu["static"]
        res[f"settle_max_dq_m_{n}"] = float(np.abs(state["static"][0] - state["relax"][0]).max())
        res[f"settle_max_dfn_n_{n}"] = float(np.abs(state["static"][1] - state["relax"][1]).max())
        rtf, share, cpu = {}, {}, {}
        for _ in range(REPEAT_RUN):
            for method in SETTLE_METHODS:
                walls = []
                c0 = time.process_time()
                with _settle_method(method, walls):
                    r, m = _benchlib.run_window(t_start, DURATION, model=model, tangential=True)
                cpu[method] = min(cpu.get(method, np.inf), time.process_time() - c0)
                if m["rtf_end_to_end"] > rtf.get(method, 0.0):
                    rtf[method] = m["rtf_end_to_end"]
                    share[method] = walls[0] / r.metadata["wall_time_s"]
        for method in SETTLE_METHODS:
            res[f"rtf_simulate_{method}_{n}"] = rtf[method]
            res[f"simulate_cpu_s_{method}_{n}"] = cpu[method]
            res[f"settle_share_{method}_{n}"] = share[method]
        res[f"end_to_end_ratio_{n}"] = rtf["static"] / rtf["relax"]
        res[f"end_to_end_ratio_cpu_{n}"] = cpu["relax"] / cpu["static"]
    (out / "bench_settle.json").write_text(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    a = _benchlib.parse_bench_args(__doc__)
    for k, v in main(a.out, quick=a.quick).items():
        print(f"{k:36s} {v}")

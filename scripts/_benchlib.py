"""Shared pieces of the real-system benchmarks (``scripts/bench_*.py``).

Not a bench itself (``scripts/bench.py`` runs ``bench_*.py`` only). Holds
the demo track, the two train models and the demo's ideal lap, computed
once per process (the lap's ideal ride costs ~15-30 s), a solver-only
runner with Newton statistics and contact-call counts, and the windows of
the lap's sections.
"""
from __future__ import annotations

from dataclasses import asdict

import time
from functools import lru_cache
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

SECTIONS = {
    # lap section -> track element of tracks/demo.toml whose middle starts the window
    "station": "station",
    "lift": "lift",
    "drop": "drop",
    "turnaround": "turnaround",
    "loop": "loop",
    "helix": "helix",
    "heartline_roll": "heartline_roll",
    "brakes": "brake_run",
}
"""The lap's sections as the issue names them, by the demo track's element names."""


@lru_cache(maxsize=None)
def track():
    from coaster_exudyn.tracks import Track
    return Track.from_file(ROOT / "tracks" / "demo.toml")


def train(model="default"):
    """models/<model>.toml (one object per model and process)."""
    return _train(str(model))


@lru_cache(maxsize=None)
def _train(model):
    from coaster_exudyn.train import Train
    return Train.from_file(ROOT / "models" / f"{model}.toml")


def ride(model="default"):
    """The ideal lap of the demo track from the station at 1 m/s (full losses)."""
    return _ride(str(model))


@lru_cache(maxsize=None)
def _ride(model):
    from coaster_exudyn.ideal.dynamics import simulate_ride
    return simulate_ride(track(), train(model), s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")


def time_at(s, model="default"):
    """Ride time [s] at which the ideal ride reaches station s [m]."""
    r = ride(model)
    return float(np.interp(s, r.s_z, r.t))


def section_start(name, model="default"):
    """Ride time [s] at the middle of a lap section's element, and the element's extent [m]."""
    a, b = track().element_extents[SECTIONS[name]]
    return time_at(0.5 * (a + b), model), (float(a), float(b))


class ContactCounter:
    """Counts the contact-force calls of all wheels (and the Jacobian calls)
    by wrapping ``ContactArrays.forces``/``jacobian`` while active; the
    wrapper costs ~1 us against ~50 us a call."""

    def __init__(self):
        self.forces = 0
        self.jacobians = 0
        self.seconds = 0.0            # in the force calls [s]
        self.jacobian_seconds = 0.0   # in the Jacobian calls [s]

    def __enter__(self):
        from coaster_exudyn.real.contact_model import ContactArrays
        self._cls = ContactArrays
        self._f, self._j = ContactArrays.forces, ContactArrays.jacobian
        counter, f0, j0 = self, self._f, self._j

        def forces(ca, q, qt):
            t0 = time.perf_counter()
            out = f0(ca, q, qt)
            counter.seconds += time.perf_counter() - t0
            counter.forces += 1
            return out

        def jacobian(ca, *args):
            t0 = time.perf_counter()
            out = j0(ca, *args)
            counter.jacobian_seconds += time.perf_counter() - t0
            counter.jacobians += 1
            return out

        ContactArrays.forces, ContactArrays.jacobian = forces, jacobian
        return self

    def __exit__(self, *exc):
        self._cls.forces, self._cls.jacobian = self._f, self._j
        return False


TIMERS = ("ODE2RHS", "reactionForces", "AERHS", "massMatrix", "newtonIncrement",
          "totalJacobian", "factorization", "python", "integrationFormula")
"""Exudyn's solver timers reported by :func:`solve_timed` (``SolverTimer``:
ODE2RHS holds the contact force calls, totalJacobian the contact Jacobian
calls, python the pre- and post-step functions; Exudyn's fast module,
``EXUDYN_MODULE=fast``, has no timers: all read 0)."""


def solve_timed(mbs, settings):
    """``mbs.SolveDynamic`` with wall and process CPU time, Exudyn's Newton
    statistics and its solver timers: dict(wall_s, cpu_s, steps,
    newton_per_step, jacobians, timers), ``timers`` the share of each of
    :data:`TIMERS` in the solver's measured total (Exudyn's timers cost a
    clock read per section, far below the noise of a shared machine)."""
    import exudyn as exu
    settings.show.computationTime = True
    printing = exu.config.printToConsole
    exu.config.printToConsole = False     # the timers' table would be printed
    try:
        w0, c0 = time.perf_counter(), time.process_time()
        mbs.SolveDynamic(settings, showHints=False)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    finally:
        exu.config.printToConsole = printing
    solver = mbs.sys["dynamicSolver"]
    it, tm = solver.it, solver.timer
    steps = max(int(it.currentStepIndex), 1)
    total = max(float(tm.total), 1e-12)
    return dict(wall_s=wall, cpu_s=cpu, steps=steps,
                newton_per_step=float(it.newtonStepsCount) / steps,
                jacobians=int(it.newtonJacobiCount),
                timers={k: round(float(getattr(tm, k)) / total, 4) for k in TIMERS})


def run_window(t_start, duration, *, model="default", tangential=True, **kwargs):
    """``simulate()`` on a window of the demo lap; returns the result, the
    end-to-end RTF, the RTF of the stepping alone (from the first to the
    last output time: without building, settling and the result's
    post-processing) and the contact calls per step while stepping (the
    solver's and the recorder's)."""
    from coaster_exudyn.real.simulate import DEFAULT_STEP, simulate
    marks = []
    cc = ContactCounter()

    def callback(t, _duration, _s):
        marks.append((t, time.perf_counter(), cc.forces))
        return True

    from coaster_exudyn.real.builder import RealOptions
    opts = kwargs.pop("options", None) or RealOptions()
    opts = RealOptions(**{**asdict(opts), "tangential": tangential})
    with cc:
        r = simulate(track(), train(model), ride=ride(model), t_start=t_start, duration=duration,
                     options=opts, progress=False, callback=callback, **kwargs)
    (t0, w0, n0), (t1, w1, n1) = marks[0], marks[-1]
    step = kwargs.get("step", DEFAULT_STEP)
    return r, dict(rtf_end_to_end=float(r.metadata["real_time_factor"]),
                   rtf_stepping=(t1 - t0) / max(w1 - w0, 1e-9),
                   contact_calls_per_step=(n1 - n0) * step / max(t1 - t0, 1e-9),
                   speed_range=[float(r.v.min()), float(r.v.max())])


def parse_bench_args(doc, argv=None, full=False):
    """The command line of a bench script: ``[out_dir] [--quick]`` (and
    ``--full`` where the bench has a long form); --quick selects the smallest
    sizes (a smoke test of the script, not a measurement)."""
    import argparse
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    p.add_argument("out", nargs="?", default="out/bench", help="output directory")
    p.add_argument("--quick", action="store_true", help="smallest sizes (smoke test)")
    if full:
        p.add_argument("--full", action="store_true", help="the long form (see the docstring)")
    return p.parse_args(argv)


def timed_process(tree: Path, args, log: Path) -> dict:
    """One fresh ``python ARGS`` in the checkout ``tree`` (its package first
    on the path, Agg figures), output to ``log``: wall time, CPU time of the
    process and its children (``resource.getrusage``), exit status."""
    import os
    import resource
    import subprocess
    import sys
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.run([sys.executable, *args], cwd=tree, env=env,
                              stdout=fh, stderr=subprocess.STDOUT)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "status": proc.returncode}

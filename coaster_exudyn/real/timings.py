"""Wall and CPU time of a run's phases (``metadata["timings"]``).

:func:`~coaster_exudyn.real.simulate.simulate` measures each phase of a run
(``ride`` when it computes the ideal ride, ``build``, ``settle``, ``start``,
``integrate``, ``record``, ``result``, ``save``) and keeps them in the run's metadata;
``coaster-exudyn run --timings`` prints them (:func:`format_timings`).
``integrate`` is the solver's time without the recorder's per-step work,
``record`` that work, ``result`` assembling the result (the rigid-train
comparison, the seat loads), ``save`` writing arrays and metadata. The
recorder's per-step work is timed by the wall clock alone (the process CPU
clock is a system call, too slow to read twice a step on a loaded virtual
machine); its CPU time is taken at the integration's CPU/wall ratio.

A run forked during a phase (a decay map's pulse branched off its baseline
at the pulse, :mod:`coaster_exudyn.app.decay_runs`) counts in the child
only what the child did: the phase in which it was forked from the fork on
(the child's CPU clock starts at zero there), the phases before the fork
not at all (the parent counts them once).
"""
from __future__ import annotations

import os
import time
from contextlib import contextmanager

PHASES = ("ride", "build", "settle", "start", "integrate", "record", "result", "save")
"""The phases in run order."""


_FORKED = {}
"""``{pid: perf_counter() at the fork}`` of this process when it was forked
(written in the child by the fork handler below)."""


def _after_fork_in_child():
    _FORKED[os.getpid()] = time.perf_counter()


os.register_at_fork(after_in_child=_after_fork_in_child)


def forked_at():
    """``time.perf_counter()`` when this process was forked from its parent
    (None if it was not forked after this module was imported)."""
    return _FORKED.get(os.getpid())


class PhaseTimes:
    """Wall and process CPU time [s] accumulated per phase (of this process:
    see the module's note on forks)."""

    def __init__(self):
        self.wall = {}
        self.cpu = {}
        self._pid = os.getpid()

    def add(self, name, wall, cpu):
        if os.getpid() != self._pid:       # a forked copy: the parent's phases are the parent's
            self.wall, self.cpu, self._pid = {}, {}, os.getpid()
        self.wall[name] = self.wall.get(name, 0.0) + wall
        self.cpu[name] = self.cpu.get(name, 0.0) + cpu

    @contextmanager
    def phase(self, name):
        """Time the body of a ``with`` as phase ``name`` (also when it raises)."""
        pid, w0, c0 = os.getpid(), time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            if os.getpid() != pid:         # forked inside the body: from the fork on
                w0, c0 = _FORKED.get(os.getpid(), w0), 0.0
            self.add(name, time.perf_counter() - w0, time.process_time() - c0)

    def as_dict(self) -> dict:
        """``{phase: {"wall_s": ..., "cpu_s": ...}}`` in :data:`PHASES` order."""
        names = [p for p in PHASES if p in self.wall] + [p for p in self.wall if p not in PHASES]
        return {p: {"wall_s": self.wall[p], "cpu_s": self.cpu[p]} for p in names}


def format_timings(timings: dict, simulated_s: float | None = None) -> str:
    """The phases of ``metadata["timings"]`` as a table: wall and CPU time
    [s] and each phase's share of the total wall time; with
    ``simulated_s`` also the real-time factors (simulated s per wall s) of
    the whole run and of the solver alone (``integrate``)."""
    total_w = sum(t["wall_s"] for t in timings.values())
    total_c = sum(t["cpu_s"] for t in timings.values())
    lines = [f"  {'phase':10s} {'wall [s]':>9s} {'cpu [s]':>9s} {'share':>6s}"]
    for name, t in timings.items():
        share = t["wall_s"] / total_w if total_w > 0 else 0.0
        lines.append(f"  {name:10s} {t['wall_s']:9.3f} {t['cpu_s']:9.3f} {100 * share:5.1f}%")
    lines.append(f"  {'total':10s} {total_w:9.3f} {total_c:9.3f}")
    if simulated_s and "integrate" in timings and total_w > 0:
        solver = timings["integrate"]["wall_s"]
        lines.append(f"  real-time factor {simulated_s / total_w:.2f} end to end, "
                     f"{simulated_s / max(solver, 1e-12):.2f} solver alone "
                     f"(end to end / solver alone = {solver / total_w:.2f})")
    return "\n".join(lines)

"""Cooperative stop and progress reporting of runs and studies.

Ctrl-C stops a run in every phase within a fraction of a second, keeps what
was computed and skips what is still to do:

- in Python code (the ideal ride, the analysis, the figures, numba
  compiling) inside :meth:`StopRequest.interruptible` the SIGINT handler
  raises ``KeyboardInterrupt`` at once, which the scenario runner catches:
  the run is saved as interrupted;
- inside Exudyn's solvers an exception raised in a Python user function is
  swallowed ("Exception ignored in ... weakref callback"), so while a system
  is attached (:meth:`StopRequest.attach`, from the model's build to the
  first output step) the handler only sets the flag and raises Exudyn's own
  stop flag of that system (``SetRenderEngineStopFlag``, the flag of the
  renderer's stop key, checked by the static and the dynamic solver at every
  step): the settle's static solve returns at its next step. During the time
  integration the post-step callback of
  :func:`coaster_exudyn.real.simulate.simulate` checks the flag at every
  output sample (every 2 ms of simulated time) and ends the run, which is
  then saved as partial.

A second Ctrl-C raises ``KeyboardInterrupt`` as usual.

Worker processes of a study see the same request as a *stop file* in the
study directory, written by the main process on Ctrl-C and polled by the
workers at most every :data:`STOP_POLL_S`.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from ..errors import EXIT_INTERRUPTED  # noqa: F401  (its home: errors)

STOP_POLL_S = 0.2
"""Wall time between two looks at the stop file [s]."""


class StopRequest:
    """A stop flag, set by SIGINT (see :meth:`catch_sigint`) or a stop file.

    Parameters
    ----------
    stop_file : path, optional
        When this file exists the stop is requested (polled every
        :data:`STOP_POLL_S` of wall time).
    """

    def __init__(self, stop_file=None):
        self.stop_file = None if stop_file is None else str(stop_file)
        self._requested = False
        self._next_poll = 0.0
        self._systems = {}       # attached Exudyn systems: id -> [mbs, stop its solver by its flag]
        self._interruptible = 0  # depth of interruptible() blocks

    def request(self) -> None:
        """Ask every run that checks this object to stop (and the solvers of
        the attached Exudyn systems)."""
        self._requested = True
        for mbs, by_flag in self._systems.values():
            if by_flag:
                mbs.SetRenderEngineStopFlag(True)

    def attach(self, mbs, by_flag: bool = True) -> None:
        """While an Exudyn system is attached, Ctrl-C raises no exception
        (Exudyn would swallow it, and the run's result is still to be saved);
        with ``by_flag`` a stop request also raises the system's stop flag,
        so that its static or dynamic solve returns at the next step. Call
        again with ``by_flag=False`` where the run stops by its own check
        (the time integration's post-step callback)."""
        self._systems[id(mbs)] = [mbs, bool(by_flag)]
        if self._requested and by_flag:
            mbs.SetRenderEngineStopFlag(True)

    def detach(self, mbs) -> None:
        """Undo :meth:`attach`."""
        self._systems.pop(id(mbs), None)

    @property
    def requested(self) -> bool:
        if not self._requested and self.stop_file is not None:
            now = time.monotonic()
            if now >= self._next_poll:
                self._next_poll = now + STOP_POLL_S
                self._requested = os.path.exists(self.stop_file)
        return self._requested

    @contextmanager
    def interruptible(self):
        """Inside this block (and outside an attached system's solve) SIGINT
        raises ``KeyboardInterrupt`` at once; the caller catches it."""
        self._interruptible += 1
        try:
            yield self
        finally:
            self._interruptible -= 1

    @contextmanager
    def catch_sigint(self):
        """SIGINT sets the flag while the block runs (and raises
        KeyboardInterrupt inside :meth:`interruptible` when no Exudyn system
        is attached; a second SIGINT raises anyway); the previous handler is
        restored afterwards. Does nothing outside the main thread (signals
        go to the main thread)."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return

        def handler(signum, frame):
            if self._requested:
                raise KeyboardInterrupt
            self.request()
            print("\ninterrupt: stopping (Ctrl-C again to abort)", file=sys.stderr, flush=True)
            if self._interruptible and not self._systems:    # Python code: stop it here
                raise KeyboardInterrupt

        previous = signal.signal(signal.SIGINT, handler)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)


def write_stop_file(path) -> None:
    """Create the stop file that workers poll."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text("stop requested\n")


_PROCESS_START = time.perf_counter()


def wall_elapsed() -> float:
    """Wall time since this process imported the package's control layer [s]
    (before the command's first line: the imports, the compiling and every
    phase count)."""
    return time.perf_counter() - _PROCESS_START


def compiled_here() -> int:
    """How many numba kernels of the package this process compiled instead
    of loading them from the cache (0 for a warm run): a run's wall time,
    and so its speed, includes the compiling when it is not 0."""
    n = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("coaster_exudyn") or module is None:
            continue
        for obj in vars(module).values():
            stats = getattr(obj, "stats", None)
            misses = getattr(stats, "cache_misses", None)
            if misses and hasattr(obj, "py_func"):
                n += sum(misses.values())
    return n


class RunProgress:
    """Progress of one real-system run, as the ``callback`` of ``simulate``.

    A tqdm bar over simulated time (elapsed and remaining wall time) when
    stderr is a terminal, a plain line every 10 % otherwise, nothing when
    ``quiet``. Returns False (stop the run) once ``stop`` is requested.
    The elapsed time is wall time since the object was made (just before
    the model is built: build, settle and start count); the time left is
    from the stepping rate so far.

    :func:`~coaster_exudyn.real.simulate.simulate` calls :meth:`attach` with
    the built system, before the settle: a stop request then also stops
    Exudyn's static solve, and Ctrl-C raises no exception until
    :meth:`close` (after ``simulate`` returned: the partial record is saved);
    from the first output step the time integration stops through this
    callback's return value.

    Parameters
    ----------
    label : str
    stop : StopRequest, optional
    quiet : bool
    """

    def __init__(self, label: str, stop: StopRequest | None = None, quiet: bool = False):
        self.label, self.stop, self.quiet = label, stop, quiet
        self.bar = None
        self.next_line = 0.0
        self.created = time.perf_counter()
        self.wall0 = None       # the first output time (after the model build and settling)
        self.mbs = None

    def attach(self, mbs) -> None:
        """The model is built: say so, and let a stop request stop its solvers."""
        self.mbs = mbs
        if self.stop is not None:
            self.stop.attach(mbs)
        log(self.quiet, f"  {self.label}: model built in {time.perf_counter() - self.created:.1f} s, "
                        "settling")

    def _detach(self):
        if self.mbs is not None and self.stop is not None:
            self.stop.detach(self.mbs)
        self.mbs = None

    def __call__(self, t, t_end, s_z):
        if self.wall0 is None:
            self.wall0 = time.perf_counter()
            if self.mbs is not None and self.stop is not None:
                # from here the return value stops the run (Exudyn's flag could end
                # the solve before this callback had marked the record partial)
                self.stop.attach(self.mbs, by_flag=False)
        if not self.quiet:
            if sys.stderr.isatty():
                if self.bar is None:
                    from tqdm import tqdm
                    self.bar = tqdm(total=round(float(t_end), 3), desc=self.label, unit="sim s",
                                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/"
                                               "{total:.2f} sim s [{elapsed}<{remaining}]",
                                    file=sys.stderr, leave=True)
                self.bar.update(round(float(t), 3) - self.bar.n)
                self.bar.set_postfix_str(f"s_z = {s_z:.1f} m", refresh=False)
            elif t >= self.next_line:
                now = time.perf_counter()
                stepping = now - self.wall0
                # time left from the stepping rate so far: none before the first step
                left = f"~{stepping * (t_end - t) / t:.0f} s left" if t > 0 else "starting"
                print(f"  {self.label}: t = {t:.3f} / {t_end:.3f} s, s_z = {s_z:.2f} m, "
                      f"{now - self.created:.0f} s elapsed, {left}", file=sys.stderr, flush=True)
                self.next_line += t_end / 10.0
        return not (self.stop is not None and self.stop.requested)

    def close(self) -> None:
        self._detach()
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def log(quiet: bool, message: str) -> None:
    """A status line on stderr unless quiet, after the wall time since the
    process started (``[  12.3 s]``)."""
    if not quiet:
        print(f"[{wall_elapsed():6.1f} s] {message}", file=sys.stderr, flush=True)

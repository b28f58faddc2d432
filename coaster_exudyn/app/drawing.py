"""Figures drawn while the run goes on: a :class:`Drawer` runs the figure
jobs of a scenario run either here, one after the other (``background``
False: a library call, a study case), or on one second process (the
``run`` command), so that the second core draws a finished case's figures
while the next case is simulated and the report is written.

Measured (``make demo``, 2 cores): the drawing of the demo's summary set is
about 4.5 s of its 9.5 s, the solver and the analysis the rest; on the
second process only the report's images stay on the main path.

A job is a module-level function and its arguments (pickled to the drawing
process: a 5 s case's arrays are 16 MB, ~20 ms) returning the files it
wrote, or ``(files, errors)`` with ``errors`` a list of ``(what, exception)``
that the run lists on its cases. A job that raises is an error of the run,
not its end: :meth:`Drawer.finish` returns it with the files of the others.
The drawing process ignores SIGINT: Ctrl-C reaches the main process, whose
:meth:`Drawer.close` ends the drawing at once (what was queued is not drawn,
the files already written stay, and only the finished jobs' files are
listed in the result).
"""
from __future__ import annotations

import multiprocessing as mp
import queue
import signal
import sys
import traceback

POLL_S = 0.1
"""Wall time between two looks at the drawing process while waiting [s]."""


class FigureJobError(Exception):
    """A figure job's failure, carried back from the drawing process as text."""


def _serve(jobs, results):
    """The drawing process: run each job of ``jobs`` until None, put
    ``(key, files, errors, failure)`` on ``results``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)        # the main process decides
    import matplotlib
    matplotlib.use("Agg")
    from ..plotting import real_plots, vibration_plots  # noqa: F401  (imported once, early)
    results.put(("ready", [], [], None))
    while True:
        job = jobs.get()
        if job is None:
            return
        key, fn, args, kwargs = job
        try:
            files, errors = _as_files(fn(*args, **kwargs))
            results.put((key, files, [(what, str(exc)) for what, exc in errors], None))
        except Exception as exc:   # one failed figure job, not the drawing of the others
            traceback.print_exc(file=sys.stderr)
            results.put((key, [], [], _message(exc)))


def _as_files(out):
    """(files, errors) of a job's return value."""
    if isinstance(out, tuple) and len(out) == 2 and isinstance(out[1], list):
        return list(out[0]), list(out[1])
    return list(out or []), []


def _message(exc) -> str:
    from ..errors import InputError
    return str(exc) if isinstance(exc, InputError) else f"{type(exc).__name__}: {exc}"


class Drawer:
    """Figure jobs of one run, here or on a second process (see the module).

    Parameters
    ----------
    background : bool
        Draw on one second process (started at once, so that its imports
        overlap the run's start); False: each job runs when it is given.
    """

    def __init__(self, background: bool = False):
        self._done_files, self._errors = [], []
        self._pending = {}            # key -> what, of the jobs given to the process
        self._proc = None
        self._next = 0
        if background:
            ctx = mp.get_context("spawn")   # a fresh interpreter: no inherited threads or locks
            self._jobs, self._results = ctx.Queue(), ctx.Queue()
            self._proc = ctx.Process(target=_serve, args=(self._jobs, self._results),
                                     name="coaster-exudyn drawing", daemon=True)
            self._proc.start()
            self._pending["ready"] = "the drawing process's start"

    @property
    def background(self) -> bool:
        return self._proc is not None

    @property
    def pending(self) -> int:
        """Jobs given to the drawing process and not finished."""
        return len([k for k in self._pending if k != "ready"])

    def draw(self, what: str, fn, *args, **kwargs) -> list:
        """Run ``fn(*args, **kwargs)`` (the job ``what``, named in an error):
        here, returning its files; or on the drawing process, returning []
        (its files come with :meth:`finish`). Here, an exception other than
        an interruption becomes an error of :meth:`finish`, as there."""
        if self._proc is None:
            try:
                files, errors = _as_files(fn(*args, **kwargs))
            except Exception as exc:   # as on the drawing process: the run goes on
                self._errors.append((what, FigureJobError(_message(exc))))
                return []
            self._errors += errors
            return files
        key = f"job{self._next}"
        self._next += 1
        self._pending[key] = what
        self._jobs.put((key, fn, args, kwargs))
        return []

    def errors(self) -> list:
        """(what, exception) of the jobs finished so far (and taken out)."""
        self._collect(block=False)
        out, self._errors = self._errors, []
        return out

    def finish(self, stop=None, on_wait=None) -> tuple[list, list]:
        """Wait for every job; (files, errors) of those not yet returned.

        ``stop`` (a :class:`~.control.StopRequest`) is checked while waiting:
        once requested the drawing ends (:meth:`close`) and the files of the
        jobs finished are returned. ``on_wait(n)`` is called once when ``n``
        jobs are still to be drawn."""
        if self._proc is not None and self.pending and on_wait is not None:
            on_wait(self.pending)
        while self._proc is not None and self.pending:
            if stop is not None and stop.requested:
                self.close()
                break
            self._collect(block=True)
        files, self._done_files = self._done_files, []
        errors, self._errors = self._errors, []
        return files, errors

    def _collect(self, block: bool):
        """Take the finished jobs' results off the queue (waiting at most
        :data:`POLL_S` when ``block``); a drawing process that died fails
        its pending jobs."""
        if self._proc is None:
            return
        while self._pending:
            try:
                key, files, errors, failure = self._results.get(timeout=POLL_S if block else 0.0)
            except queue.Empty:
                if not self._proc.is_alive():
                    for key, what in self._pending.items():
                        if key != "ready":
                            self._errors.append((what, FigureJobError(
                                f"the drawing process ended (exit {self._proc.exitcode})")))
                    self._pending.clear()
                return
            what = self._pending.pop(key, key)
            self._done_files += files
            self._errors += [(w, FigureJobError(m)) for w, m in errors]
            if failure is not None:
                self._errors.append((what, FigureJobError(failure)))
            block = False            # take what else is there, without waiting

    def close(self):
        """End the drawing process now (a queued job is not drawn)."""
        if self._proc is None:
            return
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join(timeout=5.0)
        self._proc = None
        self._pending.clear()
        for q in (self._jobs, self._results):
            q.cancel_join_thread()          # do not wait to flush a queue nobody reads
            q.close()

    def shutdown(self):
        """End the drawing process after its queued jobs (after :meth:`finish`)."""
        if self._proc is None:
            return
        self._jobs.put(None)
        self._proc.join(timeout=5.0)
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if exc[0] is None:
            self.shutdown()
        else:
            self.close()
        return False

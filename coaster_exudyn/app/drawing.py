"""Figures drawn while the run goes on: a :class:`Drawer` runs the figure
jobs of a scenario run either here, one after the other (``background``
False: a library call, a study case), or on one second process (the
``run`` and ``plot`` commands), so that the second core draws a finished case's figures
while the next case is simulated and the report is written.

Measured (``make demo``, 2 cores): drawn in one process its summary set
took 9.5 s, about 4.5 s of it drawing; with the second process 7.4 s
(``make bench``), the report's images the only drawing left on the main
path.

A job is a module-level function and its arguments, pickled here (a 5 s
case's arrays are 16 MB, ~20 ms; a job that cannot be pickled is an error
at once) and run there, returning the files it wrote, or ``(files,
errors)`` with ``errors`` a list of ``(what, exception)`` that the run lists
on its cases. A job that raises is an error of the run, not its end: the
others are drawn, and :meth:`Drawer.finish` returns the error with their
files; an exception other than :class:`~coaster_exudyn.errors.InputError`
also prints its traceback (a bug), here and there alike.

The drawing process ignores SIGINT (from its start: it is started with
SIGINT ignored): Ctrl-C reaches the main process, whose :meth:`Drawer.close`
ends the drawing at once; the files of the jobs finished by then are
returned, a job cut short leaves no file (the figures are written to a
temporary name and renamed, :func:`coaster_exudyn.plotting.layout.save_figure`).
The drawing process also ends when the main process is gone (killed).
"""
from __future__ import annotations

import multiprocessing as mp
import pickle
import queue
import signal
import sys
import threading
import traceback

POLL_S = 0.1
"""Wall time between two looks at the drawing process while waiting [s]."""

INTERRUPTED = "interrupted by the end of the drawing"
"""A job's failure text when :meth:`Drawer.close` ended it (not an error of the run)."""

PARENT_POLL_S = 1.0
"""Wall time between two looks of the drawing process at the main process [s]."""


class FigureJobError(Exception):
    """A figure job's failure, carried back from the drawing process as text."""


def _serve(jobs, results):
    """The drawing process: run each pickled job of ``jobs`` until None (or
    until the main process is gone), put ``(key, files, errors, failure)``
    on ``results``, all as text."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)        # the main process decides
    signal.signal(signal.SIGTERM, _end)                 # close(): unwind, no half-written file
    import matplotlib
    matplotlib.use("Agg")
    from ..plotting import real_plots, vibration_plots  # noqa: F401  (imported once, early)
    from ..plotting.layout import files_written
    results.put(("ready", [], [], None))
    parent = mp.parent_process()
    while True:
        try:
            payload = jobs.get(timeout=PARENT_POLL_S)
        except queue.Empty:
            if parent is not None and not parent.is_alive():
                return
            continue
        if payload is None:
            return
        key, fn, args, kwargs = pickle.loads(payload)
        with files_written() as written:
            try:
                files, errors = _as_files(fn(*args, **kwargs))
                results.put((key, [str(f) for f in files],
                             [(what, str(exc)) for what, exc in errors], None))
            except SystemExit:     # ended by close(): the figures finished are listed
                results.put((key, [str(f) for f in written], [], INTERRUPTED))
                raise
            except Exception as exc:   # one failed figure job, not the drawing of the others
                results.put((key, [str(f) for f in written], [], _failure(exc)))


def _end(signum, frame):
    raise SystemExit(128 + signum)


def _as_files(out):
    """(files, errors) of a job's return value."""
    if isinstance(out, tuple) and len(out) == 2 and isinstance(out[1], list):
        return list(out[0]), list(out[1])
    return list(out or []), []


def _failure(exc) -> str:
    """A job's exception as its error text; the traceback on stderr unless
    it is an input error (the data's fault, said in its message)."""
    from ..errors import InputError
    if isinstance(exc, InputError):
        return str(exc)
    traceback.print_exception(exc, file=sys.stderr)
    return f"{type(exc).__name__}: {exc}"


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
            self._start_ignoring_sigint()
            self._pending["ready"] = "the drawing process's start"

    def _start_ignoring_sigint(self):
        """Start the process with SIGINT ignored (an ignored signal stays
        ignored in the new interpreter: a Ctrl-C in its first milliseconds
        cannot kill it); this process's handler is restored at once."""
        if threading.current_thread() is not threading.main_thread():
            self._proc.start()
            return
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            self._proc.start()
        finally:
            signal.signal(signal.SIGINT, previous)

    @property
    def background(self) -> bool:
        return self._proc is not None

    @property
    def pid(self) -> int | None:
        """The drawing process's id (None: drawing here, or ended)."""
        return None if self._proc is None else self._proc.pid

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
                self._errors.append((what, FigureJobError(_failure(exc))))
                return []
            self._errors += errors
            return files
        key = f"job{self._next}"
        self._next += 1
        try:
            payload = pickle.dumps((key, fn, args, kwargs), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:   # e.g. a lambda: an error now, not a job that never ends
            self._errors.append((what, FigureJobError(f"cannot be sent to the drawing "
                                                      f"process: {type(exc).__name__}: {exc}")))
            return []
        self._pending[key] = what
        self._jobs.put(payload)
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
                break
            self._collect(block=True)
        if stop is not None and stop.requested:
            self._done_files += self.close()
        files, self._done_files = self._done_files, []
        errors, self._errors = self._errors, []
        return files, errors

    def _collect(self, block: bool, ended: bool = False):
        """Take the finished jobs' results off the queue (waiting at most
        :data:`POLL_S` when ``block``); a drawing process that died fails
        its pending jobs, unless :meth:`close` ``ended`` it."""
        if self._proc is None:
            return
        while self._pending:
            try:
                key, files, errors, failure = self._results.get(timeout=POLL_S if block else 0.0)
            except queue.Empty:
                if not ended and not self._proc.is_alive():
                    for key, what in self._pending.items():
                        if key != "ready":
                            self._errors.append((what, FigureJobError(
                                f"the drawing process ended (exit {self._proc.exitcode})")))
                    self._pending.clear()
                return
            what = self._pending.pop(key, key)
            self._done_files += files
            self._errors += [(w, FigureJobError(m)) for w, m in errors]
            if failure is not None and failure != INTERRUPTED:
                self._errors.append((what, FigureJobError(failure)))
            block = False            # take what else is there, without waiting

    def close(self) -> list:
        """End the drawing now: a job still queued or running is not drawn
        (a figure cut short leaves no file). Returns the files of the jobs
        finished and not yet returned by :meth:`finish`."""
        if self._proc is not None:
            self._collect(block=False)
            if self.pending or not self._proc.is_alive():
                self._proc.terminate()            # SIGTERM: the job unwinds (module docstring)
            else:
                self._jobs.put(None)              # idle: let it end by itself
            self._proc.join(timeout=2.0)
            if self._proc.is_alive():             # pragma: no cover - a stuck process
                self._proc.kill()
                self._proc.join(timeout=2.0)
            # what it said before it ended: the files of the job it was drawing
            self._collect(block=False, ended=True)
            self._proc = None
            self._pending.clear()
            for q in (self._jobs, self._results):
                q.cancel_join_thread()          # do not wait to flush a queue nobody reads
                q.close()
        files, self._done_files = self._done_files, []
        return files

"""Cooperative stop and progress reporting of runs and studies.

Exudyn's solver swallows a ``KeyboardInterrupt`` raised inside a Python
user function ("Exception ignored in ... weakref callback"), so Ctrl-C
cannot stop a run by an exception. Instead :class:`StopRequest` catches
SIGINT in a handler that only sets a flag; the post-step callback of
:func:`coaster_exudyn.real.simulate.simulate` checks the flag at every
output sample (every 2 ms of simulated time) and ends the run, which is then
saved as partial. A second Ctrl-C raises ``KeyboardInterrupt`` as usual.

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

from coaster_exudyn.errors import EXIT_INTERRUPTED  # noqa: F401  (its home: errors)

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

    def request(self) -> None:
        """Ask every run that checks this object to stop."""
        self._requested = True

    @property
    def requested(self) -> bool:
        if not self._requested and self.stop_file is not None:
            now = time.monotonic()
            if now >= self._next_poll:
                self._next_poll = now + STOP_POLL_S
                self._requested = os.path.exists(self.stop_file)
        return self._requested

    @contextmanager
    def catch_sigint(self):
        """SIGINT sets the flag (a second one raises KeyboardInterrupt) while
        the block runs; the previous handler is restored afterwards. Does
        nothing outside the main thread (signals go to the main thread)."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return

        def handler(signum, frame):
            if self._requested:
                raise KeyboardInterrupt
            self._requested = True
            print("\ninterrupt: stopping after the current step (Ctrl-C again to abort)",
                  file=sys.stderr, flush=True)

        previous = signal.signal(signal.SIGINT, handler)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)


def write_stop_file(path) -> None:
    """Create the stop file that workers poll."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text("stop requested\n")


class RunProgress:
    """Progress of one real-system run, as the ``callback`` of ``simulate``.

    A tqdm bar over simulated time (elapsed and remaining wall time) when
    stderr is a terminal, a plain line every 10 % otherwise, nothing when
    ``quiet``. Returns False (stop the run) once ``stop`` is requested.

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
        self.wall0 = None       # the first output time (after the model build and settling)

    def __call__(self, t, t_end, s_z):
        if self.wall0 is None:
            self.wall0 = time.perf_counter()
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
                wall = time.perf_counter() - self.wall0
                # time left from the rate so far: none before the first step
                left = f"~{wall * (t_end - t) / t:.0f} s left" if t > 0 else "starting"
                print(f"  {self.label}: t = {t:.3f} / {t_end:.3f} s, s_z = {s_z:.2f} m, "
                      f"{wall:.0f} s elapsed, {left}", file=sys.stderr, flush=True)
                self.next_line += t_end / 10.0
        return not (self.stop is not None and self.stop.requested)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def log(quiet: bool, message: str) -> None:
    """A status line on stderr unless quiet."""
    if not quiet:
        print(message, file=sys.stderr, flush=True)

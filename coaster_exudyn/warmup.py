"""Compile and cache every numba kernel once: ``python -m coaster_exudyn.warmup``.

numba compiles a kernel at its first call and, with ``cache=True``, writes
the machine code next to the source (``__pycache__/*.nbi`` index and
``*.nbc`` data). Without this the first run after an install pays the
compilation (a minute and more on a laptop core) inside its ideal ride and
its first contact call, and says nothing. ``make install`` runs this module:
it calls each cached kernel once on a tiny model (the ideal kinematics and
the ride kernel through a short ideal ride on a circle, the contact kernel
and the recorder's kernels through a 0.01 s :func:`~coaster_exudyn.real.simulate.simulate`),
so numba writes its cache and every later run loads it.

:func:`kernels_cached` tells a command whether that cache is there and
current (numba invalidates an index when its source file changes), so that
it can say "compiling numba kernels (first run after install, about N s)"
before a silent wait: :func:`compile_notice`.
"""
from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ENTRY_KERNELS = (
    ("coaster_exudyn.ideal._kernels", "solve_stations"),
    ("coaster_exudyn.ideal._kernels", "solve_train"),
    ("coaster_exudyn.ideal._ride_kernel", "integrate_ride"),
    ("coaster_exudyn.ideal._ride_kernel", "ride_rhs"),
    ("coaster_exudyn.contact.kernel", "contact_forces"),
    ("coaster_exudyn.real._state", "car_motion"),
    ("coaster_exudyn.real._state", "energies"),
)
"""The kernels a run calls from Python (module, name): their cache entries
hold the kernels they call inline, so these are the ones to check
(``solve_train``, the threaded kinematics, only where numba has threads)."""

COMPILE_SECONDS = 120
"""About how long the compilation of :data:`ENTRY_KERNELS` takes [s] on a
quiet core (a first run after install spent about 100 s compiling, issue
26); a loaded machine takes several times that (the warm-up: 550 s at a
load average of 10-14 on 2 cores)."""


def _index_valid(dispatcher) -> bool:
    """True if numba's on-disk index of ``dispatcher`` holds an entry for the
    current source (numba's own stamp check of mtime and size)."""
    cache = getattr(dispatcher, "_cache", None)
    cache_file = getattr(cache, "_cache_file", None)
    if cache_file is None:
        return False
    try:
        return bool(cache_file._load_index())
    except Exception:       # a changed numba layout: fall back to the file
        path = getattr(cache_file, "_index_path", None)
        return bool(path) and Path(path).exists()


def kernels_cached() -> bool:
    """True if every kernel of :data:`ENTRY_KERNELS` has a valid numba cache
    entry on disk (so a run loads them instead of compiling)."""
    import numba

    for module, name in ENTRY_KERNELS:
        if name == "solve_train" and numba.get_num_threads() == 1:
            continue
        try:
            dispatcher = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError):
            return False
        if not _index_valid(dispatcher):
            return False
    return True


def compile_notice(cached: bool | None = None) -> str | None:
    """The line a command prints before its first kernel call when the
    kernels are not cached (``cached``: default :func:`kernels_cached`),
    else None."""
    if kernels_cached() if cached is None else cached:
        return None
    return (f"compiling numba kernels (first run after install, about {COMPILE_SECONDS} s; "
            f"`python -m coaster_exudyn.warmup` does it once)")


def warm_up(verbose=True) -> float:
    """Call every cached kernel once on a tiny model; returns the wall time [s]."""
    import numpy as np

    from .ideal import rigid_train_gloads, simulate_ride
    from .ideal.kinematics import SERIAL_BELOW, solve_kinematics
    from .real.builder import RealOptions
    from .real.simulate import simulate
    from .tracks import Track
    from .train import Train

    def say(msg):
        if verbose:
            print(f"warm-up: {msg} ({time.perf_counter() - t0:.0f} s)", flush=True)

    t0 = time.perf_counter()
    train = Train.from_file(ROOT / "models" / "default.toml")
    rail = train.rail
    track = Track.circle(40.0, bank=0.2, gauge=rail.gauge, rail_radius=rail.rail_radius,
                         rail_offset=rail.rail_offset)
    say("ideal kinematics, serial and threaded")
    s = np.linspace(0.0, track.length, SERIAL_BELOW + 8, endpoint=False)
    solve_kinematics(track, train, s)           # threaded above SERIAL_BELOW stations
    solve_kinematics(track, train, s[:64])      # serial below
    say("ride kernel")
    ride = simulate_ride(track, train, s_start=0.0, v_start=10.0, t_end=1.0, drives=False)
    # from rest: the start check calls the kernel's right-hand side from Python
    simulate_ride(track, train, s_start=0.0, v_start=0.0, t_end=0.1, drives=False,
                  on_stall="flag", tables=None)
    rigid_train_gloads((track, train), ride)
    say("contact kernel (0.01 s of the real system)")
    result = simulate(track, train, ride=ride, duration=0.01, progress=False,
                      options=RealOptions())
    if not np.all(np.isfinite(result.car_acc)):
        raise RuntimeError("warm-up: the 0.01 s real run gave non-finite accelerations")
    took = time.perf_counter() - t0
    say(f"done, kernels cached: {kernels_cached()}")
    return took


def main(argv=None) -> int:
    if kernels_cached() and "--force" not in (argv if argv is not None else sys.argv[1:]):
        print("warm-up: numba kernels already cached")
        return 0
    warm_up()
    return 0 if kernels_cached() else 1


if __name__ == "__main__":
    sys.exit(main())

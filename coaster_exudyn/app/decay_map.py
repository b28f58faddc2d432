"""Perturbation-decay map runs: the paper's hard excitation (sec. 2.3 b) along a ride.

At stations s_i along a ride section the real train is run twice over the
same short window: once along the ideal ride alone (the baseline) and once
with a standard short half-sine pulse (:class:`~coaster_exudyn.excitation.
impulse.Impulse`) on one body, starting when the ideal front axle reaches
s_i. Each station is run with and without creep forces (``tangential``
True / False). :mod:`coaster_exudyn.analysis.decay_map` subtracts the
baseline and fits the decay per car.

A station's baseline and its pulse runs are one job of the one executor
(:func:`coaster_exudyn.app.execution.execute`), as a study's cases are: in
this process, on a local process pool or on Dask; the pulses branch off the
baseline at the pulse (:mod:`coaster_exudyn.app.decay_runs`, the numbers of
separate runs). Each run writes ``DIR/runs/<key>/`` (``case.json``,
``run.npz``), keyed by a hash of its inputs, and each group
``DIR/groups/<key>/case.json``, so a map started again runs only the groups
not done, and Ctrl-C stops it within a fraction of a second
(the runs done are kept; exit 130). A worker receives file paths, numbers
and the ideal ride's arrays and builds track, train and model itself (track
and train once per process, loaded by the pool's initializer).

Configuration file (layout in ``scripts/decay_map.toml``, read by
:class:`coaster_exudyn.schema.Reader`): ``track``, ``train``, ``[ride]``,
``[stations]``, ``[impulse]``, ``[run]``, ``[fit]``, ``[model]``,
``[stability]``. What a file does not set is what the package sets
elsewhere: the front axle's bogie mount of the train file, the step and
output step of :func:`coaster_exudyn.real.simulate.simulate`.
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from ..analysis.decay_map import analyse, fit_pulse, stability_from_csv
from .decay_runs import model_files, warm_worker
from .records import file_digest
from ..errors import InputError

from .decay_map_config import DecayMapConfig


@dataclass(frozen=True)
class RideArrays:
    """The ideal ride as plain arrays (picklable), see ``simulate_ride``."""

    t: np.ndarray
    s_z: np.ndarray
    v: np.ndarray
    a: np.ndarray


@dataclass(frozen=True)
class RunTask:
    """One run, as a worker receives it (paths, numbers, arrays only).

    ``front_axle_bogie_pitch``, ``step`` and ``output_step`` None: the
    train file's mount and simulate's defaults."""

    track: str
    train: str
    ride: RideArrays
    station: float
    t_start: float
    duration: float
    case: str
    direction: str | None
    body: str
    force: float
    torque: float
    pulse_duration: float
    front_axle_bogie_pitch: bool | None
    step: float | None
    output_step: float | None


@dataclass(frozen=True)
class RunJob:
    """A run as a job of :func:`coaster_exudyn.app.execution.execute`."""

    index: int
    key: str
    directory: str
    stop_file: str
    task: RunTask


def summed_timings(results) -> dict:
    """The phases of ``simulate()`` (``metadata["timings"]``: wall and CPU
    time [s]) summed over the runs that recorded them: what the map's
    simulated seconds cost inside the workers, the solver (``integrate``)
    against the rest."""
    total: dict = {}
    for r in results:
        for phase, t in (r.get("timings") or {}).items():
            acc = total.setdefault(phase, {"wall_s": 0.0, "cpu_s": 0.0})
            acc["wall_s"] += float(t["wall_s"])
            acc["cpu_s"] += float(t["cpu_s"])
    return total


def ride_arrays(ride) -> RideArrays:
    """The picklable arrays of an ideal ride."""
    t, s, v = (np.asarray(getattr(ride, k), float) for k in ("t", "s_z", "v"))
    a = getattr(ride, "a", None)
    return RideArrays(t, s, v, np.gradient(v, t) if a is None else np.asarray(a, float))


def check_stations(config, track, ride):
    """Stations inside the track and the ride's window; InputError otherwise.

    Each run needs ``pre`` seconds of ride before the station and ``post``
    after it.
    """
    s = config.stations
    src = config.source
    if not track.closed and (s[0] < 0 or s[-1] > track.length):
        raise InputError(f"stations [{s[0]:.6g}, {s[-1]:.6g}] m; allowed [0, "
                         f"{track.length:.6g}] m (the track)", source=src,
                         where="stations.s_from" if s[0] < 0 else "stations.s_to")
    rt, rs = np.asarray(ride.t, float), np.asarray(ride.s_z, float)
    lo = float(np.interp(rt[0] + config.pre, rt, rs))
    hi = float(np.interp(rt[-1] - config.post, rt, rs))
    if s[0] < lo - 1e-9 or s[-1] > hi + 1e-9 or hi < lo:
        raise InputError(f"stations [{s[0]:.6g}, {s[-1]:.6g}] m; allowed [{lo:.6g}, {hi:.6g}] m: "
                         f"the ideal ride (s_z from {rs[0]:.6g} to {rs[-1]:.6g} m) must cover "
                         f"pre = {config.pre} s before and post = {config.post} s after each "
                         f"station", source=src,
                         where="stations.s_from" if s[0] < lo - 1e-9 else "stations.s_to")


def make_tasks(config, ride) -> list:
    """All runs of the map: per station and case a baseline and one per direction."""
    rt, rs = np.asarray(ride.t, float), np.asarray(ride.s_z, float)
    arrays = ride_arrays(ride)
    tasks = []
    for s in config.stations:
        t_s = float(np.interp(s, rs, rt))
        for case in config.cases:
            for direction in (None, *config.directions):
                tasks.append(RunTask(
                    track=str(config.track), train=str(config.train), ride=arrays,
                    station=float(s), t_start=t_s - config.pre,
                    duration=config.pre + config.post, case=case, direction=direction,
                    body=config.body, force=config.force, torque=config.torque,
                    pulse_duration=config.pulse_duration,
                    front_axle_bogie_pitch=config.front_axle_bogie_pitch, step=config.step,
                    output_step=config.output_step))
    return tasks


def make_jobs(tasks, out_dir) -> list:
    """A :class:`RunJob` per task, keyed by a hash of what determines its
    result: the track and train file contents, the ideal ride's arrays, the
    task's numbers and the package version."""
    from .. import __version__
    out = Path(out_dir)
    files, jobs = {}, []
    ride_digest = {}
    for i, task in enumerate(tasks):
        for p in (task.track, task.train):
            if p not in files:
                files[p] = file_digest(p)
        rid = id(task.ride)
        if rid not in ride_digest:
            h = hashlib.sha256()
            for a in (task.ride.t, task.ride.s_z, task.ride.v, task.ride.a):
                h.update(np.ascontiguousarray(a, float).tobytes())
            ride_digest[rid] = h.hexdigest()
        numbers = {k: v for k, v in asdict(replace(task, ride=None)).items()
                   if k not in ("track", "train", "ride")}
        blob = json.dumps(dict(track=files[task.track], train=files[task.train],
                               ride=ride_digest[rid], task=numbers, version=__version__),
                          sort_keys=True, default=str)
        key = hashlib.sha256(blob.encode()).hexdigest()[:16]
        jobs.append(RunJob(index=i, key=key, directory=str(out / "runs" / key),
                           stop_file=str(out / ".stop"), task=task))
    return jobs


def _ride_kw(config) -> dict:
    return dict(s_start=config.ride_s_start, v_start=config.ride_v_start,
                laps=config.ride_laps, on_stall="flag")


class _GroupFits:
    """``on_done`` of the map's executor: a group done, its runs are read
    and its pulses fitted (:func:`~coaster_exudyn.analysis.decay_map.fit_pulse`)
    in this process while the workers run the other groups, instead of all
    after them. ``runs`` and ``fitted`` are keyed by the runs' task index."""

    def __init__(self, config, track, groups):
        self.config, self.track, self.groups = config, track, groups
        self.runs, self.fitted = {}, {}

    def __call__(self, record):
        from .decay_runs import load_run
        from .records import DONE
        if record.get("status") != DONE:
            return
        group = self.groups[record["index"]]
        try:
            runs = {j.index: load_run(j) for j in group.runs}
            if not all(r["done"] for r in runs.values()):
                return      # a record not readable yet (a shared file system): read again below
            base = runs[group.runs[0].index]
            for j in group.runs[1:]:
                if not (base["partial"] or runs[j.index]["partial"]):
                    self.fitted[j.index] = fit_pulse(self.config, self.track, j.task,
                                                     runs[j.index], base)
            self.runs.update(runs)
        except Exception:   # fitted again by analyse(), which raises the error
            return


def run_decay_map(config: DecayMapConfig, out_dir, *, workers=None, dask=None, scheduler=None,
                  quiet=False, ride=None, fork=True):
    """Build the ideal ride, run every station's runs, fit, collect.

    Parameters
    ----------
    config : DecayMapConfig
    out_dir : path
        The map's directory: ``runs/<key>/`` per run, ``groups/<key>/`` per
        station and case (a group not done runs again whole), ``cache/``
        (the ideal ride, :mod:`coaster_exudyn.app.cache`). The same call
        again loads the runs done and analyses them
        (:func:`coaster_exudyn.analysis.decay_map.analyse`) without running them.
    workers, dask, scheduler, quiet
        As for a study (:func:`coaster_exudyn.app.execution.execute`):
        default one local process per core; 1 runs in this process.
    ride : object with arrays ``t``, ``s_z``, ``v``, ``a``, optional
        The ideal ride; default ``simulate_ride`` with the config's ride
        settings (through the cache).
    fork : bool, optional
        False: never branch the pulse runs off their baseline by ``os.fork``
        (:mod:`coaster_exudyn.app.decay_runs`; the same numbers either way);
        True (default): wherever a group runs allows it (``decay_runs.can_fork``).

    Returns
    -------
    (DecayMap or None, int)
        The map (None when interrupted) and the exit code: 0 all runs
        done, 1 some failed, 130 interrupted (run again to resume).

    Raises
    ------
    InputError
        Stations off the track or outside the ideal ride (naming the key and
        the allowed range).
    """
    from .. import __version__
    from . import cache
    from .control import EXIT_INTERRUPTED
    from .decay_runs import load_run, make_groups, run_group
    from .records import DONE, read_case
    from .execution import execute

    wall0 = time.perf_counter()
    out = Path(out_dir)
    track, train = model_files(str(config.track), str(config.train))
    if ride is None:
        cache.use_directory(out / "cache")
        ride = cache.ideal_ride(track, train, _ride_kw(config),
                                track_source=(str(config.track), {}))
    check_stations(config, track, ride)
    from ..excitation.impulse import Impulse
    try:       # a car the train does not have: before any run
        Impulse(body=config.body, s_position=0.0, duration=config.pulse_duration,
                force=(1.0, 0.0, 0.0)).check_body(train.n_cars, getattr(train, "source", None))
    except InputError as exc:
        raise InputError(exc.detail, source=config.source, where="impulse.body") from None
    tasks = make_tasks(config, ride)
    jobs = make_jobs(tasks, out)
    groups = make_groups(jobs, out, fork=fork)
    out.mkdir(parents=True, exist_ok=True)
    runs_now = sum(len(g.runs) for g in groups
                   if (read_case(g.directory) or {}).get("status") != DONE)
    fits = _GroupFits(config, track, groups)
    interrupted, backend = execute(
        groups, run_group, out, workers=workers, dask=dask, scheduler=scheduler, quiet=quiet,
        name=f"decay map ({len(jobs)} runs)", label="decay map", unit="group",
        warm=(warm_worker, (str(config.track), str(config.train))), on_done=fits)
    if interrupted:
        return None, EXIT_INTERRUPTED
    # the runs stay in runs/<key>/: the same command again re-analyses them
    # without running them (a copy of all in one file was 108 MB for 72 runs)
    results = [fits.runs[j.index] if j.index in fits.runs else load_run(j) for j in jobs]
    stability = None
    if config.stability_csv is not None:
        stability = stability_from_csv(config.stability_csv, config.cases)
    elif config.stability:
        from ..real.builder import RealOptions
        from ..real.linearize import stability_along_track
        stability = {"s": config.stations}
        for case in config.cases:
            _, zeta, freq = stability_along_track(
                track, train, ride, config.stations,
                options=RealOptions(tangential=(case == "tangential"),
                                    front_axle_bogie_pitch=config.front_axle_bogie_pitch))
            stability[f"{case}_least_zeta"] = zeta
            stability[f"{case}_freq_hz"] = freq
    meta = {"version": __version__, "config": {k: (str(v) if isinstance(v, Path) else v)
                                               for k, v in asdict(config).items()},
            "n_runs": len(tasks), "n_runs_run": runs_now, "backend": backend,
            "wall_s": time.perf_counter() - wall0,
            "run_wall_s": [float(r.get("wall", math.nan)) for r in results],
            "run_phases": summed_timings(results),
            "run_phases_runs": sum(1 for r in results if r.get("timings")),
            "run_integrated_s": float(sum(r.get("integrated_s", 0.0) for r in results
                                          if r.get("timings")))}
    dm = analyse(config, track, tasks, results, stability=stability, metadata=meta, fitted=fits.fitted)
    return dm, (1 if dm.failures else 0)

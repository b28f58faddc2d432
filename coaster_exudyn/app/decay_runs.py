"""The worker side of a decay map: a station's baseline and its pulses as one job.

A decay map (:mod:`coaster_exudyn.app.decay_map`) runs, per station and
contact case, a baseline along the ideal ride and one run per pulse
direction. Until the pulse starts these runs are the same computation:
the pulses' loads are zero there, and a zero load adds +0.0 to Exudyn's
residual. So a :class:`GroupJob` builds the model once with every pulse
dormant (:class:`~coaster_exudyn.excitation.impulse.PulseLoad`), runs it
to the step at which the pulses start, and there branches off one run per
pulse (:class:`PulseBranches`, a step hook of
:meth:`~coaster_exudyn.real.run.RealRun.integrate`):

- on Linux by ``os.fork``: each child arms its pulse, integrates on to the
  end, writes its run and exits; the parent waits for it, forks the next,
  and then integrates on as the baseline. The children continue the very
  state of the solver (the generalized-alpha history, the modified
  Newton's Jacobian, the extrapolated start's history), so each branch is
  its separate run to the bit, and the settle and the 0.3 s before the
  pulse are computed once instead of once per run (15 % of the decay map's
  simulated time with three directions);
- elsewhere (not Linux, a process with other threads, or ``fork=False``)
  each member runs the whole window itself, its pulse armed at the pulse:
  the same numbers (``tests/test_decay_map.py`` compares
  the two to the bit), at the cost of separate runs.

Each member run keeps its own directory ``DIR/runs/<key>/`` (``case.json``,
``run.npz``), keyed as before by its inputs (:func:`~coaster_exudyn.app.decay_map.make_jobs`),
so the analysis reads runs, not groups; the group's ``case.json`` in
``DIR/groups/<key>/`` says whether the whole group is done (the executor's
resume). A group that did not finish runs again whole.
"""
from __future__ import annotations

import hashlib
import math
import os
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..analysis.decay_map import run_label
from .records import DONE, INTERRUPTED, read_case, write_json

ARRAYS = ("t", "car_acc", "creep", "wheel_s", "wheel_car")
"""The arrays of a run kept in its ``run.npz``."""


@lru_cache(maxsize=4)
def model_files(track_path: str, train_path: str):
    """(Track, Train) of two files, read once per process."""
    from ..tracks import Track
    from ..train import Train
    return Track.from_file(track_path), Train.from_file(train_path)


def warm_worker(track_path: str, train_path: str) -> None:
    """Pool initializer: import the runs' modules and read their track and
    train once, before the first group."""
    from ..excitation import impulse  # noqa: F401
    from ..ideal import kinematics  # noqa: F401
    from ..real import simulate  # noqa: F401
    model_files(track_path, train_path)


_BODY_AXIS = {"lateral": 1, "vertical": 2, "yaw": 2}  # body axis of force / torque


def pulse_vector(track, train, station, body, direction, force, torque):
    """World-frame peak vector of the pulse: the body's ideal axis at the station.

    Returns
    -------
    (3,) ndarray and bool
        The vector [N or N m] and True for a torque.
    """
    from ..ideal.kinematics import body_index, solve_kinematics
    kin = solve_kinematics(track, train, np.array([float(station)]))
    R = kin.body_rotation[0, body_index(body)]
    axis = R[:, _BODY_AXIS[direction]]
    if direction == "yaw":
        return torque * axis, True
    return force * axis, False


@dataclass(frozen=True)
class GroupJob:
    """A baseline and its pulse runs (:class:`~coaster_exudyn.app.decay_map.RunJob`,
    baseline first) as one job of :func:`coaster_exudyn.app.execution.execute`.
    ``fork``: branch the pulses off the baseline by ``os.fork`` (else each
    member runs on its own)."""

    index: int
    key: str
    directory: str
    stop_file: str
    runs: tuple
    fork: bool

    @property
    def label(self) -> str:
        """``s = 150.0 m, normal``."""
        t = self.runs[0].task
        return f"s = {t.station:.1f} m, {t.case}"


def can_fork() -> bool:
    """True where this process branches the pulses by ``os.fork``: on Linux
    (a forked child of a process that loaded Accelerate or Objective-C
    libraries, as on macOS, is not safe; Windows has no fork) and when it
    runs no other thread (a lock another thread holds at the fork stays
    held in the child: a progress bar's monitor thread, a Dask worker's
    event loop). Decided where the group runs, not where it was made."""
    import sys
    import threading
    return (hasattr(os, "fork") and sys.platform.startswith("linux")
            and threading.active_count() == 1)


def make_groups(jobs, out_dir, fork=True) -> list:
    """The runs of a map as groups: per station and case its baseline (the
    job without a direction) and its pulses. ``fork`` False: never branch
    by ``os.fork``; True: where the group runs allows it (:func:`can_fork`)."""
    by = {}
    for job in jobs:
        t = job.task
        by.setdefault((t.station, t.case), []).append(job)
    # the longest first (runs with creep forces cost 10-25 % more: the
    # decay map's groups took 1.08-1.52 s with, 0.99-1.48 s without), so that
    # the last jobs, which decide how long one worker idles at the end, are
    # short ones; the analysis reads the runs in the order of the tasks
    order = sorted(by, key=lambda sc: sc[1] != "tangential")
    groups = []
    for i, members in enumerate(by[k] for k in order):
        members = sorted(members, key=lambda j: j.task.direction is not None)
        if members[0].task.direction is not None:
            raise ValueError(f"group {run_label(members[0].task)} has no baseline run")
        key = hashlib.sha256(" ".join(j.key for j in members).encode()).hexdigest()[:16]
        groups.append(GroupJob(index=i, key=key, directory=str(Path(out_dir) / "groups" / key),
                               stop_file=members[0].stop_file, runs=tuple(members),
                               fork=bool(fork)))
    return groups


class PulseBranches:
    """Step hook of a group's run: at the first step whose end time reaches
    the pulses' start, branch into ``members`` (indices of the run's
    :attr:`~coaster_exudyn.real.run.RealRun.pulse_loads`).

    ``fork`` True: a child process per member, one after the other, each
    with its pulse armed (:attr:`branch` is its index there, None in the
    parent, which goes on as the baseline); no more are forked once
    ``stop`` is requested. ``fork`` False: the one member given is armed in
    this process (a member run on its own).

    After the run, :attr:`children` holds ``(member, exit code)`` of the
    children the parent waited for (a negative code: killed by that
    signal), :attr:`forked` the members forked, :attr:`error` a fork that
    failed (the members not forked are then run on their own),
    :attr:`wait_wall_s` the wall time spent forking and waiting [s]
    (outside this run: ``simulate`` does not count it as integration),
    :attr:`t_branch` the run time of the step start at which the branches
    began [s] (None: not reached).
    """

    def __init__(self, members, fork, stop=None):
        self.members, self.fork, self.stop = tuple(members), bool(fork), stop
        if not self.fork and len(self.members) > 1:
            raise ValueError("without fork a run branches into one member at most")
        self.parent_pid = os.getpid()
        self.branch = None
        self.children, self.forked = [], []
        self.error = None
        self.wait_wall_s = 0.0
        self.t_branch = None
        self.run = None
        self._t_pulse = math.inf

    @property
    def in_child(self) -> bool:
        """True in a forked child (by its process id: also before it knows
        its branch)."""
        return os.getpid() != self.parent_pid

    def attach(self, run):
        """The built run: every pulse dormant until branched into."""
        self.run = run
        for pulse in run.pulse_loads:
            pulse.armed = False
        starts = {p.t_imp for p in run.pulse_loads}
        if len(starts) > 1:
            raise ValueError(f"the pulses of one group start at one time, got {sorted(starts)}")
        self._t_pulse = starts.pop() if starts else math.inf

    def __call__(self, t):
        if self.t_branch is not None or t < self._t_pulse:
            return
        import exudyn as exu
        self.t_branch = float(self.run.mbs.systemData.GetTime(exu.ConfigurationType.StartOfStep))
        if not self.fork:
            for k in self.members:
                self.run.pulse_loads[k].arm()
                self.branch = k
            return
        for k in self.members:
            if self.stop is not None and self.stop.requested:
                return
            try:
                self._fork(k)
            except Exception as exc:       # e.g. no memory for a process: the rest alone
                self.error = exc
                return
            if self.in_child:
                return

    def _fork(self, k):
        """Fork the child of member ``k`` and (in the parent) wait for it.
        SIGINT is blocked across the fork, so that a Ctrl-C cannot land in
        the child before it knows what it is."""
        import signal
        w0 = time.perf_counter()
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            pid = os.fork()
            if pid == 0:
                self.branch = k
                self.wait_wall_s = 0.0     # the parent's waits were before this child
                self.run.pulse_loads[k].arm()
                # numba's threading layer does not survive a fork: the
                # kernels' serial branches (as in a forked pool worker)
                import numba
                numba.set_num_threads(1)
                # the child records from here on (PhaseTimes forgets the
                # parent's phases by itself)
                self.run.recorder.wall_s = 0.0
                return
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        self.forked.append(k)
        try:
            _, status = os.waitpid(pid, 0)
        except BaseException:              # a second Ctrl-C: no child left behind
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise
        finally:
            self.wait_wall_s += time.perf_counter() - w0
        self.children.append((k, os.waitstatus_to_exitcode(status)))


def _simulate(task, pulses, branches, stop):
    """One pass of a group's model: the run dict the map keeps (see
    :func:`run_group`), in the parent and in each forked child."""
    from ..contact import kernel as ck
    from ..errors import SimulationError
    from ..real.builder import RealOptions
    from ..real.simulate import simulate

    wall0 = time.perf_counter()
    track, train = model_files(task.track, task.train)
    steps = {k: v for k, v in (("step", task.step), ("output_step", task.output_step))
             if v is not None}
    callback = None if stop is None else (lambda t, t_end, s_z: not stop.requested)
    partial, message = False, ""
    try:
        r = simulate(track, train, ride=task.ride, t_start=task.t_start, duration=task.duration,
                     progress=False, impulses=pulses, callback=callback, step_hook=branches,
                     options=RealOptions(tangential=(task.case == "tangential"),
                                         front_axle_bogie_pitch=task.front_axle_bogie_pitch),
                     **steps)
    except SimulationError as exc:
        r = exc.partial_result
        partial, message = True, str(exc)
        if r is None:
            return {"partial": True, "message": message, "wall": time.perf_counter() - wall0}
    d = r.wheel_diag
    creep = np.stack([d[:, :, ck.D_FX], d[:, :, ck.D_FY], d[:, :, ck.D_V] * d[:, :, ck.D_SX],
                      d[:, :, ck.D_V] * d[:, :, ck.D_SY]], axis=-1)
    t_pulse = branches.run.pulse_loads[0].t_imp if branches.run.pulse_loads else math.nan
    return {"t": r.t, "car_acc": r.car_acc, "creep": creep, "wheel_s": d[:, :, ck.D_S],
            "wheel_car": np.array([int(lab[0]) for lab in r.wheel_labels]),
            "t_pulse": t_pulse, "partial": partial or r.partial,
            "message": message or r.message, "wall": time.perf_counter() - wall0,
            "timings": r.metadata.get("timings")}


def group_pulses(group):
    """The group's pulses (:class:`~coaster_exudyn.excitation.impulse.Impulse`,
    one per pulse run, in order) at its station."""
    from ..excitation.impulse import Impulse
    out = []
    for job in group.runs[1:]:
        t = job.task
        track, train = model_files(t.track, t.train)
        vec, is_torque = pulse_vector(track, train, t.station, t.body, t.direction, t.force,
                                      t.torque)
        kw = {"torque" if is_torque else "force": tuple(float(x) for x in vec)}
        out.append(Impulse(body=t.body, s_position=float(t.station), duration=t.pulse_duration,
                           name=f"pulse_{t.direction}", **kw))
    return out


def _start_record(job):
    record = dict(index=job.index, key=job.key, label=run_label(job.task), status="running",
                  error="", pid=os.getpid(), started_unix=time.time())
    write_json(Path(job.directory) / "case.json", record)
    return record


def _finish_record(job, record, res, stop, integrated_s):
    """Write a member's ``run.npz`` and final ``case.json`` from its run dict."""
    d = Path(job.directory)
    arrays = {k: res[k] for k in ARRAYS if k in res}
    if arrays:
        tmp = d / "run.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, d / "run.npz")
    if stop is not None and stop.requested:
        record.update(status=INTERRUPTED, error="interrupted")
    else:
        # a run the physics stopped early is done: the analysis lists it
        record.update(status=DONE, partial=bool(res["partial"]), message=res["message"],
                      t_pulse=res.get("t_pulse", math.nan), run_wall_s=res["wall"],
                      timings=res.get("timings"), integrated_s=integrated_s)
    record["pid"] = os.getpid()
    record["wall_time_s"] = time.perf_counter() - record.pop("_wall0")
    record["finished_unix"] = time.time()
    write_json(d / "case.json", record)
    return record


def run_group(group: GroupJob, stop=None) -> dict:
    """Run a group (its baseline and pulse runs) and record each member in
    its directory: ``run.npz`` (``t`` [s], ``car_acc`` (nt, n_cars, 3) [g],
    ``creep`` (nt, n_wheels, 4): F_x, F_y [N], slip velocities V s_x,
    V s_y [m/s], ``wheel_s`` [m], ``wheel_car``) and ``case.json`` (status
    ``done``, ``failed`` or ``interrupted``, the message, the pulse's run
    time ``t_pulse`` [s], the phases of ``simulate()`` and the seconds it
    integrated). Returns the group's record (``DIR/groups/<key>/case.json``):
    done when every member is."""
    from .control import StopRequest
    wall0 = time.perf_counter()
    stop = stop or StopRequest(group.stop_file or None)
    gdir = Path(group.directory)
    gdir.mkdir(parents=True, exist_ok=True)
    record = dict(index=group.index, key=group.key, label=group.label, status="running",
                  error="", runs=[j.key for j in group.runs], fork=group.fork, pid=os.getpid(),
                  started_unix=time.time())
    write_json(gdir / "case.json", record)
    members = {}
    for job in group.runs:
        Path(job.directory).mkdir(parents=True, exist_ok=True)
        members[job.key] = {**_start_record(job), "_wall0": wall0}
    error = ""
    owner = os.getpid()
    try:
        if stop.requested:
            error = "interrupted before the start"
        elif group.fork and can_fork():
            _run_forked(group, members, stop)
        else:
            _run_alone(group, members, stop)
    except Exception as exc:   # one failed group, not the map
        error = f"{type(exc).__name__}: {exc}"
    finally:
        if os.getpid() != owner:   # a forked branch never returns from here
            os._exit(70)
    for job in group.runs:     # a member left running: stopped before its start, or failed
        if (read_case(job.directory) or {}).get("status") == "running":
            rec = {k: v for k, v in members[job.key].items() if k != "_wall0"}
            if stop.requested:
                rec.update(status=INTERRUPTED, error=rec["error"] or error or "interrupted")
            else:
                rec.update(status="failed", error=rec["error"] or error or "not run")
            rec["finished_unix"] = time.time()
            write_json(Path(job.directory) / "case.json", rec)
    statuses = [(read_case(j.directory) or {}).get("status") for j in group.runs]
    if all(s == DONE for s in statuses):
        record["status"] = DONE
    else:
        record["status"] = INTERRUPTED if INTERRUPTED in statuses else "failed"
        record["error"] = error or "; ".join(
            f"{run_label(j.task)}: {(read_case(j.directory) or {}).get('error', '')}"
            for j, s in zip(group.runs, statuses) if s != DONE)
    record["wall_time_s"] = time.perf_counter() - wall0
    record["finished_unix"] = time.time()
    write_json(gdir / "case.json", record)
    return record


def _run_forked(group, members, stop):
    """The baseline, the pulses forked off it at the pulse (see the module)."""
    from ..real.timings import forked_at
    pulses = group_pulses(group)
    base = group.runs[0]
    branches = PulseBranches(range(len(pulses)), fork=True, stop=stop)
    try:
        res = _simulate(base.task, pulses, branches, stop)
    except BaseException as exc:
        if branches.in_child:      # never back into the worker's loop
            _child_failed(group, branches, members, exc)
        raise
    if branches.in_child:
        try:
            job = group.runs[1 + branches.branch]
            fork_wall = forked_at()
            res["wall"] = time.perf_counter() - fork_wall
            members[job.key]["_wall0"] = fork_wall
            _finish_record(job, members[job.key], res, stop, job.task.duration - branches.t_branch)
        except BaseException as exc:
            _child_failed(group, branches, members, exc)
        os._exit(0)
    res["wall"] -= branches.wait_wall_s
    for k, code in branches.children:
        if code != 0:
            members[group.runs[1 + k].key]["error"] = (
                f"its branch process ended with exit code {code}" if code > 0 else
                f"its branch process was killed by signal {-code}")
    if branches.t_branch is None and (res["partial"] or stop.requested):
        # the run ended before the pulse (a failure or a stop): a pulse run
        # alone would have computed this very run; its cost is the baseline's
        for job in group.runs[1:]:
            _finish_record(job, dict(members[job.key]), {**res, "timings": None, "wall": 0.0},
                           stop, 0.0)
    elif branches.t_branch is None:
        for job in group.runs[1:]:
            members[job.key]["error"] = (f"the run ended at t = {res['t'][-1]:.4f} s, before the "
                                         f"pulses' start at t = {branches._t_pulse:.4f} s")
    _finish_record(base, members[base.key], res, stop, base.task.duration)
    if branches.t_branch is not None and not stop.requested:
        # members a failed fork left out: each on its own
        for k in range(len(pulses)):
            if k not in branches.forked:
                _run_member(group, 1 + k, pulses, members, stop)


def _child_failed(group, branches, members, exc):
    """A forked branch that raised: record it failed and end the process."""
    try:
        if branches.branch is not None:
            job = group.runs[1 + branches.branch]
            rec = {k: v for k, v in members[job.key].items() if k != "_wall0"}
            rec.update(status="failed", error=f"{type(exc).__name__}: {exc}", pid=os.getpid(),
                       finished_unix=time.time())
            write_json(Path(job.directory) / "case.json", rec)
    finally:
        os._exit(1)


def _run_member(group, k, pulses, members, stop):
    """Member ``k`` of a group on its own (0 the baseline): the whole
    window, its pulse armed at the pulse."""
    job = group.runs[k]
    members[job.key]["_wall0"] = time.perf_counter()
    branches = PulseBranches(() if k == 0 else (k - 1,), fork=False)
    res = _simulate(job.task, pulses, branches, stop)
    _finish_record(job, members[job.key], res, stop, job.task.duration)


def _run_alone(group, members, stop):
    """Each member on its own (no fork)."""
    pulses = group_pulses(group)
    for k in range(len(group.runs)):
        if stop.requested:
            return
        _run_member(group, k, pulses, members, stop)


def load_run(job) -> dict:
    """A member run as :func:`run_group` recorded it (from its directory): the
    arrays of its ``run.npz``, ``done`` (its record says so), ``partial``,
    ``message``, ``t_pulse`` [s], ``wall`` [s], ``timings`` and
    ``integrated_s`` [s]."""
    rec = read_case(job.directory) or {}
    if rec.get("status") != DONE:
        return {"done": False, "partial": True, "message": rec.get("error") or "not run",
                "wall": rec.get("wall_time_s", math.nan)}
    out = {"done": True, "partial": rec["partial"], "message": rec["message"],
           "t_pulse": rec["t_pulse"],
           "wall": rec["run_wall_s"], "timings": rec.get("timings"),
           "integrated_s": rec.get("integrated_s", math.nan)}
    path = Path(job.directory) / "run.npz"
    if path.is_file():
        with np.load(path) as z:
            out.update({k: z[k] for k in z.files})
    elif not out["partial"]:
        out.update(partial=True, message="run.npz missing")
    return out

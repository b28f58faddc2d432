"""Benchmark: a 4-case study on 2 worker processes against the same serially, and the machine's floor.

``main(out_dir)`` writes a small study (creep on a straight track, the
2 x 2 grid mu0 x v_start of tests/test_study.py) and runs it from scratch
as a user does, each run a fresh ``python -m coaster_exudyn study`` process
(interpreter start and imports included): serially (``--workers 1``) and on
a 2-process pool (``--workers 2``). ``two_workers_over_serial`` is the
ratio of the wall times (the goal of issue 12 is <= 0.55; 0.5 is perfect).
It is measured for two case sizes, a 1 s window (``*_1s``) and a 4 s
window (``*_4s``), each in two rounds of a serial run followed by a pool
run: the ratio is the mean of the rounds' ratios (``*_rounds``), each of
two runs a minute apart, at about the same machine speed (it moves by up
to 1.6x within an hour); the times are the rounds' means and the
timeline the last pool run's. A study pays a fixed cost (the main
process's imports and case resolution, each worker's first calls, numba's
cache loads among them, the table at the end) that a short case cannot hide.

The hardware floor is measured in the same run: of two warmed processes,
one runs a case (1 s window) alone while the other waits, then both run it
at the same time (started together through a file barrier); three times,
alternating, best of three each.
``floor_two_over_one`` is the concurrent case's wall time over the lone
one's; no software beats ``floor_ratio = floor_two_over_one / 2`` for a
study of equal cases on two workers, and ``ratio_over_floor`` (the ratio
divided by ``floor_ratio``) is what software can still improve (1.0:
nothing). ``load_average_before`` and ``load_average_after`` are the
machine's 1-minute load average (other processes share the two cores).

``*_warm_1s``: the 1 s study run again in one process after one case has
run there, serially and on the pool; the ratio without the one-time
start-up costs (what a long study approaches).

The pool run's ``DIR/timeline.json`` (see :mod:`coaster_exudyn.app.execution`)
gives ``timeline_*``: the study resolved, the pool started, the first case
started, the cases done, the table written [s from the study's start], and
the idle time at the end, of the last pool run (the last case's end minus the other worker's).

``case_overhead_*`` (issue 26: "a 0.3 s case inside a study, after the
first: at most 1.5 s wall plus its simulate() time; the first case of a
fresh study: at most 3x that"): a study of 4 cases (2 with ``--quick``) of
0.3 s windows (0.25 s with ``--quick``) over ``scripts/scenarios/quick.toml`` (both contact cases,
so two ``simulate()`` runs a case; the grid varies the rider mass, so two of
the cases compute their own ideal ride, and the creep law, so two reuse
one), run serially in a fresh ``python -m coaster_exudyn study`` process.
A case's overhead is its wall time (``timeline.json``: its ``case.json``
start to end) minus the ``wall_time_s`` of its ``simulate()`` runs
(``real/<contact>/metadata.json``): ``first_case_overhead_s`` of the first
case, ``case_overhead_after_first_s`` the mean over the others (and
``case_overheads_s`` each), ``case_simulate_s`` their ``simulate()`` times.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

TRACK = """name = "runway"
gauge = 1.1
rail_offset = 0.0
rail_radius = 0.0254
closed = false
[start]
position = [0.0, 0.0, 2.0]
heading_deg = 0.0
[[elements]]
type = "straight"
name = "runway"
length = 80.0
"""

SCENARIO = """name = "bench"
track = "runway.toml"
train = "{train}"
[ride]
s_start = "runway + 20.0"
v_start = 10.0
[window]
t_start = 0.0
duration = {duration}
[contact]
tangential = true
[analysis]
window_s = 0.1
figures = []
"""

STUDY = """name = "bench_study"
scenario = "bench.toml"
[axes]
"train.wheel_types.*.mu0" = [0.3, 0.6]
"ride.v_start" = [8.0, 10.0]
"""


CASE_STUDY = """name = "case_overhead"
scenario = "{scenario}"
[set]
"window.duration" = {duration}
[axes]
"train.car.rider_mass" = [75.0, 90.0]
"train.wheel_types.*.mu0" = {mu0}
"""
def _env():
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    return env


def _write(d, window, quick=False):
    d.mkdir(parents=True, exist_ok=True)
    (d / "runway.toml").write_text(TRACK)
    (d / "bench.toml").write_text(SCENARIO.format(train=ROOT / "models" / "default.toml",
                                                  duration=window))
    study = STUDY
    if quick:   # 2 cases: one per worker
        study = study.replace("\"ride.v_start\" = [8.0, 10.0]\n", "")
    (d / "study.toml").write_text(study)


def _run_cli(d, out, workers):
    """Wall time [s] of one fresh ``coaster-exudyn study`` process."""
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "coaster_exudyn", "study", str(d / "study.toml"),
                           "--out", str(out), "--workers", str(workers), "--quiet",
                           "--no-plots"], env=_env(), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"study on {workers} worker(s) failed (exit {proc.returncode}): "
                           f"{proc.stderr[-2000:]}{proc.stdout[-2000:]}")
    return wall


def _wait_for(barrier, pattern, n):
    while len(list(barrier.glob(pattern))) < n:
        time.sleep(0.005)


def floor_worker(study_path, barrier, rank, reps):
    """One of the two floor processes: warm up on case 1 of the study, then
    ``reps`` times: process 0 times the case alone (process 1 waits), then
    both time it together (started through the files in ``barrier``).
    Prints ``[[alone times], [together times]]`` (process 1: no alone times)."""
    import dataclasses
    from coaster_exudyn.app.execution import run_case
    from coaster_exudyn.app.study import Study
    barrier = Path(barrier)
    base = barrier / f"cases_{rank}"
    spec = Study.from_file(study_path).resolve(base)[1]

    def timed(name):
        t0 = time.perf_counter()
        rec = run_case(dataclasses.replace(spec, directory=str(base / name)))
        if rec["status"] != "done":
            raise RuntimeError(f"floor case: {rec['error']}")
        return time.perf_counter() - t0

    run_case(dataclasses.replace(spec, directory=str(base / "warm")))
    alone, together = [], []
    for r in range(reps):
        (barrier / f"ready_{r}_{rank}").touch()
        _wait_for(barrier, f"ready_{r}_*", 2)
        if rank == 0:
            alone.append(timed(f"alone{r}"))
            (barrier / f"alone_done_{r}").touch()
        _wait_for(barrier, f"alone_done_{r}", 1)
        (barrier / f"go_{r}_{rank}").touch()
        _wait_for(barrier, f"go_{r}_*", 2)
        together.append(timed(f"together{r}"))
    print(json.dumps([alone, together]))


def _floor(d, reps):
    """The floor processes' times: (alone, [together of process 0, of 1])."""
    barrier = d / "barrier"
    shutil.rmtree(barrier, ignore_errors=True)
    barrier.mkdir(parents=True)
    procs = []
    for rank in (0, 1):
        code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
                f"import bench_study; bench_study.floor_worker("
                f"{str(d / 'study.toml')!r}, {str(barrier)!r}, {rank}, {reps})")
        procs.append(subprocess.Popen([sys.executable, "-c", code], env=_env(),
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    out = []
    for p in procs:
        so, se = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f"floor process failed: {se[-2000:]}")
        out.append(json.loads(so.strip().splitlines()[-1]))
    return out[0][0], [out[0][1], out[1][1]]


def _timeline(out):
    tl = json.loads((out / "timeline.json").read_text())
    m, cases = tl["marks"], tl["cases"]
    last = {}
    for c in cases:                      # each worker's last case end
        last[c["pid"]] = max(last.get(c["pid"], 0.0), c["end"])
    ends = sorted(last.values())
    return dict(resolved=m.get("resolved"), pool_started=m.get("pool_started"),
                first_case=min(c["start"] for c in cases), cases_done=m.get("cases_done"),
                table=m.get("table_written"),
                idle_at_end=round(ends[-1] - ends[0], 3) if len(ends) > 1 else 0.0,
                case_walls=[round(c["end"] - c["start"], 2) for c in cases])


def _warm(wd, floor_ratio):
    """The same study in one fresh process after one case has run there:
    serially, then on the pool (whose forked workers inherit the loaded
    code), i.e. without the one-time start-up costs (``*_warm_1s``). A fresh
    process: this one may run threads (other benches), and then the pool
    would spawn its workers."""
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            f"import bench_study; bench_study.warm_worker({str(wd)!r})")
    proc = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True,
                          text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"warm study failed: {proc.stderr[-2000:]}")
    times = json.loads(proc.stdout.strip().splitlines()[-1])
    ratio = times["pool2"] / times["serial"]
    return {"serial_s_warm_1s": round(times["serial"], 2),
            "two_workers_s_warm_1s": round(times["pool2"], 2),
            "two_workers_over_serial_warm_1s": round(ratio, 3),
            "ratio_over_floor_warm_1s": round(ratio / floor_ratio, 3)}


def warm_worker(wd):
    """See :func:`_warm`; prints the serial and pool wall times."""
    import dataclasses
    from coaster_exudyn.app.execution import run_case, run_study
    from coaster_exudyn.app.study import Study
    wd = Path(wd)
    spec = Study.from_file(wd / "study.toml").resolve(wd / "warmup")[0]
    run_case(dataclasses.replace(spec, directory=str(wd / "warmup" / "case")))
    times = {}
    for label, workers in (("serial", 1), ("pool2", 2)):
        out = wd / f"{label}_warm"
        shutil.rmtree(out, ignore_errors=True)
        t0 = time.perf_counter()
        result, code = run_study(wd / "study.toml", out, workers=workers, quiet=True, plots=False)
        times[label] = time.perf_counter() - t0
        if code != 0:
            raise RuntimeError(f"{label} (warm): {result.failed}")
    print(json.dumps(times))


def case_overhead(d, quick=False) -> dict:
    """The per-case overhead of a serial study in a fresh process (module doc)."""
    d.mkdir(parents=True, exist_ok=True)
    scenario = ROOT / "scripts" / "scenarios" / "quick.toml"
    (d / "study.toml").write_text(CASE_STUDY.format(
        scenario=scenario.as_posix(), duration=0.25 if quick else 0.3,
        mu0="[0.6]" if quick else "[0.3, 0.6]"))
    out = d / "serial"
    wall = _run_cli(d, out, 1)
    cases = sorted(json.loads((out / "timeline.json").read_text())["cases"],
                   key=lambda c: c["start"])
    keys = {c["index"]: c["key"] for c in json.loads((out / "study.json").read_text())["cases"]}
    overheads, sims = [], []
    for c in cases:
        sim = sum(json.loads(m.read_text())["wall_time_s"]
                  for m in sorted((out / "cases" / keys[c["index"]] / "real").glob("*/metadata.json")))
        sims.append(round(sim, 3))
        overheads.append(round(c["end"] - c["start"] - sim, 3))
    after = overheads[1:]
    return {"case_overhead_study_s": round(wall, 2),
            "first_case_overhead_s": overheads[0],
            "case_overhead_after_first_s": round(sum(after) / len(after), 3) if after else None,
            "case_overheads_s": overheads, "case_simulate_s": sims}


def main(out_dir, quick=False) -> dict:
    d = Path(out_dir) / "bench_study"
    shutil.rmtree(d, ignore_errors=True)
    res = {"load_average_before": round(os.getloadavg()[0], 2)}
    reps = 1 if quick else 3
    # the floor: a lone case against two at once (warmed processes)
    fd = d / "floor"
    _write(fd, 0.25 if quick else 1.0, quick)
    alone_times, together = _floor(fd, reps)
    alone = min(alone_times)
    pair = min(max(ts) for ts in zip(*together))   # both done, per repetition
    res.update(floor_one_s=round(alone, 3), floor_two_s=round(pair, 3),
               floor_two_over_one=round(pair / alone, 3),
               floor_ratio=round(pair / alone / 2, 3))
    for window, runs in (((0.25, 1),) if quick else ((1.0, 2), (4.0, 2))):
        tag = "" if quick else f"_{window:g}s"
        wd = d / f"study{tag}" if tag else d
        _write(wd, window, quick)
        times = {"serial": [], "pool2": []}
        for _ in range(runs):
            for label, workers in (("serial", 1), ("pool2", 2)):
                times[label].append(_run_cli(wd, wd / label, workers))
        # each round's pool run over its own serial run, a minute apart, at
        # about the same machine speed; the mean over the rounds
        rounds = [p / s_ for s_, p in zip(times["serial"], times["pool2"])]
        ratio = sum(rounds) / len(rounds)
        serial = sum(times["serial"]) / runs
        pool = sum(times["pool2"]) / runs
        res.update({f"serial_s{tag}": round(serial, 2), f"two_workers_s{tag}": round(pool, 2),
                    f"two_workers_over_serial{tag}": round(ratio, 3),
                    f"two_workers_over_serial_rounds{tag}": [round(r, 3) for r in rounds],
                    f"ratio_over_floor{tag}": round(ratio / res["floor_ratio"], 3),
                    f"timeline{tag}": _timeline(wd / "pool2")})
        if window == 1.0:
            res.update(_warm(wd, res["floor_ratio"]))
    res.update(case_overhead(d / "case_overhead", quick))
    res["load_average_after"] = round(os.getloadavg()[0], 2)
    return res


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _benchlib
    a = _benchlib.parse_bench_args(__doc__)
    print(json.dumps(main(Path(a.out), quick=a.quick), indent=1))

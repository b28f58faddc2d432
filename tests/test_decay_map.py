"""Perturbation-decay map (coaster_exudyn.app.decay_map, coaster_exudyn.analysis.decay_map):
input checks, the defaults taken from the train file and simulate, the
creep-power definition, a tiny map on two worker processes, resumed."""
from __future__ import annotations

import json

import numpy as np
import pytest

from coaster_exudyn.analysis.decay_map import analyse, element_at, relative_creep_power
from coaster_exudyn.app.decay_map_config import simulate_default
from coaster_exudyn.app.decay_map import (DecayMapConfig, check_stations, make_tasks,
                                          run_decay_map)
from coaster_exudyn.errors import InputError

from conftest import ROOT, STRAIGHT_AND_CURVE_TOML, constant_speed_ride

TRACK_TOML = STRAIGHT_AND_CURVE_TOML


def config(tmp_path, **kw):
    track = tmp_path / "track.toml"
    track.write_text(TRACK_TOML)
    base = dict(track=track, train=ROOT / "models" / "default.toml", s_from=20.0, s_to=40.0,
                spacing=20.0)
    base.update(kw)
    return DecayMapConfig(**base)


def test_stations_and_bad_input(tmp_path):
    cfg = config(tmp_path)
    np.testing.assert_allclose(cfg.stations, [20.0, 40.0])
    with pytest.raises(InputError, match="directions"):
        config(tmp_path, directions=("roll",))
    with pytest.raises(InputError, match="cases"):
        config(tmp_path, cases=("dry",))
    with pytest.raises(InputError, match=r"post.*allowed post >= 0\.57"):
        config(tmp_path, post=0.5, f_min=2.0)      # fit window 0.43 s < 1 / f_min
    with pytest.raises(InputError, match="body"):
        config(tmp_path, body="car0")
    with pytest.raises(InputError, match="s_to"):
        config(tmp_path, s_from=50.0, s_to=40.0)


def test_station_off_the_track_or_ride_names_the_key_and_range(tmp_path):
    from coaster_exudyn.tracks import Track
    cfg = config(tmp_path, s_from=20.0, s_to=140.0)
    track = Track.from_file(cfg.track)         # 60 + 40 * pi / 3 + 10 = 111.9 m
    ride = constant_speed_ride(0.0, 10.0, t_end=9.0)
    with pytest.raises(InputError, match=r"stations\.s_to.*allowed \[0, 111\.88"):
        check_stations(cfg, track, ride)
    cfg = config(tmp_path, s_from=1.0, s_to=41.0)
    # pre = 0.3 s at 10 m/s: the first station must be >= 3 m into the ride
    with pytest.raises(InputError, match=r"stations\.s_from.*allowed \[3, "):
        check_stations(cfg, track, ride)


def test_config_file_errors_name_the_dotted_key(tmp_path):
    cfg = tmp_path / "map.toml"
    cfg.write_text('track = "t.toml"\ntrain = "m.toml"\n[stations]\ns_from = 1.0\n'
                   's_to = 2.0\nspacing = -3.0\n')
    # the schema reader's message: the allowed range with its unit
    with pytest.raises(InputError, match=r"map\.toml: stations\.spacing: .*\(0, 10000\] \[m\]"):
        DecayMapConfig.from_file(cfg)
    cfg.write_text('track = "t.toml"\ntrain = "m.toml"\n[stations]\ns_from = 1.0\ns_to = 2.0\n'
                   '[impulse]\nmass = 3\n')
    with pytest.raises(InputError, match=r"impulse\.mass"):
        DecayMapConfig.from_file(cfg)


def test_unset_model_and_step_come_from_the_train_file_and_simulate(tmp_path):
    """A config without [model] and without run.step / run.output_step
    overrides nothing: the runs use the train file's bogie mount (None to
    RealOptions) and simulate's own default steps."""
    cfg = tmp_path / "map.toml"
    cfg.write_text('track = "t.toml"\ntrain = "m.toml"\n[stations]\ns_from = 1.0\n'
                   's_to = 2.0\n')
    c = DecayMapConfig.from_file(cfg)
    assert c.front_axle_bogie_pitch is None and c.step is None and c.output_step is None
    assert c.run_step == simulate_default("step")
    assert c.run_output_step == simulate_default("output_step")
    task = make_tasks(c, constant_speed_ride(0.0, 10.0, t_end=10.0))[0]
    assert task.front_axle_bogie_pitch is None and task.step is None
    cfg.write_text('track = "t.toml"\ntrain = "m.toml"\n[stations]\ns_from = 1.0\n'
                   's_to = 2.0\n[model]\nfront_axle_bogie_pitch = false\n[run]\nstep = 5e-4\n')
    c = DecayMapConfig.from_file(cfg)
    assert c.front_axle_bogie_pitch is False and c.run_step == 5e-4


def test_shipped_config_loads():
    cfg = DecayMapConfig.from_file(ROOT / "scripts" / "decay_map.toml")
    assert cfg.track.resolve() == (ROOT / "tracks" / "demo.toml").resolve()
    assert len(cfg.stations) > 1 and set(cfg.cases) == {"normal", "tangential"}


def test_relative_creep_power_is_the_product_of_the_differences():
    # two wheels, three samples; columns F_x, F_y, V s_x, V s_y
    rng = np.random.default_rng(3)
    base = {"t": np.arange(3.0), "creep": rng.standard_normal((3, 2, 4))}
    d = rng.standard_normal((3, 2, 4))
    pert = {"t": base["t"], "creep": base["creep"] + d}
    p = relative_creep_power(pert, base)
    np.testing.assert_allclose(p, d[..., 0] * d[..., 2] + d[..., 1] * d[..., 3], rtol=1e-12)
    # a perturbation force that opposes the perturbation slip takes energy out
    d2 = d.copy()
    d2[..., 0], d2[..., 1] = -2.0 * d[..., 2], -2.0 * d[..., 3]
    assert np.all(relative_creep_power({"t": base["t"], "creep": base["creep"] + d2}, base) <= 0)


def test_element_at_names_the_region(tmp_path):
    from coaster_exudyn.tracks import Track
    track = Track.from_file(config(tmp_path).track)
    names = element_at(track, [0.0, 59.9, 60.1, track.length])
    assert list(names) == ["approach", "approach", "bend", "bend"]


def test_cli_reports_bad_config_with_exit_code_2(tmp_path, capsys):
    from coaster_exudyn.cli import main
    cfg = tmp_path / "map.toml"
    cfg.write_text('track = "t.toml"\ntrain = "m.toml"\n[stations]\ns_from = 1.0\ns_to = 2.0\n'
                   '[run]\ncases = ["wet"]\n')
    assert main(["decay-map", str(cfg), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "run.cases" in capsys.readouterr().err


def test_tiny_map_in_two_worker_processes(tmp_path):
    """Two stations on a straight, lateral pulse, normal contact, 2 workers."""
    from coaster_exudyn.plotting.decay_plots import plot_decay_map
    cfg = config(tmp_path, directions=("lateral",), cases=("normal",), pre=0.05, post=0.6,
                 f_min=2.0)
    ride = constant_speed_ride(0.0, 10.0, t_end=10.0)
    out = tmp_path / "out"
    dm, code = run_decay_map(cfg, out, workers=2, quiet=True, ride=ride)
    assert code == 0 and not dm.failures
    assert len(dm.rows) == 2 * 3                       # 2 stations x 3 cars
    for r in dm.rows:
        assert r["element"] == "approach"
        # normal contact on a straight: elastic contact plus its damping only,
        # a passive system, so the pulse response must decay (a growing fit
        # would mean the baseline did not cancel or the fit is wrong); the
        # contact damping of the model gives zeta of order 0.05-0.3 for the
        # car modes, far from 0 and from 1
        assert r["sigma"] < 0 and 0.0 < r["zeta"] < 1.0
        assert r["rms"] > 0 and r["creep_energy"] == 0.0   # no creep forces, no creep power
    car1 = [r for r in dm.rows if r["car"] == 1]
    # the same straight at the same speed: the two stations give the same
    # free response (only the start position differs); 5 % allows for the
    # Newton tolerance differences of two independent runs
    assert car1[0]["zeta"] == pytest.approx(car1[1]["zeta"], rel=0.05)
    # started again: every group is found done in out/groups, no run runs again,
    # and the map is the same to the bit (the runs are read back losslessly)
    runs = sorted((out / "runs").glob("*/case.json"))
    assert len(runs) == 2 * 2                          # 2 stations x (baseline + lateral)
    stamps = [p.stat().st_mtime_ns for p in runs]
    dm2, code2 = run_decay_map(cfg, out, workers=2, quiet=True, ride=ride)
    assert code2 == 0 and [p.stat().st_mtime_ns for p in runs] == stamps
    assert dm2.rows == dm.rows
    # the runs' phases of simulate(), summed (decay-map --timings): every run's
    # phases are inside its own wall time, and a resumed map reads them back
    # from the runs' records
    phases = dm.metadata["run_phases"]
    assert {"build", "settle", "integrate", "record"} <= set(phases), phases
    assert 0 < phases["integrate"]["wall_s"]
    assert sum(p["wall_s"] for p in phases.values()) <= sum(dm.metadata["run_wall_s"])
    assert dm2.metadata["run_phases"] == phases
    files = dm.to_csv(tmp_path / "out")
    assert [f.name for f in files] == ["decay_map.csv", "decay_regions.csv", "decay_flagged.csv",
                                      "decay_meta.json"]
    assert len((tmp_path / "out" / "decay_map.csv").read_text().splitlines()) == 1 + 6
    assert plot_decay_map(dm, tmp_path / "out" / "decay_map.png").stat().st_size > 0


def test_analysis_recovers_a_known_response_on_uneven_samples(tmp_path):
    """analyse() on synthetic runs: the perturbed run is the baseline plus a
    damped sine in car 2's lateral acceleration, sampled on a grid with one
    reduced solver step (off-grid samples), as the recorder writes them."""
    from coaster_exudyn.tracks import Track
    cfg = config(tmp_path, s_from=20.0, s_to=20.0, directions=("lateral",), cases=("tangential",))
    track = Track.from_file(cfg.track)
    tasks = make_tasks(cfg, constant_speed_ride(0.0, 10.0, t_end=10.0))
    assert [t.direction for t in tasks] == [None, "lateral"]
    t = np.arange(0.0, cfg.pre + cfg.post + 1e-9, cfg.run_output_step)
    t_uneven = np.sort(np.concatenate([t, [0.5001, 0.5003]]))
    n_w = 4

    def run(tt, extra):
        acc = np.zeros((len(tt), 3, 3))
        acc[:, :, 2] = 1.0 + 0.01 * np.sin(3.0 * tt)[:, None]      # the forced ride, cancels
        acc[:, 1, 1] += extra(tt)
        creep = np.zeros((len(tt), n_w, 4))
        creep[:, :, 0] = np.sin(5.0 * tt)[:, None]                  # baseline creep, cancels
        return {"t": tt, "car_acc": acc, "creep": creep, "wheel_s": 20.0 + 10.0 * tt[:, None]
                + np.zeros((1, n_w)), "wheel_car": np.array([0, 1, 2, 3]), "t_pulse": cfg.pre,
                "partial": False, "message": ""}

    zeta, f_n = 0.08, 11.0
    wn = 2 * np.pi * f_n

    def pulse(tt):
        tau = np.clip(tt - cfg.pre, 0.0, None)
        wd = wn * np.sqrt(1 - zeta ** 2)
        return np.where(tt > cfg.pre, np.exp(-zeta * wn * tau) * np.sin(wd * tau), 0.0)

    base = run(t, lambda tt: 0.0 * tt)
    pert = run(t_uneven, pulse)
    dm = analyse(cfg, track, tasks, [base, pert])
    car2 = [r for r in dm.rows if r["car"] == 2][0]
    # linear interpolation of the uneven samples onto the 2 ms grid moves the
    # two samples near 0.5 s by < 1e-3 of the amplitude: the fit keeps 0.5 %
    assert car2["zeta"] == pytest.approx(zeta, rel=5e-3)
    assert car2["frequency"] == pytest.approx(f_n * np.sqrt(1 - zeta ** 2), rel=1e-3)
    assert car2["element"] == "approach" and not car2["growing"]
    # identical creep arrays: no creep power into the relative motion
    assert all(r["creep_energy"] == 0.0 for r in dm.rows)
    assert [r["element"] for r in dm.regions] == ["approach"]


def test_a_stopped_group_is_interrupted_not_done_and_reads_back_as_not_run(tmp_path):
    """Ctrl-C before a group starts: its record and its runs' records say
    interrupted (the next start runs them), and the analysis would list
    them as failures, never use them."""
    from coaster_exudyn.app.control import StopRequest
    from coaster_exudyn.app.decay_map import make_jobs
    from coaster_exudyn.app.decay_runs import load_run, make_groups, run_group
    cfg = config(tmp_path, s_from=20.0, s_to=20.0, directions=("lateral",), cases=("normal",))
    tasks = make_tasks(cfg, constant_speed_ride(0.0, 10.0, t_end=10.0))
    jobs = make_jobs(tasks, tmp_path / "out")
    # the key follows the inputs: another station, another key
    other = make_jobs(make_tasks(config(tmp_path, s_from=40.0, s_to=40.0,
                                        directions=("lateral",), cases=("normal",)),
                                 constant_speed_ride(0.0, 10.0, t_end=10.0)), tmp_path / "out")
    assert len({j.key for j in jobs + other}) == 4
    (group,) = make_groups(jobs, tmp_path / "out")
    assert [j.task.direction for j in group.runs] == [None, "lateral"]
    stop = StopRequest()
    stop.request()
    rec = run_group(group, stop)
    assert rec["status"] == "interrupted"
    for job in jobs:
        back = load_run(job)
        assert back["partial"] and "interrupted" in back["message"]


_FRESH = "COASTER_EXUDYN_FRESH_FORK_TEST"
"""Set in the fresh process the fork test starts when this one cannot fork."""


def test_pulses_forked_off_the_baseline_are_their_separate_runs_to_the_bit(tmp_path):
    """A group's pulse runs branched off its baseline by os.fork at the
    pulse (the solver's whole state carried on) give the arrays of the same
    runs each computed alone, to the bit; each branch counts only what it
    computed after the branch (no build or settle, its integrated seconds
    from the branch on), and the baseline does not count its waits."""
    import os
    import subprocess
    import sys
    from coaster_exudyn.app.decay_runs import can_fork
    if not sys.platform.startswith("linux"):
        pytest.skip("pulses are branched by os.fork on Linux only")
    if not can_fork():
        # this process runs another thread (a Dask test before this one
        # leaves distributed's offload thread), so it would not fork: the
        # test runs in a fresh pytest process instead, never skipped on Linux
        assert os.environ.get(_FRESH) != "1", "a fresh process that cannot fork"
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
             f"{__file__}::test_pulses_forked_off_the_baseline_are_their_separate_runs_to_the_bit",
             "--basetemp", str(tmp_path / "fresh")],
            env=dict(os.environ, **{_FRESH: "1"}), capture_output=True, text=True,
            cwd=str(ROOT))
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        return
    cfg = config(tmp_path, s_from=20.0, s_to=20.0, directions=("lateral", "yaw"),
                 cases=("tangential",), pre=0.05, post=0.6, f_min=2.0)
    ride = constant_speed_ride(0.0, 10.0, t_end=10.0)
    maps = {}
    for fork in (True, False):
        out = tmp_path / f"fork_{fork}"
        dm, code = run_decay_map(cfg, out, workers=1, quiet=True, ride=ride, fork=fork)
        assert code == 0 and not dm.failures
        maps[fork] = (dm, out)
    # a process that runs another thread does not fork (a lock that thread
    # held at the fork would stay held in the child): its members run alone
    import threading
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        dm, code = run_decay_map(cfg, tmp_path / "thread", workers=1, quiet=True, ride=ride)
    finally:
        release.set()
        other.join()
    assert code == 0 and dm.rows == maps[True][0].rows
    assert {json.loads(p.read_text())["pid"] for p in (tmp_path / "thread" / "runs").glob(
        "*/case.json")} == {os.getpid()}
    runs = sorted(p.parent.name for p in (maps[True][1] / "runs").glob("*/run.npz"))
    assert len(runs) == 3
    for key in runs:
        with np.load(maps[True][1] / "runs" / key / "run.npz") as a, \
                np.load(maps[False][1] / "runs" / key / "run.npz") as b:
            assert a.files == b.files
            for name in a.files:
                np.testing.assert_array_equal(a[name], b[name], err_msg=f"{key} {name}")
    assert maps[True][0].rows == maps[False][0].rows
    records = [json.loads((maps[True][1] / "runs" / k / "case.json").read_text()) for k in runs]
    base = [r for r in records if r["label"].endswith("baseline")]
    branches = [r for r in records if not r["label"].endswith("baseline")]
    assert len(base) == 1 and len(branches) == 2
    assert "build" in base[0]["timings"] and base[0]["integrated_s"] == pytest.approx(0.65)
    for r in branches:
        assert "build" not in r["timings"] and "settle" not in r["timings"]
        # branched at the step at which the pulse starts (0.05 s into the run)
        assert r["integrated_s"] == pytest.approx(0.6, abs=2e-3)
        assert r["pid"] != base[0]["pid"]
        # a branch's own time is mostly integration (90 % in the shipped map;
        # a third leaves room for a loaded machine): not less its parent's
        # waits for the branches before it
        assert r["timings"]["integrate"]["wall_s"] > r["wall_time_s"] / 3
    # the parent's integration without the time it waited for its branches
    # (inside its own wall time, beside them): with the waits it would exceed it
    assert (base[0]["timings"]["integrate"]["wall_s"] + sum(r["wall_time_s"] for r in branches)
            <= base[0]["wall_time_s"])


def test_a_pulse_on_a_car_the_train_lacks_is_bad_input_before_any_run(tmp_path):
    """impulse.body = "car9" on a 3-car train: an InputError naming the key
    and the train's cars, not 72 failed runs and a summary without fits."""
    cfg = config(tmp_path, body="car9")
    with pytest.raises(InputError, match=r"impulse\.body.*has 3 cars \(car1 \.\. car3\), got 'car9'"):
        run_decay_map(cfg, tmp_path / "out", workers=1, quiet=True,
                      ride=constant_speed_ride(0.0, 10.0, t_end=10.0))
    assert not (tmp_path / "out" / "runs").exists()

"""Studies: validation before any run, three backends with identical results,
resume after a kill, Ctrl-C of a run, and the per-case metrics."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from coaster_exudyn.app.execution import read_case, run_study
from coaster_exudyn.app.inputs import resolve_position, set_dotted
from coaster_exudyn.app.metrics import band_rms
from coaster_exudyn.app.scenario import ScenarioResult
from coaster_exudyn.app.study import Study
from coaster_exudyn.errors import InputError

from conftest import ROOT, straight_track_toml

TRAIN = ROOT / "models" / "default.toml"

TRACK_TEXT = straight_track_toml("runway", "runway", 80.0)

HANG_S = 60.0
"""Wait for an interrupted study's exit at most this long [s]: only a hang
fails on it (the machine is shared; the latency is not asserted)."""


def _scenario_text(duration=0.2):
    # a straight track and no figures: the cheapest real run with creep
    return f"""name = "tiny"
track = "runway.toml"
train = "{TRAIN}"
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


STUDY_TEXT = """name = "tiny_study"
scenario = "tiny.toml"
[axes]
"train.wheel_types.*.mu0" = [0.3, 0.6]
"ride.v_start" = [8.0, 10.0]
"""


def _files(d: Path, study=STUDY_TEXT, duration=0.2):
    d.mkdir(parents=True, exist_ok=True)
    (d / "runway.toml").write_text(TRACK_TEXT)
    (d / "tiny.toml").write_text(_scenario_text(duration))
    (d / "study.toml").write_text(study)
    return d / "study.toml"


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    return _files(tmp_path_factory.mktemp("study"))


def _arrays(out, key):
    with np.load(Path(out) / "cases" / key / "real" / "tangential" / "arrays.npz") as z:
        return {k: z[k] for k in z.files}


@pytest.fixture(scope="module")
def serial(study_file):
    out = study_file.parent / "serial"
    result, code = run_study(study_file, out, workers=1, quiet=True, plots=False)
    return out, result, code


def _cli(*args, **kw):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.Popen([sys.executable, "-m", "coaster_exudyn", *map(str, args)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # the default SIGINT disposition, even when pytest runs in
                            # the background (where SIGINT may be ignored)
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL), **kw)


def _wait_for_status(proc, directory, status, timeout=600.0):
    """Wait until the case record in ``directory`` has ``status`` (the study
    process ``proc`` still running), at most ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while (read_case(directory) or {}).get("status") != status:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.05)


# -- the three backends give the same numbers -----------------------------------

def test_serial_study_runs_every_case_and_writes_the_table(serial, study_file):
    out, result, code = serial
    assert code == 0 and not result.failed
    assert len(result.rows) == 4
    assert result.units == {"train.wheel_types.*.mu0": "[-]", "ride.v_start": "[m/s]"}
    # grid order: the first axis slowest
    assert [(r["train.wheel_types.*.mu0"], r["ride.v_start"]) for r in result.rows] == [
        (0.3, 8.0), (0.3, 10.0), (0.6, 8.0), (0.6, 10.0)]
    import xarray as xr
    ds = xr.open_dataset(out / "results.nc", engine="scipy")
    assert ds.sizes["case"] == 4
    np.testing.assert_array_equal(ds["ride.v_start"].values, [8.0, 10.0, 8.0, 10.0])
    # the table is written through the scipy store without a lock (to skip
    # importing distributed): the file must be the one xarray itself writes
    ref = out / "reference.nc"
    result.to_dataset().to_netcdf(ref, engine="scipy")
    assert (out / "results.nc").read_bytes() == ref.read_bytes()
    assert (out / "results.csv").read_text().count("\n") == 5
    # each case directory is a ScenarioResult with its RideResult
    key = result.rows[0]["key"]
    sr = ScenarioResult.load(out / "cases" / key)
    assert sr.ok and sr.parameters["ride.v_start"] == 8.0
    rr = sr.ride_result("tangential")
    # the recorder samples every output step (2 ms) over the 0.2 s window
    assert len(rr.t) == 101 and not rr.partial
    # the case speeds differ: the prescribed v follows ride.v_start (within the
    # ideal ride's decay over 0.2 s on a level straight: rolling and drag losses)
    assert rr.v[0] == pytest.approx(8.0, rel=1e-6)


def test_pool_and_dask_give_bit_identical_cases(serial, study_file):
    out_s, result_s, _ = serial
    out_p = study_file.parent / "pool"
    result_p, code_p = run_study(study_file, out_p, workers=2, quiet=True, plots=False)
    out_d = study_file.parent / "dask"
    result_d, code_d = run_study(study_file, out_d, workers=2, dask="local", quiet=True,
                                 plots=False)
    assert code_p == 0 and code_d == 0
    # the pool's cases ran in two worker processes, forked on Linux (this
    # process runs no other thread), so the comparison covers that path
    tl = json.loads((out_p / "timeline.json").read_text())
    assert len({c["pid"] for c in tl["cases"]} - {tl["main_pid"]}) == 2
    if sys.platform.startswith("linux"):
        assert tl["start_method"] == "fork"
    keys = [r["key"] for r in result_s.rows]
    assert keys == [r["key"] for r in result_p.rows] == [r["key"] for r in result_d.rows]
    for key in keys:
        a = _arrays(out_s, key)
        for other in (out_p, out_d):
            b = _arrays(other, key)
            # bit-identical: the same deterministic code on the same inputs
            for name in a:
                np.testing.assert_array_equal(a[name], b[name], err_msg=f"{key} {name}")


# -- resume ----------------------------------------------------------------------

def test_killed_study_resumes_with_the_remaining_cases(tmp_path):
    study = _files(tmp_path)
    out = tmp_path / "out"
    proc = _cli("study", study, "--out", out, "--workers", "1", "--no-plots")
    specs = Study.from_file(study).resolve(out)
    first = Path(specs[0].directory)
    _wait_for_status(proc, first, "done")
    proc.kill()
    proc.wait()
    before = (first / "case.json").read_text()
    result, code = run_study(study, out, workers=1, quiet=True, plots=False)
    assert code == 0 and len(result.rows) == 4 and not result.failed
    # the finished case was not run again: its record is untouched
    assert (first / "case.json").read_text() == before
    for spec in specs[1:]:
        assert read_case(spec.directory)["status"] == "done"


# -- Ctrl-C ------------------------------------------------------------------------

def test_sigint_stops_a_run_with_a_partial_result(tmp_path):
    _files(tmp_path, duration=4.0)     # 4 s at 10 m/s: s_z stays on the 80 m runway
    out = tmp_path / "out"
    proc = _cli("run", tmp_path / "tiny.toml", "--out", out)
    # the first progress line is printed at the first output step of the run
    lines = []
    for line in proc.stderr:
        lines.append(line)
        if "t = " in line and "/ 4.000 s" in line:
            break
    assert proc.poll() is None, "".join(lines) + proc.stderr.read()
    proc.send_signal(signal.SIGINT)
    try:
        # 5 s: the callback sees the flag within one output step (2 ms of
        # simulated time, well under a second of wall time even on a busy
        # machine); the rest is saving the partial record
        rc = proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert rc == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] and summary["cases"]["tangential"]["status"] == "interrupted"
    # the time on both clocks: the run's own and the ride's, which the report uses
    assert "s into the run (ride t = " in summary["cases"]["tangential"]["message"]
    meta = json.loads((out / "real" / "tangential" / "metadata.json").read_text())
    assert meta["partial"] is True


def test_sigint_in_a_study_skips_its_figures(tmp_path):
    """Ctrl-C in a study's second case, the first done: exit 130, the table
    written with the done case, none of the metric-against-parameter
    figures drawn (before the fix they were, after the signal: 4 figures
    and 5 s more)."""
    study = _files(tmp_path, duration=2.0)
    out = tmp_path / "out"
    proc = _cli("study", study, "--out", out, "--workers", "1")
    specs = Study.from_file(study).resolve(out)
    _wait_for_status(proc, Path(specs[1].directory), "running")
    proc.send_signal(signal.SIGINT)
    try:
        rc = proc.wait(timeout=HANG_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert rc == 130
    assert read_case(specs[0].directory)["status"] == "done"
    assert specs[0].key in (out / "results.csv").read_text()
    assert not list(out.glob("plots/*.png"))


def test_interrupted_cases_are_counted_apart_and_not_listed_as_failed(tmp_path, capsys):
    from coaster_exudyn.app.execution import StudyProgress, _write_json
    from coaster_exudyn.app.results import collect
    # the progress line: done / interrupted / failed / to go
    progress = StudyProgress(total=4, already=1, quiet=False)
    progress.update(dict(index=2, status="interrupted", error="interrupted", wall_time_s=24.0))
    progress.update(dict(index=3, status="failed", error="SimulationError: x", wall_time_s=1.0))
    # each line after the wall time since the process started (app.control.log)
    lines = [line.split("] ", 1)[1] for line in capsys.readouterr().err.splitlines()]
    assert lines == ["study: case 2 interrupted (24 s); 1 done, 1 interrupted, 0 failed, 2 to go",
                     "study: case 3 failed: SimulationError: x (1 s); 1 done, 1 interrupted, "
                     "1 failed, 1 to go"]
    # the table: failed.txt lists the failed case only
    study = Study.from_file(_files(tmp_path))
    out = tmp_path / "out"
    specs = study.resolve(out)
    for spec, status in zip(specs, ("done", "interrupted", "failed", None)):
        if status is None:
            continue                        # never started: no case.json
        Path(spec.directory).mkdir(parents=True)
        _write_json(Path(spec.directory) / "case.json", dict(
            index=spec.index, key=spec.key, status=status,
            error="" if status == "done" else status if status == "interrupted" else "boom",
            cases={"tangential": dict(status="ok", metrics={"max_gz_car1_g": 1.0,
                                                             "verdict_passed": 1.0})}))
    # the interrupted case's contact case had judged its part: pass
    _write_json(Path(specs[1].directory) / "summary.json",
                dict(cases={"tangential": dict(verdict=dict(status="pass"))}))
    res = collect(study, specs, out)
    # a case not done does not pass, whatever its contact case judged
    stopped = [r for r in res.rows if r["case"] == 1]
    assert stopped and all(r["verdict"] == "failed" and r["verdict_passed"] == 0.0
                           for r in stopped)
    assert [r["verdict_passed"] for r in res.rows if r["case"] == 0] == [1.0]
    assert [f["index"] for f in res.failed] == [2]
    assert [(f["index"], f["status"]) for f in res.interrupted] == [(1, "interrupted"),
                                                                    (3, "missing")]
    assert (out / "failed.txt").read_text() == f"case 2 ({specs[2].key}): failed: boom\n"


# -- bad input: an error naming file, axis, case and range; nothing runs ------------

@pytest.mark.parametrize("axes, where, words", [
    ('"train.wheel_types.*.mu0" = [0.3, 3.0]', "axes.train.wheel_types.*.mu0",
     ["case 1", "out of range (0, 2] [-]"]),
    ('"train.wheel_types.running.kA" = [1.0, 0.2]', "axes.train.wheel_types.running.kA",
     ["case 1", "kS"]),
    ('"train.wheel_types.running.mu00" = [0.3]', "axes.train.wheel_types.running.mu00",
     ["case 0", "mu00"]),
    ('"ride.v_start" = [5.0, -1.0]', "axes.ride.v_start", ["case 1", "out of range [0, inf) [m/s]"]),
    ('"ride.s_start" = ["runway + 20.0", "loop"]', "axes.ride.s_start", ["case 1", "known: runway"]),
    ('"solver.steps" = [0.001]', "axes.solver.steps", ["case 0", "unknown key"]),
    ('"ride.v_start" = 5.0', "axes.ride.v_start", ["non-empty list"]),
])
def test_bad_axis_names_study_axis_case_and_range(tmp_path, axes, where, words):
    study = _files(tmp_path, study=f'name = "bad"\nscenario = "tiny.toml"\n[axes]\n{axes}\n')
    out = tmp_path / "out"
    with pytest.raises(InputError) as err:
        run_study(study, out, workers=1, quiet=True, plots=False)
    assert err.value.source == str(study) and err.value.where == where
    for w in words:
        assert w in str(err.value), str(err.value)
    assert not (out / "cases").exists()


def test_bad_set_value_names_the_set_key_not_an_axis(tmp_path):
    study = _files(tmp_path, study='name = "bad"\nscenario = "tiny.toml"\n[set]\n'
                                   '"window.duration" = -1.0\n[axes]\n"ride.v_start" = [8.0]\n')
    with pytest.raises(InputError) as err:
        Study.from_file(study).resolve(tmp_path / "out")
    assert err.value.source == str(study) and err.value.where == "set.window.duration"
    text = str(err.value)
    assert "every case (window.duration = -1.0)" in text and "ride.v_start" not in text
    assert "tiny.toml: window.duration: value -1.0 out of range (0, inf) [s]" in text


def test_study_window_end_replaces_the_scenario_s_to_or_duration(tmp_path):
    from coaster_exudyn.app.study import build_scenario
    _files(tmp_path)
    by_s = tmp_path / "by_s.toml"
    by_s.write_text(_scenario_text().replace("t_start = 0.0\nduration = 0.2",
                                             's_from = "runway + 20.0"\ns_to = "runway + 22.0"'))
    study = tmp_path / "dur.toml"
    study.write_text('scenario = "by_s.toml"\n[set]\n"window.duration" = 0.1\n'
                     '[axes]\n"ride.v_start" = [8.0]\n')
    spec, = Study.from_file(study).resolve(tmp_path / "out")
    window = build_scenario(by_s, spec.parameters).window
    assert window["duration"] == 0.1 and window["s_to"] is None
    assert window["s_from"] == pytest.approx(20.0)
    # and s_to of a study replaces the scenario's duration
    by_d = tmp_path / "by_d.toml"
    by_d.write_text(_scenario_text().replace("t_start = 0.0", 's_from = "runway + 20.0"'))
    window = build_scenario(by_d, {"window.s_to": "runway + 22.0"}).window
    assert window["duration"] is None and window["s_to"] == pytest.approx(22.0)
    # both given by the study: still the reader's error
    with pytest.raises(InputError, match="give s_to or duration, not both"):
        build_scenario(by_d, {"window.s_to": "runway + 22.0", "window.duration": 0.1})


def test_study_cli_exit_code_for_bad_input(tmp_path):
    study = _files(tmp_path, study='name = "bad"\nscenario = "tiny.toml"\n[axes]\n'
                                   '"ride.v_start" = [-1.0]\n')
    proc = _cli("study", study, "--out", tmp_path / "out", "--workers", "1")
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 2 and "axes.ride.v_start" in err and "study.toml" in err


def test_study_file_needs_axes_or_cases(tmp_path):
    study = _files(tmp_path, study='scenario = "tiny.toml"\n')
    with pytest.raises(InputError) as err:
        Study.from_file(study)
    assert err.value.where == "axes"


# -- inputs --------------------------------------------------------------------------

def test_positions_by_element_name(tmp_path):
    from coaster_exudyn.app.inputs import load_track
    (tmp_path / "runway.toml").write_text(TRACK_TEXT)
    track = load_track(tmp_path / "runway.toml")
    assert resolve_position(track, "runway") == 0.0
    assert resolve_position(track, "runway + 12.5") == 12.5
    assert resolve_position(track, "runway.end - 5") == pytest.approx(75.0)
    assert resolve_position(track, {"element": "runway", "offset": -3.0, "at": "end"}) == \
        pytest.approx(77.0)
    assert resolve_position(track, 42.0) == 42.0
    with pytest.raises(InputError, match="known: runway"):
        resolve_position(track, "loop", where="window.s_from")
    with pytest.raises(InputError, match="outside the track"):
        resolve_position(track, {"element": "runway", "offset": 3.0, "at": "end"})
    with pytest.raises(InputError, match="not a station"):
        resolve_position(track, "runway +")


def test_set_dotted_wildcard_and_list_index():
    data = {"wheel_types": {"running": {"mu0": 0.6}, "side": {"mu0": 0.6}},
            "elements": [{"length": 1.0}, {"length": 2.0}]}
    set_dotted(data, "wheel_types.*.mu0", 0.3)
    set_dotted(data, "elements.1.length", 5.0)
    assert data["wheel_types"]["running"]["mu0"] == data["wheel_types"]["side"]["mu0"] == 0.3
    assert data["elements"][1]["length"] == 5.0 and data["elements"][0]["length"] == 1.0
    with pytest.raises(InputError, match="no list entry 2"):
        set_dotted(data, "elements.2.length", 1.0)


# -- metrics: known answers --------------------------------------------------------

def test_band_rms_of_lines_and_band_edges():
    fs, n = 500.0, 1000                     # 2 s: record bins every 1 / (2 T) = 0.25 Hz
    t = np.arange(n) / fs

    def line(amp, f):                       # on a bin, in the DCT-II basis' phase: no leakage
        return amp * np.cos(2 * np.pi * f * (t + 0.5 / fs))

    x = line(0.3, 10.0) + line(0.1, 40.0) + 0.05
    rms = band_rms(t, x, [(0.5, 5.0), (5.0, 20.0), (20.0, 80.0), (10.0, 40.0)])
    # one basis vector per line: A / sqrt(2) in its band, 0 elsewhere; round-off
    np.testing.assert_allclose(rms[:3], [0.0, 0.3 / math.sqrt(2), 0.1 / math.sqrt(2)],
                               atol=1e-12)
    # [10, 40): the 10 Hz bin is in (lower edge closed), the 40 Hz bin is not
    assert rms[3] == pytest.approx(0.3 / math.sqrt(2), abs=1e-12)
    # all bins together give the mean square (Parseval), DC included
    full = band_rms(t, x, [(0.0, fs / 2)])[0]
    assert full == pytest.approx(math.sqrt(np.mean(x ** 2)), rel=1e-12)
    # a band above Nyquist holds no bin: nan, not 0
    assert math.isnan(band_rms(t, x, [(300.0, 400.0)])[0])


def test_cli_registers_study():
    from coaster_exudyn.cli import build_parser
    args = build_parser().parse_args(["study", "s.toml", "--out", "o", "--dask", "local",
                                      "--workers", "2", "--no-plots"])
    assert (args.study, args.out, args.dask, args.workers, args.no_plots) == (
        "s.toml", "o", "local", 2, True) and callable(args.func)
    with pytest.raises(SystemExit):      # --dask and --scheduler exclude each other
        build_parser().parse_args(["study", "s.toml", "--dask", "local", "--scheduler", "tcp://x:1"])

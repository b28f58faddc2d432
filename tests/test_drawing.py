"""Figures drawn on a second process (``app.drawing.Drawer``, the ``run``
command): the same files and numbers as drawn in the run's own process, a
failing figure job an error of the run (listed, the other figures kept), and
a drawing that ends at once when the run is stopped."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest

from coaster_exudyn.app.drawing import Drawer
from coaster_exudyn.app.scenario_file import Scenario
from coaster_exudyn.app.scenario_run import run_scenario

from conftest import ROOT, straight_track_toml

TRAIN = ROOT / "models" / "default.toml"


# -- jobs (module level: the drawing process imports this module to run them) --

def write_text(path, text):
    Path(path).write_text(text)
    return [Path(path)]


def fail(message):
    raise ValueError(message)


def sleep_then_write(path, seconds):
    Path(f"{path}.started").write_text("")
    time.sleep(seconds)
    return write_text(path, "late")


def _alive(pid) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _wait_for(path, timeout=60.0):
    t0 = time.perf_counter()
    while not Path(path).exists():
        assert time.perf_counter() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.05)


def files_and_errors(path):
    from coaster_exudyn.errors import InputError
    return write_text(path, "x"), [("max-PSD figures", InputError("too short a record"))]


@pytest.mark.parametrize("background", [False, True])
def test_a_failing_job_is_an_error_not_the_end_of_the_drawing(tmp_path, background):
    drawer = Drawer(background)
    try:
        here = []
        here += drawer.draw("first", write_text, tmp_path / "a.txt", "a")
        here += drawer.draw("the broken figure", fail, "no data")
        here += drawer.draw("not picklable", write_text, tmp_path / "b.txt", lambda: 0)
        here += drawer.draw("third", files_and_errors, tmp_path / "c.txt")
        files, errors = drawer.finish()
    finally:
        assert drawer.close() == []        # nothing finished that finish did not return
    # here: the files at once; there: with finish (the same list either way)
    assert sorted(map(str, here + files)) == sorted(str(tmp_path / n) for n in ("a.txt", "c.txt"))
    by_what = dict(errors)
    assert sorted(by_what) == ["max-PSD figures", "not picklable", "the broken figure"]
    assert "ValueError: no data" in str(by_what["the broken figure"])
    assert str(by_what["max-PSD figures"]) == "too short a record"   # an input error's own words
    if background:   # here a lambda is only an argument; there it cannot be sent
        assert "cannot be sent to the drawing process" in str(by_what["not picklable"])
        assert not (tmp_path / "b.txt").exists()
    assert (tmp_path / "a.txt").read_text() == "a"


def test_close_ends_the_drawing_without_waiting_for_its_jobs(tmp_path):
    drawer = Drawer(background=True)
    drawer.draw("done", write_text, tmp_path / "done.txt", "d")
    drawer.draw("slow", sleep_then_write, tmp_path / "slow.txt", 30.0)
    drawer.draw("queued", write_text, tmp_path / "queued.txt", "q")
    pid = drawer.pid
    _wait_for(tmp_path / "slow.txt.started")        # the slow job is running
    t0 = time.perf_counter()
    finished = drawer.close()
    # the job's own 30 s were not waited for (a correctness bound, not a timing goal)
    assert time.perf_counter() - t0 < 15.0
    assert not _alive(pid)
    time.sleep(0.5)
    assert not (tmp_path / "slow.txt").exists() and not (tmp_path / "queued.txt").exists()
    assert finished == [str(tmp_path / "done.txt")]    # what was finished is kept
    assert drawer.finish() == ([], [])                  # nothing pending any more


class _Stop:
    requested = True


def test_a_stop_while_waiting_ends_the_drawing(tmp_path):
    drawer = Drawer(background=True)
    drawer.draw("slow", sleep_then_write, tmp_path / "slow.txt", 30.0)
    _wait_for(tmp_path / "slow.txt.started")
    waited = []
    files, errors = drawer.finish(_Stop(), on_wait=waited.append)
    assert files == [] and errors == [] and waited == [1]
    assert drawer.pid is None and not (tmp_path / "slow.txt").exists()


def _scenario(tmp_path, figures, extra=""):
    (tmp_path / "straight.toml").write_text(straight_track_toml(length=200.0))
    p = tmp_path / "tiny.toml"
    p.write_text(f"""name = "tiny"
track = "straight.toml"
train = "{TRAIN}"
[ride]
s_start = 20.0
v_start = 10.0
[window]
t_start = 0.0
duration = 0.5
[contact]
cases = ["normal", "tangential"]
[analysis]
window_s = 0.25
figures = {json.dumps(figures)}
{extra}
""")
    return Scenario.from_file(p)


def test_drawn_on_the_second_process_the_same_files_and_numbers(tmp_path):
    figures = ["ideal_ride", "real_vs_ideal", "wheel_forces", "energy_balance", "g_loads",
               "max_psd_vs_time", "max_psd_vs_frequency", "relative_vibration", "report"]
    sc = _scenario(tmp_path, figures)
    here = run_scenario(sc, tmp_path / "here", progress=False)
    there = run_scenario(sc, tmp_path / "there", progress=False, background_figures=True)
    assert here.files == there.files and len(here.files) > 30
    for name in there.files:
        assert (tmp_path / "there" / name).is_file(), name
    assert there.ok and there.verdict == here.verdict

    def numbers(result):   # the run's own wall time and speed differ, nothing else
        return {c: {k: v for k, v in o.metrics.items()
                    if k not in ("wall_time_s", "real_time_factor")}
                for c, o in result.cases.items()}
    assert numbers(there) == numbers(here)
    # the vibration's CSV tables (results, not only figures) are the same numbers
    for name in [f for f in here.files if f.endswith(".csv")]:
        assert (tmp_path / "there" / name).read_text() == (tmp_path / "here" / name).read_text(), name


def test_a_figure_that_fails_on_the_second_process_fails_the_run(tmp_path):
    # a band beyond the records' Nyquist frequency (250 Hz at the 2 ms
    # output step): the max-PSD figures' vibration cannot hold it, an
    # analysis error inside a figure job; the run lists it and is not ok
    sc = _scenario(tmp_path, ["max_psd_vs_time", "report"], "bands_hz = [[0.5, 260.0]]")
    res = run_scenario(sc, tmp_path / "out", progress=False, background_figures=True)
    assert not res.ok
    for case in res.cases.values():    # on every case, once
        assert [e for e in case.errors if e.startswith("max-PSD figures")] == \
            [e for e in case.errors if "260 Hz" in e], case.errors
        assert len([e for e in case.errors if e.startswith("max-PSD figures")]) == 1
    assert res.files.count("real/report.html") == 1
    # the report was written again after the failure came back: it shows it
    html = (tmp_path / "out" / "real" / "report.html").read_text()
    assert "max-PSD figures" in html


def test_plot_fails_on_an_output_that_fails_again(tmp_path):
    # the run's summary already lists the failure: plot must still exit 2
    # (it told a failure by the errors its outputs added, and a repeated one
    # added none while the errors were listed once)
    from coaster_exudyn import cli
    sc = _scenario(tmp_path, ["relative_vibration"], "bands_hz = [[0.5, 260.0]]")
    res = run_scenario(sc, tmp_path / "out", progress=False, background_figures=True)
    assert any(e.startswith("relative_vibration") for e in res.cases["normal"].errors)
    assert cli.main(["plot", str(tmp_path / "out"), "--figures", "relative_vibration",
                     "--quiet"]) == 2


def test_a_report_left_by_an_earlier_run_is_not_this_runs(tmp_path):
    # a run killed between writing its report and renaming it leaves
    # report.part.*; an earlier run leaves report.html: neither may pass for
    # the report of a run that writes none, nor survive one that writes its own
    real = tmp_path / "out" / "real"
    real.mkdir(parents=True)
    for name in ("report.html", "report.json", "report.part.html", "report.part.json"):
        (real / name).write_text("STALE")
    sc = _scenario(tmp_path, [])
    res = run_scenario(sc, tmp_path / "out", progress=False)
    assert not list(real.glob("report*")) and not any("report" in f for f in res.files)
    for name in ("report.html", "report.part.html", "report.part.json"):
        (real / name).write_text("STALE")
    res = run_scenario(sc.with_figures("report"), tmp_path / "out", progress=False)
    assert sorted(p.name for p in real.glob("report*")) == ["report.html", "report.json"]
    assert "STALE" not in (real / "report.html").read_text()
    assert {"real/report.html", "real/report.json"} <= set(res.files)

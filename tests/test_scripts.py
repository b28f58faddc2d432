"""Every script in scripts/ runs headless with its shortest arguments.

The scripts are discovered by a glob (``conftest.SCRIPT_FILES``); each needs
an entry in ``SHORT`` below, so a new script without a short run fails
``test_every_script_has_a_short_run``. The scripts run in this process
(``main`` loaded from the file, output under ``tmp_path``, matplotlib's Agg
backend); ``bench_tracks.py`` runs as a subprocess, to check a command-line
entry point too.

These are smoke tests of the scripts' plumbing (arguments, inputs, files
written), not measurements: the benchmarks' numbers at ``--quick`` sizes
mean nothing. The physics the scripts report is checked by the library's
own tests.
"""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT, SCRIPT_FILES, file_id


def _load(path):
    spec = importlib.util.spec_from_file_location(f"script_{path.stem}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _is_png(p):
    return p.stat().st_size > 10_000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- the short run of each script and what it must leave behind ----------------------

def _bench(mod, out):
    """A bench module: ``main(out_dir, quick=True)`` returns its dict of numbers."""
    res = mod.main(out, quick=True)
    assert isinstance(res, dict) and res
    return res


def _bench_creep(mod, out):
    res = _bench(mod, out)
    assert res["polach_over_normal_cost"] > 0.0 and (out / "bench_creep.json").exists()


def _bench_ideal(mod, out):
    res = _bench(mod, out)
    # the kinematics it times is the real one: the loop closes to round-off
    assert res["max_residual"] < 1e-6 and (out / "bench_ideal.json").exists()


def _bench_lap(mod, out):
    res = _bench(mod, out)
    # 0.2 s of the drop section: a real run, timed by section
    drop = res["sections"]["drop"]
    assert list(res["sections"]) == ["drop"] and res["window_s"] == 0.2
    assert drop["rtf_end_to_end"] > 0.0 and drop["contact_calls_per_step"] >= 2.0
    assert (out / "bench_lap.json").exists()


def _bench_real(mod, out):
    res = _bench(mod, out)
    for k in ("rtf_solver_normal_3", "rtf_solver_creep_3", "rtf_floor_3", "rtf_simulate_creep_3",
              "ratio_ours_over_floor_3"):
        assert res[k] > 0.0, k
    # Exudyn's Newton takes at least one iteration a step, each a contact call
    assert res["contact_calls_per_step_3"] >= 1.0
    assert (out / "bench_real.json").exists()


def _bench_settle(mod, out):
    res = _bench(mod, out)
    for k in ("settle_s_static_3", "settle_s_relax_3", "rtf_simulate_static_3", "rtf_simulate_relax_3"):
        assert res[k] > 0.0, k
    assert (out / "bench_settle.json").exists()


def _bench_study(mod, out):
    res = _bench(mod, out)
    assert res["serial_s"] > 0.0 and res["two_workers_s"] > 0.0
    # both runs wrote their table: the study really ran on each backend
    for label in ("serial", "pool2"):
        assert (out / "bench_study" / label / "results.csv").exists(), label


def _bench_pipeline(mod, out):
    res = _bench(mod, out)
    # the quick run is this checkout's command on a 0.25 s window: it ran and left its metrics
    assert res["quick_status"] == 0 and res["quick_metrics"] > 0


def _bench_warmstart(mod, out):
    res = _bench(mod, out)
    # the short run went through the timing and the log check (exit 0 or 3: a
    # 0.25 s window is judged; the notice flag is a bool read from the log)
    assert res["quick_status"] in (0, 3) and isinstance(res["quick_compiled"], bool)
    assert (out / "bench_warmstart" / "quick.log").stat().st_size > 0


def _bench_tracks(path, out):
    # as a command (its __main__ block: argument parsing, output directory)
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(path), str(out), "--quick"], env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "bench_tracks.json").read_text())["stations"] == 1000


def _bench_driver(mod, out):
    # the driver with one cheap bench: it loads the modules by glob and
    # passes --quick on
    assert mod.main(["--out", str(out), "--only", "creep", "--quick"]) == 0
    summary = json.loads((out / "bench.json").read_text())
    assert list(summary) == ["bench_creep"] and summary["bench_creep"]["n_states"] == 1000


def _circle_ride(mod, out):
    assert mod.main(["--quick", "--out", str(out)]) == 0
    report = json.loads((out / "circle_ride.json").read_text())
    # one speed: both linearizations and the yaw pulse's time response
    assert list(report) == ["20"]
    assert set(report["20"]["linearizations"]) == {"ride_frame", "ride_state"}
    assert report["20"]["time_domain"]["peak"] > 0.0


def _frozen_check(mod, out):
    assert mod.main(["--quick", "--out", str(out)]) == 0
    lines = (out / "frozen_check.csv").read_text().splitlines()
    # a ride with a pulse about each of its axes for every zone it found
    assert lines[0].startswith("case,body,s_first_m,s_last_m,frozen_lambda_1_s")
    assert (len(lines) - 1) % 3 == 0
    assert all(float(r.split(",")[4]) > 0.0 for r in lines[1:])
    # the wheels of a body: the front axle's are the labels' car 0
    labels = [(0, "left", "running", "front"), (1, "left", "running", "front"),
              (1, "right", "side", "rear")]
    assert mod.body_wheels(labels, "front_axle") == [0]
    assert mod.body_wheels(labels, "car1.bogie_left") == [1]
    assert mod.body_wheels(labels, "car1") == [1, 2]


def _creep_curves(mod, out):
    assert mod.main(["--out", str(out)]) == 0
    assert _is_png(out / "creep_curves.png")


def _stability_map(mod, out):
    assert mod.main(["--quick", "--out", str(out)]) == 0
    assert _is_png(out / "stability_map.png")
    lines = (out / "stability_map.csv").read_text().splitlines()
    assert lines[0].startswith("s_m,") and len(lines) == 1 + 2


def _step_study(mod, out):
    res = mod.main(["--quick", "--out", str(out)])
    # the coarse step against the reference step (1e-3 s), then the default
    # step with the default tolerances (TIGHT = 1: no other candidates)
    assert [(r["step"], r["tolerance"]) for r in res["rows"]] == [
        (2e-3, "tight"), (1e-3, "default")]
    assert (out / "step_study.csv").exists() and (out / "step_study.json").exists()


def _bench_step(mod, out):
    res = _bench(mod, out)
    assert res["reference_step"] == 1e-3 and "max_dg_0.002_tight" in res
    assert (out / "step_study" / "step_study.json").exists()


SHORT = {
    "bench": _bench_driver,
    "bench_step": _bench_step,
    "bench_creep": _bench_creep,
    "bench_ideal": _bench_ideal,
    "bench_lap": _bench_lap,
    "bench_pipeline": _bench_pipeline,
    "bench_real": _bench_real,
    "bench_settle": _bench_settle,
    "bench_study": _bench_study,
    "bench_tracks": _bench_tracks,
    "bench_warmstart": _bench_warmstart,
    "circle_ride": _circle_ride,
    "creep_curves": _creep_curves,
    "frozen_check": _frozen_check,
    "stability_map": _stability_map,
    "step_study": _step_study,
}


def test_every_script_has_a_short_run():
    assert {p.stem for p in SCRIPT_FILES} == set(SHORT)


SUBPROCESS = {"bench_tracks"}                     # run as a command, not loaded


@pytest.mark.parametrize("path", SCRIPT_FILES, ids=file_id)
def test_script_runs_headless_with_short_arguments(path, tmp_path, monkeypatch):
    if path.stem not in SHORT:
        pytest.fail(f"{path.name} has no short run in tests/test_scripts.py")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    out = tmp_path / "out"
    if path.stem in SUBPROCESS:
        SHORT[path.stem](path, out)
        return
    # a fresh copy of the benches' helper module (it caches the ride it computed)
    monkeypatch.delitem(sys.modules, "_benchlib", raising=False)
    SHORT[path.stem](_load(path), out)

"""The phase timings of ``simulate()`` (``metadata["timings"]``, ``run --timings``).

Times are never compared with a speed here (the machine is noisy); what is
checked is that every phase is there, in run order, and that the phases
account for the run: disjoint parts of it, so their sum cannot exceed the
wall time measured around the call.
"""
import json
import time

from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.real.timings import PHASES, format_timings
from conftest import constant_speed_ride


def test_every_phase_is_timed_and_they_add_up(straight, train, tmp_path):
    w0 = time.perf_counter()
    r = simulate(straight, train, ride=constant_speed_ride(20.0, 5.0), duration=0.02, progress=False,
                 options=RealOptions(tangential=True), out_dir=tmp_path)
    wall = time.perf_counter() - w0
    t = r.metadata["timings"]
    # the ride was given, so no "ride" phase; the others in run order
    assert list(t) == [p for p in PHASES if p != "ride"]
    assert all(v["wall_s"] >= 0.0 and v["cpu_s"] >= 0.0 for v in t.values())
    assert sum(v["wall_s"] for v in t.values()) <= wall
    # the saved metadata holds the same phases, the save's own time included
    saved = json.loads((tmp_path / "metadata.json").read_text())["timings"]
    assert saved == t
    table = format_timings(t, r.metadata["duration"])
    assert all(p in table for p in t) and "solver alone" in table


def test_run_timings_prints_each_case(straight, train, tmp_path, capsys):
    """``coaster-exudyn run --timings``: the option parses and each saved
    case's phases are printed under its name."""
    import argparse
    from types import SimpleNamespace

    from coaster_exudyn.commands import run as run_command
    case_dir = tmp_path / "real" / "normal"
    simulate(straight, train, ride=constant_speed_ride(20.0, 5.0), duration=0.01, progress=False,
             options=RealOptions(tangential=False), out_dir=case_dir)
    parser = argparse.ArgumentParser()
    run_command.add_parser(parser.add_subparsers())
    assert parser.parse_args(["run", "s.toml", "--timings"]).timings
    result = SimpleNamespace(name="quick", cases={"normal": SimpleNamespace(directory="real/normal"),
                                                   "tangential": SimpleNamespace(directory="")})
    run_command.print_timings(result, tmp_path)
    out = capsys.readouterr().out
    assert "quick [normal]: timings of simulate()" in out and "tangential" not in out
    assert all(p in out for p in ("build", "integrate", "record", "result", "save", "solver alone"))

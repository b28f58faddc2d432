"""The report a ride engineer signs: a scenario run's verdict first, the whole
ideal ride judged beside the real windows, a stall shown as a failure, the
files traced by content hash, the limits table with its sources."""
from __future__ import annotations

import hashlib
import json
import os
from importlib.metadata import version

import numpy as np
import pytest

from coaster_exudyn import G0, __version__
from coaster_exudyn.analysis.comfort import iso2631_magnitude
from coaster_exudyn.analysis.assessment import assess_seat_loads, default_limits_path
from coaster_exudyn.app.report import (ISO_COMFORT, comfort_words, ideal_assessment,
                                       write_report)
from coaster_exudyn.ideal import seat_gloads, simulate_ride

from conftest import ROOT
from test_report import VIB_G, _parse, _synthetic_run

S0 = 455.0          # the airtime hill of the demo track (test_report)


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def ride(demo_track, train):
    return simulate_ride(demo_track, train, s_start=S0, v_start=22.0, t_end=3.0)


def _scenario_run(root, demo_track, train, ride, summary=None, meta=None):
    """A scenario run's layout: ideal/ideal_ride.npz, real/<case>/, summary.json."""
    sc = root / "a_directory_name"
    (sc / "ideal").mkdir(parents=True)
    np.savez_compressed(sc / "ideal" / "ideal_ride.npz", t=ride.t, s_z=ride.s_z, v=ride.v,
                        a=ride.a)
    for case in ("normal", "tangential"):
        _synthetic_run(sc / "real" / case, demo_track, train, S0, ride=ride, meta=meta)
    scenario_file = root / "hill.toml"
    scenario_file.write_text('name = "hill_scenario"\n')
    data = dict(name="hill_scenario", source=str(scenario_file),
                ideal_ride_message="reached t_end = 3.000 s")
    data.update(summary or {})
    (sc / "summary.json").write_text(json.dumps(data))
    return sc, scenario_file


def test_scenario_report_signs_with_verdict_versions_hashes_and_limits(
        tmp_path, demo_track, train, ride):
    track_file, train_file = ROOT / "tracks" / "demo.toml", ROOT / "models" / "default.toml"
    meta = dict(coaster_exudyn=__version__, exudyn="9.9.9-recorded",
                train_sha256=_sha(train_file), track_sha256="0" * 64)
    sc, scenario_file = _scenario_run(tmp_path, demo_track, train, ride, meta=meta)
    out = write_report(sc / "real")
    text = out.read_text(encoding="utf-8")
    p = _parse(out)
    # the title is the scenario's name, not its directory's
    assert "<h1>Ride report: hill_scenario</h1>" in text and "a_directory_name</h1>" not in text
    # the verdict and the worst findings come before the first figure
    assert p.verdict in {"pass", "FAIL", "stalled", "failed"}
    assert p.order.index("verdict") < p.order.index("table:worst") < p.order.index("figure")
    # versions: the run's (recorded) and the report's
    assert __version__ in text and "9.9.9-recorded" in text and version("exudyn") in text
    # every input file by name and content hash, never by a path of this machine
    for f in (scenario_file, track_file, train_file, default_limits_path()):
        assert _sha(f) in text, f.name
        assert f.name in text
    assert str(ROOT) not in text and str(tmp_path) not in text
    # the recorded hashes: the train's agrees, the track's (made wrong here) is flagged
    rows = {r[0]: r for r in p.cells["traceability"][1:]}
    assert rows["train"][-1] == "yes"
    assert rows["track"][-1].startswith("NO")
    # the limits table: one row per direction of the shipped table, with its source
    assert p.tables["limits"] == 1 + 6
    assert all("Rohde 2024" in s for s in p.column("limits", "source"))
    assert "ILLUSTRATIVE" in " ".join(p.column("rule_settings", "source"))
    # the whole ride judged beside each real window: every rule at every seat
    assert p.tables["ideal.rules"] == p.tables["normal.rules"] == 1 + 12 * 16
    assert {"ideal.by_rule", "ideal.by_seat", "normal.by_rule", "tangential.by_seat"} <= set(
        p.tables)
    labels = set(p.column("worst", "assessment"))
    assert labels == {"ideal (whole ride)", "real normal", "real tangential"}
    # ride plots identical across the cases: once
    assert "ride" in p.figures and "normal.ride" not in p.figures
    assert "findings_map" in p.figures
    # the vibration in mg: the 12 Hz line of 0.05 g amplitude has r.m.s.
    # 0.05 / sqrt 2 g = 35.4 mg, all in 5-20 Hz; 1 %: the 3 s record holds 36
    # whole periods, the band edges leak a little of the ideal ride's content
    col = p.column("normal.band_rms", "z 5-20 Hz [mg]")
    assert np.allclose([float(c) for c in col], 1e3 * VIB_G / np.sqrt(2), rtol=0.01)
    # the ISO 2631-1 words beside every seat's total value
    words = p.column("normal.comfort", "ISO 2631-1 Annex C")
    a_v = [float(c) for c in p.column("normal.comfort", "a_v [m/s^2]")]
    assert words == [comfort_words(x) for x in a_v] and all(w != "-" for w in words)
    # and of the vibration alone: the 12 Hz line through Wk (its analogue
    # magnitude at 12 Hz, applied exactly at the FFT bins; the 3 s record holds
    # whole periods), 3 %: the 0.4 Hz high pass's start transient
    vib = [float(c) for c in p.column("normal.comfort", "a_v vibration [m/s^2]")]
    expected = VIB_G * G0 / np.sqrt(2) * float(iso2631_magnitude(np.array([12.0]), "Wk")[0])
    np.testing.assert_allclose(vib, expected, rtol=0.03)
    assert p.column("normal.comfort", "vibration: Annex C") == [comfort_words(x) for x in vib]
    assert "illustrative" in text and "ISO 2631-1:1997 Annex C" in text


def test_stalled_ideal_ride_is_a_failure_at_the_top(tmp_path, demo_track, train, ride):
    msg = ("train stalled (speed reached 0, it would roll back) at t = 31.200 s, "
           "s_z = 355.400 m (track station 355.400 m)")
    sc, _ = _scenario_run(tmp_path, demo_track, train, ride,
                          summary=dict(ideal_ride_message=msg))
    out = write_report(sc / "real")
    p = _parse(out)
    assert p.verdict == "stalled"
    text = out.read_text(encoding="utf-8")
    top = text[:text.index("<img")]
    assert 'data-verdict="stalled"' in top and "s_z = 355.400 m" in top


def test_a_summary_from_an_earlier_run_is_not_used(tmp_path, demo_track, train, ride):
    """A rerun into the same directory writes the report before summary.json:
    the old summary's stall must not be shown as this run's."""
    sc, _ = _scenario_run(tmp_path, demo_track, train, ride,
                          summary=dict(name="old", ideal_ride_message="train stalled at 1 m"))
    t = os.stat(sc / "ideal" / "ideal_ride.npz").st_mtime
    os.utime(sc / "summary.json", (t - 100.0, t - 100.0))
    out = write_report(sc / "real")
    p = _parse(out)
    assert p.verdict != "stalled"
    assert "summary.json is older than this run" in out.read_text(encoding="utf-8")


def test_whole_ride_from_the_saved_file_is_the_ride_in_memory(tmp_path, demo_track, train, ride):
    """The report's whole-ride judgement, from ideal_ride.npz, equals the
    run's judgement of the IdealRide object itself (one verdict)."""
    from coaster_exudyn.analysis.assessment import AssessmentLimits, assess_ideal_ride
    L = AssessmentLimits.from_file()
    f = tmp_path / "ideal_ride.npz"
    np.savez_compressed(f, t=ride.t, s_z=ride.s_z, v=ride.v, a=ride.a)
    got = ideal_assessment(f, demo_track, train, L)
    # the run's own judgement of the ride in memory (the verdict run_scenario saves)
    ref = assess_ideal_ride(demo_track, train, ride, L)
    assert len(got.findings) == len(ref.findings) == 12 * 16
    for a, b in zip(got.findings, ref.findings):
        assert (a.seat, a.rule, a.passed) == (b.seat, b.rule, b.passed)
        # the same quintic Hermite through the same (t, s, v, a): round-off only
        np.testing.assert_allclose(a.value, b.value, rtol=1e-9, atol=1e-12)


def test_comfort_words_follow_the_overlapping_ranges_of_annex_c():
    assert comfort_words(0.2) == "not uncomfortable"
    # 0.5-0.63 lies in two of the standard's ranges: both words
    assert comfort_words(0.55) == "a little uncomfortable / fairly uncomfortable"
    assert comfort_words(1.0) == "uncomfortable"          # 1 is the upper end of "fairly"
    assert comfort_words(3.0) == "extremely uncomfortable"
    assert comfort_words(float("nan")) == "-"
    # every value has at least one word: the ranges leave no gap
    assert all(comfort_words(x) for x in np.linspace(0.0, 5.0, 501))
    assert ISO_COMFORT[0][1] == 0.315 and ISO_COMFORT[-1][0] == 2.0

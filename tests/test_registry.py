"""Registry-driven checks: the same invariants over every shipped data file.

Every ``models/*.toml``, ``tracks/*.toml``, ``scripts/scenarios/*.toml``,
``scripts/studies/*.toml`` and ``scripts/decay_map*.toml`` is discovered by a
glob in ``conftest.py``; a new file is checked without editing this file.

- every track file builds and keeps the track invariants (orthonormal
  right-handed frame, arc-length parametrization, rails one gauge apart,
  continuity across the seam of a closed track);
- every scenario, study and decay-map file validates and resolves (track,
  train, stations, cases) without running anything;
- every train gets the short real-system set on small tracks built here:
  statics (the wheels carry the weight within 0.5 %), the energy balance of
  a short conservative run on a banked curve, a short run with creep without
  failure, and bit-identical results when that run is repeated.

The real-system runs are a fraction of a second of simulated time each and
are shared between the tests of a train through module fixtures.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn import G0
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

from conftest import (DECAY_MAP_FILES, MODEL_FILES, ROOT, SCENARIO_FILES, STUDY_FILES,
                      TRACK_FILES, constant_speed_ride, file_id, rail_kw, track_from_file,
                      undamped)


def test_the_registry_is_not_empty():
    # the globs find the shipped files (a wrong ROOT or pattern would make
    # every parametrized test below vanish instead of fail)
    assert {p.stem for p in MODEL_FILES} >= {"default", "long"}
    assert {p.stem for p in TRACK_FILES} >= {"demo", "demo_strong_excitation"}
    assert "demo" in {p.stem for p in SCENARIO_FILES}
    assert STUDY_FILES and DECAY_MAP_FILES


# -- tracks ------------------------------------------------------------------------

@pytest.fixture(scope="module", params=TRACK_FILES, ids=file_id)
def track_file(request):
    return request.param, track_from_file(request.param)


def _stations(track, n=20001):
    s = np.linspace(0.0, track.length, n)
    return s[:-1] if track.closed else s


def test_track_frame_is_orthonormal_and_right_handed(track_file):
    _, tr = track_file
    _, R = tr.position_and_frame(_stations(tr))
    # the frame is built by Gram-Schmidt: orthonormal to a few ulps; 1e-9
    # leaves room for the interpolation of the roll angle, a lost
    # normalization is an O(curvature * step) error, > 1e-4
    assert np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max() < 1e-9
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-9)


def test_track_is_parametrized_by_arc_length(track_file):
    _, tr = track_file
    s = _stations(tr)
    d1 = tr.position(s, 1)
    # quintic Hermite between exact unit-tangent knots: |dr/ds| = 1 to 1e-6
    # (a chord-length parametrization is off by ~kappa^2 h^2 / 24, ~1e-4 on
    # the tightest curves)
    assert np.abs(np.linalg.norm(d1, axis=1) - 1.0).max() < 1e-6
    # and the frame's tangent is that derivative (same polynomial)
    np.testing.assert_allclose(tr.frame(s)[:, :, 0], d1 / np.linalg.norm(d1, axis=1)[:, None],
                               atol=1e-12)
    # rails exactly one gauge apart along the frame's b axis (rounding only)
    d = tr.rail_axis(s, "left") - tr.rail_axis(s, "right")
    np.testing.assert_allclose(d, tr.gauge * tr.frame(s)[:, :, 1], atol=1e-12)


def test_closed_track_is_continuous_across_its_seam(track_file):
    path, tr = track_file
    if not tr.closed:
        pytest.skip(f"{path.name} is an open track")
    eps = 1e-7
    a, b = np.array([tr.length - eps]), np.array([eps])
    # across the seam position, frame, rates and curvature vector move by at
    # most ~2 eps plus the closure of the build (1e-9 m, 1e-15 in the frame,
    # see the track files); 1e-6 is far below any rail tolerance and far
    # above that, and a track that does not close is off by metres
    np.testing.assert_allclose(tr.position(a), tr.position(b), atol=1e-6)
    np.testing.assert_allclose(tr.frame(a), tr.frame(b), atol=1e-6)
    np.testing.assert_allclose(tr.angular_rate(a), tr.angular_rate(b), atol=1e-6)
    np.testing.assert_allclose(tr.position(a, 2), tr.position(b, 2), atol=1e-6)


# -- scenario, study and decay-map files: validate and resolve, no run ----------------

@pytest.mark.parametrize("path", SCENARIO_FILES, ids=file_id)
def test_scenario_file_validates_and_resolves(path):
    from coaster_exudyn.app.scenario import Scenario
    s = Scenario.from_file(path)
    assert s.name == path.stem
    assert s.cases and set(s.cases) <= {"normal", "tangential"}
    # the files it names exist and load (from_file reads them too, to resolve
    # element names into stations; this checks the paths it kept)
    track, train = s.load_track(), s.load_train()
    assert track.length > 0 and train.n_cars >= 1
    # the ride starts on the track
    s0 = s.ride.get("s_start", 0.0)
    assert 0.0 <= s0 <= track.length


@pytest.mark.parametrize("path", STUDY_FILES, ids=file_id)
def test_study_file_validates_and_resolves(path, tmp_path):
    from coaster_exudyn.app.study import Study
    from coaster_exudyn.stability.study import StabilityStudy, is_stability_study
    kind = StabilityStudy if is_stability_study(path) else Study
    specs = kind.from_file(path).resolve(tmp_path / "out")
    # every case is built and validated, each with its own key and directory
    assert specs and len({s.key for s in specs}) == len(specs)
    assert all(s.parameters for s in specs)
    # resolving runs nothing and writes nothing
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("path", DECAY_MAP_FILES, ids=file_id)
def test_decay_map_file_validates_and_resolves(path):
    from coaster_exudyn.app.decay_map import DecayMapConfig
    cfg = DecayMapConfig.from_file(path)
    track = track_from_file(cfg.track.resolve())
    Train.from_file(cfg.train)
    st = np.asarray(cfg.stations)
    assert len(st) >= 1 and set(cfg.cases) <= {"normal", "tangential"}
    assert np.all((st >= 0.0) & (st <= track.length))


# -- trains: the short real-system set ------------------------------------------------

V = 10.0            # [m/s] speed of the moving runs
STAND = 0.3         # [s] standing run: the settled start carries the weight from t = 0
                    # (measured on the long train, test_real_long_train.py history);
                    # the last 0.05 s average out the residual pitch oscillation (~8 Hz)
MOVE = 0.3          # [s] conservative run: 3 m on the curve, every wheel through
                    # its own entry of the contact tables
REPEAT = 0.1        # [s] creep run, repeated bit for bit


@pytest.fixture(scope="module", params=MODEL_FILES, ids=file_id)
def model(request):
    return Train.from_file(request.param)


@pytest.fixture(scope="module")
def curve(model):
    # a banked circle of 40 m radius: lateral and vertical loads on every wheel
    # type, and long enough for the longest train (6 cars, ~22 m)
    return Track.circle(40.0, bank=0.25, **rail_kw(model))


def _labels_sign(r):
    """+1 for running wheels, -1 for upstops, 0 for side wheels (level straight)."""
    return np.array([1.0 if w == "running" else -1.0 if w == "upstop" else 0.0
                     for (_c, _s, w, _p) in r.wheel_labels])


@pytest.fixture(scope="module")
def standing(model):
    track = Track.straight(60.0, **rail_kw(model))
    return simulate(track, model, ride=constant_speed_ride(40.0, 0.0), duration=STAND,
                    options=RealOptions(tangential=False), progress=False)


@pytest.fixture(scope="module")
def conservative(model, curve):
    return simulate(curve, undamped(model), ride=constant_speed_ride(40.0, V), duration=MOVE,
                    options=RealOptions(tangential=False), progress=False)


def _creep_run(model, curve):
    return simulate(curve, model, ride=constant_speed_ride(40.0, V), duration=REPEAT,
                    options=RealOptions(tangential=True), progress=False)


@pytest.fixture(scope="module")
def creep(model, curve):
    return _creep_run(model, curve)


def test_train_statics_carry_its_weight(model, standing):
    r = standing
    assert r.wheel_normal_force.shape[1] == len(model.wheel_table().radius)
    F = r.wheel_normal_force[r.t >= STAND - 0.05].mean(axis=0)
    vertical = float(_labels_sign(r) @ F)
    # 0.5 % (the bound): measured 5e-5 % on the default train; a
    # missing body (a bogie, 83 kg of 3714 kg) or a force sign is >= 1.5 %
    assert vertical == pytest.approx(model.total_mass * G0, rel=5e-3)


def test_train_energy_balance_on_a_conservative_curve(model, conservative):
    r = conservative
    e = r.kinetic + r.potential + r.elastic - r.drive_work
    drift = np.abs(e - e[0]).max()
    # 1e-4 of the kinetic energy: the bound of the default train's banked
    # circle in test_real_energy.py (measured there 0.09 J of 190 kJ over
    # 0.5 s: generalized-alpha dissipation and the trapezoidal drive work); a
    # missing energy term (wheel spin: kJ) or a force without its potential
    # is far larger. At the default 2 ms output this also guards the
    # per-step integration of the drive work: sampled at the output rate,
    # the drive force that alternates from step to step over the first
    # ~50 ms on a curve aliased to 1.6 kJ
    assert drift < 1e-4 * r.kinetic.mean(), drift
    # premise: the train moves (T >= m v^2 / 2 of its translation; 5 % for
    # the inner cars' slightly lower speed on the curve)
    assert r.kinetic.mean() > 0.95 * 0.5 * model.total_mass * V ** 2


def test_train_short_run_with_creep_without_failure(creep):
    r = creep
    assert not r.partial
    for name, a in vars(r).items():
        if isinstance(a, np.ndarray) and a.dtype.kind == "f":
            assert np.all(np.isfinite(a)), name
    # the front axle follows its prescribed 10 m/s (the drive is a constraint)
    assert r.s_z[-1] - r.s_z[0] == pytest.approx(V * REPEAT, rel=1e-6)


def test_train_run_is_bit_identical_when_repeated(model, curve, creep):
    again = _creep_run(model, curve)
    a, b = vars(creep), vars(again)
    arrays = [k for k, v in a.items() if isinstance(v, np.ndarray)]
    assert "wheel_diag" in arrays and "car_acc" in arrays
    for k in arrays:
        # the same deterministic code on the same inputs: equal to the bit
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


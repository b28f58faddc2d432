"""Compute once, reuse (coaster_exudyn.app.cache): the ideal ride is reused for
a parameter it does not depend on (the wheels' creep law), computed again for
one it does (a car's mass, the ride options, the track), and read back from
the disk cache (another process, a resumed study) equal to the bit."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.app import cache
from coaster_exudyn.app.inputs import load_train
from coaster_exudyn.tracks import Track

from conftest import ROOT, STRAIGHT_AND_CURVE_TOML

TRAIN = ROOT / "models" / "default.toml"
TRACK_TOML = STRAIGHT_AND_CURVE_TOML
# a short ride (about 3 s at 10 m/s, the whole train on the track: s >= 8.5 m)
# keeps each integration cheap
RIDE = dict(s_start=10.0, v_start=10.0, s_end=40.0, on_stall="flag")


@pytest.fixture
def track_file(tmp_path):
    path = tmp_path / "track.toml"
    path.write_text(TRACK_TOML)
    return path


@pytest.fixture
def fresh(tmp_path):
    """An empty memory cache and a disk cache in tmp_path, restored after."""
    cache.clear_memory()
    cache.use_directory(tmp_path / "cache")
    yield tmp_path / "cache"
    cache.use_directory(None)
    cache.clear_memory()


def test_key_ignores_the_creep_law_and_follows_masses_options_and_track(track_file):
    src = (track_file, {})
    base = cache.ride_key(load_train(TRAIN), RIDE, src)
    # the same inputs read twice: the same key (no object identity in it)
    assert cache.ride_key(load_train(TRAIN), RIDE, src) == base
    # Polach's parameters do not enter the one-DOF ride
    for over in ({"wheel_types.*.mu0": 0.3}, {"wheel_types.*.kA": 0.3, "wheel_types.*.kS": 0.1}):
        assert cache.ride_key(load_train(TRAIN, over), RIDE, src) == base, over
    # what the ride does depend on: masses, the drag area, the ride's start,
    # the track (its file or an override of it)
    for over in ({"car.chassis_mass": 650.0}, {"car.rider_count": 0},
                 {"car.drag_area": 1.0}):
        assert cache.ride_key(load_train(TRAIN, over), RIDE, src) != base, over
    assert cache.ride_key(load_train(TRAIN), {**RIDE, "v_start": 11.0}, src) != base
    assert cache.ride_key(load_train(TRAIN), RIDE,
                          (track_file, {"elements.1.radius": 45.0})) != base


def test_ride_is_computed_once_for_a_creep_parameter_and_again_for_a_mass(track_file, fresh):
    from coaster_exudyn.ideal.dynamics import simulate_ride
    track = Track.from_file(track_file)
    src = (track_file, {})
    before = cache.counts()
    first = cache.ideal_ride(track, load_train(TRAIN), RIDE, track_source=src)
    again = cache.ideal_ride(track, load_train(TRAIN, {"wheel_types.*.mu0": 0.3}), RIDE,
                             track_source=src)
    after = cache.counts()
    assert after["computed"] - before["computed"] == 1
    assert after["memory"] - before["memory"] == 1 and again is first
    # the cached ride is the ride: the same arrays as a direct integration
    direct = simulate_ride(track, load_train(TRAIN), **RIDE)
    for k in ("t", "s_z", "v", "a"):
        np.testing.assert_array_equal(getattr(first, k), getattr(direct, k))
    heavy = cache.ideal_ride(track, load_train(TRAIN, {"car.chassis_mass": 900.0}), RIDE,
                             track_source=src)
    assert cache.counts()["computed"] - before["computed"] == 2
    # a heavier train on the same rolling resistance and drag is a different
    # ride (guards against a key that misses the masses): the speeds differ
    assert heavy is not first and not np.array_equal(heavy.v, first.v)


def test_disk_cache_serves_another_process_bit_identically(track_file, fresh):
    track = Track.from_file(track_file)
    src = (track_file, {})
    first = cache.ideal_ride(track, load_train(TRAIN), RIDE, track_source=src)
    assert len(list(fresh.glob("ideal_ride_*.pkl"))) == 1
    cache.clear_memory()                      # as a new worker process starts
    before = cache.counts()
    loaded = cache.ideal_ride(track, load_train(TRAIN), RIDE, track_source=src)
    after = cache.counts()
    assert after["disk"] - before["disk"] == 1 and after["computed"] == before["computed"]
    for k in ("t", "s_z", "v", "a", "kinetic", "dissipated"):
        np.testing.assert_array_equal(getattr(loaded, k), getattr(first, k))
    assert loaded.message == first.message
    # the interpolant travels with it
    np.testing.assert_array_equal(loaded.at(first.t[5])[0], first.at(first.t[5])[0])
    # a torn file is computed again and replaced, not an error
    path = next(fresh.glob("ideal_ride_*.pkl"))
    path.write_bytes(b"torn")
    cache.clear_memory()
    again = cache.ideal_ride(track, load_train(TRAIN), RIDE, track_source=src)
    assert cache.counts()["computed"] == after["computed"] + 1
    np.testing.assert_array_equal(again.s_z, first.s_z)

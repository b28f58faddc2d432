"""Compiled track evaluators (tracks/_compiled.py) against the numpy Track.

The compiled kernels repeat the numpy operations in the same order on the
same coefficient arrays, so they agree to rounding; 1e-12 (m, or rad/m) is a
few ulps of the largest coordinates here (the demo track spans ~1e2 m, an
ulp of 1e2 is 1.4e-14) and leaves room for a different summation order (the
rail-axis ``einsum``), while any wrong coefficient, knot or wrap would show
at 1e-4 or more.
"""

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.tracks import Track
from coaster_exudyn.tracks._compiled import (CompiledTrack, compiled_angular_rate,
                                             compiled_frame, compiled_point,
                                             compiled_position, compiled_rail_axis)

from conftest import ROOT, track_from_file

TOL = 1e-12   # rounding of the same operations, see the module docstring


def _demo():
    return track_from_file(ROOT / "tracks" / "demo.toml")


TRACKS = {
    "demo": _demo,
    "circle": lambda: Track.circle(15.0, bank=0.3),
    "straight": lambda: Track.straight(60.0, rail_offset=0.1),
}


@pytest.fixture(scope="module", params=sorted(TRACKS))
def track(request):
    return TRACKS[request.param]()


def _stations(track):
    L = track.length
    # random interior stations, every knot, both ends, just inside the ends
    rng = np.random.default_rng(3)
    s = [rng.uniform(0.0, L, 2000), np.arange(track.knots.n_intervals + 1) * track.knots.h,
         [0.0, L, L * (1 - 1e-16), 1e-300]]
    if track.closed:
        # the seam from both sides, whole laps away, tiny negatives that wrap to L
        s.append([-1e-20, -1e-9, -0.3, L + 0.3, -L - 1e-12, 3.7 * L, 1e-9 - L])
    else:
        # inside the rounding slack Track accepts and clips
        s.append([-1e-10 * max(L, 1.0), L + 1e-10 * max(L, 1.0)])
    return np.concatenate(s)


def test_position_derivatives_equal_track(track):
    s = _stations(track)
    for der in range(4):
        assert np.abs(compiled_position(track, s, der) - track.position(s, der)).max() <= TOL


def test_frame_and_angular_rate_equal_track(track):
    s = _stations(track)
    assert np.abs(compiled_frame(track, s) - track.frame(s)).max() <= TOL
    for der in range(2):
        assert np.abs(compiled_angular_rate(track, s, der)
                      - track.angular_rate(s, der)).max() <= TOL


def test_rail_axis_equals_track(track):
    s = _stations(track)
    for side in ("left", "right"):
        for der in range(3):
            diff = compiled_rail_axis(track, s, side, der) - track.rail_axis(s, side, der)
            assert np.abs(diff).max() <= TOL


def test_scalar_station_shapes_and_point(track):
    s = 0.37 * track.length
    assert compiled_position(track, s).shape == (3,)
    assert compiled_frame(track, s).shape == (3, 3)
    r, t = compiled_point(track, s)
    assert np.abs(r - track.position(s)).max() <= TOL
    # t is the frame's unit tangent r'/|r'|, not position(s, 1) = r' (which
    # departs from unit length by the interpolation error, ~1e-11)
    assert np.abs(t - track.frame(s)[:, 0]).max() <= TOL


def test_closed_seam_is_continuous():
    # the periodic knots: both sides of s = 0 = length give the same frame
    track = Track.circle(15.0, bank=0.3)
    eps = 1e-9
    F = compiled_frame(track, np.array([-eps, eps]))
    assert np.abs(F[0] - F[1]).max() < 1e-8   # frame rate ~1/15 rad/m times 2e-9 m


def test_open_track_out_of_range_raises_like_track():
    track = Track.straight(60.0)
    for s in (-0.01, 60.01):
        with pytest.raises(InputError) as expected:
            track.position(s)
        for fn in (compiled_position, compiled_frame, compiled_angular_rate):
            with pytest.raises(InputError) as got:
                fn(track, np.array([1.0, s]))
            assert str(got.value) == str(expected.value)
        with pytest.raises(InputError) as got:
            compiled_point(track, s)
        assert str(got.value) == str(expected.value)


def test_non_finite_station_is_an_input_error():
    for track in (Track.straight(60.0), Track.circle(15.0)):
        with pytest.raises(InputError, match="not finite"):
            compiled_frame(track, np.array([0.0, np.nan]))
        with pytest.raises(InputError, match="not finite"):
            compiled_point(track, np.inf)


def test_compiled_view_is_cached_per_knots():
    track = Track.straight(10.0)
    ct = track.compiled
    assert isinstance(ct, CompiledTrack) and track.compiled is ct
    assert ct.pos_coef is track.knots.pos_coef or np.array_equal(ct.pos_coef,
                                                                 track.knots.pos_coef)
    assert ct.length == track.length and ct.closed == track.closed

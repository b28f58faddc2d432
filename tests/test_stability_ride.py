"""Stationary rides: the default train at constant speed on tracks/straight.toml.

A ride s_z = s0 + v t on a level straight is time-invariant; after its
settle the unperturbed real train must stay in its steady state (issue 28:
a_rel below 1e-4 g after the settle), with and without creep.
"""
import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.stability.ride import END_MARGIN, ConstantSpeedRide, stationary_ride

SPEED = 20.0          # m/s
SETTLE = 1.0          # s of ride before the steady state is judged
DURATION = 1.5        # s


def test_constant_speed_ride_is_exactly_linear():
    ride = ConstantSpeedRide(13.0, SPEED, DURATION)
    from scipy.interpolate import CubicSpline
    cs = CubicSpline(ride.t, ride.s_z)        # what simulate() puts through it
    t = np.linspace(0.0, DURATION, 101)
    # three collinear samples: the not-a-knot spline is the line to round-off
    np.testing.assert_allclose(cs(t), 13.0 + SPEED * t, rtol=0, atol=1e-12)
    assert np.abs(cs(t, 2)).max() < 1e-9
    assert ride.time_at(13.0 + SPEED) == pytest.approx(1.0)


def test_bad_input_names_the_key_and_range(shipped_straight, train):
    with pytest.raises(InputError, match=r"speed.*> 0"):
        stationary_ride(shipped_straight, train, -5.0, duration=DURATION)
    # 400 m at 2 s allows about (400 - 13 - 5) / 2 = 191 m/s; 300 m/s is too fast
    with pytest.raises(InputError, match=r"stationary\.speed.*allows \(0, 19[0-9]\.[0-9]+\] m/s"):
        stationary_ride(shipped_straight, train, 300.0, duration=2.0)
    with pytest.raises(InputError, match="s_start"):
        stationary_ride(shipped_straight, train, SPEED, duration=DURATION, s_start=1.0)
    ride = stationary_ride(shipped_straight, train, SPEED, duration=DURATION)
    # the whole train on the section at the start, the front 5 m before its end at the end
    assert ride.s0 >= END_MARGIN
    assert ride.s0 + SPEED * DURATION <= shipped_straight.length - END_MARGIN


@pytest.fixture(scope="module", params=[False, True], ids=["normal", "creep"])
def steady_run(request, shipped_straight, train):
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    ride = stationary_ride(shipped_straight, train, SPEED, duration=DURATION)
    return simulate(shipped_straight, train, ride=ride, duration=DURATION, progress=False,
                    options=RealOptions(tangential=request.param))


def test_unperturbed_stationary_ride_stays_steady(steady_run):
    from coaster_exudyn.analysis.vibration import relative_acceleration
    r = steady_run
    a = relative_acceleration(r)
    late = r.t >= SETTLE
    # the steady state of the real train is not the ideal one: its static
    # wheel deflections pitch each car by ~0.2 mrad (the car's CM is not
    # midway between its bogies), a constant 1.8e-4 g of gravity along car x.
    # What must vanish after the settle is the motion: a_rel's change from
    # its value at the end of the settle. Measured over 1.0-1.5 s: ~1e-5 g
    # with creep (lateral and vertical transients of the start decaying at
    # 3-5 1/s, 9e-6 g at 1 s; car 1's x offset still moving by 1.1e-5 g, the
    # slow longitudinal creep settling), below 4e-7 g without creep; the
    # issue's bound is 1e-4 g.
    change = np.abs(a[late] - a[late][0]).max()
    assert change < 1e-4
    # and the x offset is the static pitch, not a drift: it moves by less than
    # a sixth of itself over the window (measured 1.1e-5 of 1.8e-4 g, creep)
    np.testing.assert_allclose(a[late][-1, :, 0], a[late][0, :, 0], atol=3e-5)
    # the transient was there: the settle is what brought it below the bound
    # (not a run that never moved); without creep the start is already clean
    assert np.abs(a[~late]).max() >= np.abs(a[late] - a[late][0]).max()

"""Stationary rides on a closed circle (issue 28): the ride wraps around the track.

On ``Track.circle(30)`` at constant speed the real system is time-invariant
in the frame rotating at v / R. The unperturbed ride must stay in its steady
state past the seam of the closed track, and the ride-frame linearization
(``real.ride_frame``) can be set against the time response: without creep
its slow yaw of car 2's right bogie (the centrifugal pendulum) is in the
time domain to the digit; with creep its +0.030 1/s divergence at 20 m/s is
not (docs/stability.md).
"""
import math

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.stability.ride import END_MARGIN, stationary_ride, train_extent
from coaster_exudyn.tracks.track import Track

RADIUS = 30.0
BODY = "car2.bogie_right"


@pytest.fixture(scope="module")
def circle():
    return Track.circle(RADIUS)


def test_a_closed_track_takes_any_duration_and_keeps_the_other_checks(circle, train):
    # 2000 m of ride on the 188.5 m circle: no length limit on a closed track
    ride = stationary_ride(circle, train, 20.0, duration=100.0)
    assert ride.s0 + 20.0 * 100.0 > 10 * circle.length
    assert 0.0 <= ride.s0 < circle.length
    for bad in (-1.0, circle.length, math.nan):
        with pytest.raises(InputError, match=r"stationary\.s_start.*allowed \[0, 188\.50\)"):
            stationary_ride(circle, train, 20.0, duration=1.0, s_start=bad)
    with pytest.raises(InputError, match=r"speed.*> 0"):
        stationary_ride(circle, train, 0.0, duration=1.0)
    assert stationary_ride(circle, train, 20.0, duration=1.0, s_start=100.0).s0 == 100.0


SPEED = 15.0          # m/s, 0.76 g
SETTLE = 2.0          # s: the start transient (creep forces yaw the bogies into their curve state)
DURATION = 14.0       # s: 210 m, every wheel past the seam at s = L


@pytest.fixture(scope="module", params=[False, True], ids=["normal", "creep"])
def lap_run(request, circle, train):
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    ride = stationary_ride(circle, train, SPEED, duration=DURATION)
    # the last wheel (the train's extent behind the front axle) crosses the seam too
    assert ride.s0 + SPEED * DURATION - train_extent(circle, train, ride.s0) - END_MARGIN > circle.length
    return simulate(circle, train, ride=ride, duration=DURATION, progress=False,
                    options=RealOptions(tangential=request.param))


def test_unperturbed_ride_on_the_circle_stays_steady_past_a_lap(lap_run):
    from coaster_exudyn.analysis.vibration import relative_acceleration
    from coaster_exudyn.contact.kernel import D_FN
    r = lap_run
    assert not r.partial and r.t[-1] == pytest.approx(DURATION, abs=0.01)
    a = relative_acceleration(r)
    late = r.t >= SETTLE
    # measured after 2 s: a_rel moves by 2.1e-6 g (normal) and 1.9e-6 g (creep)
    # around its steady offset of 1.9e-3 g (the settled deflections), evenly
    # over the run (1.0-3.0e-6 g in each 2 s window, the seam crossings at
    # 11.7-12.3 s included): a floor without a trend (without creep the
    # start also leaves an undamped 0.2 Hz bogie yaw of ~1e-6 rad). With
    # creep the start transient is 7.4e-5 g after 1 s: the creep forces yaw
    # the bogies into their curve state. 2e-5 g is ten times the floor.
    change = np.abs(a[late] - a[late][0]).max()
    assert change < 2e-5
    # the wheel loads do not jump where the wheels cross the seam: measured
    # 5e-4 N (normal) and 0.064 N (creep) of ~4.7 kN
    fn = r.wheel_diag[:, :, D_FN]
    assert np.abs(fn[late] - fn[late][0]).max() < 1.0


def _yaw_modes(lin):
    """Eigenvalues whose shape is mostly BODY's yaw."""
    from coaster_exudyn.stability.steady import describe_shape
    lam, shapes = lin.modes()
    return lam, [lam[k] for k in range(len(lam))
                 if describe_shape(shapes[:, k], lin.coordinates, top=1)[0][:2] == (BODY, "yaw")]


@pytest.mark.parametrize("speed", [15.0, 20.0])
def test_without_creep_the_centrifugal_pendulum_of_the_ride_frame_is_in_the_time_domain(circle, train, speed):
    """The ride frame's bogie yaw (undamped, 0.20 / 0.27 Hz) after a 0.5 N m yaw pulse."""
    from coaster_exudyn.analysis.decay import fit_decay
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.ride_frame import linearize_in_ride_frame
    from coaster_exudyn.stability.circle import yaw_pulse_response
    opts = RealOptions(tangential=False)
    _, yaw = _yaw_modes(linearize_in_ride_frame(circle, train, 50.0, speed, options=opts))
    slow = min(yaw, key=abs)
    t, base, dyaw = yaw_pulse_response(circle, train, speed, BODY, torque=0.5, t_pulse=3.0, duration=13.0,
                                       options=opts)
    fit = fit_decay(t, dyaw, t_from=4.0, f_min=0.15, f_max=2.0, max_samples=2000)
    # measured (eigenvalue / matrix pencil of dyaw from 4 s to 13 s): 15 m/s
    # -1.47e-5 / -1.56e-5 1/s, 0.20197 / 0.20215 Hz (energy 0.986); 20 m/s
    # -4.51e-5 / -4.70e-5 1/s, 0.26834 / 0.26855 Hz (energy 1.000); peak yaw
    # 0.66 and 0.49 mrad (linear: at 50 N m the yaw stops at ~3.7 mrad, where
    # the response is no longer the linear one). The frozen map's +0.167 1/s
    # (no ride-frame terms) would have grown exp(1.5) over the window.
    assert fit.energy_fraction > 0.95
    assert fit.frequency == pytest.approx(slow.imag / (2 * math.pi), rel=0.005)
    assert fit.sigma == pytest.approx(slow.real, abs=2e-5)


def test_with_creep_the_ride_frames_slow_bogie_yaw_divergence_is_not_in_the_time_domain(circle, train):
    """20 m/s, creep on: linearize_in_ride_frame's +0.030 1/s (car 2's right bogie
    yawing about its kingpin, overdamped with -39.7 1/s) against a 0.5 N m yaw pulse."""
    from coaster_exudyn.analysis.decay import fit_decay
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.ride_frame import linearize_in_ride_frame
    from coaster_exudyn.stability.circle import steady_state_linearization, yaw_pulse_response
    v, opts = 20.0, RealOptions(tangential=True)
    lam, yaw = _yaw_modes(linearize_in_ride_frame(circle, train, 50.0, v, options=opts))
    assert max(x.real for x in yaw) > 0.02            # measured +0.0301 (the claim under test)
    t, base, dyaw = yaw_pulse_response(circle, train, v, BODY, torque=0.5, t_pulse=3.0, duration=8.0,
                                       options=opts)
    peak = np.abs(dyaw).max()
    late = np.abs(dyaw[t >= 6.0]).max()
    steady = steady_state_linearization(circle, train, v, settle_time=3.0, options=opts)
    lam_s, _ = _yaw_modes(steady)
    fast = fit_decay(t, dyaw, t_from=3.012, window=0.5, f_min=2.0, f_max=60.0)
    near = lam_s[int(np.argmin(np.abs(lam_s - complex(fast.sigma, 2 * math.pi * fast.frequency))))]
    # measured: peak 2.164e-6 rad 10 ms after the pulse, then a decay at 40 and
    # 19 Hz; from 3 s after the pulse on |dyaw| <= 2.2e-13 rad (round-off, 1e-7 of
    # the peak). The linearization's slow mode would hold ~2e-5 rad there (the
    # pulse's 3.2e-3 N m s over its yaw damping of 150 N m s/rad), growing.
    assert peak == pytest.approx(2.16e-6, rel=0.05)
    assert late < 1e-5 * peak
    # the state the ride reached differs from the normal-contact settle: the
    # creep forces yaw the bogie to -4.72 mrad from its ideal heading (+0.40
    # without creep) and its rear guide wheel touches the rail (467 N; 0.8-1.0 mm
    # clear, in the settle); linearized there no eigenvalue is near zero (measured
    # largest real part -3.730 1/s, the front axle's 10.43 Hz roll) and the
    # bogie yaws in modes at 19.0 Hz (-12.9 1/s) and 42.3 Hz (-53.6 1/s)
    assert lam_s.real.max() < -1.0
    # the pencil of dyaw 12 ms to 0.5 s after the pulse: -52.84 1/s, 41.849 Hz
    # against that linearization's -53.16 1/s, 41.648 Hz (-0.6 %, +0.5 %)
    assert fast.sigma == pytest.approx(near.real, rel=0.05)
    assert fast.frequency == pytest.approx(near.imag / (2 * math.pi), rel=0.02)


def test_the_least_damped_mode_on_the_circle_is_the_front_axles_in_both_measures(circle, train):
    """20 m/s, creep on: the least damped oscillatory mode (2-60 Hz) of the ride-frame
    linearization is the front axle's roll, pitch and yaw at 10.4 Hz, which no car's
    a_rel shows; a 50 N m yaw pulse on the front axle and its yaw's matrix pencil."""
    from coaster_exudyn.analysis.decay import fit_decay
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.ride_frame import linearize_in_ride_frame
    from coaster_exudyn.stability.circle import yaw_pulse_response
    from coaster_exudyn.stability.critical import least_damped
    from coaster_exudyn.stability.steady import describe_shape
    v, opts = 20.0, RealOptions(tangential=True)
    lin = linearize_in_ride_frame(circle, train, 50.0, v, options=opts)
    lam, shapes = lin.modes()
    eig = least_damped(lam, f_min=2.0, f_max=60.0)
    assert describe_shape(shapes[:, eig.index], lin.coordinates, top=1)[0][0] == "front_axle"
    t, _, dyaw = yaw_pulse_response(circle, train, v, "front_axle", torque=50.0, t_pulse=3.0, duration=4.5,
                                    options=opts)
    fit = fit_decay(t, dyaw, t_from=3.3, window=1.2, f_min=2.0, f_max=60.0)
    # measured: eigenvalue -3.640 1/s, 10.416 Hz; fit -3.696 1/s, 10.416 Hz
    # (energy 0.81): +1.5 % and 0.0 %, the straight's 5 % and 2 %
    assert fit.sigma == pytest.approx(eig.sigma, rel=0.05)
    assert fit.frequency == pytest.approx(eig.frequency, rel=0.02)

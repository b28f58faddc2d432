"""Two measures on the steady straight ride of the default train must agree.

(1) eigenvalues of the linearized steady ride, (2) the matrix-pencil fit of
the free response to small pulses (lateral, vertical, yaw, roll on every car;
perturbed minus unperturbed run). The least damped mode's sigma within 5 %
and frequency within 2 % (issue 28) at three speeds, creep on.

Cost: per speed one linearization and two 1.8 s runs of the real system
(about 1.5 min of wall time on the 2-core machine under load).
"""
import math

import numpy as np
import pytest
from conftest import ROOT

from coaster_exudyn.stability.steady import (a_rel_channels, describe_shape, eigen_modes,
                                             fit_channels, pulses)
from coaster_exudyn.tracks.track import Track
from coaster_exudyn.train import Train

SPEEDS = (10.0, 20.0, 35.0)     # m/s
T_PULSE = 0.3                   # s: pulses after the start's transient is mostly gone
T_FIT = 0.6                     # s: 0.3 s after the 10 ms pulses; the contact modes
#                                 (sigma < -20 1/s) have decayed by exp(-6) by then
DURATION = 1.8                  # s: 1.2 s window = 11 periods of the 9 Hz mode
BAND = (2.0, 60.0)              # Hz: car and bogie modes; below 2 Hz there is none


@pytest.fixture(scope="module")
def straight():
    return Track.from_file(ROOT / "tracks" / "straight.toml")


@pytest.fixture(scope="module")
def train():
    return Train.from_file(ROOT / "models" / "default.toml")


@pytest.fixture(scope="module", params=SPEEDS, ids=lambda v: f"{v:g}m_s")
def measures(request, straight, train):
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    from coaster_exudyn.stability.ride import stationary_ride
    v = request.param
    opts = RealOptions(tangential=True)
    em = eigen_modes(straight, train, v, options=opts)
    ride = stationary_ride(straight, train, v, duration=DURATION)
    imps = pulses(("lateral", "vertical", "yaw", "roll"), ("car1", "car2", "car3"),
                  ride.s0 + v * T_PULSE)
    base = simulate(straight, train, ride=ride, duration=DURATION, progress=False, options=opts)
    pert = simulate(straight, train, ride=ride, duration=DURATION, progress=False, options=opts,
                    impulses=imps)
    fits = fit_channels(pert.t, a_rel_channels(pert, base), t_from=T_FIT, f_min=BAND[0],
                        f_max=BAND[1], speed=v)
    return v, em, fits


def test_least_damped_mode_agrees(measures):
    v, em, fits = measures
    eig = em.least_damped(*BAND)
    fit = fits.least_damped()
    # the bounds: sigma 5 %, frequency 2 %. Measured (fit against
    # eigen, car 3's roll mode seen in its lateral a_rel): 10 m/s -4.101 and
    # -4.059 1/s, 9.059 and 9.073 Hz; 20 m/s -3.815 and -3.779, 9.057 and
    # 9.076; 35 m/s -3.601 and -3.659, 9.071 and 9.078: sigma within 1.6 %,
    # f within 0.21 %. The next mode is 6 % away in sigma (car 1's roll,
    # 9.40 Hz), so a fit that picked it would fail the sigma bound
    assert fit.sigma == pytest.approx(eig.sigma, rel=0.05), (v, eig, fit)
    assert fit.frequency == pytest.approx(eig.frequency, rel=0.02), (v, eig, fit)
    assert eig.sigma < 0            # the straight ride is stable at these speeds


def test_least_damped_mode_is_a_lateral_car_mode(measures):
    v, em, _ = measures
    eig = em.least_damped(*BAND)
    parts = describe_shape(em.shapes[:, eig.index], em.coordinates, top=6)
    directions = {d for _, d, s in parts if s > 0.05}
    # the fit found it in a car's lateral a_rel; the shape must say the same:
    # lateral motion or yaw/roll of cars and bogies, not bounce or pitch
    assert directions & {"y", "yaw", "roll"}, parts
    assert math.isfinite(eig.frequency)
    # and the mode is in the fitted band, not at its edge
    assert BAND[0] * 1.5 < eig.frequency < BAND[1] / 1.5
    assert np.isfinite(eig.zeta) and 0 < eig.zeta < 1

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

from coaster_exudyn.stability.steady import check_measures, describe_shape

SPEEDS = (10.0, 20.0, 35.0)     # m/s
BAND = (2.0, 60.0)              # Hz: car and bogie modes; below 2 Hz there is none


@pytest.fixture(scope="module", params=SPEEDS, ids=lambda v: f"{v:g}m_s")
def measures(request, shipped_straight, train):
    from coaster_exudyn.real.builder import RealOptions
    v = request.param
    opts = RealOptions(tangential=True)
    # the check's defaults: pulses at 0.3 s, fit from 0.6 to 1.8 s
    check = check_measures(shipped_straight, train, v, options=opts, band=BAND)
    return v, check.modes, check


def test_least_damped_mode_agrees(measures):
    v, em, check = measures
    eig, fit = check.eigen, check.fit
    assert check.channel.endswith(".y")         # seen in a lateral a_rel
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

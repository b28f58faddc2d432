"""The start transient (GitHub issue 4, "start anywhere").

The paper's Figure 4 has a peak at t = 0 because its real system starts at
the ideal configuration, where the contact forces do not yet carry the
weight. Here each wheel's deflection is pre-set by the statics under the
moving train's d'Alembert loads and the initial accelerations come from the
ideal motion. On the first drop (s_z = 150 m, 0.8 g along the track, 17 m/s)
the real g-loads must then start on the rigid train's.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate


@pytest.fixture(scope="module")
def start(demo_track, train, demo_ride):
    # the session's ideal lap of the demo track (conftest), not a second one
    track, ride = demo_track, demo_ride
    t0 = float(np.interp(150.0, ride.s_z, ride.t))
    return simulate(track, train, ride=ride, t_start=t0, duration=0.3,
                    progress=False, options=RealOptions(tangential=False, front_axle_bogie_pitch=True))


def test_start_transient_is_small(start):
    r = start
    dev = np.abs(r.car_acc - r.car_acc_ideal)
    early = r.t < 0.05
    # measured 0.007 g with the relaxation settle, 0.006 g with the static one (0.78 g before the initial accelerations were set
    # from the ideal motion, 0.16 g in z before the d'Alembert settling);
    # 0.05 g is the resolution of ride g-load plots
    assert dev[early].max() < 0.05
    # premise: the prescribed ride accelerates strongly here (the drop; the
    # riders feel ~0 g along the track because gravity does the accelerating)
    assert np.gradient(r.v, r.t)[early].min() > 0.5 * 9.80665

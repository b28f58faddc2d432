"""The realistic demo circuit (tracks/demo.toml, issue 16) as a ride designer checks it.

The rigid (ideal) default train over one lap from the station: the lap
completes; the chassis lateral g stays within +-0.5 g except in the heartline
roll, where the file says the riders are sideways by design; every car's
running wheels carry load (the wheels' share of the d'Alembert loads along
the car's z axis is > 0) except where the file intends airtime or hang time.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.ideal import rigid_train_gloads
from coaster_exudyn.ideal.dynamics import GROUP_COLUMNS, tabulate

#: Elements where the file intends |lateral| > 0.5 g or vertical g <= 0.
LATERAL_EXCEPTIONS = ("heartline_roll",)
AIRTIME = ("drop_crest", "airtime_hill", "heartline_roll")


def _outside(track, s, names, margin):
    """Mask of stations s [m] farther than ``margin`` [m] from the named elements.

    The margin covers the train's length (~8 m for 3 cars): a car behind the
    front axle is still in an element the front axle has left.
    """
    ok = np.ones_like(s, dtype=bool)
    for nm in names:
        a, b = track.element_extents[nm]
        ok &= (s < a - margin) | (s > b + margin)
    return ok


def test_lap_completes(demo_ride):
    assert not demo_ride.stalled, demo_ride.message


def test_lateral_within_half_g(demo_track, train, demo_ride):
    t = demo_ride.t[::4]                       # 50 Hz is plenty for a 0.5 g bound
    _, acc = rigid_train_gloads((demo_track, train), demo_ride, t=t)
    s = np.mod(np.interp(t, demo_ride.t, demo_ride.s_z), demo_track.length)
    ok = _outside(demo_track, s, LATERAL_EXCEPTIONS, 12.0)
    lat = np.abs(acc[ok, :, 1]).max()
    # the design bound of the file (measured value in its header); the first
    # demo circuit, tracks/demo_strong_excitation.toml, exceeds it in its
    # turnaround and helix
    assert lat <= 0.5
    # and the exception is real: the riders are sideways in the roll
    assert np.abs(acc[~ok, :, 1]).max() > 0.5


def test_running_wheels_keep_load(demo_track, train, demo_ride):
    tab = tabulate(demo_track, train)
    s = np.mod(demo_ride.s_z, demo_track.length)
    cols = tab.loads(s)
    n = GROUP_COLUMNS
    load_z = np.stack([cols[:, n * g] * demo_ride.v**2 + cols[:, n * g + 1]
                       for g in range(tab.n_groups)], 1)          # [N] per group
    ok = _outside(demo_track, s, AIRTIME, 12.0)
    # > 0: the running wheels, not the upstops, carry every group (front axle
    # and each car) wherever no airtime is intended; at rest a car group
    # carries ~11 kN, so a design error shows as kN below zero
    assert load_z[ok].min() > 0.0

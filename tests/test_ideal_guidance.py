"""Guide-wheel squeeze of a car's rigid axle in curves (issue 10, item 5).

Known answers: on a flat circle the squeeze is gauge (1/cos(alpha) - 1)
with alpha the car's yaw against the track tangent at its central point
(the axle is not radial); the real system standing on that circle carries
exactly that squeeze on its guide wheels; the ideal ride counts the load's
rolling resistance.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.ideal.dynamics import GROUP_COLUMNS, tabulate
from coaster_exudyn.ideal.guidance import side_wheel_squeeze, squeeze_side_load
from coaster_exudyn.ideal.kinematics import solve_kinematics
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.tracks import Track

from conftest import constant_speed_ride, rail_kw


@pytest.mark.parametrize("radius", [15.0, 40.0])
def test_squeeze_is_the_chord_geometry_on_a_flat_circle(train, radius):
    track = Track.circle(radius, bank=0.0, **rail_kw(train))
    kin = solve_kinematics(track, train, np.array([30.0]))
    sq = side_wheel_squeeze(track, train, kin)[0]
    for c in range(train.n_cars):
        x_car = kin.body_rotation[0, 3 * (c + 1)][:, 0]
        t = track.frame(track.wrap(kin.s_c[0, c]))[:, 0]
        alpha = np.arccos(np.clip(x_car @ t, -1.0, 1.0))
        expected = train.rail.gauge * (1.0 / np.cos(alpha) - 1.0)
        # 2 % : the bogies' corrected stations s* are first-order
        # projections and the rail points sit 0.25 m below the kingpins;
        # measured 0.1 % for car 1 (2.820 against 2.823 mm at R 15 m)
        assert sq[c] == pytest.approx(expected, rel=2e-2)
    # the front car's chord: alpha = |front hitch| / (2 R), 2.8 mm at R 15 m
    assert sq[0] > 0.0


def test_straight_track_has_no_squeeze(train, straight):
    kin = solve_kinematics(straight, train, np.array([50.0, 100.0]))
    # 1e-12 m: rounding of the kinematics (a straight has no chord effect)
    assert np.abs(side_wheel_squeeze(straight, train, kin)).max() < 1e-12


def test_real_guide_wheels_carry_the_squeeze_standing_on_a_circle(train):
    radius = 15.0
    track = Track.circle(radius, bank=0.0, **rail_kw(train))
    r = simulate(track, train, ride=constant_speed_ride(30.0, 0.0), duration=0.3,
                 options=RealOptions(tangential=False), progress=False)
    kin = solve_kinematics(track, train, np.array([30.0]))
    sq = side_wheel_squeeze(track, train, kin)[0]
    side = train.wheel_types["side"]
    codes = train.wheel_table().type_code
    labels = r.wheel_labels
    fn = r.wheel_diag[-50:, :, contact_kernel.D_FN].mean(axis=0)
    for c in range(train.n_cars):
        sel = [i for i, lab in enumerate(labels) if lab[0] == c + 1 and codes[i] == 1]
        expected = 4.0 * side.k * (side.delta_0 + 0.5 * sq[c])
        # 10 %: measured +4.6 / +8.2 / +7.1 % for cars 1-3 (31.6, 19.3,
        # 21.5 kN). The real cars also push their hitches sideways (the
        # front axle's guide wheels carry 0.7-1.1 kN instead of their
        # 0.5 kN preload) and the running wheels' 2 mm deflection moves the
        # rail points, which the rigid ideal configuration does not see. A
        # model without the squeeze carries only the preload 4 k delta_0
        # = 2 kN per car
        assert fn[sel].sum() == pytest.approx(expected, rel=0.1), (c, fn[sel])


def test_ideal_ride_counts_the_squeeze_load(train):
    track = Track.circle(15.0, bank=0.0, **rail_kw(train))
    tab = tabulate(track, train, step=1.0)
    side = train.wheel_types["side"]
    kin = solve_kinematics(track, train, tab.s)
    expected = squeeze_side_load(side_wheel_squeeze(track, train, kin), side.k, side.delta_0)
    row = tab.loads(tab.s)
    for c in range(train.n_cars):
        # the load table column of car c (group c + 1, column 5) is the
        # squeeze load; the spline reproduces its knots to rounding
        np.testing.assert_allclose(row[:, GROUP_COLUMNS * (c + 1) + 5], expected[:, c], rtol=1e-9)
    assert expected[:, 0].min() > 10e3      # ~14 kN on R 15 m: a real load


def test_clearance_removes_the_squeeze_load():
    # a guide-wheel clearance of 2 mm takes a squeeze up to 4 mm without load
    assert squeeze_side_load(np.array([0.0, 2.8e-3, 4.0e-3]), 5e6, -2e-3) == pytest.approx(
        [0.0, 0.0, 0.0])
    # with a preload of 0.1 mm: 4 k (delta_0 + sq / 2) - 4 k delta_0 = 2 k sq
    assert squeeze_side_load(2.8e-3, 5e6, 1e-4) == pytest.approx(2 * 5e6 * 2.8e-3)

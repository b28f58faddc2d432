"""Known answers of the ideal ride's force laws (coaster_exudyn.ideal.ride_laws)."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.ideal import ride_laws as laws


def test_drag_is_half_rho_cda_v_squared_on_the_car():
    # 1/2 * 1.2 * 0.8 m^2 * (0.9 * 20 m/s)^2 on the car, times 0.9 on s_z;
    # same products in another order: rounding only
    f = laws.aerodynamic_drag(0.5 * 1.2, 0.8, 0.9, 20.0)
    assert f == pytest.approx(0.5 * 1.2 * 0.8 * (0.9 * 20.0) ** 2 * 0.9, rel=1e-14)
    assert laws.aerodynamic_drag(0.6, 0.8, 0.9, -20.0) == pytest.approx(-f, rel=1e-14)


def test_rolling_resistance_picks_the_coefficient_of_the_loaded_wheels():
    c_run, c_side, c_up = 0.012, 0.02, 0.03
    eps = laws.LOAD_EPS
    # 10 kN on the running wheels, 2 kN sideways, 500 N squeeze, 40 N preload;
    # the smoothing changes |x| by eps^2 / (2|x|) < 1e-4 N here
    f = laws.group_rolling_resistance(1e4, -2e3, 500.0, c_run, c_side, c_up, 40.0, eps)
    assert f == pytest.approx(c_run * 1e4 + c_side * (2e3 + 500.0) + 40.0, abs=1e-4)
    # the same load on the upstops (lz < 0) takes their coefficient
    f = laws.group_rolling_resistance(-1e4, 0.0, 0.0, c_run, 0.0, c_up, 0.0, eps)
    assert f == pytest.approx(c_up * 1e4, abs=1e-4)


def test_smooth_sign_and_drive_laws():
    assert laws.smooth_sign(3 * laws.SPEED_EPS, laws.SPEED_EPS) == pytest.approx(np.tanh(3.0))
    # lift pushes only when slower, brake only when faster, station both ways
    assert laws.drive_law(0, 2.0) == 1.0 and laws.drive_law(0, -2.0) == 0.0
    assert laws.drive_law(1, -2.0) == -1.0 and laws.drive_law(1, 2.0) == 0.0
    assert laws.drive_law(2, -0.5) == -laws.drive_law(2, 0.5) == -0.5
    # a body at a section end is half in; one ramp length inside, fully
    assert laws.section_presence(10.0, 10.0, 90.0, 0.5) == 0.5
    assert laws.section_presence(10.25, 10.0, 90.0, 0.5) == 1.0

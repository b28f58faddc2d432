"""Per-seat loads of the real train: recorded car rotation, seat arrays, save/load."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.results import RideResult
from coaster_exudyn.real.simulate import simulate


@pytest.fixture(scope="module")
def run(tmp_path_factory, demo_track, train, demo_ride):
    # the session's ideal lap of the demo track (conftest), not a second one
    track, ride = demo_track, demo_ride
    # the drop's pull-out into the turnaround bank ramp: pitch and roll rates
    t0 = float(np.interp(175.0, ride.s_z, ride.t))
    out = tmp_path_factory.mktemp("seats") / "run"
    r = simulate(track, train, ride=ride, t_start=t0, duration=0.4,
                 progress=False, out_dir=out,
                 options=RealOptions(tangential=False, front_axle_bogie_pitch=True))
    return r, train, out


def test_seat_arrays_named_and_shaped(run):
    r, train, _ = run
    assert r.seat_names == train.seat_names
    assert r.seat_acc.shape == r.seat_acc_ideal.shape == (len(r.t), 4 * train.n_cars, 3)
    assert r.car_omega.shape == r.car_alpha.shape == r.car_acc.shape


def test_recorded_rotation_follows_the_ideal_train(run):
    r, _, _ = run
    # the real cars ride on stiff contacts along the ideal path: their pitch
    # rate (~0.7 rad/s in the pull-out, premise below) matches the ideal one
    # within 2 % of it; a wrong frame (world instead of car axes) or sign
    # would be off by the full value
    pitch = r.car_omega_ideal[:, :, 1]
    assert np.abs(pitch).min() > 0.3
    np.testing.assert_allclose(r.car_omega, r.car_omega_ideal, atol=0.02 * np.abs(pitch).max())


def test_real_seats_match_ideal_seats_like_the_chassis(run):
    r, _, _ = run
    dev_car = np.abs(r.car_acc - r.car_acc_ideal).max()
    dev_seat = np.abs(r.seat_acc - r.seat_acc_ideal).max()
    # 0.05 g: the start-transient bound of test_real_start; the seats add the
    # real angular acceleration's vibration times <= 1 m of lever arm
    assert dev_car < 0.05
    assert dev_seat < 0.1
    # front and rear row differ by the pitch terms, in both trains alike
    front, rear = r.seat_acc_ideal[:, 0, 2], r.seat_acc_ideal[:, 2, 2]
    assert np.abs(front - rear).max() > 0.02


def test_saved_and_loaded_seat_arrays(run):
    r, _, out = run
    back = RideResult.load(out)
    assert back.seat_names == r.seat_names
    np.testing.assert_array_equal(back.seat_acc, r.seat_acc)
    loads = back.seat_loads()
    np.testing.assert_array_equal(loads.seat("car2.row1.left"), r.seat_acc[:, 4])
    np.testing.assert_allclose(loads.head_offset, [0.0, 0.0, 0.4], atol=1e-15)


def test_report_of_the_real_run(run):
    """The HTML report of a real run (figures and tables: tests/test_report.py)."""
    from test_report import CASE_FIGURES, CASE_TABLES, _parse

    from coaster_exudyn.app.report import write_report
    r, _, out = run
    p = _parse(write_report(out))
    assert CASE_FIGURES <= set(p.figures) and CASE_TABLES <= set(p.tables)
    assert "cases" not in p.tables
    # one rules row per finding: 12 seats x 16 rules (head rule included)
    assert p.tables["rules"] == 1 + len(r.seat_names) * 16

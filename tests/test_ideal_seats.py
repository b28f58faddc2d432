"""Per-seat felt loads of the ideal train: CM seat, steady banked curve by hand."""
import tomllib

import numpy as np
import pytest

from coaster_exudyn import G0
from coaster_exudyn.ideal import rigid_train_gloads, seat_gloads, simulate_ride, solve_kinematics
from coaster_exudyn.ideal.gloads import seat_felt_gloads
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

from conftest import ROOT, track_from_file



def _coast(track, train, s0, v0, t_end):
    return simulate_ride(track, train, s_start=s0, v_start=v0, t_end=t_end, drives=False,
                         drag=False, rolling_resistance=False)


def _train_with_seat_at_cm():
    data = tomllib.loads((ROOT / "models" / "default.toml").read_text())
    com = data["car"]["com"]
    data["car"]["seats"].update(rows_x=[com[0]], seats_y=[com[1]], seat_names=["cm"],
                                heart_z=com[2])
    data["car"]["rider_count"] = 0
    data["car"]["chassis_mass"] = 900.0     # same loaded mass as 600 kg + 4 riders
    return Train.from_dict(data, "seat at the CM")


def test_seat_at_cm_reproduces_chassis_loads():
    train = _train_with_seat_at_cm()
    track = track_from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, train, s_start=150.0, v_start=10.0, t_end=6.0)
    t, car = rigid_train_gloads((track, train), ride)
    seats = seat_gloads((track, train), ride)
    assert seats.names == ["car1.row1.cm", "car2.row1.cm", "car3.row1.cm"]
    # r = 0: the rotational terms vanish identically; only rounding differs
    np.testing.assert_allclose(seats.acc, car, atol=1e-12)
    # the ride passes the drop's pull-out: the check is not of a trivial 1 g
    assert np.ptp(car[:, :, 2]) > 1.0


def test_banked_circle_seat_offsets_by_hand():
    """Steady left turn, R = 30 m, 20 deg bank, 12 m/s: the whole train turns
    rigidly about the circle's vertical axis at Omega = v / R, so every body
    point has a = Omega^2 rho towards the axis, rho its horizontal distance
    from it, and feels R_c^T (a + g0 e_z) / g0."""
    train = Train.from_file(ROOT / "models" / "default.toml")
    R, v, bank = 30.0, 12.0, np.radians(20.0)
    track = Track.circle(R, bank=bank)
    ride = _coast(track, train, 0.0, v, 2.0)
    seats = seat_gloads((track, train), ride)
    kin = solve_kinematics(track, train, np.mod(ride.s_z, track.length))
    centre = np.array([0.0, R, 0.0])
    omega = v / R
    pts = train.seat_points() - train.car.com                      # (ns, 3) car axes
    world = kin.car_com[:, :, None, :] + np.einsum("ncij,sj->ncsi", kin.car_rotation, pts)
    to_axis = centre - world
    to_axis[..., 2] = 0.0
    expected = np.einsum("ncji,ncsj->ncsi", kin.car_rotation,
                         omega ** 2 * to_axis + np.array([0.0, 0.0, G0])) / G0
    got = seats.acc.reshape(expected.shape)
    # exact rigid rotation; what remains is the spline track's curvature and the
    # constant speed (both ~1e-9 relative) and the kinematics' 1e-10 m residual
    np.testing.assert_allclose(got, expected, atol=1e-6)
    # the left seats (+y, towards the centre, lower on the bank) feel less
    # lateral and vertical load than the right ones: -Omega^2 d cos(bank)^2 / g0 in y
    left, right = got[..., 0, :], got[..., 1, :]
    d = 0.56                                                        # seat spacing [m]
    np.testing.assert_allclose(left[..., 1] - right[..., 1],
                               -omega ** 2 * d * np.cos(bank) ** 2 / G0, rtol=2e-2)
    # rtol 2 %: the cars are yawed ~2 deg against the radius (chord of the curve)


def test_seat_formula_terms():
    """alpha x r and omega x (omega x r) with one car, hand values."""
    f = np.zeros((1, 1, 3))
    w = np.array([[[0.0, 0.0, 2.0]]])           # yaw 2 rad/s
    al = np.array([[[3.0, 0.0, 0.0]]])          # roll acceleration 3 rad/s^2
    r = np.array([[0.0, 0.5, 1.0]])
    got = seat_felt_gloads(f, w, al, r)[0, 0, 0] * G0
    # alpha x r = (0, -3, 1.5); omega x (omega x r) = -4 (0, 0.5, 0) = (0, -2, 0)
    np.testing.assert_allclose(got, [0.0, -5.0, 1.5], atol=1e-12)


def test_head_sideways_is_roll_acceleration_times_head_height(train):
    track = track_from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, train, s_start=150.0, v_start=10.0, t_end=3.0)
    seats = seat_gloads((track, train), ride)
    h = train.car.seats.head_height
    expected = -seats.car_alpha[:, seats.car_of_seat, 0] * h / G0
    np.testing.assert_allclose(seats.head_sideways(), expected, atol=1e-15)
    with pytest.raises(KeyError, match="car1.row1.left"):
        seats.seat("car9.row1.left")

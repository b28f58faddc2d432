"""Seats in the train file: layout, names, and errors naming file and key."""
import tomllib

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.train import Train

from conftest import ROOT

MODELS = ROOT / "models"


def _data():
    return tomllib.loads((MODELS / "default.toml").read_text())


def test_default_seats_layout_and_names():
    train = Train.from_file(MODELS / "default.toml")
    seats = train.car.seats
    assert seats.n_seats == train.car.rider_count == 4
    assert train.seat_names[:4] == ["car1.row1.left", "car1.row1.right",
                                    "car1.row2.left", "car1.row2.right"]
    assert len(train.seat_names) == 4 * train.n_cars
    # row-major order, front row first, left (+y) before right
    np.testing.assert_array_equal(train.seat_points()[1], [1.30, -0.28, 0.90])
    np.testing.assert_allclose(seats.head_offset, [0.0, 0.0, 0.40], atol=1e-15)


def test_recline_tilts_the_head_backwards():
    data = _data()
    data["car"]["seats"]["recline_deg"] = 30.0
    seats = Train.from_dict(data, "recline").car.seats
    R = seats.seat_rotation
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    # head 0.4 m along the seat z axis tilted 30 deg back: x = -0.2 m
    np.testing.assert_allclose(seats.head_offset, [-0.2, 0.0, 0.4 * np.cos(np.radians(30))],
                               atol=1e-12)


def test_no_seats_gives_one_cm_seat_per_car():
    data = _data()
    del data["car"]["seats"]
    train = Train.from_dict(data, "no seats")
    assert train.car.seats is None
    assert train.seat_names == ["car1.cm", "car2.cm", "car3.cm"]
    np.testing.assert_array_equal(train.seat_points(), [train.car.com])


@pytest.mark.parametrize("key, value, where", [
    ("rows_x", [2.30, 0.40], "car.seats.rows_x[0]"),         # ahead of the front hitch
    ("seats_y", [0.28, -0.75], "car.seats.seats_y[1]"),      # beyond the 0.7 m half width
    ("heart_z", 0.1, "car.seats.heart_z"),                   # below the kingpin plane
    ("head_height", 0.9, "car.seats.head_height"),           # head above the 1.6 m roof
    ("rows_x", [0.40, 1.30], "car.seats.rows_x"),            # rear row first
    ("seat_names", ["left", "left"], "car.seats.seat_names"),
    ("box_max", [2.15, 0.70, 0.20], "car.seats.box_max"),
    ("recline_deg", 75.0, "car.seats.recline_deg"),
    ("row_x", [1.0], "car.seats.row_x"),                     # unknown key
])
def test_bad_seat_names_file_and_key(key, value, where):
    data = _data()
    data["car"]["seats"][key] = value
    with pytest.raises(InputError) as info:
        Train.from_dict(data, "models/bad.toml")
    assert info.value.where == where
    assert info.value.source == "models/bad.toml"


def test_rider_count_must_match_seats_or_be_zero():
    data = _data()
    data["car"]["rider_count"] = 3
    with pytest.raises(InputError) as info:
        Train.from_dict(data, "models/bad.toml")
    assert info.value.where == "car.rider_count"
    data["car"]["rider_count"] = 0
    assert Train.from_dict(data, "empty cars").car.seats.n_seats == 4

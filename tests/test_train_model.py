"""Train model files: loading, validation errors, derived arrays."""

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.train import Train

from conftest import MODEL_FILES, ROOT, file_id

MODELS = ROOT / "models"


@pytest.mark.parametrize("path", MODEL_FILES, ids=file_id)
def test_registered_models_load(path):
    import tomllib
    train = Train.from_file(path)
    # name and car count as the file states them (each file is its own registry entry)
    declared = tomllib.loads(path.read_text())["train"]
    assert train.name == declared["name"] == path.stem
    n_cars = train.n_cars
    assert n_cars == declared["n_cars"]
    assert len(train.wheel_table()) == 6 * train.n_bogies
    assert len(train.wheel_labels) == 6 * train.n_bogies
    assert len(train.body_names()) == 3 * (n_cars + 1)


def test_total_mass_is_sum_of_parts():
    train = Train.from_file(MODELS / "default.toml")
    wheels = train.wheel_table().mass.sum()
    bogie_frames = (train.n_cars + 1) * sum(b.mass for b in train.bogie_types.values())
    expected = train.front_axle.mass + train.n_cars * (600.0 + 4 * 75.0) + bogie_frames + wheels
    # exact sum of the same floats in another order: only rounding differs
    assert train.total_mass == pytest.approx(expected, rel=1e-12)


def test_wheel_centres_at_rolling_distance_from_rail_axis():
    """Nominal configuration: |wheel centre - rail axis| = R_w + R_rail (no penetration)."""
    train = Train.from_file(MODELS / "default.toml")
    wt = train.wheel_table()
    # kingpin + rail_point is the rail axis point in car axes; wheel centre in car
    # axes = kingpin + centre (bogie axes aligned with the car nominally)
    radial = wt.center[:, 1:] - wt.rail_point[:, 1:]
    dist = np.linalg.norm(radial, axis=1)
    # the file stores 4 decimals of mm-level values: exact to float rounding
    np.testing.assert_allclose(dist, wt.radius + train.rail.rail_radius, atol=1e-12)
    for code, axis_index in ((0, 1), (1, 2), (2, 1)):
        sel = wt.type_code == code
        np.testing.assert_allclose(np.abs(wt.axis[sel, axis_index]), 1.0, atol=0)


def _write_variant(tmp_path, old, new):
    text = (MODELS / "default.toml").read_text()
    assert old in text, old
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_unknown_key_names_file_and_key(tmp_path):
    path = _write_variant(tmp_path, "chassis_mass = 600.0", "chassis_mass = 600.0\nchasis_colour = 3.0")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "car.chasis_colour"
    assert err.value.source == str(path)
    assert "bad.toml" in str(err.value)


def test_negative_mass_names_key_and_range(tmp_path):
    path = _write_variant(tmp_path, "chassis_mass = 600.0", "chassis_mass = -600.0")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "car.chassis_mass"
    assert "out of range" in str(err.value)


def test_misplaced_wheel_is_rejected(tmp_path):
    path = _write_variant(tmp_path, "center = [0.22, 0.0, -0.1196]", "center = [0.22, 0.0, -0.1296]")
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "bogie_types.left.wheels[0].center"


def test_check_track_compares_rail_geometry():
    train = Train.from_file(MODELS / "default.toml")

    class _Rails:
        gauge = train.rail.gauge + 0.0005
        rail_radius = train.rail.rail_radius
        rail_offset = train.rail.rail_offset

    train.check_track(_Rails())  # 0.5 mm is inside the 1 mm tolerance
    _Rails.gauge = train.rail.gauge + 0.002
    with pytest.raises(InputError) as err:
        train.check_track(_Rails())
    assert err.value.where == "rail.gauge"


def test_train_pickles_for_worker_processes():
    """Exudyn models cannot be pickled, so workers rebuild them from a pickled Train."""
    import pickle

    train = Train.from_file(MODELS / "long.toml")
    clone = pickle.loads(pickle.dumps(train))
    assert clone.total_mass == train.total_mass
    np.testing.assert_array_equal(clone.wheel_table().center, train.wheel_table().center)

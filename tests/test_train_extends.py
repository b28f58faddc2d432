"""A train file that ``extends`` another: deep merge, errors naming the file
that holds the key, cycles and missing bases."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coaster_exudyn.errors import InputError, read_toml
from coaster_exudyn.schema import read_extending
from coaster_exudyn.train import Train

from conftest import ROOT

MODELS = ROOT / "models"


def _fields(obj, where="train"):
    """Every leaf of a dataclass tree as (dotted path, value), in field order."""
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            yield from _fields(getattr(obj, f.name), f"{where}.{f.name}")
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _fields(v, f"{where}.{k}")
    elif isinstance(obj, (tuple, list)):
        for i, v in enumerate(obj):
            yield from _fields(v, f"{where}[{i}]")
    else:
        yield where, obj


def assert_same_train(a: Train, b: Train):
    """Field by field equal, arrays bit for bit (the same floats of one file)."""
    fa, fb = list(_fields(a)), list(_fields(b))
    assert [k for k, _ in fa] == [k for k, _ in fb]
    for (key, x), (_, y) in zip(fa, fb):
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), key
        else:
            assert x == y, key


def _write(path, text):
    path.write_text(text)
    return path


def test_long_train_is_the_default_train_with_its_two_differences():
    """models/long.toml holds only name and n_cars; every other value is the
    default train's, exactly as the full copy it replaced gave them."""
    data = read_toml(MODELS / "default.toml")
    data["train"].update(name="long", n_cars=6)
    long = Train.from_file(MODELS / "long.toml")
    assert (long.name, long.n_cars) == ("long", 6)
    assert_same_train(long, Train.from_dict(data, MODELS / "long.toml"))
    assert long.source == str(MODELS / "long.toml")


def test_tables_merge_key_by_key_and_arrays_replace(tmp_path):
    base = read_toml(MODELS / "default.toml")
    path = _write(tmp_path / "stiff.toml", f"""
extends = "{MODELS / 'default.toml'}"
[train]
name = "stiff"
[wheel_types.running]
k = 4.0e7
""")
    train = Train.from_file(path)
    running = train.wheel_types["running"]
    assert running.k == 4.0e7
    # the rest of the running table and of [train] come from the base
    assert running.c == base["wheel_types"]["running"]["c"]
    assert running.radius == base["wheel_types"]["running"]["radius"]
    assert train.n_cars == base["train"]["n_cars"]
    # an array of tables replaces the base's whole array (no element-wise merge)
    merged, _ = read_extending(_write(tmp_path / "one.toml", f"""
extends = "{MODELS / 'default.toml'}"
[[bogie_types.left.wheels]]
type = "running"
position = "front"
center = [0.22, 0.0, -0.1196]
axis = [0.0, 1.0, 0.0]
"""))
    assert len(merged["bogie_types"]["left"]["wheels"]) == 1
    assert merged["bogie_types"]["left"]["mass"] == base["bogie_types"]["left"]["mass"]


def test_errors_name_the_file_that_holds_the_key(tmp_path):
    default = MODELS / "default.toml"
    # a bad value of the variant: the variant is named
    path = _write(tmp_path / "v.toml", f'extends = "{default}"\n[car]\nchassis_mass = -1.0\n')
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert (err.value.source, err.value.where) == (str(path), "car.chassis_mass")
    # an unknown key of the variant
    path = _write(tmp_path / "v.toml", f'extends = "{default}"\n[car]\nchasis_mass = 1.0\n')
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert (err.value.source, err.value.where) == (str(path), "car.chasis_mass")
    # a wider gauge in the variant moves the rails away from the kingpins the
    # base file gives: the error is at the base's key, in the base file
    path = _write(tmp_path / "v.toml", f'extends = "{default}"\n[rail]\ngauge = 1.2\n')
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "front_axle.kingpins[0]"
    assert err.value.source == str(default)


def test_a_chain_of_bases_and_a_relative_path(tmp_path):
    (tmp_path / "sub").mkdir()
    _write(tmp_path / "sub" / "base.toml", (MODELS / "default.toml").read_text())
    _write(tmp_path / "sub" / "mid.toml", 'extends = "base.toml"\n[train]\nn_cars = 4\n')
    top = _write(tmp_path / "top.toml", 'extends = "sub/mid.toml"\n[train]\nname = "top"\n')
    train = Train.from_file(top)
    assert (train.name, train.n_cars) == ("top", 4)


def test_an_extends_cycle_is_an_input_error(tmp_path):
    _write(tmp_path / "a.toml", 'extends = "b.toml"\n[train]\nname = "a"\n')
    _write(tmp_path / "b.toml", 'extends = "a.toml"\n[train]\nname = "b"\n')
    with pytest.raises(InputError) as err:
        Train.from_file(tmp_path / "a.toml")
    assert err.value.where == "extends" and "cycle" in str(err.value)
    assert err.value.source == str(tmp_path / "b.toml")   # the file whose extends closes it
    _write(tmp_path / "self.toml", 'extends = "self.toml"\n')
    with pytest.raises(InputError, match="cycle"):
        Train.from_file(tmp_path / "self.toml")


def test_a_missing_or_malformed_base_is_an_input_error(tmp_path):
    path = _write(tmp_path / "v.toml", 'extends = "nowhere.toml"\n')
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert (err.value.source, err.value.where) == (str(path), "extends")
    assert "no such file" in str(err.value)
    path = _write(tmp_path / "v.toml", 'extends = 3\n')
    with pytest.raises(InputError) as err:
        Train.from_file(path)
    assert err.value.where == "extends"


def test_overrides_apply_to_the_merged_file():
    """A study override of a key the variant inherits (load_train's path)."""
    train = Train.from_file(MODELS / "long.toml", {"wheel_types.*.mu0": 0.31})
    assert all(w.polach.mu0 == 0.31 for w in train.wheel_types.values())
    assert train.n_cars == 6

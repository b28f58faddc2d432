"""The one track-file reader: a study's overridden table and the file take the
same path; rail defaults come from knots.DEFAULT_RAILS; drives and impulses
are read by schema.Reader (file, key, range and unit in every error)."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.app.inputs import load_track
from coaster_exudyn.errors import InputError
from coaster_exudyn.excitation.impulse import Impulse
from coaster_exudyn.tracks import DEFAULT_RAILS, Track

TRACK = """
name = "runway"
[[elements]]
type = "straight"
length = 10.0
[[elements]]
type = "curve"
name = "bend"
radius = 20.0
angle_deg = 90.0
bank_deg = 20.0
transition = 8.0
"""


def _write(tmp_path, text, name="t.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_an_overridden_table_builds_the_track_of_the_edited_file(tmp_path):
    """load_track's overrides and Track.from_file read through the same reader:
    the knots agree bit for bit with those of the file edited by hand."""
    by_override = load_track(_write(tmp_path, TRACK), {"elements.1.radius": 25.0,
                                                       "gauge": 1.2})
    edited = Track.from_file(_write(tmp_path, "gauge = 1.2\n" + TRACK.replace(
        "radius = 20.0", "radius = 25.0"), "edited.toml"))
    for key in ("r", "r1", "r2", "n", "n1", "w", "w1"):
        assert np.array_equal(getattr(by_override.knots, key), getattr(edited.knots, key)), key
    assert (by_override.gauge, by_override.element_extents) == (1.2, edited.element_extents)


def test_an_overridden_key_is_checked_by_the_reader(tmp_path):
    with pytest.raises(InputError) as err:
        load_track(_write(tmp_path, TRACK), {"elements.1.colour": 3})
    assert err.value.where == "elements[1].colour" and "unknown key" in str(err.value)


def test_rails_not_in_the_file_are_the_default_rails(tmp_path):
    track = Track.from_file(_write(tmp_path, TRACK))
    assert {k: getattr(track, k) for k in DEFAULT_RAILS} == DEFAULT_RAILS


@pytest.mark.parametrize("extra, where, match", [
    ('[[drive]]\nkind = "lift"\nelement = "bend"\ns_start = 1.0\nspeed = 1.0\nforce = 1.0\n',
     "drive[0].element", "not both"),
    ('[[drive]]\nkind = "lift"\ns_start = 1.0\ns_end = 5.0\nspeed = -1.0\nforce = 1.0\n',
     "drive[0].speed", r"\[0, inf\) \[m/s\]"),
    ('[[drive]]\nkind = "lift"\ns_start = 1.0\ns_end = 5.0\nforce = 1.0\n',
     "drive[0].speed", "missing key"),
    ('step = 5.0\n', "step", r"\[0.001, 1\] \[m\]"),
    ('closed = "yes"\n', "closed", "true or false"),
])
def test_bad_track_file_keys_name_file_key_and_range(tmp_path, extra, where, match):
    # top-level keys go before the first table, [[drive]] tables after the elements
    path = _write(tmp_path, TRACK + extra if extra.startswith("[[") else extra + TRACK)
    with pytest.raises(InputError, match=match) as err:
        Track.from_file(path)
    assert (err.value.source, err.value.where) == (str(path), where)


IMPULSE = {"body": "car1", "s_position": 30.0, "duration": 0.05, "force": [0.0, 1.0, 0.0]}


@pytest.mark.parametrize("change, where, match", [
    ({"colour": 1}, "colour", "unknown key"),
    ({"duration": None}, "duration", "missing key"),
    ({"duration": 0.0}, "duration", r"\(0, inf\) \[s\]"),
    ({"force": [1.0, 2.0]}, "force", r"shape \(3,\)"),
    ({"body": "car1.bogie_middle"}, "body", "bogie_left"),
    ({"torque": [0.0, 0.0, 1.0]}, "force", "exactly one"),
])
def test_bad_impulse_table_names_file_and_key(change, where, match):
    table = {**IMPULSE, **change}
    table = {k: v for k, v in table.items() if v is not None}
    with pytest.raises(InputError, match=match) as err:
        Impulse.from_dict(table, source="s.toml", where="excitation.impulses[2]")
    assert (err.value.source, err.value.where) == ("s.toml", f"excitation.impulses[2].{where}")


def test_impulse_table_read_as_the_constructor_builds_it():
    assert Impulse.from_dict({**IMPULSE, "name": "push"}) == Impulse(
        "car1", 30.0, 0.05, force=(0.0, 1.0, 0.0), name="push")

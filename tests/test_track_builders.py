"""Track builders return knots and metadata; Track.from_* constructs once."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.tracks import Knots, Track, layout, quadrature

ROOT = Path(__file__).resolve().parents[1]
ELS = [{"type": "straight", "length": 30.0, "name": "a"},
       {"type": "curve", "radius": 25.0, "angle_deg": 90.0, "name": "b"},
       {"type": "straight", "length": 20.0, "name": "c"}]


def test_builder_returns_knots_and_the_track_arguments():
    knots, meta = layout.build_knots(ELS, gauge=1.1, rail_offset=0.0, rail_radius=0.0254,
                                       drives=[{"kind": "lift", "element": "c", "speed": 2.0,
                                                "force": 5e4}])
    assert isinstance(knots, Knots)
    track = Track(knots, **meta)
    # the same track as the named constructor, array for array
    ref = Track.from_elements(ELS, drives=[{"kind": "lift", "element": "c", "speed": 2.0,
                                            "force": 5e4}])
    assert np.array_equal(track.knots.r, ref.knots.r)
    assert track.element_extents == ref.element_extents
    assert [d.s_start for d in track.drives] == [d.s_start for d in ref.drives]


def test_drives_are_checked_at_construction():
    knots, meta = layout.build_knots(ELS, gauge=1.1, rail_offset=0.0, rail_radius=0.0254)
    from coaster_exudyn.tracks import DriveSection
    with pytest.raises(InputError):
        Track(knots, **{**meta, "drives": [DriveSection("lift", 0.0, 1e4, 2.0, 5e4, "x")]})


def test_element_at_is_half_open_and_wraps():
    tr = Track.from_elements(ELS)
    a, b = tr.element_extents["b"]
    assert tr.element_at(a) == "b" and tr.element_at(b) == "c"
    assert tr.element_at(tr.length + 1.0) == ""           # open track: beyond the end
    demo = Track.from_file(ROOT / "tracks" / "demo.toml")
    s0 = next(iter(demo.element_extents.values()))[0]
    assert demo.element_at(s0 + demo.length) == demo.element_at(s0)   # closed: wraps


def test_element_index_one_rule_for_overlaps_ends_and_wrapping():
    from coaster_exudyn.tracks.track import element_index
    # NoLimits 2 regions may overlap: "late" starts inside "early"
    ext = {"late": (5.0, 20.0), "early": (0.0, 10.0), "tail": (20.0, 30.0)}
    s = [-1.0, 0.0, 7.0, 10.0, 20.0, 30.0, 30.0 + 1e-12, 31.0]
    # 7 m lies in both: the one that starts first; 30 m is the end of the
    # last element (an open track's end point) and belongs to it
    assert element_index(s, ext).tolist() == [-1, 1, 1, 0, 2, 2, 2, -1]
    # a closed track of length 30 m: 31 m is 1 m on the next lap
    assert element_index([31.0, 30.0], ext, length=30.0).tolist() == [1, 1]
    tr = Track.from_elements(ELS)
    names = tr.element_names([0.0, tr.length, tr.length + 1.0])
    assert names[0] == "a" and names[1] == list(tr.element_extents)[-1] and names[2] == ""


def test_gauss_legendre_is_exact_to_degree_11():
    # 6 points integrate x^11 exactly; the tolerance is rounding of ~10 terms
    x = quadrature.points_in(np.array([0.0, 1.0]), np.array([1.0, 2.0]))
    _, w = quadrature.gauss_legendre()
    integrals = np.sum(w * x ** 11, axis=1) * np.array([1.0, 2.0]) / 2
    np.testing.assert_allclose(integrals, [1 / 12, (3.0 ** 12 - 1) / 12], rtol=1e-14)

"""Figures a ride engineer reads (issue 25): element names on the s and t
axes, wheel forces by wheel group, a readable 3D vertical scale, the
figure sets of ``--figures`` and figures drawn again from saved arrays."""
from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from coaster_exudyn.app.figures import FIGURES, SUMMARY_FIGURES, figure_names
from coaster_exudyn.errors import InputError
from coaster_exudyn.plotting.elements import element_runs, label_elements
from coaster_exudyn.plotting.real_plots import wheel_groups
from coaster_exudyn.plotting.track_plots import vertical_exaggeration

EXTENTS = {"station": (0.0, 20.0), "drop": (20.0, 50.0), "loop": (50.0, 100.0)}


def test_element_runs_on_a_station_axis_tile_it():
    s = np.linspace(0.0, 99.0, 100)
    runs = element_runs(s, s, EXTENTS)
    assert [n for n, _, _ in runs] == ["station", "drop", "loop"]
    # each span ends where the next starts: no gap, no overlap
    assert [(a, b) for _, a, b in runs] == [(0.0, 20.0), (20.0, 50.0), (50.0, 99.0)]


def test_element_runs_on_a_time_axis_follow_the_ride_over_two_laps():
    # a closed 100 m track ridden twice at 10 m/s: every element is named
    # twice, at the times the station is in it
    t = np.arange(0.0, 20.0, 0.1)
    runs = element_runs(t, 10.0 * t, EXTENTS, period=100.0)
    assert [n for n, _, _ in runs] == ["station", "drop", "loop"] * 2
    assert runs[1][1] == pytest.approx(2.0) and runs[4][1] == pytest.approx(12.0)


def test_element_runs_skip_stations_outside_every_element():
    s = np.linspace(-10.0, 30.0, 41)
    assert [n for n, _, _ in element_runs(s, s, EXTENTS)] == ["station", "drop"]
    assert element_runs(s, s, {}) == []


def test_label_elements_names_the_elements_on_the_top_axis():
    fig = Figure()
    ax = fig.subplots()
    s = np.linspace(0.0, 99.0, 100)
    ax.plot(s, s)
    label_elements(ax, s, s, EXTENTS)
    fig.canvas.draw()   # a constrained layout needs the tick labels laid out
    tops = [c for c in ax.child_axes]
    assert len(tops) == 1
    assert [t.get_text() for t in tops[0].get_xticklabels()] == ["station", "drop", "loop"]


def test_wheel_groups_give_one_panel_per_wheel_type_and_body():
    labels = [(b, side, w, pos) for b in (0, 1) for side in ("left", "right")
              for w in ("running", "side", "upstop") for pos in ("front", "rear")]
    groups = wheel_groups(labels)
    assert sorted(groups) == [(w, b) for w in ("running", "side", "upstop") for b in (0, 1)]
    # a group holds its four wheels (two sides, front and rear), by column
    g = groups[("side", 1)]
    assert len(g) == 4 and {(s, p) for _, s, p in g} == {
        (s, p) for s in ("left", "right") for p in ("front", "rear")}
    assert all(labels[i][:3] == (1, s, "side") for i, s, _ in g)


def test_vertical_exaggeration_makes_a_flat_layout_readable():
    # the demo lap: about 500 m x 60 m x 47 m; at true scale z is a tenth of x
    k = vertical_exaggeration((500.0, 60.0, 47.0))
    assert k == 3.0 and 47.0 * k >= 0.25 * 500.0
    assert vertical_exaggeration((100.0, 80.0, 50.0)) == 1.0   # tall enough already


def test_figure_sets():
    own = ("g_loads", "envelope")
    assert figure_names("none", own) == ()
    assert figure_names("summary", own) == own and figure_names(None, own) == own
    assert figure_names("all", own) == FIGURES
    assert figure_names("wheel_forces, track", own) == ("wheel_forces", "track")
    assert figure_names(("track",), own) == ("track",) and figure_names((), own) == ()
    assert set(SUMMARY_FIGURES) <= set(FIGURES)
    with pytest.raises(InputError) as err:
        figure_names("wheel_force", own)
    assert err.value.where == "--figures" and "wheel_force" in str(err.value)


def test_the_restraint_diagram_names_area_1():
    """Area 1 is every point outside the areas drawn (the limits table); the
    diagram left it unnamed, so a whole trace sat in unlabelled space (the
    README walk)."""
    from types import SimpleNamespace

    import numpy as np

    from coaster_exudyn.analysis.assessment import AssessmentLimits, default_limits_path
    from coaster_exudyn.plotting.seat_plots import restraint_figure
    L = AssessmentLimits.from_file(default_limits_path())
    a = SimpleNamespace(limits=L, names=["car1.row1.left"],
                        acc_restraint=np.zeros((10, 1, 3)) + [0.0, 0.0, 3.0])
    texts = [t.get_text() for t in restraint_figure(a, ["car1.row1.left"]).axes[0].texts]
    assert any(t.startswith("area 1") for t in texts)
    assert {f"area {area.name}" for area in L.restraint_areas} <= set(texts)


def test_the_findings_maps_window_is_a_line_that_breaks_where_the_track_wraps(demo_track):
    """The real-run window on the elevation is drawn as lines (the legend
    showed a dot for it: the README walk), split where a closed track's
    station wraps (no line across the whole lap)."""
    from coaster_exudyn.plotting.seat_plots import findings_map_figure
    L = demo_track.length
    ax = findings_map_figure(demo_track, [], [(L - 20.0, L + 30.0)]).axes[1]
    pieces = [ln for ln in ax.get_lines() if ln.get_color() == "C0"]
    assert len(pieces) == 2 and all(ln.get_linestyle() == "-" for ln in pieces)
    assert all(max(ln.get_xdata()) - min(ln.get_xdata()) <= 30.0 + 1e-9 for ln in pieces)
    assert [ln.get_label() for ln in pieces][0] == "real-run window"

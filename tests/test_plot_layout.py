"""Fixed figure layouts (``plotting.layout``): the titles and element names
placed without a layout engine stay inside the figure and clear of each
other, whatever the length of the element names; a figure file appears
whole or not at all."""
from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from coaster_exudyn.plotting import layout
from coaster_exudyn.plotting.elements import RideClock


@pytest.mark.parametrize("name_length", [5, 14, 40])
def test_title_and_element_names_inside_the_figure(name_length):
    # a panel as the per-case figures build it: a title, the element names on
    # top (eight: upright), fixed margins from top_margin
    from matplotlib.figure import Figure
    t = np.linspace(0.0, 10.0, 501)
    names = [f"e{k}_".ljust(name_length, "x") for k in range(8)]
    extents = {n: (10.0 * k, 10.0 * (k + 1)) for k, n in enumerate(names)}
    fig = Figure(figsize=(11, 4.5))
    ax = fig.subplots()
    ax.plot(t, np.sin(t))
    ax.set_title("car 1: chassis g-loads", y=1.0)
    named = RideClock(t, 8.0 * t, extents).label([ax])
    layout.fixed_layout(fig, top=layout.top_margin(named, titled=True, suptitle=False))
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    title = ax.title.get_window_extent(r)
    top_axis = ax.child_axes[0].xaxis.get_tightbbox(r)      # names and "track element"
    assert title.y1 <= fig.bbox.y1 + 0.5, (title, fig.bbox)  # half a pixel: round-off
    assert title.y0 >= top_axis.y1 - 0.5, (title, top_axis)  # above the names, not on them


def test_a_figure_cut_short_leaves_no_file(tmp_path):
    path = tmp_path / "f.png"
    with pytest.raises(KeyboardInterrupt):
        with layout.written_whole(path) as tmp:
            tmp.write_bytes(b"half a figure")
            raise KeyboardInterrupt
    assert not path.exists() and not list(tmp_path.iterdir())
    with layout.files_written() as done:
        with layout.written_whole(path) as tmp:
            tmp.write_bytes(b"whole")
    assert path.read_bytes() == b"whole" and done == [path]

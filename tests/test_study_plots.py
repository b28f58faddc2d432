"""Study figures: units of the parameters on the x axes, plain y tick values,
file names as docs/studies.md states them."""
from __future__ import annotations

import pytest

from coaster_exudyn.app.results import StudyResult
from coaster_exudyn.app.study import parameter_unit
from coaster_exudyn.plotting.study_plots import (figure_name, parameter_figure,
                                                 plot_metrics_vs_parameters)

from conftest import ROOT


@pytest.mark.parametrize("key, unit", [
    ("ride.v_start", "[m/s]"),
    ("window.duration", "[s]"),
    ("window.s_from", "[m]"),
    ("train.wheel_types.*.mu0", "[-]"),
    ("train.wheel_types.running.kS", "[-]"),          # Range unit "[-] and kS <= kA"
    ("train.wheel_types.side.radius", "[m]"),
    ("train.wheel_types.*.k", "[N/m^n]"),
    ("train.wheel_types.*.rolling_offset", "[m]"),
    ("track.elements.3.radius", "[m]"),
    ("train.car.chassis_mass", "[kg]"),
    ("train.car.front_hitch.0", "[m]"),               # one entry of a vector
    ("train.car.inertia.0.0", "[kg m^2]"),
    ("train.car.rider_count", ""),                    # no Range table: the bare key
    ("excitation.irregularity.seed", ""),
])
def test_parameter_unit_from_the_ranges(key, unit):
    assert parameter_unit(key) == unit


def _result():
    params = ["train.wheel_types.*.mu0", "train.car.rider_count"]
    rows = [{"case": i, "key": f"k{i}", "contact": "tangential", "status": "done", "error": "",
             "train.wheel_types.*.mu0": mu, "train.car.rider_count": 4,
             "max_gz_car1_g": 1.0 + 1e-5 * i, "band_rms_z_5_20_hz_g": 3e-3}
            for i, mu in enumerate((0.3, 0.6))]
    return StudyResult(name="s", parameters=params, rows=rows,
                       units={p: parameter_unit(p) for p in params})


def test_x_label_has_the_unit_and_y_ticks_no_offset():
    res = _result()
    fig = parameter_figure(res, "train.wheel_types.*.mu0")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "train.wheel_types.*.mu0 [-]"
    assert ax.yaxis.get_major_formatter().get_useOffset() is False
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(fig).draw()
    # 1.0 and 1.00001 g: no "+1" offset above the ticks
    assert ax.yaxis.get_offset_text().get_text() == ""
    assert parameter_figure(res, "train.car.rider_count").axes[0].get_xlabel() == \
        "train.car.rider_count"


def test_figure_files_are_named_as_the_readme_says(tmp_path):
    files = plot_metrics_vs_parameters(_result(), tmp_path / "plots")
    assert [f.name for f in files] == ["train.wheel_types.all.mu0.png",
                                       "train.car.rider_count.png"]
    assert all(f.is_file() for f in files)
    assert figure_name("track.elements.3.radius") == "track.elements.3.radius.png"
    readme = (ROOT / "docs" / "studies.md").read_text()
    assert "`plots/train.wheel_types.all.mu0.png` for `train.wheel_types.*.mu0`" in \
        " ".join(readme.split())


def test_a_panel_shows_a_negligible_spread_as_negligible_and_no_cost_is_plotted():
    """The README walk: vib_rms_x varied by 0.04 % over the creep study and
    filled its panel; wall_time_s was plotted against mu0; the legend named
    a contact case without points."""
    from coaster_exudyn.plotting.study_plots import SPREAD_FLOOR, summary_metrics
    params = ["train.wheel_types.*.mu0"]
    rows = [{"case": i, "key": f"k{i}", "contact": "tangential", "status": "done", "error": "",
             "train.wheel_types.*.mu0": mu, "vib_rms_x_20_80hz_g": 3.5e-4 * (1 + 1e-4 * i),
             "wall_time_s": 3.0 + i} for i, mu in enumerate((0.3, 0.6, 0.8))]
    rows.append({"case": 3, "key": "k3", "contact": "normal", "status": "done", "error": "",
                 "train.wheel_types.*.mu0": None, "vib_rms_x_20_80hz_g": 3.5e-4,
                 "wall_time_s": 2.0})
    res = StudyResult(name="s", parameters=params, rows=rows,
                      units={p: parameter_unit(p) for p in params})
    assert summary_metrics(["vib_rms_x_20_80hz_g", "wall_time_s", "real_time_factor",
                            "simulated_s"]) == ["vib_rms_x_20_80hz_g"]
    fig = parameter_figure(res, params[0])
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    assert hi - lo >= 2 * SPREAD_FLOOR * 3.5e-4 * (1 - 1e-9)
    # the normal case has no mu0: no point, and no legend entry
    texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert texts == ["tangential"]

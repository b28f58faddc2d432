"""Vibration figures are written as PNG files (never a window)."""
from types import SimpleNamespace

import numpy as np

from coaster_exudyn.analysis.envelope import check_acceleration_envelope
from coaster_exudyn.analysis.psd import vibration_psd
from coaster_exudyn.analysis.stability import stability_map
from coaster_exudyn.plotting import vibration_plots as vp

PNG = b"\x89PNG"


def test_all_figures_written(tmp_path):
    fs = 200.0
    t = np.arange(0.0, 12.0, 1.0 / fs)
    rng = np.random.default_rng(1)
    acc = 0.02 * rng.normal(size=(t.size, 2, 3))
    acc[:, :, 2] += 1.0
    normal = vibration_psd(t, acc, 0.5, 4, 1.0, 0.5)
    creep = vibration_psd(t, 2 * acc, 0.5, 4, 1.0, 0.5)
    cases = {"normal contact only": normal, "with creep forces": creep}
    paths = [vp.plot_max_psd_vs_time(cases, tmp_path / "fig4.png"),
             vp.plot_max_psd_vs_frequency(cases, tmp_path / "fig5.png"),
             vp.plot_max_psd_vs_time(normal, tmp_path / "fig4_single.png"),
             vp.plot_g_loads(t, acc, 1, tmp_path / "g_car2.png")]
    paths += vp.plot_spectrograms(normal, tmp_path / "spec")
    check = check_acceleration_envelope(t, acc)
    paths.append(vp.plot_acceleration_envelope(check, 1, tmp_path / "env.png"))
    s, z, f = stability_map([0.0, 1.0, 2.0],
                            lambda si: ([[1.0]], [[0.1 + si]], [[100.0]]))
    paths.append(vp.plot_stability_map(s, z, f, tmp_path / "stab.png"))
    assert len(paths) == 8
    for p in paths:
        assert p.read_bytes()[:4] == PNG, p


def test_relative_vibration_figures_and_tables(tmp_path):
    fs = 500.0
    t = np.arange(0.0, 6.0, 1.0 / fs)
    rng = np.random.default_rng(2)
    ideal = np.zeros((t.size, 3, 3))
    ideal[:, :, 1] = 0.3 * np.sin(2 * np.pi * 0.7 * t)[:, None]   # rigid curve entry
    ideal[:, :, 2] = 1.0
    track = SimpleNamespace(closed=False, length=200.0,
                            element_extents={"drop": (0.0, 40.0), "pullout": (40.0, 200.0)})

    noise = 0.01 * rng.normal(size=ideal.shape)

    def ride(scale):
        acc = ideal + scale * noise
        return SimpleNamespace(t=t, s_z=10.0 + 10.0 * t, v=10.0 + 0 * t, car_acc=acc,
                               car_acc_ideal=ideal)

    files = vp.write_relative_vibration({"normal": ride(1.0), "tangential": ride(2.0)},
                                        track, tmp_path)
    names = {p.relative_to(tmp_path).as_posix() for p in files}
    for fig in ("max_psd_vs_time_relative", "max_psd_vs_frequency_relative",
                "welch_psd_relative", "band_rms_relative", "element_band_rms_relative_y",
                "element_band_rms_relative_z", "max_psd_vs_time_paper_highpass",
                "max_psd_vs_frequency_paper_highpass"):
        assert f"{fig}.png" in names
        assert (tmp_path / f"{fig}.png").read_bytes()[:4] == PNG
    for case in ("normal", "tangential"):
        for m in ("relative", "paper_highpass"):
            for table in ("band_rms.csv", "welch_psd.csv", "element_band_rms.csv",
                          "max_psd_vs_time.csv", "max_psd_vs_frequency.csv"):
                assert f"{m}/{case}/{table}" in names
    rows = (tmp_path / "band_rms_comparison.csv").read_text().splitlines()
    assert rows[0].endswith("tangential_over_normal")
    # 3 bands x 3 cars x 3 axes; the same noise twice as strong: the analysis
    # is linear in a_rel, so the ratio is 2 to the 6 digits written
    assert len(rows) == 1 + 27
    ratios = np.array([float(r.split(",")[-1]) for r in rows[1:]])
    np.testing.assert_allclose(ratios, 2.0, rtol=1e-5)


def test_envelope_figure_draws_the_curve_the_check_applies():
    """The drawn limit is the check's (linear between the table's points),
    not a step held from the previous point: at 1.5 s the shipped z_plus
    curve allows 5.0 g (6 g at 1 s, 4 g at 2 s), a step would draw 4 g."""
    t = np.arange(0.0, 12.0, 0.005)
    acc = np.zeros((t.size, 1, 3))
    acc[:, :, 2] = 1.0
    check = check_acceleration_envelope(t, acc)
    d = np.geomspace(0.01, 12.0, 80)
    for lim in check.limits.directions:
        x, y = vp.envelope_curve(lim, d)
        np.testing.assert_array_equal(y, lim.allowed(x))
        inside = [p for p in lim.durations_s if np.isfinite(p) and d[0] <= p <= d[-1]]
        assert set(inside) <= set(x)          # the table's corners are drawn exactly
        assert np.all(np.diff(x) > 0)
    zp = next(lim for lim in check.limits.directions if lim.direction == "z_plus")
    x, y = vp.envelope_curve(zp, [1.5, 1.5 + 1e-9])
    assert y[0] == zp.allowed(1.5)
    i = list(zp.durations_s).index(1.0)
    assert zp.limits_g[i + 1] < y[0] < zp.limits_g[i]   # strictly between the points


def test_psd_below_the_log_floor_is_a_gap_not_a_line_at_the_floor(tmp_path):
    """A max PSD below the log axes' floor (1e-12 g^2/Hz) used to be drawn
    at the floor, a flat line that read as data (car 3's lateral max PSD on
    the demo's drop); it is now a gap, the legend says so, and a value alone
    between gaps is a marked point."""
    fs = 200.0
    t = np.arange(0.0, 12.0, 1.0 / fs)
    acc = np.zeros((t.size, 2, 3))
    acc[:, 0, 1] = 0.02 * np.sin(2 * np.pi * 5.0 * t)     # car 2 lateral: exactly 0 PSD
    res = vibration_psd(t, acc, 0.5, 4, 1.0, 0.5)
    fig = vp.max_psd_figure(res, "time", axes=("y",))
    ax = fig.axes[0]
    car2 = [ln for ln in ax.get_lines() if ln.get_label() == "car 2"][0]
    assert np.all(np.isnan(car2.get_ydata()))                 # none drawn at 1e-12
    assert np.all(np.isfinite([ln.get_ydata() for ln in ax.get_lines()
                               if ln.get_label() == "car 1"][0]))
    assert vp.FLOOR_LABEL in [x.get_text() for x in fig.legends[0].get_texts()]
    # a value alone between two below the floor: its own marked point
    lone = np.array([1e-13, 3e-10, 1e-13, 2e-10, 3e-10])
    _, low = vp._floored_line(ax, np.arange(5.0), lone)
    assert low and any(np.array_equal(ln.get_ydata(), [3e-10]) for ln in ax.get_lines())
    assert vp.plot_max_psd_vs_time(res, tmp_path / "f.png").read_bytes()[:4] == PNG

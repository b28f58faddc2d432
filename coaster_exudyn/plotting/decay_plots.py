"""Figure of the perturbation-decay map (:mod:`coaster_exudyn.analysis.decay_map`).

One row per impulse direction with the envelope rate sigma [1/s] (left) and
the equivalent damping ratio zeta [-] (right) against the front-axle
station, one line per car and contact case (normal contact dashed, with
creep forces solid); when the map holds a frozen-configuration stability
map (``scripts/stability_map.py``), its least damping ratio is drawn in a
last row beside it. Built without pyplot: no window can open.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

_STYLE = {"normal": "--", "tangential": "-"}
_FILLED = {"normal": False, "tangential": True}
"""Marker fill per case: a dashed line's gaps hide under its markers, so
the legend tells the cases apart by open and filled markers."""
_CASE_NAME = {"normal": "normal contact", "tangential": "with creep"}


def _shade_elements(ax, elements, s_lo, s_hi):
    """Alternate grey bands for track elements within [s_lo, s_hi], named."""
    for k, (name, (a, b)) in enumerate(sorted(elements.items(), key=lambda kv: kv[1][0])):
        if b < s_lo or a > s_hi:
            continue
        if k % 2:
            ax.axvspan(max(a, s_lo), min(b, s_hi), color="0.92", lw=0, zorder=0)


def plot_decay_map(decay_map, path, elements=None) -> Path:
    """Write the decay-map figure.

    Parameters
    ----------
    decay_map : coaster_exudyn.analysis.decay_map.DecayMap
    path : str or Path
        PNG file to write.
    elements : dict, optional
        ``{name: (s_start, s_end)}`` [m] (``Track.element_extents``): the
        elements are shaded and named along the top axis.

    Returns
    -------
    Path
    """
    cfg = decay_map.config
    dirs = list(cfg.directions)
    stab = decay_map.stability
    nrows = len(dirs) + (1 if stab is not None else 0)
    fig = Figure(figsize=(12, 2.8 * nrows + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(nrows, 2, sharex=True, squeeze=False))
    s_all = np.array([r["s"] for r in decay_map.rows]) if decay_map.rows else cfg.stations
    s_lo, s_hi = float(np.min(s_all)) - 0.5 * cfg.spacing, float(np.max(s_all)) + 0.5 * cfg.spacing
    cars = sorted({r["car"] for r in decay_map.rows})
    colors = [f"C{i}" for i in range(10)]
    for i, direction in enumerate(dirs):
        ax_s, ax_z = axes[i]
        for case in cfg.cases:
            for c in cars:
                sel = sorted((r for r in decay_map.rows if r["direction"] == direction
                              and r["case"] == case and r["car"] == c), key=lambda r: r["s"])
                if not sel:
                    continue
                s = [r["s"] for r in sel]
                lab = f"car {c}, {_CASE_NAME[case]}"
                color = colors[(c - 1) % 10]
                face = color if _FILLED.get(case, True) else "white"
                ax_s.plot(s, [r["sigma"] for r in sel], _STYLE[case], marker="o", ms=4,
                          color=color, mfc=face, label=lab)
                ax_z.plot(s, [r["zeta"] for r in sel], _STYLE[case], marker="o", ms=4,
                          color=color, mfc=face, label=lab)
        ax_s.axhline(0.0, color="r", lw=0.8)
        ax_z.axhline(0.0, color="r", lw=0.8)
        ax_s.set_ylabel(f"{direction}: sigma [1/s]")
        ax_z.set_ylabel(f"{direction}: zeta [-]")
        for ax in (ax_s, ax_z):
            ax.grid(True, alpha=0.3)
            if elements:
                _shade_elements(ax, elements, s_lo, s_hi)
    axes[0, 1].legend(fontsize=7, ncol=2, loc="best")
    if stab is not None:
        ax_l, ax_f = axes[-1]
        for case in cfg.cases:
            key = f"{case}_least_zeta"
            if key in stab:
                ax_l.plot(stab["s"], stab[key], _STYLE[case], marker="s", ms=3, color="k",
                          label=f"frozen configuration, {_CASE_NAME[case]}")
            key = f"{case}_freq_hz"
            if key in stab:
                ax_f.plot(stab["s"], stab[key], _STYLE[case], marker="s", ms=3, color="k",
                          label=f"frozen configuration, {_CASE_NAME[case]}")
        ax_l.axhline(0.0, color="r", lw=0.8)
        ax_l.set_ylabel("frozen: least zeta [-]")
        ax_f.set_ylabel("frozen: its frequency [Hz]")
        ax_l.legend(fontsize=7)
        for ax in (ax_l, ax_f):
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("front-axle station s at the pulse [m]")
        ax.set_xlim(s_lo, s_hi)
    if elements:
        # elements shorter than 4 % of the axis would only overprint their neighbours
        mids = [(0.5 * (max(a, s_lo) + min(b, s_hi)), n) for n, (a, b) in elements.items()
                if min(b, s_hi) - max(a, s_lo) > 0.04 * (s_hi - s_lo)]
        for ax in axes[0]:          # over both columns
            top = ax.secondary_xaxis("top")
            top.set_xticks([m for m, _ in mids], [n for _, n in mids], fontsize=7, rotation=30)
    fig.suptitle(f"perturbation-decay map: pulse on {cfg.body}, {cfg.pulse_duration * 1e3:.0f} ms "
                 f"half-sine ({cfg.force:g} N / {cfg.torque:g} N m)"
                 + ("; grey and white bands: track elements, named along the top" if elements
                    else ""), fontsize=10)
    from .layout import save_figure
    return save_figure(fig, path, dpi=120)

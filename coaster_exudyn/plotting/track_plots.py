"""Figures of a track and of its point-mass ride, written to files (Agg).

Never opens a window: the Agg backend is selected on a private Figure
(``matplotlib.figure.Figure`` with a canvas), not through pyplot.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..tracks.pointmass import point_mass_ride
from .elements import label_column, track_extents
from .layout import save_figure

DRIVE_COLORS = {"lift": "tab:green", "launch": "tab:purple", "brake": "tab:red",
                "station": "tab:gray"}
"""Band colour of each drive kind on the station axes."""


def _fig(**kw):
    kw.setdefault("layout", "constrained")
    fig = Figure(**kw)
    FigureCanvasAgg(fig)
    return fig


def _shade_drives(ax, track, legend=True):
    """Colour bands of the drive sections, one legend entry per drive kind."""
    from matplotlib.patches import Patch
    kinds = []
    for d in track.drives:
        ax.axvspan(d.s_start, d.s_end, color=DRIVE_COLORS[d.kind], alpha=0.12, lw=0)
        if d.kind not in kinds:
            kinds.append(d.kind)
    if legend and kinds:
        handles = [Patch(color=DRIVE_COLORS[k], alpha=0.25, lw=0) for k in kinds]
        return handles, [f"{k} section" for k in kinds]
    return [], []


def _name_elements(axes, s, track):
    extents, period = track_extents(track)
    if extents:
        label_column(axes, s, s, extents, period)


def vertical_exaggeration(extent_xyz, min_ratio=0.25) -> float:
    """Factor on the vertical axis of a 3D view so that the height range is
    at least ``min_ratio`` of the larger horizontal range (1 when it already
    is; a whole number otherwise, stated on the axis)."""
    dx, dy, dz = (max(float(v), 1e-9) for v in extent_xyz)
    need = min_ratio * max(dx, dy) / dz
    return 1.0 if need <= 1.0 else float(np.ceil(need))


def write_track_figures(track, out_dir, *, v0=1.0, step=0.5):
    """Write the track figures as PNG files into ``out_dir``; return their paths.

    Figures: 3D view of centerline and rails; elevation [m] and bank [deg]
    vs s; curvature [1/m] vs s; point-mass speed [m/s] and g-loads (normal,
    lateral in track axes) [g] vs s (see :func:`point_mass_ride`).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    s = track.stations(step)
    r = track.position(s)
    left = track.rail_axis(s, "left")
    right = track.rail_axis(s, "right")
    paths = []
    tag = track.name or "track"

    fig = _fig(figsize=(10, 6.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(r[:, 0], r[:, 1], r[:, 2], "k-", lw=0.8, label="centerline")
    ax.plot(left[:, 0], left[:, 1], left[:, 2], "b-", lw=0.5, label="left rail")
    ax.plot(right[:, 0], right[:, 1], right[:, 2], "r-", lw=0.5, label="right rail")
    ax.scatter(*r[0], color="g", s=20, label="s = 0")
    ext = np.ptp(np.vstack([r, left, right]), axis=0)
    k = vertical_exaggeration(ext)
    ax.set_xlabel("x [m]", labelpad=18)     # clear of the tick labels
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]" if k == 1.0 else f"z [m] (vertical scale x{k:g})")
    # true scale horizontally, the height stretched by k (a flat-looking lap otherwise)
    box = (max(ext[0], 1e-9), max(ext[1], 1e-9), max(ext[2], 1e-9) * k)
    ax.set_box_aspect(box, zoom=1.15)
    # ticks by each axis' drawn length: a short axis with the long one's
    # count had its labels overlap (the demo's y, 56 m beside 450 m of x)
    from matplotlib.ticker import MaxNLocator
    for axis, size in zip((ax.xaxis, ax.yaxis), box):
        axis.set_major_locator(MaxNLocator(nbins=max(2, int(round(8 * size / max(box[:2]))))))
    ax.view_init(elev=30, azim=-65)
    ax.legend(loc="upper left")
    ax.set_title(f"{tag}: {track.length:.1f} m, {'closed' if track.closed else 'open'}")
    paths.append(out / f"{tag}_3d.png")
    save_figure(fig, paths[-1], dpi=120)

    fig = _fig(figsize=(10, 6.5))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.plot(s, r[:, 2], "k-")
    a1.set_ylabel("elevation z [m]")
    handles, labels = _shade_drives(a1, track)
    if handles:
        a1.legend(handles, labels, fontsize="small", loc="upper right")
    a2.plot(s, np.degrees(track.bank_angle(s)), "b-")
    a2.set_ylabel("bank angle [deg]")
    a2.set_xlabel("station s [m]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    _name_elements([a1, a2], s, track)
    paths.append(out / f"{tag}_elevation_bank.png")
    save_figure(fig, paths[-1], dpi=120)

    fig = _fig(figsize=(10, 4))
    ax = fig.subplots()
    w = track.angular_rate(s)
    ax.plot(s, track.curvature(s), "k-", label="Frenet curvature |r''|")
    ax.plot(s, w[:, 1], "g-", lw=0.7, label="w_b (vertical)")
    ax.plot(s, w[:, 2], "m-", lw=0.7, label="w_n (lateral)")
    ax.set_xlabel("station s [m]")
    ax.set_ylabel("curvature [1/m]")
    ax.legend()
    ax.grid(alpha=0.3)
    _name_elements([ax], s, track)
    paths.append(out / f"{tag}_curvature.png")
    save_figure(fig, paths[-1], dpi=120)

    ride = point_mass_ride(track, v0=v0, step=step)
    fig = _fig(figsize=(10, 7))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    line, = a1.plot(ride.s, ride.v, "k-", label="speed")
    a1.set_ylabel("speed v [m/s]")
    handles, labels = _shade_drives(a1, track)
    a1.legend([line] + handles, ["speed"] + labels, fontsize="small", loc="upper right")
    a2.plot(ride.s, ride.g_normal, "b-", label="normal (n)")
    a2.plot(ride.s, ride.g_lateral, "r-", label="lateral (b)")
    a2.axhline(0.0, color="k", lw=0.5)
    a2.set_ylabel("g-load [g]")
    a2.set_xlabel("station s [m]")
    a2.legend()
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.set_title("point-mass ride (no friction, drives as speed rules)")
    _name_elements([a1, a2], ride.s, track)   # after the title: it sets the title's pad
    paths.append(out / f"{tag}_pointmass.png")
    save_figure(fig, paths[-1], dpi=120)
    return paths

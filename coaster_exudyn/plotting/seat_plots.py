"""Figures of the per-seat assessment and the ride report.

Each function builds a ``matplotlib.figure.Figure`` without pyplot (no window
can open, the user's backend is untouched), with fixed margins
(:func:`.layout.fixed_layout`: a constrained layout was 60 % of the report's
drawing); :func:`save` writes one to a
file and :func:`png_bytes` renders it for embedding (the HTML report). Every
axis is labelled with its unit.
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .layout import fixed_layout, save_figure

_AXES = "xyz"
_AXIS_NAME = {"x": "longitudinal x", "y": "lateral y", "z": "vertical z"}


def save(fig: Figure, path) -> Path:
    """Write ``fig`` as PNG to ``path`` (parents created)."""
    return save_figure(fig, path, dpi=110)


def png_bytes(fig: Figure, dpi: int = 90) -> bytes:
    """The figure as PNG bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _track_station(track, s) -> float:
    """Station s [m] on the track: wrapped on a closed one, clipped on an open one."""
    return float(np.mod(s, track.length) if track.closed else np.clip(s, 0.0, track.length))


def findings_map_figure(track, marks, windows) -> Figure:
    """Plan and elevation of the track with numbered markers at the stations
    of ``marks`` ((number, Finding) pairs: red failing, green passing) and
    the real runs' sections ``windows`` ((s_from, s_to) [m] pairs)."""
    s = track.stations(0.5)
    p = np.asarray(track.position(s))
    fig = Figure(figsize=(12, 4.2))
    ax1, ax2 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.7]})
    fixed_layout(fig, top=0.35, wspace=0.2)
    ax1.plot(p[:, 0], p[:, 1], "-", color="0.55", lw=1)
    ax2.plot(s, p[:, 2], "-", color="0.55", lw=1, label="track (ideal ride: whole track)")
    for k, (s0, s1) in enumerate(windows):
        ss = np.linspace(s0, s1, 300)
        sw = np.mod(ss, track.length) if track.closed else np.clip(ss, 0.0, track.length)
        q = np.asarray(track.position(sw))
        ax1.plot(q[:, 0], q[:, 1], "-", color="C0", lw=3, alpha=0.5)
        # a line per piece between the wraps of a closed track (drawn as dots
        # before, which the legend showed as a dot)
        for j, piece in enumerate(np.split(np.arange(len(sw)), np.flatnonzero(np.diff(sw) < 0) + 1)):
            ax2.plot(sw[piece], q[piece, 2], "-", color="C0", lw=3, alpha=0.5,
                     label="real-run window" if k == 0 and j == 0 else None)
    # findings within 1 % of the track length of each other share one label
    clusters = []
    for n, f in sorted(((n, f) for n, f in marks if np.isfinite(f.station)),
                       key=lambda m: _track_station(track, m[1].station)):
        sw = _track_station(track, f.station)
        if clusters and sw - clusters[-1][0] < 0.01 * track.length:
            clusters[-1][1].append((n, f))
        else:
            clusters.append([sw, [(n, f)]])
    for k, (sw, group) in enumerate(clusters):
        q = np.asarray(track.position(np.array([sw])))[0]
        failing = any(f.passed is False for _, f in group)
        color = "#b00020" if failing else "#176117"
        text = ",".join(str(n) for n, _ in sorted(group))
        off = (6, 10) if k % 2 == 0 else (6, -16)
        for ax, xy in ((ax1, (q[0], q[1])), (ax2, (sw, q[2]))):
            ax.plot(*xy, "o", color=color, ms=7, mec="k", mew=0.5, zorder=3)
            ax.annotate(text, xy, xytext=off, textcoords="offset points", fontsize=9,
                        color=color, fontweight="bold",
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec=color, lw=0.5,
                                  alpha=0.85))
    ax2.plot([], [], "o", color="#b00020", mec="k", label="failing finding (number: table above)")
    ax2.plot([], [], "o", color="#176117", mec="k", label="passing, least margin")
    ax1.set_aspect("equal", "datalim")
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("y [m]")
    ax1.set_title(f"track {track.name}: plan")
    ax2.set_xlabel("station s [m]")
    ax2.set_ylabel("height z [m]")
    ax2.set_title("elevation, worst findings at the seat's station")
    ax2.legend(fontsize="small", loc="best")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    return fig


def ride_figure(t, v, height) -> Figure:
    """Speed and front-axle height against time."""
    fig = Figure(figsize=(11, 3.2))
    ax1, ax2 = fig.subplots(1, 2)
    fixed_layout(fig, top=0.15, left=0.75, wspace=0.22)
    ax1.plot(t, v, "-", lw=1.2)
    ax1.set_ylabel("speed v [m/s]")
    ax2.plot(t, height, "-", lw=1.2)
    ax2.set_ylabel("front-axle height z [m]")
    for ax in (ax1, ax2):
        ax.set_xlabel("time t [s]")
        ax.grid(True, alpha=0.3)
    return fig


def seat_traces_figure(assessment, seats, title="") -> Figure:
    """Filtered g-load traces of some seats along x, y, z, with the limits.

    The dashed lines are each direction's limit at the shortest assessed
    duration (0.2 s) and at the end of the curve (sustained), the band a
    trace may leave only briefly.

    Parameters
    ----------
    assessment : SeatAssessment
    seats : list of str
        Seat names to draw.
    """
    L = assessment.limits
    fig = Figure(figsize=(11, 7.5))
    axs = fig.subplots(3, 1, sharex=True)
    fixed_layout(fig, top=0.35, hspace=0.12)
    for j, axis in enumerate(_AXES):
        ax = axs[2 - j]
        for name in seats:
            i = assessment.names.index(name)
            ax.plot(assessment.t, assessment.acc_filtered[:, i, j], lw=1.0, label=name)
        for d in L.directions:
            if d.axis == j:
                ax.axhline(d.limits_g[0], color="k", ls="--", lw=0.8)
                ax.axhline(d.limits_g[-1], color="0.5", ls=":", lw=0.8)
        ax.set_ylabel(f"{_AXIS_NAME[axis]} [g]")
        ax.grid(True, alpha=0.3)
    axs[0].legend(fontsize="x-small", ncol=4, loc="upper right")
    axs[0].set_title(title + f" ({L.lowpass_hz:g} Hz, "
                     f"{'zero phase' if L.zero_phase else 'single pass'}; dashed: 0.2 s "
                     f"limits, dotted: sustained)")
    axs[-1].set_xlabel("time t [s]")
    return fig


def seat_envelope_figure(assessment, seats) -> Figure:
    """Sustained level S(D) of each seat against the limit curves, per axis.

    S(D) is the largest g-load held for a duration D
    (:func:`coaster_exudyn.analysis.envelope.sustained_level`); a seat fails a
    duration limit where its S(D) lies beyond the curve.
    """
    from ..analysis.envelope import sustained_level
    L = assessment.limits
    t = assessment.t
    dt = float(np.median(np.diff(t)))
    span = max(float(t[-1] - t[0]), 2 * dt)
    d = np.geomspace(L.min_duration_s, max(span, L.min_duration_s * 1.01), 60)
    fig = Figure(figsize=(13, 4))
    axs = fig.subplots(1, 3)
    fixed_layout(fig, top=0.45, wspace=0.3)
    for j, axis in enumerate(_AXES):
        ax = axs[j]
        for lim in L.directions:
            if lim.axis != j:
                continue
            dc = np.geomspace(lim.durations_s[0], lim.durations_s[-1], 200)
            ax.plot(dc, lim.allowed(dc), "k-", lw=1.5)
            for k, name in enumerate(seats):
                i = assessment.names.index(name)
                lev = sustained_level(assessment.acc_filtered[:, i, j], dt, d, lim.sign)
                ax.plot(d, lev, "-", lw=1.0, color=f"C{k % 10}",
                        label=name if lim.sign > 0 else None)
        ax.set_xscale("log")
        ax.set_xlabel("duration [s]")
        ax.set_ylabel(f"sustained {_AXIS_NAME[axis]} [g]")
        ax.grid(True, which="both", alpha=0.3)
    axs[0].legend(fontsize="x-small", loc="lower left")
    fig.suptitle("limit curves (black) and the level each seat holds for a duration")
    return fig


def restraint_figure(assessment, seats) -> Figure:
    """The 1 Hz (x, z) traces of the seats over the restraint-class areas."""
    L = assessment.limits
    fig = Figure(figsize=(6.5, 5))
    ax = fig.subplots()
    fixed_layout(fig, top=0.35, left=0.8)
    for k, area in enumerate(L.restraint_areas):
        poly = np.vstack([area.polygon, area.polygon[:1]])
        ax.fill(poly[:, 0], poly[:, 1], alpha=0.12, color=f"C{k}")
        c = area.polygon.mean(axis=0)
        ax.text(c[0], c[1], f"area {area.name}", fontsize="small", ha="center")
    # a sample in none of the areas drawn is in area 1 (limits table): say so
    ax.text(0.02, 0.98, "area 1: every point outside the areas drawn", transform=ax.transAxes,
            fontsize="small", va="top")
    for name in seats:
        i = assessment.names.index(name)
        ax.plot(assessment.acc_restraint[:, i, 0], assessment.acc_restraint[:, i, 2], lw=0.8,
                label=name)
    ax.set_xlabel("x (1 Hz) [g]")
    ax.set_ylabel("z (1 Hz) [g]")
    ax.set_title(f"restraint-class diagram (areas from {Path(L.source).name or 'table'})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper right")
    return fig


def relative_psd_figure(f, psd, names) -> Figure:
    """PSD of real minus ideal g-load [g^2/Hz] against frequency, y and z.

    Parameters
    ----------
    f : ndarray (nf,) [Hz]
    psd : ndarray (n_seats, 3, nf) [g^2/Hz]
    names : list of str
    """
    fig = Figure(figsize=(11, 3.8))
    axs = fig.subplots(1, 2, sharey=True)
    fixed_layout(fig, top=0.35, left=0.9, wspace=0.06)
    for ax, j in zip(axs, (1, 2)):
        for i, name in enumerate(names):
            ax.loglog(f[1:], np.maximum(psd[i, j, 1:], 1e-14), lw=0.9, label=name)
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"real - ideal, {_AXIS_NAME[_AXES[j]]}")
        ax.grid(True, which="both", alpha=0.3)
    axs[0].set_ylabel("PSD [g$^2$/Hz]")
    axs[0].legend(fontsize="x-small", loc="lower left")
    return fig

"""Track element names on the station and time axes of a figure.

A ride engineer reads a trace by where on the track it happens: every s or t
axis of the package's figures names the track elements it spans, as
dotted boundary lines with the element names on a secondary axis along
the top (:func:`label_elements`). The spans come from ``Track.element_extents``
(``{name: (s_start, s_end)}`` [m]); on a time axis they are the times the
front axle's station ``s_z`` spends in each element, so they follow the ride
(an element passed twice on a two-lap ride is named twice).
"""
from __future__ import annotations

import numpy as np

from .layout import LINE_EM, NAME_PT, text_width_pt

BOUNDARY_STYLE = dict(color="0.55", lw=0.6, ls=":", zorder=0.5)
"""Line at every element boundary (thin, dotted, under the data; colour
bands stay free for the drive sections)."""


def element_runs(x, s, extents, period=None):
    """Consecutive spans of ``x`` over which ``s`` stays in one element.

    Parameters
    ----------
    x : array_like (n,)
        The axis coordinate of each sample (time [s] or station [m]).
    s : array_like (n,)
        Station of each sample [m] (the same as ``x`` on a station axis).
    extents : dict of str to (float, float)
        Element name -> (s_start, s_end) [m] (``Track.element_extents``).
    period : float, optional
        Track length [m] of a closed track: stations are wrapped into
        [0, period) before they are looked up.

    Returns
    -------
    list of (name, x_start, x_end)
        In axis order; a sample in no element belongs to no span. Each span
        ends where the next one starts (at the first sample of the next
        element), so the bands tile the axis without gaps.
    """
    x = np.asarray(x, float)
    s = np.asarray(s, float)
    if not extents or len(x) == 0:
        return []
    from ..tracks.track import element_index
    names = list(extents)
    idx = element_index(s, extents, period or None)
    change = np.flatnonzero(np.diff(idx)) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [len(x)]))
    runs = []
    for a, b in zip(starts, ends):
        if idx[a] < 0:
            continue
        x_end = x[b] if b < len(x) else x[-1]
        runs.append((names[idx[a]], float(x[a]), float(x_end)))
    return runs


def label_elements(ax, x, s, extents, period=None, *, names=True, fontsize=NAME_PT):
    """Mark the element boundaries on ``ax`` and name the elements on top.

    Parameters
    ----------
    ax : matplotlib Axes
        Its x axis is time [s] or station [m] (``x``).
    x, s, extents, period :
        As :func:`element_runs`.
    names : bool
        Name the elements along the top (a secondary x axis); False draws
        the boundaries only (the lower panels of a column sharing its x axis).
    fontsize : float

    Returns
    -------
    list of (name, x_start, x_end)
        The spans drawn.
    """
    runs = element_runs(x, s, extents, period)
    if not runs:
        return runs
    for _, a, _ in runs[1:]:
        ax.axvline(a, **BOUNDARY_STYLE)
    if names:
        top = ax.secondary_xaxis("top")
        # names written upright when there are many; a name that would
        # overprint one already placed is left out, the longer spans placed first
        many = len(runs) > 6
        named = _placed_names(ax, x, runs, fontsize, upright=many)
        top.set_xticks([m for m, _ in named], [n for _, n in named], fontsize=fontsize,
                       rotation=90 if many else 0)
        top.tick_params(axis="x", length=0, pad=2)
        top.set_xlabel("track element", fontsize=fontsize)
        _title_above(ax, [n for _, n in named], fontsize, upright=many)
    return runs


def _placed_names(ax, x, runs, fontsize, upright):
    """(position, name) of the spans whose names fit without overprinting:
    each name's width estimated from its text (:func:`.layout.text_width_pt`;
    a line when upright) against the axes' width on the figure, the spans
    taken longest first, a name kept when it clears every kept one by
    3 pt. Sorted by position."""
    span = float(np.nanmax(x) - np.nanmin(x)) or 1.0
    width_pt = ax.figure.get_size_inches()[0] * 72.0 * ax.get_position().width
    per_pt = span / max(width_pt, 1.0)                 # data units per point
    placed = []
    for n, a, b in sorted(runs, key=lambda r: -(r[2] - r[1])):
        half = 0.5 * (LINE_EM * fontsize if upright else text_width_pt(n, fontsize)) * per_pt
        m = 0.5 * (a + b)
        if all(abs(m - pm) >= half + ph + 3.0 * per_pt for pm, ph, _ in placed):
            placed.append((m, half, n))
    return sorted((m, n) for m, _, n in placed)


def _title_above(ax, names, fontsize, upright):
    """Put the panel's title (now or later) a fixed distance above the
    element names: matplotlib would otherwise measure the names' and the
    shared axes' ticks at every draw to place it (0.68 of 1.55 s under
    cProfile for the two max-PSD figures; with fixed titles they took 0.71
    instead of 0.81 s: most of that work moved to the draw). The height is estimated from the text
    (:func:`.layout.text_width_pt`, :data:`.layout.LINE_EM`)."""
    from matplotlib import rcParams
    line = LINE_EM * fontsize
    names_pt = (max((text_width_pt(n, fontsize) for n in names), default=0.0) if upright
                else line)
    label_pt = line + float(rcParams["xtick.major.pad"]) + float(rcParams["axes.labelpad"])
    pad = float(rcParams["axes.titlepad"]) + names_pt + 2.0 + label_pt
    ax.set_title(ax.get_title(), y=1.0, pad=pad, fontsize=ax.title.get_fontsize(),
                 fontweight=ax.title.get_fontweight())


def label_column(axes, x, s, extents, period=None):
    """:func:`label_elements` on a column of panels sharing one x axis: the
    boundaries on every panel, the names on the top panel only."""
    runs = []
    for k, ax in enumerate(axes):
        runs = label_elements(ax, x, s, extents, period, names=(k == 0))
    return runs


def track_extents(track):
    """(extents, period) of a track for :func:`label_elements`; ``({}, None)``
    for a track without element names (an NL2 export)."""
    if track is None:
        return {}, None
    ext = dict(getattr(track, "element_extents", None) or {})
    return ext, (float(track.length) if getattr(track, "closed", False) else None)


class RideClock:
    """Ride time and station of a run's samples, to name the elements on a
    time axis (:meth:`label`).

    Parameters
    ----------
    t : array_like (n,)
        Ride time [s] (the ideal ride's clock).
    s : array_like (n,)
        Front-axle station s_z [m] at ``t``.
    extents : dict of str to (float, float)
        ``Track.element_extents``.
    period : float, optional
        Length [m] of a closed track.
    """

    def __init__(self, t, s, extents, period=None):
        self.t, self.s = np.asarray(t, float), np.asarray(s, float)
        self.extents, self.period = dict(extents or {}), period

    @classmethod
    def of_result(cls, result, track):
        """The clock of a RideResult (times shifted by ``metadata["t_start"]``)
        on ``track``; None without a track or element names."""
        extents, period = track_extents(track)
        if not extents:
            return None
        return cls(result.ride_time, result.s_z, extents, period)

    def label(self, axes_column):
        """Shade and name the elements on a column of panels sharing t."""
        return label_column(list(axes_column), self.t, self.s, self.extents, self.period)

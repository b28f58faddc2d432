"""Rail deviations as a world-frame offset of each rail axis (paper, sec. 2.3 c).

A :class:`~coaster_exudyn.excitation.irregularity.RailDeviations` gives, per
rail, a lateral offset y(s) along the track b axis and a vertical offset
z(s) along n. The deviated rail axis is

    r_rail(s) + d(s),   d(s) = R(s) e(s),   e = (0, y(s), z(s)),

and with dR/ds = R [w]x (DEVELOPERS.md) its derivatives are exact in the
track's own frame interpolant:

    d'  = R (w x e + e'),
    d'' = R (w x (w x e) + w' x e + 2 w x e' + e'').

y and z are interpolated by a C2 cubic spline (scipy ``CubicSpline``,
not-a-knot) on the deviation grid; e' and e'' are the spline's
derivatives, so the only approximation is the spline itself (for a
profile band-limited to wavelengths >= lambda_min sampled at ds the
relative error of e'' is O((2 pi ds / lambda_min)^2)).

Closed tracks: the profiles are faded to zero over ``seam_taper_m`` at
both ends with the C2 quintic smoothstep, so that the deviated rail closes
at the seam (the random profile is not periodic in the track length).
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import InputError

SEAM_TAPER_M = 5.0
"""Fade length [m] at the seam of a closed track."""


def _smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u ** 3 * (10.0 - 15.0 * u + 6.0 * u * u)


def rail_deviation_function(track, deviations, seam_taper_m: float = SEAM_TAPER_M):
    """``deviation(s, side) -> (d, d', d'')`` for ``simulate(..., deviation=...)``.

    Parameters
    ----------
    track : Track
    deviations : RailDeviations
        Profiles on a uniform grid covering [0, track.length] [m].
    seam_taper_m : float
        Closed tracks only: fade length at both ends [m].

    Returns
    -------
    callable
        ``deviation(s, side)`` with s (N,) centerline stations [m] and side
        ``"left"``/``"right"``; returns three (N, 3) world-frame arrays:
        the offset [m] and its first [-] and second [1/m] s-derivatives.
    """
    s = np.asarray(deviations.s, float)
    if s.ndim != 1 or len(s) < 4 or np.any(np.diff(s) <= 0):
        raise InputError("deviation grid s must be increasing with >= 4 points", where="s")
    if s[0] > 1e-9 or s[-1] < track.length - 1e-6:
        raise InputError(f"deviation grid [{s[0]:.3f}, {s[-1]:.3f}] m does not cover the track "
                         f"[0, {track.length:.3f}] m", where="s")
    fade = np.ones_like(s)
    if track.closed and seam_taper_m > 0:
        fade = _smoothstep(s / seam_taper_m) * _smoothstep((track.length - s) / seam_taper_m)
    splines = {}
    for side in ("left", "right"):
        lat = np.asarray(getattr(deviations, f"lateral_{side}"), float) * fade
        ver = np.asarray(getattr(deviations, f"vertical_{side}"), float) * fade
        splines[side] = CubicSpline(s, np.stack([np.zeros_like(s), lat, ver], axis=1), axis=0)

    def deviation(stations, side):
        if side not in splines:
            raise InputError(f"side = {side!r}; expected 'left' or 'right'", where="side")
        x = np.atleast_1d(np.asarray(stations, float))
        if track.closed:
            x = np.asarray(track.wrap(x), float)
        sp = splines[side]
        e, e1, e2 = sp(x), sp(x, 1), sp(x, 2)
        R = np.asarray(track.frame(x)).reshape(-1, 3, 3)
        w = np.asarray(track.angular_rate(x)).reshape(-1, 3)
        w1 = np.asarray(track.angular_rate(x, der=1)).reshape(-1, 3)
        we = np.cross(w, e)
        loc1 = we + e1
        loc2 = np.cross(w, we) + np.cross(w1, e) + 2.0 * np.cross(w, e1) + e2
        rot = lambda v: np.einsum("nij,nj->ni", R, v)
        return rot(e), rot(loc1), rot(loc2)

    return deviation

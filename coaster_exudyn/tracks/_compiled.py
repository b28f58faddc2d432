"""Compiled (numba) evaluation of a track on its plain knot arrays.

The same math as :class:`~coaster_exudyn.tracks.track.Track`, operation for
operation, so that the results agree to rounding (in practice bit for bit):

- stations are located on the uniform knots as in ``Track._locate``: closed
  tracks wrap ``s`` modulo ``length`` (Python/numpy ``mod`` semantics), open
  tracks clip ``s`` to [0, length] and accept a slack of 1e-9 max(length, 1);
  interval ``i = min(floor(s / h), n_intervals - 1)``, local ``x = s / h - i``;
- per-interval monomial coefficients (``Knots.pos_coef`` quintic,
  ``up_coef`` and ``w_coef`` cubic) are evaluated by the Horner scheme of
  :func:`._hermite.evaluate`, derivatives in s divided by ``h**der``;
- frame R = [t b n]: t = r'/|r'|, n = Gram-Schmidt of the interpolated up
  vector against t, b = n x t.

Two layers, as elsewhere in the package:

- kernels on a :class:`CompiledTrack` (a NamedTuple of the arrays, from
  ``Track.compiled``): scalar per-station helpers that write into caller
  arrays or return floats (:func:`locate`, :func:`horner`, :func:`quintic`,
  :func:`cubic`, :func:`frame_at`) for use inside
  other numba kernels, and vectorized loops (:func:`eval_stations`,
  :func:`eval_rail_axis`, :func:`eval_point`);
- Python functions taking a ``Track`` (:func:`compiled_position`,
  :func:`compiled_frame`, :func:`compiled_angular_rate`,
  :func:`compiled_rail_axis`, :func:`compiled_point`).

Division by zero follows numpy (inf/nan, no check per division: numba's
default Python error model tests every divisor, which costs the ideal
kinematics a quarter of its time); degenerate input shows up as non-finite
results, which the callers check.

Out-of-range stations. numba cannot raise :class:`InputError` with a rich
message, so the kernels signal instead: a station outside an open track (or
a non-finite station) is evaluated clamped (open: to [0, length]; non-finite:
at s = 0) and reported through the return value: the vectorized kernels
return the index of the first bad station (-1 when all are good), the scalar
ones a boolean ``ok``. The Python functions turn that into the same
InputError ``Track`` raises (by calling ``Track.wrap`` on the bad station);
a non-finite station on a closed track, on which ``Track`` fails with an
IndexError, gives an InputError here.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..errors import InputError


class CompiledTrack(NamedTuple):
    """Plain arrays of a track's knots for the compiled evaluators."""

    pos_coef: np.ndarray   # (n_intervals, 6, 3) quintic coefficients of r(x)
    up_coef: np.ndarray    # (n_intervals, 4, 3) cubic coefficients of the up vector
    w_coef: np.ndarray     # (n_intervals, 4, 3) cubic coefficients of w [rad/m]
    h_pow: np.ndarray      # (4,) h**der [m^der] for der = 0..3, as Python computes it
    h: float               # knot spacing [m]
    n_intervals: int
    closed: bool
    length: float          # h * n_intervals [m]
    slack: float           # open tracks: accepted overshoot of [0, length] [m]


def compiled_track(knots) -> CompiledTrack:
    """The :class:`CompiledTrack` of a :class:`~coaster_exudyn.tracks.knots.Knots`."""
    h = float(knots.h)
    n = int(knots.n_intervals)
    length = h * n                      # Track.length
    return CompiledTrack(
        pos_coef=np.ascontiguousarray(knots.pos_coef, dtype=float),
        up_coef=np.ascontiguousarray(knots.up_coef, dtype=float),
        w_coef=np.ascontiguousarray(knots.w_coef, dtype=float),
        h_pow=np.array([h ** d for d in range(4)]), h=h, n_intervals=n,
        closed=bool(knots.closed), length=length, slack=1e-9 * max(length, 1.0))


# ------------------------------------------------------------------ kernels
@njit(cache=True, error_model="numpy", inline="always")
def locate(ct, s):
    """Interval index, local coordinate x in [0, 1] and ok flag of station ``s``.

    Bad stations (outside an open track, or not finite) are clamped and
    flagged ``ok = False``.
    """
    return _locate(ct.h, ct.n_intervals, ct.closed, ct.length, ct.slack, s)


@njit(cache=True, error_model="numpy", inline="always")
def _locate(h, n_intervals, closed, length, slack, s):
    if not np.isfinite(s):
        ok = False
        sw = 0.0
    elif closed:
        ok = True
        # np.mod returns s itself on [0, length): skip its fmod there
        sw = s if 0.0 <= s < length else np.mod(s, length)
    else:
        ok = s >= -slack and s <= length + slack
        sw = min(max(s, 0.0), length)
    u = sw / h
    i = min(int(u), n_intervals - 1)        # u >= 0 here: truncation is floor
    return i, u - i, ok


@njit(cache=True, error_model="numpy", inline="always")
def _factor(j, der):
    """d^der/dx^der of x^j is _factor(j, der) x^(j - der)."""
    f = 1.0
    for m in range(der):
        f *= j - m
    return f


@njit(cache=True, error_model="numpy", inline="always")
def _horner(C, i, x, deg, der, h_pow):
    f = _factor(deg, der)
    a0 = C[i, deg, 0] * f
    a1 = C[i, deg, 1] * f
    a2 = C[i, deg, 2] * f
    for j in range(deg - 1, der - 1, -1):
        f = _factor(j, der)
        a0 = a0 * x + C[i, j, 0] * f
        a1 = a1 * x + C[i, j, 1] * f
        a2 = a2 * x + C[i, j, 2] * f
    if der:
        hd = h_pow[der]
        return a0 / hd, a1 / hd, a2 / hd
    return a0, a1, a2


@njit(cache=True, error_model="numpy")
def horner(C, i, x, der, h_pow):
    """``der``-th s-derivative of interval polynomial ``C[i]`` (3 components) at x.

    Returned as three floats: the kernels keep them in registers (writing
    through per-station array views costs more than the arithmetic).
    """
    deg = C.shape[1] - 1
    if der > deg:
        return 0.0, 0.0, 0.0
    return _horner(C, i, x, deg, der, h_pow)


@njit(cache=True, error_model="numpy", inline="always")
def quintic(C, i, x, der, h_pow):
    """:func:`horner` for the position coefficients (degree 5), ``der`` <= 5.

    Inlined at the numba level so that a literal ``der`` unrolls the Horner
    loop (three times faster than the generic :func:`horner`).
    """
    return _horner(C, i, x, 5, der, h_pow)


@njit(cache=True, error_model="numpy", inline="always")
def cubic(C, i, x, der, h_pow):
    """:func:`horner` for the up-vector and angular-rate coefficients (degree 3)."""
    return _horner(C, i, x, 3, der, h_pow)


@njit(cache=True, error_model="numpy", inline="always")
def frame_at(ct, i, x, F, n):
    """Track frame [t b n] (columns) at interval i, local x, into F[n] (3, 3)."""
    t0, t1, t2 = quintic(ct.pos_coef, i, x, 1, ct.h_pow)
    nt = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    t0, t1, t2 = t0 / nt, t1 / nt, t2 / nt
    u0, u1, u2 = cubic(ct.up_coef, i, x, 0, ct.h_pow)
    d = u0 * t0 + u1 * t1 + u2 * t2
    u0, u1, u2 = u0 - d * t0, u1 - d * t1, u2 - d * t2
    nn = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    n0, n1, n2 = u0 / nn, u1 / nn, u2 / nn
    F[n, 0, 0], F[n, 1, 0], F[n, 2, 0] = t0, t1, t2
    F[n, 0, 1] = n1 * t2 - n2 * t1          # b = n x t
    F[n, 1, 1] = n2 * t0 - n0 * t2
    F[n, 2, 1] = n0 * t1 - n1 * t0
    F[n, 0, 2], F[n, 1, 2], F[n, 2, 2] = n0, n1, n2


@njit(cache=True, error_model="numpy", inline="always")
def _put(out, n, v):
    out[n, 0], out[n, 1], out[n, 2] = v


@njit(cache=True, error_model="numpy")
def eval_stations(ct, s, r, r1, r2, r3, F, w, w1):
    """Evaluate the track at stations s (N,) in one pass.

    Outputs (each skipped when given with zero rows): r, r1, r2, r3 (N, 3)
    centerline and its s-derivatives 1..3; F (N, 3, 3) frame; w, w1 (N, 3)
    angular rate and its s-derivative. Returns the index of the first bad
    station, -1 if none.
    """
    bad = -1
    P, U, W, hp = ct.pos_coef, ct.up_coef, ct.w_coef, ct.h_pow
    for n in range(s.shape[0]):
        i, x, ok = locate(ct, s[n])
        if not ok and bad < 0:
            bad = n
        if r.shape[0]:
            _put(r, n, quintic(P, i, x, 0, hp))
        if r1.shape[0]:
            _put(r1, n, quintic(P, i, x, 1, hp))
        if r2.shape[0]:
            _put(r2, n, quintic(P, i, x, 2, hp))
        if r3.shape[0]:
            _put(r3, n, quintic(P, i, x, 3, hp))
        if F.shape[0]:
            frame_at(ct, i, x, F, n)
        if w.shape[0]:
            _put(w, n, cubic(W, i, x, 0, hp))
        if w1.shape[0]:
            _put(w1, n, cubic(W, i, x, 1, hp))
    return bad


@njit(cache=True, error_model="numpy")
def eval_rail_axis(ct, s, e, der, out):
    """Rail axis r + R e (der 0) or its s-derivative 1, 2 at stations s into out (N, 3).

    ``e`` (3,) is the rail offset in track axes (0, +-gauge/2, rail_offset);
    d(R e)/ds = R (w x e), d2(R e)/ds2 = R (w x (w x e) + w' x e) as in
    ``Track.rail_axis``. Returns the first bad station index or -1.
    """
    R = np.empty((1, 3, 3))
    e0, e1, e2 = e[0], e[1], e[2]
    bad = -1
    for n in range(s.shape[0]):
        i, x, ok = locate(ct, s[n])
        if not ok and bad < 0:
            bad = n
        frame_at(ct, i, x, R, 0)
        d0, d1, d2 = quintic(ct.pos_coef, i, x, der, ct.h_pow)
        if der == 0:
            l0, l1, l2 = e0, e1, e2
        else:
            w0, w1, w2 = cubic(ct.w_coef, i, x, 0, ct.h_pow)
            we0 = w1 * e2 - w2 * e1
            we1 = w2 * e0 - w0 * e2
            we2 = w0 * e1 - w1 * e0
            if der == 1:
                l0, l1, l2 = we0, we1, we2
            else:
                v0, v1, v2 = cubic(ct.w_coef, i, x, 1, ct.h_pow)
                l0 = (w1 * we2 - w2 * we1) + (v1 * e2 - v2 * e1)
                l1 = (w2 * we0 - w0 * we2) + (v2 * e0 - v0 * e2)
                l2 = (w0 * we1 - w1 * we0) + (v0 * e1 - v1 * e0)
        out[n, 0] = d0 + (R[0, 0, 0] * l0 + R[0, 0, 1] * l1 + R[0, 0, 2] * l2)
        out[n, 1] = d1 + (R[0, 1, 0] * l0 + R[0, 1, 1] * l1 + R[0, 1, 2] * l2)
        out[n, 2] = d2 + (R[0, 2, 0] * l0 + R[0, 2, 1] * l1 + R[0, 2, 2] * l2)
    return bad


@njit(cache=True, error_model="numpy")
def eval_point(pos_coef, h, n_intervals, closed, length, slack, s, out):
    """Centerline r(s) and unit tangent t(s) of one station into out (2, 3); returns ok.

    Takes the fields of a :class:`CompiledTrack` it needs rather than the
    tuple: unboxing one array instead of three keeps the call from Python
    near a microsecond.
    """
    i, x, ok = _locate(h, n_intervals, closed, length, slack, s)
    h_pow = np.array([1.0, h])          # h**0, h**1 are exact
    _put(out, 0, quintic(pos_coef, i, x, 0, h_pow))
    t0, t1, t2 = quintic(pos_coef, i, x, 1, h_pow)
    nt = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    out[1, 0], out[1, 1], out[1, 2] = t0 / nt, t1 / nt, t2 / nt
    return ok


# ------------------------------------------------------------- Python layer
_NONE3 = np.empty((0, 3))
_NONE33 = np.empty((0, 3, 3))


def raise_bad_station(track, s):
    """Raise the InputError for a station the kernels flagged (see module doc)."""
    s = float(s)
    if np.isfinite(s):
        track.wrap(s)                     # open track out of range: Track's own message
    raise InputError(f"station s = {s!r} m is not finite", source=track.source or track.name)


def _stations(s):
    arr = np.asarray(s, dtype=float)
    return np.ascontiguousarray(np.atleast_1d(arr).ravel()), arr.ndim == 0


def _run(track, s, **outputs):
    """eval_stations with the requested outputs; returns them in the given order."""
    arr, scalar = _stations(s)
    N = len(arr)
    full = {name: np.empty((N, 3, 3) if name == "F" else (N, 3)) for name in outputs}
    args = [full.get(name, _NONE33 if name == "F" else _NONE3)
            for name in ("r", "r1", "r2", "r3", "F", "w", "w1")]
    bad = eval_stations(track.compiled, arr, *args)
    if bad >= 0:
        raise_bad_station(track, arr[bad])
    res = [full[name][0] if scalar else full[name] for name in outputs]
    return res[0] if len(res) == 1 else tuple(res)


def compiled_position(track, s, der=0):
    """Compiled ``Track.position(s, der)`` (der 0..3): (N, 3), or (3,) for scalar s."""
    if der not in (0, 1, 2, 3):
        raise InputError(f"der = {der!r}; expected 0, 1, 2 or 3", where="position(der)")
    return _run(track, s, **{("r", "r1", "r2", "r3")[der]: True})


def compiled_frame(track, s):
    """Compiled ``Track.frame(s)``: (N, 3, 3) columns [t b n], or (3, 3)."""
    return _run(track, s, F=True)


def compiled_angular_rate(track, s, der=0):
    """Compiled ``Track.angular_rate(s, der)`` (der 0, 1) [rad/m, rad/m^2]."""
    if der not in (0, 1):
        raise InputError(f"der = {der!r}; expected 0 or 1", where="angular_rate(der)")
    return _run(track, s, **{("w", "w1")[der]: True})


def compiled_rail_axis(track, s, side, der=0):
    """Compiled ``Track.rail_axis(s, side, der)`` [m] (side "left"/"right", der 0..2)."""
    if side not in ("left", "right"):
        raise InputError(f"side = {side!r}; expected 'left' or 'right'",
                         where="rail_axis(side)")
    if der not in (0, 1, 2):
        raise InputError(f"der = {der!r}; expected 0, 1 or 2", where="rail_axis(der)")
    arr, scalar = _stations(s)
    half = 0.5 * track.gauge if side == "left" else -0.5 * track.gauge
    out = np.empty((len(arr), 3))
    bad = eval_rail_axis(track.compiled, arr, np.array([0.0, half, track.rail_offset]),
                         der, out)
    if bad >= 0:
        raise_bad_station(track, arr[bad])
    return out[0] if scalar else out


def compiled_point(track, s):
    """Centerline r(s) [m] and unit tangent t(s) of one station ``s`` [m], fast.

    ``t`` is the frame's tangent r'/|r'| (``Track.frame(s)[:, 0]``);
    ``Track.position(s, 1)`` is r' itself, of unit length only to the
    interpolation error (~1e-11).

    For callers that need one station at a time from Python (e.g. a
    constraint user function): about a microsecond per call. Returns two
    (3,) arrays (views of one (2, 3) array). Raises InputError as
    ``Track.position`` does for a station outside an open track.
    """
    ct = track.compiled
    out = np.empty((2, 3))
    if not eval_point(ct.pos_coef, ct.h, ct.n_intervals, ct.closed, ct.length, ct.slack,
                      float(s), out):
        raise_bad_station(track, s)
    return out[0], out[1]

"""The rail axis and the projection of a wheel on it (compiled, plain arrays).

The geometry half of the wheel-rail contact of
:mod:`coaster_exudyn.contact.kernel` (Zamora Agusti and Kecskemethy,
"Self-excitability of roller coaster trains along spatial trajectories",
section 2.2): the rail axis r_R(s) and its first two derivatives from the
track's quintic Hermite tables (:func:`rail_eval`, :func:`rail_coefficients`),
the orthogonal projection of a point on it (:func:`project_on_rail`, the
bogies' first warm start) and the common perpendicular of a wheel axis and
the rail axis (:func:`project_wheel_axis`, every wheel at every force call).
Vectors are 3-tuples, as in the kernel.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import vec3
from ..tracks._compiled import quintic as _quintic
from ..tracks._hermite import interval_coefficients

_add, _dot, _scale, _sub = vec3.add, vec3.dot, vec3.scale, vec3.sub


@njit(cache=True, error_model="numpy")
def rail_eval(rail, side, s, h, length, closed):
    """Rail axis position and its first two s-derivatives at centerline coordinate s.

    ``rail[side]`` is (N - 1, 6, 3): per knot interval [i h, (i + 1) h], the
    monomial coefficients of the quintic Hermite interpolant of the knots in
    the local t = s/h - i (the track's own layout,
    :func:`~coaster_exudyn.tracks._hermite.interval_coefficients`), evaluated
    by the track's compiled Horner scheme; that takes no table of basis
    functions and no floor on the hot path (0.11 us a call before, as Hermite basis times
    knot values with a floor per call, against 0.06 us, measured on this
    project's machine). Returns position, first and second derivative with
    respect to s (C2 in s) as 3-tuples. Open tracks extrapolate with the end
    polynomial (the caller checks the range).
    """
    n = rail.shape[1]
    if closed and (s < 0.0 or s >= length):
        s = s - length * math.floor(s / length)
    u = s / h
    # truncation is the floor for u >= 0, and u < 0 (before the start of
    # an open track) takes the first interval either way
    i = int(u)
    if i < 0:
        i = 0
    if i > n - 1:
        i = n - 1
    t = u - i
    C = rail[side]
    hp = (1.0, h, h * h)
    return _quintic(C, i, t, 0, hp), _quintic(C, i, t, 1, hp), _quintic(C, i, t, 2, hp)


def rail_coefficients(knots, h):
    """The tables :func:`rail_eval` reads, from knots (S, N, 9) of S curves
    (position, d/ds, d2/ds2 at s_i = i h): (S, N - 1, 6, 3) float64."""
    knots = np.asarray(knots, float)
    return np.ascontiguousarray(np.stack([
        interval_coefficients("quintic", h, k[:, 0:3], k[:, 3:6], k[:, 6:9]) for k in knots]))


@njit(cache=True, error_model="numpy")
def project_on_rail(rail, side, p, s0, h, length, closed):
    """Rail coordinate s of the orthogonal projection of point p, by Newton.

    Solves r_R'(s)^T (p - r_R(s)) = 0 from the warm start s0; converges in
    one to three iterations for the step-to-step motion of a bogie.
    """
    s = s0
    for _ in range(20):
        r, r1, r2 = rail_eval(rail, side, s, h, length, closed)
        d = _sub(p, r)
        f = _dot(r1, d)
        df = _dot(r2, d) - _dot(r1, r1)
        ds = -f / df
        if ds > 0.5:
            ds = 0.5
        elif ds < -0.5:
            ds = -0.5
        s += ds
        if abs(ds) < 1e-12:
            break
    return s


PROJECTION_TAYLOR_STEP = 1e-6
"""Largest Newton update [m] of :func:`project_wheel_axis` taken as its
last one, without evaluating the rail again (see there for the error)."""


@njit(cache=True, error_model="numpy")
def project_wheel_axis(rail, side, c, y, s0, h, length, closed):
    """Closest approach of a wheel axis (line c + lambda y) to its rail axis.

    The common perpendicular of the wheel-axis line and the rail curve
    r_R(s): the rail coordinate s solves f(s) = d_perp^T r_R'(s) = 0 with
    d = c - r_R(s), d_perp = d - (d^T y) y (the part of d across the wheel
    axis), and lambda = -d^T y. Newton from the warm start s0 (the wheel's
    value of the previous call):
    f'(s) = -(|r_R'|^2 - (r_R'^T y)^2) + d_perp^T r_R''.

    At the solution the connecting vector d_perp is normal to both the rail
    tangent and the wheel axis, so it lies along n_k = +-(t_R x y)/|t_R x y|
    and the distance |d_perp| is a function of the configuration whose
    derivative needs no term from the moving rail point or the moving normal
    (both are stationary there). That makes the penetration rate the exact
    time derivative of the penetration and the elastic parts of eqs. (1) and
    (2) conservative.

    Returns s, r_R(s), r_R'(s) and lambda [m].

    The iteration stops when the next Newton update would be below
    1e-13 (1 + |s|) m and returns the point it was evaluated at (that update
    is below round-off of s), so a converged warm start costs one rail
    evaluation: from the previous step's value the wheels of the first
    drop (0.02 m per step at 24 m/s) took one update and one check
    (measured), i.e. two evaluations instead of three. An update ds below
    :data:`PROJECTION_TAYLOR_STEP` is the last one, with the rail point
    and tangent at s + ds from the Taylor series of the evaluation just
    made (no second evaluation): Newton's error after it is
    |f''/(2 f')| ds^2, with f' ~ -1 and
    f'' = -3 r'^T r'' + 3 (r'^T y)(r''^T y) + d_perp^T r''' (r'^T r'' is
    not zero where the rails' speed along the centerline changes, in
    transitions), below 0.05 ds^2 on the demo track (|r'^T r''| up to
    0.0065 1/m, |r'''| up to 0.31 1/m^2, |d_perp| ~ 0.2 m), i.e. 5e-14 m;
    the series' errors are |r'''| ds^3/6 and |r'''| ds^2/2, below 1e-19 m
    and 2e-13: at or below the stopping test's 1e-13 (1 + |s|). That is
    the case in a Newton iteration's later force calls and in the
    Jacobian's position columns (steps of 1e-7, warm-started from the
    unperturbed projection).
    """
    s = s0
    for _ in range(30):
        r, r1, r2 = rail_eval(rail, side, s, h, length, closed)
        d = _sub(c, r)
        dy = _dot(d, y)
        dp = _sub(d, _scale(y, dy))
        f = _dot(dp, r1)
        r1y = _dot(r1, y)
        df = -(_dot(r1, r1) - r1y * r1y) + _dot(dp, r2)
        ds = -f / df
        if abs(ds) < 1e-13 * (1.0 + abs(s)):
            return s, r, r1, -dy
        if abs(ds) < PROJECTION_TAYLOR_STEP:
            # the last update: from this close, its error is below the
            # stopping test's, and Taylor's series gives the rail there
            s += ds
            r = _add(r, _scale(_add(r1, _scale(r2, 0.5 * ds)), ds))
            r1 = _add(r1, _scale(r2, ds))
            return s, r, r1, -_dot(_sub(c, r), y)
        if ds > 0.5:
            ds = 0.5
        elif ds < -0.5:
            ds = -0.5
        s += ds
    r, r1, _r2 = rail_eval(rail, side, s, h, length, closed)
    return s, r, r1, -_dot(_sub(c, r), y)

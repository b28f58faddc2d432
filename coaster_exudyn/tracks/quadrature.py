"""Gauss-Legendre quadrature on a partition into intervals (arc lengths,
heading integrals, closure gaps of the track builders).

An n-point Gauss-Legendre rule integrates polynomials of degree 2n - 1
exactly on each interval (Abramowitz and Stegun, "Handbook of Mathematical
Functions", 1964, 25.4.29); the builders use n = :data:`GAUSS_POINTS` on
intervals short against the length over which the integrands change, so the
error is far below the knot data's rounding.
"""
from __future__ import annotations

import numpy as np

GAUSS_POINTS = 6
"""Points per interval [-]: exact for polynomials of degree 11."""


def gauss_legendre(n: int = GAUSS_POINTS):
    """Nodes xi and weights w of the n-point rule on [-1, 1] (each (n,))."""
    return np.polynomial.legendre.leggauss(n)


def points_in(lo, width, n: int = GAUSS_POINTS):
    """Gauss points in the intervals [lo, lo + width], shape (m, n).

    ``lo`` (m,) and ``width`` (m,) or a scalar, any unit; the integral of f
    over interval i is ``width_i / 2 * sum_g w_g f(points[i, g])`` with the
    weights w of :func:`gauss_legendre`.
    """
    xi, _ = gauss_legendre(n)
    lo = np.asarray(lo, dtype=float)
    width = np.asarray(width, dtype=float)
    if width.ndim:
        width = width[:, None]
    return lo[:, None] + width * (xi + 1) / 2

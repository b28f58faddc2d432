"""Hermite interpolation kernels on uniform knots (plain arrays, vectorized).

Quintic Hermite interpolation of a value with its first and second
derivatives at both ends of an interval gives a C2 curve; cubic Hermite of a
value and its first derivative gives a C1 curve. Basis polynomials as in
e.g. D. Eberly, "Hermite interpolation" / standard numerical analysis texts
(the unique polynomial of degree 5 matching p, p', p'' at x = 0 and x = 1).
"""
from __future__ import annotations

import numpy as np

# Rows: basis polynomial; columns: coefficient of x^0 .. x^5.
# Order of the rows: p0, p0', p0'', p1, p1', p1'' (derivatives in x).
_QUINTIC = np.array([
    [1, 0, 0, -10, 15, -6],
    [0, 1, 0, -6, 8, -3],
    [0, 0, 0.5, -1.5, 1.5, -0.5],
    [0, 0, 0, 10, -15, 6],
    [0, 0, 0, -4, 7, -3],
    [0, 0, 0, 0.5, -1.0, 0.5],
], dtype=float)

# Order: p0, p0', p1, p1' ; coefficients of x^0 .. x^3.
_CUBIC = np.array([
    [1, 0, -3, 2],
    [0, 1, -2, 1],
    [0, 0, 3, -2],
    [0, 0, -1, 1],
], dtype=float)


def _derived(coeffs: np.ndarray, der: int) -> np.ndarray:
    """Coefficient matrix of the ``der``-th derivative of each basis row."""
    c = coeffs.copy()
    for _ in range(der):
        k = np.arange(1, c.shape[1])
        c = np.concatenate([c[:, 1:] * k, np.zeros((c.shape[0], 1))], axis=1)
    return c


_QUINTIC_D = [_derived(_QUINTIC, d) for d in range(6)]
_CUBIC_D = [_derived(_CUBIC, d) for d in range(4)]


def _basis(table, x: np.ndarray, der: int) -> np.ndarray:
    c = table[der]
    powers = x[:, None] ** np.arange(c.shape[1])[None, :]
    return powers @ c.T          # (N, nbasis)


def quintic(i0, i1, x, h, p, dp, ddp, der=0):
    """Quintic Hermite value (or derivative ``der`` in s) on uniform knots.

    Parameters
    ----------
    i0, i1 : int arrays (N,)
        Knot indices of the interval ends.
    x : array (N,)
        Local coordinate in [0, 1].
    h : float
        Knot spacing [m].
    p, dp, ddp : arrays (M, k)
        Knot values and their first and second derivatives in s.
    """
    B = _basis(_QUINTIC_D, x, der)
    out = (B[:, 0:1] * p[i0] + B[:, 1:2] * (h * dp[i0]) + B[:, 2:3] * (h * h * ddp[i0])
           + B[:, 3:4] * p[i1] + B[:, 4:5] * (h * dp[i1]) + B[:, 5:6] * (h * h * ddp[i1]))
    return out / h ** der if der else out


def cubic(i0, i1, x, h, p, dp, der=0):
    """Cubic Hermite value (or derivative ``der`` in s) on uniform knots."""
    B = _basis(_CUBIC_D, x, der)
    out = (B[:, 0:1] * p[i0] + B[:, 1:2] * (h * dp[i0])
           + B[:, 2:3] * p[i1] + B[:, 3:4] * (h * dp[i1]))
    return out / h ** der if der else out


def interval_coefficients(kind, h, p, dp, ddp=None, closed=False):
    """Monomial coefficients per knot interval, shape (n_intervals, degree+1, k).

    Interval i spans knots i and i+1 (knot 0 again after the last one when
    ``closed``). The polynomial in the local x in [0, 1] is
    sum_j C[i, j] x^j; derivatives in s follow from :func:`evaluate`.
    """
    nxt = np.roll(np.arange(len(p)), -1) if closed else np.arange(1, len(p))
    cur = np.arange(len(p)) if closed else np.arange(len(p) - 1)
    if kind == "quintic":
        D = np.stack([p[cur], h * dp[cur], h * h * ddp[cur],
                      p[nxt], h * dp[nxt], h * h * ddp[nxt]], axis=1)
        basis = _QUINTIC
    else:
        D = np.stack([p[cur], h * dp[cur], p[nxt], h * dp[nxt]], axis=1)
        basis = _CUBIC
    # C[i] = basis^T D[i] for every interval: a batched matrix product
    # (6 ms for the 23600 intervals of the demo's rail tables, against 24 ms
    # for the same sum as np.einsum "jp,ijk->ipk")
    return np.matmul(basis.T, D)


def evaluate(C, i0, x, h, der=0):
    """Horner evaluation of gathered interval polynomials (``der``-th s-derivative)."""
    c = C[i0]                       # (N, degree+1, k)
    deg = c.shape[1] - 1
    if der > deg:
        return np.zeros((len(i0), c.shape[2]))
    xs = x[:, None]
    fac = [1.0] * (deg + 1)
    for j in range(deg + 1):
        f = 1.0
        for m in range(der):
            f *= (j - m)
        fac[j] = f
    out = c[:, deg] * fac[deg]
    for j in range(deg - 1, der - 1, -1):
        out = out * xs + c[:, j] * fac[j]
    return out / h ** der if der else out

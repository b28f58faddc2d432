"""Kalker's linear creep coefficients c11, c22, c23.

Kalker's linear theory of rolling contact (no slip anywhere in the contact
ellipse, small creepages) gives the tangential forces on an elliptic contact
with semi-axes ``a`` (rolling direction) and ``b`` (lateral) as

    F_x = G c^2 c11 xi_x,
    F_y = G c^2 (c22 xi_y + c c23 phi),      c = sqrt(a b),

with combined shear modulus ``G`` [Pa], creepages xi_x, xi_y [-] and spin
phi [1/m]. The sign (force against the slip) is applied by the caller
(see :mod:`coaster_exudyn.contact.polach`).

The coefficients are tabulated against g = min(a/b, b/a) for Poisson's ratio
nu = 0, 0.25 and 0.5, separately for a/b < 1 and a/b > 1. The values below
are those of Kalker's table (Kalker 1967, thesis; repeated in the
appendix tables of Kalker 1990; reproduced in Johnson 1985, section 8.2,
and Garg & Dukkipati 1984, chapter 5). They were entered by hand; the
tests check the circle row against the familiar values, the g -> 0 limits
and the monotonicity of every row and column. The g -> 0 row for a/b -> 0 is Kalker's closed-form limit
c11 = pi^2 / (4 (1 - nu)), c22 = pi^2 / 4, c23 -> 0 (c23 ~ sqrt(g)).

Interpolation: piecewise linear in the abscissa u = a/b (a/b <= 1) or
u = 2 - b/a (a/b >= 1), which runs monotonically from 0 (a/b -> 0) through
1 (circle) to 1.9 (a/b = 10); then linear in nu between the three tabulated
ratios. Outside the table the ellipse ratio is clamped to [0, 10] (a/b > 10
is far outside a coaster running-wheel contact, whose a/b is about 1 to 2)
and nu to [0, 0.5]. Linear interpolation in nu reproduces the exact 1/(1-nu)
law of c11 at g = 0 within 1.1 % at nu = 0.48 (the polyurethane tread).

References
----------
Kalker, J. J. (1967). On the rolling contact of two elastic bodies in the
presence of dry friction. Doctoral thesis, Delft University of Technology.
Kalker, J. J. (1990). Three-dimensional elastic bodies in rolling contact.
Kluwer, Dordrecht (appendix: tables of the creepage coefficients).
Johnson, K. L. (1985). Contact mechanics. Cambridge University Press,
section 8.2 (Kalker's coefficients).
Garg, V. K., Dukkipati, R. V. (1984). Dynamics of railway vehicle systems.
Academic Press, chapter 5.
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: Tabulated Poisson's ratios [-].
KALKER_NU = np.array([0.0, 0.25, 0.5])

#: Abscissa u of the table rows: u = a/b for a/b <= 1, u = 2 - b/a for
#: a/b >= 1. Row u = 0 is Kalker's a/b -> 0 limit.
KALKER_U = np.array([
    0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9,   # g = a/b
    1.0,                                                # circle
    1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9,        # g = b/a = 2 - u
])

_PI2_4 = np.pi ** 2 / 4.0

# Columns: nu = 0, 0.25, 0.5. Rows as KALKER_U.
#: c11 (longitudinal) [-], Kalker's table.
KALKER_C11 = np.array([
    [_PI2_4, _PI2_4 / 0.75, _PI2_4 / 0.5],
    [2.51, 3.31, 4.85],
    [2.59, 3.37, 4.81],
    [2.68, 3.44, 4.80],
    [2.78, 3.53, 4.82],
    [2.88, 3.62, 4.83],
    [2.98, 3.72, 4.91],
    [3.09, 3.81, 4.97],
    [3.19, 3.91, 5.05],
    [3.29, 4.01, 5.12],
    [3.40, 4.12, 5.20],
    [3.51, 4.22, 5.30],
    [3.65, 4.36, 5.42],
    [3.82, 4.54, 5.58],
    [4.06, 4.78, 5.80],
    [4.37, 5.10, 6.11],
    [4.84, 5.57, 6.57],
    [5.57, 6.34, 7.34],
    [6.96, 7.78, 8.82],
    [10.7, 11.7, 12.9],
])

#: c22 (lateral) [-], Kalker's table.
KALKER_C22 = np.array([
    [_PI2_4, _PI2_4, _PI2_4],
    [2.51, 2.52, 2.53],
    [2.59, 2.63, 2.66],
    [2.68, 2.75, 2.81],
    [2.78, 2.88, 2.98],
    [2.88, 3.01, 3.14],
    [2.98, 3.14, 3.31],
    [3.09, 3.28, 3.48],
    [3.19, 3.41, 3.65],
    [3.29, 3.54, 3.82],
    [3.40, 3.67, 3.98],
    [3.51, 3.81, 4.16],
    [3.65, 3.99, 4.39],
    [3.82, 4.21, 4.67],
    [4.06, 4.50, 5.04],
    [4.37, 4.90, 5.56],
    [4.84, 5.48, 6.31],
    [5.57, 6.40, 7.51],
    [6.96, 8.14, 9.79],
    [10.7, 12.8, 16.0],
])

#: c23 (lateral force from spin) [-], Kalker's table.
KALKER_C23 = np.array([
    [0.0, 0.0, 0.0],
    [0.334, 0.473, 0.731],
    [0.483, 0.603, 0.809],
    [0.607, 0.715, 0.889],
    [0.720, 0.823, 0.977],
    [0.827, 0.929, 1.07],
    [0.930, 1.03, 1.18],
    [1.03, 1.14, 1.29],
    [1.13, 1.25, 1.40],
    [1.23, 1.36, 1.51],
    [1.33, 1.47, 1.63],
    [1.44, 1.59, 1.77],
    [1.58, 1.75, 1.94],
    [1.76, 1.95, 2.18],
    [2.01, 2.23, 2.50],
    [2.35, 2.62, 2.96],
    [2.88, 3.24, 3.70],
    [3.79, 4.32, 5.01],
    [5.72, 6.63, 7.89],
    [12.2, 14.6, 18.0],
])


@njit(cache=True, error_model="numpy")
def ellipse_abscissa(a_over_b):
    """Table abscissa u [-] of an ellipse ratio a/b [-] (clamped to [0, 10])."""
    r = a_over_b
    if r <= 0.0:
        return 0.0
    if r <= 1.0:
        return r
    if r >= 10.0:
        return 1.9
    return 2.0 - 1.0 / r


@njit(cache=True, error_model="numpy")
def _interp_table(table, u, nu):
    n = KALKER_U.shape[0]
    # Rows are equally spaced by 0.1 in u: the index is found by arithmetic.
    x = u * 10.0
    i = int(x)
    if i >= n - 1:
        i = n - 2
    if i < 0:
        i = 0
    tu = x - i
    if tu > 1.0:
        tu = 1.0
    if nu <= 0.0:
        j = 0
        tn = 0.0
    elif nu >= 0.5:
        j = 1
        tn = 1.0
    elif nu < 0.25:
        j = 0
        tn = nu / 0.25
    else:
        j = 1
        tn = (nu - 0.25) / 0.25
    v00 = table[i, j]
    v01 = table[i, j + 1]
    v10 = table[i + 1, j]
    v11 = table[i + 1, j + 1]
    v0 = v00 + tn * (v01 - v00)
    v1 = v10 + tn * (v11 - v10)
    return v0 + tu * (v1 - v0)


@njit(cache=True, error_model="numpy")
def kalker_coefficients(a_over_b, nu):
    """Kalker's creep coefficients for one contact ellipse.

    Parameters
    ----------
    a_over_b : float
        Ratio of the semi-axis in the rolling (heading) direction to the
        lateral semi-axis [-]; clamped to [0, 10].
    nu : float
        Combined Poisson's ratio of the two bodies [-] (see
        :func:`coaster_exudyn.contact.hertz.combined_elastic_constants`);
        clamped to [0, 0.5].

    Returns
    -------
    c11, c22, c23 : float
        Longitudinal, lateral and lateral-spin coefficients [-].
    """
    u = ellipse_abscissa(a_over_b)
    return (_interp_table(KALKER_C11, u, nu),
            _interp_table(KALKER_C22, u, nu),
            _interp_table(KALKER_C23, u, nu))


def kalker_coefficients_array(a_over_b, nu):
    """Vectorized :func:`kalker_coefficients` on broadcastable arrays.

    Returns three arrays c11, c22, c23 [-] of the broadcast shape.
    """
    r, n = np.broadcast_arrays(np.asarray(a_over_b, dtype=float),
                               np.asarray(nu, dtype=float))
    out = np.empty((3,) + r.shape)
    flat_r, flat_n = r.ravel(), n.ravel()
    res = out.reshape(3, -1)
    for k in range(flat_r.size):
        res[:, k] = kalker_coefficients(flat_r[k], flat_n[k])
    return out[0], out[1], out[2]

"""Creepages of a wheel-rail contact (the paper's section 2.2).

Contact frame of the paper: n_k = (t_R x y_w) / |t_R x y_w| (normal, from the
rail towards the wheel for the force law of eq. (1) to push the wheel off
the rail), heading h = y_w x n_k, and lateral l = n_k x h, which equals the
wheel axis y_w because n_k is perpendicular to y_w. (h, l, n_k) is a
right-handed orthonormal frame.

The slip velocity v_k of the wheel material point at the contact (relative
to the rail, which is fixed) and the wheel angular velocity omega are
divided by the tangential speed V = |v_w - (v_w . n_k) n_k| of the wheel
centre (the paper's |proj_{n_k} v_w|):

    sx = v_k . h / V,    sy = v_k . l / V,    psi = omega . n_k / V.

Regularization at standstill
----------------------------
V is replaced by V_reg = sqrt(V^2 + v_eps^2) with v_eps = 0.1 m/s by
default. The square root is smooth (unlike max(V, v_eps)), which the
implicit integrator's Newton iteration prefers; it never divides by less
than v_eps, so the creepages stay finite at V = 0; and its relative effect
at ride speeds is v_eps^2 / (2 V^2): 0.5 % at the 1 m/s of a station or
lift, 2e-4 at 5 m/s. At V -> 0 the creepage becomes s = v_slip / v_eps, so
Polach's law becomes a damper: F = d v_slip with
d = G a b c11 / v_eps [N s/m] (c22 laterally) for small slip, saturating at
Q mu once v_slip exceeds about Q mu v_eps / (G a b c11) (a few mm/s for
the default running wheel). There is thus no force spike at standstill: the
force is bounded by Q mu at any speed and becomes a viscously regularized
Coulomb friction that holds a train standing on a slope with a creep speed
of (slope force) / d. See :func:`standstill_damping`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Speed [m/s] below which the creepage denominator is regularized.
DEFAULT_V_EPS = 0.1


@njit(cache=True, error_model="numpy")
def regularized_speed(V, v_eps):
    """sqrt(V^2 + v_eps^2) [m/s]: the creepage denominator, >= v_eps."""
    return math.sqrt(V * V + v_eps * v_eps)


@njit(cache=True, error_model="numpy")
def tangential_speed(v_w, n_k):
    """|v_w - (v_w . n_k) n_k| [m/s] of the wheel-centre velocity v_w (3,) [m/s]."""
    vn = v_w[0] * n_k[0] + v_w[1] * n_k[1] + v_w[2] * n_k[2]
    t0 = v_w[0] - vn * n_k[0]
    t1 = v_w[1] - vn * n_k[1]
    t2 = v_w[2] - vn * n_k[2]
    return math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)


@njit(cache=True, error_model="numpy")
def creepages(v_k, omega, n_k, h, V, v_eps):
    """Longitudinal, lateral and spin creepage of one contact.

    Parameters
    ----------
    v_k : (3,) float array
        Velocity of the wheel material point at the contact [m/s] (the slip
        velocity, the rail being fixed), world axes.
    omega : (3,) float array
        Wheel angular velocity [rad/s], world axes.
    n_k, h : (3,) float array
        Contact normal and heading unit vectors [-], world axes.
    V : float
        Tangential speed of the wheel centre [m/s] (see
        :func:`tangential_speed`), >= 0.
    v_eps : float
        Regularization speed [m/s], > 0 (default :data:`DEFAULT_V_EPS`).

    Returns
    -------
    sx, sy : float
        Creepages along h and along l = n_k x h [-].
    psi : float
        Spin creepage about n_k [1/m].
    """
    l0 = n_k[1] * h[2] - n_k[2] * h[1]
    l1 = n_k[2] * h[0] - n_k[0] * h[2]
    l2 = n_k[0] * h[1] - n_k[1] * h[0]
    inv = 1.0 / regularized_speed(V, v_eps)
    vh = v_k[0] * h[0] + v_k[1] * h[1] + v_k[2] * h[2]
    vl = v_k[0] * l0 + v_k[1] * l1 + v_k[2] * l2
    wn = omega[0] * n_k[0] + omega[1] * n_k[1] + omega[2] * n_k[2]
    return vh * inv, vl * inv, wn * inv


def creepages_array(v_k, omega, n_k, h, V, v_eps=DEFAULT_V_EPS):
    """:func:`creepages` for stacks: vectors (N, 3), V (N,); returns three (N,) arrays."""
    v_k, omega, n_k, h = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (v_k, omega, n_k, h))
    V = np.broadcast_to(np.asarray(V, dtype=float), (v_k.shape[0],))
    out = np.empty((3, v_k.shape[0]))
    for i in range(v_k.shape[0]):
        out[:, i] = creepages(v_k[i], omega[i], n_k[i], h[i], V[i], float(v_eps))
    return out[0], out[1], out[2]


def standstill_damping(G, a, b, c_jj, v_eps=DEFAULT_V_EPS):
    """Viscous coefficient G a b c_jj / v_eps [N s/m] of the creep force at V = 0.

    Valid for slip velocities well below Q mu v_eps / (G a b c_jj), where
    Polach's force is still linear in the creepage (kA = kS = 1; multiply by
    (kA + kS)/2 otherwise).
    """
    return G * a * b * c_jj / v_eps

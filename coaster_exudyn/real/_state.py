"""Compiled read-out of the rigid bodies' state from Exudyn's coordinate vectors.

Every output step needs, per body, the rotation, the CM velocity, the energies
and, for the cars, the felt CM acceleration. Reading them through
``GetNodeOutput`` costs four Python calls per body and numpy overhead; here
they come from the system vectors q, q_t, q_tt in one call. For Euler
parameters p, omega = G(p) p_t and, G being linear in p, alpha = G(p) p_tt
(G(p_t) p_t = 0; Nikravesh 1988, sect. 6.3).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..contact.kernel import add3 as _add, cross3 as _cross, dot3 as _dot, ep_G, ep_rotation
from ..contact.kernel import matvec3 as _mv, row3 as _row3


@njit(cache=True, error_model="numpy")
def _body(q, qt, qtt, qref, o):
    x = (qref[o] + q[o], qref[o + 1] + q[o + 1], qref[o + 2] + q[o + 2])
    p0 = qref[o + 3] + q[o + 3]; p1 = qref[o + 4] + q[o + 4]
    p2 = qref[o + 5] + q[o + 5]; p3 = qref[o + 6] + q[o + 6]
    R = ep_rotation(p0, p1, p2, p3)
    G = ep_G(p0, p1, p2, p3)
    w = (G[0] * qt[o + 3] + G[1] * qt[o + 4] + G[2] * qt[o + 5] + G[3] * qt[o + 6],
         G[4] * qt[o + 3] + G[5] * qt[o + 4] + G[6] * qt[o + 5] + G[7] * qt[o + 6],
         G[8] * qt[o + 3] + G[9] * qt[o + 4] + G[10] * qt[o + 5] + G[11] * qt[o + 6])
    al = (G[0] * qtt[o + 3] + G[1] * qtt[o + 4] + G[2] * qtt[o + 5] + G[3] * qtt[o + 6],
          G[4] * qtt[o + 3] + G[5] * qtt[o + 4] + G[6] * qtt[o + 5] + G[7] * qtt[o + 6],
          G[8] * qtt[o + 3] + G[9] * qtt[o + 4] + G[10] * qtt[o + 5] + G[11] * qtt[o + 6])
    v = (qt[o], qt[o + 1], qt[o + 2])
    a = (qtt[o], qtt[o + 1], qtt[o + 2])
    return x, R, v, w, a, al


@njit(cache=True, error_model="numpy")
def energies(q, qt, qref, offsets, mass, com, inertia, g0):
    """Kinetic and potential energy [J] of rigid bodies with Euler parameters.

    ``offsets[i]``: first ODE2 index of body i; ``com`` (nb, 3) CM in body
    axes; ``inertia`` (nb, 9) about the CM in body axes, row major.
    """
    T = 0.0
    V = 0.0
    for i in range(offsets.shape[0]):
        x, R, v, w, _a, _al = _body(q, qt, qt, qref, offsets[i])
        rc = _mv(R, _row3(com[i], 0))
        vc = _add(v, _cross(w, rc))
        # body-axis angular velocity R^T w
        wl = (R[0] * w[0] + R[3] * w[1] + R[6] * w[2], R[1] * w[0] + R[4] * w[1] + R[7] * w[2],
              R[2] * w[0] + R[5] * w[1] + R[8] * w[2])
        Jw = _mv((inertia[i, 0], inertia[i, 1], inertia[i, 2], inertia[i, 3], inertia[i, 4],
                  inertia[i, 5], inertia[i, 6], inertia[i, 7], inertia[i, 8]), wl)
        T += 0.5 * mass[i] * _dot(vc, vc) + 0.5 * _dot(wl, Jw)
        V += mass[i] * g0 * (x[2] + rc[2])
    return T, V


@njit(cache=True, error_model="numpy")
def felt_acceleration(q, qt, qtt, qref, offsets, com, g0, out):
    """Felt CM acceleration R^T (a_CM + g0 e_z) / g0 [g] of bodies into out (nb, 3)."""
    for i in range(offsets.shape[0]):
        _x, R, _v, w, a, al = _body(q, qt, qtt, qref, offsets[i])
        rc = _mv(R, _row3(com[i], 0))
        acm = _add(a, _add(_cross(al, rc), _cross(w, _cross(w, rc))))
        f = (acm[0], acm[1], acm[2] + g0)
        out[i, 0] = (R[0] * f[0] + R[3] * f[1] + R[6] * f[2]) / g0
        out[i, 1] = (R[1] * f[0] + R[4] * f[1] + R[7] * f[2]) / g0
        out[i, 2] = (R[2] * f[0] + R[5] * f[1] + R[8] * f[2]) / g0


@njit(cache=True, error_model="numpy")
def car_motion(q, qt, qtt, qref, offsets, com, g0, felt, omega, alpha):
    """Felt CM load [g] (as :func:`felt_acceleration`), angular velocity [rad/s]
    and angular acceleration [rad/s^2] of bodies, all in body axes, into
    ``felt``, ``omega`` and ``alpha`` (nb, 3): what seat loads are built from
    (:func:`coaster_exudyn.ideal.gloads.seat_felt_gloads`)."""
    felt_acceleration(q, qt, qtt, qref, offsets, com, g0, felt)
    for i in range(offsets.shape[0]):
        _x, R, _v, w, _a, al = _body(q, qt, qtt, qref, offsets[i])
        for k in range(3):
            omega[i, k] = R[k] * w[0] + R[3 + k] * w[1] + R[6 + k] * w[2]
            alpha[i, k] = R[k] * al[0] + R[3 + k] * al[1] + R[6 + k] * al[2]

"""Rolling resistance of the running wheel by offsetting the normal force.

The paper (section 2.2) applies a rolling resistance torque by moving the
point of application of F_N along the heading h: hysteresis of the
polyurethane tread shifts the contact pressure towards the leading edge. An
offset e [m] ahead of the contact point gives, about the wheel centre,

    M = (e h) x (F_N n_k) = e F_N (h x n_k) = -e F_N y_w,

since h = y_w x n_k: a torque -e F_N about the wheel axis, opposing forward
rolling (for n_k from the rail towards the wheel, as eq. (1) needs). The
equivalent resisting force at the contact is e F_N / R_w, so the rolling
resistance coefficient is c_rr = e / R_w.

Coaster101 ("Wheel design") reports rolling resistance of polyurethane
coaster wheels of 0.009 to 0.018 of the wheel load; the middle of that band,
c_rr = 0.0135 (e = 1.35 mm for R_w = 0.1 m), is kept here as a named
reference value (:data:`C_RR_COASTER101_MID`), not as a default: a train
file gives its own coefficient.

One quantity, two forms: a wheel type gives either c_rr or e, and the other
follows from R_w (:func:`offset_from_coefficient`,
:func:`coefficient_from_offset`). The ideal ride uses c_rr, the real
system's contact kernel e.

Direction smoothing: the offset must follow the rolling direction, which
reverses when a train rolls back (lift failure, shuttle coasters). The sign
is smoothed as tanh(V / v_eps) with the signed rolling speed V along h and
v_eps = 0.1 m/s (as for the creepages): above 0.3 m/s the torque is within
0.5 % of its full value, and at standstill it goes to zero continuously
instead of chattering between +-e F_N, which would otherwise stall the
implicit integrator's Newton iteration. The power M omega is <= 0 whenever
omega has the sign of V (rolling), so the law only dissipates.

References
----------
Coaster101, "Wheel design" (polyurethane coaster wheels, rolling resistance
0.009 to 0.018 of the wheel load).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..schema import Range

#: Rolling resistance coefficient c_rr = F_rr / F_N [-], middle of
#: 0.009-0.018 (Coaster101, "Wheel design"): a reference value, no default.
C_RR_COASTER101_MID = 0.0135

#: Allowed values of the two forms (the train file reader uses them).
RANGES = {
    "rolling_resistance": Range(0.0, 0.1, unit="[-] (c_rr = e / R_w)"),
    "rolling_offset": Range(0.0, 0.05, unit="[m] (e = c_rr R_w)"),
}

#: Smoothing speed of the rolling direction [m/s].
DEFAULT_V_EPS = 0.1


def offset_from_coefficient(c_rr: float, wheel_radius: float) -> float:
    """Offset e = c_rr R_w [m] giving rolling resistance c_rr [-] at radius R_w [m]."""
    return c_rr * wheel_radius


def coefficient_from_offset(e: float, wheel_radius: float) -> float:
    """Coefficient c_rr = e / R_w [-] of the offset e [m] at radius R_w [m]."""
    return e / wheel_radius


@njit(cache=True, error_model="numpy")
def rolling_resistance_offset(e, V, v_eps):
    """Signed offset of F_N along h [m]: e tanh(V / v_eps).

    ``e`` offset [m] >= 0; ``V`` signed rolling speed along h [m/s];
    ``v_eps`` smoothing speed [m/s] > 0.
    """
    return e * math.tanh(V / v_eps)


@njit(cache=True, error_model="numpy")
def rolling_resistance_torque(F_N, e, V, v_eps):
    """Rolling resistance torque about the wheel axis y_w [N m].

    Parameters
    ----------
    F_N : float
        Normal force magnitude [N] (<= 0: no contact, no torque).
    e : float
        Offset of F_N along h [m].
    V : float
        Signed rolling speed along h [m/s] (e.g. the wheel-centre velocity
        along h, or omega . y_w R_w).
    v_eps : float
        Direction smoothing speed [m/s].

    Returns
    -------
    M : float
        -e F_N tanh(V / v_eps): the torque on the wheel about +y_w.
    """
    if F_N <= 0.0:
        return 0.0
    return -F_N * rolling_resistance_offset(e, V, v_eps)


def rolling_resistance_torques(F_N, e, V, v_eps=DEFAULT_V_EPS):
    """Vectorized :func:`rolling_resistance_torque` (numpy, same formula)."""
    F_N = np.asarray(F_N, dtype=float)
    return np.where(F_N > 0.0, -F_N * e * np.tanh(np.asarray(V, dtype=float) / v_eps), 0.0)

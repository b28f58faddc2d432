"""Normal wheel-rail contact laws of the paper, eqs. (1) and (2).

Zamora Agusti and Kecskemethy, "Self-excitability of roller coaster trains
along spatial trajectories", section 2.2:

- Running wheels (polyurethane tread on the rail tube), eq. (1)::

      F_N = k delta^n + c delta^(n-1) delta_dot     for delta > 0, else 0

  a Hunt-Crossley-like law whose damping grows with the indentation, so the
  force is continuous at first contact (no force jump at delta = 0 for n > 1).
- Side (guide) and upstop wheels (shock absorber), eq. (2), Kelvin-Voigt
  with the absorber's initial compression delta_0::

      F_N = k (delta + delta_0) + c delta_dot       for delta + delta_0 > 0, else 0

Both laws as written can return a *tensile* force when the wheel separates
fast (delta_dot strongly negative). A wheel cannot pull on the rail, so the
force is clipped at zero; this is the usual treatment of compliant contact
laws (Flores et al., "Contact force models for multibody dynamics", Springer
2016, sect. 3). The clipped part does no work, which the energy tests see.

delta [m] is the penetration (wheel-axis to rail-axis distance subtracted
from R_w + R_R), delta_dot [m/s] its rate. Each function returns
(force [N], elastic energy [J]); the energy is the potential of the elastic
part, measured from the unloaded state, so that T + V + E_elastic is
conserved when c = 0.
"""
from __future__ import annotations

import math

import numpy as np

from numba import njit

from ..errors import InputError
from ..schema import Range, check_number

RUNNING = 0
"""Wheel type code of running wheels (eq. 1)."""
SIDE = 1
"""Wheel type code of side (guide) wheels (eq. 2)."""
UPSTOP = 2
"""Wheel type code of upstop wheels (eq. 2)."""

WHEEL_TYPE_NAMES = ("running", "side", "upstop")
"""Wheel type names in code order: ``WHEEL_TYPE_NAMES[RUNNING] == "running"``."""
WHEEL_TYPE_CODES = {name: code for code, name in enumerate(WHEEL_TYPE_NAMES)}
"""Name -> code (0 running, 1 side, 2 upstop), the one table of the codes
used by the train's wheel table and the contact kernel."""

LAW_OF_TYPE = {"running": "power", "side": "kelvin_voigt", "upstop": "kelvin_voigt"}
"""The law :func:`normal_force` applies to each wheel type: eq. (1)
("power") for running wheels, eq. (2) ("kelvin_voigt") for the others."""

#: Allowed parameter values of eqs. (1) and (2) (the train file reader uses them).
RANGES = {
    "k": Range(0.0, 1e12, lo_open=True, unit="[N/m^n]"),
    "c": Range(0.0, 1e9, unit="[N s/m^n]"),
    "exponent": Range(1.0, 3.0, unit="[-]"),
    # eq. (2): > 0 a preload, < 0 a clearance (the wheel touches after -delta_0)
    "delta_0": Range(-0.05, 0.05, unit="[m]"),
}


def check_law(wheel_type: str, law: str, k, c, exponent, delta_0, source=None,
              where: str = "wheel_type") -> None:
    """Validate one wheel type's normal-law parameters against :data:`RANGES`.

    ``law`` must be the one the kernel applies to ``wheel_type``
    (:data:`LAW_OF_TYPE`), eq. (2) needs exponent 1, and eq. (1) has no
    preload (delta_0 = 0), so that no value in a file is silently ignored.
    """
    for key, value in (("k", k), ("c", c), ("exponent", exponent), ("delta_0", delta_0)):
        check_number(value, RANGES[key], source, f"{where}.{key}")
    expected = LAW_OF_TYPE[wheel_type]
    if law != expected:
        raise InputError(f"{law!r}: {wheel_type} wheels follow {expected!r} "
                         f"({'eq. (1)' if expected == 'power' else 'eq. (2)'})",
                         source, f"{where}.law")
    if law == "kelvin_voigt" and exponent != 1.0:
        raise InputError(f"value {exponent!r} out of range [1, 1] [-]: eq. (2) is linear",
                         source, f"{where}.exponent")
    if law == "power" and delta_0 != 0.0:
        raise InputError(f"value {delta_0!r} out of range [0, 0] [m]: eq. (1) has no preload",
                         source, f"{where}.delta_0")


@njit(cache=True, error_model="numpy")
def running_wheel_force(delta, delta_dot, k, c, n):
    """Eq. (1): PU running-wheel normal force and its elastic energy.

    Parameters
    ----------
    delta : float
        Penetration [m]; positive in contact.
    delta_dot : float
        Penetration rate [m/s].
    k : float
        Stiffness coefficient [N/m^n].
    c : float
        Damping coefficient [N s/m^n].
    n : float
        Exponent [-], n >= 1.

    Returns
    -------
    force : float
        Normal force [N], >= 0.
    energy : float
        Elastic energy k delta^(n+1)/(n+1) [J].
    """
    if delta <= 0.0:
        return 0.0, 0.0
    # delta^(n - 1); the Hertz exponent 3/2 by a square root, which is
    # correctly rounded and about 35 ns cheaper a call than pow (the
    # running wheels of every shipped train use it)
    if n == 1.5:
        dn1 = math.sqrt(delta)
    else:
        dn1 = delta ** (n - 1.0)
    f = k * dn1 * delta + c * dn1 * delta_dot
    if f < 0.0:
        f = 0.0
    return f, k * dn1 * delta * delta / (n + 1.0)


@njit(cache=True, error_model="numpy")
def absorber_wheel_force(delta, delta_dot, k, c, delta_0):
    """Eq. (2): Kelvin-Voigt side/upstop wheel force with preload delta_0.

    Parameters
    ----------
    delta : float
        Penetration [m] relative to the nominal (preloaded) position.
    delta_dot : float
        Penetration rate [m/s].
    k : float
        Absorber stiffness [N/m].
    c : float
        Absorber damping [N s/m].
    delta_0 : float
        Initial compression of the absorber [m].

    Returns
    -------
    force : float
        Normal force [N], >= 0.
    energy : float
        Elastic energy k (delta + delta_0)^2 / 2 [J].
    """
    d = delta + delta_0
    if d <= 0.0:
        return 0.0, 0.0
    f = k * d + c * delta_dot
    if f < 0.0:
        f = 0.0
    return f, 0.5 * k * d * d


@njit(cache=True, error_model="numpy")
def normal_force(wheel_type, delta, delta_dot, k, c, exponent, delta_0):
    """Dispatch on the wheel type code: eq. (1) for RUNNING, eq. (2) otherwise.

    ``exponent`` n [-] is eq. (1)'s (running wheels), ``delta_0`` [m] eq.
    (2)'s preload (side and upstop wheels); each law ignores the other's.
    """
    if wheel_type == RUNNING:
        return running_wheel_force(delta, delta_dot, k, c, exponent)
    return absorber_wheel_force(delta, delta_dot, k, c, delta_0)


def normal_forces(wheel_type, delta, delta_dot, k, c, exponent, delta_0):
    """Vectorized :func:`normal_force` on arrays (for tests and plots)."""
    arrays = np.broadcast_arrays(np.asarray(wheel_type), np.asarray(delta, float),
                                 np.asarray(delta_dot, float), np.asarray(k, float),
                                 np.asarray(c, float), np.asarray(exponent, float),
                                 np.asarray(delta_0, float))
    out_f = np.empty(arrays[0].shape)
    out_e = np.empty(arrays[0].shape)
    for idx in np.ndindex(out_f.shape):
        out_f[idx], out_e[idx] = normal_force(int(arrays[0][idx]), *(float(a[idx]) for a in arrays[1:]))
    return out_f, out_e

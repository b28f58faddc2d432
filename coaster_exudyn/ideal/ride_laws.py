"""Non-conservative force laws of the ideal (one-DOF) ride: drag, rolling
resistance, drive sections.

One law per function, each on plain floats and compiled (numba) so that the
ride's right-hand side (:mod:`coaster_exudyn.ideal.dynamics`) calls them
without a Python call per group; the smoothing constants below are passed
into the compiled code as arguments, never typed into it.

- Aerodynamic drag of a car moving at v_c [m/s] (quadratic drag law, e.g.
  Hoerner [1]_): F = 1/2 rho (c_d A) |v_c| v_c, :func:`aerodynamic_drag`.
- Rolling resistance of one group (car or front axle with its two bogies),
  the documented simplification of the per-wheel laws of
  :mod:`coaster_exudyn.contact.rolling_resistance`: the loads the wheels must
  carry, resolved in car axes, times the rolling-resistance coefficient of
  the wheel type that carries them, :func:`group_rolling_resistance`; the
  direction is the smoothed sign of the speed, :func:`smooth_sign`.
- Drive sections (lift, launch, brake, station) regularized over a speed band
  with the C1 ramp r(x) = 3x^2 - 2x^3 on [0, 1], :func:`drive_law`; a
  section acts with the share of the train inside it,
  :func:`section_presence`. :func:`drive_force` is the vectorized form for
  callers outside the hot path.

References
----------
.. [1] S. F. Hoerner, "Fluid-Dynamic Drag", published by the author, 1965,
   ch. 1 (drag coefficient, F = c_d A rho v^2 / 2).
.. [2] A. Zamora Agusti, A. Kecskemethy, "Self-excitability of roller coaster
   trains along spatial trajectories", sec. 2.1 (the ideal system's ride
   s_z(t)) and sec. 2.2 (rolling resistance of the running wheels).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import InputError

AIR_DENSITY = 1.2
"""Default air density [kg/m^3]: dry air at about 20 C and 1013 hPa
(ISO 2533:1975, "Standard Atmosphere", gives 1.225 at 15 C)."""

LOAD_EPS = 1.0
"""Smoothing of |load| in the rolling resistance [N]: |x| is taken as
sqrt(x^2 + LOAD_EPS^2), so the law stays differentiable where a group's load
changes sign (running wheels <-> upstops); 1 N against wheel loads of kN."""

SPEED_EPS = 0.01
"""Smoothing of sign(v) in the rolling resistance [m/s]: tanh(v / SPEED_EPS),
so a train rolling back or stopping gets a continuous force; above 0.03 m/s
it is within 0.5 % of the full value. The stall criterion
(:data:`coaster_exudyn.tracks.pointmass.STALL_SPEED`) is at the same scale."""

from ..tracks.pointmass import STALL_SPEED  # noqa: E402  (the stall criterion, one home)

SECTION_RAMP = 0.5
"""Width of the C1 ramp in and out of a drive section [m]: a body (front
axle or car) enters a section's share smoothly over this length."""

DRIVE_SPEED_BAND = 0.2
"""Default regularization band dv of the drive laws [m/s]."""

DRIVE_KIND_CODES = {"lift": 0, "launch": 0, "brake": 1, "station": 2}
"""Compiled code of each drive kind: 0 pushes when slower, 1 brakes when
faster, 2 holds the speed both ways."""


@njit(cache=True)
def ramp(x):
    """C1 ramp [-]: 0 for x <= 0, 3x^2 - 2x^3 on (0, 1), 1 for x >= 1."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


def ramp_array(x):
    """:func:`ramp` on arrays (numpy)."""
    x = np.minimum(np.maximum(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


@njit(cache=True)
def smooth_sign(v, speed_eps):
    """Smoothed sign of a speed [-]: tanh(v / speed_eps), v and speed_eps
    [m/s] (see :data:`SPEED_EPS`)."""
    return np.tanh(v / speed_eps)


@njit(cache=True)
def aerodynamic_drag(rho_half, cd_area, ratio, v):
    """Generalized drag force of one car on s_z [N], opposing v > 0.

    ``rho_half`` 1/2 rho [kg/m^3]; ``cd_area`` c_d A [m^2]; ``ratio``
    |dC_c/ds_z| [-] (car speed per unit v); ``v`` ds_z/dt [m/s]. The car's
    drag 1/2 rho c_d A |v_c| v_c with v_c = ratio v, times ratio (virtual
    work on s_z).
    """
    vc = ratio * v
    return rho_half * cd_area * ratio * vc * abs(vc)


@njit(cache=True)
def group_rolling_resistance(lz, ly, side_extra, c_run, c_side, c_up, preload, load_eps):
    """Rolling-resistance force magnitude of one group [N].

    ``lz`` [N] the load normal to the rails in car axes (> 0 on the running
    wheels, < 0 on the upstops), ``ly`` [N] the lateral load on the side
    wheels, ``side_extra`` [N] the guide wheels' squeeze load, ``c_run``,
    ``c_side``, ``c_up`` [-] the rolling-resistance coefficients of the
    wheel types, ``preload`` [N] the coefficient-weighted preloads of the
    group, ``load_eps`` [N] the smoothing of |load| (:data:`LOAD_EPS`).

    F = c_run max(lz, 0) + c_up max(-lz, 0) + c_side (|ly| + side_extra)
    + preload, with max(+-lz, 0) = (|lz| +- lz)/2 and |x| smoothed.
    """
    az = np.sqrt(lz * lz + load_eps * load_eps)
    ay = np.sqrt(ly * ly + load_eps * load_eps)
    return (0.5 * (c_run + c_up) * az + 0.5 * (c_run - c_up) * lz
            + c_side * (ay + side_extra) + preload)


@njit(cache=True)
def drive_law(code, y):
    """Drive law r [-] of a section with kind code ``code``
    (:data:`DRIVE_KIND_CODES`) at y = (v_drive - v) / dv [-]: the force is
    F_max r."""
    if code == 0:
        return ramp(y)
    if code == 1:
        return -ramp(-y)
    return ramp(y) if y >= 0.0 else -ramp(-y)


@njit(cache=True)
def section_presence(x, start, end, ramp_len):
    """Share [0, 1] of a body at station x [m] inside the section
    [start, end] [m], entering and leaving by a C1 ramp of ``ramp_len`` [m]
    centred on each end."""
    return ramp((x - start) / ramp_len + 0.5) * ramp((end - x) / ramp_len + 0.5)


def drive_force(kind, speed, force, v, dv):
    """Regularized drive law [N], vectorized over sections.

    kind : str or array of str ("lift", "launch", "brake", "station");
    speed : drive speed [m/s]; force : largest force [N]; v : train speed
    [m/s]; dv : regularization band [m/s].

    lift, launch: F = F_max r((v_d - v)/dv) (pushes only when slower);
    brake: F = -F_max r((v - v_d)/dv) (only when faster);
    station: F = F_max sign(x) r(|x|), x = (v_d - v)/dv (both ways).
    """
    kind = np.asarray(kind)
    x = (np.asarray(speed, dtype=float) - v) / dv
    pushing = (kind == "lift") | (kind == "launch")
    braking = kind == "brake"
    holding = kind == "station"
    if not np.all(pushing | braking | holding):
        raise InputError(f"unknown drive kind in {kind.tolist()!r}", where="drive.kind")
    law = np.where(pushing, ramp_array(x), 0.0)
    law = np.where(braking, -ramp_array(-x), law)
    law = np.where(holding, np.sign(x) * ramp_array(np.abs(x)), law)
    return np.asarray(force, dtype=float) * law

"""The wheel-rail contact of all wheels: one compiled call per RHS evaluation.

This is the hot path of the real system (Zamora Agusti and Kecskemethy,
"Self-excitability of roller coaster trains along spatial trajectories",
section 2.2): per right-hand-side evaluation of the Exudyn solver, a single
numba-compiled function loops over every wheel of the train, finds its rail
coordinate, contact frame, penetration and forces, and assembles the
generalized forces on the coordinates of the bodies carrying the wheels
(the *hosts*: the front axle and the car bogies) and on the wheels' rolling
coordinates. No Python runs per wheel. All contact kernels use numba's
numpy error model (no zero test per division; about 10 % of a force call):
a degenerate state gives non-finite forces, which the solver and
:func:`~coaster_exudyn.real.simulate.simulate` report as a failed step.

Geometry (paper section 2.2, Figures 2 and 3)
---------------------------------------------
- Each wheel is projected exactly on its rail: the rail coordinate s_w of
  the common perpendicular of the wheel axis (the line c_w + lambda y_w)
  and the rail axis r_R(s), solved by Newton warm-started from the wheel's
  last value (:func:`project_wheel_axis`). The paper places the wheels at
  s_b^(F,B) = s_b +- b t_b^T t_R from the bogie's rail coordinate s_b; that
  point is not the foot of the perpendicular in curves, and there the
  penetration rate v_w^T n_k is not the time derivative of the penetration
  (measured on a banked R 20 m circle at 15 m/s: rms 0.6 mm/s for a
  constant penetration, and a contact that created energy in curves). The
  bogie's ``rail_point`` and half wheelbase only give the first warm start.
- Contact normal n_k = sigma (t_R x y_w)/|t_R x y_w| with sigma = +-1 fixed
  per wheel so that n_k points from the rail axis to the wheel centre in the
  nominal configuration; heading h = y_w x n_k; lateral l = n_k x h = y_w.
  At the common perpendicular, c_w - r_R = (d^T y_w) y_w + |d_perp| n_k.
- Penetration delta = R_w + R_R - (c_w - r_R)^T n_k (distance between the
  wheel axis and the rail axis minus the radii); contact point
  r_k = c_w + lambda y_w - R_w n_k on the common perpendicular; delta_dot =
  -n_k^T v(r_k), the exact time derivative of delta (the rail point and the
  normal are stationary at the perpendicular), so the elastic parts of eqs.
  (1) and (2) are conservative and only their damping dissipates
  (tests/test_contact_conservative.py).
- Normal force from eq. (1) (running) or eq. (2) (side, upstop), see
  :mod:`coaster_exudyn.contact.normal`, applied at the contact point
  r_k, shifted along h by the rolling-resistance offset when
  tangential contact is on (:mod:`coaster_exudyn.contact.rolling_resistance`).
- Tangential forces from creepages and Polach's method
  (:mod:`coaster_exudyn.contact.creepage`, :mod:`~coaster_exudyn.contact.polach`)
  with Hertz semi-axes (:mod:`~coaster_exudyn.contact.hertz`) and Kalker's
  coefficients (:mod:`~coaster_exudyn.contact.kalker`); the ellipse's shape
  depends on the radii only, so both are per-wheel constants of the table
  (``WHEEL_HERTZ_A``, ``WHEEL_HERTZ_B``, ``WHEEL_KALKER_C11``..``WHEEL_KALKER_C23``)
  and an evaluation takes one cube root of the normal force.

Generalized forces
------------------
A host is an Exudyn rigid body node with Euler parameters p (7 coordinates
[x, y, z, p0, p1, p2, p3]). A force F at world point r on the host adds F to
its translational coordinates and G(p)^T ((r - x) x F) to its Euler
parameters, with omega = G(p) p_dot the world angular velocity
(G = 2 E(p), Nikravesh, "Computer-aided analysis of mechanical systems",
1988, sect. 6.3; Exudyn's ``EulerParameters2G``). A wheel's rolling
coordinate theta is its spin relative to the bogie, so that its angular
velocity is omega_w = omega_bogie + theta_dot y_w; by virtual power the
contact force acts in full on the host and y_w^T ((r - c_w) x F) on theta.
The coupling term J_w y_w^T omega_bogie_dot of the wheel's spin inertia is
neglected (wheel polar inertia ~0.05 kg m^2 against ~10 kg m^2 of a bogie).

Jacobian
--------
:func:`contact_jacobian` differentiates the generalized forces by forward
(Newton) or central (linearization) differences inside the compiled code,
bogie by bogie (a wheel depends only
on its host's coordinates and its own rolling coordinate; a velocity
column leaves the geometry as it is), and returns the dense matrix
Exudyn's ``jacobianUserFunction`` expects.

Cost (default train, 48 wheels, CPU time, best of three interleaved
processes on a loaded 2-core machine): a force call 30 us, a forward
Jacobian 0.33 ms, against 42 us and 0.62 ms with one function per wheel
(frames, projection and loads together, Hertz and Kalker per
evaluation, Hermite basis per rail evaluation).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import vec3
from .normal import RUNNING, normal_force
from .creepage import creepages
from .polach import polach_force
from .rail_projection import (PROJECTION_TAYLOR_STEP, project_on_rail,  # noqa: F401
                              project_wheel_axis, rail_coefficients, rail_eval)
from .rolling_resistance import rolling_resistance_offset

# The kernels' tables: plain numpy arrays, one row per wheel or bogie, built
# by ``coaster_exudyn.real.contact_model.build_contact_arrays`` (wheels come
# bogie by bogie; ``real.builder`` scales the stiffness, damping and preload
# columns of a run's options afterwards). Each column constant names what its column holds and its
# unit; a constant ending in a range (0:3) is the first of three columns.

# ``wheel_params`` (float64, one row per wheel): geometry, contact laws and
# the per-wheel constants derived from them at build time
WHEEL_CENTER = 0            # 0:3 wheel centre in bogie axes [m]
WHEEL_AXIS = 3              # 3:6 wheel axis (unit) in bogie axes [-]
WHEEL_RADIUS = 6            # wheel radius R_w [m]
WHEEL_NORMAL_SIGN = 7       # sigma = +-1: n_k points from the rail axis to the wheel centre [-]
WHEEL_FRONT_REAR = 8        # +1 front wheel, -1 rear wheel of its bogie [-]
WHEEL_STIFFNESS = 9         # normal stiffness k [N/m^n] (eq. 1, running) or [N/m] (eq. 2)
WHEEL_DAMPING = 10          # normal damping c [N s/m^n] (eq. 1, running) or [N s/m] (eq. 2)
WHEEL_EXPONENT = 11         # exponent n of eq. (1) [-] (running wheels; unused by eq. 2)
WHEEL_PRELOAD = 12          # preload delta_0 of eq. (2) [m] (< 0: a clearance; running wheels 0)
WHEEL_POLACH_MU0 = 13       # Polach's maximum friction coefficient mu0 [-]
WHEEL_POLACH_A = 14         # Polach's A = mu_inf/mu0 [-]
WHEEL_POLACH_B = 15         # Polach's friction decay B [s/m]
WHEEL_POLACH_KA = 16        # Polach's stiffness reduction kA in the adhesion area [-]
WHEEL_POLACH_KS = 17        # Polach's stiffness reduction kS in the slip area [-]
WHEEL_SHEAR_MODULUS = 18    # combined shear modulus G [Pa]
WHEEL_POISSON_RATIO = 19    # combined Poisson ratio nu [-] (build time: WHEEL_KALKER_*)
WHEEL_E_STAR = 20           # effective Hertz modulus E* [Pa] (build time: WHEEL_HERTZ_*)
WHEEL_ROLLING_OFFSET = 21   # rolling-resistance offset e = c_rr R_w of the normal force [m]
WHEEL_HERTZ_A = 22          # Hertz heading semi-axis per cube root of the normal force [m N^-1/3]
WHEEL_HERTZ_B = 23          # Hertz lateral semi-axis per cube root of the normal force [m N^-1/3]
WHEEL_KALKER_C11 = 24       # Kalker's c11 at the wheel's a/b [-]
WHEEL_KALKER_C22 = 25       # Kalker's c22 at the wheel's a/b [-]
WHEEL_KALKER_C23 = 26       # Kalker's c23 at the wheel's a/b [-]
WHEEL_NCOLS = 27

# ``wheel_links`` (int64, one row per wheel): what the wheel belongs to
WHEEL_LINK_BOGIE = 0        # row of its bogie in ``bogie_params``/``bogie_links``
WHEEL_LINK_TYPE = 1         # wheel type code, selects the normal law (normal.RUNNING, SIDE, UPSTOP)
WHEEL_LINK_SPIN = 2         # index of its rolling coordinate in q (-1: none)
WHEEL_LINK_NCOLS = 3

# ``bogie_params`` (float64, one row per bogie): its pose on its host
BOGIE_POS = 0               # 0:3 bogie origin (kingpin point) in host axes [m]
BOGIE_ROT = 3               # 3:12 bogie axes in host axes, row-major 3x3 [-]
BOGIE_RAIL_POINT = 12       # 12:15 virtual bogie point (the paper's s_b point) in bogie axes [m]
BOGIE_HALF_WHEELBASE = 15   # half wheelbase b [m]
BOGIE_NCOLS = 16

# ``bogie_links`` (int64, one row per bogie): what the bogie belongs to
BOGIE_LINK_HOST = 0         # index of its host (front axle, car bogie body) in ``host_off``
BOGIE_LINK_SIDE = 1         # its rail: 0 left, 1 right [-]
BOGIE_LINK_NCOLS = 2

# per-wheel diagnostics ``diag`` columns
D_S = 0              # rail coordinate of the wheel s_w [m]
D_DELTA = 1          # penetration [m]
D_DELTA_DOT = 2      # penetration rate [m/s]
D_FN = 3             # normal force [N]
D_FX = 4             # heading creep force on the wheel [N]
D_FY = 5             # lateral creep force on the wheel [N]
D_SX = 6             # longitudinal creepage [-]
D_SY = 7             # lateral creepage [-]
D_PSI = 8            # spin creepage [1/m]
D_EEL = 9            # elastic energy [J]
D_POWER = 10         # power of all contact forces on the system [W]
D_PCREEP = 11        # power of the creep forces (<= 0) [W]
D_PRR = 12           # power of the rolling-resistance offset (<= 0) [W]
D_V = 13             # rolling speed [m/s]
D_NCOLS = 14

DIAG_COLUMNS = {
    D_S: "s", D_DELTA: "delta", D_DELTA_DOT: "delta_dot", D_FN: "normal_force",
    D_FX: "creep_force_heading", D_FY: "creep_force_lateral", D_SX: "creepage_x",
    D_SY: "creepage_y", D_PSI: "spin", D_EEL: "elastic_energy", D_POWER: "contact_power",
    D_PCREEP: "creep_power", D_PRR: "rolling_resistance_power", D_V: "rolling_speed",
}
"""Name of each diagnostics column (``RideResult.wheel_diag``), SI units as above."""

# options vector ``opt``
OPT_TANGENTIAL = 0   # 1.0: creep forces and rolling resistance on
OPT_V_EPS = 1        # creepage regularization speed [m/s]
OPT_RAIL_RADIUS = 2  # R_R [m]
OPT_NCOLS = 3


# ---------------------------------------------------------------- small algebra
# Vectors are 3-tuples and matrices 9-tuples (row major): numba keeps them on
# the stack, so a wheel evaluation allocates nothing (small arrays cost
# ~0.1 us each and dominated the kernel's time).

# the helpers themselves are in coaster_exudyn.vec3 (one home for the
# package's compiled and numpy 3-vector algebra)
_add, _cross, _dot, _mm, _mv = vec3.add, vec3.cross, vec3.dot, vec3.mm, vec3.mv
_row3, _scale, _sub = vec3.row3, vec3.scale, vec3.sub


# public names of the 3-tuple algebra for the other compiled modules
# (coaster_exudyn.real._state)
cross3, dot3, add3, matvec3, row3 = _cross, _dot, _add, _mv, _row3


@njit(cache=True, error_model="numpy")
def ep_rotation(p0, p1, p2, p3):
    """Rotation matrix (row-major 9-tuple) of Euler parameters, unnormalized as
    Exudyn uses them (Exudyn's ``EulerParameters2RotationMatrix``)."""
    return (-2.0 * p3 * p3 - 2.0 * p2 * p2 + 1.0, -2.0 * p3 * p0 + 2.0 * p2 * p1,
            2.0 * p3 * p1 + 2.0 * p2 * p0,
            2.0 * p3 * p0 + 2.0 * p2 * p1, -2.0 * p3 * p3 - 2.0 * p1 * p1 + 1.0,
            2.0 * p3 * p2 - 2.0 * p1 * p0,
            -2.0 * p2 * p0 + 2.0 * p3 * p1, 2.0 * p3 * p2 + 2.0 * p1 * p0,
            -2.0 * p2 * p2 - 2.0 * p1 * p1 + 1.0)


@njit(cache=True, error_model="numpy")
def ep_G(p0, p1, p2, p3):
    """G(p) (row-major 3 x 4 as a 12-tuple) with omega_world = G p_dot."""
    return (-2.0 * p1, 2.0 * p0, -2.0 * p3, 2.0 * p2,
            -2.0 * p2, 2.0 * p3, 2.0 * p0, -2.0 * p1,
            -2.0 * p3, -2.0 * p2, 2.0 * p1, 2.0 * p0)


@njit(cache=True, error_model="numpy")
def _host_frame(q, qt, qref, o):
    """Position x, velocity v, rotation, G(p) and world angular velocity of
    the host whose coordinates start at q[o] (see Generalized forces)."""
    x = (qref[o] + q[o], qref[o + 1] + q[o + 1], qref[o + 2] + q[o + 2])
    v = (qt[o], qt[o + 1], qt[o + 2])
    p0 = qref[o + 3] + q[o + 3]; p1 = qref[o + 4] + q[o + 4]
    p2 = qref[o + 5] + q[o + 5]; p3 = qref[o + 6] + q[o + 6]
    Rh = ep_rotation(p0, p1, p2, p3)
    G = ep_G(p0, p1, p2, p3)
    pd0 = qt[o + 3]; pd1 = qt[o + 4]; pd2 = qt[o + 5]; pd3 = qt[o + 6]
    om = (G[0] * pd0 + G[1] * pd1 + G[2] * pd2 + G[3] * pd3,
          G[4] * pd0 + G[5] * pd1 + G[6] * pd2 + G[7] * pd3,
          G[8] * pd0 + G[9] * pd1 + G[10] * pd2 + G[11] * pd3)
    return x, v, Rh, G, om


@njit(cache=True, error_model="numpy")
def _bogie_frame(x, Rh, bogie_params, b):
    """World axes and origin of bogie b on its host (x, Rh)."""
    r = BOGIE_ROT
    Rloc = (bogie_params[b, r], bogie_params[b, r + 1], bogie_params[b, r + 2],
            bogie_params[b, r + 3], bogie_params[b, r + 4], bogie_params[b, r + 5],
            bogie_params[b, r + 6], bogie_params[b, r + 7], bogie_params[b, r + 8])
    return _mm(Rh, Rloc), _add(x, _mv(Rh, _row3(bogie_params[b], BOGIE_POS)))


@njit(cache=True, error_model="numpy")
def _wheel_geometry(w, side, Rb, ob, wheel_params, rail, rail_h, length, closed, RR, s0):
    """Where wheel w touches its rail: depends on positions only.

    Returns the wheel centre c and axis y, the rail coordinate s_w of the
    exact projection (warm start s0), the contact normal n, the
    penetration delta and the contact point r_k (module docstring,
    Geometry).
    """
    c = _add(ob, _mv(Rb, _row3(wheel_params[w], WHEEL_CENTER)))
    y = _mv(Rb, _row3(wheel_params[w], WHEEL_AXIS))
    # exact projection of the wheel axis on the rail (conservative contact)
    sw, rR, rR1, lam = project_wheel_axis(rail, side, c, y, s0, rail_h, length, closed)
    tR = _scale(rR1, 1.0 / math.sqrt(_dot(rR1, rR1)))
    nraw = _cross(tR, y)
    n = _scale(nraw, wheel_params[w, WHEEL_NORMAL_SIGN] / math.sqrt(_dot(nraw, nraw)))
    Rw = wheel_params[w, WHEEL_RADIUS]
    delta = Rw + RR - _dot(_sub(c, rR), n)
    # contact point: on the common perpendicular, R_w from the wheel axis
    rk = _sub(_add(c, _scale(y, lam)), _scale(n, Rw))
    return c, y, sw, n, delta, rk


@njit(cache=True, error_model="numpy")
def _wheel_load(w, wtype, x, v, G, om, theta_dot, c, y, sw, n, delta, rk, wheel_params, opt, fh,
                diag, store):
    """Forces of wheel w at its geometry (:func:`_wheel_geometry`) and the
    host's and wheel's velocities: the generalized force on the host is
    added to fh[0:7]; returns the one on the wheel's rolling coordinate.

    ``store``: write the diagnostics into diag[w] (False during
    differentiation).
    """
    vc = _add(v, _cross(om, _sub(c, x)))
    vn = _dot(vc, n)
    # exact d(delta)/dt = -n^T (velocity of the host point at r_k): the
    # terms of the moving rail point and normal vanish at the common
    # perpendicular (see project_wheel_axis)
    delta_dot = -_dot(_add(v, _cross(om, _sub(rk, x))), n)
    FN, eel = normal_force(wtype, delta, delta_dot, wheel_params[w, WHEEL_STIFFNESS],
                           wheel_params[w, WHEEL_DAMPING], wheel_params[w, WHEEL_EXPONENT],
                           wheel_params[w, WHEEL_PRELOAD])
    F = _scale(n, FN)
    # moment about the host reference point; the normal force passes the
    # wheel axis, so it has no moment on the rolling coordinate
    mom = _cross(_sub(rk, x), F)
    spin_moment = 0.0
    fx_c = 0.0; fy_c = 0.0; sx = 0.0; sy = 0.0; psi = 0.0
    p_creep = 0.0; p_rr = 0.0
    vroll = math.sqrt(max(_dot(vc, vc) - vn * vn, 0.0))
    omw = _add(om, _scale(y, theta_dot))
    if opt[OPT_TANGENTIAL] > 0.0 and FN > 0.0:
        hdir = _cross(y, n)
        # material velocity of the wheel at the contact point (rail at rest)
        vk = _add(vc, _cross(omw, _sub(rk, c)))
        sx, sy, psi = creepages(vk, omw, n, hdir, vroll, opt[OPT_V_EPS])
        # Hertz ellipse: its shape, and so Kalker's coefficients, depend on
        # the radii alone (per-wheel constants), its size on FN^(1/3)
        q3 = FN ** (1.0 / 3.0)
        a_h = wheel_params[w, WHEEL_HERTZ_A] * q3
        b_l = wheel_params[w, WHEEL_HERTZ_B] * q3
        vh_signed = _dot(vc, hdir)
        fx_c, fy_c = polach_force(
            FN, sx, sy, psi, vh_signed, a_h, b_l, wheel_params[w, WHEEL_SHEAR_MODULUS],
            wheel_params[w, WHEEL_KALKER_C11], wheel_params[w, WHEEL_KALKER_C22],
            wheel_params[w, WHEEL_KALKER_C23], wheel_params[w, WHEEL_POLACH_MU0],
            wheel_params[w, WHEEL_POLACH_A], wheel_params[w, WHEEL_POLACH_B],
            wheel_params[w, WHEEL_POLACH_KA], wheel_params[w, WHEEL_POLACH_KS])
        Ft = _add(_scale(hdir, fx_c), _scale(y, fy_c))
        p_creep = _dot(Ft, vk)
        off = rolling_resistance_offset(wheel_params[w, WHEEL_ROLLING_OFFSET], vh_signed,
                                        opt[OPT_V_EPS])
        # normal force shifted by off along h: extra moment (off h) x F_N n
        offh = _scale(hdir, off)
        e = _cross(offh, F)
        mom = _add(mom, _add(_cross(_sub(rk, x), Ft), e))
        spin_moment = _dot(y, _add(_cross(_sub(rk, c), Ft), e))
        # power of the offset normal force: F_N n . (omega_w x off h)
        p_rr = _dot(F, _cross(omw, offh))
        F = _add(F, Ft)
    fh[0] += F[0]
    fh[1] += F[1]
    fh[2] += F[2]
    for j in range(4):
        fh[3 + j] += G[j] * mom[0] + G[4 + j] * mom[1] + G[8 + j] * mom[2]
    if store:
        diag[w, D_S] = sw
        diag[w, D_DELTA] = delta
        diag[w, D_DELTA_DOT] = delta_dot
        diag[w, D_FN] = FN
        diag[w, D_FX] = fx_c
        diag[w, D_FY] = fy_c
        diag[w, D_SX] = sx
        diag[w, D_SY] = sy
        diag[w, D_PSI] = psi
        diag[w, D_EEL] = eel
        diag[w, D_POWER] = -FN * delta_dot + p_creep + p_rr
        diag[w, D_PCREEP] = p_creep
        diag[w, D_PRR] = p_rr
        diag[w, D_V] = vroll
    return spin_moment


@njit(cache=True, error_model="numpy")
def drive_point(t, breaks, coefs, frozen, frozen_s, centerline, h, length, closed):
    """The drive's target: s_z(t) and the centerline point and tangent there.

    s_z(t) is a piecewise cubic (scipy ``CubicSpline`` layout: ``coefs[k, i]``
    multiplies (t - breaks[i])^(3 - k)), clamped to its time range; with
    ``frozen`` True the station ``frozen_s`` replaces it (the drive held
    still, :meth:`coaster_exudyn.real.drive.Drive.freeze`).
    ``centerline`` is a (1, N - 1, 6, 3) table like the rail tables.
    """
    if frozen:
        sz = frozen_s
    else:
        tc = min(max(t, breaks[0]), breaks[-1])
        i = np.searchsorted(breaks, tc) - 1
        if i < 0:
            i = 0
        if i > breaks.shape[0] - 2:
            i = breaks.shape[0] - 2
        d = tc - breaks[i]
        sz = ((coefs[0, i] * d + coefs[1, i]) * d + coefs[2, i]) * d + coefs[3, i]
    r, r1, _r2 = rail_eval(centerline, 0, sz, h, length, closed)
    tt = _scale(r1, 1.0 / math.sqrt(_dot(r1, r1)))
    return sz, r, tt


@njit(cache=True, error_model="numpy")
def contact_forces(q, qt, qref, host_off, bogie_links, bogie_params, wheel_links, wheel_params,
                   rail, rail_h, length, closed, opt, s_w, diag):
    """Generalized contact forces of all wheels on the GenericODE2 coordinates.

    Parameters are the plain arrays of :class:`ContactArrays`; q, qt are the
    object's displacement coordinates and velocities as Exudyn passes them.
    Updates the warm starts ``s_w`` and the diagnostics ``diag`` in place.
    A host's and a bogie's frame are computed once for the run of wheels
    they carry (wheels come bogie by bogie, :meth:`Train.wheel_table`).
    """
    f = np.zeros(q.shape[0])
    if wheel_links.shape[0] == 0:
        return f
    fh = np.zeros(7)
    RR = opt[OPT_RAIL_RADIUS]
    b_last = -1
    h_last = -1
    o = 0
    x, v, Rh, G, om = _host_frame(q, qt, qref, 0)
    Rb, ob = _bogie_frame(x, Rh, bogie_params, 0)
    for w in range(wheel_links.shape[0]):
        b = wheel_links[w, WHEEL_LINK_BOGIE]
        if b != b_last:
            host = bogie_links[b, BOGIE_LINK_HOST]
            if host != h_last:
                o = host_off[host]
                x, v, Rh, G, om = _host_frame(q, qt, qref, o)
                h_last = host
            Rb, ob = _bogie_frame(x, Rh, bogie_params, b)
            b_last = b
        spin = wheel_links[w, WHEEL_LINK_SPIN]
        theta_dot = qt[spin] if spin >= 0 else 0.0
        c, y, sw, n, delta, rk = _wheel_geometry(w, bogie_links[b, BOGIE_LINK_SIDE], Rb, ob,
                                                 wheel_params, rail, rail_h, length, closed, RR,
                                                 s_w[w])
        s_w[w] = sw
        fh[:] = 0.0
        ms = _wheel_load(w, wheel_links[w, WHEEL_LINK_TYPE], x, v, G, om, theta_dot, c, y, sw, n,
                         delta, rk, wheel_params, opt, fh, diag, True)
        for k in range(7):
            f[o + k] += fh[k]
        if spin >= 0:
            f[spin] += ms
    return f


# ``geometry`` (float64, one row per wheel): the Jacobian's scratch copy of
# what :func:`_wheel_geometry` returned at the unperturbed positions, reused
# by the velocity columns and as the perturbed projections' warm start
GEOMETRY_CENTER = 0         # 0:3 wheel centre c_w in world axes [m]
GEOMETRY_AXIS = 3           # 3:6 wheel axis y_w in world axes [-]
GEOMETRY_S = 6              # rail coordinate s_w of the projection [m]
GEOMETRY_NORMAL = 7         # 7:10 contact normal n_k in world axes [-]
GEOMETRY_DELTA = 10         # penetration delta [m]
GEOMETRY_POINT = 11         # 11:14 contact point r_k in world axes [m]
GEOMETRY_NCOLS = 14


@njit(cache=True, error_model="numpy")
def _store_geometry(geometry, w, c, y, sw, n, delta, rk):
    """Row w of the Jacobian's ``geometry`` table: what :func:`_wheel_geometry`
    returned, (c, y, s_w, n, delta, r_k) in the GEOMETRY_* columns."""
    row = geometry[w]
    row[GEOMETRY_CENTER] = c[0]; row[GEOMETRY_CENTER + 1] = c[1]; row[GEOMETRY_CENTER + 2] = c[2]
    row[GEOMETRY_AXIS] = y[0]; row[GEOMETRY_AXIS + 1] = y[1]; row[GEOMETRY_AXIS + 2] = y[2]
    row[GEOMETRY_S] = sw
    row[GEOMETRY_NORMAL] = n[0]; row[GEOMETRY_NORMAL + 1] = n[1]; row[GEOMETRY_NORMAL + 2] = n[2]
    row[GEOMETRY_DELTA] = delta
    row[GEOMETRY_POINT] = rk[0]; row[GEOMETRY_POINT + 1] = rk[1]; row[GEOMETRY_POINT + 2] = rk[2]


@njit(cache=True, error_model="numpy")
def _stored_geometry(geometry, w):
    """The geometry :func:`_store_geometry` put into row w."""
    row = geometry[w]
    return (_row3(row, GEOMETRY_CENTER), _row3(row, GEOMETRY_AXIS), row[GEOMETRY_S],
            _row3(row, GEOMETRY_NORMAL), row[GEOMETRY_DELTA], _row3(row, GEOMETRY_POINT))


JAC_EPS_Q = 1e-7
"""Difference step of the Jacobian in positions [m] and Euler parameters
[-]: the forward differences' truncation error, eps f''/(2 f'), is
1e-7/(4 delta) of the Hertz stiffness (2.5e-4 at delta = 0.1 mm), the
central ones' O(eps^2), smaller by about another eps/delta (1e-3 at
0.1 mm); round-off, eps_mach |F| / (eps f'), is far smaller than
either."""
JAC_EPS_V = 1e-5
"""Difference step in velocities [m/s] and rolling rates [rad/s]: 1e-4 of
the creepage regularization speed (0.1 m/s)."""


@njit(cache=True, error_model="numpy")
def contact_jacobian(q, qt, qref, host_off, bogie_links, bogie_params, wheel_links, wheel_params,
                     rail, rail_h, length, closed, opt, s_w, diag, f_q, f_qt, central):
    """Exudyn's GenericODE2 user Jacobian -f_q df/dq - f_qt df/dqt, dense.

    Differences bogie by bogie: a wheel's forces depend only on its host's
    7 coordinates and 7 velocities and on its own rolling rate, so for each
    of the host's 14 columns the host's and bogie's frames are computed once
    and the bogie's wheels evaluated, and each rolling rate's column
    evaluates its wheel alone. A velocity column reuses the wheels'
    geometry (it depends on positions only), so only their loads are
    evaluated again. Forward differences (``central`` False: what Newton
    gets; only its convergence rate depends on this matrix, not the
    solution) evaluate every wheel 15 times (16 with its rolling
    coordinate), 8 of them with its projection on the rail (the
    unperturbed state and the 7 position columns); central ones
    (``central`` True: the linearization, whose eigenvalues are the
    result) 28 (30) times, 15 with the projection. A perturbed projection
    starts from the unperturbed one. Steps :data:`JAC_EPS_Q`, :data:`JAC_EPS_V`.
    The warm starts ``s_w`` and the diagnostics are left as they are.
    """
    n = q.shape[0]
    nw = wheel_links.shape[0]
    RR = opt[OPT_RAIL_RADIUS]
    J = np.zeros((n, n))
    qp = q.copy()
    qtp = qt.copy()
    # per wheel of the current bogie: geometry at q (c, y, s_w, n, delta,
    # r_k) and the unperturbed loads (7 host entries, rolling coordinate)
    geometry = np.empty((nw, GEOMETRY_NCOLS))
    f0 = np.zeros((nw, 8))
    f1 = np.zeros((nw, 8))
    fh = np.zeros(7)
    nsign = 2 if central else 1
    w0 = 0
    while w0 < nw:
        b = wheel_links[w0, WHEEL_LINK_BOGIE]
        w1 = w0 + 1
        while w1 < nw and wheel_links[w1, WHEEL_LINK_BOGIE] == b:
            w1 += 1
        host = bogie_links[b, BOGIE_LINK_HOST]
        side = bogie_links[b, BOGIE_LINK_SIDE]
        o = host_off[host]
        x, v, Rh, G, om = _host_frame(q, qt, qref, o)
        Rb, ob = _bogie_frame(x, Rh, bogie_params, b)
        _unperturbed_wheels(w0, w1, side, Rb, ob, x, v, G, om, qt, wheel_links, wheel_params, rail,
                            rail_h, length, closed, RR, s_w, opt, diag, geometry, f0, fh, central)
        # the host's 14 columns: positions (new geometry), then velocities
        for col in range(14):
            vel = col >= 7
            idx = o + (col - 7 if vel else col)
            eps = JAC_EPS_V if vel else JAC_EPS_Q
            fac = f_qt if vel else f_q
            if fac == 0.0:
                continue
            for sgn in range(nsign):
                d = eps if sgn == 0 else -eps
                if vel:
                    qtp[idx] = qt[idx] + d
                else:
                    qp[idx] = q[idx] + d
                xp, vp, Rhp, Gp, omp = _host_frame(qp, qtp, qref, o)
                Rbp, obp = _bogie_frame(xp, Rhp, bogie_params, b)
                fout = f1 if sgn == 0 else f0
                for w in range(w0, w1):
                    spin = wheel_links[w, WHEEL_LINK_SPIN]
                    if vel:
                        c, y, sw, nk, delta, rk = _stored_geometry(geometry, w)
                    else:
                        c, y, sw, nk, delta, rk = _wheel_geometry(w, side, Rbp, obp, wheel_params,
                                                                  rail, rail_h, length, closed, RR,
                                                                  geometry[w, GEOMETRY_S])
                    fh[:] = 0.0
                    fout[w, 7] = _wheel_load(w, wheel_links[w, WHEEL_LINK_TYPE], xp, vp, Gp, omp,
                                             qtp[spin] if spin >= 0 else 0.0, c, y, sw, nk,
                                             delta, rk, wheel_params, opt, fh, diag, False)
                    fout[w, 0:7] = fh
                if vel:
                    qtp[idx] = qt[idx]
                else:
                    qp[idx] = q[idx]
            scale = -fac / (2.0 * eps) if central else -fac / eps
            for w in range(w0, w1):
                for k in range(7):
                    J[o + k, idx] += scale * (f1[w, k] - f0[w, k])
                spin = wheel_links[w, WHEEL_LINK_SPIN]
                if spin >= 0:
                    J[spin, idx] += scale * (f1[w, 7] - f0[w, 7])
        if f_qt != 0.0:
            _rolling_rate_columns(J, w0, w1, o, x, v, G, om, qt, wheel_links, wheel_params, opt,
                                  diag, geometry, f0, f1, fh, f_qt, central)
        w0 = w1
    return J


@njit(cache=True, error_model="numpy")
def _unperturbed_wheels(w0, w1, side, Rb, ob, x, v, G, om, qt, wheel_links, wheel_params, rail,
                        rail_h, length, closed, RR, s_w, opt, diag, geometry, f0, fh, central):
    """The geometry of wheels w0 <= w < w1 (one bogie, frame Rb, ob) at the
    unperturbed state, stored in ``geometry``, and, for forward differences, their
    unperturbed loads in f0 (7 host entries, rolling coordinate)."""
    for w in range(w0, w1):
        c, y, sw, nk, delta, rk = _wheel_geometry(w, side, Rb, ob, wheel_params, rail, rail_h,
                                                  length, closed, RR, s_w[w])
        _store_geometry(geometry, w, c, y, sw, nk, delta, rk)
        if not central:
            spin = wheel_links[w, WHEEL_LINK_SPIN]
            fh[:] = 0.0
            f0[w, 7] = _wheel_load(w, wheel_links[w, WHEEL_LINK_TYPE], x, v, G, om,
                                   qt[spin] if spin >= 0 else 0.0, c, y, sw, nk, delta,
                                   rk, wheel_params, opt, fh, diag, False)
            f0[w, 0:7] = fh


@njit(cache=True, error_model="numpy")
def _rolling_rate_columns(J, w0, w1, o, x, v, G, om, qt, wheel_links, wheel_params, opt, diag,
                          geometry, f0, f1, fh, f_qt, central):
    """The columns of the rolling rates of wheels w0 <= w < w1 (one bogie,
    host offset ``o``) in J: each wheel's own loads at the unperturbed host
    frame (x, v, G, om) and its stored geometry ``geometry``; f0, f1, fh scratch
    of :func:`contact_jacobian`."""
    nsign = 2 if central else 1
    scale = -f_qt / (2.0 * JAC_EPS_V) if central else -f_qt / JAC_EPS_V
    for w in range(w0, w1):
        spin = wheel_links[w, WHEEL_LINK_SPIN]
        if spin < 0:
            continue
        c, y, sw, nk, delta, rk = _stored_geometry(geometry, w)
        for sgn in range(nsign):
            d = JAC_EPS_V if sgn == 0 else -JAC_EPS_V
            fout = f1 if sgn == 0 else f0
            fh[:] = 0.0
            fout[w, 7] = _wheel_load(w, wheel_links[w, WHEEL_LINK_TYPE], x, v, G, om, qt[spin] + d,
                                     c, y, sw, nk, delta, rk, wheel_params, opt, fh, diag, False)
            fout[w, 0:7] = fh
        for k in range(7):
            J[o + k, spin] += scale * (f1[w, k] - f0[w, k])
        J[spin, spin] += scale * (f1[w, 7] - f0[w, 7])

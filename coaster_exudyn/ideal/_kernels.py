"""Compiled per-station kernels of the ideal kinematics (numba, plain arrays).

The small dense algebra per station: Newton steps on the four car
equations, the implicit-function-theorem derivatives, the bogie yaw/pitch
solution and its derivatives; and :func:`solve_stations`, the whole train
at a range of stations with the track evaluated by the compiled evaluators
of :mod:`coaster_exudyn.tracks._compiled` (same math as ``Track``), and
:func:`solve_train`, the same over chunks on numba's threads. See
:mod:`coaster_exudyn.ideal.kinematics` for the equations.

All kernels use numba's numpy error model: a division by zero gives inf or
nan instead of a check per division (the Python model's checks cost a
quarter of the run time here); non-finite results fail the residual checks
and are flagged like any other failure.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .. import vec3
from ..tracks._compiled import cubic, frame_at, locate, quintic


_cross = vec3.cross_into


@njit(cache=True, error_model="numpy", inline="always")
def _lu4(A, piv):
    """LU factorization with partial pivoting of A (4, 4) in place (unit lower
    factor below the diagonal); row swaps in piv (4,) int. False if singular."""
    n = 4
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        for i in range(k + 1, n):
            f = A[i, k] / A[k, k]
            A[i, k] = f
            for j in range(k + 1, n):
                A[i, j] -= f * A[k, j]
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _lu_solve4(A, piv, b, x):
    """x = A^-1 b from the factors of :func:`_lu4`; b (4,) overwritten."""
    n = 4
    for k in range(n):                # P b (the swaps also moved the stored multipliers)
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for k in range(n):                # L y = P b
        for i in range(k + 1, n):
            b[i] -= A[i, k] * b[k]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= A[i, j] * x[j]
        x[i] = acc / A[i, i]


@njit(cache=True, error_model="numpy", inline="always")
def _solve4(A, b, x, piv):
    """x = A^-1 b by Gaussian elimination with partial pivoting; A (4, 4) and
    b (4,) overwritten, piv (4,) int scratch. False if A is singular."""
    if not _lu4(A, piv):
        return False
    _lu_solve4(A, piv, b, x)
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _rodrigues(p0, p1, p2):
    """expm([p]x) (Rodrigues' formula), row-major entries e00, e01, ... e22."""
    th2 = p0 * p0 + p1 * p1 + p2 * p2
    if th2 < 1e-8:
        a = 1.0 - th2 / 6.0
        b = 0.5 - th2 / 24.0
    else:
        th = np.sqrt(th2)
        a = np.sin(th) / th
        b = (1.0 - np.cos(th)) / th2
    # K^2 = p p^T - th2 I
    return (1.0 + b * (p0 * p0 - th2), -a * p2 + b * p0 * p1, a * p1 + b * p0 * p2,
            a * p2 + b * p0 * p1, 1.0 + b * (p1 * p1 - th2), -a * p0 + b * p1 * p2,
            -a * p1 + b * p0 * p2, a * p0 + b * p1 * p2, 1.0 + b * (p2 * p2 - th2))


@njit(cache=True, error_model="numpy", inline="always")
def _newton_step(n, r, F, w, R, H, h, s, lo, hi, A, rhs, dx, piv):
    """One Newton step on the car equations at station n (in place).

    r (N,3), F (N,3,3), w (N,3): track at s; R (N,3,3) car rotations, updated
    as R expm([dphi]x); H (N,3) hitch points ahead; h (3,) front hitch in car
    axes; s (N,) stations, clipped to [lo, hi]; A (4,4), rhs (4,), dx (4,),
    piv (4,) int scratch. Returns False on a singular Jacobian (station left unchanged).
    """
    for i in range(3):
        rhs[i] = -(r[n, i] + R[n, i, 0] * h[0] + R[n, i, 1] * h[1] + R[n, i, 2] * h[2]
                   - H[n, i])
    rhs[3] = -(F[n, 0, 1] * R[n, 0, 2] + F[n, 1, 1] * R[n, 1, 2] + F[n, 2, 1] * R[n, 2, 2])
    # J = [t, -R [h]x ; db/ds.n_c, -(R^T b)^T [e3]x]
    dbn = 0.0
    u0 = 0.0
    u1 = 0.0
    for i in range(3):
        A[i, 0] = F[n, i, 0]
        A[i, 1] = -(R[n, i, 1] * h[2] - R[n, i, 2] * h[1])
        A[i, 2] = -(R[n, i, 2] * h[0] - R[n, i, 0] * h[2])
        A[i, 3] = -(R[n, i, 0] * h[1] - R[n, i, 1] * h[0])
        db_i = -w[n, 2] * F[n, i, 0] + w[n, 0] * F[n, i, 2]   # R (w x e_y)
        dbn += db_i * R[n, i, 2]
        u0 += R[n, i, 0] * F[n, i, 1]
        u1 += R[n, i, 1] * F[n, i, 1]
    A[3, 0] = dbn
    A[3, 1] = -u1
    A[3, 2] = u0
    A[3, 3] = 0.0
    if not _solve4(A, rhs, dx, piv):
        return False
    s[n] = min(max(s[n] + dx[0], lo), hi)
    # R <- R expm([dphi]x)
    e00, e01, e02, e10, e11, e12, e20, e21, e22 = _rodrigues(dx[1], dx[2], dx[3])
    for i in range(3):
        q0, q1, q2 = R[n, i, 0], R[n, i, 1], R[n, i, 2]
        R[n, i, 0] = q0 * e00 + q1 * e10 + q2 * e20
        R[n, i, 1] = q0 * e01 + q1 * e11 + q2 * e21
        R[n, i, 2] = q0 * e02 + q1 * e12 + q2 * e22
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _car_residual(n, r, F, R, H, h, s):
    """max |Phi| of the car equations at station n (nan if s[n] is not finite:
    the track was then evaluated clamped)."""
    if not np.isfinite(s[n]):
        return np.nan
    e = 0.0
    for i in range(3):
        v = r[n, i] + R[n, i, 0] * h[0] + R[n, i, 1] * h[1] + R[n, i, 2] * h[2] - H[n, i]
        e = max(e, abs(v))
    v = F[n, 0, 1] * R[n, 0, 2] + F[n, 1, 1] * R[n, 1, 2] + F[n, 2, 1] * R[n, 2, 2]
    return max(e, abs(v))


@njit(cache=True, error_model="numpy", inline="always")
def _point_at(p, dp, ddp, R, om, al, local, x, wx, c1, c2, out_p, out_dp, out_ddp):
    """A body-fixed point ``local`` and its first two s-derivatives at one station
    (p, dp, ddp, om, al (3,), R (3, 3); x, wx, c1, c2 unused). Scalar
    arithmetic: array temporaries of inlined helpers cost reference counting."""
    x0 = R[0, 0] * local[0] + R[0, 1] * local[1] + R[0, 2] * local[2]
    x1 = R[1, 0] * local[0] + R[1, 1] * local[1] + R[1, 2] * local[2]
    x2 = R[2, 0] * local[0] + R[2, 1] * local[1] + R[2, 2] * local[2]
    o0, o1, o2 = om[0], om[1], om[2]
    a0, a1, a2 = al[0], al[1], al[2]
    w0 = o1 * x2 - o2 * x1
    w1 = o2 * x0 - o0 * x2
    w2 = o0 * x1 - o1 * x0
    out_p[0] = p[0] + x0
    out_p[1] = p[1] + x1
    out_p[2] = p[2] + x2
    out_dp[0] = dp[0] + w0
    out_dp[1] = dp[1] + w1
    out_dp[2] = dp[2] + w2
    out_ddp[0] = ddp[0] + (a1 * x2 - a2 * x1) + (o1 * w2 - o2 * w1)
    out_ddp[1] = ddp[1] + (a2 * x0 - a0 * x2) + (o2 * w0 - o0 * w2)
    out_ddp[2] = ddp[2] + (a0 * x1 - a1 * x0) + (o0 * w1 - o1 * w0)


@njit(cache=True, error_model="numpy", inline="always")
def _car_derivatives(r1, r2, F, w, w1, Rc, h, dH, ddH, om, al, A, piv, rhs, x,
                     hw, b, nc, b_s, b_ss, ey, we, wwe, w1e, t1, t2, t3, omv):
    """Implicit-function-theorem derivatives of (s_c, R_c) with respect to s_z at
    one station.

    Solves A [s', omega] = [H'; 0] and A [s'', alpha] = [H'' - ...; ...] with
    A = [[t, -[R h]x], [b_s.n_c, (n_c x b)^T]]; writes omega into om, alpha into
    al and returns (ok, s', s''), ok False if A is singular. r1, r2, w, w1 (3,):
    track at s_c; F (3, 3) frame there; Rc (3, 3) car rotation; dH, ddH (3,)
    hitch ahead; A (4, 4), piv (4,) int, rhs, x (4,) and the rest (3,) scratch (passed in:
    views or allocations per station would dominate the arithmetic).
    """
    ey[0], ey[1], ey[2] = 0.0, 1.0, 0.0
    for i in range(3):
        hw[i] = Rc[i, 0] * h[0] + Rc[i, 1] * h[1] + Rc[i, 2] * h[2]
        b[i] = F[i, 1]
        nc[i] = Rc[i, 2]
    _cross(w, ey, we)
    _cross(w, we, wwe)
    _cross(w1, ey, w1e)
    for i in range(3):
        b_s[i] = F[i, 0] * we[0] + F[i, 1] * we[1] + F[i, 2] * we[2]
        b_ss[i] = (F[i, 0] * (wwe[0] + w1e[0]) + F[i, 1] * (wwe[1] + w1e[1])
                   + F[i, 2] * (wwe[2] + w1e[2]))
    for i in range(3):
        A[i, 0] = r1[i]
    # -[hw]x
    A[0, 1], A[0, 2], A[0, 3] = 0.0, hw[2], -hw[1]
    A[1, 1], A[1, 2], A[1, 3] = -hw[2], 0.0, hw[0]
    A[2, 1], A[2, 2], A[2, 3] = hw[1], -hw[0], 0.0
    A[3, 0] = b_s[0] * nc[0] + b_s[1] * nc[1] + b_s[2] * nc[2]
    _cross(nc, b, t1)
    A[3, 1], A[3, 2], A[3, 3] = t1[0], t1[1], t1[2]
    if not _lu4(A, piv):                  # one factorization for both right-hand sides
        return False, 0.0, 0.0
    for i in range(3):
        rhs[i] = dH[i]
    rhs[3] = 0.0
    _lu_solve4(A, piv, rhs, x)
    d = x[0]
    for i in range(3):
        omv[i] = x[1 + i]
        om[i] = omv[i]
    # second derivatives
    _cross(omv, hw, t1)
    _cross(omv, t1, t2)            # omega x (omega x hw)
    for i in range(3):
        rhs[i] = ddH[i] - r2[i] * d * d - t2[i]
    _cross(omv, nc, t1)            # omega x n_c
    _cross(omv, t1, t3)            # omega x (omega x n_c)
    rhs[3] = (-(b_ss[0] * nc[0] + b_ss[1] * nc[1] + b_ss[2] * nc[2]) * d * d
              - 2.0 * d * (b_s[0] * t1[0] + b_s[1] * t1[1] + b_s[2] * t1[2])
              - (b[0] * t3[0] + b[1] * t3[1] + b[2] * t3[2]))
    _lu_solve4(A, piv, rhs, x)
    for i in range(3):
        al[i] = x[1 + i]
    return True, d, x[0]


@njit(cache=True, error_model="numpy", inline="always")
def _bogie_kinematics(d1, d2, r1, r2, r3, Rc, om, al, k, Fs, ts1, ts2, out_ang,
                      out_R, out_om, out_al, kw, okw, c1, c2, zc, yb, zb, tb,
                      omb, tmp, tmp2, omz):
    """Bogie yaw psi and pitch theta relative to its car (t_b = t(s*)), the bogie
    rotation R_c Rz(psi) Ry(theta), its angular velocity and acceleration per
    unit s_z at one station; returns the residual max(|t_b.n(s*)|, |t_b.b(s*)|).

    d1, d2: s_c', s_c''; r1, r2, r3: centerline derivatives 1..3 at s_c;
    Rc, om, al: car rotation, omega, alpha; k: kingpin in car axes;
    Fs, ts1, ts2: frame, dt/ds and d2t/ds2 at s*; the rest (3,) scratch. s*'
    and s*'' follow from differentiating s* = s_c + t(s_c).(R_c k). At most 30
    arguments: CPython passes more as *args, which numba cannot inline.
    """
    for i in range(3):
        kw[i] = Rc[i, 0] * k[0] + Rc[i, 1] * k[1] + Rc[i, 2] * k[2]
    _cross(om, kw, okw)
    _cross(al, kw, c1)
    _cross(om, okw, c2)
    dss = d1
    ddss = d2
    for i in range(3):
        dss += d1 * r2[i] * kw[i] + r1[i] * okw[i]
        ddss += ((r3[i] * d1 * d1 + r2[i] * d2) * kw[i]
                 + 2.0 * d1 * r2[i] * okw[i] + r1[i] * (c1[i] + c2[i]))
    # yaw-pitch solution of t_b = t(s*): d = R_c^T t(s*)
    d0 = Rc[0, 0] * Fs[0, 0] + Rc[1, 0] * Fs[1, 0] + Rc[2, 0] * Fs[2, 0]
    dy = Rc[0, 1] * Fs[0, 0] + Rc[1, 1] * Fs[1, 0] + Rc[2, 1] * Fs[2, 0]
    dz = Rc[0, 2] * Fs[0, 0] + Rc[1, 2] * Fs[1, 0] + Rc[2, 2] * Fs[2, 0]
    # psi = atan2(d_y, d_x), theta = -atan2(d_z, rho): their sines and cosines
    # follow from d itself (|d| = 1 to rounding), without trigonometry
    rho = np.sqrt(d0 * d0 + dy * dy)
    nd = np.sqrt(rho * rho + dz * dz)
    if rho > 0.0:
        cp, sp = d0 / rho, dy / rho
    else:                                  # bogie axis along z_c: yaw undefined, take 0
        cp, sp = 1.0, 0.0
    ct, st = rho / nd, -dz / nd
    out_ang[0] = np.arctan2(dy, d0)
    out_ang[1] = -np.arctan2(dz, rho)
    for i in range(3):
        # columns of R_c Rz(psi) Ry(theta)
        x_i = Rc[i, 0] * cp * ct + Rc[i, 1] * sp * ct - Rc[i, 2] * st
        y_i = -Rc[i, 0] * sp + Rc[i, 1] * cp
        z_i = Rc[i, 0] * cp * st + Rc[i, 1] * sp * st + Rc[i, 2] * ct
        out_R[i, 0] = x_i
        out_R[i, 1] = y_i
        out_R[i, 2] = z_i
        zc[i] = Rc[i, 2]
        yb[i] = y_i
        zb[i] = z_i
        tb[i] = Fs[i, 0]
    a1 = 0.0
    a2 = 0.0
    for i in range(3):
        a1 += out_R[i, 0] * Fs[i, 2]
        a2 += out_R[i, 0] * Fs[i, 1]
    res = max(abs(a1), abs(a2))
    # scratch reused: kw, okw, c1, c2 are not needed below
    kap, dkap, q, al0 = c1, c2, okw, kw
    # omega_b = omega_c + psi' z_c + theta' y_b with omega_b x t_b = kappa
    for i in range(3):
        kap[i] = ts1[i] * dss
        dkap[i] = ts2[i] * dss * dss + ts1[i] * ddss
    ky = kap[0] * yb[0] + kap[1] * yb[1] + kap[2] * yb[2]
    kz = kap[0] * zb[0] + kap[1] * zb[1] + kap[2] * zb[2]
    oz = om[0] * zb[0] + om[1] * zb[1] + om[2] * zb[2]
    oy = om[0] * yb[0] + om[1] * yb[1] + om[2] * yb[2]
    dpsi = (ky - oz) / ct
    dth = -kz - oy
    for i in range(3):
        omb[i] = om[i] + dpsi * zc[i] + dth * yb[i]
        out_om[i] = omb[i]
    # alpha_b = alpha0 + psi'' z_c + theta'' y_b with alpha_b x t_b = q
    _cross(omb, tb, tmp)
    _cross(omb, tmp, tmp2)
    for i in range(3):
        q[i] = dkap[i] - tmp2[i]
    _cross(om, zc, tmp)
    for i in range(3):
        omz[i] = om[i] + dpsi * zc[i]
    _cross(omz, yb, tmp2)
    for i in range(3):
        al0[i] = al[i] + dpsi * tmp[i] + dth * tmp2[i]
    qy = q[0] * yb[0] + q[1] * yb[1] + q[2] * yb[2]
    qz = q[0] * zb[0] + q[1] * zb[1] + q[2] * zb[2]
    az = al0[0] * zb[0] + al0[1] * zb[1] + al0[2] * zb[2]
    ay = al0[0] * yb[0] + al0[1] * yb[1] + al0[2] * yb[2]
    ddpsi = (qy - az) / ct
    ddth = -qz - ay
    for i in range(3):
        out_al[i] = al0[i] + ddpsi * zc[i] + ddth * yb[i]
    return res


# ------------------------------------------------------------- whole train
ST_BAD_STATION = 1
"""Status bit: station outside the open track or not finite (column 0: s_z,
car columns: s_c); the track was evaluated clamped."""
ST_START = 2
"""Status bit: the car's start station lies behind the start of an open track."""
ST_NEWTON = 4
"""Status bit: the car Newton did not reach ``accept_tol``."""
ST_HEADING = 8
"""Status bit: car axis and centerline tangent too far apart, or s_c not behind the body ahead."""
ST_SINGULAR = 16
"""Status bit: singular derivative matrix."""
ST_BOGIE_STATION = 32
"""Status bit (left; << 1 right): corrected bogie station outside the open track."""
ST_KINGPIN = 128
"""Status bit (left; << 1 right): bogie yaw or pitch beyond ``max_kingpin``."""

GEO_FA_KINGPIN = 0
"""Row of the front axle's left kingpin in ``geo`` (+1: right) [m, front-axle axes]."""
GEO_FA_REAR_HITCH = 2
"""Row of the front axle's rear hitch [m, front-axle axes]."""
GEO_FA_COM = 3
"""Row of the front axle's centre of mass [m, front-axle axes]."""
GEO_FA_BOGIE_COM = 4
"""Row of the front axle's left bogie's centre of mass (+1: right) [m, bogie axes]."""
GEO_CAR_FRONT_HITCH = 6
"""Row of a car's front hitch [m, car axes]."""
GEO_CAR_KINGPIN = 7
"""Row of a car's left kingpin (+1: right) [m, car axes]."""
GEO_CAR_COM = 9
"""Row of a car's centre of mass [m, car axes]."""
GEO_CAR_BOGIE_COM = 10
"""Row of a car's left bogie's centre of mass (+1: right) [m, bogie axes]."""
GEO_CAR_REAR_HITCH = 12
"""Row of a car's rear hitch [m, car axes]."""
GEO_ROWS = 13
"""Rows of the ``geo`` array of :func:`solve_stations` (all in body axes [m]),
named by the ``GEO_*`` constants above."""


@njit(cache=True, error_model="numpy", inline="always")
def _put3(A, dA, ddA, n, k, v, dv, ddv):
    """A[n, k], dA[n, k], ddA[n, k] = v, dv, ddv (a point and its derivatives)."""
    for a in range(3):
        A[n, k, a] = v[a]
        dA[n, k, a] = dv[a]
        ddA[n, k, a] = ddv[a]


@njit(cache=True, error_model="numpy", inline="always")
def _put_rotation(Rb, Om, dOm, n, k, R, om, al):
    """Rb[n, k], Om[n, k], dOm[n, k] = R, omega, alpha of body k at station n."""
    for a in range(3):
        Om[n, k, a] = om[a]
        dOm[n, k, a] = al[a]
        for b in range(3):
            Rb[n, k, a, b] = R[a, b]


@njit(cache=True, error_model="numpy")
def solve_stations(n0, n1, ct, s_z, geo, spacing, max_step, lo, hi, check_start, tol,
                   accept_tol, max_iter, cos_max_car, max_kingpin, P, dP, ddP, Rb, Om, dOm, C, dC, ddC,
                   s_c, d_s_c, dd_s_c, s_star, angles, residual, newton_err, heading,
                   s_start, status):
    """The whole train at stations n0 <= n < n1, one station at a time.

    Per station: the front axle and its bogies (track frame at s_z); then car
    after car: the warm start (cars 1, 2 from the straight-track ``spacing``
    (2,) and aligned with the track; cars 3.. repeat the chord and the
    orientation relative to the track frame of the car ahead), the Newton on
    the four car equations (quasi-Newton: the small db/ds term of the
    Jacobian uses the angular rate at the start) until max |Phi| < tol, or
    below accept_tol without a fourfold decrease (the rounding floor far from
    the origin), or max_iter steps; the implicit-function-theorem derivatives;
    both bogies; the centres of mass; and the rear hitch for the car behind.
    Everything of one station stays in registers and small scratch arrays;
    outputs are written once, station-major: P ... (N, nb, 3) and Rb (N, nb,
    3, 3) with body index 3 c + j, s_c ... (N, n_cars) column c - 1.

    ct: CompiledTrack; geo (GEO_ROWS, 3) train geometry (see ``GEO_ROWS``);
    lo, hi: station bounds (open track [0, L]); check_start: flag warm
    starts below 0 (open tracks). Checks do not raise (numba): each failure
    sets a bit in status[n, body] (``ST_*``; column 0 front axle, c car c),
    and the cars behind a failed car are not solved at that station. newton_err,
    heading and s_start (N, n_cars) keep what the error messages need.
    """
    nc = s_c.shape[1]
    Pc, W, hp = ct.pos_coef, ct.w_coef, ct.h_pow
    # per-station data lives in these small arrays, copied in and out by
    # element: array views of the outputs per station cost reference counting
    # that is several times the arithmetic
    F1 = np.empty((1, 3, 3))
    Fs = np.empty((1, 3, 3))
    r = np.empty((1, 3))
    wq = np.empty((1, 3))
    Rq = np.empty((1, 3, 3))
    Hq = np.empty((1, 3))
    sq = np.empty(1)
    R_rel = np.empty((3, 3))
    Rc = np.empty((3, 3))
    Fn = np.empty((3, 3))
    Fs0 = np.empty((3, 3))
    Rk = np.empty((3, 3))
    A = np.empty((4, 4))
    piv = np.empty(4, dtype=np.int64)
    rhs = np.empty(4)
    x4 = np.empty(4)
    h = np.empty(3)
    H = np.empty(3)
    dH = np.empty(3)
    ddH = np.empty(3)
    r1 = np.empty(3)
    r2 = np.empty(3)
    r3 = np.empty(3)
    w = np.empty(3)
    w1 = np.empty(3)
    om = np.empty(3)
    al = np.empty(3)
    p = np.empty(3)
    dp = np.empty(3)
    ddp = np.empty(3)
    ts1 = np.empty(3)
    ts2 = np.empty(3)
    x = np.empty(3)
    wx = np.empty(3)
    c1 = np.empty(3)
    c2 = np.empty(3)
    loc = np.empty(3)
    op = np.empty(3)
    odp = np.empty(3)
    oddp = np.empty(3)
    omb = np.empty(3)
    alb = np.empty(3)
    q = np.empty(3)
    dq = np.empty(3)
    ddq = np.empty(3)
    ang = np.empty(2)
    s0, s1, s2, s3, s4, s5, s6, s7 = (np.empty(3), np.empty(3), np.empty(3), np.empty(3),
                                      np.empty(3), np.empty(3), np.empty(3), np.empty(3))
    s8, s9, s10, s11, s12 = (np.empty(3), np.empty(3), np.empty(3), np.empty(3),
                             np.empty(3))
    for a in range(3):
        h[a] = geo[GEO_CAR_FRONT_HITCH, a]
    solved_prev = 0                       # cars solved at station n - 1
    for n in range(n0, n1):
        residual[n] = 0.0
        solved = 0
        # cars start from their solution at the previous station when it is close
        step = s_z[n] - s_z[n - 1] if n > n0 else np.inf
        if not abs(step) <= max_step:
            solved_prev = 0
        # ---------------- front axle: the track frame at s_z, bogies rigid
        i, xl, ok = locate(ct, s_z[n])
        if not ok:
            status[n, 0] |= ST_BAD_STATION
        p[0], p[1], p[2] = quintic(Pc, i, xl, 0, hp)
        dp[0], dp[1], dp[2] = quintic(Pc, i, xl, 1, hp)
        ddp[0], ddp[1], ddp[2] = quintic(Pc, i, xl, 2, hp)
        frame_at(ct, i, xl, F1, 0)
        w[0], w[1], w[2] = cubic(W, i, xl, 0, hp)
        w1[0], w1[1], w1[2] = cubic(W, i, xl, 1, hp)
        for a in range(3):
            for b in range(3):
                Fn[a, b] = F1[0, a, b]
        for a in range(3):
            om[a] = Fn[a, 0] * w[0] + Fn[a, 1] * w[1] + Fn[a, 2] * w[2]
            al[a] = Fn[a, 0] * w1[0] + Fn[a, 1] * w1[1] + Fn[a, 2] * w1[2]
        for k in range(3):
            _put_rotation(Rb, Om, dOm, n, k, Fn, om, al)
        _put3(P, dP, ddP, n, 0, p, dp, ddp)
        for si in range(2):
            for a in range(3):
                loc[a] = geo[GEO_FA_KINGPIN + si, a]
            _point_at(p, dp, ddp, Fn, om, al, loc, x, wx, c1, c2, op, odp, oddp)
            _put3(P, dP, ddP, n, 1 + si, op, odp, oddp)
            for a in range(3):
                loc[a] = geo[GEO_FA_BOGIE_COM + si, a]
            _point_at(op, odp, oddp, Fn, om, al, loc, x, wx, c1, c2, q, dq, ddq)
            _put3(C, dC, ddC, n, 1 + si, q, dq, ddq)
        for a in range(3):
            loc[a] = geo[GEO_FA_COM, a]
        _point_at(p, dp, ddp, Fn, om, al, loc, x, wx, c1, c2, q, dq, ddq)
        _put3(C, dC, ddC, n, 0, q, dq, ddq)
        for a in range(3):
            loc[a] = geo[GEO_FA_REAR_HITCH, a]
        _point_at(p, dp, ddp, Fn, om, al, loc, x, wx, c1, c2, H, dH, ddH)
        s_ahead = s_z[n]
        chord = 0.0
        # ---------------- cars
        for c in range(1, nc + 1):
            ic = 3 * c
            st = 0
            prev = c <= solved_prev
            if prev:                      # continuation from the previous station
                sn = s_c[n - 1, c - 1] + step * (d_s_c[n - 1, c - 1]
                                                 + 0.5 * step * dd_s_c[n - 1, c - 1])
            elif c >= 3:
                sn = s_ahead + chord
            else:
                sn = s_ahead - spacing[c - 1]
            s_start[n, c - 1] = sn
            if check_start and sn < 0.0:
                st |= ST_START
            sq[0] = min(max(sn, lo), hi)
            # Newton on the car equations
            i, xl, ok = locate(ct, sq[0])
            r[0, 0], r[0, 1], r[0, 2] = quintic(Pc, i, xl, 0, hp)
            frame_at(ct, i, xl, F1, 0)
            i0, x0 = i, xl
            for a in range(3):
                Hq[0, a] = H[a]
            if prev:                      # R(s_z + step) = expm([phi]x) R(s_z), phi by Taylor
                e00, e01, e02, e10, e11, e12, e20, e21, e22 = _rodrigues(
                    step * (Om[n - 1, ic, 0] + 0.5 * step * dOm[n - 1, ic, 0]),
                    step * (Om[n - 1, ic, 1] + 0.5 * step * dOm[n - 1, ic, 1]),
                    step * (Om[n - 1, ic, 2] + 0.5 * step * dOm[n - 1, ic, 2]))
                for b in range(3):
                    q0, q1, q2 = Rb[n - 1, ic, 0, b], Rb[n - 1, ic, 1, b], Rb[n - 1, ic, 2, b]
                    Rq[0, 0, b] = e00 * q0 + e01 * q1 + e02 * q2
                    Rq[0, 1, b] = e10 * q0 + e11 * q1 + e12 * q2
                    Rq[0, 2, b] = e20 * q0 + e21 * q1 + e22 * q2
            elif c >= 3:                  # the car ahead's orientation to the track
                for a in range(3):
                    for b in range(3):
                        Rq[0, a, b] = (F1[0, a, 0] * R_rel[0, b] + F1[0, a, 1] * R_rel[1, b]
                                       + F1[0, a, 2] * R_rel[2, b])
            else:                         # aligned with the track
                for a in range(3):
                    for b in range(3):
                        Rq[0, a, b] = F1[0, a, b]
            err = _car_residual(0, r, F1, Rq, Hq, h, sq)
            previous = np.inf
            for it in range(max_iter):
                if not err >= tol:        # converged (or nan: flagged below)
                    break
                if err < accept_tol and err > 0.25 * previous:
                    break                 # rounding floor (coordinates far from the origin)
                previous = err
                if it == 0:               # angular rate at the start, for the Jacobian
                    wq[0, 0], wq[0, 1], wq[0, 2] = cubic(W, i0, x0, 0, hp)
                if not _newton_step(0, r, F1, wq, Rq, Hq, h, sq, lo, hi, A, rhs, x4, piv):
                    err = np.inf
                    break
                i, xl, ok = locate(ct, sq[0])
                r[0, 0], r[0, 1], r[0, 2] = quintic(Pc, i, xl, 0, hp)
                frame_at(ct, i, xl, F1, 0)
                err = _car_residual(0, r, F1, Rq, Hq, h, sq)
            sn = sq[0]
            s_c[n, c - 1] = sn
            newton_err[n, c - 1] = err
            if not err <= accept_tol:
                status[n, c] |= st | ST_NEWTON
                break
            if not ok:
                st |= ST_BAD_STATION
            # ------------ the car at its solution
            r1[0], r1[1], r1[2] = quintic(Pc, i, xl, 1, hp)
            r2[0], r2[1], r2[2] = quintic(Pc, i, xl, 2, hp)
            r3[0], r3[1], r3[2] = quintic(Pc, i, xl, 3, hp)
            w[0], w[1], w[2] = cubic(W, i, xl, 0, hp)
            w1[0], w1[1], w1[2] = cubic(W, i, xl, 1, hp)
            for a in range(3):
                p[a] = r[0, a]
                for b in range(3):
                    Rc[a, b] = Rq[0, a, b]
                    Fn[a, b] = F1[0, a, b]
            hd = Rc[0, 0] * r1[0] + Rc[1, 0] * r1[1] + Rc[2, 0] * r1[2]
            heading[n, c - 1] = hd
            if not (hd > cos_max_car and sn < s_ahead):
                st |= ST_HEADING
            residual[n] = max(residual[n], err)
            if c >= 2:                    # warm start of the car behind
                chord = sn - s_ahead
                for a in range(3):
                    for b in range(3):
                        R_rel[a, b] = Fn[0, a] * Rc[0, b] + Fn[1, a] * Rc[1, b] + Fn[2, a] * Rc[2, b]
            # derivatives by the implicit function theorem
            ok, d, dd = _car_derivatives(r1, r2, Fn, w, w1, Rc, h, dH, ddH, om, al,
                                         A, piv, rhs, x4, s0, s1, s2, s3, s4, s5, s6, s7, s8,
                                         s9, s10, s11, s12)
            if not ok:
                status[n, c] |= st | ST_SINGULAR
                break
            d_s_c[n, c - 1], dd_s_c[n, c - 1] = d, dd
            for a in range(3):
                dp[a] = r1[a] * d
                ddp[a] = r2[a] * (d * d) + r1[a] * dd
            _put3(P, dP, ddP, n, ic, p, dp, ddp)
            _put_rotation(Rb, Om, dOm, n, ic, Rc, om, al)
            # bogies
            for si in range(2):
                kb = ic + 1 + si
                for a in range(3):
                    loc[a] = geo[GEO_CAR_KINGPIN + si, a]
                acc = 0.0
                for a in range(3):
                    acc += r1[a] * (Rc[a, 0] * loc[0] + Rc[a, 1] * loc[1] + Rc[a, 2] * loc[2])
                ss = sn + acc
                s_star[n, c - 1, si] = ss
                j, xs, ok = locate(ct, ss)
                if not ok:
                    st |= ST_BOGIE_STATION << si
                ts1[0], ts1[1], ts1[2] = quintic(Pc, j, xs, 2, hp)
                ts2[0], ts2[1], ts2[2] = quintic(Pc, j, xs, 3, hp)
                frame_at(ct, j, xs, Fs, 0)
                for a in range(3):
                    for b in range(3):
                        Fs0[a, b] = Fs[0, a, b]
                _point_at(p, dp, ddp, Rc, om, al, loc, x, wx, c1, c2, op, odp, oddp)
                res = _bogie_kinematics(d, dd, r1, r2, r3, Rc, om, al, loc, Fs0, ts1, ts2,
                                        ang, Rk, omb, alb, s0, s1, s2, s3, s4, s5, s6, s7,
                                        s8, s9, s10, s11)
                angles[n, c - 1, si, 0] = ang[0]
                angles[n, c - 1, si, 1] = ang[1]
                if not (abs(ang[0]) < max_kingpin and abs(ang[1]) < max_kingpin):
                    st |= ST_KINGPIN << si
                residual[n] = max(residual[n], res)
                _put3(P, dP, ddP, n, kb, op, odp, oddp)
                _put_rotation(Rb, Om, dOm, n, kb, Rk, omb, alb)
                for a in range(3):
                    loc[a] = geo[GEO_CAR_BOGIE_COM + si, a]
                _point_at(op, odp, oddp, Rk, omb, alb, loc, x, wx, c1, c2, q, dq, ddq)
                _put3(C, dC, ddC, n, kb, q, dq, ddq)
            # centre of mass of the car; its rear hitch for the car behind
            for a in range(3):
                loc[a] = geo[GEO_CAR_COM, a]
            _point_at(p, dp, ddp, Rc, om, al, loc, x, wx, c1, c2, q, dq, ddq)
            _put3(C, dC, ddC, n, ic, q, dq, ddq)
            for a in range(3):
                loc[a] = geo[GEO_CAR_REAR_HITCH, a]
            _point_at(p, dp, ddp, Rc, om, al, loc, x, wx, c1, c2, H, dH, ddH)
            if st:
                status[n, c] |= st
                break
            s_ahead = sn
            solved = c
        solved_prev = solved


@njit(cache=True, error_model="numpy", parallel=True)
def solve_train(chunk, ct, s_z, geo, spacing, max_step, lo, hi, check_start, tol, accept_tol,
                max_iter, cos_max_car, max_kingpin, P, dP, ddP, Rb, Om, dOm, C, dC, ddC,
                s_c, d_s_c, dd_s_c, s_star, angles, residual, newton_err, heading,
                s_start, status):
    """:func:`solve_stations` over all stations in chunks of ``chunk`` stations
    shared among numba's threads. Chunks are solved independently (the
    continuation restarts at each), so the chunk size, not the number of
    threads, fixes the result."""
    N = s_z.shape[0]
    for k in prange((N + chunk - 1) // chunk):
        solve_stations(k * chunk, min((k + 1) * chunk, N), ct, s_z, geo, spacing, max_step,
                       lo, hi, check_start, tol, accept_tol, max_iter, cos_max_car,
                       max_kingpin, P, dP, ddP, Rb, Om, dOm, C, dC, ddC, s_c, d_s_c,
                       dd_s_c, s_star, angles, residual, newton_err, heading, s_start,
                       status)

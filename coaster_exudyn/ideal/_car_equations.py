"""Compiled per-station algebra of the ideal kinematics (numba, plain arrays).

The small dense algebra at one station, inlined into
:func:`coaster_exudyn.ideal._kernels.solve_stations`: the 4 x 4 LU solve,
Rodrigues' formula, a Newton step on the four car equations and their
residual, a body-fixed point and its s-derivatives, the implicit-function-
theorem derivatives of a car, and the bogie yaw/pitch solution and its
derivatives. See :mod:`coaster_exudyn.ideal.kinematics` for the equations.

All functions use numba's numpy error model (see
:mod:`coaster_exudyn.ideal._kernels`) and are inlined (``inline="always"``):
scratch arrays are passed in, since allocations or array views per station
would cost more than the arithmetic.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .. import vec3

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

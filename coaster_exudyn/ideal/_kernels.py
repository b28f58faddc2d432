"""Compiled per-station kernels of the ideal kinematics (numba, plain arrays).

:func:`solve_stations`, the whole train
at a range of stations with the track evaluated by the compiled evaluators
of :mod:`coaster_exudyn.tracks._compiled` (same math as ``Track``) and the
per-station algebra of :mod:`coaster_exudyn.ideal._car_equations`, and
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

from ..tracks._compiled import cubic, frame_at, locate, quintic
from ._car_equations import (_bogie_kinematics, _car_derivatives, _car_residual,
                             _newton_step, _point_at, _rodrigues)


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

POINT_FRONT_AXLE_KINGPIN = 0
"""Row of the front axle's left kingpin in ``body_points`` (+1: right) [m, front-axle axes]."""
POINT_FRONT_AXLE_REAR_HITCH = 2
"""Row of the front axle's rear hitch [m, front-axle axes]."""
POINT_FRONT_AXLE_COM = 3
"""Row of the front axle's centre of mass [m, front-axle axes]."""
POINT_FRONT_AXLE_BOGIE_COM = 4
"""Row of the front axle's left bogie's centre of mass (+1: right) [m, bogie axes]."""
POINT_CAR_FRONT_HITCH = 6
"""Row of a car's front hitch [m, car axes]."""
POINT_CAR_KINGPIN = 7
"""Row of a car's left kingpin (+1: right) [m, car axes]."""
POINT_CAR_COM = 9
"""Row of a car's centre of mass [m, car axes]."""
POINT_CAR_BOGIE_COM = 10
"""Row of a car's left bogie's centre of mass (+1: right) [m, bogie axes]."""
POINT_CAR_REAR_HITCH = 12
"""Row of a car's rear hitch [m, car axes]."""
N_BODY_POINTS = 13
"""Rows of the ``body_points`` array of :func:`solve_stations` (all in body axes [m]),
named by the ``POINT_*`` constants above."""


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


# long: the whole train at one station per loop pass, everything of the station in
# registers and the scratch arrays above; cut into compiled helpers each would
# need 30+ of these arrays as arguments (numba inlines at most 30, see
# _bogie_kinematics) or views and tuples per station, whose reference counting
# costs several times the arithmetic
@njit(cache=True, error_model="numpy")
def solve_stations(n0, n1, ct, s_z, body_points, spacing, max_step, lo, hi, check_start, tol,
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

    ct: CompiledTrack; body_points (N_BODY_POINTS, 3): the train's body-fixed
    points, rows ``POINT_*`` (see ``N_BODY_POINTS``);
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
    # scratch of _car_derivatives: R_c h, the track's b, the car's n_c, db/ds,
    # d2b/ds2, e_y, w x e_y, w x (w x e_y), w' x e_y, three cross products, omega_c
    hitch_arm = np.empty(3)
    track_b = np.empty(3)
    car_n = np.empty(3)
    track_b_s = np.empty(3)
    track_b_ss = np.empty(3)
    e_y = np.empty(3)
    w_x_ey = np.empty(3)
    w_x_w_x_ey = np.empty(3)
    w1_x_ey = np.empty(3)
    cd_cross1 = np.empty(3)
    cd_cross2 = np.empty(3)
    cd_cross3 = np.empty(3)
    car_omega = np.empty(3)
    # scratch of _bogie_kinematics: R_c k, omega x R_c k, alpha x R_c k,
    # omega x (omega x R_c k), z_c, y_b, z_b, t_b, omega_b, two cross products,
    # omega_c + psi' z_c
    kingpin_arm = np.empty(3)
    om_x_arm = np.empty(3)
    al_x_arm = np.empty(3)
    om_x_om_x_arm = np.empty(3)
    car_z = np.empty(3)
    bogie_y = np.empty(3)
    bogie_z = np.empty(3)
    bogie_t = np.empty(3)
    bogie_omega = np.empty(3)
    bk_cross1 = np.empty(3)
    bk_cross2 = np.empty(3)
    om_yawed = np.empty(3)
    for a in range(3):
        h[a] = body_points[POINT_CAR_FRONT_HITCH, a]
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
                loc[a] = body_points[POINT_FRONT_AXLE_KINGPIN + si, a]
            _point_at(p, dp, ddp, Fn, om, al, loc, x, wx, c1, c2, op, odp, oddp)
            _put3(P, dP, ddP, n, 1 + si, op, odp, oddp)
            for a in range(3):
                loc[a] = body_points[POINT_FRONT_AXLE_BOGIE_COM + si, a]
            _point_at(op, odp, oddp, Fn, om, al, loc, x, wx, c1, c2, q, dq, ddq)
            _put3(C, dC, ddC, n, 1 + si, q, dq, ddq)
        for a in range(3):
            loc[a] = body_points[POINT_FRONT_AXLE_COM, a]
        _point_at(p, dp, ddp, Fn, om, al, loc, x, wx, c1, c2, q, dq, ddq)
        _put3(C, dC, ddC, n, 0, q, dq, ddq)
        for a in range(3):
            loc[a] = body_points[POINT_FRONT_AXLE_REAR_HITCH, a]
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
                                         A, piv, rhs, x4, hitch_arm, track_b, car_n,
                                         track_b_s, track_b_ss, e_y, w_x_ey, w_x_w_x_ey,
                                         w1_x_ey, cd_cross1, cd_cross2, cd_cross3, car_omega)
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
                    loc[a] = body_points[POINT_CAR_KINGPIN + si, a]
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
                                        ang, Rk, omb, alb, kingpin_arm, om_x_arm, al_x_arm,
                                        om_x_om_x_arm, car_z, bogie_y, bogie_z, bogie_t,
                                        bogie_omega, bk_cross1, bk_cross2, om_yawed)
                angles[n, c - 1, si, 0] = ang[0]
                angles[n, c - 1, si, 1] = ang[1]
                if not (abs(ang[0]) < max_kingpin and abs(ang[1]) < max_kingpin):
                    st |= ST_KINGPIN << si
                residual[n] = max(residual[n], res)
                _put3(P, dP, ddP, n, kb, op, odp, oddp)
                _put_rotation(Rb, Om, dOm, n, kb, Rk, omb, alb)
                for a in range(3):
                    loc[a] = body_points[POINT_CAR_BOGIE_COM + si, a]
                _point_at(op, odp, oddp, Rk, omb, alb, loc, x, wx, c1, c2, q, dq, ddq)
                _put3(C, dC, ddC, n, kb, q, dq, ddq)
            # centre of mass of the car; its rear hitch for the car behind
            for a in range(3):
                loc[a] = body_points[POINT_CAR_COM, a]
            _point_at(p, dp, ddp, Rc, om, al, loc, x, wx, c1, c2, q, dq, ddq)
            _put3(C, dC, ddC, n, ic, q, dq, ddq)
            for a in range(3):
                loc[a] = body_points[POINT_CAR_REAR_HITCH, a]
            _point_at(p, dp, ddp, Rc, om, al, loc, x, wx, c1, c2, H, dH, ddH)
            if st:
                status[n, c] |= st
                break
            s_ahead = sn
            solved = c
        solved_prev = solved


@njit(cache=True, error_model="numpy", parallel=True)
def solve_train(chunk, ct, s_z, body_points, spacing, max_step, lo, hi, check_start, tol, accept_tol,
                max_iter, cos_max_car, max_kingpin, P, dP, ddP, Rb, Om, dOm, C, dC, ddC,
                s_c, d_s_c, dd_s_c, s_star, angles, residual, newton_err, heading,
                s_start, status):
    """:func:`solve_stations` over all stations in chunks of ``chunk`` stations
    shared among numba's threads. Chunks are solved independently (the
    continuation restarts at each), so the chunk size, not the number of
    threads, fixes the result."""
    N = s_z.shape[0]
    for k in prange((N + chunk - 1) // chunk):
        solve_stations(k * chunk, min((k + 1) * chunk, N), ct, s_z, body_points, spacing, max_step,
                       lo, hi, check_start, tol, accept_tol, max_iter, cos_max_car,
                       max_kingpin, P, dP, ddP, Rb, Om, dOm, C, dC, ddC, s_c, d_s_c,
                       dd_s_c, s_star, angles, residual, newton_err, heading, s_start,
                       status)

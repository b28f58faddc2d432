"""Compiled integration of the ideal ride s_z(t) (numba, plain arrays).

The one-DOF ride equation of :mod:`coaster_exudyn.ideal.dynamics`,

    M(s) s'' + 1/2 M'(s) s'^2 + V'(s) = Q_drive(s, s') - Q_diss(s, s'),

with the two works W_diss' = Q_diss v and W_drive' = Q_drive v as states
y = (s, v, W_diss, W_drive), integrated in t by the explicit Runge-Kutta
pair of Dormand and Prince [1]_ (5th order solution, 4th order error
estimate, first same as last) with the standard step-size control [2]_
(RMS norm of the error over atol + rtol |y|, safety 0.9, step ratio in
[0.2, 10]). Why in t and not in s (v^2(s) obeys a first-order ODE between
drives): a ride starts at rest in its station (ds/dt = 0, where t(s) is
singular), its stall is v -> 0 (the same singularity), and every consumer
samples s_z(t) uniformly in t; in t the equation has no singular point.
Why 5(4) and not a higher order: the drive and section laws are C1 ramps
(:mod:`.ride_laws`), whose jumps in the 2nd derivative limit a high-order
method to small steps near them anyway (a demo lap at rtol 1e-10: 6300
steps, 44 000 evaluations; scipy's DOP853 at 1e-11 took 6440 steps).

Dense output: on each step [t0, t1] s(t) is the quintic Hermite interpolant
of (s, v, a) at both ends (the end accelerations are the pair's first and
last stage, no extra evaluation), v(t) its derivative (so v = ds/dt
exactly), the works the cubic Hermite interpolants of (W, W'); its error is
O(h^6) in s, below the solution's. Events (stop, roll-back, s_end, leaving
an open track) are sign changes of their functions between step ends, in
their direction, located on the dense output by the Illinois method [3]_.

The tables (M, V, their derivatives, the load tables; :func:`.dynamics.tabulate`)
are one piecewise polynomial on uniform breaks: ``breaks`` (n + 1,) and
``coefficients`` (n, order, ncol), highest power first in x - breaks[i],
evaluated by Horner's rule at one station for all columns.

References
----------
.. [1] J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta
   formulae", J. Comput. Appl. Math. 6 (1980) 19-26.
.. [2] E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary Differential
   Equations I: Nonstiff Problems", 2nd ed., Springer 1993, sec. II.4
   (step size control, starting step size) and II.5 (RK5(4) of Dormand-Prince).
.. [3] M. Dowell, P. Jarratt, "A modified regula falsi method for computing
   the root of an equation", BIT 11 (1971) 168-174.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from . import ride_laws as laws

GROUP_COLUMNS = 6
"""Columns per group (front axle, cars) of the load table ``RideTables.loads``."""

# ---------------------------------------------------------------- Dormand-Prince 5(4)
C2, C3, C4, C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                           -5103.0 / 18656.0)
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
# 5th minus 4th order weights (the 4th order row: 5179/57600, 0, 7571/16695,
# 393/640, -92097/339200, 187/2100, 1/40)
E1, E3, E4, E5, E6, E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0,
                          -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0)
TABLEAU = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [C2, A21, 0.0, 0.0, 0.0, 0.0, 0.0],
    [C3, A31, A32, 0.0, 0.0, 0.0, 0.0],
    [C4, A41, A42, A43, 0.0, 0.0, 0.0],
    [C5, A51, A52, A53, A54, 0.0, 0.0],
    [1.0, A61, A62, A63, A64, A65, 0.0],
    [1.0, B1, 0.0, B3, B4, B5, B6]])
"""Rows (c_i, a_i1 .. a_i6) of the pair (the last row is the 5th order
solution, the FSAL stage); for the order-condition test."""
ERROR_WEIGHTS = np.array([E1, 0.0, E3, E4, E5, E6, E7])

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

# status codes of integrate_ride
FAILED, HORIZON, STOP, ROLLBACK, S_END, LEFT_TRACK = -1, 0, 1, 2, 3, 4


# ---------------------------------------------------------------- laws
@njit(cache=True, error_model="numpy")
def generalized_forces(row, s, v, ng, length, closed, c_run, c_side, c_up, preload,
                       rho_half, cd_areas, use_rr, use_drag, starts, ends, speeds, fmax,
                       codes, dv, ramp_len, speed_eps, load_eps):
    """(Q_drive, Q_dissipative) [N] at station s, speed v: the laws of
    :mod:`coaster_exudyn.ideal.ride_laws` summed over the groups and drive
    sections. ``row`` is the stacked table row [M, V, M', V', 6 per group,
    car offsets]; ``speed_eps``, ``load_eps``, ``ramp_len`` the smoothing
    constants of those laws [m/s, N, m]."""
    q_diss = 0.0
    if use_rr or use_drag:
        sg = laws.smooth_sign(v, speed_eps)
        for g in range(ng):
            o = 4 + GROUP_COLUMNS * g
            ratio = row[o + 4]
            if use_rr:
                lz = row[o] * v * v + row[o + 1]
                ly = row[o + 2] * v * v + row[o + 3]
                f = laws.group_rolling_resistance(lz, ly, row[o + 5], c_run, c_side, c_up,
                                                  preload, load_eps)
                q_diss += sg * f * ratio
            if use_drag:
                q_diss += laws.aerodynamic_drag(rho_half, cd_areas[g], ratio, v)
    q_drive = 0.0
    nsec = starts.shape[0]
    if nsec > 0:
        nbod = ng
        for k in range(nsec):
            share = 0.0
            for j in range(nbod):
                x = s if j == 0 else s + row[4 + GROUP_COLUMNS * ng + j - 1]
                if closed and (x < 0.0 or x >= length):
                    x = x % length
                share += laws.section_presence(x, starts[k], ends[k], ramp_len)
            if share == 0.0:
                continue
            law = laws.drive_law(codes[k], (speeds[k] - v) / dv)
            q_drive += share / nbod * fmax[k] * law
    return q_drive, q_diss


@njit(cache=True, error_model="numpy")
def table_row(breaks, coefficients, s, row):
    """All columns of the piecewise polynomial at station s [m] into ``row``
    (uniform breaks; s outside them uses the end pieces)."""
    n = coefficients.shape[0]
    x0 = breaks[0]
    h = breaks[1] - breaks[0]
    i = int((s - x0) / h)
    if i < 0:
        i = 0
    elif i > n - 1:
        i = n - 1
    dx = s - breaks[i]
    order = coefficients.shape[1]
    for j in range(coefficients.shape[2]):
        r = coefficients[i, 0, j]
        for k in range(1, order):
            r = r * dx + coefficients[i, k, j]
        row[j] = r


@njit(cache=True, error_model="numpy")
def _accel(s, v, model, row):
    """(a [m/s^2], Q_drive [N], Q_diss [N]) at (s, v); ``row`` a work array."""
    breaks, coefficients, par, ipar, cd_areas, starts, ends, speeds, fmax, codes = model
    length = par[0]
    closed = ipar[1] != 0
    sw = s % length if (closed and (s < 0.0 or s >= length)) else s
    table_row(breaks, coefficients, sw, row)
    q_drive, q_diss = generalized_forces(
        row, sw, v, ipar[0], length, closed, par[1], par[2], par[3], par[4], par[5], cd_areas,
        ipar[2] != 0, ipar[3] != 0, starts, ends, speeds, fmax, codes, par[6], par[7], par[8],
        par[9])
    return (q_drive - q_diss - 0.5 * row[2] * v * v - row[3]) / row[0], q_drive, q_diss


@njit(cache=True, error_model="numpy")
def ride_rhs(s, v, model):
    """(a [m/s^2], Q_drive [N], Q_diss [N]) at station s [m], speed v [m/s]:
    the right-hand side for callers outside the integrator (the start check,
    a reference integration in the tests)."""
    row = np.empty(model[1].shape[2])
    return _accel(s, v, model, row)


@njit(cache=True, error_model="numpy")
def _rhs(y, model, row, f):
    a, q_drive, q_diss = _accel(y[0], y[1], model, row)
    f[0] = y[1]
    f[1] = a
    f[2] = q_diss * y[1]
    f[3] = q_drive * y[1]


# ---------------------------------------------------------------- dense output
@njit(cache=True, error_model="numpy")
def _dense(t0, h, y0, f0, y1, f1, t, out):
    """State at t in [t0, t0 + h] into ``out`` (quintic Hermite of s with its
    derivative as v, cubic Hermite of the works; see the module docstring)."""
    th = (t - t0) / h
    t2, t3 = th * th, th * th * th
    t4, t5 = t3 * th, t3 * t2
    s0, v0, a0, s1, v1, a1 = y0[0], y0[1], f0[1], y1[0], y1[1], f1[1]
    out[0] = ((1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5) * s0
              + (th - 6.0 * t3 + 8.0 * t4 - 3.0 * t5) * h * v0
              + 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5) * h * h * a0
              + (10.0 * t3 - 15.0 * t4 + 6.0 * t5) * s1
              + (-4.0 * t3 + 7.0 * t4 - 3.0 * t5) * h * v1
              + 0.5 * (t3 - 2.0 * t4 + t5) * h * h * a1)
    out[1] = ((-30.0 * t2 + 60.0 * t3 - 30.0 * t4) * (s0 - s1) / h
              + (1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4) * v0
              + 0.5 * (2.0 * th - 9.0 * t2 + 12.0 * t3 - 5.0 * t4) * h * a0
              + (-12.0 * t2 + 28.0 * t3 - 15.0 * t4) * v1
              + 0.5 * (3.0 * t2 - 8.0 * t3 + 5.0 * t4) * h * a1)
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = t3 - 2.0 * t2 + th
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    for k in (2, 3):
        out[k] = h00 * y0[k] + h10 * h * f0[k] + h01 * y1[k] + h11 * h * f1[k]


@njit(cache=True, error_model="numpy")
def _event_value(kind, y, stall_speed, s_end, s_lo, s_hi):
    if kind == STOP:
        return y[1] - stall_speed
    if kind == ROLLBACK:
        return y[1]
    if kind == S_END:
        return y[0] - s_end
    return min(y[0] - s_lo, s_hi - y[0])


@njit(cache=True, error_model="numpy")
def _locate(kind, t0, h, y0, f0, y1, f1, g0, g1, stall_speed, s_end, s_lo, s_hi, tmp):
    """Root of the event function on the dense output in [t0, t0 + h]
    (Illinois regula falsi, to a few ulps of t)."""
    a, b = t0, t0 + h
    ga, gb = g0, g1
    side = 0
    tol = 4.0 * 2.2e-16 * max(abs(b), 1.0)
    for _ in range(200):
        if b - a <= tol:
            break
        c = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
        if not a < c < b:
            c = 0.5 * (a + b)
        _dense(t0, h, y0, f0, y1, f1, c, tmp)
        gc = _event_value(kind, tmp, stall_speed, s_end, s_lo, s_hi)
        if gc == 0.0:
            return c
        if (gc > 0.0) == (gb > 0.0):
            b, gb = c, gc
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a, ga = c, gc
            if side == 1:
                gb *= 0.5
            side = 1
    return b if abs(gb) < abs(ga) else a


@njit(cache=True, error_model="numpy")
def _rms_norm(x, scale):
    acc = 0.0
    for i in range(x.shape[0]):
        r = x[i] / scale[i]
        acc += r * r
    return np.sqrt(acc / x.shape[0])


# ---------------------------------------------------------------- integrator
# long: the whole ride is one compiled loop (step, error control, dense output,
# events); helpers it calls are compiled already, and splitting the loop's body
# would hand its nine running state arrays through every call
@njit(cache=True, error_model="numpy")
def integrate_ride(y_start, model, horizon, s_end, use_s_end, s_lo, s_hi, use_bounds,
                   stall_speed, rtol, atol, max_step, dt_out):
    """Integrate the ride from t = 0, state ``y_start`` (s, v, W_diss, W_drive).

    Stops at the first event (a fall of v through ``stall_speed`` [m/s] or
    through 0, s reaching ``s_end`` [m] if ``use_s_end``, s leaving
    [``s_lo``, ``s_hi``] if ``use_bounds``) or at ``horizon`` [s].

    Returns
    -------
    t (n,), y (n, 4), a (n,), MV (n, 2), status, steps, rejected, evaluations
        Samples every ``dt_out`` [s] and the final state (t of the event or
        horizon; the last sample is the final state), the acceleration and
        (M [kg], V [J]) at each sample, the status code (FAILED, HORIZON,
        STOP, ROLLBACK, S_END, LEFT_TRACK), accepted and rejected steps and
        right-hand side evaluations.
    """
    ncol = model[1].shape[2]
    row = np.empty(ncol)
    n = 4
    y = y_start.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    err = np.empty(n)
    scale = np.empty(n)
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    k5, k6, k7 = np.empty(n), np.empty(n), np.empty(n)
    cap = int(min(horizon / dt_out, 2.0e4)) + 2
    t_out = np.empty(cap)
    y_out = np.empty((cap, n))
    n_out = 0
    evaluations = 0
    _rhs(y, model, row, k1)
    evaluations += 1
    t_out[0] = 0.0
    y_out[0] = y
    n_out = 1
    # starting step (Hairer, Norsett, Wanner, sec. II.4)
    for i in range(n):
        scale[i] = atol + rtol * abs(y[i])
    d0 = _rms_norm(y, scale)
    d1 = _rms_norm(k1, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, horizon)
    for i in range(n):
        ytmp[i] = y[i] + h0 * k1[i]
    _rhs(ytmp, model, row, k2)
    evaluations += 1
    for i in range(n):
        err[i] = k2[i] - k1[i]
    d2 = _rms_norm(err, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.2
    h = min(100.0 * h0, h1, max_step)

    g_old = np.empty(5)
    for kind in (STOP, ROLLBACK, S_END, LEFT_TRACK):
        g_old[kind] = _event_value(kind, y, stall_speed, s_end, s_lo, s_hi)
    y_final = y.copy()
    t = 0.0
    en = 0.0
    h_next = h
    steps = 0
    rejected = 0
    status = HORIZON
    t_stop = horizon
    k_next = 1
    # at most one table interval a step: the dense output between step ends
    # is then as smooth as the tables' own pieces (a step over several
    # intervals misses a short wiggle of M(s) in its interior output)
    ds_table = model[0][1] - model[0][0]
    while True:
        if t >= horizon:
            break
        h = min(h, max_step, ds_table / max(abs(y[1]), 1e-3))
        last = False
        if t + h >= horizon:
            h = horizon - t
            last = True
        if h <= 10.0 * 2.2e-16 * max(abs(t), 1.0):
            status = FAILED
            t_stop = t
            break
        step_rejected = False
        while True:
            for i in range(n):
                ytmp[i] = y[i] + h * A21 * k1[i]
            _rhs(ytmp, model, row, k2)
            for i in range(n):
                ytmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i])
            _rhs(ytmp, model, row, k3)
            for i in range(n):
                ytmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
            _rhs(ytmp, model, row, k4)
            for i in range(n):
                ytmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
            _rhs(ytmp, model, row, k5)
            for i in range(n):
                ytmp[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i]
                                      + A65 * k5[i])
            _rhs(ytmp, model, row, k6)
            for i in range(n):
                y_new[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i]
                                       + B6 * k6[i])
            _rhs(y_new, model, row, k7)
            evaluations += 6
            for i in range(n):
                err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i]
                              + E7 * k7[i])
                scale[i] = atol + rtol * max(abs(y[i]), abs(y_new[i]))
            en = _rms_norm(err, scale)
            if en <= 1.0:
                if en == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * en ** -0.2)
                if step_rejected:
                    factor = min(1.0, factor)
                h_next = h * factor
                break
            factor = max(MIN_FACTOR, SAFETY * en ** -0.2)
            h *= factor
            last = False
            step_rejected = True
            rejected += 1
            if h <= 10.0 * 2.2e-16 * max(abs(t), 1.0):
                break
        if not en <= 1.0:
            status = FAILED
            t_stop = t
            break
        steps += 1
        t_new = horizon if last else t + h
        # events: the earliest sign change in its direction
        t_event = np.inf
        kind_event = HORIZON
        for kind in (STOP, ROLLBACK, S_END, LEFT_TRACK):
            if kind == S_END and not use_s_end:
                continue
            if kind == LEFT_TRACK and not use_bounds:
                continue
            g0 = g_old[kind]
            g1 = _event_value(kind, y_new, stall_speed, s_end, s_lo, s_hi)
            g_old[kind] = g1
            crossed = (g0 <= 0.0 and g1 >= 0.0) if kind == S_END else (g0 >= 0.0 and g1 <= 0.0)
            if crossed and g0 != g1:
                te = _locate(kind, t, h, y, k1, y_new, k7, g0, g1, stall_speed, s_end, s_lo,
                             s_hi, ytmp)
                if te < t_event:
                    t_event, kind_event = te, kind
        t_end_step = t_new
        if kind_event != HORIZON:
            t_end_step = t_event
        # samples inside the step
        while k_next * dt_out <= t_end_step + 1e-9 * dt_out:
            if n_out == t_out.shape[0]:
                t_grow = np.empty(2 * n_out)
                y_grow = np.empty((2 * n_out, n))
                t_grow[:n_out] = t_out
                y_grow[:n_out] = y_out
                t_out, y_out = t_grow, y_grow
            tk = k_next * dt_out
            _dense(t, h, y, k1, y_new, k7, min(tk, t_new), ytmp)
            t_out[n_out] = tk
            y_out[n_out] = ytmp
            n_out += 1
            k_next += 1
        if kind_event != HORIZON:
            _dense(t, h, y, k1, y_new, k7, t_event, y_final)
            status = kind_event
            t_stop = t_event
            break
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            k1[i] = k7[i]
        h = h_next
        if last:
            break
    if status == HORIZON or status == FAILED:
        t_stop = t
        y_final[:] = y
    # the last sample is the final state: appended unless the grid ends on it
    if t_out[n_out - 1] < t_stop - 1e-12:
        if n_out == t_out.shape[0]:
            t_grow = np.empty(n_out + 1)
            y_grow = np.empty((n_out + 1, n))
            t_grow[:n_out] = t_out
            y_grow[:n_out] = y_out
            t_out, y_out = t_grow, y_grow
        t_out[n_out] = t_stop
        y_out[n_out] = y_final
        n_out += 1
    else:
        y_out[n_out - 1] = y_final
    t_out = t_out[:n_out].copy()
    y_out = y_out[:n_out].copy()
    acc = np.empty(n_out)
    mv = np.empty((n_out, 2))
    for i in range(n_out):
        a, _, _ = _accel(y_out[i, 0], y_out[i, 1], model, row)
        acc[i] = a
        mv[i, 0] = row[0]
        mv[i, 1] = row[1]
    return t_out, y_out, acc, mv, status, steps, rejected, evaluations

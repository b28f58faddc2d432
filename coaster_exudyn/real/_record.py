"""The recorder's per-step work in compiled code (:class:`~coaster_exudyn.real.recorder.Recorder`).

Every step the recorder integrates the power of the contact forces and of
the drive (trapezoidal rule); at the output times it samples the state
into preallocated arrays. Done from Python that was ~50 numpy and Exudyn
calls a step (~100 us of CPU, about a tenth of a 3-car run); here it is one
call a step (:func:`step`) and one more at each output time
(:func:`sample`), on views of Exudyn's state vectors.

Bit for bit the values the Python recorder wrote: the same floating-point
operations in the same order (no fastmath, so no fused multiply-adds), and
the sums over the wheels by numpy's own pairwise summation
(:func:`pairwise_sum`; ``tests/test_real_recorder_kernel.py`` holds it to
``ndarray.sum``).

The float state ``st`` of a run (:data:`ST_NCOLS` values) is owned by the
recorder and changed only here.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..contact.kernel import D_DELTA, D_EEL, D_POWER, D_S
from . import _state

ST_T_PREV = 0       # time of the last step [s] (NaN before the first)
ST_P_CONTACT = 1    # power of the contact forces at the last step [W]
ST_P_DRIVE = 2      # power of the drive at the last step [W]
ST_W_CONTACT = 3    # work of the contact forces since the start [J]
ST_W_DRIVE = 4      # work of the drive since the start [J]
ST_NEXT_OUT = 5     # next output time [s]
ST_DT_OUT = 6       # output step [s]
ST_LAM = 7          # drive force of the last step [N]
ST_NCOLS = 8

# what step() returns
NEED_CONTACT = -1   # the contact's last evaluation is not at this state: evaluate, call again
NO_SAMPLE = 0       # no output at this step
SAMPLE = 1          # an output time: call sample()

# what sample() returns (OK: all is well; else the check that stopped the run)
OK = 0
NON_FINITE = 1      # a wheel with a non-finite gap (index in flag[0])
DERAILED = 2        # a wheel's gap above the limit (index in flag[0])
OFF_TRACK = 3       # a wheel off the end of an open track (index in flag[0])


@njit(cache=True, error_model="numpy")
def _block_sum(a, lo, n):
    """numpy's sum of a block of at most 128 values (see :func:`pairwise_sum`)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    i = 8
    m = n - n % 8
    while i < m:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True, error_model="numpy")
def pairwise_sum(a, lo, n):
    """Sum of ``a[lo:lo + n]`` in numpy's order (``pairwise_sum`` of its
    add loops: 8 accumulators in blocks of at most 128 values, a longer
    range split in two halves, a multiple of 8 first), so that a compiled
    sum equals ``ndarray.sum`` bit for bit. numpy's recursion is unrolled
    into an explicit stack: numba's on-disk cache of a recursive function
    crashed the process that loaded it (numba 0.6x)."""
    # + 0.0: numpy's sum starts from +0.0, so a range of -0.0 only sums to
    # +0.0 (x + 0.0 is x for every other x)
    if n <= 128:
        return _block_sum(a, lo, n) + 0.0
    depth = 130                    # > 2 log2(n): the halves shrink by 2 per level
    f_lo = np.empty(depth, np.int64)
    f_n = np.empty(depth, np.int64)
    f_stage = np.zeros(depth, np.int64)
    vals = np.empty(depth)
    top, nv = 0, 0
    f_lo[0], f_n[0] = lo, n
    while top >= 0:
        l, m = f_lo[top], f_n[top]
        if m <= 128:
            vals[nv] = _block_sum(a, l, m)
            nv += 1
            top -= 1
            continue
        n2 = m // 2
        n2 -= n2 % 8
        if f_stage[top] == 0:          # the first half
            f_stage[top] = 1
            top += 1
            f_lo[top], f_n[top], f_stage[top] = l, n2, 0
        elif f_stage[top] == 1:        # the second half
            f_stage[top] = 2
            top += 1
            f_lo[top], f_n[top], f_stage[top] = l + n2, m - n2, 0
        else:                          # both done: first + second
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            top -= 1
    return vals[0] + 0.0


@njit(cache=True, error_model="numpy")
def _same_bits(q, ltg, last):
    """True if ``q[ltg]`` equals ``last`` bit for bit."""
    if last.shape[0] != ltg.shape[0]:
        return False
    qb = q.view(np.int64)
    lb = last.view(np.int64)
    for i in range(ltg.shape[0]):
        if qb[ltg[i]] != lb[i]:
            return False
    return True


@njit(cache=True, error_model="numpy")
def step(t, q, qt, ae, ae_index, ltg, contact_q, contact_qt, evaluated, diag, tt, fa_off, st):
    """One step's work integration; returns :data:`NEED_CONTACT`,
    :data:`NO_SAMPLE` or :data:`SAMPLE`.

    q, qt, ae : Exudyn's ODE2 coordinates, velocities and AE coordinates.
    ltg, contact_q, contact_qt, evaluated, diag : the contact object's
        coordinates and its last force evaluation (``ContactArrays``): its
        ``diag`` is this state's only if it was evaluated at ``q[ltg]``,
        ``qt[ltg]`` bit for bit, otherwise nothing is done and
        :data:`NEED_CONTACT` asks for an evaluation.
    tt : unit tangent of the drive's target at t; fa_off : first ODE2
        index of the front axle.
    """
    if not (evaluated and _same_bits(q, ltg, contact_q) and _same_bits(qt, ltg, contact_qt)):
        return NEED_CONTACT
    nw = diag.shape[0]
    p_contact = pairwise_sum(diag[:, D_POWER], 0, nw)
    # Exudyn's constraint force on the coordinates is -C_q^T lambda
    lam = -ae[ae_index]
    o = fa_off
    p_drive = lam * (tt[0] * qt[o] + tt[1] * qt[o + 1] + tt[2] * qt[o + 2])
    if np.isnan(st[ST_T_PREV]):
        st[ST_T_PREV] = t
        st[ST_P_CONTACT] = p_contact
        st[ST_P_DRIVE] = p_drive
    dt = t - st[ST_T_PREV]
    st[ST_W_CONTACT] += 0.5 * dt * (p_contact + st[ST_P_CONTACT])
    st[ST_W_DRIVE] += 0.5 * dt * (p_drive + st[ST_P_DRIVE])
    st[ST_T_PREV] = t
    st[ST_P_CONTACT] = p_contact
    st[ST_P_DRIVE] = p_drive
    st[ST_LAM] = lam
    if t + 1e-12 < st[ST_NEXT_OUT]:
        return NO_SAMPLE
    st[ST_NEXT_OUT] += st[ST_DT_OUT]
    return SAMPLE


@njit(cache=True, error_model="numpy")
def sample(k, t, q, qt, qtt, diag, r_cl, tt, fa_off, fa_ref, spin_idx, st,
           qref, body_off, body_mass, body_com, body_J, car_off, car_com, g0,
           derail_limit, open_length,
           out_t, out_car_acc, out_omega, out_alpha, out_diag, out_kin, out_spin, out_pot,
           out_el, out_wc, out_lam, out_wd, out_res, flag):
    """Row ``k`` of the recorder's arrays at output time t, then the
    derailment checks: returns :data:`OK`, :data:`NON_FINITE`,
    :data:`DERAILED` or :data:`OFF_TRACK` (the wheel in ``flag[0]``).

    ``out_kin`` gets the bodies' kinetic energy and ``out_spin`` the wheels'
    rolling rates ``qt[spin_idx]``; the recorder adds their spin energy
    afterwards (numpy's dot product, as before). ``open_length`` < 0: a
    closed track (no end to run off)."""
    nw = diag.shape[0]
    out_t[k] = t
    _state.car_motion(q, qt, qtt, qref, car_off, car_com, g0, out_car_acc[k], out_omega[k],
                      out_alpha[k])
    for w in range(nw):
        for c in range(diag.shape[1]):
            out_diag[k, w, c] = diag[w, c]
    T, V = _state.energies(q, qt, qref, body_off, body_mass, body_com, body_J, g0)
    out_kin[k] = T
    for i in range(spin_idx.shape[0]):
        out_spin[k, i] = qt[spin_idx[i]]
    out_pot[k] = V
    out_el[k] = pairwise_sum(diag[:, D_EEL], 0, nw)
    out_wc[k] = st[ST_W_CONTACT]
    out_lam[k] = st[ST_LAM]
    out_wd[k] = st[ST_W_DRIVE]
    o = fa_off
    x0 = fa_ref[0] + q[o]
    x1 = fa_ref[1] + q[o + 1]
    x2 = fa_ref[2] + q[o + 2]
    out_res[k] = tt[0] * (x0 - r_cl[0]) + tt[1] * (x1 - r_cl[1]) + tt[2] * (x2 - r_cl[2])
    # derailment: a wheel far from its rail, or off an open track
    for w in range(nw):
        if not np.isfinite(-diag[w, D_DELTA]):
            flag[0] = w
            return NON_FINITE
    worst = 0
    for w in range(1, nw):
        if -diag[w, D_DELTA] > -diag[worst, D_DELTA]:
            worst = w
    if nw > 0 and -diag[worst, D_DELTA] > derail_limit:
        flag[0] = worst
        return DERAILED
    if open_length >= 0.0:
        for w in range(nw):
            if diag[w, D_S] < 0.0 or diag[w, D_S] > open_length:
                flag[0] = w
                return OFF_TRACK
    return OK

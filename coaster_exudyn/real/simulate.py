"""Run the real system along the ideal ride: ``simulate(track, train, ...)``.

The ideal ride s_z(t) (paper sect. 2.1) drives the front axle; the real
system starts from the ideal configuration at s_z(t_start) with the ideal
velocities, each wheel's deflection pre-set by dynamic relaxation under the
moving train's d'Alembert loads (:func:`settle_static`) and the initial
accelerations taken from the ideal motion (:func:`set_initial_accelerations`),
so that the start transient, the peak at t = 0 of the paper's Figure 4, is
gone (0.007 g on the first drop, tests/test_real_start.py).

Solver settings (generalized-alpha, EigenSparse, modified Newton with the
kernel's Jacobian) and the default step come from the step-convergence
study in ``scripts/step_study.py`` (its numbers are in the README).
"""
from __future__ import annotations

import json
import platform
import sys
import time
from dataclasses import asdict
from pathlib import Path

import exudyn as exu
import numpy as np
from scipy.interpolate import CubicSpline

from .. import G0, __version__
from ..contact import kernel as K
from ..errors import InputError, SimulationError
from . import _state
from .builder import (BodyState, InitialState, RealOptions, build_real_system,
                      front_axle_pitch_joint)
from .results import RideResult, attach_seat_loads

DEFAULT_STEP = 1e-3
"""Time step [s] (see the step-convergence study)."""
DEFAULT_OUTPUT_STEP = 2e-3
"""Output sampling [s]: 500 Hz, above the 150 Hz ASTM practice and 5x the
highest frequency of interest (100 Hz, ISO 2631-1 band limit)."""
DERAIL_LIMIT = 0.02
"""A wheel whose gap to its rail exceeds 20 mm (delta < -20 mm) has left the
rail: the guide geometry no longer holds and the run stops."""


class _RideSpline:
    """C2 interpolant of the ideal ride s_z(t) with its derivatives."""

    def __init__(self, t, s):
        self._cs = CubicSpline(np.asarray(t, float), np.asarray(s, float))
        self.t0, self.t1 = float(t[0]), float(t[-1])

    def __call__(self, t, der=0):
        return self._cs(np.clip(t, self.t0, self.t1), der)

    def shifted(self, t_start):
        """s_z(t_start + t) as a piecewise cubic for the compiled drive."""
        return _ShiftedCubic(self, t_start)


class _ShiftedCubic:
    """``breaks``/``coefs`` of s_z(t_start + t) (CubicSpline layout)."""

    def __init__(self, ride, t_start):
        self._ride, self._t_start = ride, float(t_start)
        self.breaks = ride._cs.x - self._t_start
        self.coefs = ride._cs.c

    def __call__(self, t):
        return float(self._ride(self._t_start + t))


def initial_state(track, train, kin, index, v, a=0.0) -> InitialState:
    """InitialState from an ideal KinematicsSolution station."""
    bs = kin.body_states(index, v, a)

    def st(i):
        return BodyState(bs.position[i].copy(), bs.rotation[i].copy(), bs.velocity[i].copy(),
                         bs.angular_velocity[i].copy(), bs.acceleration[i].copy(),
                         bs.angular_acceleration[i].copy())

    cars = [st(3 * c) for c in range(1, train.n_cars + 1)]
    bogies = [[st(3 * c + 1), st(3 * c + 2)] for c in range(1, train.n_cars + 1)]
    s0 = float(kin.s_z[index])
    s_rail = [s0, s0]
    for c in range(train.n_cars):
        s_rail += [float(kin.s_star[index, c, 0]), float(kin.s_star[index, c, 1])]
    if track.closed:
        s_rail = [track.wrap(x) for x in s_rail]
    return InitialState(s_z=s0, v=float(v), front_axle=st(0), cars=cars, bogies=bogies,
                        s_rail=np.array(s_rail, float))


def set_initial_accelerations(mbs, handles):
    """Initial accelerations of the rigid bodies from the ideal motion.

    Exudyn's start of generalized-alpha computes initial accelerations from
    the equations of motion, which does not see the drive's prescribed
    acceleration (its rheonomic constraint is given on position level only):
    the run then starts with the settled state's zero longitudinal
    acceleration and catches up over ~50 ms (0.8 g on the first drop). Here
    q_tt is set from the ideal body accelerations instead: translation from
    the origin's acceleration, Euler parameters from
    p_tt = G^T alpha / 4 - |p_t|^2 p (G G^T = 4 I, G p = 0, p^T p = 1).
    Rolling coordinates start with zero spin acceleration.
    """
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    qtt = np.array(sd.GetODE2Coordinates_tt(configuration=init))
    qt = np.array(sd.GetODE2Coordinates_t(configuration=init))
    q = np.array(sd.GetODE2Coordinates(configuration=init))
    for node, st in zip(handles.body_nodes, handles.body_states):
        if st.acceleration is None or st.alpha is None:
            return False
        o = mbs.GetNodeODE2Index(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
        p = ref[3:7] + q[o + 3:o + 7]
        pt = qt[o + 3:o + 7]
        G = _ep_G(p)
        qtt[o:o + 3] = st.acceleration
        qtt[o + 3:o + 7] = G.T @ st.alpha / 4.0 - (pt @ pt) * p
    sd.SetODE2Coordinates_tt(qtt, configuration=init)
    return True


def ideal_car_gloads(track, train, s_z, v, a):
    """Rigid-train chassis CM g-loads per car in car axes [g], gravity felt."""
    from ..ideal.kinematics import solve_kinematics
    kin = solve_kinematics(track, train, s_z)
    acc = kin.dd_car_com * (v * v)[:, None, None] + kin.d_car_com * a[:, None, None]
    felt = acc - np.array([0.0, 0.0, -G0])
    return np.einsum("ncji,ncj->nci", kin.car_rotation, felt) / G0


def _implicit_settings(step, t_end, spectral_radius):
    """Generalized-alpha with EigenSparse and modified Newton (the kernel
    supplies the Jacobian; it is refreshed only when Newton slows down)."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = int(round(t_end / step))
    ti.endTime = t_end
    ti.verboseMode = 0
    ti.newton.useModifiedNewton = True
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.show.statistics = False
    return ss


NEWTON_RELATIVE_TOLERANCE = 1e-8
"""Relative tolerance of Exudyn's Newton in each implicit step [-]."""
NEWTON_ABSOLUTE_TOLERANCE = 1e-6
"""Absolute tolerance of Exudyn's Newton (residual of the equations, ~N)."""


def _solver_settings(step, t_end, output_step, solution_file):
    ss = _implicit_settings(step, t_end, spectral_radius=0.8)
    ti = ss.timeIntegration
    # Newton tolerances: with 1e-6 / 1e-4 the step study's differences grow
    # from 0.0006 g to 0.0011-0.0013 g (longitudinal), the Newton error then
    # dominating the step error; 15 % fewer contact calls do not pay for that
    ti.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    ti.newton.absoluteTolerance = NEWTON_ABSOLUTE_TOLERANCE
    ti.newton.maxModifiedNewtonIterations = 12
    ti.adaptiveStep = True
    ti.minimumStepSize = step / 64
    if solution_file is not None:
        ss.solution.file.write = True
        ss.solution.file.name = str(solution_file)
        ss.solution.file.writePeriod = output_step
    return ss


SETTLE_TIME = 0.6
"""Duration [s] of the settling run; the slowest contact mode (car bounce on
its running wheels, ~10 Hz, with generalized-alpha at spectral radius 0)
has decayed below 1 % of its start amplitude by then."""


def _gravity_loads(mbs):
    """Body number -> number of its gravity load (LoadMassProportional)."""
    loads = {}
    for ln in range(mbs.systemData.NumberOfLoads()):
        ld = mbs.GetLoad(ln)
        if ld.get("loadType") == "MassProportional":
            body = mbs.GetMarker(ld["markerNumber"]).get("bodyNumber")
            if body is not None:
                loads[int(body)] = ln
    return loads


def _inertial_loads(mbs, handles, gravity):
    """(load number, m g, m (g - a_cm)) per body with an ideal acceleration."""
    loads = _gravity_loads(mbs)
    out = []
    for node, st, (m, com, _J) in zip(handles.body_nodes, handles.body_states, handles.body_props):
        if st.acceleration is None or st.alpha is None:
            return []
        body = next((b for b in loads if int(mbs.GetObject(b)["nodeNumber"]) == node), None)
        if body is None:
            return []
        r = st.rotation @ np.asarray(com, float)
        a_cm = st.acceleration + np.cross(st.alpha, r) + np.cross(st.omega, np.cross(st.omega, r))
        out.append((loads[body], np.asarray(gravity, float), np.asarray(gravity, float) - a_cm))
    return out


def settle_static(mbs, handles, s0, settle_time=SETTLE_TIME, step=2e-3, inertial=True,
                  gravity=(0.0, 0.0, -G0)):
    """Pre-set every wheel's deflection to its quasi-static value at s0.

    A static solve is singular here (the rolling coordinates have no
    stiffness), so the statics are found by dynamic relaxation: the train
    held by the frozen drive at s0, started at rest, integrated with maximal
    numerical damping until the contact forces balance the loads. With
    ``inertial`` (and ideal accelerations in the handles' body states) each
    body's load is m (g - a_cm) of the ideal motion while settling (the
    d'Alembert loads of the moving train: crest unloading, valley and curve
    loading), then gravity again. The relaxed configuration becomes the
    initial one; the velocities are restored to those of the ideal system.
    """
    sd = mbs.systemData
    swaps = _inertial_loads(mbs, handles, gravity) if inertial else []
    for ln, _g, load in swaps:
        mbs.SetLoadParameter(ln, "loadVector", list(map(float, load)))
    init = exu.ConfigurationType.Initial
    v0 = np.array(sd.GetODE2Coordinates_t(configuration=init))
    handles.drive_state["frozen_s"] = s0
    # creep forces at standstill hold no load in statics and make the
    # relaxation stiff: normal contact only while settling
    opt = handles.contact.opt
    tangential = opt[K.OPT_TANGENTIAL]
    opt[K.OPT_TANGENTIAL] = 0.0
    sd.SetODE2Coordinates_t(np.zeros_like(v0), configuration=init)
    ss = _implicit_settings(step, settle_time, spectral_radius=0.0)
    try:
        mbs.SolveDynamic(ss)
    finally:
        handles.drive_state["frozen_s"] = None
        opt[K.OPT_TANGENTIAL] = tangential
        for ln, grav, _load in swaps:
            mbs.SetLoadParameter(ln, "loadVector", list(map(float, grav)))
    current = exu.ConfigurationType.Current
    q0 = np.array(sd.GetODE2Coordinates(configuration=init))
    q1 = np.array(sd.GetODE2Coordinates(configuration=current))
    sd.SetODE2Coordinates(q1, configuration=init)
    sd.SetAECoordinates(np.array(sd.GetAECoordinates(configuration=current)), configuration=init)
    sd.SetODE2Coordinates_t(_transported_velocities(mbs, handles, q0, q1, v0), configuration=init)


def _transported_velocities(mbs, handles, q0, q1, v0):
    """Velocities of the settled configuration moving with the ideal motion.

    The ideal velocities belong to the ideal configuration. Imposed on the
    settled one (every body shifted by its deflection u, up to ~7 mm under
    5 g), they violate the velocity level of the joints and the drive by
    omega x u (0.01 m/s at 1 rad/s of pitch rate in a pull-out), which the
    integrator takes up as an impulse: a start spike growing like 1/step.
    Here each body keeps its ideal angular velocity omega and gets
    v = v_ideal + omega x u, i.e. the deflected train is carried along
    rigidly by the ideal motion; Euler-parameter rates follow from the
    settled parameters, p_t = G(p)^T omega / 4.
    """
    qt = v0.copy()
    for node in handles.body_nodes:
        o = mbs.GetNodeODE2Index(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
        p_ideal = ref[3:7] + q0[o + 3:o + 7]
        G_ideal = _ep_G(p_ideal)
        omega = G_ideal @ v0[o + 3:o + 7]
        u = q1[o:o + 3] - q0[o:o + 3]
        qt[o:o + 3] = v0[o:o + 3] + np.cross(omega, u)
        p = ref[3:7] + q1[o + 3:o + 7]
        qt[o + 3:o + 7] = _ep_G(p).T @ omega / 4.0
    return qt


def project_velocities(mbs, handles):
    """Make the initial velocities satisfy every velocity constraint exactly.

    The transported velocities (:func:`_transported_velocities`) still leave
    (omega_A - omega_B) x u at each joint between bodies A and B whose ideal
    angular velocities differ (a bogie pitching against its car in a
    curvature transition), again an impulse at the start. The smallest
    correction dq_t with C_q (q_t - dq_t) + C_t = 0 is
    dq_t = C_q^T (C_q C_q^T)^-1 (C_q q_t + C_t), with C_q from Exudyn's
    linearization and C_t nonzero only for the rheonomic drive constraint
    (by a forward difference in time). Returns the largest |dq_t|.
    """
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.staticSolver.verboseMode = 0
    out = mbs.ComputeLinearizedSystem(ss, projectIntoConstraintNullspace=False,
                                      returnConstraintJacobian=True)
    C = np.array(out[3], float).T
    if C.size == 0:
        return 0.0
    qt = np.array(sd.GetODE2Coordinates_t(configuration=init))
    q = np.array(sd.GetODE2Coordinates(configuration=init))
    node = handles.front_axle_node
    o = mbs.GetNodeODE2Index(node)
    x = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)[:3] + q[o:o + 3]
    eps = 1e-6

    def drive_c(t):
        _s, r, tt = handles.drive_point(t)
        return float(np.dot(tt, x - np.asarray(r)))

    Ct = np.zeros(C.shape[0])
    ae = int(sd.GetObjectLTGAE(handles.drive_object)[0])
    Ct[ae] = (drive_c(eps) - drive_c(0.0)) / eps
    residual = C @ qt + Ct
    dq = C.T @ np.linalg.lstsq(C @ C.T, residual, rcond=None)[0]
    sd.SetODE2Coordinates_t(qt - dq, configuration=init)
    return float(np.abs(dq).max())


def _ep_G(p):
    """G(p) with omega = G(p) p_t for Euler parameters (world frame)."""
    return 2.0 * np.array([[-p[1], p[0], -p[3], p[2]], [-p[2], p[3], p[0], -p[1]],
                           [-p[3], -p[2], p[1], p[0]]])


class _Recorder:
    """Post-step recorder of everything the result needs, at output times."""

    def __init__(self, mbs, handles, train, ride, t_start, output_step, progress, t_end,
                 open_track_length, callback=None):
        self.mbs, self.h, self.train, self.ride = mbs, handles, train, ride
        self.t_start, self.dt_out, self.progress, self.t_end = t_start, output_step, progress, t_end
        self.next_out = 0.0
        self.rows = {k: [] for k in ("t", "car_acc", "diag", "kin", "pot", "el", "wc",
                                     "lam", "wd", "res")}
        self.t_prev = None
        self.p_prev = (0.0, 0.0)
        self.work_contact = 0.0
        self.work_drive = 0.0
        ltg = mbs.systemData.GetObjectLTGODE2(handles.contact_object)
        self.ltg = np.asarray(ltg, int)
        self.ae = int(mbs.systemData.GetObjectLTGAE(handles.drive_object)[0])
        sd = mbs.systemData
        # reference coordinates of the body nodes at their system indices
        # (GetODE2CoordinatesTotal() aborted the process here, Exudyn 1.13.6)
        self.body_off = np.array([mbs.GetNodeODE2Index(n) for n in handles.body_nodes], np.int64)
        self.qref_all = np.zeros(len(sd.GetODE2Coordinates()))
        for n, o in zip(handles.body_nodes, self.body_off):
            self.qref_all[o:o + 7] = np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), float)
        self.body_mass = np.array([p[0] for p in handles.body_props], float)
        self.body_com = np.array([np.asarray(p[1], float) for p in handles.body_props])
        self.body_J = np.array([np.asarray(p[2], float).reshape(9) for p in handles.body_props])
        self.car_off = np.array([mbs.GetNodeODE2Index(n) for n in handles.car_nodes], np.int64)
        self.car_com = np.array([np.asarray(c, float) for c in handles.car_com_local])
        self.spin_J = train.wheel_table().polar_inertia
        self.wall0 = time.perf_counter()
        self.next_report = 0.0
        self.stop_message = ""
        self.open_length = open_track_length
        self.labels = train.wheel_labels
        self.track = None        # set by simulate(): names the element in messages
        self.callback = callback

    def _energies(self, q_all, qt_all):
        T, V = _state.energies(q_all, qt_all, self.qref_all, self.body_off, self.body_mass,
                               self.body_com, self.body_J, G0)
        spin_rates = qt_all[self.ltg[-len(self.spin_J):]]
        return T + 0.5 * float(self.spin_J @ (spin_rates ** 2)), V

    def car_acc(self, q_all, qt_all):
        """Felt CM load of each car [g]; keeps its angular velocity and
        acceleration (car axes) in ``rows["car_omega"]``, ``rows["car_alpha"]``
        for the seat loads."""
        sd = self.mbs.systemData
        qtt_all = np.asarray(sd.GetODE2Coordinates_tt())
        out = np.empty((self.train.n_cars, 3))
        omega, alpha = np.empty_like(out), np.empty_like(out)
        _state.car_motion(q_all, qt_all, qtt_all, self.qref_all, self.car_off,
                          self.car_com, G0, out, omega, alpha)
        self.rows.setdefault("car_omega", []).append(omega)
        self.rows.setdefault("car_alpha", []).append(alpha)
        return out

    def __call__(self, mbs, t):
        # work of the contact forces and of the drive: integrated every step
        # (the drive force can alternate from step to step after the start;
        # sampling it at the output rate would alias it)
        sd = mbs.systemData
        q_all = np.asarray(sd.GetODE2Coordinates())
        qt_all = np.asarray(sd.GetODE2Coordinates_t())
        c = self.h.contact
        c.forces(q_all[self.ltg], qt_all[self.ltg])
        p_contact = float(c.diag[:, K.D_POWER].sum())
        lam = -float(np.asarray(sd.GetAECoordinates())[self.ae])
        s, r_cl, tt = self.h.drive_point(t)
        v_fa = np.asarray(mbs.GetNodeOutput(self.h.front_axle_node, exu.OutputVariableType.Velocity))
        p_drive = lam * float(tt[0] * v_fa[0] + tt[1] * v_fa[1] + tt[2] * v_fa[2])
        if self.t_prev is None:
            self.t_prev, self.p_prev = t, (p_contact, p_drive)
        dt = t - self.t_prev
        self.work_contact += 0.5 * dt * (p_contact + self.p_prev[0])
        self.work_drive += 0.5 * dt * (p_drive + self.p_prev[1])
        self.t_prev, self.p_prev = t, (p_contact, p_drive)
        if t + 1e-12 < self.next_out:
            return True
        self.next_out += self.dt_out
        diag = c.diag.copy()
        x_fa = np.asarray(mbs.GetNodeOutput(self.h.front_axle_node, exu.OutputVariableType.Position))
        T, V = self._energies(q_all, qt_all)
        r = self.rows
        r["t"].append(t)
        r["car_acc"].append(self.car_acc(q_all, qt_all))
        r["diag"].append(diag)
        r["kin"].append(T)
        r["pot"].append(V)
        r["el"].append(diag[:, K.D_EEL].sum())
        r["wc"].append(self.work_contact)
        # Exudyn's constraint force on the coordinates is -C_q^T lambda
        r["lam"].append(lam)
        r["wd"].append(self.work_drive)
        r["res"].append(float(tt[0] * (x_fa[0] - r_cl[0]) + tt[1] * (x_fa[1] - r_cl[1])
                              + tt[2] * (x_fa[2] - r_cl[2])))
        # derailment: a wheel far from its rail, or off an open track
        gap = -diag[:, K.D_DELTA]
        if not np.all(np.isfinite(gap)):          # a degenerate state: nan/inf forces
            bad = int(np.argmin(np.isfinite(gap)))
            self.stop_message = self._wheel_message(t, s, bad, "has a non-finite contact state")
            return False
        worst = int(np.argmax(gap))
        if gap[worst] > DERAIL_LIMIT:
            self.stop_message = self._wheel_message(t, s, worst, f"left its rail: gap {gap[worst] * 1e3:.1f} mm "
                                                                 f"> {DERAIL_LIMIT * 1e3:.0f} mm")
            return False
        if self.open_length is not None:
            sw = diag[:, K.D_S]
            bad = np.nonzero((sw < 0.0) | (sw > self.open_length))[0]
            if len(bad):
                self.stop_message = self._wheel_message(t, s, int(bad[0]), "ran off the end of the open track")
                return False
        if self.callback is not None and self.callback(t, self.t_end, s) is False:
            self.stop_message = f"t = {t:.4f} s, s_z = {s:.3f} m: stopped on request (interrupted)"
            return False
        if self.progress and t >= self.next_report:
            wall = time.perf_counter() - self.wall0
            print(f"  t = {t:7.3f} / {self.t_end:.3f} s   s_z = {s:8.2f} m   "
                  f"sim/wall = {t / wall if wall > 0 else 0.0:5.2f}", file=sys.stderr, flush=True)
            self.next_report += max(self.t_end / 20.0, 0.5)
        return True

    def _wheel_message(self, t, s, w, what):
        car, side, wtype, pos = self.labels[w]
        body = "front axle" if car == 0 else f"car {car}"
        where = _element_phrase(self.track, s) if self.track is not None else ""
        return (f"t = {t:.4f} s, s_z = {s:.3f} m{where}: {body}, {side} bogie, {pos} {wtype} "
                f"wheel {what}")

    def result(self, ride_v, ride_a, t_start, track, train, metadata, partial, message):
        r = self.rows
        t = np.array(r["t"])
        n = len(t)
        s_z = np.array([float(self.ride(t_start + x)) for x in t]) if n else np.zeros(0)
        v = ride_v(t_start + t) if n else np.zeros(0)
        a = ride_a(t_start + t) if n else np.zeros(0)
        el = np.array(r["el"])
        # dissipated = -(work of the contact forces) - change of elastic energy
        dissipated = (-(np.array(r["wc"]) - r["wc"][0]) - (el - el[0])) if n else np.zeros(0)
        drive_work = (np.array(r["wd"]) - r["wd"][0]) if n else np.zeros(0)
        try:
            ideal = ideal_car_gloads(track, train, s_z, v, a) if n else np.zeros((0, train.n_cars, 3))
        except Exception:  # the ideal comparison must not lose the real results
            ideal = np.full((n, train.n_cars, 3), np.nan)
        result = RideResult(
            t=t, s_z=s_z, v=np.asarray(v), car_acc=np.array(r["car_acc"]).reshape(n, train.n_cars, 3),
            car_acc_ideal=ideal, wheel_diag=np.array(r["diag"]).reshape(n, -1, K.D_NCOLS),
            kinetic=np.array(r["kin"]), potential=np.array(r["pot"]), elastic=el,
            dissipated=dissipated, drive_work=drive_work, drive_force=np.array(r["lam"]),
            constraint_residual=np.array(r["res"]), wheel_labels=list(self.labels),
            metadata=metadata, partial=partial, message=message)
        shape = (n, train.n_cars, 3)
        return attach_seat_loads(result, track, train, ride_a(t_start + t) if n else np.zeros(0),
                                 np.array(r.get("car_omega", [])).reshape(shape),
                                 np.array(r.get("car_alpha", [])).reshape(shape))


def _element_name(track, s):
    """Name of the track element at station s, or "" (no element names)."""
    extents = getattr(track, "element_extents", None) or {}
    if track.closed:
        s = float(track.wrap(s))
    for name, (a, b) in extents.items():
        if a <= s < b:
            return name
    return ""


def _element_phrase(track, s):
    name = _element_name(track, s)
    return f", element {name!r}" if name else ""


def _failure_diagnosis(rec, diag_now):
    """What diverged: the wheel whose contact state moved most between the
    last accepted output and the solver's last contact evaluation (the
    failing Newton iterate), with its penetration and force in both."""
    if not rec.rows["diag"]:
        return "no step was accepted"
    last = rec.rows["diag"][-1]
    now = np.asarray(diag_now)
    jump = np.abs(now[:, K.D_DELTA] - last[:, K.D_DELTA])
    if not np.all(np.isfinite(jump)):
        w = int(np.argmin(np.isfinite(jump)))
        what = "a non-finite contact state"
    else:
        w = int(np.argmax(jump))
        what = f"its penetration jumped by {jump[w] * 1e3:.3f} mm"
    car, side, wtype, pos = rec.labels[w]
    body = "front axle" if car == 0 else f"car {car}"
    return (f"largest contact change: {body}, {side} bogie, {pos} {wtype} wheel: {what} "
            f"(delta {last[w, K.D_DELTA] * 1e3:.3f} -> {now[w, K.D_DELTA] * 1e3:.3f} mm, "
            f"F_N {last[w, K.D_FN]:.0f} -> {now[w, K.D_FN]:.0f} N)")


def _abs(path):
    """Absolute path of a data file (for replay from another directory)."""
    return str(Path(path).resolve()) if path else None


def simulate(track, train, *, ride=None, t_start=0.0, duration=None, tangential=True,
             step=DEFAULT_STEP, output_step=DEFAULT_OUTPUT_STEP, options: RealOptions | None = None,
             out_dir=None, progress=True, settle=True, deviation=None, impulses=(),
             ride_kwargs=None, callback=None) -> RideResult:
    """Ideal ride, then the real system driven along it.

    Parameters
    ----------
    track, train : Track, Train
    ride : object with arrays ``t``, ``s_z``, ``v`` (and optionally ``a``), optional
        The ideal ride s_z(t); computed by
        :func:`coaster_exudyn.ideal.dynamics.simulate_ride` when None.
    t_start : float
        Start time of the real run on the ride's clock [s].
    duration : float
        Simulated time [s]; default to the end of the ride.
    tangential : bool
        Normal and tangential contact (True) or normal contact only.
    step, output_step : float
        Integration step and output sampling [s].
    options : RealOptions
        Modelling options (``tangential`` is overridden by the argument).
    out_dir : path, optional
        Save the result there (also a partial one) with the Exudyn solution file.
    progress : bool
        Print progress lines to stderr.
    settle : bool
        Pre-set the static wheel deflections before the start.
    deviation : callable, optional
        Rail deviations (external excitation), see ``rail_tables``.
    impulses : sequence of excitation.Impulse, optional
        Hard excitation: force pulses on named bodies at track positions.
    callback : callable, optional
        ``callback(t, duration, s_z)`` at every output time (t, duration [s],
        s_z [m]), e.g. a progress bar; returning False stops the run, which
        then ends like an interruption (partial result, SimulationError).

    Raises
    ------
    SimulationError
        Newton failure, derailment or interruption; ``partial_result`` holds
        what was computed (also saved to ``out_dir``).
    """
    wall0 = time.perf_counter()
    if ride is None:
        from ..ideal.dynamics import simulate_ride
        ride = simulate_ride(track, train, **(ride_kwargs or {}))
    rt = np.asarray(ride.t, float)
    rs = np.asarray(ride.s_z, float)
    if step <= 0 or output_step < step:
        raise InputError(f"need 0 < step <= output_step, got step={step}, output_step={output_step}",
                         where="step")
    spline = _RideSpline(rt, rs)
    t_end_ride = float(rt[-1])
    if duration is None:
        duration = t_end_ride - t_start
    if not (rt[0] <= t_start < t_end_ride) or duration <= 0 or t_start + duration > t_end_ride + 1e-9:
        raise InputError(f"real-run window [{t_start}, {t_start + duration}] s is outside the ideal ride "
                         f"[{rt[0]:.3f}, {t_end_ride:.3f}] s", where="t_start/duration")
    ride_v = lambda tt: spline(tt, 1)
    ride_a = lambda tt: spline(tt, 2)
    s0 = float(spline(t_start))
    if track.closed:
        s0 = float(track.wrap(s0))
    from ..ideal.kinematics import solve_kinematics
    kin = solve_kinematics(track, train, np.array([s0]))
    init = initial_state(track, train, kin, 0, float(ride_v(t_start)), float(ride_a(t_start)))
    opts = options or RealOptions()
    # the front-axle mount resolved from the train file, so the metadata says what was built
    opts = RealOptions(**{**asdict(opts), "tangential": bool(tangential),
                          "front_axle_bogie_pitch": front_axle_pitch_joint(train, opts)})
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    handles = build_real_system(mbs, track, train, init, drive_s=spline.shifted(t_start),
                                options=opts, deviation=deviation)
    for imp in impulses:
        imp.add_to(mbs, handles, spline, t_start)
    mbs.Assemble()
    if settle:
        settle_static(mbs, handles, float(spline(t_start)), gravity=opts.gravity)
    velocity_correction = project_velocities(mbs, handles)
    own_accelerations = set_initial_accelerations(mbs, handles)
    out = Path(out_dir) if out_dir is not None else None
    sol_file = None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        sol_file = out / "solution.txt"
    rec = _Recorder(mbs, handles, train, spline, t_start, output_step, progress, duration,
                    None if track.closed else float(track.length), callback)
    rec.track = track
    mbs.SetPostStepUserFunction(rec)
    ss = _solver_settings(step, duration, output_step, sol_file)
    if own_accelerations:
        ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
    metadata = dict(
        coaster_exudyn=__version__, exudyn=exu.__version__, python=platform.python_version(),
        numpy=np.__version__, track=getattr(track, "name", ""), track_length=float(track.length),
        track_source=_abs(getattr(track, "source", None)),
        train=train.name, train_source=_abs(train.source), n_cars=train.n_cars, t_start=t_start,
        duration=duration, step=step, output_step=output_step, options=asdict(opts),
        settle=settle, s_start=s0, n_wheels=handles.contact.n_wheels,
        initial_velocity_correction=velocity_correction)
    partial, message = False, ""
    try:
        mbs.SolveDynamic(ss, showHints=False)
    except KeyboardInterrupt:
        partial, message = True, "interrupted by the user"
    except Exception as exc:  # Exudyn raises SolverError/RuntimeError on Newton failure
        t_fail = rec.rows["t"][-1] if rec.rows["t"] else 0.0
        partial = True
        s_fail = float(spline(t_start + t_fail))
        try:   # the diagnosis must never cost the partial result
            where = _element_phrase(track, s_fail)
            why = "; " + _failure_diagnosis(rec, handles.contact.diag)
        except Exception as diag_exc:  # pragma: no cover - defensive
            where, why = "", f"; (no diagnosis: {diag_exc})"
        message = f"solver failed after t = {t_fail:.4f} s (s_z = {s_fail:.3f} m{where}): {exc}{why}"
        metadata["failure"] = dict(t=t_fail, s_z=s_fail, element=where[11:-1] if where else "")
    if rec.stop_message:
        partial, message = True, rec.stop_message
    metadata["wall_time_s"] = time.perf_counter() - wall0
    metadata["real_time_factor"] = (rec.rows["t"][-1] if rec.rows["t"] else 0.0) / max(
        metadata["wall_time_s"], 1e-9)
    result = rec.result(ride_v, ride_a, t_start, track, train, metadata, partial, message)
    if out is not None:
        result.save(out)
    if partial:
        raise SimulationError(message + (f" (partial results in {out})" if out else ""),
                              partial_result=result)
    return result

"""A real-system run in explicit phases: build -> settle -> start -> integrate -> result.

:class:`RealRun` is what :func:`~coaster_exudyn.real.simulate.simulate`,
:func:`~coaster_exudyn.real.linearize.linearize_at` and the benchmarks share:

1. **build** (:meth:`RealRun.build`): the Exudyn model at the ideal
   configuration with the ideal velocities (:func:`initial_state`), bodies,
   joints, wheels and contact, the drive
   (:func:`~coaster_exudyn.real.builder.build_real_system`), the impulses;
   assembled.
2. **settle** (:meth:`RealRun.settle`, optional): every wheel deflection
   pre-set to its quasi-static value with the drive frozen
   (:func:`settle_static`), under the d'Alembert loads of the moving train
   or under gravity alone (:mod:`coaster_exudyn.real.loads`): by a static
   solve (default) or by the dynamic relaxation it replaced.
3. **start** (:meth:`RealRun.start`): initial velocities made consistent with
   every velocity constraint (:func:`project_velocities`) and initial
   accelerations from the ideal motion (:func:`set_initial_accelerations`),
   so the run starts without a transient (tests/test_real_start.py). A
   frozen-configuration linearization holds the drive instead
   (:meth:`RealRun.hold`).
4. **integrate** (:meth:`RealRun.integrate`): generalized-alpha with the
   recorder; a Newton failure, a derailment or an interruption ends it with a
   partial record and a message.
5. **result** (:meth:`RealRun.result`): the :class:`~coaster_exudyn.real.results.RideResult`.

Each phase checks that the ones before it ran (``RuntimeError`` otherwise).
"""
from __future__ import annotations

import platform
import time
import warnings
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

import exudyn as exu
import numpy as np
from scipy.interpolate import CubicSpline

from .. import __version__
from ..contact import kernel as K
from ..errors import InputError, SimulationError
from . import loads as _loads
from .bodies import BodyState, InitialState
from .builder import RealOptions, build_real_system, front_axle_pitch_joint
from .solver import NewtonStart, SolverOptions, implicit_settings, ride_settings

SETTLE_METHODS = ("static", "relax")
"""How :func:`settle_static` finds the statics: ``"static"`` (default),
Exudyn's static solver with the rolling coordinates held; ``"relax"``, the
dynamic relaxation (``SETTLE_TIME`` at ``SETTLE_STEP``) it replaced, kept
for comparison and as the fallback. At the demo's first drop the static
solve took 1/22 to 1/33 (3 cars) and 1/33 to 1/45 (6 cars) of the
relaxation's wall time (three runs of ``scripts/bench_settle.py`` and its
equivalent, best of 3 interleaved in one process, on a shared machine;
1/25 and 1/32 in CPU time). A 2 s ``simulate()`` with creep from there
took 1.05 (3 cars) and 1.10 (6 cars) times less CPU time than with the
relaxation, whose share of that run's wall time was 8-11 % and 11-21 %."""
SETTLE_TIME = 0.6
"""Duration [s] of the dynamic relaxation (``method="relax"``). It does not
reach the statics: measured against the static solve (default train, normal
contact, generalized-alpha at spectral radius 0) the largest coordinate
difference is 1.5e-4 m and the largest wheel-force difference 159 N of
3.0 kN after 0.6 s on a level straight (0.12 mm / 118 N on a banked 40 m
circle at 10 m/s, 0.015-0.14 mm / 25-120 N at the demo's drop, turnaround,
loop, airtime hill and helix), 9e-7 m / 2.4 N after 1.2 s and 2.4e-8 m /
0.02 N after 2.4 s: the relaxation converges to the static solution, by
a factor of ~100 per further 0.6 s. Slowest in the inverted heartline roll
(s = 780 m), where the train hangs on its soft upstops: 2.7 mm / 1.6 kN
after 0.6 s, 2e-5 m / 10 N after 2.4 s (long train: 2.6 mm / 1.7 kN
there, and 0.9 mm / 1.1 kN in the loop at s = 380 m)."""
SETTLE_STEP = 2e-3
"""Time step [s] of the dynamic relaxation."""
SPIN_HOLD_STIFFNESS = 1.0
"""Stiffness [N m/rad] that holds each wheel's rolling coordinate during the
static solve. With normal contact only nothing else acts on a rolling
coordinate (inertia only), so the static Jacobian is singular without it;
its force -k q holds the coordinate at 0, which is its start value (the
builder starts every rolling coordinate at 0; the relaxation zeroes every
rate and so keeps it there too), and the value of the stiffness does not
enter the solution, only the Jacobian's conditioning
(1 against ~1e6 N/m of the contacts)."""
STATIC_PLANS = ((2, 1e3), (8, 1e3))
"""(load steps, ``stabilizerODE2term`` [1/s^2]) of the static solve, tried in
order. From the ideal configuration (running wheels at zero deflection and
zero tangent stiffness, n = 1.5, the side wheels' 0.1 mm preload lost in
the first Newton step of a curve) a single full-load Newton diverged at
19 of 59 stations of the demo lap (every 20 m, default train: all curves,
the helix and the heartline roll). Two load steps with Exudyn's
mass-proportional stabilizer (scaled by 1 - load factor^2, zero at the last
step, so it shapes the path and not the solution) and its adaptive step
solved all 59, for the long train too (57 of 59 while Exudyn's
conversion of half-turn rotation matrices started car 4 at 500 m and car 6
at 880 m wrongly rotated, by 0.96 and 1.76 in R, their joints violated by
metres: :func:`~coaster_exudyn.real.bodies.euler_parameters`); the second
plan only runs if the first fails."""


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


def _ep_G(p):
    """G(p) (3, 4) with omega = G(p) p_t for Euler parameters (world frame),
    the kernel's :func:`~coaster_exudyn.contact.kernel.ep_G` as an array."""
    return np.array(K.ep_G(float(p[0]), float(p[1]), float(p[2]), float(p[3]))).reshape(3, 4)


# ---------------------------------------------------------------- phases as functions

def settle_static(mbs, handles, s0, settle_time=SETTLE_TIME, step=SETTLE_STEP, loads="dalembert",
                  method="static", where=""):
    """Pre-set every wheel's deflection to its quasi-static value at s0.

    The train is held by the frozen drive at s0 [m] with normal contact only
    (creep forces hold no load at standstill). With ``loads="dalembert"``
    (and ideal accelerations in the handles' body states) each body's load
    is m (g - a_cm) of the ideal motion while settling
    (:func:`~coaster_exudyn.real.loads.dalembert_vectors`), with
    ``"gravity"`` m g; gravity (``handles.gravity``, the model's
    ``RealOptions.gravity``) is in force again afterwards.

    ``method="static"`` (default) solves the statics with Exudyn's static
    solver (:func:`_solve_statics`); ``"relax"`` integrates from rest with
    maximal numerical damping for ``settle_time`` [s] at ``step`` [s]
    (:func:`_relax`), which ends short of the statics (``SETTLE_TIME``'s
    doc). If the static solve does not converge the relaxation is used
    instead, with a ``RuntimeWarning`` naming ``where`` (station, element,
    train file); if that fails too, :class:`~coaster_exudyn.errors.SimulationError`.
    The settled configuration becomes the initial one; the velocities are
    restored to those of the ideal system (:func:`transported_velocities`).

    Returns
    -------
    str
        The method that settled the train: ``"static"``, ``"relax"`` or
        ``"relax (static failed)"``.
    """
    if loads not in _loads.LOADS:
        raise InputError(f"must be one of {_loads.LOADS}, got {loads!r}", where="loads")
    if method not in SETTLE_METHODS:
        raise InputError(f"must be one of {SETTLE_METHODS}, got {method!r}", where="method")
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    v0 = np.array(sd.GetODE2Coordinates_t(configuration=init))
    q0 = np.array(sd.GetODE2Coordinates(configuration=init))
    sw0 = handles.contact.s_w.copy()
    # creep forces at standstill hold no load in statics and make the
    # relaxation stiff: normal contact only while settling
    opt = handles.contact.opt
    tangential = opt[K.OPT_TANGENTIAL]
    opt[K.OPT_TANGENTIAL] = 0.0
    sd.SetODE2Coordinates_t(np.zeros_like(v0), configuration=init)
    vectors = None if loads == "gravity" else _loads.load_vectors(handles, loads)
    used = method
    try:
        with handles.drive.held(s0), _loads.applied_loads(mbs, handles, vectors):
            if method == "static":
                error = _solve_statics(mbs, handles)
                if error is not None:
                    used = "relax (static failed)"
                    sd.SetODE2Coordinates(q0, configuration=init)
                    handles.contact.s_w[:] = sw0
                    warnings.warn(f"settle at {where or f's_z = {s0:.3f} m'}: the static solve did not "
                                  f"converge ({error}); settled by dynamic relaxation "
                                  f"({settle_time} s) instead", RuntimeWarning, stacklevel=3)
            if used != "static":
                try:
                    _relax(mbs, settle_time, step)
                except Exception as exc:   # Exudyn raises SolverError/InternalError
                    raise SimulationError(
                        f"settle at {where or f's_z = {s0:.3f} m'} failed: "
                        + (f"the static solve did not converge ({error}), " if used != "relax" else "")
                        + f"the dynamic relaxation failed ({exc}); "
                        + _ideal_penetration(mbs, handles, q0, sw0) + "; "
                        + _joint_violation(mbs, handles)) from exc
    finally:
        opt[K.OPT_TANGENTIAL] = tangential
        # the settle's last contact evaluation had creep off: not the run's
        handles.contact.invalidate()
    current = exu.ConfigurationType.Current
    q1 = np.array(sd.GetODE2Coordinates(configuration=current))
    sd.SetODE2Coordinates(q1, configuration=init)
    lam = np.array(sd.GetAECoordinates(configuration=current))
    if used == "static":
        # the static solver's Lagrange multipliers have the opposite sign of
        # the dynamic solver's (measured: -lambda_static equals the multipliers
        # after 2.4 s of relaxation to 2e-5 of the largest); they are the
        # first Newton iterate of the run
        lam = -lam
    sd.SetAECoordinates(lam, configuration=init)
    sd.SetODE2Coordinates_t(transported_velocities(mbs, handles, q0, q1, v0), configuration=init)
    return used


def _relax(mbs, settle_time, step):
    """The dynamic relaxation: from rest, generalized-alpha at spectral radius 0."""
    mbs.SolveDynamic(implicit_settings(step, settle_time, spectral_radius=0.0))


def _static_settings(load_steps, stabilizer):
    """Exudyn's static solver: full Newton (EigenSparse), ``load_steps``
    load steps with the mass-proportional stabilizer, adaptive step."""
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.show.statistics = False
    st = ss.staticSolver
    st.verboseMode = 0
    st.numberOfLoadSteps = int(load_steps)
    st.stabilizerODE2term = float(stabilizer)
    st.adaptiveStep = True
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    return ss


def _user_function(mbs, obj, name):
    """The Python function behind an object's user-function parameter."""
    value = mbs.GetObjectParameter(obj, name)
    return value["function"] if isinstance(value, dict) else value


@contextmanager
def _spin_held_contact(mbs, handles):
    """The contact object's user functions for the static solve, restored after.

    Two changes: each rolling coordinate gets the stiffness
    :data:`SPIN_HOLD_STIFFNESS` (force and Jacobian), and each call starts
    the wheels' rail projections from their warm starts at the start of the
    settle. Exudyn's adaptive step retries a load step from its last
    converged coordinates, but the projections' warm starts (the kernel's
    state) would keep the diverged iterate's: measured at one station of the
    demo lap, the retry then started from a residual 1e5 times larger and
    failed. Reset per call, the forces are a function of q alone.
    """
    obj, contact = handles.contact_object, handles.contact
    spin = np.asarray(contact.wi[:, K.WI_SPIN], np.int64)
    spin = spin[spin >= 0]
    k = SPIN_HOLD_STIFFNESS
    sw0 = contact.s_w.copy()
    f_orig = _user_function(mbs, obj, "forceUserFunction")
    j_orig = _user_function(mbs, obj, "jacobianUserFunction")

    def force(mbs_, t, item, q, q_t):
        contact.s_w[:] = sw0
        f = np.array(f_orig(mbs_, t, item, q, q_t), float)
        f[spin] -= k * np.asarray(q, float)[spin]
        return f

    def jacobian(mbs_, t, item, q, q_t, f_q, f_qt):
        contact.s_w[:] = sw0
        J = np.array(j_orig(mbs_, t, item, q, q_t, f_q, f_qt), float)
        J[spin, spin] += f_q * k        # Exudyn's -f_q df/dq of f = -k q
        return J

    mbs.SetObjectParameter(obj, "forceUserFunction", force)
    mbs.SetObjectParameter(obj, "jacobianUserFunction", jacobian)
    try:
        yield
    finally:
        mbs.SetObjectParameter(obj, "forceUserFunction", f_orig)
        mbs.SetObjectParameter(obj, "jacobianUserFunction", j_orig)


def _solve_statics(mbs, handles, plans=None):
    """Static equilibrium under the applied loads, the rolling coordinates
    held (:func:`_spin_held_contact`), :data:`STATIC_PLANS` in order from
    the initial configuration. None on success (the solution in the current
    configuration), else the last solver error as a string."""
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    q0 = np.array(sd.GetODE2Coordinates(configuration=init))
    sw0 = handles.contact.s_w.copy()
    error = "no plan"
    with _spin_held_contact(mbs, handles):
        for load_steps, stabilizer in (STATIC_PLANS if plans is None else plans):
            sd.SetODE2Coordinates(q0, configuration=init)
            handles.contact.s_w[:] = sw0
            try:
                mbs.SolveStatic(_static_settings(load_steps, stabilizer), showHints=False)
                return None
            except Exception as exc:   # Exudyn raises SolverError on Newton failure
                error = f"{load_steps} load steps: {exc}"
    return error


def _ideal_penetration(mbs, handles, q0, sw0):
    """The largest wheel penetration [mm] of the configuration q0 (a failed
    settle's start), as a phrase for the error message."""
    ltg = np.asarray(mbs.systemData.GetObjectLTGODE2(handles.contact_object), int)
    contact = handles.contact
    contact.s_w[:] = sw0
    contact.forces(q0[ltg], np.zeros(len(ltg)))
    delta = contact.diag[:, K.D_DELTA]
    w = int(np.nanargmax(np.abs(delta)))
    return f"largest wheel penetration of the start configuration {1e3 * delta[w]:.1f} mm (wheel {w})"


def joint_labels(handles) -> list:
    """Names of the joints, in :func:`joint_violations` order: the hitches
    ("hitch of car 1" ...), the front axle's pitch joint if its left bogie
    is a body, then the car kingpins, left and right bogie of each car
    ("kingpin car 1 left bogie" ..., the order of
    :func:`~coaster_exudyn.real.joints.add_kingpins`)."""
    labels = [f"hitch of car {i + 1}" for i in range(len(handles.spherical_joints))]
    n_pitch = len(handles.front_bogie_bodies)
    labels += ["front axle left-bogie pitch joint"] * n_pitch
    labels += [f"kingpin car {k // 2 + 1} {('left', 'right')[k % 2]} bogie"
               for k in range(len(handles.kingpin_joints) - n_pitch)]
    return labels


def _locked_rotation_residual(axes, A0, A1) -> float:
    """Largest |residual| [-] (the sine of the angle error) of Exudyn's
    rotation constraints of an ``ObjectJointGeneric`` with ``constrainedAxes``
    ``axes`` between marker frames A0, A1 (columns: marker axes in world),
    for the two kinds :mod:`~coaster_exudyn.real.joints` builds (Exudyn
    1.13.6, CObjectJointGeneric): one rotation locked (a universal joint,
    free axes f1 < f2): A0 e_f1 . A1 e_f2; two locked (a revolute joint,
    free axis f): A0 e_f . A1 e_l for both locked l."""
    free = [i for i in range(3) if not axes[3 + i]]
    locked = [i for i in range(3) if axes[3 + i]]
    if len(free) == 2:
        return float(abs(A0[:, free[0]] @ A1[:, free[1]]))
    if len(free) == 1:
        return float(max(abs(A0[:, free[0]] @ A1[:, lk]) for lk in locked))
    raise ValueError(f"constrainedAxes {list(axes)}: not a kingpin or pitch joint")


def joint_violations(mbs, handles, configuration=exu.ConfigurationType.Initial):
    """Violations of each joint's constraints in ``configuration`` (hitches,
    then kingpins, :func:`joint_labels` order): (distance [m] between the
    joint's two markers, largest residual [-] of its locked rotations:
    about the angle error [rad] for small ones; 0 for the spherical
    hitches). Both are zero where the joints hold; a start configuration far
    from zero is a bad initial state (a body placed or rotated off the ideal
    one), which no settle can repair."""
    pos = exu.OutputVariableType.Position
    rot = exu.OutputVariableType.RotationMatrix

    def out(m, kind):
        return np.asarray(mbs.GetMarkerOutput(m, kind, configuration=configuration), float)

    gaps, angles = [], []
    for obj in handles.spherical_joints:
        m0, m1 = mbs.GetObject(obj)["markerNumbers"]
        gaps.append(float(np.linalg.norm(out(m1, pos) - out(m0, pos))))
        angles.append(0.0)
    for obj in handles.kingpin_joints:
        item = mbs.GetObject(obj)
        m0, m1 = item["markerNumbers"]
        gaps.append(float(np.linalg.norm(out(m1, pos) - out(m0, pos))))
        A0 = out(m0, rot).reshape(3, 3) @ np.asarray(item["rotationMarker0"], float)
        A1 = out(m1, rot).reshape(3, 3) @ np.asarray(item["rotationMarker1"], float)
        angles.append(_locked_rotation_residual(list(item["constrainedAxes"]), A0, A1))
    return np.array(gaps), np.array(angles)


def _joint_violation(mbs, handles):
    """The start configuration's (a failed settle's) largest joint
    violations, in distance [mm] and in locked rotation [rad], with their
    joints, as a phrase for the error message."""
    try:
        gaps, angles = joint_violations(mbs, handles)
    except Exception as exc:  # pragma: no cover - the message must not fail
        return f"(joint violations not computed: {exc})"
    if not len(gaps):
        return "no joints"
    labels = joint_labels(handles)
    j, k = int(np.argmax(gaps)), int(np.argmax(angles))
    return (f"largest joint violation of the start configuration {1e3 * gaps[j]:.1f} mm "
            f"({labels[j]}), in rotation {angles[k]:.3g} rad ({labels[k]})")


def transported_velocities(mbs, handles, q0, q1, v0):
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
        omega = _ep_G(p_ideal) @ v0[o + 3:o + 7]
        u = q1[o:o + 3] - q0[o:o + 3]
        qt[o:o + 3] = v0[o:o + 3] + np.cross(omega, u)
        p = ref[3:7] + q1[o + 3:o + 7]
        qt[o + 3:o + 7] = _ep_G(p).T @ omega / 4.0
    return qt


def project_velocities(mbs, handles):
    """Make the initial velocities satisfy every velocity constraint exactly.

    The transported velocities (:func:`transported_velocities`) still leave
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
        _s, r, tt = handles.drive.point(t)
        return float(np.dot(tt, x - np.asarray(r)))

    Ct = np.zeros(C.shape[0])
    ae = int(sd.GetObjectLTGAE(handles.drive_object)[0])
    Ct[ae] = (drive_c(eps) - drive_c(0.0)) / eps
    residual = C @ qt + Ct
    dq = C.T @ np.linalg.lstsq(C @ C.T, residual, rcond=None)[0]
    sd.SetODE2Coordinates_t(qt - dq, configuration=init)
    return float(np.abs(dq).max())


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
    Rolling coordinates start with zero spin acceleration. Returns False
    (nothing set) if a body has no ideal acceleration.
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
        qtt[o:o + 3] = st.acceleration
        qtt[o + 3:o + 7] = _ep_G(p).T @ st.alpha / 4.0 - (pt @ pt) * p
    sd.SetODE2Coordinates_tt(qtt, configuration=init)
    return True


def _abs(path):
    """Absolute path of a data file (for replay from another directory)."""
    return str(Path(path).resolve()) if path else None


# ---------------------------------------------------------------- the run object

class RealRun:
    """One run of the real system, phase by phase (module doc).

    Parameters
    ----------
    track, train : Track, Train
    init : InitialState
        Ideal configuration and velocities at the start.
    drive_s : callable or piecewise cubic
        Prescribed station s_z(t) [m] of the front axle on the run's clock
        (:class:`~coaster_exudyn.real.drive.Drive`).
    hold_s : float
        Station [m] the drive is frozen at while settling (and for
        :meth:`hold`).
    options : RealOptions, optional
        The front-axle mount is resolved from the train file, so
        ``self.options`` says what was built.
    deviation : callable, optional
        Rail deviations, see ``rail_tables``.
    impulses : sequence of excitation.Impulse
        Need ``ride`` (and ``t_start``) to place them.
    ride : _RideSpline, optional
        The ideal ride s_z(t) on its own clock; the run's t = 0 is its t_start.
    t_start : float
        Start of the run on the ride's clock [s].

    Use :meth:`along_ride` or :meth:`at_station` to make one.
    """

    PHASES = ("new", "built", "settled", "started", "integrated")

    def __init__(self, track, train, init: InitialState, drive_s, hold_s, options: RealOptions | None = None,
                 *, deviation=None, impulses=(), ride=None, t_start=0.0, graphics=False):
        opts = options or RealOptions()
        self.options = RealOptions(**{**asdict(opts), "front_axle_bogie_pitch": front_axle_pitch_joint(train, opts)})
        self.track, self.train, self.init, self.drive_s = track, train, init, drive_s
        self.hold_s = float(hold_s)
        self.deviation, self.impulses = deviation, tuple(impulses)
        self.ride, self.t_start = ride, float(t_start)
        self.graphics = graphics
        self.phase = "new"
        self.SC = self.mbs = self.handles = None
        self.settled_loads = None        # "dalembert" / "gravity" once settled
        self.settle_method = None        # what settled it (settle_static's return)
        self.velocity_correction = 0.0
        self.own_accelerations = False
        self.recorder = None
        self.partial, self.message = False, ""
        self.metadata = {}
        self.wall0 = time.perf_counter()

    # ------------------------------------------------------------ constructors
    @classmethod
    def along_ride(cls, track, train, ride, t_start=0.0, options=None, *, deviation=None, impulses=()):
        """A run driven along the ideal ride from ``t_start`` [s] on its clock.

        ``ride``: a :class:`_RideSpline` or an object with arrays ``t``, ``s_z``.
        """
        from ..ideal.kinematics import solve_kinematics
        spline = ride if isinstance(ride, _RideSpline) else _RideSpline(np.asarray(ride.t, float),
                                                                         np.asarray(ride.s_z, float))
        s0 = float(spline(t_start))
        if track.closed:
            s0 = float(track.wrap(s0))
        kin = solve_kinematics(track, train, np.array([s0]))
        init = initial_state(track, train, kin, 0, float(spline(t_start, 1)), float(spline(t_start, 2)))
        run = cls(track, train, init, spline.shifted(t_start), float(spline(t_start)), options,
                  deviation=deviation, impulses=impulses, ride=spline, t_start=t_start)
        run.s_start = s0
        return run

    @classmethod
    def at_station(cls, track, train, s_z, v, a=0.0, options=None, *, kin=None, deviation=None,
                   graphics=False):
        """A run at station ``s_z`` [m] with the ideal velocities for speed
        ``v`` [m/s] and acceleration ``a`` [m/s^2]; the drive holds s_z
        (a linearization, a replay's model with ``graphics``)."""
        from ..ideal.kinematics import solve_kinematics
        s_z = float(track.wrap(s_z)) if track.closed else float(s_z)
        if kin is None:
            kin = solve_kinematics(track, train, np.array([s_z]))
        init = initial_state(track, train, kin, 0, float(v), float(a))
        run = cls(track, train, init, lambda t: s_z, s_z, options, deviation=deviation, graphics=graphics)
        run.s_start = s_z
        return run

    # ------------------------------------------------------------ phases
    def _require(self, *phases):
        if self.phase not in phases:
            raise RuntimeError(f"RealRun is {self.phase!r}; this phase needs one of {phases}")

    def build(self, before_assemble=None):
        """Build the model (and the impulses) and assemble it.

        ``before_assemble(run)`` is called with the items added, before
        ``Assemble`` (a benchmark's extra springs).
        """
        self._require("new")
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self.handles = build_real_system(self.mbs, self.track, self.train, self.init, drive_s=self.drive_s,
                                         options=self.options, deviation=self.deviation,
                                         graphics=self.graphics)
        if self.impulses and self.ride is None:
            raise InputError("impulses need a ride to place them", where="impulses")
        for imp in self.impulses:
            imp.add_to(self.mbs, self.handles, self.ride, self.t_start)
        if before_assemble is not None:
            before_assemble(self)
        self.mbs.Assemble()
        self.phase = "built"
        return self

    def settle(self, loads="dalembert", settle_time=SETTLE_TIME, step=SETTLE_STEP, method="static"):
        """Settle the wheel deflections under ``loads`` ("dalembert" or
        "gravity") by ``method`` (:data:`SETTLE_METHODS`, :func:`settle_static`);
        ``settle_time`` and ``step`` [s] are the relaxation's."""
        from .simulate import _element_phrase
        self._require("built")
        src = getattr(self.train, "source", None)
        where = (f"s_z = {self.hold_s:.3f} m{_element_phrase(self.track, self.hold_s)}, "
                 f"train {src or self.train.name}")
        self.settle_method = settle_static(self.mbs, self.handles, self.hold_s, settle_time, step,
                                           loads=loads, method=method, where=where)
        self.settled_loads = loads
        self.phase = "settled"
        return self

    def start(self):
        """Consistent initial velocities and the ideal initial accelerations."""
        self._require("built", "settled")
        self.velocity_correction = project_velocities(self.mbs, self.handles)
        self.own_accelerations = set_initial_accelerations(self.mbs, self.handles)
        self.phase = "started"
        return self

    def hold(self):
        """Freeze the drive at ``hold_s`` (a frozen-configuration linearization)."""
        self._require("built", "settled")
        self.handles.drive.freeze(self.hold_s)
        return self

    def integrate(self, duration, solver: SolverOptions | None = None, *, out_dir=None, progress=False,
                  callback=None):
        """Integrate ``duration`` [s] with the recorder as ``solver`` says
        (:class:`~coaster_exudyn.real.solver.SolverOptions`, the defaults when
        None); keeps ``partial`` and ``message`` (Newton failure, derailment,
        interruption) instead of raising."""
        from .simulate import _element_phrase, _failure_diagnosis, _Recorder
        solver = solver or SolverOptions()
        step, output_step = solver.step, solver.output_step
        self._require("started")
        mbs, handles, track, train = self.mbs, self.handles, self.track, self.train
        spline, t_start = self.ride, self.t_start
        out = Path(out_dir) if out_dir is not None else None
        sol_file = None
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            sol_file = out / "solution.txt"
        rec = _Recorder(mbs, handles, train, spline, t_start, output_step, progress, duration,
                        None if track.closed else float(track.length), callback)
        rec.track = track
        self.recorder = rec
        mbs.SetPostStepUserFunction(rec)
        ss = ride_settings(solver, duration, sol_file)
        self.newton_start = None
        if self.own_accelerations:
            ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
        metadata = dict(
            coaster_exudyn=__version__, exudyn=exu.__version__, python=platform.python_version(),
            numpy=np.__version__, track=getattr(track, "name", ""), track_length=float(track.length),
            track_source=_abs(getattr(track, "source", None)),
            train=train.name, train_source=_abs(train.source), n_cars=train.n_cars, t_start=t_start,
            duration=duration, step=step, output_step=output_step, options=asdict(self.options),
            solver=asdict(solver),
            settle=self.settled_loads is not None, settle_method=self.settle_method,
            s_start=self.s_start, n_wheels=handles.contact.n_wheels,
            initial_velocity_correction=self.velocity_correction)
        partial, message = False, ""
        # the constraint holds t = 0's target (written by add_to, freeze and
        # release); the drive's pre-step function writes each step's
        handles.drive.check_pre_step()
        try:
            if solver.extrapolated_newton_start:   # removed in the finally below
                self.newton_start = NewtonStart(mbs, solver.spectral_radius).install(mbs, ss, train, solver)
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
        finally:   # a later solve of this mbs (another rho, a static one) must not get it
            mbs.SetPreNewtonResidualUserFunction(0)
        if rec.stop_message:
            partial, message = True, rec.stop_message
        solver = mbs.sys.get("dynamicSolver")   # Exudyn's solver object of this solve
        if solver is not None:
            it = solver.it
            steps = max(int(it.currentStepIndex), 1)
            metadata["newton"] = dict(
                steps=steps, iterations_per_step=float(it.newtonStepsCount) / steps,
                jacobians=int(it.newtonJacobiCount),
                extrapolated_starts=self.newton_start.applied if self.newton_start is not None else 0)
        metadata["wall_time_s"] = time.perf_counter() - self.wall0
        metadata["real_time_factor"] = (rec.rows["t"][-1] if rec.rows["t"] else 0.0) / max(
            metadata["wall_time_s"], 1e-9)
        self.metadata, self.partial, self.message = metadata, partial, message
        self.phase = "integrated"
        return self

    def result(self):
        """The :class:`~coaster_exudyn.real.results.RideResult` (also a partial one)."""
        self._require("integrated")
        spline = self.ride
        return self.recorder.result(lambda tt: spline(tt, 1), lambda tt: spline(tt, 2), self.t_start,
                                    self.track, self.train, self.metadata, self.partial, self.message)

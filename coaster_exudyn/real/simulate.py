"""Run the real system along the ideal ride: ``simulate(track, train, ...)``.

The ideal ride s_z(t) (paper sect. 2.1) drives the front axle; the real
system starts from the ideal configuration at s_z(t_start) with the ideal
velocities, each wheel's deflection pre-set to its static value under the
moving train's d'Alembert loads (:func:`settle_static`) and the initial
accelerations taken from the ideal motion (:func:`set_initial_accelerations`),
so that the start transient, the peak at t = 0 of the paper's Figure 4, is
gone (0.007 g on the first drop, tests/test_real_start.py). Those phases
are :class:`~coaster_exudyn.real.run.RealRun`'s; :func:`simulate` runs them
in order. The recorder, the failure messages and the solver settings are
here.

Solver settings (generalized-alpha, EigenSparse, modified Newton with the
kernel's Jacobian) and the default step come from the step-convergence
study in ``scripts/step_study.py`` (its numbers are in the README).

Exudyn's fast module (opt-in, not the default)
----------------------------------------------
Exudyn ships a second compiled module, ``exudynCPPfast``, built without its
range checks and with AVX2. It is chosen when ``exudyn`` is first imported,
by ``sys.exudynFast = True`` set before that import or by the environment
variable ``EXUDYN_MODULE=fast`` (Exudyn's own switch; child processes such
as a study's workers inherit it), e.g. ``EXUDYN_MODULE=fast coaster-exudyn
run ...``. This package never sets it, because the fast module (Exudyn
1.13.6 sources, ``ReleaseAssert.h``, ``ExceptionsTemplates.h``,
``CSolver.h``):

- drops every ``CHECKandTHROW`` check: a bad node, marker or coordinate
  index or a user function returning the wrong size reads or writes out of
  bounds (a crash or wrong numbers) instead of raising an error that names
  the item;
- drops the try/except around Python user functions and solver steps: an
  exception in a user function (also a Ctrl-C delivered there) unwinds
  through the solver without Exudyn's message or clean-up;
- has no solver timers (``displayComputationTime``) or verbose output, and
  its results are not bit for bit those of the default module (different
  instructions): on a 0.5 s creep run of the default train from s = 150 m
  of the demo lap it differed from the default module by at most 6e-7 g in
  the car g-loads and 2e-6 N in the wheel normal forces.
"""
from __future__ import annotations

import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import exudyn as exu
import numpy as np

from .. import G0
from ..contact import kernel as K
from ..errors import InputError, SimulationError
from ..ideal.gloads import felt_gloads
from . import _state
from .builder import RealOptions
from .results import RideResult, attach_seat_loads
# the phases of a run live in run.py; their names stay importable from here
from .run import (SETTLE_TIME, RealRun, _RideSpline, _ShiftedCubic, initial_state,  # noqa: F401
                  project_velocities, set_initial_accelerations, settle_static,
                  transported_velocities)

DEFAULT_STEP = 1e-3
"""Time step [s] (see the step-convergence study)."""
DEFAULT_OUTPUT_STEP = 2e-3
"""Output sampling [s]: 500 Hz, above the 150 Hz ASTM practice and 5x the
highest frequency of interest (100 Hz, ISO 2631-1 band limit)."""
DERAIL_LIMIT = 0.02
"""A wheel whose gap to its rail exceeds 20 mm (delta < -20 mm) has left the
rail: the guide geometry no longer holds and the run stops."""


def ideal_car_gloads(track, train, s_z, v, a):
    """Rigid-train chassis CM g-loads per car in car axes [g], gravity felt."""
    from ..ideal.kinematics import solve_kinematics
    kin = solve_kinematics(track, train, s_z)
    acc = kin.dd_car_com * (v * v)[:, None, None] + kin.d_car_com * a[:, None, None]
    return felt_gloads(kin.car_rotation, acc)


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
    # keep Eigen's symbolic analysis of the Jacobian's pattern between
    # factorizations. Exudyn analyses again when the number of nonzeros
    # changes (a wheel lifting off zeroes its rolling coordinate's row) or
    # a factorization fails; a pattern that changes at the same count (one
    # wheel unloading as another loads) keeps the old ordering, which can
    # cost fill-in or Newton iterations but not the result: the Jacobian
    # only sets Newton's convergence rate, the residual check the solution.
    # Measured (Exudyn's timers, 1 s, default train, one run each): the
    # factorizations' share fell from 10.5 to 7.9 % in the turnaround (470
    # Jacobians, the same Newton iterations) and from 13.0 to 9.8 % in the
    # heartline roll, where the Newton path moved a little (6.92 against
    # 6.98 iterations a step, 605 against 579 Jacobians)
    ss.linearSolver.reuseAnalyzedPattern = True
    ss.solution.file.write = False
    ss.show.statistics = False
    return ss


NEWTON_RELATIVE_TOLERANCE = 1e-10
"""Relative tolerance of Exudyn's Newton in each implicit step [-].

Exudyn's own default is 1e-8 (with 1e-10 absolute); this project used 1e-8
and 1e-6 until measured: in the demo's turnaround (3.2 s from 30 m into it,
default train, creep, step 1e-3 s) those left two isolated longitudinal
jolts on cars 2-3, each decaying over ~40 ms, 0.0063 g from a reference at
5e-4 s with tolerances 100x tighter (the goal is 0.002 g; ten times tighter
tolerances gave the same 0.0063 g). With both tolerances 100x tighter (the
values here) the difference is 0.00032 g, at 1.05x the CPU time (one run
each, a loaded machine: within its noise). 1000x tighter than the old
values still converged there (0.00027 g; one run), 10000x failed in the
first step: the residual's round-off floor. The margin is smaller at other
steps: 1000x put Newton failures and step reductions into 5e-4 s and
1.5e-3 s runs on the first drop (``scripts/step_study.py``, ``TIGHT``).

It is the relative tolerance that matters. Exudyn starts each step's Newton
with zero Lagrange multipliers, so the initial residual it is relative to
is the joints' reaction forces (4.9e4 N in the turnaround, Exudyn's
verbose output) and 1e-10 of it is 5e-6 N. Measured in the same turnaround
window against a 5e-4 s reference: relative 1e-9 or 1e-8 left the
0.0063 g jolt whatever the absolute tolerance (1e-8, 1e-7, 1e-6), 1e-10
gave 0.00087 g; on the drop 1e-8 and 1e-9 gave 0.0007 g, 1e-10 0.0003 g
(one run each).

What the tolerance does not set is how often Exudyn refreshes the modified
Newton's Jacobian (it does when an iteration from the third on leaves more
than half of the residual before it, ratio > 0.5): 2353, 2285, 2273 and
2259 refreshes in 3.2 s of the same turnaround window at relative 1e-10,
2e-10, 3e-10 and 5e-10 (step 1e-3 s). Exudyn's verbose output of its first
2.885 s (2885 steps, 2332 refreshes): 2123 refreshes came after the fourth
iteration at residuals of 1e-3 to 1 N, only 124 below 1e-5 N, where the
residual stalls on round-off (a ratio of 1.08 at 8e-6 N seen); the second
iteration's ratio was above 0.5 in 1841 steps (0.85 typically, the third's
0.02, the fourth's 0.5): the alternation of a Jacobian that has gone stale
within a few steps, where the first iteration after a refresh has a ratio
of ~1e-6. In 1 s of the drop from 7.4 m the same settings refreshed 44
times. (These counts are from Exudyn's zero start; the Jacobian goes stale
by the bodies' rotation, and :class:`_NewtonStart` lowers what a stale one
costs: 151 against 456 refreshes in 1 s of the turnaround.)"""
NEWTON_ABSOLUTE_TOLERANCE = 1e-8
"""Absolute tolerance of Exudyn's Newton (residual of the equations, ~N);
see :data:`NEWTON_RELATIVE_TOLERANCE`."""


class _NewtonStart:
    """Extrapolated start of each step's Newton iteration (Exudyn's
    pre-Newton-residual user function; :meth:`install` sets it).

    Exudyn's generalized-alpha Newton starts every step at zero accelerations
    and zero Lagrange multipliers (Arnold and Bruls' algorithm), a residual of
    the train's weight (~50 kN), and its modified Newton keeps a Jacobian over
    several steps. In absolute coordinates (Euler parameters, constraint
    directions in the global frame) a Jacobian goes stale by the bodies'
    rotation since it was computed: in the turnaround (pitch rate ~1.3 rad/s)
    the iteration matrix I - J_old^-1 J has a pair of imaginary eigenvalues
    +-i phi, phi ~ 1.3e-3 per step of the Jacobian's age (0.0107 at 8 steps;
    its eigenvectors: the multipliers of the cars' Euler-parameter
    constraints, the hitches and the drive), hence the alternating residual
    ratios and, against the full initial error, ~50 N per step of age after
    the first iteration. Starting from accelerations and multipliers
    extrapolated from the last two steps leaves ~3 N instead of 50 kN, so the
    same stale Jacobian needs fewer iterations.

    The replacement is made before Exudyn's initial residual (newtonIt == 0),
    so no iteration is spent on the zero start. The step's initial residual
    is then a few newtons, and 1e-10 of it is below round-off: the run's
    threshold is absolute instead, :func:`newton_absolute_tolerance`
    (1e-10 of the train's weight, the scale of today's relative one), which
    ``RealRun.integrate`` sets with the start. Coordinates and velocities
    move with the accelerations by the integration formulas
    (q += d, v += gamma' d, d = (a_new - a) / beta'), valid because no node
    is a Lie-group node (Euler parameters add). Not applied in the first
    step (no multipliers yet), after a modified-Newton restart (Exudyn's
    zero start; Exudyn keeps the extrapolated start's initial residual as
    the reference, so such a step converges by the absolute tolerance) or
    in a discontinuous iteration. Measured (default train, creep, 3.2 s against the 5e-4 s
    reference, DEVELOPERS.md "Newton settings tried"): turnaround 4.14
    against 5.94 iterations a step, drop 3.49 against 5.79, the same
    g-load and wheel-force differences (0.00087 g and 0.05 %, 0.00031 g and
    0.027 %).
    """

    def __init__(self, mbs, spectral_radius):
        rho = spectral_radius
        self.am, self.af = (2 * rho - 1) / (rho + 1), rho / (rho + 1)
        self.gamma = 0.5 + self.af - self.am
        self.beta = 0.25 * (self.gamma + 0.5) ** 2
        self.sd = mbs.systemData
        self.t0 = None        # start time of the step the history is for
        self.a = self.lam = self.h = None            # end of the last step
        self.a_prev = self.lam_prev = None           # end of the one before
        self.h_last = None
        self.applied = 0

    def install(self, mbs, settings, train):
        """Make it the mbs's pre-Newton-residual function and set the
        absolute tolerance it needs in ``settings`` (see the class);
        returns self. Remove it with ``mbs.SetPreNewtonResidualUserFunction(0)``."""
        ga = settings.timeIntegration.generalizedAlpha
        rho = self.af / (1.0 - self.af)          # alphaF = rho / (rho + 1)
        if ga.useNewmark or abs(float(ga.spectralRadius) - rho) > 1e-12:
            # the start's q and v updates are Exudyn's own only for these
            # parameters; others would change the integrator, not the start
            raise ValueError(f"_NewtonStart built for generalized-alpha rho = {rho:g}; the "
                             f"settings have rho = {ga.spectralRadius:g}, useNewmark = {ga.useNewmark}")
        mbs.SetPreNewtonResidualUserFunction(self)
        settings.timeIntegration.newton.absoluteTolerance = newton_absolute_tolerance(train)
        return self

    def __call__(self, mbs, t, newton_it, discontinuous_it):
        # newtonIt 0: after Exudyn's predictor, before its initial residual
        if newton_it != 0 or discontinuous_it != 0:
            return
        sd, sos, cur = self.sd, _SOS, _CUR
        t0 = sd.GetTime(sos)
        h = t - t0
        if h <= 0.0:
            return
        if t0 != self.t0:          # a new step (a step repeated after a reduction keeps it)
            self.a_prev, self.lam_prev = self.a, self.lam
            self.a = np.asarray(sd.GetODE2Coordinates_tt(sos))
            self.lam = np.asarray(sd.GetAECoordinates(sos))
            self.t0, self.h = t0, self.h_last
        self.h_last = h
        if not self.lam.any():     # the first step: no multipliers yet
            return
        a, lam = self.a, self.lam
        if self.a_prev is not None and self.h:
            f = h / self.h
            a = a + f * (a - self.a_prev)
            if self.lam_prev.any():    # none before the first step's (Exudyn starts at 0)
                lam = lam + f * (lam - self.lam_prev)
        beta_p = (1 - self.am) / (h * h * self.beta * (1 - self.af))
        gamma_p = self.gamma / (h * self.beta)
        # written in place through views of Exudyn's current state (copy=False:
        # ~2 us a view against 9-16 us a Set call; the solver's vectors are
        # not reallocated during a solve, and a view is taken per call)
        q = sd.GetODE2Coordinates(configuration=cur, copy=False)
        v = sd.GetODE2Coordinates_t(configuration=cur, copy=False)
        acc = sd.GetODE2Coordinates_tt(configuration=cur, copy=False)
        ae = sd.GetAECoordinates(configuration=cur, copy=False)
        d = (a - acc) / beta_p
        q += d
        v += gamma_p * d
        acc[:] = a
        ae[:] = lam
        self.applied += 1


def newton_absolute_tolerance(train) -> float:
    """Absolute Newton tolerance [N] of a run with :class:`_NewtonStart`:
    :data:`NEWTON_RELATIVE_TOLERANCE` of the train's weight.

    Exudyn's zero start makes the initial residual about the train's loads
    (48-51 kN for the default train, 37 kN weight), and the relative
    tolerance is 1e-10 of that; an extrapolated start leaves a few newtons,
    so the same threshold in newtons must be absolute. The weight, not the
    loads of the moment, sets it: a little stricter than Exudyn's relative
    one where the g-loads are high, the same scale on every train."""
    return max(NEWTON_ABSOLUTE_TOLERANCE, NEWTON_RELATIVE_TOLERANCE * train.total_mass * G0)


EXTRAPOLATED_NEWTON_START = True
"""Start each step's Newton iteration from the accelerations and Lagrange
multipliers extrapolated from the last two steps (:class:`_NewtonStart`)
instead of Exudyn's zero start. The converged solution is the same to the
Newton tolerance; False gives Exudyn's own start (for comparisons)."""

_SOS = exu.ConfigurationType.StartOfStep
_CUR = exu.ConfigurationType.Current
SPECTRAL_RADIUS = 0.8
"""Generalized-alpha spectral radius of the ride integration [-]."""


def _solver_settings(step, t_end, output_step, solution_file):
    ss = _implicit_settings(step, t_end, spectral_radius=SPECTRAL_RADIUS)
    ti = ss.timeIntegration
    # Newton tolerances: see NEWTON_RELATIVE_TOLERANCE (looser ones leave
    # Newton-error jolts of several mg in curves)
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
        self.contact_calls = 0   # contact evaluations of its own (state not the solver's last)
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
        q_c, qt_c = q_all[self.ltg], qt_all[self.ltg]
        # the solver's last contact evaluation is normally at the converged
        # state: its diagnostics are reused if the state is bit for bit the same
        if not c.evaluated_at(q_c, qt_c):
            c.forces(q_c, qt_c)
            self.contact_calls += 1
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
        except Exception as exc:  # the ideal comparison must not lose the real results: flag it
            ideal = np.full((n, train.n_cars, 3), np.nan)
            metadata["ideal_gloads_error"] = f"{type(exc).__name__}: {exc}"
            warnings.warn(f"rigid-train g-loads (car_acc_ideal) not computed, NaN: {exc}",
                          RuntimeWarning, stacklevel=2)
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


def simulate(track, train, *, ride=None, t_start=0.0, duration=None, tangential=None,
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
    tangential : bool, optional
        Deprecated: give ``options=RealOptions(tangential=...)``. If given,
        it overrides ``options.tangential`` (with a ``DeprecationWarning``).
    step, output_step : float
        Integration step and output sampling [s].
    options : RealOptions
        Modelling options; ``options.tangential``: creep forces and rolling
        resistance on (default) or normal contact only.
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

    Returns
    -------
    RideResult
        If the rigid-train comparison (``car_acc_ideal``) could not be
        computed it is NaN and ``metadata["ideal_gloads_error"]`` says why
        (a ``RuntimeWarning`` is issued too).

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
    opts = options or RealOptions()
    if tangential is not None:
        warnings.warn("simulate(tangential=...) is deprecated: give options=RealOptions(tangential=...)",
                      DeprecationWarning, stacklevel=2)
        opts = replace(opts, tangential=bool(tangential))
    run = RealRun.along_ride(track, train, spline, t_start, opts, deviation=deviation, impulses=impulses)
    run.wall0 = wall0
    run.build()
    if hasattr(callback, "attach"):   # app.control.RunProgress: a Ctrl-C stops the settle's solve
        callback.attach(run.mbs)
    if settle:
        run.settle("dalembert")
    run.start()
    run.integrate(duration, step, output_step, out_dir=out_dir, progress=progress, callback=callback)
    result = run.result()
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        result.save(out)
    if run.partial:
        raise SimulationError(run.message + (f" (partial results in {out})" if out else ""),
                              partial_result=result)
    return result

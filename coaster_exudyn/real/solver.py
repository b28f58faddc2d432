"""The ride integration's solver: :class:`SolverOptions`, Exudyn's settings
made from them, and the extrapolated Newton start (:class:`NewtonStart`).

Every solver switch of a run is a field of the frozen :class:`SolverOptions`
that :func:`~coaster_exudyn.real.simulate.simulate` takes and records in the
run's metadata (``metadata["solver"]``); nothing here is read from a module
global at call time. The measurements behind the defaults are in
``docs/solver.md``.
"""
from __future__ import annotations

from dataclasses import dataclass
from numbers import Real

import exudyn as exu
import numpy as np
from numba import njit

from .. import G0
from ..errors import InputError

DEFAULT_STEP = 1e-3
"""Time step [s] (the step-convergence study, ``scripts/step_study.py``)."""
DEFAULT_OUTPUT_STEP = 2e-3
"""Output sampling [s]: 500 Hz, above the 150 Hz ASTM practice and 5x the
highest frequency of interest (100 Hz, ISO 2631-1 band limit)."""


@dataclass(frozen=True)
class SolverOptions:
    """How the real system is integrated (generalized-alpha, EigenSparse,
    modified Newton with the contact kernel's Jacobian).

    step : time step [s].
    output_step : output sampling [s], >= step.
    newton_relative_tolerance : relative tolerance of Exudyn's Newton [-].
        1e-10, 100x tighter than Exudyn's default: the 1e-8 used before left
        0.0063 g Newton-error jolts in the demo's turnaround, 1e-10 0.00087 g
        against a 5e-4 s reference (``docs/solver.md``, "Newton tolerances").
    newton_absolute_tolerance : absolute tolerance of Exudyn's Newton
        (residual of the equations, ~N). With the extrapolated start the
        run's threshold is the larger of this and the relative tolerance
        times the train's weight (:func:`newton_absolute_tolerance`).
    extrapolated_newton_start : start each step's Newton iteration from the
        accelerations and Lagrange multipliers extrapolated from the last two
        steps (:class:`NewtonStart`) instead of Exudyn's zero start. The
        converged solution is the same to the Newton tolerance; False gives
        Exudyn's own start (for comparisons).
    spectral_radius : generalized-alpha spectral radius at infinity [-].
    max_modified_newton_iterations : Exudyn's limit of modified-Newton
        iterations per step before it restarts with a fresh Jacobian.
    adaptive_step : let Exudyn halve the step after a Newton failure.
    minimum_step_ratio : the smallest step Exudyn may reduce to, as a
        fraction of ``step`` [-].
    """
    step: float = DEFAULT_STEP
    output_step: float = DEFAULT_OUTPUT_STEP
    newton_relative_tolerance: float = 1e-10
    newton_absolute_tolerance: float = 1e-8
    extrapolated_newton_start: bool = True
    spectral_radius: float = 0.8
    max_modified_newton_iterations: int = 12
    adaptive_step: bool = True
    minimum_step_ratio: float = 1.0 / 64.0

    def __post_init__(self):
        for name in ("step", "output_step", "newton_relative_tolerance", "newton_absolute_tolerance",
                     "minimum_step_ratio"):
            value = getattr(self, name)
            if not (isinstance(value, Real) and np.isfinite(value) and value > 0):
                raise InputError(f"must be a finite number > 0, got {value!r}", where=f"SolverOptions.{name}")
        if self.output_step < self.step:
            raise InputError(f"need 0 < step <= output_step, got step={self.step}, "
                             f"output_step={self.output_step}", where="SolverOptions.output_step")
        if not (isinstance(self.spectral_radius, Real) and 0.0 <= self.spectral_radius <= 1.0):
            raise InputError(f"must be in [0, 1], got {self.spectral_radius!r}",
                             where="SolverOptions.spectral_radius")
        if not (isinstance(self.max_modified_newton_iterations, int)
                and self.max_modified_newton_iterations >= 1):
            raise InputError(f"must be an integer >= 1, got {self.max_modified_newton_iterations!r}",
                             where="SolverOptions.max_modified_newton_iterations")
        if self.minimum_step_ratio > 1.0:
            raise InputError(f"must be <= 1, got {self.minimum_step_ratio!r}",
                             where="SolverOptions.minimum_step_ratio")


def implicit_settings(step, t_end, spectral_radius):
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


def ride_settings(options: SolverOptions, t_end, solution_file=None):
    """Exudyn's settings of the ride integration over ``t_end`` [s] from
    ``options``; the Exudyn solution file written to ``solution_file`` at
    the output step if given."""
    ss = implicit_settings(options.step, t_end, spectral_radius=options.spectral_radius)
    ti = ss.timeIntegration
    ti.newton.relativeTolerance = options.newton_relative_tolerance
    ti.newton.absoluteTolerance = options.newton_absolute_tolerance
    ti.newton.maxModifiedNewtonIterations = options.max_modified_newton_iterations
    ti.adaptiveStep = options.adaptive_step
    ti.minimumStepSize = options.step * options.minimum_step_ratio
    if solution_file is not None:
        ss.solution.file.write = True
        ss.solution.file.name = str(solution_file)
        ss.solution.file.writePeriod = options.output_step
    return ss


def newton_absolute_tolerance(train, options: SolverOptions | None = None) -> float:
    """Absolute Newton tolerance [N] of a run with :class:`NewtonStart`:
    the relative tolerance of the train's weight.

    Exudyn's zero start makes the initial residual about the train's loads
    (48-51 kN for the default train, 37 kN weight), and the relative
    tolerance is 1e-10 of that; an extrapolated start leaves a few newtons,
    so the same threshold in newtons must be absolute. The weight, not the
    loads of the moment, sets it: a little stricter than Exudyn's relative
    one where the g-loads are high, the same scale on every train."""
    o = options or SolverOptions()
    return max(o.newton_absolute_tolerance, o.newton_relative_tolerance * train.total_mass * G0)


@njit(cache=True, error_model="numpy")
def _write_start(q, v, acc, ae, a, a_prev, lam, lam_prev, f, extrapolate_lam, beta_p, gamma_p):
    """The extrapolated start written into Exudyn's current state in one
    pass: acc = a + f (a - a_prev) (``a_prev`` empty: a), ae likewise from
    the multipliers (``extrapolate_lam`` False: lam), and q, v moved by
    d = (acc_new - acc) / beta_p. The same floating-point operations, in
    the same order, as the numpy expressions this replaced (no fastmath, so
    no fused multiply-adds): bit for bit their result, without the
    temporaries (~20 numpy calls a step)."""
    extrapolate = a_prev.shape[0] > 0
    for i in range(a.shape[0]):
        ai = a[i] + f * (a[i] - a_prev[i]) if extrapolate else a[i]
        d = (ai - acc[i]) / beta_p
        q[i] += d
        v[i] += gamma_p * d
        acc[i] = ai
    for j in range(lam.shape[0]):
        ae[j] = lam[j] + f * (lam[j] - lam_prev[j]) if extrapolate_lam else lam[j]


def step_start(*hooks):
    """One function ``f(t)`` that calls ``hooks`` in order with a step's
    time (the one hook itself when there is one: no extra Python call)."""
    if len(hooks) == 1:
        return hooks[0]

    def call(t):
        for hook in hooks:
            hook(t)
    return call


class StepStart:
    """Exudyn's pre-Newton-residual function that only calls ``pre_step(t)``
    at each step attempt's first call (newtonIt 0, t the step's end time,
    before Exudyn's initial residual): the step hooks (the impulses' loads)
    of a run without :class:`NewtonStart`, which calls them itself."""

    def __init__(self, pre_step):
        self.pre_step = pre_step

    def __call__(self, mbs, t, newton_it, discontinuous_it):
        if newton_it == 0:
            self.pre_step(t)


_SOS = exu.ConfigurationType.StartOfStep
_CUR = exu.ConfigurationType.Current
_NONE = np.zeros(0)


class NewtonStart:
    """Extrapolated start of each step's Newton iteration (Exudyn's
    pre-Newton-residual user function; :meth:`install` sets it).

    Exudyn's generalized-alpha Newton starts every step at zero accelerations
    and zero Lagrange multipliers, a residual of the train's weight (~50 kN),
    and its modified Newton keeps a Jacobian over several steps. In absolute
    coordinates a kept Jacobian goes stale by the bodies' rotation since it
    was computed, and against the full initial error that costs iterations.
    Starting from accelerations and multipliers extrapolated from the last
    two steps leaves ~3 N instead of 50 kN, so the same stale Jacobian needs
    fewer iterations (``docs/solver.md``, "The extrapolated Newton start").

    The replacement is made before Exudyn's initial residual (newtonIt == 0),
    so no iteration is spent on the zero start; the run's threshold is then
    absolute, :func:`newton_absolute_tolerance`, which :meth:`install` sets.
    Coordinates and velocities move with the accelerations by the
    integration formulas (q += d, v += gamma' d, d = (a_new - a) / beta'),
    valid because no node is a Lie-group node (Euler parameters add). Not
    applied in the first step (no multipliers yet), after a modified-Newton
    restart (Exudyn's zero start; such a step converges by the absolute
    tolerance) or in a discontinuous iteration.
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
        self.pre_step = None

    def install(self, mbs, settings, train, options: SolverOptions | None = None, pre_step=None):
        """Make it the mbs's pre-Newton-residual function and set the
        absolute tolerance it needs in ``settings`` (see the class);
        returns self. Remove it with ``mbs.SetPreNewtonResidualUserFunction(0)``.

        ``pre_step(t)`` (the drive's :meth:`~coaster_exudyn.real.drive.Drive.sync`),
        when given, is called at each step attempt's first call (newtonIt 0,
        t the step's end time, before Exudyn's initial residual), so the
        mbs's pre-step function can be off during the solve: one Python call
        a step fewer. Between Exudyn's pre-step call and this one only the
        predictor runs, which reads no constraint parameter."""
        self.pre_step = pre_step
        ga = settings.timeIntegration.generalizedAlpha
        rho = self.af / (1.0 - self.af)          # alphaF = rho / (rho + 1)
        if ga.useNewmark or abs(float(ga.spectralRadius) - rho) > 1e-12:
            # the start's q and v updates are Exudyn's own only for these
            # parameters; others would change the integrator, not the start
            raise ValueError(f"NewtonStart built for generalized-alpha rho = {rho:g}; the "
                             f"settings have rho = {ga.spectralRadius:g}, useNewmark = {ga.useNewmark}")
        mbs.SetPreNewtonResidualUserFunction(self)
        settings.timeIntegration.newton.absoluteTolerance = newton_absolute_tolerance(train, options)
        return self

    def __call__(self, mbs, t, newton_it, discontinuous_it):
        # newtonIt 0: after Exudyn's predictor, before its initial residual
        if newton_it != 0:
            return
        if self.pre_step is not None:
            self.pre_step(t)
        if discontinuous_it != 0:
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
        a_prev, lam_prev, f, extrapolate_lam = _NONE, _NONE, 0.0, False
        if self.a_prev is not None and self.h:
            f = h / self.h
            a_prev, lam_prev = self.a_prev, self.lam_prev
            # none before the first step's multipliers (Exudyn starts at 0)
            extrapolate_lam = bool(self.lam_prev.any())
        beta_p = (1 - self.am) / (h * h * self.beta * (1 - self.af))
        gamma_p = self.gamma / (h * self.beta)
        # written in place through views of Exudyn's current state (copy=False:
        # ~2 us a view against 9-16 us a Set call; the solver's vectors are
        # not reallocated during a solve, and a view is taken per call)
        _write_start(sd.GetODE2Coordinates(configuration=cur, copy=False),
                     sd.GetODE2Coordinates_t(configuration=cur, copy=False),
                     sd.GetODE2Coordinates_tt(configuration=cur, copy=False),
                     sd.GetAECoordinates(configuration=cur, copy=False),
                     self.a, a_prev, self.lam, lam_prev, f, extrapolate_lam, beta_p, gamma_p)
        self.applied += 1

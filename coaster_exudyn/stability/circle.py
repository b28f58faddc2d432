"""Steady curves in the time domain: a stationary ride on a closed circle (issue 28).

On a level circle of radius R ridden at constant speed v
(:func:`~coaster_exudyn.stability.ride.stationary_ride` on ``Track.circle``,
the ride wraps around) the real system is time-invariant in the frame
rotating at Omega = v / R, as a straight ride is in a translating one. Its
steady state is then a fixed point in that frame, and two linearizations
can be set against the time response:

- :func:`~coaster_exudyn.real.ride_frame.linearize_in_ride_frame`: the
  train settled with normal contact only under the d'Alembert loads (as
  ``simulate`` starts), creep forces entering K and D at that state;
- :func:`ride_state_linearization`: the state the ride itself reached
  after its start transient (creep forces included), the drive frozen there,
  with the same ride-frame terms. With creep the two states differ on a
  curve: the steady creep forces yaw a bogie until a guide wheel touches
  (docs/stability.md), and the linearization follows the contact set.

The ride-frame terms use each body's ideal angular velocity and screw axis
from the build (:func:`~coaster_exudyn.real.ride_frame.ride_frame_terms`);
on a level circle they are the same at every station (the motion is a
rotation about the circle's axis), so a state reached laps later is
linearized with them as well.

:class:`BodyProbe` records bodies' rotation matrices at the output times of a
``simulate`` run (its ``callback``), :func:`relative_yaw` a body's yaw about
its ideal z axis relative to its ideal motion, and :func:`yaw_pulse_response`
the perturbed minus the unperturbed yaw after a small yaw torque pulse.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError


class BodyProbe:
    """A ``simulate`` callback that keeps bodies' rotation matrices at every output time.

    ``simulate`` calls :meth:`attach` with the built system (the bodies are
    found by their object names, ``"car2.bogie_right"``), then ``probe(t,
    duration, s_z)`` after each output step; ``t`` [s], ``s_z`` [m] (the
    unwrapped ride station) and ``R[name]`` (n, 3, 3) are kept.
    """

    def __init__(self, bodies):
        self.bodies = [bodies] if isinstance(bodies, str) else list(bodies)
        self.nodes, self.mbs = {}, None
        self.t, self.s = [], []
        self._R = {b: [] for b in self.bodies}

    def attach(self, mbs):
        import exudyn as exu
        self.mbs = mbs
        self._rot = exu.OutputVariableType.RotationMatrix
        for b in self.bodies:
            try:
                obj = mbs.GetObjectNumber(b)
            except Exception as exc:   # Exudyn raises a plain error for an unknown name
                raise InputError(f"no body {b!r} in the built system ({exc})", where="probe.bodies") from None
            self.nodes[b] = int(mbs.GetObject(obj)["nodeNumber"])

    def __call__(self, t, duration, s_z):
        self.t.append(float(t))
        self.s.append(float(s_z))
        for b, node in self.nodes.items():
            self._R[b].append(np.asarray(self.mbs.GetNodeOutput(node, self._rot), float).reshape(3, 3))
        return True

    def R(self, body) -> np.ndarray:
        return np.asarray(self._R[body], float)


def relative_yaw(track, train, probe, body, *, dt=None):
    """(t, yaw) [s, rad]: the body's small rotation about its ideal z axis
    relative to its ideal motion, R_rel = R_ideal^T R, yaw = (R_rel[1, 0] -
    R_rel[0, 1]) / 2, the ideal state from the kinematics at the station
    (wrapped on a closed track).

    The output times of a run are uniform only to the recorder's rounding
    (steps of 1, 2 and 3 ms were seen at a 2 ms output step); with ``dt``
    [s] the yaw is interpolated onto the uniform grid 0, dt, ... (what
    :func:`~coaster_exudyn.analysis.decay.fit_decay` needs).
    """
    from ..ideal.kinematics import body_index, solve_kinematics
    t = np.asarray(probe.t, float)
    s = np.asarray(probe.s, float)
    kin = solve_kinematics(track, train, track.wrap(s) if track.closed else s)
    Ri = kin.body_rotation[:, body_index(body)]
    Rrel = np.einsum("nji,njk->nik", Ri, probe.R(body))
    yaw = 0.5 * (Rrel[:, 1, 0] - Rrel[:, 0, 1])
    if dt is None:
        return t, yaw
    tu = np.arange(0.0, t[-1] + 1e-9, float(dt))
    return tu, np.interp(tu, t, yaw)


def yaw_pulse_response(track, train, speed, body, *, torque, t_pulse, duration, options=None,
                       pulse_duration=0.01, dt=0.002):
    """The yaw of ``body`` after a half-sine yaw torque pulse (world z, peak
    ``torque`` [N m], ``pulse_duration`` [s]) at ``t_pulse`` [s] of a
    stationary ride of ``duration`` [s] at ``speed`` [m/s].

    Returns
    -------
    t : numpy.ndarray
        Uniform times [s] (step ``dt``) from the start of the run.
    base : numpy.ndarray
        The unperturbed run's yaw relative to the ideal motion [rad].
    dyaw : numpy.ndarray
        Perturbed minus unperturbed yaw [rad].
    """
    from ..excitation.impulse import Impulse
    from ..real.simulate import simulate
    from .ride import stationary_ride
    ride = stationary_ride(track, train, speed, duration=duration)
    pulse = Impulse(body=body, s_position=ride.s0 + speed * t_pulse, duration=pulse_duration,
                    torque=(0.0, 0.0, float(torque)), name=f"yaw_{body}")
    out = []
    for imps in ((), (pulse,)):
        probe = BodyProbe(body)
        simulate(track, train, ride=ride, duration=duration, progress=False, options=options,
                 impulses=imps, callback=probe)
        out.append(relative_yaw(track, train, probe, body, dt=dt))
    (t, base), (_, pert) = out
    return t, base, pert - base


def ride_state_linearization(run, v, *, ride_frame=True, geometric_stiffness=True):
    """Linearize a :class:`~coaster_exudyn.real.run.RealRun` at the state its
    integration reached (module doc): that state (coordinates, velocities,
    multipliers) becomes the initial one, the drive is frozen at the ride's
    station of the run's end, and K and D are Exudyn's with the contact's
    central differences, plus the geometric stiffness and (``ride_frame``)
    the ride frame's terms, projected as in
    :func:`~coaster_exudyn.real.linearize.linearize_at`.

    ``v`` [m/s]: the ride's speed (recorded in the result). Returns a
    :class:`~coaster_exudyn.real.linearize.LinearizedSystem` (``info``:
    ``ride_state = True``, ``t`` [s], ``ride_frame``).
    """
    import time

    import exudyn as exu

    from ..real.linearize import linearize_held
    from ..real.ride_frame import ride_frame_terms_of
    if run.phase != "integrated" or run.partial:
        raise InputError(f"the run must have integrated to its end (phase {run.phase!r}, "
                         f"{run.message or 'not partial'})", where="run")
    wall0 = time.perf_counter()
    mbs, handles = run.mbs, run.handles
    sd = mbs.systemData
    cur, ini = exu.ConfigurationType.Current, exu.ConfigurationType.Initial
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(configuration=cur), configuration=ini)
    sd.SetODE2Coordinates_t(sd.GetODE2Coordinates_t(configuration=cur), configuration=ini)
    sd.SetAECoordinates(sd.GetAECoordinates(configuration=cur), configuration=ini)
    t_end = float(run.recorder.last_t)
    s_z = float(run.ride(run.t_start + t_end))
    handles.drive.freeze(s_z)
    lin = linearize_held(mbs, handles, run.train, s_z, v, 0.0, run.options.tangential,
                         geometric_stiffness=geometric_stiffness,
                         frame_terms=ride_frame_terms_of() if ride_frame else None)
    lin.info.update(ride_state=True, t=t_end, ride_frame=bool(ride_frame))
    lin.wall_time_s = time.perf_counter() - wall0
    return lin


def steady_state_linearization(track, train, speed, *, settle_time=3.0, options=None, ride_frame=True):
    """:func:`ride_state_linearization` after ``settle_time`` [s] of a
    stationary ride at ``speed`` [m/s] (``simulate``'s phases: settle, start,
    integrate)."""
    from ..real.builder import RealOptions
    from ..real.run import RealRun
    from .ride import stationary_ride
    ride = stationary_ride(track, train, speed, duration=settle_time)
    run = RealRun.along_ride(track, train, ride, 0.0, options or RealOptions()).build()
    run.settle("dalembert")
    run.start()
    run.integrate(settle_time)
    return ride_state_linearization(run, speed, ride_frame=ride_frame)

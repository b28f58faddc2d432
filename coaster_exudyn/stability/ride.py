"""Stationary rides: the real system driven at a prescribed constant speed.

On a straight, s_z(t) = s0 + v t makes the real system time-invariant in a
frame that moves with the train: its steady state is a fixed point of the
equations written relative to the ideal motion, and its stability is that
of a linear time-invariant system (issue 28). :class:`ConstantSpeedRide` is
such a ride with the interface :func:`coaster_exudyn.real.simulate.simulate`
takes (arrays ``t``, ``s_z``, ``v``, ``a``), and :func:`stationary_ride`
checks that a track section holds it: on an open section the whole train on
it at the start and the front axle still on it at the end, with a margin.

On a closed track of constant curvature and bank (``Track.circle``) the same
ride is time-invariant in the frame rotating at Omega = v / R about the
circle's axis, and the ride may wrap around: s_z grows past the track's
length L and the contact, the drive and the recorder take stations modulo L
(``tests/test_stability_ride.py`` runs one past its first lap). A closed
track has no length limit on v x duration; it is the caller's to choose one
whose curvature is steady (a closed circuit with straights and transitions
is accepted too, but its ride is then periodic, not time-invariant).

The spline ``simulate`` puts through the ride's samples reproduces a
straight line to round-off; a ride sampled at three points keeps its second
derivative at the round-off of three numbers (a dense sampling of 2001 points
left ~1e-8 m/s^2, 5e-9 g, in tests of this package).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

END_MARGIN = 5.0
"""Track left beyond the front axle at the end of a ride and behind the
train's last wheel at its start [m]: a wheel's projection onto an open
track's end is not defined, and the recorder stops a run whose wheel leaves
the track."""


@dataclass(frozen=True)
class ConstantSpeedRide:
    """Prescribed ride s_z(t) = s0 + v t for 0 <= t <= duration.

    Attributes
    ----------
    s0 : float
        Front-axle station at t = 0 [m].
    speed : float
        v [m/s], > 0.
    duration : float
        End of the ride's clock [s].
    """

    s0: float
    speed: float
    duration: float

    def __post_init__(self):
        if not (math.isfinite(self.speed) and self.speed > 0):
            raise InputError(f"must be a finite speed > 0 [m/s], got {self.speed!r}", where="speed")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise InputError(f"must be a finite time > 0 [s], got {self.duration!r}", where="duration")
        if not math.isfinite(self.s0):
            raise InputError(f"must be a finite station [m], got {self.s0!r}", where="s_start")

    @property
    def t(self) -> np.ndarray:
        """Sample times [s] (three: the spline of a line is the line)."""
        return np.linspace(0.0, self.duration, 3)

    @property
    def s_z(self) -> np.ndarray:
        return self.s0 + self.speed * self.t

    @property
    def v(self) -> np.ndarray:
        return np.full(3, float(self.speed))

    @property
    def a(self) -> np.ndarray:
        return np.zeros(3)

    def time_at(self, s) -> float:
        """Ride time [s] when the front axle reaches station s [m]."""
        return (float(s) - self.s0) / self.speed


def train_extent(track, train, s_z) -> float:
    """Distance from the front axle back to the train's last rail station [m].

    From the ideal kinematics at s_z: the rearmost bogie rail point s*
    (the paper's virtual bogie point), plus the bogie's reach to its rear
    wheels, taken as one gauge (a bogie's wheels lie within a metre of its
    rail point in the shipped trains).
    """
    from ..ideal.kinematics import solve_kinematics
    kin = solve_kinematics(track, train, np.array([float(s_z)]))
    rear = float(np.min(kin.s_star[0]))
    return float(s_z) - rear + float(train.rail.gauge)


def stationary_ride(track, train, speed, *, duration, s_start=None, where="stationary") -> ConstantSpeedRide:
    """A constant-speed ride of ``duration`` [s] that the track section holds.

    Parameters
    ----------
    track : Track
        An open straight (or any open section) of length L [m], or a closed
        track (a steady curve such as ``Track.circle``: the ride wraps
        around, module doc).
    train : Train
    speed : float
        v [m/s]; on an open section 0 < v <= (L - s_start - END_MARGIN) /
        duration, on a closed track any v > 0.
    duration : float
        Length of the ride [s] (settle plus the perturbed window).
    s_start : float, optional
        Front-axle station at t = 0 [m]; default: the train just on the
        section (its extent plus :data:`END_MARGIN`; on a closed track the
        same station, which puts the whole train past the seam). On a
        closed track any finite station in [0, L).
    where : str
        Key prefix for error messages.

    Raises
    ------
    InputError
        Naming ``<where>.speed`` (with the allowed range), ``duration`` or
        ``s_start``.
    """
    if not isinstance(speed, (int, float)) or not math.isfinite(speed) or speed <= 0:
        raise InputError(f"must be a finite speed > 0 [m/s], got {speed!r}", where=f"{where}.speed")
    if not isinstance(duration, (int, float)) or not math.isfinite(duration) or duration <= 0:
        raise InputError(f"must be a finite time > 0 [s], got {duration!r}", where=f"{where}.duration")
    length = float(track.length)
    extent = train_extent(track, train, min(length, 60.0))
    s_min = extent + END_MARGIN
    s0 = s_min if s_start is None else float(s_start)
    if track.closed:
        # no ends to run off: the ride wraps around (module doc)
        if s_start is None:
            s0 = s_min % length
        if not (math.isfinite(s0) and 0.0 <= s0 < length):
            raise InputError(f"s_start = {s_start!r} m; allowed [0, {length:.2f}) m on the closed "
                             f"{length:.1f} m track", where=f"{where}.s_start")
        return ConstantSpeedRide(s0, float(speed), float(duration))
    if not (math.isfinite(s0) and s_min <= s0 < length - END_MARGIN):
        raise InputError(f"s_start = {s_start!r} m; allowed [{s_min:.2f}, {length - END_MARGIN:.2f}) m "
                         f"(the whole train, {extent:.2f} m, on the {length:.1f} m section)",
                         where=f"{where}.s_start")
    v_max = (length - END_MARGIN - s0) / float(duration)
    if speed > v_max:
        raise InputError(f"speed {speed:g} m/s is too fast for the section: {duration:g} s from "
                         f"s = {s0:.2f} m on a {length:.1f} m track allows (0, {v_max:.2f}] m/s; "
                         f"use a longer straight or a shorter duration",
                         source=getattr(track, "source", None), where=f"{where}.speed")
    return ConstantSpeedRide(s0, float(speed), float(duration))

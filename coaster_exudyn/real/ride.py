"""The ideal ride as the real system uses it.

:class:`RideSpline` interpolates the ideal ride s_z(t) (paper sect. 2.1)
that drives the front axle, :class:`ShiftedCubic` hands it to the compiled
drive on the run's clock, :func:`initial_state` takes the ideal
configuration and velocities of one kinematics station as a run's start, and
:func:`ideal_car_gloads` is the rigid-train comparison of a run's car
g-loads.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..ideal.gloads import felt_gloads
from .bodies import BodyState, InitialState


class RideSpline:
    """C2 interpolant of the ideal ride s_z(t) with its derivatives."""

    def __init__(self, t, s):
        self._cs = CubicSpline(np.asarray(t, float), np.asarray(s, float))
        self.t0, self.t1 = float(t[0]), float(t[-1])

    def __call__(self, t, der=0):
        return self._cs(np.clip(t, self.t0, self.t1), der)

    def shifted(self, t_start):
        """s_z(t_start + t) as a piecewise cubic for the compiled drive."""
        return ShiftedCubic(self, t_start)


class ShiftedCubic:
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


def ideal_car_gloads(track, train, s_z, v, a, kin=None):
    """Rigid-train chassis CM g-loads per car in car axes [g], gravity felt
    (``kin``: the ideal kinematics at ``s_z`` if solved already)."""
    from ..ideal.kinematics import solve_kinematics
    if kin is None:
        kin = solve_kinematics(track, train, s_z)
    acc = kin.dd_car_com * (v * v)[:, None, None] + kin.d_car_com * a[:, None, None]
    return felt_gloads(kin.car_rotation, acc)

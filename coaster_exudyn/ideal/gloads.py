"""Rigid-train g-loads: what a rider at each car's chassis CM, or in each seat, feels.

For the ideal (rigid, one-DOF) train the CM acceleration of car c is

    a_CM = ddC_c(s_z) v^2 + dC_c(s_z) a,   v = ds_z/dt, a = d2s_z/dt2,

and the felt load in car axes, in units of g0 (gravity included as the rider
feels it, so standing still gives (0, 0, +1)):

    g_felt = R_c^T (a_CM - g_vec) / g0,   g_vec = (0, 0, -g0).

These are the low-frequency loads the paper's real-system results are
high-pass filtered against (Zamora Agusti and Kecskemethy, sec. 3).

A seat at offset r from the car CM (car axes) moves with the rigid car body:

    a_seat = a_CM + alpha x r + omega x (omega x r),

so in car axes, with omega_l = R_c^T omega and alpha_l = R_c^T alpha,

    g_seat = g_felt + (alpha_l x r + omega_l x (omega_l x r)) / g0,

then turned into seat axes by the seat rotation S (g_seat_axes = S^T g_seat).
:func:`seat_felt_gloads` is this formula, shared by the ideal
(:func:`seat_gloads`) and the real train (``RideResult`` seat arrays).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .. import G0
from ..errors import InputError
from .kinematics import KinematicsSolution, solve_kinematics


def felt_gloads(car_rotation, car_com_acceleration, g0=G0):
    """g_felt = R_c^T (a_CM + g0 e_z) / g0 [g] for (..., 3, 3) and (..., 3) arrays."""
    f = car_com_acceleration + np.array([0.0, 0.0, g0])
    return np.einsum("...ji,...j->...i", car_rotation, f) / g0


def seat_felt_gloads(car_felt, car_omega, car_alpha, offsets, seat_rotation=None, g0=G0):
    """Felt g-loads at points of rigid car bodies from the CM load and the rotation.

    Parameters
    ----------
    car_felt : array_like (nt, n_cars, 3)
        Felt CM load g_felt = R_c^T (a_CM - g_vec) / g0 in car axes [g].
    car_omega, car_alpha : array_like (nt, n_cars, 3)
        Angular velocity [rad/s] and angular acceleration [rad/s^2] of each
        car in car axes.
    offsets : array_like (n_points, 3)
        Points minus the car CM in car axes [m], the same in every car.
    seat_rotation : array_like (3, 3), optional
        Seat axes as columns in car axes; default: the car axes.
    g0 : float
        [m/s^2].

    Returns
    -------
    ndarray (nt, n_cars, n_points, 3)
        Felt g-loads in seat axes [g]: g_felt + (alpha x r + omega x (omega x r)) / g0.
    """
    f = np.asarray(car_felt, float)[:, :, None, :]
    w = np.asarray(car_omega, float)[:, :, None, :]
    al = np.asarray(car_alpha, float)[:, :, None, :]
    r = np.broadcast_to(np.asarray(offsets, float)[None, None], w.shape[:2] + np.shape(offsets))
    out = f + (np.cross(al, r) + np.cross(w, np.cross(w, r))) / g0
    if seat_rotation is not None:
        out = out @ np.asarray(seat_rotation, float)
    return out


def _car_motion(source, ride, t):
    """Times, car rotations, CM accelerations and world angular velocity and
    acceleration of the rigid train along the ride (see rigid_train_gloads)."""
    t = ride.t if t is None else np.asarray(t, dtype=float)
    s, v, a = ride.at(t)
    if isinstance(source, KinematicsSolution):
        kin = source
        x = kin.s_z
        closed = ride.closed
        sw = np.mod(s, ride.length) if closed else s
        if sw.min() < x.min() - 1e-9 or sw.max() > x.max() + 1e-9:
            raise InputError(f"ride stations [{sw.min():.4g}, {sw.max():.4g}] m outside the "
                             f"kinematics grid [{x.min():.4g}, {x.max():.4g}] m",
                             where="rigid_train_gloads(source)")
        bc = "periodic" if closed else "not-a-knot"

        def interp(arr):
            flat = arr.reshape(len(x), -1).copy()
            if closed:
                flat[-1] = flat[0]
            return CubicSpline(x, flat, bc_type=bc)(sw).reshape((len(sw),) + arr.shape[1:])

        R = interp(kin.car_rotation)
        # re-orthonormalize the interpolated rotations (polar decomposition)
        U, _, Vt = np.linalg.svd(R)
        R = U @ Vt
        d, dd = interp(kin.d_car_com), interp(kin.dd_car_com)
        om, dom = interp(kin.car_omega), interp(kin.d_car_omega)
    else:
        try:
            track, train = source
        except (TypeError, ValueError):
            raise InputError("source must be (track, train) or a KinematicsSolution",
                             where="rigid_train_gloads(source)") from None
        sw = np.mod(s, track.length) if track.closed else s
        kin = solve_kinematics(track, train, sw)
        R, d, dd = kin.car_rotation, kin.d_car_com, kin.dd_car_com
        om, dom = kin.car_omega, kin.d_car_omega
    acc = dd * (v * v)[:, None, None] + d * a[:, None, None]
    omega = om * v[:, None, None]
    alpha = dom * (v * v)[:, None, None] + om * a[:, None, None]
    return t, s, R, acc, omega, alpha


def rigid_train_gloads(source, ride, t=None):
    """Per-car felt g-loads of the rigid train along the ride.

    Parameters
    ----------
    source : (Track, Train) or KinematicsSolution
        With (track, train) the kinematics is solved exactly at the stations
        of the ride. A KinematicsSolution tabulated on a grid is interpolated
        by cubic splines in s_z (periodic on a closed track: pass a grid over
        [0, length] including both ends); the error is that of the spline,
        O(h^4) for grid step h.
    ride : IdealRide
        Provides s_z(t), v(t), a(t).
    t : array_like, optional
        Times [s]; default ``ride.t``.

    Returns
    -------
    t : ndarray (nt,)
        [s]
    acc : ndarray (nt, n_cars, 3)
        Felt g-loads (x forward, y left, z up in car axes) [g].
    """
    t, _s, R, acc, _omega, _alpha = _car_motion(source, ride, t)
    return t, felt_gloads(R, acc)


@dataclass(frozen=True, eq=False)
class SeatLoads:
    """Felt g-loads at every seat of a train along a ride.

    Attributes
    ----------
    t : ndarray (nt,)
        [s]
    s_z : ndarray (nt,)
        Front-axle station [m] (unwrapped on closed tracks).
    names : list of str
        Seat names ``"car2.row1.left"``, in ``acc`` column order (Train.seat_names).
    acc : ndarray (nt, n_seats, 3)
        Felt g-loads at the seats' reference (heart) points in seat axes [g].
    car_omega, car_alpha : ndarray (nt, n_cars, 3)
        Car angular velocity [rad/s] and acceleration [rad/s^2] in car axes.
    car_of_seat : ndarray (n_seats,) int
        0-based car index of each seat.
    head_offset : ndarray (3,)
        Head point minus heart point in car axes [m].
    seat_rotation : ndarray (3, 3)
        Seat axes as columns in car axes.
    """
    t: np.ndarray
    s_z: np.ndarray
    names: list
    acc: np.ndarray
    car_omega: np.ndarray
    car_alpha: np.ndarray
    car_of_seat: np.ndarray
    head_offset: np.ndarray
    seat_rotation: np.ndarray

    def seat(self, name: str) -> np.ndarray:
        """(nt, 3) felt g-load of one seat [g]; KeyError lists the names."""
        try:
            return self.acc[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no seat {name!r}; seats are {self.names}") from None

    def head_sideways(self, g0=G0) -> np.ndarray:
        """(nt, n_seats) sideways head load from the car's angular acceleration [g].

        The seat-y component of alpha x h / g0, h the head offset above the
        heart point: for an upright seat -alpha_x h / g0, roll acceleration
        times head height, what the head feels sideways beyond the heart
        point. The centripetal part omega x (omega x h) is left out: for h
        along z its lateral component is omega_y omega_z h, second order in
        the rates.
        """
        term = np.cross(self.car_alpha, self.head_offset) @ self.seat_rotation / g0
        return term[:, self.car_of_seat, 1]


def seat_loads_from_car(t, s_z, car_felt, car_omega, car_alpha, train, g0=G0) -> SeatLoads:
    """SeatLoads of ``train``'s seats from each car's CM load and rotation (car axes)."""
    car = train.car
    offsets = train.seat_points() - np.asarray(car.com, float)[None]
    if car.seats is None:
        head, S = np.zeros(3), np.eye(3)
    else:
        head, S = car.seats.head_offset, car.seats.seat_rotation
    acc = seat_felt_gloads(car_felt, car_omega, car_alpha, offsets, S, g0)
    nt, nc, ns, _ = acc.shape
    return SeatLoads(t=np.asarray(t, float), s_z=np.asarray(s_z, float),
                     names=list(train.seat_names), acc=acc.reshape(nt, nc * ns, 3),
                     car_omega=np.asarray(car_omega, float), car_alpha=np.asarray(car_alpha, float),
                     car_of_seat=np.repeat(np.arange(nc), ns), head_offset=np.asarray(head, float),
                     seat_rotation=np.asarray(S, float))


def seat_gloads(source, ride, train=None, t=None) -> SeatLoads:
    """Felt g-loads at every seat of the rigid train along the ride.

    Parameters
    ----------
    source : (Track, Train) or KinematicsSolution
        As for :func:`rigid_train_gloads`.
    ride : IdealRide
    train : Train, optional
        The seats' train; required with a KinematicsSolution source.
    t : array_like, optional
        Times [s]; default ``ride.t``.

    Returns
    -------
    SeatLoads
        Seat loads from each car's CM acceleration, angular velocity and
        angular acceleration (module doc).
    """
    if train is None:
        if isinstance(source, KinematicsSolution):
            raise InputError("a KinematicsSolution source needs the train of the seats",
                             where="seat_gloads(train)")
        train = source[1]
    t, s, R, acc, omega, alpha = _car_motion(source, ride, t)
    to_car = lambda w: np.einsum("...ji,...j->...i", R, w)  # noqa: E731  R^T w per car
    return seat_loads_from_car(t, s, felt_gloads(R, acc), to_car(omega), to_car(alpha), train)

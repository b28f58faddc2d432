"""Kinematics of the ideal system: all bodies as functions of s_z.

Zamora Agusti and Kecskemethy, "Self-excitability of roller coaster trains
along spatial trajectories", sec. 2.1: the augmented constraint equations
Phi(q_d, s_c; s_z) = 0 are solved at fixed s_z for the dependent coordinates.

Constraint equations (track frame R(s) = [t b n], centerline r(s)):

- front axle: frame = track frame at s_z, origin r(s_z) (y = z = 0, phi3 = 0);
  its two bogies are rigid to it;
- car c (c = 1..n): unknowns s_c and the car rotation R_c;
  spherical joint  r(s_c) + R_c h_f - H = 0  (3 eqs; H = rear hitch of the
  body ahead, h_f = front hitch in car axes; p_c = r(s_c) eliminates p_c),
  roll blocked     b(s_c)^T R_c e_z = 0  (1 eq);
- bogie (left/right) of car c: kingpin p_k = p_c + R_c k; corrected station
  s* = s_c + t(s_c)^T (p_k - p_c), the first-order centerline projection of
  the kingpin (the paper's correction of s_c by the angle between t_c and
  t_CL: the kingpin at lateral offset y_k of a car yawed by alpha lies
  y_k sin(alpha) ahead of p_c along the centerline);
  bogie rotation R_b = R_c Rz(psi) Ry(theta) (the kingpin frees yaw, then
  pitch) with t_b^T n(s*) = 0 and t_b^T b(s*) = 0, i.e. t_b = t(s*); this
  pair has the closed-form solution psi = atan2(d_y, d_x),
  theta = -atan2(d_z, (d_x^2 + d_y^2)^(1/2)) with d = R_c^T t(s*).

The car equations are solved by Newton at each station, car after car,
with the rotation updated incrementally, R <- R expm([dphi]x) (dphi in car
axes): no Euler angles, so loops and vertical sections are regular. Start
values: a station closer than ``CONTINUATION_STEP`` to the one before it
continues from that station's solution (second-order Taylor predictor in
s_z for s_c and for the rotation, typically within 1e-10 m, so one Newton
step or none); otherwise each car starts from the car ahead (same spacing
and the same orientation relative to the local track frame; cars 1 and 2
from the straight-track spacing, aligned with the track).

Everything of one station runs in one compiled kernel
(:func:`._kernels.solve_stations`): the front axle, each car's Newton with
the track evaluation (the numba evaluators of :mod:`..tracks._compiled`,
the same arithmetic as ``Track``), the derivatives, both bogies, the centres
of mass and the hitch of the car behind, written once into station-major
outputs. Stations are solved in independent chunks of ``CHUNK``, shared
among numba's threads; the chunking, not the thread count, fixes the result
to the bit. Python allocates the outputs and raises on the checks the
kernel flags. Closed tracks: stations are wrapped by the track; s_c is
returned unwrapped (continuous, s_c < s_z).

Derivatives with respect to s_z follow from the implicit function theorem,
differentiating Phi twice along the solution (exact for the interpolated
track up to the consistency of its angular rate, about 1e-9 rad/m):

    [ t(s_c)        -[R_c h_f]x  ] [ s_c'  ]   [ H' ]
    [ b_s . n_c     (n_c x b)^T  ] [ omega ] = [ 0  ],   b_s = db/ds = R (w x e_y),

and the same matrix for (s_c'', alpha) with the centripetal terms on the
right. omega is the world angular velocity per unit s_z, dR/ds_z = [omega]x R.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..errors import InputError, SimulationError
from ..tracks._compiled import raise_bad_station
from ..train import SIDES
from . import _kernels

NEWTON_TOL = 1e-12
"""Target max |Phi| [m, -] of the car Newton iterations."""
ACCEPT_TOL = 1e-10
"""Stations whose final max |Phi| exceeds this fail with SimulationError."""
MAX_KINGPIN_ANGLE = np.radians(45.0)
"""Largest bogie yaw or pitch relative to its car [rad] taken as geometrically
possible; beyond it the car is too long for the curve (kingpin stops)."""
MAX_CAR_ANGLE = np.radians(60.0)
"""Largest angle between car x axis and t_CL(s_c) [rad] accepted."""

# ---------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class BodyStates:
    """World states of every body at one station for speed v and acceleration a.

    Body order (``names``): for c = 0 (front axle), 1..n_cars: the body, its
    left bogie, its right bogie; body of bogie ``2 c + side`` is ``3 c + 1 + side``.
    Positions are body frame origins (car: p_c; bogie: kingpin).
    """
    names: list
    position: np.ndarray              # (nb, 3) [m] frame origins
    rotation: np.ndarray              # (nb, 3, 3) body axes as columns
    velocity: np.ndarray              # (nb, 3) [m/s] of the origins
    angular_velocity: np.ndarray      # (nb, 3) [rad/s] world frame
    acceleration: np.ndarray          # (nb, 3) [m/s^2] of the origins
    angular_acceleration: np.ndarray  # (nb, 3) [rad/s^2] world frame
    com: np.ndarray                   # (nb, 3) [m] centres of mass
    com_velocity: np.ndarray          # (nb, 3) [m/s]
    com_acceleration: np.ndarray      # (nb, 3) [m/s^2]


def body_index(body: str) -> int:
    """Index of a named body in the body order of :class:`KinematicsSolution`
    (``body_*`` arrays): 0 ``front_axle``, 3 c ``car<c>``, 3 c + 1 and
    3 c + 2 its ``car<c>.bogie_left`` and ``car<c>.bogie_right``."""
    if body == "front_axle":
        return 0
    car, _, part = body.partition(".")
    parts = {"": 0, "bogie_left": 1, "bogie_right": 2}
    if not (car.startswith("car") and car[3:].isdigit() and part in parts):
        raise InputError(f"expected 'front_axle', 'carN' or 'carN.bogie_left/right', got {body!r}",
                         where="body")
    return 3 * int(car[3:]) + parts[part]


@dataclass(frozen=True, eq=False)
class KinematicsSolution:
    """Ideal-system configuration and its s_z-derivatives at N stations.

    Primary arrays cover all ``nb = 3 (n_cars + 1)`` bodies in body order
    (see :class:`BodyStates`); named views (``car_center`` ...) slice them.
    Derivatives are per unit s_z: ``d_*`` = d/ds_z [m/m], ``dd_*`` = d2/ds_z2
    [1/m]; ``*omega`` [rad/m] with dR/ds_z = [omega]x R, ``d_*omega`` [rad/m^2].
    """
    s_z: np.ndarray            # (N,) [m] as given
    s_c: np.ndarray            # (N, n_cars) [m] unwrapped car stations
    d_s_c: np.ndarray          # (N, n_cars) [-]
    dd_s_c: np.ndarray         # (N, n_cars) [1/m]
    s_star: np.ndarray         # (N, n_cars, 2) [m] corrected bogie stations (left, right)
    kingpin_angles: np.ndarray  # (N, n_cars, 2, 2) [rad] (yaw psi, pitch theta) of bogies
    body_position: np.ndarray  # (N, nb, 3)
    d_body_position: np.ndarray
    dd_body_position: np.ndarray
    body_rotation: np.ndarray  # (N, nb, 3, 3)
    body_omega: np.ndarray     # (N, nb, 3)
    d_body_omega: np.ndarray   # (N, nb, 3)
    body_com: np.ndarray       # (N, nb, 3)
    d_body_com: np.ndarray
    dd_body_com: np.ndarray
    residual: np.ndarray       # (N,) max |Phi| over all constraint equations
    names: list

    @property
    def n_cars(self) -> int:
        return self.s_c.shape[1]

    def _cars(self, a):
        return a[:, 3::3]

    def _bogies(self, a):
        nb = a.shape[1]
        idx = np.array([[3 * c + 1, 3 * c + 2] for c in range(1, nb // 3)])
        return a[:, idx]

    # front axle
    front_axle_position = property(lambda self: self.body_position[:, 0])
    d_front_axle_position = property(lambda self: self.d_body_position[:, 0])
    dd_front_axle_position = property(lambda self: self.dd_body_position[:, 0])
    front_axle_rotation = property(lambda self: self.body_rotation[:, 0])
    front_axle_omega = property(lambda self: self.body_omega[:, 0])
    d_front_axle_omega = property(lambda self: self.d_body_omega[:, 0])
    front_axle_com = property(lambda self: self.body_com[:, 0])
    # front axle bogies (rigid), (N, 2, ...)
    front_bogie_position = property(lambda self: self.body_position[:, 1:3])
    front_bogie_rotation = property(lambda self: self.body_rotation[:, 1:3])
    # cars, (N, n_cars, ...)
    car_center = property(lambda self: self._cars(self.body_position))
    d_car_center = property(lambda self: self._cars(self.d_body_position))
    dd_car_center = property(lambda self: self._cars(self.dd_body_position))
    car_rotation = property(lambda self: self._cars(self.body_rotation))
    car_omega = property(lambda self: self._cars(self.body_omega))
    d_car_omega = property(lambda self: self._cars(self.d_body_omega))
    car_com = property(lambda self: self._cars(self.body_com))
    d_car_com = property(lambda self: self._cars(self.d_body_com))
    dd_car_com = property(lambda self: self._cars(self.dd_body_com))
    # car bogies, (N, n_cars, 2, ...)
    bogie_position = property(lambda self: self._bogies(self.body_position))
    d_bogie_position = property(lambda self: self._bogies(self.d_body_position))
    dd_bogie_position = property(lambda self: self._bogies(self.dd_body_position))
    bogie_rotation = property(lambda self: self._bogies(self.body_rotation))
    bogie_omega = property(lambda self: self._bogies(self.body_omega))
    d_bogie_omega = property(lambda self: self._bogies(self.d_body_omega))
    bogie_com = property(lambda self: self._bogies(self.body_com))
    d_bogie_com = property(lambda self: self._bogies(self.d_body_com))
    dd_bogie_com = property(lambda self: self._bogies(self.dd_body_com))

    def body_states(self, index: int, v: float, a: float = 0.0) -> BodyStates:
        """World states of all bodies at station ``index`` for speed ``v`` = ds_z/dt
        [m/s] and acceleration ``a`` = d2s_z/dt2 [m/s^2] (initializes the real system)."""
        i = int(index)
        dp, ddp = self.d_body_position[i], self.dd_body_position[i]
        dc, ddc = self.d_body_com[i], self.dd_body_com[i]
        om, dom = self.body_omega[i], self.d_body_omega[i]
        return BodyStates(
            names=list(self.names), position=self.body_position[i].copy(),
            rotation=self.body_rotation[i].copy(), velocity=dp * v,
            angular_velocity=om * v, acceleration=ddp * v * v + dp * a,
            angular_acceleration=dom * v * v + om * a, com=self.body_com[i].copy(),
            com_velocity=dc * v, com_acceleration=ddc * v * v + dc * a)


# ---------------------------------------------------------------- mass data
def body_mass_properties(train):
    """Mass [kg], CM in body axes [m] and inertia about the CM in body axes
    [kg m^2] of every body in body order; bogies include their wheels (rigid)."""
    masses, coms, inertias = [], [], []
    bogies = [train.bogie_body_inertia(side) for side in SIDES]
    for c in range(train.n_cars + 1):
        body = train.front_axle if c == 0 else train.car
        masses.append(body.mass)
        coms.append(body.com)
        inertias.append(body.inertia)
        for m, com, J in bogies:
            masses.append(m)
            coms.append(com)
            inertias.append(J)
    return np.array(masses), np.array(coms), np.array(inertias)


# ---------------------------------------------------------------- solver
SERIAL_BELOW = 4096
"""Fewer stations than this are solved on the calling thread (thread start-up
costs more than it saves)."""
CHUNK = 1024
"""Stations per independent chunk of the solve. The continuation restarts at
each chunk, so this (not the number of threads) fixes the result."""
CONTINUATION_STEP = 0.25
"""Largest |s_z[n] - s_z[n-1]| [m] for which station n starts from the
solution at station n - 1 (second-order Taylor predictor in s_z; its error,
about |d2s_c/ds_z2| step^2 / 2 < 1 mm here, is far inside Newton's basin).
Larger steps start each car from the car ahead, as a single station does."""


def _first(mask):
    """Index of the first True in mask, -1 if none."""
    j = int(np.argmax(mask))
    return j if mask[j] else -1


def _raise_status(track, train, s_z, status, s_c, s_start, newton_err, heading, s_star,
                  angles):
    """Raise the first failure the kernel flagged, in the order the checks build
    on each other: the front axle, then car after car (for one car: start
    station, Newton, station, heading, Jacobian, bogie stations, kingpins)."""
    K = _kernels
    if not status.any():
        return
    j = _first(status[:, 0] & K.ST_BAD_STATION != 0)
    if j >= 0:
        raise_bad_station(track, s_z[j])
    for c in range(1, train.n_cars + 1):
        st = status[:, c]
        if not st.any():
            continue
        j = _first(st & K.ST_START != 0)
        if j >= 0:
            s0 = s_start[j, c - 1]
            raise InputError(f"car {c} would lie behind the start of the open track "
                             f"(s_z = {s_z[j]:.6g} m, estimated s_c = {s0:.6g} m); "
                             f"use s_z >= about {s_z[j] - s0:.4g} m",
                             source=track.source or track.name, where="s_z")
        j = _first(st & K.ST_NEWTON != 0)
        if j >= 0:
            raise SimulationError(
                f"ideal kinematics: Newton failed for car {c} at s_z = {s_z[j]:.6g} m "
                f"(max |Phi| = {newton_err[j, c - 1]:.3g}); the car may be too long for "
                f"the curve there")
        j = _first(st & K.ST_BAD_STATION != 0)
        if j >= 0:
            raise_bad_station(track, s_c[j, c - 1])
        j = _first(st & K.ST_HEADING != 0)
        if j >= 0:
            hd = np.clip(heading[j, c - 1], -1.0, 1.0)
            raise SimulationError(
                f"ideal kinematics: impossible geometry for car {c} at s_z = {s_z[j]:.6g} m "
                f"(angle car/centerline {np.degrees(np.arccos(hd)):.1f} deg, "
                f"s_c = {s_c[j, c - 1]:.6g} m): train too long for the curve")
        if _first(st & K.ST_SINGULAR != 0) >= 0:
            raise SimulationError(f"ideal kinematics: singular constraint Jacobian for car {c}")
        for si in range(2):
            j = _first(st & (K.ST_BOGIE_STATION << si) != 0)
            if j >= 0:
                raise_bad_station(track, s_star[j, c - 1, si])
        for si in range(2):
            j = _first(st & (K.ST_KINGPIN << si) != 0)
            if j >= 0:
                ang = angles[j, c - 1, si]
                raise SimulationError(
                    f"ideal kinematics: impossible geometry for the {SIDES[si]} bogie of car "
                    f"{c} at s_z = {s_z[j]:.6g} m: kingpin yaw {np.degrees(ang[0]):.1f} deg, "
                    f"pitch {np.degrees(ang[1]):.1f} deg exceed "
                    f"{np.degrees(MAX_KINGPIN_ANGLE):.0f} deg: train too long for the curve")
    raise AssertionError(f"unhandled kinematics status {np.unique(status)}")  # pragma: no cover


def _body_points(train):
    """The body-fixed points of :func:`._kernels.solve_stations`, one per
    ``POINT_*`` row (kingpins, hitches, centres of mass, in body axes [m]), and
    the straight-track spacing (2,) [m] of cars 1 and 2."""
    _, com, _ = body_mass_properties(train)
    fa, car = train.front_axle, train.car
    K = _kernels
    body_points = np.full((K.N_BODY_POINTS, 3), np.nan)
    for si in range(2):
        body_points[K.POINT_FRONT_AXLE_KINGPIN + si] = fa.kingpins[si]
        body_points[K.POINT_FRONT_AXLE_BOGIE_COM + si] = com[1 + si]
        body_points[K.POINT_CAR_KINGPIN + si] = car.kingpins[si]
        body_points[K.POINT_CAR_BOGIE_COM + si] = com[4 + si]
    body_points[K.POINT_FRONT_AXLE_REAR_HITCH] = fa.rear_hitch
    body_points[K.POINT_FRONT_AXLE_COM] = com[0]
    body_points[K.POINT_CAR_FRONT_HITCH] = car.front_hitch
    body_points[K.POINT_CAR_COM] = com[3]
    body_points[K.POINT_CAR_REAR_HITCH] = car.rear_hitch
    assert np.all(np.isfinite(body_points)), "a POINT_* row left unset"
    # straight-track spacing of car 1 (behind the front axle) and car 2
    h_f = np.linalg.norm(car.front_hitch)
    spacing = np.array([np.linalg.norm(fa.rear_hitch) + h_f, np.linalg.norm(car.rear_hitch) + h_f])
    return body_points, spacing


def solve_kinematics(track, train, s_z, *, tol=NEWTON_TOL, max_iter=30,
                     check_rails=True) -> KinematicsSolution:
    """Solve the ideal-system constraints Phi(q_d, s_c; s_z) = 0 at stations s_z.

    Parameters
    ----------
    track : coaster_exudyn.tracks.Track
    train : coaster_exudyn.train.Train
    s_z : array_like (N,)
        Front-axle centerline stations [m]; wrapped by the track when closed.
    tol : float
        Newton target for max |Phi| [m].
    max_iter : int
        Newton iterations per car and station.
    check_rails : bool
        Verify the train's nominal gauge and rail radius against the track.

    Returns
    -------
    KinematicsSolution

    Raises
    ------
    SimulationError
        Newton fails or the geometry is impossible (train too long for the
        curve): the message names s_z and the car.
    InputError
        On open tracks, when a car would lie behind the start of the track.

    Notes
    -----
    Stations are independent: from ``SERIAL_BELOW`` stations on they are
    shared among numba's threads (``numba.set_num_threads`` or the
    ``NUMBA_NUM_THREADS`` environment variable set how many); the results
    do not depend on the number of threads.
    """
    if check_rails:
        train.check_track(track)
    s_z = np.ascontiguousarray(np.atleast_1d(np.asarray(s_z, dtype=float)).ravel())
    N, nc = len(s_z), train.n_cars
    nb = 3 * (nc + 1)
    lo, hi = (-np.inf, np.inf) if track.closed else (0.0, track.length)
    body_points, spacing = _body_points(train)

    P = np.empty((N, nb, 3))
    dP, ddP = np.empty_like(P), np.empty_like(P)
    Rb = np.empty((N, nb, 3, 3))
    Om, dOm = np.empty_like(P), np.empty_like(P)
    C, dC, ddC = np.empty_like(P), np.empty_like(P), np.empty_like(P)
    s_c = np.empty((N, nc))
    d_s_c, dd_s_c = np.empty_like(s_c), np.empty_like(s_c)
    newton_err, heading, s_start = np.empty_like(s_c), np.empty_like(s_c), np.empty_like(s_c)
    s_star = np.empty((N, nc, 2))
    angles = np.empty((N, nc, 2, 2))
    residual = np.empty(N)
    status = np.zeros((N, nc + 1), dtype=np.int32)
    args = (track.compiled, s_z, body_points, spacing, CONTINUATION_STEP, float(lo), float(hi), not track.closed,
            float(tol), ACCEPT_TOL, int(max_iter), float(np.cos(MAX_CAR_ANGLE)),
            float(MAX_KINGPIN_ANGLE), P, dP, ddP, Rb, Om, dOm, C, dC, ddC, s_c, d_s_c,
            dd_s_c, s_star, angles, residual, newton_err, heading, s_start, status)
    # one thread: serial, never a parallel region; forked study workers
    # (app.execution) rely on this branch
    if N < SERIAL_BELOW or numba.get_num_threads() == 1:
        for n0 in range(0, N, CHUNK):
            _kernels.solve_stations(n0, min(n0 + CHUNK, N), *args)
    else:
        _kernels.solve_train(CHUNK, *args)
    _raise_status(track, train, s_z, status, s_c, s_start, newton_err, heading, s_star,
                  angles)
    return KinematicsSolution(
        s_z=s_z, s_c=s_c, d_s_c=d_s_c, dd_s_c=dd_s_c, s_star=s_star, kingpin_angles=angles,
        body_position=P, d_body_position=dP, dd_body_position=ddP, body_rotation=Rb,
        body_omega=Om, d_body_omega=dOm, body_com=C, d_body_com=dC, dd_body_com=ddC,
        residual=residual, names=train.body_names())

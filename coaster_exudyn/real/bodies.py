"""The rigid bodies of the real system (paper sect. 2.2, Fig. 1).

:func:`add_bodies` adds the front axle (with the bogies rigid to it), the
front axle's left bogie when it sits on a pitch joint, every car and every
car bogie, each an Exudyn rigid body with Euler parameters (no singularity in
loops), placed at the ideal configuration with the ideal velocities, and
returns their numbers in :class:`Bodies`. Each body carries a gravity load
(Exudyn's ``LoadMassProportional``), whose number is kept so that the
settling can replace it (:mod:`coaster_exudyn.real.loads`).

The Euler parameters of each body come from :func:`euler_parameters`, not
from Exudyn's conversion of the rotation matrix (its doc says why).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

from ..contact import kernel as contact_kernel
from ..errors import SimulationError
from ..train import combine_rigid_parts


@dataclass
class BodyState:
    """Pose, velocity and (optionally) acceleration of one rigid body, world
    frame [m, -, m/s, rad/s, m/s^2, rad/s^2]; accelerations of the origin."""
    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    acceleration: np.ndarray | None = None
    alpha: np.ndarray | None = None


@dataclass
class InitialState:
    """The ideal configuration at s_z with velocities for speed v.

    ``bogies[c][side]`` for car c = 0..n_cars-1 (the front axle's bogies are
    rigid to it); ``s_rail[b]`` the initial rail coordinate of bogie b
    (``2 car_index + side``, car_index 0 = front axle).
    """
    s_z: float
    v: float
    front_axle: BodyState
    cars: list
    bogies: list
    s_rail: np.ndarray


def point_acceleration(state: BodyState, arm):
    """Acceleration [m/s^2] of the body point at world-frame ``arm`` [m] from
    its origin: a + alpha x arm + omega x (omega x arm); None without the
    body's accelerations."""
    if state.acceleration is None or state.alpha is None:
        return None
    return (state.acceleration + np.cross(state.alpha, arm)
            + np.cross(state.omega, np.cross(state.omega, arm)))


EP_CHECK_TOL = 1e-12
"""Largest entry [-] of R(p) - R accepted for a body's Euler parameters p of
its rotation R (:func:`euler_parameters`: 1e-15 measured, tests/test_real_body_rotations.py)."""


def euler_parameters(rotation) -> np.ndarray:
    """Euler parameters (p0, p1, p2, p3) of a rotation matrix, for every rotation.

    Shepperd's method [1]_: with t = tr R, the four squares
    4 p0^2 = 1 + t and 4 p_i^2 = 1 + 2 R_ii - t (i = 1, 2, 3) are candidates;
    the largest fixes its component by a square root and the other three
    follow from sums and differences of off-diagonal terms divided by it,
    4 p0 p1 = R_21 - R_12, 4 p1 p2 = R_10 + R_01, ... (the entries of
    R = (2 p0^2 - 1) I + 2 p p^T + 2 p0 [p]x, Nikravesh 1988, sect. 6.3).
    The four squares sum to 4, so the component from the root is at least
    1/2 and the result is accurate to round-off for every rotation. Sign: the
    component from the square root is positive (p0 > 0 when it is p0, as in
    Exudyn's conversion; p and -p are the same rotation).

    Exudyn's ``RotationMatrix2EulerParameters`` (v1.13.6), which
    ``CreateRigidBody`` uses, divides by 4 p0 = 2 (1 + t)^(1/2) whenever
    |1 + t| > 1e-15. A half turn has 1 + t = 0, in floating point a
    round-off of a few 1e-15 either side: every body heading along -x on an
    unbanked track (R = Rz(pi) Ry(theta), tr R = -1 for any pitch theta) is
    one, and the off-diagonal differences (round-off too) divided by
    2 (1 + t)^(1/2) give a wrong rotation. Measured on the ideal
    configurations of the demo track (exudyn 1.13.6), some body came out
    wrong by more than 1e-6 in |R(p) - R| (up to 1.99) at 1 (default
    train) and 35 (long train) of 1180 stations 1 m apart, each solved on
    its own as a run does (798 and 902 of 4723 stations 0.25 m apart solved
    in one continuation, whose round-off differs), all in the stretches
    heading along -x (315-338, 427-568, 738-754, 811-912 m); at s = 465 m
    car 6 of the long train started rotated by 0.97 in R, its hitch and
    kingpin joints violated by 2.6 m and 0.5 m, and the settle failed.

    Parameters
    ----------
    rotation : array_like (3, 3)
        Rotation matrix (body axes as columns in world coordinates).

    Returns
    -------
    numpy.ndarray (4,)
        Unit Euler parameters with R(p) = ``rotation``.

    References
    ----------
    .. [1] S. W. Shepperd, "Quaternion from rotation matrix", Journal of
       Guidance and Control 1(3), 223-224 (1978).
    """
    R = np.asarray(rotation, float)
    t = R[0, 0] + R[1, 1] + R[2, 2]
    i = int(np.argmax((t, R[0, 0], R[1, 1], R[2, 2])))
    if i == 0:
        p0 = 0.5 * np.sqrt(1.0 + t)
        f = 0.25 / p0
        p = (p0, (R[2, 1] - R[1, 2]) * f, (R[0, 2] - R[2, 0]) * f, (R[1, 0] - R[0, 1]) * f)
    elif i == 1:
        p1 = 0.5 * np.sqrt(1.0 + 2.0 * R[0, 0] - t)
        f = 0.25 / p1
        p = ((R[2, 1] - R[1, 2]) * f, p1, (R[0, 1] + R[1, 0]) * f, (R[0, 2] + R[2, 0]) * f)
    elif i == 2:
        p2 = 0.5 * np.sqrt(1.0 + 2.0 * R[1, 1] - t)
        f = 0.25 / p2
        p = ((R[0, 2] - R[2, 0]) * f, (R[0, 1] + R[1, 0]) * f, p2, (R[1, 2] + R[2, 1]) * f)
    else:
        p3 = 0.5 * np.sqrt(1.0 + 2.0 * R[2, 2] - t)
        f = 0.25 / p3
        p = ((R[1, 0] - R[0, 1]) * f, (R[0, 2] + R[2, 0]) * f, (R[1, 2] + R[2, 1]) * f, p3)
    p = np.array(p, float)
    return p / np.linalg.norm(p)


def _set_euler_parameters(mbs, node, state: BodyState, name):
    """Write the body's Euler parameters (:func:`euler_parameters`) and their
    rates p_t = G(p)^T omega / 4 (G G^T = 4 I; world-frame G, Exudyn's
    ``AngularVelocity2EulerParameters_t``) into its node, replacing
    ``CreateRigidBody``'s; SimulationError if they do not reproduce the
    state's rotation (a rotation matrix that is not orthonormal)."""
    R = np.asarray(state.rotation, float)
    p = euler_parameters(R)
    err = float(np.abs(np.array(contact_kernel.ep_rotation(*p)).reshape(3, 3) - R).max())
    if not err <= EP_CHECK_TOL:
        raise SimulationError(f"body {name!r}: its initial rotation matrix is not a rotation "
                              f"(Euler parameters reproduce it only to {err:.3g}, "
                              f"more than {EP_CHECK_TOL:g})")
    G = np.array(contact_kernel.ep_G(*p)).reshape(3, 4)
    ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
    vel = np.asarray(mbs.GetNodeParameter(node, "initialVelocities"), float)
    mbs.SetNodeParameter(node, "referenceCoordinates", [*map(float, ref[:3]), *map(float, p)])
    mbs.SetNodeParameter(node, "initialVelocities",
                         [*map(float, vel[:3]), *map(float, G.T @ np.asarray(state.omega, float) / 4.0)])


def front_axle_inertia(train, sides=("left", "right")):
    """Front axle with the bogies of ``sides`` rigid to it, in front-axle axes."""
    fa = train.front_axle
    parts = [(fa.mass, fa.com, fa.inertia)]
    for si, side in enumerate(("left", "right")):
        if side not in sides:
            continue
        m, c, J = train.bogie_body_inertia(side)
        parts.append((m, np.asarray(fa.kingpins[si]) + c, J))
    return combine_rigid_parts(parts)


_BODY_BOXES = {"front_axle": ([0.0, 0.0, 0.15], [0.5, 1.3, 0.3], [0.8, 0.2, 0.2, 1.0]),
               "car": ([0.6, 0.0, 0.6], [2.1, 1.3, 0.9], [0.2, 0.4, 0.8, 1.0]),
               "bogie": ([0.0, 0.0, -0.2], [0.6, 0.3, 0.35], [0.3, 0.3, 0.3, 1.0])}
"""Boxes drawn for replay: centre and size in body axes [m], RGBA colour."""


@dataclass
class Bodies:
    """Numbers of the rigid bodies added by :func:`add_bodies`.

    ``nodes``, ``props`` (mass [kg], CM in body axes [m], inertia about the
    CM [kg m^2]), ``states`` (initial :class:`BodyState`) and
    ``gravity_loads`` (load number, or None at zero gravity) are per body in
    the order front axle, [left front bogie], car 1, its left and right
    bogies, car 2, ...
    """
    front_axle_body: int
    front_axle_node: int
    front_bogie_bodies: list = field(default_factory=list)
    front_bogie_nodes: list = field(default_factory=list)
    front_bogie_states: list = field(default_factory=list)
    car_bodies: list = field(default_factory=list)
    car_nodes: list = field(default_factory=list)
    bogie_bodies: list = field(default_factory=list)   # car bogies, index 2 (car - 1) + side
    bogie_nodes: list = field(default_factory=list)
    masses: dict = field(default_factory=dict)
    nodes: list = field(default_factory=list)
    props: list = field(default_factory=list)
    states: list = field(default_factory=list)
    gravity_loads: list = field(default_factory=list)


def _rigid(mbs, mass, com, J_com, state: BodyState, gravity, name, graphics=False):
    """(body, node, gravity load number or None) of one rigid body."""
    inertia = RigidBodyInertia(mass=mass, inertiaTensor=np.asarray(J_com, float),
                               com=np.asarray(com, float), inertiaTensorAtCOM=True)
    gfx = []
    if graphics:
        kind = "bogie" if "bogie" in name else ("front_axle" if name == "front_axle" else "car")
        center, size, color = _BODY_BOXES[kind]
        gfx = [exu.graphics.Brick(centerPoint=center, size=size, color=color)]
    n_loads = mbs.systemData.NumberOfLoads()
    body = mbs.CreateRigidBody(name=name, inertia=inertia, graphicsDataList=gfx,
                               referencePosition=np.asarray(state.position, float),
                               referenceRotationMatrix=np.asarray(state.rotation, float),
                               initialVelocity=np.asarray(state.velocity, float),
                               initialAngularVelocity=np.asarray(state.omega, float),
                               gravity=list(gravity),
                               nodeType=exu.NodeType.RotationEulerParameters, show=bool(graphics))
    # CreateRigidBody adds its LoadMassProportional (if any) right after the body
    load = n_loads if mbs.systemData.NumberOfLoads() > n_loads else None
    node = int(mbs.GetObject(body)["nodeNumber"])
    _set_euler_parameters(mbs, node, state, name)
    return int(body), node, load


def add_bodies(mbs, train, init: InitialState, gravity, pitch_joint: bool, graphics=False) -> Bodies:
    """Add every rigid body of the train at its initial state.

    Parameters
    ----------
    mbs : exudyn MainSystem
    train : Train
    init : InitialState
    gravity : array_like (3,)
        Gravity [m/s^2] of every body's load.
    pitch_joint : bool
        The front axle's left bogie is a body of its own (on a pitch joint,
        :func:`~coaster_exudyn.real.joints.add_kingpins`); the right one
        stays rigid to the axle and holds its pitch.
    graphics : bool
        Boxes for Exudyn's viewer (replay).
    """
    def add(mass, com, J, state, name):
        b, n, ld = _rigid(mbs, mass, com, J, state, gravity, name, graphics)
        out.masses[name] = mass
        out.nodes.append(n)
        out.props.append((mass, np.asarray(com, float), J))
        out.states.append(state)
        out.gravity_loads.append(ld)
        return b, n

    m_fa, c_fa, J_fa = front_axle_inertia(train, ("right",) if pitch_joint else ("left", "right"))
    out = Bodies(front_axle_body=-1, front_axle_node=-1)
    out.front_axle_body, out.front_axle_node = add(m_fa, c_fa, J_fa, init.front_axle, "front_axle")
    if pitch_joint:
        st = init.front_axle
        arm = st.rotation @ np.asarray(train.front_axle.kingpins[0], float)
        bst = BodyState(st.position + arm, st.rotation.copy(), st.velocity + np.cross(st.omega, arm),
                        st.omega.copy(), point_acceleration(st, arm),
                        None if st.alpha is None else st.alpha.copy())
        m, c, J = train.bogie_body_inertia("left")
        bb, bn = add(m, c, J, bst, "front_axle.bogie_left")
        out.front_bogie_bodies.append(bb)
        out.front_bogie_nodes.append(bn)
        out.front_bogie_states.append(bst)
    car = train.car
    for i in range(train.n_cars):
        b, n = add(car.mass, car.com, car.inertia, init.cars[i], f"car{i + 1}")
        out.car_bodies.append(b)
        out.car_nodes.append(n)
        for si, side in enumerate(("left", "right")):
            m, c, J = train.bogie_body_inertia(side)
            bb, bn = add(m, c, J, init.bogies[i][si], f"car{i + 1}.bogie_{side}")
            out.bogie_bodies.append(bb)
            out.bogie_nodes.append(bn)
    return out

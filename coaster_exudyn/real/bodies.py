"""The rigid bodies of the real system (paper sect. 2.2, Fig. 1).

:func:`add_bodies` adds the front axle (with the bogies rigid to it), the
front axle's left bogie when it sits on a pitch joint, every car and every
car bogie, each an Exudyn rigid body with Euler parameters (no singularity in
loops), placed at the ideal configuration with the ideal velocities, and
returns their numbers in :class:`Bodies`. Each body carries a gravity load
(Exudyn's ``LoadMassProportional``), whose number is kept so that the
settling can replace it (:mod:`coaster_exudyn.real.loads`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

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
    return int(body), int(mbs.GetObject(body)["nodeNumber"]), load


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

"""The real system of the paper (section 2.2) as an Exudyn model.

:func:`build_real_system` takes an Exudyn ``mbs``, the track, the train and
an initial state from the ideal system, and returns :class:`RealSystemHandles`
with every node, object, marker and sensor number by name.

Topology (paper Fig. 1):

- the front axle (zero-car) with its left bogie on a pitch joint and its
  right bogie rigid to it (the train file's ``[front_axle] bogie_mount =
  "pitch_joint"``, the default), or, with ``bogie_mount = "rigid"`` or
  ``RealOptions(front_axle_bogie_pitch=False)``, with both bogies rigid to it
  as in the paper;
- each car a rigid body hanging on the body ahead by a spherical joint;
- each car bogie a rigid body on a kingpin: an ``ObjectJointGeneric`` that
  locks the translations and the relative rotation about the bogie's x axis,
  leaving yaw about the car's z axis and pitch about the bogie's y axis free
  (with the bogie's marker first, Exudyn's constraint y_0^T z_1 = 0 is
  y_bogie^T z_car = 0: a Cardan joint, yaw then pitch);
- one rolling coordinate per wheel (``NodeGenericODE2`` with one coordinate);
- all wheel-rail contacts in one ``ObjectGenericODE2`` whose force and
  Jacobian user functions are single compiled calls
  (:mod:`coaster_exudyn.contact.kernel`);
- the drive: one scalar constraint t_CL(s_z(t))^T (x_fa - r_CL(s_z(t))) = 0 on
  the front axle node (``ObjectConnectorCoordinateVector``), so the front axle
  keeps its other 5 mobilities relative to the centerline frame. It is a
  dot product with the unit tangent and stays well-posed where t_CL is
  vertical or upside down (tried on a point driven through a vertical loop).

All rigid bodies use Euler parameters (no singularity in loops).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from numbers import Real

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

from .. import G0
from ..errors import InputError
from ..contact import kernel as K
from ..contact.normal import RUNNING
from ..train import combine_rigid_parts
from .contact_model import ContactArrays, build_contact_arrays, centerline_table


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


@dataclass
class RealOptions:
    """Modelling options of the real system.

    tangential : creep forces and rolling resistance (the paper's 2nd case).
    v_eps : creepage regularization speed [m/s].
    contact_stiffness_scale : factor on every wheel's k and c, for the
        convergence study of the real towards the ideal system; the side and
        upstop preload forces k delta_0 are kept (delta_0 divided by it).
    gravity : gravity vector [m/s^2].
    front_axle_bogie_pitch : None (default): as the train file says
        (``[front_axle] bogie_mount``, ``"pitch_joint"`` unless it says
        ``"rigid"``); an explicit bool overrides it. False: the paper's
        model, the front axle's two bogies rigid to it. True: the left one
        sits on a pitch joint (revolute about its y axis), so the two bogies can pitch
        relative to each other where the track twists: the two rails'
        tangents then differ in pitch by gauge x roll rate (0.14 rad at
        7 deg/m), which a rigid four-wheel front axle can only take up by
        lifting wheels. Only one side and only pitch: with both bogies
        pitch-free (or yaw-free) nothing would hold the front axle's own pitch
        (yaw), since car 1 hangs on a spherical joint and the drive acts on a
        point.
    """
    tangential: bool = True
    v_eps: float = 0.1
    contact_stiffness_scale: float = 1.0
    gravity: tuple = (0.0, 0.0, -G0)
    front_axle_bogie_pitch: bool | None = None

    def __post_init__(self):
        # a bad value here would otherwise surface as nan forces mid-run
        for name in ("v_eps", "contact_stiffness_scale"):
            value = getattr(self, name)
            if not (isinstance(value, Real) and np.isfinite(value) and value > 0):
                raise InputError(f"must be a finite number > 0, got {value!r}",
                                 where=f"RealOptions.{name}")
        try:
            g = np.asarray(self.gravity, dtype=float)
        except (TypeError, ValueError):
            g = None
        if g is None or g.shape != (3,) or not np.all(np.isfinite(g)):
            raise InputError(f"must be 3 finite numbers [m/s^2], got {self.gravity!r}",
                             where="RealOptions.gravity")


def front_axle_pitch_joint(train, options) -> bool:
    """True if the front axle's left bogie sits on a pitch joint in this model.

    ``options.front_axle_bogie_pitch`` when it is a bool, else the train
    file's ``[front_axle] bogie_mount``.
    """
    if options.front_axle_bogie_pitch is not None:
        return bool(options.front_axle_bogie_pitch)
    return train.front_axle.bogie_mount == "pitch_joint"


@dataclass
class RealSystemHandles:
    """Named item numbers of a built real system."""
    mbs: object
    ground: int
    front_axle_body: int
    front_axle_node: int
    car_bodies: list
    car_nodes: list
    bogie_bodies: list            # car bogies, index 2 (car - 1) + side
    bogie_nodes: list
    front_bogie_bodies: list      # [left front bogie] with the pitch option, else []
    spin_nodes: list              # per wheel, wheel_table order
    contact_object: int
    contact: ContactArrays
    drive_object: int
    spherical_joints: list
    kingpin_joints: list
    car_com_local: list           # CM of each car in its axes [m]
    body_masses: dict = field(default_factory=dict)
    n_ode2_contact: int = 0
    hosts: list = field(default_factory=list)   # node of each host
    drive_state: dict = field(default_factory=dict)
    body_nodes: list = field(default_factory=list)   # every rigid-body node
    body_props: list = field(default_factory=list)   # (mass, CM in body axes, J about CM)
    drive_point: object = None    # t -> (s_z, r_CL, t_CL) of the drive's target
    body_states: list = field(default_factory=list)  # initial BodyState per body node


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


def _rigid(mbs, mass, com, J_com, state: BodyState, gravity, name, graphics=False):
    inertia = RigidBodyInertia(mass=mass, inertiaTensor=np.asarray(J_com, float),
                               com=np.asarray(com, float), inertiaTensorAtCOM=True)
    gfx = []
    if graphics:
        kind = "bogie" if "bogie" in name else ("front_axle" if name == "front_axle" else "car")
        center, size, color = _BODY_BOXES[kind]
        gfx = [exu.graphics.Brick(centerPoint=center, size=size, color=color)]
    body = mbs.CreateRigidBody(name=name, inertia=inertia, graphicsDataList=gfx,
                               referencePosition=np.asarray(state.position, float),
                               referenceRotationMatrix=np.asarray(state.rotation, float),
                               initialVelocity=np.asarray(state.velocity, float),
                               initialAngularVelocity=np.asarray(state.omega, float),
                               gravity=list(gravity),
                               nodeType=exu.NodeType.RotationEulerParameters, show=bool(graphics))
    return int(body), int(mbs.GetObject(body)["nodeNumber"])


def _track_graphics(track, step=0.5):
    """Centerline and rail polylines for the ground body (replay only)."""
    s = np.linspace(0.0, track.length, max(int(track.length / step), 4) + 1)
    if track.closed:
        s[-1] = 0.0
    lines = [exu.graphics.Lines(np.asarray(track.position(s)).tolist(), color=[0.5, 0.5, 0.5, 1.0])]
    for side in ("left", "right"):
        lines.append(exu.graphics.Lines(np.asarray(track.rail_axis(s, side)).tolist(),
                                        color=[0.1, 0.1, 0.1, 1.0]))
    return lines


def _spin_rate(c, y, n, R_w, v_c, omega_b):
    """Relative spin rate for rolling without slip: v_k . h = 0 (h = y x n)."""
    h = np.cross(y, n)
    r = -R_w * n
    return float((v_c + np.cross(omega_b, r)) @ h / R_w)


def build_real_system(mbs, track, train, init: InitialState, drive_s, options: RealOptions | None = None,
                      deviation=None, graphics=False):
    """Add the real system to ``mbs``; return its handles.

    Parameters
    ----------
    mbs : exudyn MainSystem
    track : Track
    train : Train
    init : InitialState
        Ideal configuration and velocities at the start.
    drive_s : callable or piecewise cubic
        ``drive_s(t) -> s_z`` [m], the prescribed centerline coordinate of
        the front axle (the ideal ride), called once per constraint
        evaluation (one scalar equation). An object with ``breaks`` (n,) [s]
        and ``coefs`` (4, n - 1) (scipy ``CubicSpline.x`` and ``.c`` layout)
        is evaluated in compiled code instead (:func:`~coaster_exudyn.contact.kernel.drive_point`).
    options : RealOptions
    deviation : callable, optional
        Rail deviation, see :func:`~coaster_exudyn.real.contact_model.rail_tables`.
    graphics : bool
        Add boxes for the bodies and the track's lines for Exudyn's viewer
        (replay); the model is otherwise the same.
    """
    options = options or RealOptions()
    g = options.gravity
    ground = int(mbs.CreateGround(show=bool(graphics),
                                  graphicsDataList=_track_graphics(track) if graphics else []))
    # with the pitch option the left front bogie is a body of its own on a
    # pitch joint; the right one stays rigid to the axle and holds its pitch
    pitch_fa = front_axle_pitch_joint(train, options)
    m_fa, c_fa, J_fa = front_axle_inertia(train, ("right",) if pitch_fa else ("left", "right"))
    fa_body, fa_node = _rigid(mbs, m_fa, c_fa, J_fa, init.front_axle, g, "front_axle", graphics)
    masses = {"front_axle": m_fa}
    body_nodes, body_props = [fa_node], [(m_fa, c_fa, J_fa)]
    body_states = [init.front_axle]
    fb_bodies, fb_nodes, fb_states = [], [], []
    if pitch_fa:
        st = init.front_axle
        arm = st.rotation @ np.asarray(train.front_axle.kingpins[0], float)
        acc = None
        if st.acceleration is not None and st.alpha is not None:
            acc = st.acceleration + np.cross(st.alpha, arm) + np.cross(st.omega, np.cross(st.omega, arm))
        bst = BodyState(st.position + arm, st.rotation.copy(), st.velocity + np.cross(st.omega, arm),
                        st.omega.copy(), acc, None if st.alpha is None else st.alpha.copy())
        m, c, J = train.bogie_body_inertia("left")
        bb, bn = _rigid(mbs, m, c, J, bst, g, "front_axle.bogie_left", graphics)
        fb_bodies.append(bb); fb_nodes.append(bn); fb_states.append(bst)
        masses["front_axle.bogie_left"] = m
        body_nodes.append(bn); body_props.append((m, c, J)); body_states.append(bst)
    car_bodies, car_nodes, bog_bodies, bog_nodes = [], [], [], []
    car = train.car
    for i in range(train.n_cars):
        b, n = _rigid(mbs, car.mass, car.com, car.inertia, init.cars[i], g, f"car{i + 1}", graphics)
        car_bodies.append(b); car_nodes.append(n)
        masses[f"car{i + 1}"] = car.mass
        body_nodes.append(n); body_props.append((car.mass, np.asarray(car.com, float), car.inertia))
        body_states.append(init.cars[i])
        for si, side in enumerate(("left", "right")):
            m, c, J = train.bogie_body_inertia(side)
            bb, bn = _rigid(mbs, m, c, J, init.bogies[i][si], g, f"car{i + 1}.bogie_{side}", graphics)
            bog_bodies.append(bb); bog_nodes.append(bn)
            masses[f"car{i + 1}.bogie_{side}"] = m
            body_nodes.append(bn); body_props.append((m, c, J))
            body_states.append(init.bogies[i][si])
    # spherical joints at the hitches (world positions from the ideal state)
    sph = []
    prev_body, prev_state, prev_hitch = fa_body, init.front_axle, train.front_axle.rear_hitch
    for i in range(train.n_cars):
        p_world = prev_state.position + prev_state.rotation @ np.asarray(prev_hitch, float)
        m0 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=prev_body, localPosition=list(map(float, prev_hitch))))
        st = init.cars[i]
        local = st.rotation.T @ (p_world - st.position)
        m1 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=car_bodies[i], localPosition=list(map(float, local))))
        sph.append(int(mbs.AddObject(eii.ObjectJointSpherical(markerNumbers=[m0, m1]))))
        prev_body, prev_state, prev_hitch = car_bodies[i], st, car.rear_hitch
    # kingpins: marker 0 on the bogie (its y axis), marker 1 on the car (its z axis)
    kp = []
    # car kingpins: roll locked, yaw and pitch free; front-axle pitch joints:
    # only the rotation about the bogie's y axis free
    kingpin_axes, pitch_axes = [1, 1, 1, 1, 0, 0], [1, 1, 1, 1, 0, 1]
    carriers = [(fa_body, train.front_axle.kingpins, fb_bodies, pitch_axes)] if pitch_fa else []
    carriers += [(car_bodies[i], car.kingpins, bog_bodies[2 * i:2 * i + 2], kingpin_axes)
                 for i in range(train.n_cars)]
    for carrier, kingpins, bogies, axes in carriers:
        for si, bb in enumerate(bogies):
            mb = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=bb, localPosition=[0.0, 0.0, 0.0]))
            mc = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=carrier,
                                                   localPosition=list(map(float, kingpins[si]))))
            kp.append(int(mbs.AddObject(eii.ObjectJointGeneric(
                markerNumbers=[mb, mc], constrainedAxes=axes))))
    # wheel rolling coordinates, initialized at rolling without slip
    wt = train.wheel_table()
    nw = len(wt)
    car_bogie_states = [init.bogies[i][si] for i in range(train.n_cars) for si in range(2)]
    bogie_pose = [(np.zeros(3), np.eye(3)) for _ in range(train.n_bogies)]
    if pitch_fa:
        # host 0: the front axle with its right bogie; host 1: the left bogie
        host_nodes = [fa_node] + fb_nodes + bog_nodes
        host_states = [init.front_axle] + fb_states + car_bogie_states
        host_of_bogie = np.array([1, 0] + list(range(2, 2 * train.n_cars + 2)), np.int64)
        bogie_pose[1] = (np.asarray(train.front_axle.kingpins[1], float), np.eye(3))
    else:
        # host 0: the front axle carrying both its bogies
        host_nodes = [fa_node] + bog_nodes
        host_states = [init.front_axle] + car_bogie_states
        host_of_bogie = np.array([0, 0] + list(range(1, 2 * train.n_cars + 1)), np.int64)
        for b in range(2):
            bogie_pose[b] = (np.asarray(train.front_axle.kingpins[b], float), np.eye(3))
    spin_nodes = []
    n_host_coords = 7 * len(host_nodes)
    spin_index = np.arange(nw, dtype=np.int64) + n_host_coords
    R_R = float(track.rail_radius)
    for w in range(nw):
        b = int(wt.bogie[w])
        hs = host_states[host_of_bogie[b]]
        pos, rot = bogie_pose[b]
        Rb = hs.rotation @ rot
        ob = hs.position + hs.rotation @ pos
        c = ob + Rb @ wt.center[w]
        y = Rb @ wt.axis[w]
        # nominal normal: from the rail point line towards the wheel centre
        rel = Rb @ (wt.center[w] - wt.rail_point[w])
        n = rel - (rel @ Rb[:, 0]) * Rb[:, 0]
        n /= np.linalg.norm(n)
        v_c = hs.velocity + np.cross(hs.omega, c - hs.position)
        rate = _spin_rate(c, y, n, wt.radius[w], v_c, hs.omega)
        spin_nodes.append(int(mbs.AddNode(eii.NodeGenericODE2(
            referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[rate],
            numberOfODE2Coordinates=1))))
    contact = build_contact_arrays(
        track, train, host_of_bogie=host_of_bogie, bogie_pose_in_host=bogie_pose,
        host_offsets=np.arange(len(host_nodes), dtype=np.int64) * 7, spin_index=spin_index,
        s_b0=init.s_rail, tangential=options.tangential, v_eps=options.v_eps, deviation=deviation)
    if options.contact_stiffness_scale != 1.0:
        # k and c grow; the absorbers' overlap delta_0 shrinks so that their
        # preload force k delta_0 stays that of the train model
        scale = options.contact_stiffness_scale
        contact.wf[:, K.WF_K] *= scale
        contact.wf[:, K.WF_C] *= scale
        absorber = contact.wi[:, K.WI_TYPE] != RUNNING
        contact.wf[absorber, K.WF_N_OR_D0] /= scale
    qref = np.concatenate([np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), float)
                           for n in host_nodes] + [np.zeros(nw)])
    contact.qref = qref
    n_coords = len(qref)
    M = np.zeros((n_coords, n_coords))
    M[spin_index, spin_index] = wt.polar_inertia

    def contact_force(mbs_, t, item, q, q_t):
        return contact.forces(q, q_t)

    def contact_jac(mbs_, t, item, q, q_t, f_q, f_qt):
        return contact.jacobian(q, q_t, f_q, f_qt)

    obj = int(mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=host_nodes + spin_nodes, massMatrix=M,
        forceUserFunction=contact_force, jacobianUserFunction=contact_jac)))
    # the drive on the front axle
    gnode = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mg = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=gnode))
    mf = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=fa_node))
    drive_state = {"frozen_s": None}
    # fast path: a piecewise-cubic s_z(t) (``breaks``, ``coefs``) and the
    # centerline evaluated in compiled code, one call per constraint evaluation
    fast = hasattr(drive_s, "breaks") and hasattr(drive_s, "coefs")
    if fast:
        cl, cl_h = centerline_table(track)
        breaks = np.ascontiguousarray(drive_s.breaks, float)
        coefs = np.ascontiguousarray(drive_s.coefs, float)
        L, closed = float(track.length), bool(track.closed)

        def _point(t):
            fs = drive_state["frozen_s"]
            return K.drive_point(float(t), breaks, coefs, -1e301 if fs is None else float(fs),
                                 cl, cl_h, L, closed)
    else:
        def _point(t):
            fs = drive_state["frozen_s"]
            s = float(fs if fs is not None else drive_s(t))
            return s, np.asarray(track.position(s), float), np.asarray(track.position(s, der=1), float)

    def _target(t):
        _, r, tt = _point(t)
        return r, tt

    def drive_constraint(mbs_, t, item, q, q_t, velocityLevel):
        r, tt = _target(t)
        # MarkerNodeCoordinates hands the constraint the node's *total*
        # coordinates (measured: unlike GenericODE2, which gets displacements)
        return [float(tt[0] * (q[0] - r[0]) + tt[1] * (q[1] - r[1]) + tt[2] * (q[2] - r[2]))]

    def drive_jac(mbs_, t, item, q, q_t, velocityLevel):
        _, tt = _target(t)
        J = np.zeros((1, len(q)))
        J[0, :3] = tt
        return J

    drive = int(mbs.AddObject(eii.ObjectConnectorCoordinateVector(
        markerNumbers=[mg, mf], scalingMarker0=np.zeros((1, 1)),
        constraintUserFunction=drive_constraint, jacobianUserFunction=drive_jac)))
    return RealSystemHandles(
        mbs=mbs, ground=ground, front_axle_body=fa_body, front_axle_node=fa_node,
        car_bodies=car_bodies, car_nodes=car_nodes, bogie_bodies=bog_bodies, bogie_nodes=bog_nodes,
        front_bogie_bodies=fb_bodies,
        spin_nodes=spin_nodes, contact_object=obj, contact=contact, drive_object=drive,
        spherical_joints=sph, kingpin_joints=kp,
        car_com_local=[np.asarray(car.com, float)] * train.n_cars, body_masses=masses,
        n_ode2_contact=n_coords, hosts=host_nodes, drive_state=drive_state, drive_point=_point,
        body_nodes=body_nodes, body_props=body_props, body_states=body_states)

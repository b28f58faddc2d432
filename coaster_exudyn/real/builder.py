"""The real system of the paper (section 2.2) as an Exudyn model.

:func:`build_real_system` takes an Exudyn ``mbs``, the track, the train and
an initial state from the ideal system, and returns :class:`RealSystemHandles`
with every node, object, marker and sensor number by name. It adds, in this
order, one part per module:

- the rigid bodies (:func:`~coaster_exudyn.real.bodies.add_bodies`): the
  front axle (zero-car) with its left bogie on a pitch joint and its right
  bogie rigid to it (the train file's ``[front_axle] bogie_mount =
  "pitch_joint"``, the default), or, with ``bogie_mount = "rigid"`` or
  ``RealOptions(front_axle_bogie_pitch=False)``, with both bogies rigid to it
  as in the paper; the cars and the car bogies;
- the joints (:mod:`coaster_exudyn.real.joints`): spherical hitches and
  kingpins;
- the wheels and their contact (:func:`add_wheels_and_contact`, here): one
  rolling coordinate per wheel (``NodeGenericODE2`` with one coordinate) and
  all wheel-rail contacts in one ``ObjectGenericODE2`` whose force and
  Jacobian user functions are single compiled calls
  (:mod:`coaster_exudyn.contact.kernel`);
- the drive (:class:`~coaster_exudyn.real.drive.Drive`): one scalar
  constraint on the front axle node along the centerline tangent; whether it
  is frozen (settling, linearization) is the drive object's state.

All rigid bodies use Euler parameters (no singularity in loops).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from numbers import Real

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from .. import G0
from ..errors import InputError
from ..contact import kernel as contact_kernel
from ..contact.normal import RUNNING
from .bodies import Bodies, BodyState, InitialState, add_bodies, front_axle_inertia
from .contact_model import ContactArrays, build_contact_arrays
from .drive import Drive
from .joints import add_hitches, add_kingpins

__all__ = ["BodyState", "InitialState", "RealOptions", "RealSystemHandles", "build_real_system",
           "add_wheels_and_contact", "spin_mass_matrix", "front_axle_inertia", "front_axle_pitch_joint"]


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
    """Named item numbers of a built real system.

    ``body_nodes``, ``body_props`` (mass, CM in body axes, J about CM),
    ``body_states`` (initial :class:`BodyState`) and ``gravity_loads`` are
    per rigid body (:class:`~coaster_exudyn.real.bodies.Bodies` order);
    ``gravity`` [m/s^2] is the gravity those loads apply (``RealOptions.gravity``).
    """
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
    body_nodes: list = field(default_factory=list)   # every rigid-body node
    body_props: list = field(default_factory=list)   # (mass, CM in body axes, J about CM)
    body_states: list = field(default_factory=list)  # initial BodyState per body node
    gravity_loads: list = field(default_factory=list)  # load number per body node (None: no load)
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -G0]))
    drive: Drive | None = None    # the drive and its frozen/released state

    def drive_point(self, t):
        """(s_z, r_CL, t_CL) of the drive's target at time t (:meth:`Drive.point`)."""
        return self.drive.point(t)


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


def spin_mass_matrix(n_coords, spin_index, polar_inertia):
    """The contact object's mass matrix: the wheels' polar inertias [kg m^2]
    on the diagonal at their rolling coordinates, zero elsewhere (the hosts'
    inertia is their own bodies'), as a sparse Exudyn ``MatrixContainer``.

    Sparse because Exudyn recomputes the system mass matrix in every Newton
    residual (rigid bodies with Euler parameters have no constant mass
    matrix) and scans a dense object matrix entry by entry: with 104
    coordinates (3 cars) that scan was 17-25 % of the solver's time
    (Exudyn's solver timers), and a solver-only creep run (default train,
    0.4-0.5 s from s = 150 m of the demo lap) took 0.67-0.78 of the dense
    version's CPU time (two runs, variants interleaved, best of 3 and of 5).
    The triplets are in the order
    the dense scan produced them (row major), so the mass matrix, and the
    results, are bitwise the same.
    """
    rows = np.asarray(spin_index, np.int64)
    values = np.asarray(polar_inertia, float)
    keep = values != 0.0          # as the dense scan: no zero entries
    order = np.argsort(rows[keep], kind="stable")
    rows, values = rows[keep][order], values[keep][order]
    triplets = np.column_stack([rows, rows, values])
    M = exu.MatrixContainer()
    M.SetWithSparseMatrix(triplets, numberOfRows=int(n_coords), numberOfColumns=int(n_coords),
                          useDenseMatrix=False)
    return M


def add_wheels_and_contact(mbs, track, train, init: InitialState, bodies: Bodies, options: RealOptions,
                           deviation=None):
    """Wheel rolling coordinates and the one contact object of all wheels.

    The rolling coordinates start at rolling without slip; the contact
    object's nodes are the hosts (the front axle, its separate left bogie
    with the pitch joint, the car bogies) and the rolling coordinates.

    Returns
    -------
    spin_nodes : list of int
    contact_object : int
    contact : ContactArrays
    host_nodes : list of int
    n_coords : int
        Coordinates of the contact object.
    """
    pitch_fa = bool(bodies.front_bogie_bodies)
    fa_node, fb_nodes, bog_nodes = bodies.front_axle_node, bodies.front_bogie_nodes, bodies.bogie_nodes
    fb_states = bodies.front_bogie_states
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
        contact.wheel_params[:, contact_kernel.WHEEL_STIFFNESS] *= scale
        contact.wheel_params[:, contact_kernel.WHEEL_DAMPING] *= scale
        absorber = contact.wheel_links[:, contact_kernel.WHEEL_LINK_TYPE] != RUNNING
        contact.wheel_params[absorber, contact_kernel.WHEEL_PRELOAD] /= scale
    qref = np.concatenate([np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), float)
                           for n in host_nodes] + [np.zeros(nw)])
    contact.qref = qref
    n_coords = len(qref)
    M = spin_mass_matrix(n_coords, spin_index, wt.polar_inertia)

    def contact_force(mbs_, t, item, q, q_t):
        # a list back: pybind11 converts it to the C++ vector element by
        # element, and from a numpy array every element would first become a
        # numpy scalar (solver-only run with the list: 0.85 of the CPU time)
        return contact.forces(q, q_t).tolist()

    def contact_jac(mbs_, t, item, q, q_t, f_q, f_qt):
        return contact.jacobian(q, q_t, f_q, f_qt)

    obj = int(mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=host_nodes + spin_nodes, massMatrix=M,
        forceUserFunction=contact_force, jacobianUserFunction=contact_jac)))
    return spin_nodes, obj, contact, host_nodes, n_coords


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
        the front axle (the ideal ride), see :class:`~coaster_exudyn.real.drive.Drive`
        (a piecewise cubic is evaluated in compiled code).
    options : RealOptions
    deviation : callable, optional
        Rail deviation, see :func:`~coaster_exudyn.real.contact_model.rail_tables`.
    graphics : bool
        Add boxes for the bodies and the track's lines for Exudyn's viewer
        (replay); the model is otherwise the same.
    """
    options = options or RealOptions()
    ground = int(mbs.CreateGround(show=bool(graphics),
                                  graphicsDataList=_track_graphics(track) if graphics else []))
    bodies = add_bodies(mbs, train, init, options.gravity, front_axle_pitch_joint(train, options), graphics)
    sph = add_hitches(mbs, train, init, bodies)
    kp = add_kingpins(mbs, train, bodies)
    spin_nodes, obj, contact, host_nodes, n_coords = add_wheels_and_contact(
        mbs, track, train, init, bodies, options, deviation)
    drive = Drive(track, drive_s)
    drive.add_to(mbs, bodies.front_axle_node)
    return RealSystemHandles(
        mbs=mbs, ground=ground, front_axle_body=bodies.front_axle_body,
        front_axle_node=bodies.front_axle_node,
        car_bodies=bodies.car_bodies, car_nodes=bodies.car_nodes, bogie_bodies=bodies.bogie_bodies,
        bogie_nodes=bodies.bogie_nodes, front_bogie_bodies=bodies.front_bogie_bodies,
        spin_nodes=spin_nodes, contact_object=obj, contact=contact, drive_object=drive.object,
        spherical_joints=sph, kingpin_joints=kp,
        car_com_local=[np.asarray(train.car.com, float)] * train.n_cars, body_masses=bodies.masses,
        n_ode2_contact=n_coords, hosts=host_nodes, body_nodes=bodies.nodes, body_props=bodies.props,
        body_states=bodies.states, gravity_loads=bodies.gravity_loads,
        gravity=np.asarray(options.gravity, float).copy(), drive=drive)

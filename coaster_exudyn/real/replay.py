"""Replay a saved real-system run: the rebuilt model, the train's poses, the viewer.

A result directory (:meth:`RideResult.save`) holds ``metadata.json``,
``arrays.npz`` and the Exudyn coordinate file ``solution.txt`` written during
the run. The solution file stores the ODE2 coordinates of the model as built
(displacements from the nodes' reference coordinates, one row per output
time), so the replay rebuilds the same model (track and train files, start
station and modelling options from the metadata), checks that its
coordinate count matches the file's, and then either

- maps the coordinates to the poses of the front axle, cars, bogies and
  wheels (:func:`train_poses`, used by the headless animation of
  :mod:`coaster_exudyn.plotting.animation`), or
- opens Exudyn's ``SolutionViewer`` on a camera that follows one body of the
  train, with the wheels drawn in the colour of their normal force
  (:func:`replay`; :func:`configure_viewer` sets the view without a window).

Node coordinates: each rigid body of the model has one
``NodeRigidBodyEP`` node with 7 coordinates, the origin of the body frame
and the 4 Euler parameters; total = reference + displacement. The bogies of
the front axle that are rigid to it are drawn from the front axle's node and
their pose in it (the contact tables' host layout), the other bogies from
their own nodes, so every bogie and wheel is placed exactly where the
contact kernel placed it during the run.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from ..contact import kernel as contact_kernel
from ..errors import InputError
from .builder import RealOptions

VIEWER_ZOOM = 4.0
"""Exudyn's zoom of the replay viewer at its start: with 4 the followed car
and its neighbours fill a 16:9 window (checked on raytraced images of the
default train)."""

FORCE_COLORMAP = "turbo"
"""Matplotlib colour map of the wheels' normal force (dark blue at 0, dark
red at the run's largest wheel load), in the viewer and the animation."""


@dataclass(eq=False)
class SavedRun:
    """A saved run with its rebuilt Exudyn model.

    Attributes
    ----------
    directory : Path
    SC, mbs : Exudyn SystemContainer and MainSystem (assembled)
    handles : RealSystemHandles
    solution : dict
        ``exudyn.utilities.LoadSolutionFile`` output: ``data`` (rows, 1 +
        columns) with the time [s] in column 0, then the ODE2 coordinates.
    track, train : Track, Train
    metadata : dict
    """
    directory: Path
    SC: object
    mbs: object
    handles: object
    solution: dict
    track: object
    train: object
    metadata: dict

    def result(self):
        """The run's RideResult (arrays.npz); InputError naming the file if missing."""
        from .results import RideResult
        path = self.directory / "arrays.npz"
        if not path.is_file():
            raise InputError("missing; the wheel forces and speeds come from the run's arrays",
                             source=path)
        return RideResult.load(self.directory)

    @property
    def n_ode2(self) -> int:
        return int(self.solution["columnsExported"][0])

    @property
    def times(self) -> np.ndarray:
        """(rows,) [s] output times of the solution file, from the run's start."""
        return np.asarray(self.solution["data"][:, 0], float)

    def coordinates(self, rows=None) -> np.ndarray:
        """(len(rows), n_ode2) ODE2 displacement coordinates of solution rows."""
        data = self.solution["data"]
        rows = np.arange(len(data)) if rows is None else np.asarray(rows, int)
        return np.asarray(data[rows, 1:1 + self.n_ode2], float)


def load_saved_run(result_dir, graphics=True) -> SavedRun:
    """Rebuild the model of a saved run and load its solution file.

    Parameters
    ----------
    result_dir : path
        Directory written by ``simulate(..., out_dir=...)``.
    graphics : bool
        Build the model with Exudyn graphics (boxes and track lines) for the
        viewer; the headless animation does not need them.

    Raises
    ------
    InputError
        Missing files, or a solution file whose coordinates do not match
        the rebuilt model (naming both counts).
    """
    from ..tracks import Track
    from ..train import Train
    from .run import RealRun

    d = Path(result_dir)
    meta_path, sol_path = d / "metadata.json", d / "solution.txt"
    for p in (meta_path, sol_path):
        if not p.is_file():
            raise InputError("missing; needs a run saved by simulate(out_dir=...)",
                             source=p)
    meta = json.loads(meta_path.read_text())
    for key in ("track_source", "train_source", "s_start", "options"):
        if not meta.get(key) and key != "s_start":
            raise InputError(f"metadata has no {key!r}: saved by an older version?",
                             source=meta_path, where=key)
    track = Track.from_file(meta["track_source"])
    train = Train.from_file(meta["train_source"])
    options = RealOptions(**{k: (tuple(v) if k == "gravity" else v)
                             for k, v in meta["options"].items()})
    s0 = float(meta["s_start"])
    # the run's build phase at the start station, at rest (the solution file
    # supplies every later state)
    run = RealRun.at_station(track, train, s0, 0.0, options=options, graphics=graphics).build()
    SC, mbs, handles = run.SC, run.mbs, run.handles
    from exudyn.utilities import LoadSolutionFile
    try:
        sol = LoadSolutionFile(str(sol_path), verbose=False)
    except (ValueError, OSError) as exc:
        raise InputError(f"not an Exudyn solution file: {exc}", source=sol_path) from None
    n_model = len(mbs.systemData.GetODE2Coordinates())
    n_file = int(sol["columnsExported"][0])
    if n_file != n_model:
        raise InputError(f"solution has {n_file} ODE2 coordinates, the rebuilt model {n_model}",
                         source=sol_path)
    if np.ndim(sol["data"]) != 2 or len(sol["data"]) < 1:
        raise InputError("solution file has no rows", source=sol_path)
    return SavedRun(directory=d, SC=SC, mbs=mbs, handles=handles, solution=sol, track=track,
                    train=train, metadata=meta)


def rebuild(result_dir):
    """Rebuild the model of a saved run with graphics.

    Returns
    -------
    SC, mbs, handles, solution
        Exudyn system container and main system (assembled), the
        RealSystemHandles and the loaded solution dictionary
        (``exudyn.utilities.LoadSolutionFile``).

    Raises
    ------
    InputError
        See :func:`load_saved_run`.
    """
    run = load_saved_run(result_dir, graphics=True)
    return run.SC, run.mbs, run.handles, run.solution


# ---------------------------------------------------------------- train poses
def rotation_from_euler_parameters(ep) -> np.ndarray:
    """Rotation matrices (body to world) from Euler parameters.

    Parameters
    ----------
    ep : (..., 4) array
        Euler parameters (e0, e1, e2, e3), e0 the scalar part; normalized
        here (the integrator keeps their norm only to its tolerance).

    Returns
    -------
    (..., 3, 3) array

    References
    ----------
    Shabana, "Dynamics of Multibody Systems", 3rd ed., 2005, eq. (2.77)
    (the Euler-parameter form of the rotation matrix).
    """
    e = np.asarray(ep, float)
    e = e / np.linalg.norm(e, axis=-1, keepdims=True)
    e0, e1, e2, e3 = np.moveaxis(e, -1, 0)
    R = np.empty(e.shape[:-1] + (3, 3))
    R[..., 0, 0] = e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3
    R[..., 0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    R[..., 0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    R[..., 1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    R[..., 1, 1] = e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3
    R[..., 1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    R[..., 2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    R[..., 2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    R[..., 2, 2] = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3
    return R


@dataclass(eq=False)
class TrainPoses:
    """Poses of the train's parts at a set of frames, world frame.

    Positions [m] are the body-frame origins (front axle: its frame origin;
    car: its central point p_c; bogie: its kingpin), rotations map body to
    world axes (columns x forward, y left, z up).

    Attributes
    ----------
    front_axle_position : (nf, 3)
    front_axle_rotation : (nf, 3, 3)
    car_position : (nf, n_cars, 3)
    car_rotation : (nf, n_cars, 3, 3)
    bogie_position : (nf, n_bogies, 3), bogie ``2 car + side`` (car 0 =
        front axle, side 0 left), the order of ``Train.wheel_table``
    bogie_rotation : (nf, n_bogies, 3, 3)
    wheel_center : (nf, n_wheels, 3)
    wheel_axis : (nf, n_wheels, 3) unit wheel axes
    wheel_radius : (n_wheels,) [m]
    wheel_type : (n_wheels,) int type codes (0 running, 1 side, 2 upstop)
    wheel_bogie : (n_wheels,) int
    """
    front_axle_position: np.ndarray
    front_axle_rotation: np.ndarray
    car_position: np.ndarray
    car_rotation: np.ndarray
    bogie_position: np.ndarray
    bogie_rotation: np.ndarray
    wheel_center: np.ndarray
    wheel_axis: np.ndarray
    wheel_radius: np.ndarray
    wheel_type: np.ndarray
    wheel_bogie: np.ndarray

    @property
    def n_frames(self) -> int:
        return int(self.front_axle_position.shape[0])

    def body(self, name):
        """(position (nf, 3), rotation (nf, 3, 3)) of "front_axle" or "car<k>"."""
        if name == "front_axle":
            return self.front_axle_position, self.front_axle_rotation
        c = int(name[3:]) - 1
        return self.car_position[:, c], self.car_rotation[:, c]


def _node_poses(mbs, nodes, q):
    """(nf, n, 3) positions and (nf, n, 3, 3) rotations of Euler-parameter nodes."""
    q = np.atleast_2d(np.asarray(q, float))
    pos = np.empty((len(q), len(nodes), 3))
    ep = np.empty((len(q), len(nodes), 4))
    for j, n in enumerate(nodes):
        ref = np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), float)
        i0 = int(mbs.GetNodeODE2Index(n))
        total = ref[None, :] + q[:, i0:i0 + 7]
        pos[:, j] = total[:, :3]
        ep[:, j] = total[:, 3:7]
    return pos, rotation_from_euler_parameters(ep)


def train_poses(mbs, handles, q) -> TrainPoses:
    """Poses of the front axle, cars, bogies and wheels for ODE2 coordinates.

    Parameters
    ----------
    mbs : exudyn MainSystem
        The model of the run (:func:`load_saved_run`).
    handles : RealSystemHandles
    q : (nf, n_ode2) or (n_ode2,) array
        ODE2 displacement coordinates, as in the solution file.
    """
    fa_p, fa_R = _node_poses(mbs, [handles.front_axle_node], q)
    car_p, car_R = _node_poses(mbs, handles.car_nodes, q)
    host_p, host_R = _node_poses(mbs, handles.hosts, q)
    c = handles.contact
    nb = c.bogie_links.shape[0]
    host = c.bogie_links[:, contact_kernel.BOGIE_LINK_HOST]
    pos_in_host = c.bogie_params[:, contact_kernel.BOGIE_POS:contact_kernel.BOGIE_POS + 3]
    rot_in_host = c.bogie_params[:, contact_kernel.BOGIE_ROT:contact_kernel.BOGIE_ROT + 9].reshape(nb, 3, 3)
    Rh, ph = host_R[:, host], host_p[:, host]
    bog_R = Rh @ rot_in_host[None]
    bog_p = ph + np.einsum("fbij,bj->fbi", Rh, pos_in_host)
    wb = c.wheel_links[:, contact_kernel.WHEEL_LINK_BOGIE]
    center = c.wheel_params[:, contact_kernel.WHEEL_CENTER:contact_kernel.WHEEL_CENTER + 3]
    axis = c.wheel_params[:, contact_kernel.WHEEL_AXIS:contact_kernel.WHEEL_AXIS + 3]
    w_center = bog_p[:, wb] + np.einsum("fwij,wj->fwi", bog_R[:, wb], center)
    w_axis = np.einsum("fwij,wj->fwi", bog_R[:, wb], axis)
    w_axis /= np.linalg.norm(w_axis, axis=-1, keepdims=True)
    return TrainPoses(front_axle_position=fa_p[:, 0], front_axle_rotation=fa_R[:, 0],
                      car_position=car_p, car_rotation=car_R, bogie_position=bog_p,
                      bogie_rotation=bog_R, wheel_center=w_center, wheel_axis=w_axis,
                      wheel_radius=c.wheel_params[:, contact_kernel.WHEEL_RADIUS].copy(), wheel_type=c.wheel_links[:, contact_kernel.WHEEL_LINK_TYPE].copy(),
                      wheel_bogie=wb.copy())


def body_names(n_cars) -> list:
    """Names of the bodies a camera can follow: front_axle, car1 .. car<n>."""
    return ["front_axle"] + [f"car{i + 1}" for i in range(n_cars)]


def check_follow(follow, n_cars, option="follow") -> str:
    """``follow`` if it names a body of the train, else InputError naming ``option``."""
    names = body_names(n_cars)
    if follow not in names:
        raise InputError(f"unknown body {follow!r}; the train has {', '.join(names)}",
                         where=option)
    return follow


def normal_force_scale(normal_force) -> float:
    """Upper end of a normal-force colour scale [N]: the largest wheel load
    of the run, rounded up to a whole kN (at least 1 kN)."""
    f = np.asarray(normal_force, float)
    fmax = float(np.nanmax(f)) if f.size else 0.0
    return max(1.0, float(np.ceil(fmax / 1e3))) * 1e3


def wheel_forces_at(times_run, normal_force, t) -> np.ndarray:
    """(len(t), n_wheels) normal forces [N] at times ``t``, linear in time
    between the result's output times ``times_run``."""
    tr = np.asarray(times_run, float)
    fn = np.asarray(normal_force, float)
    t = np.atleast_1d(np.asarray(t, float))
    return np.stack([np.interp(t, tr, fn[:, w]) for w in range(fn.shape[1])], axis=1)


# ---------------------------------------------------------------- the viewer
def configure_viewer(run: SavedRun, follow="car1", zoom=VIEWER_ZOOM, camera="chase",
                     wheel_forces=True) -> dict:
    """Set Exudyn's visualization settings for a replay that follows the train.

    Adds a marker at the followed body's centre of mass and points
    ``view0.camera.trackMarker`` at it, so the scene's centre moves with the
    body; ``camera="chase"`` also turns the view with the body
    (``trackMarkerOrientation``), so the train stays in the picture through
    turns and inversions, ``"world"`` keeps the world's directions. The view
    starts on the body (no fit to the whole track) at Exudyn's zoom
    ``zoom`` (:data:`VIEWER_ZOOM`), seen from behind, left and above. With
    ``wheel_forces`` a ground object draws every wheel as a cylinder
    coloured by its normal force at the viewer's current time
    (:data:`FORCE_COLORMAP`, 0 to the run's largest wheel load; a graphics
    user function, which Exudyn calls on every redraw).

    Call before ``mbs.SolutionViewer``; no window is opened here.

    Returns
    -------
    dict
        The settings applied (marker number, zoom, model rotation, the
        followed point at the first frame, the wheels' ground object and
        their colour scale's top [N]) for reports and tests.
    """
    check_follow(follow, run.train.n_cars)
    if camera not in ("chase", "world"):
        raise InputError(f"unknown camera {camera!r}; use 'chase' or 'world'", where="camera")
    if not (np.isfinite(zoom) and zoom > 0):
        raise InputError(f"must be a number > 0, got {zoom!r}", where="zoom")
    mbs, h, SC = run.mbs, run.handles, run.SC
    if follow == "front_axle":
        body, node, local = h.front_axle_body, h.front_axle_node, np.zeros(3)
    else:
        c = int(follow[3:]) - 1
        body, node, local = h.car_bodies[c], h.car_nodes[c], np.asarray(h.car_com_local[c], float)
    marker = int(mbs.AddMarker(eii.MarkerBodyRigid(
        bodyNumber=body, localPosition=[float(x) for x in local])))
    q0 = run.coordinates([0])
    p0, R0 = _node_poses(mbs, [node], q0)
    center0 = p0[0, 0] + R0[0, 0] @ local
    # view from behind, left and above: the view axes (right, up, towards the
    # viewer) as columns in the followed body's axes (chase) or world axes
    back = np.array([-0.8, 0.45, 0.4])
    back /= np.linalg.norm(back)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    view_in_frame = np.column_stack([right, up, back])
    if camera == "chase":
        rotation = view_in_frame
    else:
        heading = R0[0, 0] @ np.array([1.0, 0.0, 0.0])
        yaw = np.arctan2(heading[1], heading[0])
        cz, sz = np.cos(yaw), np.sin(yaw)
        Rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
        rotation = Rz @ view_in_frame
    vs = SC.visualizationSettings
    vs.general.autoFitScene = False
    cam = vs.view0.camera
    cam.trackMarker = marker
    cam.trackMarkerMbsNumber = 0
    cam.trackMarkerPosition = [1.0, 1.0, 1.0]
    cam.trackMarkerOrientation = [1.0, 1.0, 1.0] if camera == "chase" else [0.0, 0.0, 0.0]
    adv = vs.openGL.advanced
    # the model rotation's columns are the view axes (right, up, towards the
    # viewer) in world axes; with a tracked marker the centre point is an
    # offset from the marker (both checked on raytraced images)
    adv.initialModelRotation = rotation.tolist()
    adv.initialCenterPoint = [0.0, 0.0, 0.0]
    adv.initialZoom = float(zoom)
    # the track's extent sets the near/far planes: the rails stay visible
    extent = np.ptp(np.asarray(run.track.position(run.track.stations(5.0)), float), axis=0)
    adv.initialMaxSceneSize = float(max(np.linalg.norm(extent), 10.0))
    vs.general.graphicsUpdateInterval = 0.02
    vs.openGL.lineWidth = 2.0
    applied = dict(marker=marker, follow=follow, camera=camera, zoom=float(zoom),
                   model_rotation=rotation, center_point=center0, wheel_object=None,
                   force_scale=None)
    if wheel_forces:
        result = run.result()
        applied["wheel_object"], applied["force_scale"] = _add_wheel_graphics(run, result)
    return applied


def _add_wheel_graphics(run, result) -> float:
    """A ground object that draws the wheels coloured by normal force;
    returns its object number and the colour scale's top [N]."""
    from matplotlib import colormaps

    mbs, h = run.mbs, run.handles
    fn = result.wheel_normal_force
    scale = normal_force_scale(fn)
    cmap = colormaps[FORCE_COLORMAP]
    widths = _wheel_widths(run.train, h.contact.wheel_links[:, contact_kernel.WHEEL_LINK_TYPE])
    t_run = np.asarray(result.t, float)
    vis = exu.ConfigurationType.Visualization

    def draw(mbs_, item):
        q = np.asarray(mbs_.systemData.GetODE2Coordinates(configuration=vis), float)
        t = float(mbs_.systemData.GetTime(vis))
        poses = train_poses(mbs_, h, q[None])
        f = wheel_forces_at(t_run, fn, t)[0]
        gfx = []
        for w in range(len(f)):
            a = poses.wheel_axis[0, w] * widths[w]
            p = poses.wheel_center[0, w] - 0.5 * a
            color = [float(x) for x in cmap(min(max(f[w] / scale, 0.0), 1.0))]
            gfx.append(exu.graphics.Cylinder(pAxis=p.tolist(), vAxis=a.tolist(),
                                             radius=float(poses.wheel_radius[w]), color=color,
                                             nTiles=12))
        return gfx

    obj = int(mbs.AddObject(eii.ObjectGround(
        visualization=eii.VObjectGround(graphicsDataUserFunction=draw))))
    mbs.Assemble()
    return obj, scale


def _wheel_widths(train, type_codes) -> np.ndarray:
    """Tread width [m] per wheel from the train's wheel types."""
    by_code = {wt.code: wt.width for wt in train.wheel_types.values()}
    return np.array([by_code[int(c)] for c in type_codes], float)


def replay(result_dir, follow="car1", zoom=VIEWER_ZOOM, camera="chase", wheel_forces=True) -> None:
    """Open Exudyn's solution viewer on a saved run, following ``follow``
    (needs a display); see :func:`configure_viewer` for the options."""
    run = load_saved_run(result_dir, graphics=True)
    configure_viewer(run, follow=follow, zoom=zoom, camera=camera, wheel_forces=wheel_forces)
    run.mbs.SolutionViewer(run.solution)

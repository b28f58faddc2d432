"""Headless animation of a saved real-system run (MP4 or GIF, no window).

Each frame is a matplotlib 3D view (Agg canvas, no display) of the train in
its simulated pose at one output time of the run's Exudyn solution file:
front axle, cars and bogies as boxes, every wheel as a disc coloured by its
normal force (colour bar in kN), the rails and ties of the track near the
train, and a label with time, speed, station and track element. The camera
follows one body of the train (``follow``) from behind, left and above; its
heading is taken from the body's lateral axis, which stays horizontal
through vertical loops, and smoothed over about half a second so that the
picture does not shake with the car's vibration.

Poses come from :func:`coaster_exudyn.real.replay.train_poses` (the rebuilt
model's node reference coordinates plus the stored displacements, Euler
parameters to rotation matrices); normal forces from the run's
``arrays.npz``. Frames are encoded with imageio: MP4 (H.264) through the
ffmpeg binary that the ``imageio-ffmpeg`` package ships, GIF through
Pillow.

The shapes drawn are pictures, not the bodies' inertia: boxes sized from the
train file's hitches, kingpins and wheelbases.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass
from numbers import Integral, Real
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from ..errors import InputError
from ..real.replay import FORCE_COLORMAP

FORMATS = (".mp4", ".gif")
"""Output formats, chosen by the file suffix."""

VIEW_HALF_WIDTH = 4.5
"""Half edge of the cube of world space shown around the followed body [m]:
the followed car and its neighbours of the default train (2.6 m pitch)."""

CAMERA_ELEVATION = 22.0
"""Camera elevation above the horizontal [deg]."""

CAMERA_BEHIND = 40.0
"""Camera azimuth from straight behind towards the train's left [deg]."""

CAMERA_SMOOTHING = 0.5
"""Length of the moving average on the camera azimuth [s]."""

WHEEL_DRAW_SCALE = 2.0
"""Drawn wheel radius over the true one [-]: at true size a side or upstop
wheel is a few pixels of a 960 x 540 frame, too small to read its colour
(its normal force); the discs keep their centres and axes."""

RAIL_AHEAD, RAIL_BEHIND = 12.0, 22.0
"""Track drawn ahead of the front axle and behind it [m]."""

TIE_STEP = 1.0
"""Spacing of the drawn ties (cross lines between the rails) [m]."""



@dataclass
class AnimationStats:
    """What :func:`render_animation` did: frame count, size and timing."""
    path: Path
    n_frames: int
    size: tuple
    render_s_per_frame: float
    total_s: float


def _check_options(out_path, frames, fps, size):
    out = Path(out_path)
    if out.suffix.lower() not in FORMATS:
        raise InputError(f"unknown video format {out.suffix!r}; use {' or '.join(FORMATS)}",
                         source=out, where="out")
    if frames is not None and (isinstance(frames, bool) or not isinstance(frames, Integral)
                               or frames < 1):
        raise InputError(f"must be a whole number >= 1, got {frames!r}", where="frames")
    if isinstance(fps, bool) or not isinstance(fps, Real) or not (np.isfinite(fps) and fps > 0):
        raise InputError(f"must be a number > 0 [1/s], got {fps!r}", where="fps")
    try:
        w, h = (int(x) for x in size)
    except (TypeError, ValueError):
        raise InputError(f"must be (width, height) in pixels, got {size!r}", where="size") from None
    if w < 64 or h < 64 or w % 2 or h % 2:
        raise InputError(f"width and height must be even and >= 64 pixels, got {size!r}",
                         where="size")
    return out, (w, h)


def _check_run_dir(run_dir, follow):
    """The run's files and ``follow`` checked before the slow rebuild."""
    from ..real.replay import check_follow
    d = Path(run_dir)
    for name in ("metadata.json", "arrays.npz", "solution.txt"):
        if not (d / name).is_file():
            raise InputError("missing; the animation needs a run saved by simulate(out_dir=...)",
                             source=d / name)
    n_cars = json.loads((d / "metadata.json").read_text()).get("n_cars")
    if isinstance(n_cars, int):
        check_follow(follow, n_cars)


def select_rows(times, frames=None, fps=25.0) -> np.ndarray:
    """Solution rows to draw.

    ``frames=None``: real time at ``fps`` (the row nearest to every
    1/fps step); ``frames=N``: N rows evenly spread over the run (a clip of
    N frames; a few frames of a long run play faster than real time).
    """
    t = np.asarray(times, float)
    if frames is None:
        n = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
        target = t[0] + np.arange(n) / fps
        rows = np.clip(np.searchsorted(t, target), 0, len(t) - 1)
        prev = np.clip(rows - 1, 0, len(t) - 1)
        rows = np.where(np.abs(t[prev] - target) < np.abs(t[rows] - target), prev, rows)
        return rows
    return np.round(np.linspace(0, len(t) - 1, int(frames))).astype(int)


# ------------------------------------------------------------------ shapes
_BOX_FACES = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6],
                       [0, 2, 6, 4], [1, 5, 7, 3]])


def _box_corners(lo, hi):
    """(8, 3) corners of an axis-aligned box, bit k of the index selects hi in axis 2-k."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    idx = np.arange(8)
    return np.stack([np.where(idx & 4, hi[0], lo[0]), np.where(idx & 2, hi[1], lo[1]),
                     np.where(idx & 1, hi[2], lo[2])], axis=1)


def train_boxes(train):
    """Drawn boxes in body axes: (front axle (8, 3), car (8, 3), bogie (8, 3)) corners [m]."""
    half_gauge = 0.5 * float(train.rail.gauge)
    fa = train.front_axle
    kz = float(np.mean([k[2] for k in fa.kingpins]))
    front_axle = _box_corners([-0.3, -half_gauge - 0.1, kz - 0.15], [0.3, half_gauge + 0.1, kz + 0.1])
    car = train.car
    x_rear, x_front = float(car.rear_hitch[0]) + 0.15, float(car.front_hitch[0]) - 0.15
    z0 = float(np.mean([k[2] for k in car.kingpins])) + 0.05
    car_box = _box_corners([x_rear, -half_gauge - 0.05, z0], [x_front, half_gauge + 0.05, z0 + 0.9])
    # the bogie as a plate above its running wheels, so that no wheel hides in it
    bt = train.bogie_types["left"]
    b = float(bt.half_wheelbase)
    wt = train.wheel_table()
    top = float(np.max(wt.center[:, 2] + WHEEL_DRAW_SCALE * wt.radius))
    bogie = _box_corners([-b - 0.1, -0.15, top + 0.005], [b + 0.1, 0.15, top + 0.05])
    return front_axle, car_box, bogie


def _disc(n=14):
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.cos(a), np.sin(a)


def _wheel_polygons(center, axis, radius, cos_a, sin_a):
    """(nw, n, 3) disc outlines in the planes normal to the wheel axes."""
    ref = np.where(np.abs(axis[:, 2:3]) < 0.9, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    u = np.cross(axis, ref)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axis, u)
    r = radius[:, None, None]
    return center[:, None, :] + r * (cos_a[None, :, None] * u[:, None, :]
                                     + sin_a[None, :, None] * v[:, None, :])


def camera_azimuth(lateral_axis, dt, smoothing=CAMERA_SMOOTHING, behind=CAMERA_BEHIND):
    """Camera azimuth [deg] (matplotlib's, of the viewer about the target)
    per frame from the followed body's lateral axis (world, (nf, 3)).

    The forward direction on the ground is the horizontal part of the body's
    y axis turned by -90 deg about z, so it stays defined upside down in a
    loop; where y is nearly vertical (a 90 deg bank) the last azimuth is
    kept. The camera sits ``behind`` degrees to the left of straight behind;
    a moving average over ``smoothing`` seconds removes the vibration.
    """
    y = np.asarray(lateral_axis, float)
    heading = np.empty(len(y))
    last = 0.0
    for i, (yx, yy, _yz) in enumerate(y):
        if np.hypot(yx, yy) > 0.2:
            last = np.arctan2(-yx, yy)     # forward = (y_y, -y_x)
        heading[i] = last
    heading = np.unwrap(heading)
    n = max(int(round(smoothing / dt)), 1) if dt > 0 else 1
    if n > 1 and len(heading) > 1:
        pad = np.concatenate([np.full(n // 2, heading[0]), heading, np.full(n - 1 - n // 2, heading[-1])])
        heading = np.convolve(pad, np.ones(n) / n, mode="valid")
    return np.degrees(heading) + 180.0 - behind


class _Scene:
    """One matplotlib figure, updated frame by frame."""

    def __init__(self, run, result, rows, follow, size, dpi=100):
        from ..real.replay import normal_force_scale, train_poses, wheel_forces_at
        self.run, self.result = run, result
        self.rows = np.asarray(rows, int)
        self.times = run.times[self.rows]
        self.poses = train_poses(run.mbs, run.handles, run.coordinates(self.rows))
        fn = result.wheel_normal_force
        self.force_scale = normal_force_scale(fn)
        self.forces = wheel_forces_at(result.t, fn, self.times)
        self.v = np.interp(self.times, result.t, result.v)
        self.s_z = np.interp(self.times, result.t, result.s_z)
        self.follow = follow
        p_follow, R_follow = self.poses.body(follow)
        if follow == "front_axle":
            self.target = p_follow
        else:
            com = np.asarray(run.train.car.com, float)
            self.target = p_follow + np.einsum("fij,j->fi", R_follow, com)
        dt = float(np.median(np.diff(self.times))) if len(self.times) > 1 else 0.0
        self.azim = camera_azimuth(R_follow[:, :, 1], dt)
        self.boxes = train_boxes(run.train)
        self.cos_a, self.sin_a = _disc()
        self._track_samples()
        self._figure(size, dpi)

    # -------------------------------------------------------------- track
    def _track_samples(self):
        track = self.run.track
        s_lo = float(np.min(self.s_z)) - RAIL_BEHIND
        s_hi = float(np.max(self.s_z)) + RAIL_AHEAD
        if not track.closed:
            s_lo, s_hi = max(s_lo, 0.0), min(s_hi, float(track.length))
        self.s_line = np.arange(s_lo, s_hi + 1e-9, 0.25)
        s_eval = np.asarray(track.wrap(self.s_line) if track.closed else self.s_line, float)
        self.rails = np.stack([np.asarray(track.rail_axis(s_eval, side), float)
                               for side in ("left", "right")])
        self.tie_every = max(int(round(TIE_STEP / 0.25)), 1)

    def _element_at(self, s):
        return self.run.track.element_at(s)

    def _track_segments(self, s_front):
        sel = np.nonzero((self.s_line >= s_front - RAIL_BEHIND) & (self.s_line <= s_front + RAIL_AHEAD))[0]
        if len(sel) < 2:
            return [], []
        rails = [self.rails[0, sel], self.rails[1, sel]]
        k = sel[(sel % self.tie_every) == 0]
        ties = np.stack([self.rails[0, k], self.rails[1, k]], axis=1)
        return rails, ties

    # -------------------------------------------------------------- figure
    def _figure(self, size, dpi):
        w, h = size
        # the colour bar is drawn once into its own strip and pasted into
        # every frame: redrawing its tick labels cost more than the scene
        self.bar_width = max(int(round(0.12 * w)), 48)
        self.fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes([0.0, 0.0, 1.0 - self.bar_width / w, 0.93], projection="3d")
        ax = self.ax
        ax.set_proj_type("persp", focal_length=0.6)
        ax.set_box_aspect((1.0, 1.0, 1.0), zoom=1.3)
        # no axes, grid and ticks: their text was two thirds of a frame's
        # time; the ties (1 m apart) and the colour bar give the scales
        ax.set_axis_off()
        self.rail_lines = Line3DCollection([], colors=[(0.25, 0.25, 0.25)], linewidths=2.0)
        self.tie_lines = Line3DCollection([], colors=[(0.55, 0.5, 0.45)], linewidths=1.0)
        ax.add_collection3d(self.rail_lines, autolim=False)
        ax.add_collection3d(self.tie_lines, autolim=False)
        self.solids = Poly3DCollection([], edgecolors=(0.15, 0.15, 0.15, 0.6), linewidths=0.3)
        ax.add_collection3d(self.solids, autolim=False)
        self.norm = Normalize(0.0, self.force_scale / 1e3)
        self.cmap = colormaps[FORCE_COLORMAP]
        self.label = self.fig.text(0.01, 0.97, "", fontsize=9, family="monospace", va="top")
        meta = self.run.metadata
        case = "normal + tangential" if meta.get("options", {}).get("tangential") else "normal only"
        note = (f"{meta.get('track', '')} / {meta.get('train', '')}, {case} contact; "
                f"camera on {self.follow}; ties {TIE_STEP:g} m apart; wheels drawn x{WHEEL_DRAW_SCALE:g}")
        self.bar = self._colorbar_strip(h, dpi, note)
        # cars see-through, so that the bogies and wheels under them show
        body_rgba = ([(0.55, 0.55, 0.60, 0.9)] + [(0.70, 0.75, 0.85, 0.3)] * self.run.train.n_cars
                     + [(0.35, 0.35, 0.35, 1.0)] * self.poses.bogie_position.shape[1])
        self.box_colors = np.repeat(np.array(body_rgba), 6, axis=0)

    def _colorbar_strip(self, h, dpi, note):
        """(h, bar_width, 3) uint8 image of the colour bar and the run's note
        (written vertically at the right edge)."""
        bw = self.bar_width
        fig = Figure(figsize=(bw / dpi, h / dpi), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        cax = fig.add_axes([0.12, 0.12, 0.18, 0.7])
        fig.colorbar(ScalarMappable(norm=self.norm, cmap=self.cmap), cax=cax,
                     label="wheel normal force [kN]")
        cax.tick_params(labelsize=7)
        fig.text(0.97, 0.02, note, rotation=90, fontsize=6, ha="right", va="bottom", color="0.3")
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    def draw(self, i) -> np.ndarray:
        """Render frame i; (height, width, 3) uint8."""
        P = self.poses
        fa_box, car_box, bogie_box = self.boxes
        corners = [P.front_axle_position[i] + fa_box @ P.front_axle_rotation[i].T]
        corners += [P.car_position[i, c] + car_box @ P.car_rotation[i, c].T
                    for c in range(P.car_position.shape[1])]
        corners += [P.bogie_position[i, b] + bogie_box @ P.bogie_rotation[i, b].T
                    for b in range(P.bogie_position.shape[1])]
        faces = np.concatenate([c[_BOX_FACES] for c in corners])
        discs = _wheel_polygons(P.wheel_center[i], P.wheel_axis[i], WHEEL_DRAW_SCALE * P.wheel_radius,
                                self.cos_a, self.sin_a)
        wheel_rgba = self.cmap(self.norm(self.forces[i] / 1e3))
        self.solids.set_verts(list(faces) + list(discs))
        self.solids.set_facecolor(np.concatenate([self.box_colors, wheel_rgba]))
        rails, ties = self._track_segments(self.s_z[i])
        self.rail_lines.set_segments(rails)
        self.tie_lines.set_segments(list(ties))
        c, L = self.target[i], VIEW_HALF_WIDTH
        self.ax.set_xlim(c[0] - L, c[0] + L)
        self.ax.set_ylim(c[1] - L, c[1] + L)
        self.ax.set_zlim(c[2] - L, c[2] + L)
        self.ax.view_init(elev=CAMERA_ELEVATION, azim=float(self.azim[i]))
        element = self._element_at(self.s_z[i])
        # the ride's clock, as every figure and the report (the run's own plus its start)
        t_ride = self.times[i] + float(self.result.metadata.get("t_start", 0.0))
        self.label.set_text(f"t = {t_ride:6.3f} s   v = {self.v[i]:5.2f} m/s   "
                            f"s_z = {self.s_z[i]:7.2f} m" + (f"   {element}" if element else ""))
        self.canvas.draw()
        img = np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()
        img[:, img.shape[1] - self.bar_width:] = self.bar
        return img


def prepare_scene(run_dir, frames=None, follow="car1", fps=25.0, size=(960, 540), run=None):
    """Check the options, rebuild the run (unless ``run`` is given) and set up
    the figure; returns the scene, whose ``draw(i)`` renders frame i of
    ``len(scene.rows)``. Parameters as :func:`render_animation`."""
    from ..real.replay import check_follow, load_saved_run
    _, size = _check_options("frames.mp4", frames, fps, size)
    _check_run_dir(run_dir, follow)
    run = run or load_saved_run(run_dir, graphics=False)
    check_follow(follow, run.train.n_cars)
    result = run.result()
    rows = select_rows(run.times, frames, fps)
    return _Scene(run, result, rows, follow, size)


def render_frames(run_dir, frames=None, follow="car1", fps=25.0, size=(960, 540), run=None):
    """The frames of a saved run, a list of (height, width, 3) uint8 arrays.

    Parameters as :func:`render_animation`; ``run`` is an already loaded
    :class:`~coaster_exudyn.real.replay.SavedRun` (saves the rebuild).
    """
    scene = prepare_scene(run_dir, frames=frames, follow=follow, fps=fps, size=size, run=run)
    return [scene.draw(i) for i in range(len(scene.rows))]


def render_animation(run_dir, out_path, frames=None, follow="car1", fps=25.0, size=(960, 540),
                     run=None, progress=False, stats=False):
    """Render a saved run to an MP4 or GIF file, headless.

    Parameters
    ----------
    run_dir : path
        Directory of a run saved by ``simulate(..., out_dir=...)``
        (metadata.json, arrays.npz, solution.txt).
    out_path : path
        ``.mp4`` (H.264, the ffmpeg of imageio-ffmpeg) or ``.gif`` (Pillow).
    frames : int, optional
        Number of frames, spread evenly over the run; None: every 1/fps
        seconds of simulated time (real-time playback).
    follow : str
        Body the camera follows: ``front_axle``, ``car1``, ``car2``, ...
    fps : float
        Playback frame rate [1/s].
    size : (int, int)
        Frame width and height [pixels], even numbers.
    run : SavedRun, optional
        An already rebuilt run (:func:`~coaster_exudyn.real.replay.load_saved_run`).
    progress : bool
        Print a progress line per 10 % of the frames to stderr.
    stats : bool
        Return an :class:`AnimationStats` instead of the path.

    Returns
    -------
    Path (or AnimationStats)

    Raises
    ------
    InputError
        Unknown format, ``frames`` < 1, ``fps`` <= 0, a bad ``size``, an
        unknown ``follow`` body, or a run directory without its files.
    """
    import sys

    import imageio.v2 as iio

    out, size = _check_options(out_path, frames, fps, size)
    t0 = time.perf_counter()
    scene = prepare_scene(run_dir, frames=frames, follow=follow, fps=fps, size=size, run=run)
    from .layout import written_whole
    n, t_render = 0, 0.0
    with written_whole(out) as tmp:      # the file appears whole or not at all
        if out.suffix.lower() == ".mp4":
            writer = iio.get_writer(tmp, format="FFMPEG", mode="I", fps=float(fps),
                                    codec="libx264", pixelformat="yuv420p", quality=7,
                                    macro_block_size=2)
        else:
            from PIL import Image
            images = []
        try:
            for i in range(len(scene.rows)):
                ta = time.perf_counter()
                img = scene.draw(i)
                t_render += time.perf_counter() - ta
                if out.suffix.lower() == ".mp4":
                    writer.append_data(img)
                else:
                    images.append(Image.fromarray(img).quantize(
                        colors=128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE))
                n += 1
                if progress and n % 10 == 0:
                    print(f"  animation: {n} frames, {t_render / n:.3f} s per frame",
                          file=sys.stderr, flush=True)
        finally:
            if out.suffix.lower() == ".mp4":
                writer.close()
        if out.suffix.lower() == ".gif":
            images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], loop=0,
                           duration=int(round(1000.0 / fps)), optimize=True, disposal=1)
    total = time.perf_counter() - t0
    if stats:
        return AnimationStats(path=out, n_frames=n, size=size, render_s_per_frame=t_render / max(n, 1),
                              total_s=total)
    return out

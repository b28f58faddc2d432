"""NoLimits 2 "Export Track Spline" CSV reader and writer, and the reader of
NL2 telemetry recordings (:func:`read_nl2_telemetry`, at the end).

Format (the CSV that NoLimits 2's "Export Track Spline" writes): one
header row with the quoted names "No.", "PosX", "PosY", "PosZ", "FrontX",
"FrontY", "FrontZ", "LeftX", "LeftY", "LeftZ", "UpX", "UpY", "UpZ"; comma or
tab separated; positions [m] of densely sampled spline nodes (about 0.5 m)
and unit Front, Left, Up vectors there, Up = Front x Left.

Axes: NoLimits 2 is y-up with X left, Y up, Z forward. This project's world
is z-up, right-handed; we map

    world = (Z_nl2, X_nl2, Y_nl2)    (matrix rows (0 0 1), (1 0 0), (0 1 0), det +1)

a proper rotation (cyclic permutation), so NL2 forward/left/up become world
x/y/z and the NL2 frame (Front, Left, Up) becomes the track frame (t, b, n)
with t = b x n.

Reconstruction: a quintic interpolating B-spline P(u) through the nodes in
the chord-length parameter u (periodic for a closed circuit); arc length
s(u) = int |P'(u)| du by 6-point Gauss-Legendre per node interval; uniform
knots in s found by Newton iteration on s(u); up vectors from a cubic
spline through the Up columns, made orthogonal to t by Gram-Schmidt. The
file's Front vectors are only checked (the tangent comes from the curve).

Checks (each raises InputError naming the row):
- columns present, every value finite, at least 4 rows;
- repeated points: neighbouring nodes closer than ``MIN_SPACING`` (1 mm);
- frames orthonormal within ``FRAME_TOL`` = 1e-3 (6-decimal text rounding
  gives ~1e-6; 1e-3 still catches swapped or unnormalized vectors);
- Up = Front x Left within ``FRAME_TOL`` (the frame is right-handed);
- kinks: the chord direction turns by more than ``KINK_DEG`` = 45 deg between
  neighbouring node intervals, or Front deviates from the chord by more than
  45 deg (a 2 m export of a 3.9 m radius element turns ~30 deg per node).

Closed: ``closed=None`` detects a circuit when the last node lies within
``CLOSE_TOL`` = 1.5 median node spacings of the first with Front within
``KINK_DEG`` of it (a repeated first node, closer than 1 mm, is dropped).
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import quadrature as quad
from .knots import DEFAULT_RAILS, Knots

COLUMNS = ("No.", "PosX", "PosY", "PosZ", "FrontX", "FrontY", "FrontZ",
           "LeftX", "LeftY", "LeftZ", "UpX", "UpY", "UpZ")
MIN_SPACING = 1e-3
FRAME_TOL = 1e-3
KINK_DEG = 45.0
CLOSE_TOL = 1.5
#: Largest angle [deg] between the gap and the end Front vectors (and between
#: the end Up vectors) for ``close = "straight"``.
CLOSE_STRAIGHT_DEG = 2.0

#: NL2 (X left, Y up, Z forward) -> world (x forward, y left, z up).
NL2_TO_WORLD = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def read_nl2_table(path, columns=COLUMNS, what="a NoLimits 2 'Export Track Spline' CSV"):
    """Parse the CSV into a dict of float arrays keyed by column name.

    ``columns`` are the names required in the header, ``what`` names the
    expected file in messages; ``"_row"`` holds each value's file row (the
    header is row 1).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", source=path) from None
    except UnicodeDecodeError:
        raise InputError(f"not a text file (expected {what})", source=path) from None
    lines = text.splitlines()
    if not lines:
        raise InputError(f"empty file; expected {what}", source=path)
    delim = "\t" if "\t" in lines[0] else ","
    rows = list(csv.reader(io.StringIO(text), delimiter=delim))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(f"missing columns {', '.join(missing)}; {what} has "
                         f"{', '.join(columns)} (found: {', '.join(header)})",
                         source=path, where="row 1 (header)")
    col = {c: header.index(c) for c in columns}
    data = {c: [] for c in columns}
    file_rows = []
    for irow, row in enumerate(rows[1:], start=2):
        if not row or all(not x.strip() for x in row):
            continue
        if len(row) < len(header):
            raise InputError(f"{len(row)} fields, expected {len(header)}", source=path,
                             where=f"row {irow}")
        for c in columns:
            raw = row[col[c]].strip()
            try:
                val = float(raw)
            except ValueError:
                raise InputError(f"{c} = {raw!r} is not a number", source=path,
                                 where=f"row {irow}") from None
            if not math.isfinite(val):
                raise InputError(f"{c} = {raw!r}; expected a finite number", source=path,
                                 where=f"row {irow}")
            data[c].append(val)
        file_rows.append(irow)
    out = {c: np.array(v) for c, v in data.items()}
    out["_row"] = np.array(file_rows, dtype=int)   # file row numbers (header is row 1)
    return out


def _vec(tab, stem):
    return np.stack([tab[stem + "X"], tab[stem + "Y"], tab[stem + "Z"]], 1) @ NL2_TO_WORLD.T


def _check(P, F, Lf, U, rows, source):
    n = len(P)
    if n < 4:
        raise InputError(f"{n} data rows; expected at least 4 spline nodes", source=source)
    for name, V in (("Front", F), ("Left", Lf), ("Up", U)):
        dev = np.abs(np.linalg.norm(V, axis=1) - 1)
        j = int(np.argmax(dev))
        if dev[j] > FRAME_TOL:
            raise InputError(f"{name} has length {np.linalg.norm(V[j]):.6g}; expected a unit "
                             f"vector within {FRAME_TOL}", source=source, where=f"row {rows[j]}")
    for (na, A), (nb, B) in ((("Front", F), ("Left", Lf)), (("Front", F), ("Up", U)),
                             (("Left", Lf), ("Up", U))):
        dot = np.abs(np.sum(A * B, 1))
        j = int(np.argmax(dot))
        if dot[j] > FRAME_TOL:
            raise InputError(f"{na} . {nb} = {dot[j]:.3g}; frame not orthonormal (tolerance "
                             f"{FRAME_TOL})", source=source, where=f"row {rows[j]}")
    hand = np.linalg.norm(np.cross(F, Lf) - U, axis=1)
    j = int(np.argmax(hand))
    if hand[j] > 10 * FRAME_TOL:
        raise InputError("Up != Front x Left; expected the right-handed NoLimits 2 frame",
                         source=source, where=f"row {rows[j]}")
    d = np.diff(P, axis=0)
    dist = np.linalg.norm(d, axis=1)
    j = int(np.argmin(dist))
    if dist[j] < MIN_SPACING:
        raise InputError(f"node repeats the previous one (distance {dist[j]:.3g} m < "
                         f"{MIN_SPACING} m)", source=source, where=f"row {rows[j + 1]}")
    chord = d / dist[:, None]
    cos_lim = math.cos(math.radians(KINK_DEG))
    turn = np.sum(chord[1:] * chord[:-1], 1)
    j = int(np.argmin(turn))
    if turn[j] < cos_lim:
        ang = math.degrees(math.acos(max(-1.0, min(1.0, turn[j]))))
        raise InputError(f"kink: the track turns by {ang:.1f} deg at this node (limit "
                         f"{KINK_DEG} deg between neighbouring node intervals)",
                         source=source, where=f"row {rows[j + 1]}")
    fa = np.minimum(np.sum(F[:-1] * chord, 1), np.sum(F[1:] * chord, 1))
    j = int(np.argmin(fa))
    if fa[j] < cos_lim:
        raise InputError(f"Front deviates from the direction to the next node by more than "
                         f"{KINK_DEG} deg", source=source, where=f"row {rows[j]}")


def write_nl2_csv(track, path, step=0.5):
    """Write ``track`` as a NoLimits 2 "Export Track Spline" CSV.

    Tab-separated, quoted header (:data:`COLUMNS`), one node every about
    ``step`` [m] of centerline (a closed track without repeating its first
    node), positions of the centerline and the unit Front, Left, Up vectors
    of the track frame (t, b, n), all in NL2 axes (X left, Y up, Z forward):
    nl2 = NL2_TO_WORLD^T world. Up = Front x Left holds because t = b x n.
    Numbers with 9 decimals (NL2 itself writes 6; the reader takes both).

    Parameters
    ----------
    track : Track
    path : str or Path
        Output file.
    step : float
        Node spacing [m], 0.01 <= step <= 5 (NL2 exports use about 0.5 m).

    Returns
    -------
    Path
        The file written.
    """
    if not (isinstance(step, (int, float)) and 0.01 <= step <= 5.0):
        raise InputError(f"step = {step!r}; expected 0.01 <= step <= 5 m", where="step")
    path = Path(path)
    s = track.stations(step)
    r, R = track.position_and_frame(s)
    to_nl2 = NL2_TO_WORLD.T
    cols = [r @ to_nl2.T] + [R[:, :, j] @ to_nl2.T for j in range(3)]
    lines = ["\t".join(f'"{c}"' for c in COLUMNS)]
    for i in range(len(s)):
        vals = np.concatenate([c[i] for c in cols])
        lines.append("\t".join([str(i + 1)] + [f"{v:.9f}" for v in vals]))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _closing_straight(P, F, Lf, U, rows, source, spacing):
    """Nodes of a straight from the last node to the first (``close = "straight"``)."""
    gap = P[0] - P[-1]
    dist = float(np.linalg.norm(gap))
    if dist < MIN_SPACING:
        return P, F, Lf, U, rows
    d = gap / dist
    for name, f in (("last", F[-1]), ("first", F[0])):
        ang = math.degrees(math.acos(max(-1.0, min(1.0, float(f @ d)))))
        if ang > CLOSE_STRAIGHT_DEG:
            raise InputError(f"close = \"straight\": the {name} node's Front is {ang:.2f} deg off "
                             f"the {dist:.3f} m gap between the last and the first node (a "
                             f"straight needs <= {CLOSE_STRAIGHT_DEG} deg); close the layout in "
                             "NoLimits 2 or leave it open", source=source, where="close")
    ang = math.degrees(math.acos(max(-1.0, min(1.0, float(U[-1] @ U[0])))))
    if ang > CLOSE_STRAIGHT_DEG:
        raise InputError(f"close = \"straight\": the roll differs by {ang:.2f} deg between the "
                         f"last and the first node (a straight keeps the roll; <= "
                         f"{CLOSE_STRAIGHT_DEG} deg)", source=source, where="close")
    n = max(1, int(round(dist / spacing)))
    x = (np.arange(1, n) / n)[:, None]
    add_P = P[-1] + x * gap
    add_U = U[-1] + x * (U[0] - U[-1])
    add_F = np.broadcast_to(d, add_P.shape)
    add_U = add_U - np.sum(add_U * add_F, 1, keepdims=True) * add_F
    add_U /= np.linalg.norm(add_U, axis=1, keepdims=True)
    add_L = np.cross(add_U, add_F)
    add_rows = np.full(len(add_P), -1)
    return (np.vstack([P, add_P]), np.vstack([F, add_F]), np.vstack([Lf, add_L]),
            np.vstack([U, add_U]), np.concatenate([rows, add_rows]))


def knots_from_nl2_csv(path, *, closed=None, step=0.1, name=None, drives=(), close=None,
                       **rail_kw):
    """Knots and metadata of a track from a NoLimits 2 spline CSV (see module
    docstring); ``Track.from_nl2_csv`` constructs the track.

    Returns
    -------
    knots : Knots
    meta : dict
        ``name``, ``drives``, ``source`` and the rail geometry (``gauge``,
        ``rail_offset``, ``rail_radius`` [m], defaults ``DEFAULT_RAILS``).

    ``close = "straight"`` closes an open export with a straight from its last
    node to its first (both Front vectors and the roll must agree with the gap
    within ``CLOSE_STRAIGHT_DEG``), then reads it as a circuit.
    """
    from scipy.interpolate import CubicSpline
    path = Path(path)
    P, U, closed = _nodes(path, closed, close)
    u, spl, ups = _node_splines(path, P, U, closed)
    s_nodes = _node_stations(u, spl.derivative(1))
    L = float(s_nodes[-1])
    N = max(4, int(math.ceil(L / step)))
    h = L / N
    sk = np.arange(N + (0 if closed else 1)) * h
    uk = _parameters_at_stations(sk, u, s_nodes, spl.derivative(1), L)
    t, r2, n, n1, w = _frame_from_up(path, sk, uk, spl, ups)
    if closed:
        wsp = CubicSpline(np.append(sk, L), np.vstack([w, w[:1]]), bc_type="periodic")
    else:
        wsp = CubicSpline(sk, w)
    w1 = wsp(sk, 1)
    knots = Knots(h=h, r=spl(uk), r1=t, r2=r2, n=n, n1=n1, w=w, w1=w1, closed=bool(closed))
    rails = {**DEFAULT_RAILS, **rail_kw}
    return knots, dict(name=name or path.stem, drives=list(drives), source=str(path), **rails)


def _nodes(path, closed, close):
    """The export's node positions ``P`` and Up vectors ``U``, checked, and
    whether the track is a circuit: closed by a straight when ``close`` asks,
    a repeated first node dropped, ``closed = None`` decided from the gap and
    the kink between the last node and the first; a closed track repeats its
    first node at the end."""
    tab = read_nl2_table(path)
    P, F, Lf, U = (_vec(tab, k) for k in ("Pos", "Front", "Left", "Up"))
    rows = tab["_row"]
    if close is not None:
        if close != "straight":
            raise InputError(f"close = {close!r}; expected \"straight\"", source=path,
                             where="close")
        if len(P) >= 4:
            sp = float(np.median(np.linalg.norm(np.diff(P, axis=0), axis=1)))
            P, F, Lf, U, rows = _closing_straight(P, F, Lf, U, rows, path, sp)
        closed = True
    if len(P) >= 2 and np.linalg.norm(P[-1] - P[0]) < MIN_SPACING:
        P, F, Lf, U, rows = P[:-1], F[:-1], Lf[:-1], U[:-1], rows[:-1]   # repeated first node
        if closed is None:
            closed = True
    _check(P, F, Lf, U, rows, path)
    spacing = np.linalg.norm(np.diff(P, axis=0), axis=1)
    gap = float(np.linalg.norm(P[-1] - P[0]))
    if closed is None:
        closed = bool(gap <= CLOSE_TOL * np.median(spacing)
                      and F[-1] @ F[0] >= math.cos(math.radians(KINK_DEG)))
    if closed:
        if gap > 10 * np.median(spacing):
            raise InputError(f"closed = true but the last node is {gap:.3f} m from the first "
                             f"(more than 10 node spacings)", source=path, where="closed")
        P = np.vstack([P, P[:1]])
        U = np.vstack([U, U[:1]])
    return P, U, closed


def _node_splines(path, P, U, closed):
    """The chord parameter ``u`` [m] of the nodes, the quintic spline of the
    positions over it and the cubic spline of the Up vectors (both periodic on
    a circuit)."""
    from scipy.interpolate import CubicSpline, make_interp_spline
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    bc = "periodic" if closed else None
    try:
        spl = make_interp_spline(u, P, k=5, bc_type=bc) if bc else make_interp_spline(u, P, k=5)
    except ValueError as exc:
        raise InputError(f"cannot fit a spline through the nodes: {exc}", source=path) from None
    ups = CubicSpline(u, U, bc_type="periodic" if closed else "not-a-knot")
    return u, spl, ups


def _node_stations(u, d1):
    """Arc length [m] of the position spline at each node, by Gauss-Legendre
    quadrature of its speed ``|d1|`` over each node interval."""
    _, weights = quad.gauss_legendre()
    du = np.diff(u)
    ug = quad.points_in(u[:-1], du)
    seg = np.sum(np.linalg.norm(d1(ug.ravel()), axis=1).reshape(ug.shape) * weights, 1) * du / 2
    return np.concatenate([[0.0], np.cumsum(seg)])


def _parameters_at_stations(sk, u, s_nodes, d1, L):
    """The spline parameter at each station ``sk`` [m]: Newton on s(u) = sk,
    started from linear interpolation of the node table."""
    _, weights = quad.gauss_legendre()
    uk = np.interp(sk, s_nodes, u)
    for _ in range(8):
        j = np.clip(np.searchsorted(u, uk, side="right") - 1, 0, len(u) - 2)
        ua = u[j]
        xg = quad.points_in(ua, uk - ua)
        part = np.sum(np.linalg.norm(d1(xg.ravel()), axis=1).reshape(xg.shape) * weights, 1)
        s_of_u = s_nodes[j] + part * (uk - ua) / 2
        speed = np.linalg.norm(d1(uk), axis=1)
        step_u = (s_of_u - sk) / speed
        uk = uk - step_u
        if np.max(np.abs(step_u)) < 1e-13 * max(1.0, L):
            break
    return uk


def _frame_from_up(path, sk, uk, spl, ups):
    """At the stations ``sk`` [m] (spline parameters ``uk``): the unit tangent
    ``t``, the curvature vector ``r2`` [1/m], the normal ``n`` (the Up vector
    made normal to the tangent), its derivative ``n1`` along the track [1/m]
    and the frame's angular rate ``w`` [rad/m] (about t, n and b = n x t)."""
    Pu, Puu = spl.derivative(1)(uk), spl.derivative(2)(uk)
    sp = np.linalg.norm(Pu, axis=1, keepdims=True)
    t = Pu / sp
    r2 = (Puu - np.sum(Puu * t, 1, keepdims=True) * t) / sp**2
    Ua = ups(uk)
    Us = ups(uk, 1) / sp
    ut = np.sum(Ua * t, 1, keepdims=True)
    m = Ua - ut * t
    mn = np.linalg.norm(m, axis=1, keepdims=True)
    if np.min(mn) < 0.1:
        j = int(np.argmin(mn))
        raise InputError("Up vector nearly parallel to the track tangent", source=path,
                         where=f"near s = {sk[j]:.2f} m")
    n = m / mn
    dm = Us - (np.sum(Us * t, 1, keepdims=True) + np.sum(Ua * r2, 1, keepdims=True)) * t - ut * r2
    n1 = (dm - np.sum(dm * n, 1, keepdims=True) * n) / mn
    b = np.cross(n, t)
    w = np.stack([-np.sum(n1 * b, 1), -np.sum(r2 * n, 1), np.sum(r2 * b, 1)], 1)
    return t, r2, n, n1, w


# --- telemetry recordings --------------------------------------------------------------

TELEMETRY_COLUMNS = ("record_number", "position_x", "position_y", "position_z",
                     "rotation_quaternion_x", "rotation_quaternion_y", "rotation_quaternion_z",
                     "rotation_quaternion_w", "speed", "gforce_x", "gforce_y", "gforce_z")
#: Largest | |q| - 1 | of a rotation quaternion (the recording's are within 2e-7).
QUAT_TOL = 1e-3
#: [m] Steps shorter than this with speed 0 at both ends are a standing train
#: (dt = 0): float32 positions of ~1e2 m resolve ~1e-5 m, so jitter stays below it.
STOP_DS = 1e-4
#: Car axes (x forward, y left, z up) <- NL2 view-local axes (X right, Y up, Z backward):
#: x = -Z, y = -X, z = Y.
CAR_FROM_NL2_VIEW = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True, eq=False)
class Nl2Telemetry:
    """A NoLimits 2 telemetry recording in the project's axes (see
    :func:`read_nl2_telemetry`).

    Attributes
    ----------
    record : ndarray (n,) int
        The file's ``record_number``.
    position : ndarray (n, 3)
        Recorded view (rider) point in world axes (x, y, z up) [m].
    rotation : ndarray (n, 3, 3)
        Car axes -> world: columns are the car's x forward, y left, z up.
    speed : ndarray (n,)
        [m/s], as recorded.
    gforce : ndarray (n, 3)
        Recorded felt g in car axes (x forward, y left, z up) [g]; (0, 0, 1) at rest.
    s : ndarray (n,)
        Arc length along the polyline of ``position`` [m], from 0.
    t : ndarray (n,)
        Time [s] from 0, integrated from ds / v (the file has no time).
    source : str
        The file.
    """
    record: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    speed: np.ndarray
    gforce: np.ndarray
    s: np.ndarray
    t: np.ndarray
    source: str


def _quat_matrix(q):
    """(n, 3, 3) rotation matrices of unit quaternions (x, y, z, w) (n, 4)."""
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def read_nl2_telemetry(path, *, speed_point=(0.0, 0.0, 0.0)) -> Nl2Telemetry:
    """Read a NoLimits 2 telemetry recording (one ridden car/view, sampled per frame).

    Format: comma-separated, header :data:`TELEMETRY_COLUMNS` (as written by
    the py_nl2telemetry ``telemetry_to_csv`` demo): record number, view
    position (NL2 world axes) [m], rotation quaternion (x, y, z, w) of the
    view-local axes into NL2 world axes, speed [m/s] and felt g-force [g]. No
    time column.

    Axes. Positions map like the spline CSV: world = (Z, X, Y)_nl2. The view
    frame of the quaternion has X right, Y up, Z backward (checked on the
    repository's recording: -Z is along the motion), so the car axes are
    x = -Z, y = -X, z = Y (:data:`CAR_FROM_NL2_VIEW`, det +1) and
    ``rotation = NL2_TO_WORLD @ Rq @ CAR_FROM_NL2_VIEW.T``. The g-force
    components are not in that view frame: they are named like NL2's world
    axes (x left, y up, z forward, in the car), so gforce_car =
    (gforce_z, gforce_x, gforce_y), the same map as the positions. This is
    measured (tests/test_nl2_telemetry.py): at rest gforce_y = +1, and the
    recorded x and z follow the kinematic lateral and longitudinal loads
    with this sign, not with the view frame's.

    Time. dt = ds / ((v_i + v_{i+1}) / 2) per sample interval, ds the step
    of the point ``speed_point``; exact for a constant acceleration, and
    finite at a start or stop from rest (v = 0 at one end). An interval
    with no motion (ds = 0) takes dt = 0; motion with v = 0 at both ends has
    no time and raises InputError. ``speed_point`` [m] is the point, in car
    axes relative to the recorded position, that moves at the recorded
    speed: NL2's speed is the train's speed along its track, and the view
    sits above the rails, so with the default (the view itself) the steps
    come out short in curves that turn towards the rider's head (valleys,
    loops: 14 % in the recording's loop) and long over crests (the view's
    path against the point's 1.3 m below: 0.85-1.12). For the repository's
    recording ``(0, 0, -1.3)`` makes the time steps most even and best
    matches the recorded g. ``t`` repeats where a step has dt = 0 (no
    motion): drop those samples before fitting anything against time.

    Stops: a step shorter than :data:`STOP_DS` (float32 position jitter of
    a standing train) with speed 0 at both ends takes dt = 0; a longer one
    raises InputError.

    Checks (InputError naming the file and the row): the columns present,
    every value finite, at least 2 rows, integer record numbers, unit
    quaternions within :data:`QUAT_TOL` (then normalized), speed >= 0.
    """
    try:
        off = np.asarray(speed_point, dtype=float)
    except (TypeError, ValueError):
        off = np.full(1, np.nan)
    if off.shape != (3,) or not np.all(np.isfinite(off)):
        raise InputError(f"speed_point = {speed_point!r}; expected 3 finite numbers [m]",
                         where="speed_point")
    path = Path(path)
    tab = read_nl2_table(path, TELEMETRY_COLUMNS, "a NoLimits 2 telemetry recording CSV")
    rows = tab["_row"]
    n = len(rows)
    if n < 2:
        raise InputError(f"{n} data rows; expected at least 2 samples", source=path)
    q = np.stack([tab[f"rotation_quaternion_{c}"] for c in "xyzw"], 1)
    qn = np.linalg.norm(q, axis=1)
    dev = np.abs(qn - 1)
    j = int(np.argmax(dev))
    if dev[j] > QUAT_TOL:
        raise InputError(f"rotation quaternion has norm {qn[j]:.6g}; expected a unit "
                         f"quaternion within {QUAT_TOL}", source=path, where=f"row {rows[j]}")
    rec = tab["record_number"]
    bad = np.nonzero(rec != np.round(rec))[0]
    if len(bad):
        raise InputError(f"record_number = {rec[bad[0]]!r}; expected an integer", source=path,
                         where=f"row {rows[bad[0]]}")
    v = tab["speed"]
    j = int(np.argmin(v))
    if v[j] < 0:
        raise InputError(f"speed = {v[j]:.6g} m/s; expected >= 0", source=path,
                         where=f"row {rows[j]}")
    R = NL2_TO_WORLD @ _quat_matrix(q / qn[:, None]) @ CAR_FROM_NL2_VIEW.T
    P = np.stack([tab["position_x"], tab["position_y"], tab["position_z"]], 1) @ NL2_TO_WORLD.T
    g = np.stack([tab["gforce_x"], tab["gforce_y"], tab["gforce_z"]], 1) @ NL2_TO_WORLD.T
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    Q = P + R @ off
    ds = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    vm = 0.5 * (v[1:] + v[:-1])
    ds = np.where((vm <= 0) & (ds < STOP_DS), 0.0, ds)
    stuck = (ds > 0) & (vm <= 0)
    if np.any(stuck):
        j = int(np.argmax(stuck))
        raise InputError(f"the point moves {ds[j]:.3g} m from the previous sample with speed "
                         f"0 at both; the time of the step is undefined", source=path,
                         where=f"row {rows[j + 1]}")
    dt = np.divide(ds, vm, out=np.zeros_like(ds), where=ds > 0)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    return Nl2Telemetry(record=np.round(rec).astype(int), position=P, rotation=R,
                        speed=v, gforce=g, s=s, t=t, source=str(path))

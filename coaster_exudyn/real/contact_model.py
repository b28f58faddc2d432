"""Plain arrays of the contact kernel, built once from a Track and a Train.

The typed layer above :mod:`coaster_exudyn.contact.kernel`: it validates the
train against the track, samples the rail axes into quintic-Hermite tables
(position and two derivatives with respect to the centerline coordinate s),
and lays out hosts, bogies and wheels as the kernel's integer and float
tables.
"""
from __future__ import annotations

import struct
import weakref
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..contact import kernel as contact_kernel
from ..contact.hertz import combined_elastic_constants, hertz_axis_factors
from ..contact.kalker import kalker_coefficients
from ..errors import InputError

RAIL_TABLE_STEP = 0.05
"""Knot spacing of the rail tables [m]. The quintic Hermite interpolant of
the track's own C2 rail curves is then exact to ~(h kappa)^6 R, far below a
micrometre for curve radii above 5 m."""


_TABLES = weakref.WeakKeyDictionary()
"""Per track object: the kernel's rail and centerline coefficient tables by
(kind, step). A track is not changed after it is built, and the tables are
a function of it and the step alone (without rail deviations), so the runs
of one process on one track (a study's cases, a decay map's runs, a
scenario's contact cases, a linearization's stations) share them: their
evaluation was the largest part of building a run (0.1-0.2 s CPU on the
demo lap, ``coaster-exudyn run --timings``). Read only by the kernels."""


def _cached(track, key, make):
    tables = _TABLES.setdefault(track, {})
    if key not in tables:
        tables[key] = make()
    return tables[key]


def rail_tables(track, step=RAIL_TABLE_STEP, deviation=None):
    """Sample both rail axes: (2, N, 9) array [r, r', r''] and the knot step.

    Parameters
    ----------
    track : Track
    step : float
        Requested knot spacing [m]; adjusted so knots land on both ends.
    deviation : callable, optional
        ``deviation(s, side) -> (dr, dr1, dr2)`` world-frame rail deviation
        and its two s-derivatives, each (N, 3) [m], added to the design rail
        (external excitation, paper sect. 2.3 c).
    """
    n_int = max(int(np.ceil(track.length / step)), 8)
    h = track.length / n_int
    s = np.arange(n_int + 1) * h
    if track.closed:
        s[-1] = 0.0  # the seam knot equals the first one exactly
    table = track.rail_axes(s)
    if deviation is not None:
        for si, side in enumerate(("left", "right")):
            extra = deviation(s, side)
            for d, e in enumerate(extra):
                table[si, :, 3 * d:3 * d + 3] += np.asarray(e, float)
    if track.closed:
        # evaluate the seam knot at s = length for the positions' continuity
        table[:, -1] = table[:, 0]
    return np.ascontiguousarray(table), float(h)


def centerline_table(track, step=RAIL_TABLE_STEP):
    """The centerline sampled like :func:`rail_tables`, as the kernel reads it:
    (1, N - 1, 6, 3) interval coefficients
    (:func:`~coaster_exudyn.contact.kernel.rail_coefficients`) and the step."""
    return _cached(track, ("centerline", float(step)), lambda: _centerline_table(track, step))


def _centerline_table(track, step):
    n_int = max(int(np.ceil(track.length / step)), 8)
    h = track.length / n_int
    s = np.arange(n_int + 1) * h
    if track.closed:
        s[-1] = 0.0
    table = np.concatenate([np.asarray(track.position(s, der=d), float) for d in (0, 1, 2)], axis=1)
    return contact_kernel.rail_coefficients(table[None], h), float(h)


def rail_coefficient_table(track, step=RAIL_TABLE_STEP, deviation=None):
    """The rails as the kernel reads them: (2, N - 1, 6, 3) interval
    coefficients of :func:`rail_tables` and the step [m]; shared per track
    and step when there are no deviations (:data:`_TABLES`)."""
    def make():
        knots, h = rail_tables(track, step=step, deviation=deviation)
        return contact_kernel.rail_coefficients(knots, h), h
    if deviation is not None:
        return make()
    return _cached(track, ("rails", float(step)), make)


@dataclass(eq=False)
class ContactArrays:
    """Everything :func:`~coaster_exudyn.contact.kernel.contact_forces` needs.

    Hosts are the rigid-body nodes that carry wheels, in GenericODE2 node
    order; ``host_off[h]`` is the first of its 7 coordinates. Bogies and
    wheels follow :meth:`Train.wheel_table` order (bogie ``2 car + side``).
    """
    host_off: np.ndarray
    bogie_links: np.ndarray
    """(bogies, BOGIE_LINK_NCOLS) int64: each bogie's host and rail side
    (columns ``contact.kernel.BOGIE_LINK_*``)."""
    bogie_params: np.ndarray
    """(bogies, BOGIE_NCOLS) float64: each bogie's pose on its host, rail
    point and half wheelbase (columns ``contact.kernel.BOGIE_*``)."""
    wheel_links: np.ndarray
    """(wheels, WHEEL_LINK_NCOLS) int64: each wheel's bogie, type code and
    rolling coordinate (columns ``contact.kernel.WHEEL_LINK_*``)."""
    wheel_params: np.ndarray
    """(wheels, WHEEL_NCOLS) float64: each wheel's geometry, contact-law
    values and build-time constants (columns ``contact.kernel.WHEEL_*``)."""
    rail: np.ndarray
    """(2, N - 1, 6, 3) interval coefficients of both rail axes
    (:func:`~coaster_exudyn.contact.kernel.rail_eval`)."""
    rail_h: float
    length: float
    closed: bool
    opt: np.ndarray
    s_w: np.ndarray
    qref: np.ndarray
    diag: np.ndarray = field(init=False)
    central_jacobian: bool = False
    """Central differences in :meth:`jacobian` (a linearization's
    matrices); forward ones, half the cost, for Newton's iterations."""

    def __post_init__(self):
        self.diag = np.zeros((self.wheel_links.shape[0], contact_kernel.D_NCOLS))
        # coordinates of the last force evaluation (the state ``diag`` and
        # the warm starts ``s_w`` belong to), and of the last Jacobian's
        self._q = self._qt = np.zeros(0)
        self._jq = self._jqt = None
        self._pack = None
        self._evaluated = False

    @property
    def n_wheels(self) -> int:
        return int(self.wheel_links.shape[0])

    def _load(self, buf, x):
        """x into the float64 buffer ``buf`` (reallocated if the size differs).

        Exudyn hands user functions Python lists; ``struct`` packs a list
        of floats into the buffer bit for bit at a quarter of the cost of
        ``np.asarray`` (measured: 104 floats 4.3 against 17.9 us, 200
        floats 9.5 against 36 us, numpy 2 on this project's machine).
        """
        n = len(x)
        if buf is None or buf.shape[0] != n:
            buf = np.empty(n)
        if isinstance(x, list):
            if self._pack is None or self._pack.size != 8 * n:
                self._pack = struct.Struct(f"{n}d")
            self._pack.pack_into(buf, 0, *x)
        else:
            buf[:] = np.asarray(x, float)
        return buf

    def forces(self, q, qt):
        """Generalized forces for GenericODE2 displacement coordinates q, qt.

        Keeps a copy of q and qt (:attr:`last_q`, :attr:`last_qt`); ``diag`` and
        the warm starts ``s_w`` then belong to that state.
        """
        self._evaluated = False
        self._q = self._load(self._q, q)
        self._qt = self._load(self._qt, qt)
        f = contact_kernel.contact_forces(
            self._q, self._qt, self.qref, self.host_off, self.bogie_links, self.bogie_params,
            self.wheel_links, self.wheel_params, self.rail, self.rail_h, self.length, self.closed,
            self.opt, self.s_w, self.diag)
        self._evaluated = True
        return f

    @property
    def evaluated(self) -> bool:
        """Whether ``diag`` belongs to :attr:`last_q`, :attr:`last_qt`
        (False before the first :meth:`forces` call and after :meth:`invalidate`)."""
        return self._evaluated

    @property
    def last_q(self) -> np.ndarray:
        """Coordinates of the last :meth:`forces` call (the object's own; do not change)."""
        return self._q

    @property
    def last_qt(self) -> np.ndarray:
        """Velocities of the last :meth:`forces` call (do not change)."""
        return self._qt

    def invalidate(self):
        """Forget the last evaluation (after ``opt`` or ``s_w`` were changed
        from outside, e.g. by the settle): :attr:`evaluated` is False
        until the next :meth:`forces` call."""
        self._evaluated = False

    @contextmanager
    def central_differences(self):
        """``with contact.central_differences(): ...``: :meth:`jacobian` by
        central differences inside (a linearization), as before after."""
        before = self.central_jacobian
        self.central_jacobian = True
        try:
            yield self
        finally:
            self.central_jacobian = before

    def jacobian(self, q, qt, f_q, f_qt):
        """Exudyn user Jacobian -f_q df/dq - f_qt df/dqt (dense); forward
        differences, central ones while :attr:`central_jacobian` is True."""
        self._jq = self._load(self._jq, q)
        self._jqt = self._load(self._jqt, qt)
        return contact_kernel.contact_jacobian(
            self._jq, self._jqt, self.qref, self.host_off, self.bogie_links, self.bogie_params,
            self.wheel_links, self.wheel_params, self.rail, self.rail_h, self.length, self.closed,
            self.opt, self.s_w, self.diag, float(f_q), float(f_qt), bool(self.central_jacobian))


def build_contact_arrays(track, train, *, host_of_bogie, bogie_pose_in_host, host_offsets,
                         spin_index, s_b0, tangential=True, v_eps=0.1, step=RAIL_TABLE_STEP,
                         deviation=None):
    """Lay out the kernel tables.

    Parameters
    ----------
    host_of_bogie : (n_bogies,) int
        Host index of each bogie (the front axle's two bogies share host 0).
    bogie_pose_in_host : list of (position (3,), rotation (3, 3))
        Bogie frame in its host's axes (identity for car bogies).
    host_offsets : (n_hosts,) int
        First GenericODE2 coordinate of each host.
    spin_index : (n_wheels,) int
        GenericODE2 coordinate of each wheel's rolling coordinate (-1: none).
    s_b0 : (n_bogies,) float
        Initial rail coordinates of the bogies' rail points [m]; the wheels'
        warm starts s_b0 +- b follow from them.
    tangential : bool
        Creep forces and rolling resistance on (the paper's second case).
    v_eps : float
        Creepage regularization speed [m/s] (see contact.creepage).
    """
    train.check_track(track)
    wt = train.wheel_table()
    nw = len(wt)
    nb = train.n_bogies
    rail, h = rail_coefficient_table(track, step, deviation)
    bogie_links = np.zeros((nb, contact_kernel.BOGIE_LINK_NCOLS), np.int64)
    bogie_params = np.zeros((nb, contact_kernel.BOGIE_NCOLS))
    for b in range(nb):
        side = b % 2
        bogie_links[b, contact_kernel.BOGIE_LINK_HOST] = host_of_bogie[b]
        bogie_links[b, contact_kernel.BOGIE_LINK_SIDE] = side
        pos, rot = bogie_pose_in_host[b]
        bogie_params[b, contact_kernel.BOGIE_POS:contact_kernel.BOGIE_POS + 3] = pos
        bogie_params[b, contact_kernel.BOGIE_ROT:contact_kernel.BOGIE_ROT + 9] = \
            np.asarray(rot, float).reshape(9)
        sel = np.nonzero(wt.bogie == b)[0]
        if len(sel) == 0:
            raise InputError(f"bogie {b} has no wheels", source=train.source, where="bogie_types")
        bogie_params[b, contact_kernel.BOGIE_RAIL_POINT:contact_kernel.BOGIE_RAIL_POINT + 3] = \
            wt.rail_point[sel[0]]
        bogie_params[b, contact_kernel.BOGIE_HALF_WHEELBASE] = wt.half_wheelbase[sel[0]]
    wheel_links = np.zeros((nw, contact_kernel.WHEEL_LINK_NCOLS), np.int64)
    wheel_params = np.zeros((nw, contact_kernel.WHEEL_NCOLS))
    mat = train.materials
    E_star, G, nu = combined_elastic_constants(mat.tread_youngs_modulus, mat.tread_poisson_ratio,
                                               mat.rail_youngs_modulus, mat.rail_poisson_ratio)
    R_R = float(track.rail_radius)
    for w in range(nw):
        wheel_links[w, contact_kernel.WHEEL_LINK_BOGIE] = wt.bogie[w]
        wheel_links[w, contact_kernel.WHEEL_LINK_TYPE] = wt.type_code[w]
        wheel_links[w, contact_kernel.WHEEL_LINK_SPIN] = spin_index[w]
        wheel_params[w, contact_kernel.WHEEL_CENTER:contact_kernel.WHEEL_CENTER + 3] = wt.center[w]
        wheel_params[w, contact_kernel.WHEEL_AXIS:contact_kernel.WHEEL_AXIS + 3] = wt.axis[w]
        wheel_params[w, contact_kernel.WHEEL_RADIUS] = wt.radius[w]
        # sigma: n_k points from the rail axis to the wheel centre nominally,
        # with the rail axis along the bogie x axis through the rail point
        rel = wt.center[w] - wt.rail_point[w]
        nraw = np.cross([1.0, 0.0, 0.0], wt.axis[w])
        if np.linalg.norm(nraw) < 0.5:
            raise InputError(f"wheel {w} axis {wt.axis[w]} is nearly parallel to the rail",
                             source=train.source, where="bogie_types.wheels.axis")
        wheel_params[w, contact_kernel.WHEEL_NORMAL_SIGN] = 1.0 if rel @ nraw >= 0.0 else -1.0
        wheel_params[w, contact_kernel.WHEEL_FRONT_REAR] = wt.fb_sign[w]
        wheel_params[w, contact_kernel.WHEEL_STIFFNESS] = wt.k[w]
        wheel_params[w, contact_kernel.WHEEL_DAMPING] = wt.c[w]
        wheel_params[w, contact_kernel.WHEEL_EXPONENT] = wt.exponent[w]
        wheel_params[w, contact_kernel.WHEEL_PRELOAD] = wt.delta_0[w]
        wheel_params[w, contact_kernel.WHEEL_POLACH_MU0] = wt.mu0[w]
        wheel_params[w, contact_kernel.WHEEL_POLACH_A] = wt.A[w]
        wheel_params[w, contact_kernel.WHEEL_POLACH_B] = wt.B[w]
        wheel_params[w, contact_kernel.WHEEL_POLACH_KA] = wt.kA[w]
        wheel_params[w, contact_kernel.WHEEL_POLACH_KS] = wt.kS[w]
        wheel_params[w, contact_kernel.WHEEL_SHEAR_MODULUS] = G
        wheel_params[w, contact_kernel.WHEEL_POISSON_RATIO] = nu
        wheel_params[w, contact_kernel.WHEEL_E_STAR] = E_star
        wheel_params[w, contact_kernel.WHEEL_ROLLING_OFFSET] = wt.rolling_offset[w]
        f_a, f_b = hertz_axis_factors(float(wt.radius[w]), R_R, E_star)
        wheel_params[w, contact_kernel.WHEEL_HERTZ_A] = f_a
        wheel_params[w, contact_kernel.WHEEL_HERTZ_B] = f_b
        wheel_params[w, contact_kernel.WHEEL_KALKER_C11:contact_kernel.WHEEL_KALKER_C23 + 1] = \
            kalker_coefficients(f_a / f_b, nu)
    # first warm start of each wheel's rail coordinate: the paper's
    # s_b +- b (the kernel then projects every wheel exactly on its rail)
    s_b0 = np.asarray(s_b0, float)
    s_w0 = s_b0[wt.bogie] + wt.fb_sign * wt.half_wheelbase
    if track.closed:
        s_w0 = np.mod(s_w0, float(track.length))
    opt = np.zeros(contact_kernel.OPT_NCOLS)
    opt[contact_kernel.OPT_TANGENTIAL] = 1.0 if tangential else 0.0
    opt[contact_kernel.OPT_V_EPS] = v_eps
    opt[contact_kernel.OPT_RAIL_RADIUS] = R_R
    return ContactArrays(
        host_off=np.asarray(host_offsets, np.int64),
        bogie_links=bogie_links, bogie_params=bogie_params, wheel_links=wheel_links,
        wheel_params=wheel_params, rail=rail, rail_h=h, length=float(track.length),
        closed=bool(track.closed), opt=opt, s_w=s_w0,
        qref=np.zeros(0))

"""Elements placed along the track, closed into a circuit, sampled into knots.

:func:`build_knots` parses the element tables (:mod:`.elements`), places
them along s (:class:`Layout`, adding their angle profiles of
:mod:`.profiles`), closes a circuit and samples the knots (:class:`.knots.Knots`).

Closing a circuit
-----------------
With ``closed = true`` the end must meet the start. Angles close by design
(total heading a multiple of 360 deg, pitch and roll back to their start).
Position closes by adjusting the lengths of the straights listed in
``close_with``: the end point is linear in those lengths (a straight moves
everything after it along its own fixed direction), so one 3x3 linear solve
closes the gap exactly; the build then checks the seam (position within
1e-6 m, frame within 1e-8, rate w within 1e-8 rad/m).
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..schema import Reader
from . import quadrature as quad
from .drives import DRIVE_KINDS, DriveSection
from .elements import number, parse_element, parse_start
from .knots import Knots, check_rails
from .profiles import frame_from_angles

# Position closure [m], frame closure [-] and rate closure [rad/m] accepted at
# the seam of a closed circuit: the linear closure solve reaches ~1e-10 m; a
# larger gap means angles that do not close (a design error).
SEAM_TOL_POSITION = 1e-6
SEAM_TOL_FRAME = 1e-8
SEAM_TOL_RATE = 1e-8

_DRIVE_KEYS = {"kind", "name", "s_start", "s_end", "element", "speed", "force"}


class Layout:
    """Elements placed along s with their start angles (the build state)."""

    def __init__(self, elements, start_angles):
        self.elements = elements
        self.start_angles = start_angles
        a0 = list(start_angles)
        for e in elements:
            e.prepare(tuple(a0))
            a0 = [a + d for a, d in zip(a0, e.totals())]
        self.s0 = np.concatenate([[0.0], np.cumsum([e.length for e in elements])])

    @property
    def length(self):
        return float(self.s0[-1])

    def angles(self, s):
        """(psi, theta, phi) each as (value, d/ds, d2/ds2) arrays at stations s.

        Inside heartline elements the derivatives are per heartline metre and
        the frame there comes from :meth:`Element.centerline_state` instead.
        """
        out = [[np.full_like(s, a0), np.zeros_like(s), np.zeros_like(s)]
               for a0 in self.start_angles]
        for e, s0 in zip(self.elements, self.s0[:-1]):
            if e.kind == "straight":
                continue
            x = s - s0
            inside = (x >= 0) & (x <= e.length)
            # Only stations at or after the element start are affected.
            sel = x >= 0
            if not np.any(sel):
                continue
            xs = e.u_of_x(x[sel]) if e.heartline > 0 else x[sel]
            prof = e.profiles(xs)
            for acc, (v, d1, d2) in zip(out, prof):
                acc[0][sel] += v
                m = inside[sel]
                d1 = np.where(m, d1, 0.0)
                d2 = np.where(m, d2, 0.0)
                acc[1][sel] += d1
                acc[2][sel] += d2
        return out

    def _heartline_parts(self, s):
        """(element, station mask, u) for stations inside heartline elements."""
        for e, s0 in zip(self.elements, self.s0[:-1]):
            if e.heartline > 0:
                m = (s >= s0) & (s <= s0 + e.length)
                if np.any(m):
                    yield e, m, e.u_of_x(s[m] - s0)

    def frame_and_rate(self, s):
        R, w, w1 = frame_from_angles(self.angles(s))
        for e, m, u in self._heartline_parts(s):
            R[m], w[m], w1[m] = e.centerline_state(u)
        return R, w, w1

    def tangent(self, s):
        (psi, _, _), (th, _, _), _ = self.angles(s)
        t = np.stack([np.cos(psi) * np.cos(th), np.sin(psi) * np.cos(th), np.sin(th)], 1)
        for e, m, u in self._heartline_parts(s):
            t[m] = e.centerline_state(u, with_rate_derivative=False)[0][:, :, 0]
        return t


def _knots(layout, r0, step):
    L = layout.length
    N = max(4, int(math.ceil(L / step)))
    h = L / N
    sk = np.arange(N + 1) * h
    _, wi = quad.gauss_legendre()
    sg = quad.points_in(sk[:-1], h).ravel()
    tg = layout.tangent(sg).reshape(N, wi.size, 3)
    incr = np.einsum("g,ngk->nk", wi * h / 2, tg)
    r = r0 + np.concatenate([np.zeros((1, 3)), np.cumsum(incr, axis=0)])
    R, w, w1 = layout.frame_and_rate(sk)
    t, n = R[:, :, 0], R[:, :, 2]
    # t' = R (0, w_n, -w_b), n' = R (w_b, -w_t, 0)
    r2 = np.einsum("nij,nj->ni", R, np.stack([0 * w[:, 0], w[:, 2], -w[:, 1]], 1))
    n1 = np.einsum("nij,nj->ni", R, np.stack([w[:, 1], -w[:, 0], 0 * w[:, 0]], 1))
    return h, dict(r=r, r1=t, r2=r2, n=n, n1=n1, w=w, w1=w1, R=R)


def _close(layout, close_with, source):
    """Adjust lengths of the ``close_with`` straights so the end meets the start."""
    names = {e.name: i for i, e in enumerate(layout.elements)}
    idx = []
    for j, c in enumerate(close_with):
        i = names.get(c) if isinstance(c, str) else c
        if not isinstance(i, int) or not 0 <= i < len(layout.elements):
            raise InputError(f"close_with[{j}] = {c!r}; expected the name or index of an element",
                             source=source, where=f"close_with[{j}]")
        if layout.elements[i].kind != "straight":
            raise InputError(f"close_with[{j}] = {c!r} is a {layout.elements[i].kind!r}; expected "
                             "a straight", source=source, where=f"close_with[{j}]")
        idx.append(i)
    _, wi = quad.gauss_legendre()
    for _ in range(2):  # the second pass only confirms (problem is linear)
        n_int = max(200, int(layout.length / 0.25))
        edges = np.linspace(0.0, layout.length, n_int + 1)
        sg = quad.points_in(edges[:-1], edges[1:] - edges[:-1]).ravel()
        wg = np.tile(wi, n_int) * (layout.length / n_int) / 2
        gap = np.sum(wg[:, None] * layout.tangent(sg), axis=0)
        dirs = np.array([layout.tangent(np.array([layout.s0[i] + layout.elements[i].length / 2]))[0]
                         for i in idx]).T
        if np.linalg.norm(gap) < 1e-11:
            break
        if np.linalg.matrix_rank(dirs, tol=1e-3) < 3:
            raise InputError(f"the circuit misses its start by {gap} m and close_with "
                             f"{list(close_with)!r} cannot close it: give three straights with "
                             "independent directions (two horizontal ones at different headings "
                             "and a sloped one)", source=source, where="close_with")
        dL = np.linalg.lstsq(dirs, -gap, rcond=None)[0]
        for i, d in zip(idx, dL):
            e = layout.elements[i]
            if e.length + d <= 0.5:
                raise InputError(f"closing the circuit needs straight {e.name!r} to be "
                                 f"{e.length + d:.3f} m long (at least 0.5 m); lengthen it or "
                                 "change the layout", source=source, where=f"{e.where}.length")
            e.length += d
        layout.__init__(layout.elements, layout.start_angles)


def build_knots(elements, *, gauge, rail_offset, rail_radius, start=None, closed=False,
                name="", drives=(), close_with=(), step=0.05, source=None):
    """Knots and metadata of a track from element tables (dicts); see the
    module docstring.

    Returns
    -------
    knots : Knots
    meta : dict
        The other arguments of :class:`~coaster_exudyn.tracks.track.Track`:
        ``gauge``, ``rail_offset``, ``rail_radius`` [m], ``name``,
        ``drives`` (resolved DriveSections), ``source``, ``element_extents``
        (element name -> (s_start, s_end) [m]). ``Track.from_elements`` and
        ``Track.from_file`` construct the track from them.
    """
    check_rails(gauge, rail_offset, rail_radius, source)
    if not isinstance(step, (int, float)) or not 0.001 <= step <= 1.0:
        raise InputError(f"step = {step!r}; expected 0.001 <= step <= 1 m", source=source,
                         where="step")
    elements = list(elements)
    if not elements:
        raise InputError("no elements; expected at least one", source=source, where="elements")
    r0, start_angles = parse_start(start, source)
    els = [parse_element(el, i, source) for i, el in enumerate(elements)]
    layout = Layout(els, start_angles)
    _check_loops_start_level(layout, source)
    if closed and close_with:
        _close(layout, close_with, source)
    h, k = _knots(layout, r0, step)
    if closed:
        _check_seam(k, source)
        k = {key: v[:-1] for key, v in k.items()}
    knots = Knots(h=h, closed=bool(closed), **{key: k[key] for key in
                                              ("r", "r1", "r2", "n", "n1", "w", "w1")})
    extents = {e.name: (float(s0), float(s0 + e.length))
               for e, s0 in zip(els, layout.s0[:-1])}
    return knots, dict(gauge=float(gauge), rail_offset=float(rail_offset),
                       rail_radius=float(rail_radius), name=str(name),
                       drives=resolve_drives(drives, extents, source),
                       source=None if source is None else str(source),
                       element_extents=extents)


def resolve_drives(drives, extents, source):
    """DriveSections from ``[[drive]]`` tables (by stations or by the names in
    ``extents``, element name -> (s_start, s_end) [m]); DriveSections pass."""
    out = []
    for i, d in enumerate(drives):
        if isinstance(d, DriveSection):
            out.append(d)
            continue
        r = Reader(d, f"drive[{i}]", source, _DRIVE_KEYS)
        kind = r.string("kind", set(DRIVE_KINDS))
        if r.has("element"):
            if r.has("s_start") or r.has("s_end"):
                raise r.error("give either element or s_start and s_end [m], not both",
                              "element")
            s_start, s_end = _element_stretch(r, extents)
        else:
            s_start = number(r, "s_start", "nonneg")
            s_end = number(r, "s_end", "positive")
        speed = number(r, "speed", "nonneg")
        force = number(r, "force", "positive")
        name = str(r.raw("name", f"{kind}{i}"))
        r.done()
        try:
            out.append(DriveSection(kind, s_start, s_end, speed, force, name))
        except InputError as exc:
            raise InputError(exc.detail, source=source, where=r.where) from None
    return out


def _element_stretch(r: Reader, extents: dict) -> tuple[float, float]:
    """(s_start, s_end) [m] of the element (or list of elements) a drive names."""
    names = r.raw("element")
    names = names if isinstance(names, list) else [names]
    for nm in names:
        if nm not in extents:
            raise r.error(f"element = {nm!r} is not an element name; known: "
                          f"{', '.join(extents)}", "element")
    return min(extents[nm][0] for nm in names), max(extents[nm][1] for nm in names)


def _check_loops_start_level(layout, source):
    """A loop is built for a level, unbanked start (its lateral offset is solved so)."""
    for e, s0 in zip(layout.elements, layout.s0[:-1]):
        if e.kind == "loop":
            (_, th, ph) = [a[0][0] for a in layout.angles(np.array([s0]))]
            if (abs(math.remainder(th, 2 * math.pi)) > 1e-9
                    or abs(math.remainder(ph, 2 * math.pi)) > 1e-9):
                raise InputError("a loop must start level and unbanked (pitch and roll 0); "
                                 "put a vertical curve before it", source=source,
                                 where=e.where)


def _check_seam(k, source):
    """The last knot of a closed circuit on its first (position, frame, rate)."""
    gap = np.linalg.norm(k["r"][-1] - k["r"][0])
    dR = np.max(np.abs(k["R"][-1] - k["R"][0]))
    dw = np.max(np.abs(k["w"][-1] - k["w"][0]))
    if gap > SEAM_TOL_POSITION or dR > SEAM_TOL_FRAME or dw > SEAM_TOL_RATE:
        raise InputError(
            f"closed = true but the circuit does not close: end misses the start by "
            f"{gap:.3g} m, frame by {dR:.3g}, rate by {dw:.3g} rad/m (tolerances "
            f"{SEAM_TOL_POSITION}, {SEAM_TOL_FRAME}, {SEAM_TOL_RATE}); total turn must be a "
            "multiple of 360 deg with pitch and roll back to the start, and close_with "
            "must name three straights", source=source, where="closed")

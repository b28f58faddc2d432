"""Angle profiles of track elements and the frame they give.

Geometry
--------
The frame is written with world angles heading psi(s), pitch theta(s) and
roll phi(s) (z-y-x Tait-Bryan sequence, pitch positive nose-up):

    R(s) = Rz(psi) Ry(-theta) Rx(phi),   t = (cos psi cos theta, sin psi cos theta, sin theta)

and r(s) = r0 + int_0^s t ds (Gauss-Legendre, 6 points per knot interval).
The angular rate in track axes (dR/ds = R [w]x) follows by differentiation:

    w_t = psi' sin theta + phi'
    w_b = -theta' cos phi + psi' cos theta sin phi
    w_n = theta' sin phi + psi' cos theta cos phi

Each element adds its own angle profile on its stretch of s. Rates of turn
(psi', theta') ramp in and out with the C1 smoothstep 3y^2 - 2y^3 over the
element's ``transition`` length [m] and angles that are held (bank, helix
climb) with the C2 smootherstep 10y^3 - 15y^4 + 6y^5, so curvature and roll
rate are continuous with continuous slope: w(s) is C1, position C3. These are
the transition curves of rail practice (cubic / "Bloss"-like ramps) written
for curvature; see e.g. Pombo and Ambrosio, IJVD 45(4), 2007, section 3, on
the need for curvature continuity in coaster tracks.

Heartline elements and automatic banking
----------------------------------------
Rolls, and curves or helices with ``heartline`` > 0, are built on their
heartline H(u) (u its arc length): the angle profiles above describe H and
its frame, and the centerline is c(u) = H(u) - h n(u). Because n is a unit
vector, dc/du = R_H (1 - h w_b, h w_t, 0) (rates per heartline metre) is
normal to n, so the centerline shares n exactly and its frame is the
heartline frame turned about n (see :meth:`Element.centerline_state`). The
element's length along the centerline follows from s(u) = int |dc/du| du.
The element ends have zero rates, so the centerline meets its neighbours
with the same position, frame and rate.

``curve`` and ``helix`` take ``bank = "auto"`` with ``design_speed`` [m/s]
(speed at the element start), ``heartline`` [m] (default 1.2) and
``max_roll_rate_deg`` [deg/m] (default 10): the roll at each point is the one
that makes a frictionless point mass at the heartline, at the design speed
(and the speed that energy gives it as the heartline climbs), feel no
lateral g. The turn rate ramps in and out with the shape
tan(phi_c P(y)) / tan(phi_c) (P the C2 smootherstep, phi_c the core's
steady bank, see :class:`BankShape`), so that on a level turn at the design
speed the roll itself follows a smootherstep: the least roll rate and roll
acceleration the transition allows (ramping the curvature instead puts the
roll where the curvature is small, atan being steepest there: a 26 m/s
helix of radius 22 m with 15 m transitions rolled at up to 13 deg/m with a
smootherstep curvature ramp, 8.7 deg/m with this shape, measured as w_t). Such an element is
longer than radius x angle + transition by 2 transition (1/2 - I), I the
shape's integral. A roll rate above ``max_roll_rate_deg`` is an error that
names the transition length that would meet it. This is heartline banking as in
coaster design practice (the rider's heart, not the rails, follows the
designed path; e.g. Pendrill, "Rollercoaster loop shapes", Physics
Education 40, 2005, on designing for the felt force).

Each :class:`Element` holds its kind, length and parameters (built by
:func:`coaster_exudyn.tracks.elements.parse_element`); the layout
(:mod:`.layout`) adds the elements' profiles along s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import G0
from ..errors import InputError
from . import quadrature as quad


def rate_ramp(x, L, Lt):
    """Rate shape g, its integral G and derivative g' on [0, L] (C1 ramps)."""
    x = np.clip(x, 0.0, L)
    if Lt <= 0.0:
        return np.ones_like(x), x.copy(), np.zeros_like(x)
    g = np.ones_like(x)
    G = Lt / 2 + (x - Lt)
    dg = np.zeros_like(x)
    a = x < Lt
    y = x[a] / Lt
    g[a] = 3 * y**2 - 2 * y**3
    G[a] = Lt * (y**3 - y**4 / 2)
    dg[a] = (6 * y - 6 * y**2) / Lt
    e = x > L - Lt
    y = (L - x[e]) / Lt
    g[e] = 3 * y**2 - 2 * y**3
    G[e] = (L - Lt) - Lt * (y**3 - y**4 / 2)
    dg[e] = -(6 * y - 6 * y**2) / Lt
    return g, G, dg


def rate_ramp5(x, L, Lt):
    """C2 rate shape g (smootherstep ramps) with integral G and g' on [0, L].

    Used where the rate itself enters a derivative of the frame rate: the roll
    rate of twisted elements (the centerline's curvature holds phi'') and the
    turn rate of auto-banked curves (the bank follows the curvature).
    """
    x = np.clip(x, 0.0, L)
    g = np.ones_like(x)
    G = Lt / 2 + (x - Lt)
    dg = np.zeros_like(x)
    a = x < Lt
    y = x[a] / Lt
    g[a] = 10 * y**3 - 15 * y**4 + 6 * y**5
    G[a] = Lt * (2.5 * y**4 - 3 * y**5 + y**6)
    dg[a] = (30 * y**2 - 60 * y**3 + 30 * y**4) / Lt
    e = x > L - Lt
    y = (L - x[e]) / Lt
    g[e] = 10 * y**3 - 15 * y**4 + 6 * y**5
    G[e] = (L - Lt) - Lt * (2.5 * y**4 - 3 * y**5 + y**6)
    dg[e] = -(30 * y**2 - 60 * y**3 + 30 * y**4) / Lt
    return g, G, dg


class BankShape:
    """Turn-rate ramp shape for auto banking: g(y) = tan(phi_c P(y)) / tan(phi_c).

    P is the C2 smootherstep. On a level curve at constant speed the bank
    that zeroes the lateral g is atan(v^2 kappa / g0) = phi_c P(y): the roll
    itself ramps as a smootherstep, so its rate and its acceleration stay
    as small as the transition allows (a curvature ramp of the same shape
    as the roll would put the roll's change where the curvature is small,
    atan being steepest there). The integral G(y) = int_0^y g is tabulated
    (6-point Gauss on 2000 intervals) and interpolated by cubic Hermite
    with g as its derivative.
    """

    def __init__(self, phi_c):
        self.phi_c = phi_c
        self.k = math.tan(phi_c)
        n = 2000
        yt = np.linspace(0.0, 1.0, n + 1)
        xi, wi = quad.gauss_legendre()
        yg = (yt[:-1, None] + (xi + 1) / (2 * n)).ravel()
        seg = self.g(yg).reshape(n, xi.size) @ wi / (2 * n)
        self._y, self._G = yt, np.concatenate([[0.0], np.cumsum(seg)])
        self._gt = self.g(yt)
        self.integral = float(self._G[-1])

    def g(self, y):
        P = 10 * y**3 - 15 * y**4 + 6 * y**5
        return np.tan(self.phi_c * P) / self.k

    def dg(self, y):
        P = 10 * y**3 - 15 * y**4 + 6 * y**5
        dP = 30 * y**2 - 60 * y**3 + 30 * y**4
        return self.phi_c * dP / np.cos(self.phi_c * P) ** 2 / self.k

    def G(self, y):
        yt, Gt, gt = self._y, self._G, self._gt
        i = np.clip(np.searchsorted(yt, y, side="right") - 1, 0, len(yt) - 2)
        hy = yt[1] - yt[0]
        t = (y - yt[i]) / hy
        return (Gt[i] * (2 * t**3 - 3 * t**2 + 1) + gt[i] * hy * (t**3 - 2 * t**2 + t)
                + Gt[i + 1] * (-2 * t**3 + 3 * t**2) + gt[i + 1] * hy * (t**3 - t**2))


def shape_ramp(x, L, Lt, shape):
    """Rate shape g, integral G and g' on [0, L] with the ramps of ``shape``."""
    x = np.clip(x, 0.0, L)
    I = shape.integral
    g = np.ones_like(x)
    G = Lt * I + (x - Lt)
    dg = np.zeros_like(x)
    a = x < Lt
    y = x[a] / Lt
    g[a], G[a], dg[a] = shape.g(y), Lt * shape.G(y), shape.dg(y) / Lt
    e = x > L - Lt
    y = (L - x[e]) / Lt
    g[e], G[e], dg[e] = shape.g(y), (L - 2 * Lt + 2 * Lt * I) - Lt * shape.G(y), -shape.dg(y) / Lt
    return g, G, dg


def hold_ramp(x, L, Lt):
    """Angle shape P (0 -> 1 -> 0) with P', P'' on [0, L] (C2 ramps)."""
    x = np.clip(x, 0.0, L)
    P = np.ones_like(x)
    dP = np.zeros_like(x)
    ddP = np.zeros_like(x)
    for mask, y, sgn in ((x < Lt, x / Lt, 1.0), (x > L - Lt, (L - x) / Lt, -1.0)):
        yy = y[mask]
        P[mask] = 10 * yy**3 - 15 * yy**4 + 6 * yy**5
        dP[mask] = sgn * (30 * yy**2 - 60 * yy**3 + 30 * yy**4) / Lt
        ddP[mask] = (60 * yy - 180 * yy**2 + 120 * yy**3) / Lt**2
    return P, dP, ddP


def stack33(*c):
    """(N, 3, 3) matrices from nine (N,) arrays of their entries, row by row."""
    return np.stack([np.stack(c[0:3], -1), np.stack(c[3:6], -1), np.stack(c[6:9], -1)], -2)


def rotation(psi, th, phi):
    """R = Rz(psi) Ry(-th) Rx(phi) for arrays of angles, (N, 3, 3)."""
    cps, sps = np.cos(psi), np.sin(psi)
    cth, sth = np.cos(th), np.sin(th)
    cph, sph = np.cos(phi), np.sin(phi)
    o, l = 0 * cps, 1 + 0 * cps
    Rz = stack33(cps, -sps, o, sps, cps, o, o, o, l)
    Ry = stack33(cth, o, -sth, o, l, o, sth, o, cth)
    Rx = stack33(l, o, o, o, cph, -sph, o, sph, cph)
    return Rz @ Ry @ Rx


def frame_from_angles(angles):
    """Frame R, rate w and w' (track axes) from [(a, a', a'')] of psi, theta, phi."""
    (psi, dpsi, ddpsi), (th, dth, ddth), (phi, dphi, ddphi) = angles
    cth, sth = np.cos(th), np.sin(th)
    cph, sph = np.cos(phi), np.sin(phi)
    R = rotation(psi, th, phi)
    wt = dpsi * sth + dphi
    wb = -dth * cph + dpsi * cth * sph
    wn = dth * sph + dpsi * cth * cph
    dwt = ddpsi * sth + dpsi * cth * dth + ddphi
    dwb = (-ddth * cph + dth * sph * dphi + ddpsi * cth * sph
           - dpsi * sth * dth * sph + dpsi * cth * cph * dphi)
    dwn = (ddth * sph + dth * cph * dphi + ddpsi * cth * cph
           - dpsi * sth * dth * cph - dpsi * cth * sph * dphi)
    return R, np.stack([wt, wb, wn], 1), np.stack([dwt, dwb, dwn], 1)


@dataclass
class Element:
    """One element with its local angle profiles (psi, theta, phi).

    Heartline elements (``heartline > 0``) are built on their heartline: the
    angle profiles describe the heartline path and frame as functions of the
    heartline arc length u in [0, ``span``]; the centerline lies ``heartline``
    below it along the up vector n, with length ``length`` (see
    :meth:`prepare` and :meth:`centerline_state`).
    """

    kind: str
    name: str
    length: float
    params: dict
    where: str
    source: object = None
    heartline: float = 0.0
    span: float = 0.0

    def __post_init__(self):
        if not self.span:
            self.span = self.length

    def profiles(self, x):
        """Local contributions [(a, a', a'') for psi, theta, phi] at x in [0, L].

        Beyond the element ends the caller masks derivatives; the angles are
        evaluated with x clipped, so they hold their final value after it.
        For heartline elements x is the heartline arc length u.
        """
        p, L = self.params, self.span
        z = np.zeros_like(x)
        zero = (z, z, z)
        k = self.kind
        if k == "straight":
            return zero, zero, zero
        if k == "roll":
            g, G, dg = rate_ramp5(x, L, p["transition"])
            rate = p["rate"]
            return zero, zero, (rate * G, rate * g, rate * dg)
        if k in ("curve", "vertical", "helix"):
            if p.get("auto"):
                g, G, dg = shape_ramp(x, L, p["transition"], p["shape"])
            else:
                g, G, dg = rate_ramp(x, L, p["transition"])
            rate = p["rate"]
            turn = (rate * G, rate * g, rate * dg)
            if k == "vertical":
                return zero, turn, zero
            if p["hold_roll"] or p.get("hold_pitch"):
                P, dP, ddP = hold_ramp(x, L, p["transition"])
            roll = (tuple(p["hold_roll"] * q for q in (P, dP, ddP)) if p["hold_roll"] else zero)
            pitch = (tuple(p["hold_pitch"] * q for q in (P, dP, ddP))
                     if p.get("hold_pitch") else zero)
            spl = p.get("auto_roll")
            if spl is not None:
                xc = np.clip(x, 0.0, L)
                roll = (spl(xc), spl(xc, 1), spl(xc, 2))
            return turn, pitch, roll
        if k == "loop":
            xc = np.clip(x, 0.0, L)
            kap = 1.0 / p["radius"]
            if p["shape"] == "circle":
                th, dth, ddth = kap * xc, np.full_like(xc, kap), z
            else:
                w = 2 * np.pi / L
                th = kap * (xc / 2 - np.sin(w * xc) / (2 * w))
                dth = kap * np.sin(np.pi * xc / L) ** 2
                ddth = kap * (w / 2) * np.sin(w * xc)
            a = p["a"]
            psi = (a * (1 - np.cos(th)) / 2, a * np.sin(th) * dth / 2,
                   a / 2 * (np.cos(th) * dth**2 + np.sin(th) * ddth))
            return psi, (th, dth, ddth), zero
        raise AssertionError(k)  # pragma: no cover

    def totals(self):
        """Angle changes (psi, theta, phi) across the whole element."""
        x = np.array([self.span])
        return tuple(float(c[0][0]) for c in self.profiles(x))

    # -------------------------------------------------- built on the heartline
    def _heartline_frame(self, a0, u):
        """Heartline frame R_H, rate w_H and w_H' per heartline metre at u."""
        prof = self.profiles(u)
        ang = [(a + v, d1, d2) for a, (v, d1, d2) in zip(a0, prof)]
        return frame_from_angles(ang)

    def prepare(self, a0):
        """Set up what depends on the start angles ``a0`` (psi, theta, phi) [rad].

        Auto bank: the roll that zeroes the lateral g at the heartline at the
        design speed. Heartline elements: the table s(u) of centerline length
        against heartline length, and the centerline length ``length``.
        """
        key = tuple(round(a, 15) for a in a0)
        if getattr(self, "_prepared", None) == key:
            return
        self._prepared = key
        if self.params.get("auto"):
            _auto_bank(self, a0)
        if self.heartline > 0:
            self._a0 = tuple(a0)
            _heartline_table(self)

    def u_of_x(self, x):
        """Heartline arc length u [m] at centerline distance x [m] from the start."""
        st, ut, qt = self._s_tab, self._u_tab, self._q_tab
        xc = np.clip(x, 0.0, st[-1])
        i = np.clip(np.searchsorted(st, xc, side="right") - 1, 0, len(st) - 2)
        hs = st[i + 1] - st[i]
        y = (xc - st[i]) / hs
        h00 = 2 * y**3 - 3 * y**2 + 1
        h10 = y**3 - 2 * y**2 + y
        h01 = -2 * y**3 + 3 * y**2
        h11 = y**3 - y**2
        return (h00 * ut[i] + h10 * hs / qt[i] + h01 * ut[i + 1] + h11 * hs / qt[i + 1])

    def centerline_state(self, u, *, with_rate_derivative=True):
        """Centerline frame R_c, rate w_c [rad/m] and w_c' [rad/m^2] per centerline metre.

        The centerline is c(u) = H(u) - h n(u) with H the heartline and n its up
        vector. With dn/du = R_H (w_b, -w_t, 0), dc/du = R_H (1 - h w_b, h w_t, 0)
        is normal to n, so the centerline frame shares n and is the heartline
        frame turned about n by alpha = atan2(h w_t, 1 - h w_b):
        R_c = R_H Rz(alpha), and R_c^T dR_c/du = Rz(alpha)^T w_H + alpha' e_z,
        divided by q = |dc/du| per centerline metre. w_c' is a central
        difference in u (step 1e-5 m: truncation ~1e-10 d3w/du3, rounding ~1e-11).
        """
        h = self.heartline
        R, w, w1 = self._heartline_frame(self._a0, u)
        A = 1.0 - h * w[:, 1]
        B = h * w[:, 0]
        q = np.sqrt(A * A + B * B)
        al = np.arctan2(B, A)
        dal = (A * h * w1[:, 0] + B * h * w1[:, 1]) / (q * q)
        ca, sa = np.cos(al), np.sin(al)
        Rz = stack33(ca, -sa, 0 * ca, sa, ca, 0 * ca, 0 * ca, 0 * ca, 1 + 0 * ca)
        Rc = R @ Rz
        wc = np.stack([ca * w[:, 0] + sa * w[:, 1], -sa * w[:, 0] + ca * w[:, 1],
                       w[:, 2] + dal], 1) / q[:, None]
        if not with_rate_derivative:
            return Rc, wc, q
        d = 1e-5
        wp = self.centerline_state(np.minimum(u + d, self.span), with_rate_derivative=False)[1]
        wm = self.centerline_state(np.maximum(u - d, 0.0), with_rate_derivative=False)[1]
        du = np.minimum(u + d, self.span) - np.maximum(u - d, 0.0)
        w1c = (wp - wm) / du[:, None] / q[:, None]
        return Rc, wc, w1c


def _heartline_table(e):
    """Centerline length s(u) on a fine heartline grid (6-point Gauss per interval)."""
    U, h = e.span, e.heartline
    n_int = max(400, int(math.ceil(U / 0.02)))
    ut = np.linspace(0.0, U, n_int + 1)
    _, wi = quad.gauss_legendre()
    hu = U / n_int
    ug = quad.points_in(ut[:-1], hu).ravel()
    _, w, _ = e._heartline_frame(e._a0, np.concatenate([ug, ut]))
    A = 1.0 - h * w[:, 1]
    if np.min(A) < 0.05:
        j = int(np.argmin(A))
        raise InputError(f"heartline = {h} m is too high for this element: the heartline "
                         f"curves towards the rails with radius {1 / max(w[j, 1], 1e-12):.3g} m "
                         "near its crest; expected a heartline height below about 0.95 times "
                         "the crest radius", source=e.source, where=f"{e.where}.heartline")
    q = np.sqrt(A * A + (h * w[:, 0]) ** 2)
    qg, qt = q[:len(ug)].reshape(n_int, wi.size), q[len(ug):]
    seg = qg @ wi * hu / 2
    e._u_tab = ut
    e._q_tab = qt
    e._s_tab = np.concatenate([[0.0], np.cumsum(seg)])
    e.length = float(e._s_tab[-1])


def _auto_bank(e, a0):
    """Roll profile phi(u) with zero lateral g at the heartline (point mass, design speed).

    The heartline path H(u) comes from the element's heading and pitch alone.
    A point mass on it at speed v feels f = v^2 dT/du + (dv/dt) T + g0 e_z per
    unit mass; the tangential term has no lateral part, so the roll that puts
    f in the (T, n) plane is phi = atan2(-f.b0, f.n0) in the frame (T, b0, n0)
    of the element's start roll. v^2 = v_d^2 - 2 g0 (z_H - z_H(0)) (energy,
    frictionless, from the design speed at the element start). phi is sampled
    every <= 0.02 m and interpolated by a clamped cubic spline (phi' = 0 at
    both ends, where the curvature ramps from zero).
    """
    p = e.params
    if abs(math.remainder(a0[2], 2 * math.pi)) > 1e-9:
        raise InputError(f"bank = \"auto\" needs an unbanked start (the track arrives with a "
                         f"roll of {math.degrees(a0[2]):.3g} deg); put it after an unbanked "
                         "element", source=e.source, where=f"{e.where}.bank")
    U = e.span
    n = max(2000, int(math.ceil(U / 0.02)))
    u = np.linspace(0.0, U, n + 1)
    p["auto_roll"] = None            # heading and pitch alone: the heartline path
    (psi, dpsi, _), (th, dth, _), _ = e.profiles(u)
    psi, th = psi + a0[0], th + a0[1]
    cps, sps, cth, sth = np.cos(psi), np.sin(psi), np.cos(th), np.sin(th)
    kap = (dpsi[:, None] * np.stack([-sps * cth, cps * cth, 0 * cps], 1)
           + dth[:, None] * np.stack([-cps * sth, -sps * sth, cth], 1))
    z = np.concatenate([[0.0], np.cumsum((sth[1:] + sth[:-1]) / 2 * np.diff(u))])
    v2 = p["design_speed"] ** 2 - 2 * G0 * z
    if np.min(v2) <= 0:
        raise InputError(f"design_speed = {p['design_speed']} m/s does not carry a point mass "
                         f"through this element (it climbs {z.max():.3g} m); expected at least "
                         f"{math.sqrt(2 * G0 * z.max()):.3g} m/s", source=e.source,
                         where=f"{e.where}.design_speed")
    f = v2[:, None] * kap + np.array([0.0, 0.0, G0])
    R = rotation(psi, th, np.full_like(psi, a0[2]))
    fb = np.einsum("ni,ni->n", f, R[:, :, 1])
    fn = np.einsum("ni,ni->n", f, R[:, :, 2])
    if np.min(fn) <= 0:
        raise InputError("bank = \"auto\" would bank beyond 90 deg here (the felt load points "
                         "away from the rails); use a larger radius or a lower design_speed",
                         source=e.source, where=f"{e.where}.design_speed")
    phi = np.arctan2(-fb, fn)
    from scipy.interpolate import CubicSpline
    spl = CubicSpline(u, phi, bc_type="clamped")
    rate = np.max(np.abs(spl(u, 1)))
    limit = math.radians(p["max_roll_rate_deg"])
    if rate > limit * (1 + 1e-9):
        need = p["transition"] * rate / limit
        raise InputError(f"the automatic bank rolls at up to {math.degrees(rate):.3g} deg/m, "
                         f"more than max_roll_rate_deg = {p['max_roll_rate_deg']:.3g}; lengthen "
                         f"transition to about {need:.3g} m or more (allowed up to the turn "
                         "length radius x angle) or lower design_speed", source=e.source,
                         where=f"{e.where}.transition")
    p["auto_roll"] = spl
    p["max_roll_rate"] = float(rate)


def solve_loop_offset(e, source):
    """Secant solve of the heading amplitude a giving the lateral exit offset."""
    target = e.params["offset"]
    if target == 0.0:
        return
    _, wi = quad.gauss_legendre()
    n_int = 2000
    edges = np.linspace(0.0, e.length, n_int + 1)
    xs = quad.points_in(edges[:-1], edges[1:] - edges[:-1]).ravel()
    ws = np.tile(wi, n_int) * (e.length / n_int) / 2

    def lateral(a):
        e.params["a"] = a
        (psi, _, _), (th, _, _), _ = e.profiles(xs)
        return float(np.sum(ws * np.sin(psi) * np.cos(th)))

    a0, y0 = 0.0, 0.0
    a1 = -target / (0.25 * e.length)
    y1 = lateral(a1)
    for _ in range(50):
        if abs(y1 - target) < 1e-12 * max(1.0, abs(target)):
            break
        a0, y0, a1 = a1, y1, a1 + (target - y1) * (a1 - a0) / (y1 - y0)
        y1 = lateral(a1)
    else:  # pragma: no cover
        raise InputError(f"loop lateral offset {target} m not reachable", source=source,
                         where=f"{e.where}.offset")
    if abs(a1) > 0.5:
        raise InputError(f"offset = {target} m needs a heading swing of {a1:.3g} rad; expected "
                         "an offset of at most about a tenth of the radius",
                         source=source, where=f"{e.where}.offset")
    e.params["a"] = a1

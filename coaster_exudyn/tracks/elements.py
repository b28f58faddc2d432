"""Track element builder: straights, curves, vertical curves, helices, loops, rolls.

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

Elements (keys; lengths in m, angles in degrees as the key names say)
---------------------------------------------------------------------
``straight``: ``length``.
``curve`` (horizontal when level): ``radius``, ``angle_deg`` (+ left,
  - right), ``bank_deg`` (inward bank, >= 0 banks towards the centre),
  ``transition``. Length = radius |angle| + transition.
``vertical`` / ``valley`` / ``crest``: ``radius``, ``angle_deg`` (pitch
  change; signed for ``vertical``, + nose up; a magnitude for ``valley``
  (up) and ``crest`` (down)), ``transition``.
``helix``: ``radius`` (horizontal), ``turns`` (+ left), ``pitch`` (rise per
  turn, - down), ``bank_deg`` (inward), ``transition`` (pitch, bank and
  turn rate all ramp over it).
``loop``: ``radius`` (radius at the top), ``offset`` (lateral shift of the
  exit, + left, solved at build time), ``shape``: ``"clothoid"`` (default;
  curvature sin^2(pi x / L) / radius with L = 4 pi radius, zero at entry and
  exit like a clothoid loop) or ``"circle"``. The lateral shift comes from a
  heading term psi = a (1 - cos theta)/2 that returns to zero at the exit;
  ``a`` is solved by the secant method. A loop must start level and
  unbanked.
``heartline_roll``: a roll about a straight axis ``heartline`` [m] (default
  1.2) above the rails, along the incoming direction: the rider's heart moves
  on a straight line while the track twists around it. ``roll_deg``
  (default 360; + right-handed about the direction of travel, the left rail
  rises first), and either ``length`` [m] (along the axis, transitions
  included) or ``roll_rate_deg`` [deg/m of axis] (the constant core rate);
  ``transition`` [m] (default a fifth of the length): the roll rate ramps in
  and out with the C2 smootherstep, so the centerline's curvature (which
  holds phi'') is C1.
``corkscrew``: the same roll about an axis ``radius`` [m] above the rails: a
  helical inversion whose centerline winds around the axis at that radius
  with the riders' heads towards it; ``length`` or ``pitch`` [m of axis per
  360 deg of the core rate], ``roll_deg``, ``transition``. The centerline of
  its core is a helix of radius ``radius`` and pitch ``pitch``: curvature
  R/(R^2 + c^2), torsion (= roll rate w_t) c/(R^2 + c^2), c = pitch/(2 pi).
Every element takes an optional ``name`` (used by drives and ``close_with``).

Heartline elements and automatic banking
----------------------------------------
Rolls, and curves or helices with ``heartline`` > 0, are built on their
heartline H(u) (u its arc length): the angle profiles above describe H and
its frame, and the centerline is c(u) = H(u) - h n(u). Because n is a unit
vector, dc/du = R_H (1 - h w_b, h w_t, 0) (rates per heartline metre) is
normal to n, so the centerline shares n exactly and its frame is the
heartline frame turned about n (see ``_Element.centerline_state``). The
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
steady bank, see ``_BankShape``), so that on a level turn at the design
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import G0
from ..errors import InputError, read_toml
from ..schema import REQUIRED, Range, Reader
from .drives import DRIVE_KINDS, DriveSection
from . import quadrature as quad
from .knots import Knots, check_rails

_COMMON = {"type", "name"}
_KEYS = {
    "straight": {"length"},
    "curve": {"radius", "angle_deg", "bank_deg", "transition"},
    "vertical": {"radius", "angle_deg", "transition"},
    "valley": {"radius", "angle_deg", "transition"},
    "crest": {"radius", "angle_deg", "transition"},
    "helix": {"radius", "turns", "pitch", "bank_deg", "transition"},
    "loop": {"radius", "offset", "shape"},
    "heartline_roll": {"length", "roll_rate_deg", "roll_deg", "heartline", "transition"},
    "corkscrew": {"radius", "length", "pitch", "roll_deg", "transition"},
}
_BANK_KEYS = {"bank", "design_speed", "heartline", "max_roll_rate_deg"}
for _k in ("curve", "helix"):
    _KEYS[_k] = _KEYS[_k] | _BANK_KEYS
_REQUIRED = {
    "straight": {"length"},
    "curve": {"radius", "angle_deg"},
    "vertical": {"radius", "angle_deg"},
    "valley": {"radius", "angle_deg"},
    "crest": {"radius", "angle_deg"},
    "helix": {"radius", "turns", "pitch"},
    "loop": {"radius"},
    "heartline_roll": set(),
    "corkscrew": {"radius"},
}
_START_KEYS = {"position", "heading_deg", "pitch_deg", "roll_deg"}
#: Default transition length [m] (capped by the element's own turn length).
DEFAULT_TRANSITION = 12.0
#: Default heartline height above the rails [m] for rolls and auto banking: a
#: seated rider's heart about 1.1-1.3 m above the running surface.
DEFAULT_HEARTLINE = 1.2
MAX_HEARTLINE = 5.0
#: Largest roll rate an automatic bank may reach unless the element says
#: otherwise [deg/m]; real heartline rolls run 7-9 deg/m (360 deg in 40-50 m).
DEFAULT_MAX_ROLL_RATE_DEG = 10.0
#: Largest core roll rate of a heartline roll or corkscrew [deg/m].
MAX_ROLL_RATE_DEG = 30.0
MIN_CORKSCREW_RADIUS = 1.0
MAX_CORKSCREW_RADIUS = 30.0

# Position closure [m], frame closure [-] and rate closure [rad/m] accepted at
# the seam of a closed circuit: the linear closure solve reaches ~1e-10 m; a
# larger gap means angles that do not close (a design error).
SEAM_TOL_POSITION = 1e-6
SEAM_TOL_FRAME = 1e-8
SEAM_TOL_RATE = 1e-8


# ---------------------------------------------------------------- profiles
def _rate_ramp(x, L, Lt):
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


def _rate_ramp5(x, L, Lt):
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


class _BankShape:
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


def _shape_ramp(x, L, Lt, shape):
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


def _hold_ramp(x, L, Lt):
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


@dataclass
class _Element:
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
            g, G, dg = _rate_ramp5(x, L, p["transition"])
            rate = p["rate"]
            return zero, zero, (rate * G, rate * g, rate * dg)
        if k in ("curve", "vertical", "helix"):
            if p.get("auto"):
                g, G, dg = _shape_ramp(x, L, p["transition"], p["shape"])
            else:
                g, G, dg = _rate_ramp(x, L, p["transition"])
            rate = p["rate"]
            turn = (rate * G, rate * g, rate * dg)
            if k == "vertical":
                return zero, turn, zero
            if p["hold_roll"] or p.get("hold_pitch"):
                P, dP, ddP = _hold_ramp(x, L, p["transition"])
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
        return _frame_from_angles(ang)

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
        Rz = _stack33(ca, -sa, 0 * ca, sa, ca, 0 * ca, 0 * ca, 0 * ca, 1 + 0 * ca)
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
    R = _rotation(psi, th, np.full_like(psi, a0[2]))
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


#: Units of the numbers of track files, for the schema reader's messages.
_UNITS = {"length": "[m]", "radius": "[m]", "offset": "[m]", "turns": "[-]", "pitch": "[m]",
          "angle_deg": "[deg]", "transition": "[m]", "design_speed": "[m/s]",
          "max_roll_rate_deg": "[deg/m]", "bank_deg": "[deg]", "heartline": "[m]",
          "roll_deg": "[deg]", "s_start": "[m]", "s_end": "[m]", "speed": "[m/s]",
          "force": "[N]", "yaw_deg": "[deg]", "pitch_deg": "[deg]"}


def _num(el, key, where, source, rng: str = "any", *, default=None):
    """The number ``el[key]`` through the schema reader; ``rng`` is "any",
    "positive" (> 0) or "nonneg" (>= 0), with the key's unit."""
    lo_open = rng == "positive"
    lo = -math.inf if rng == "any" else 0.0
    return Reader(el, where, source).number(
        key, Range(lo, math.inf, lo_open=lo_open, unit=_UNITS.get(key, "")),
        default=REQUIRED if default is None else default)


def _parse_element(el, i, source):
    where = f"elements[{i}]"
    if not isinstance(el, dict):
        raise InputError(f"expected a table with a 'type' key, got {el!r}", source=source,
                         where=where)
    kind = el.get("type")
    if kind not in _KEYS:
        raise InputError(f"unknown element type {kind!r}; expected one of "
                         f"{', '.join(sorted(_KEYS))}", source=source, where=f"{where}.type")
    allowed = _KEYS[kind] | _COMMON
    for key in el:
        if key not in allowed:
            raise InputError(f"unknown key {key!r} for a {kind!r} element; allowed: "
                             f"{', '.join(sorted(allowed))}", source=source, where=f"{where}.{key}")
    for key in _REQUIRED[kind]:
        if key not in el:
            raise InputError(f"missing key {key!r} for a {kind!r} element", source=source,
                             where=f"{where}.{key}")
    name = str(el.get("name", f"{kind}{i}"))
    if kind == "straight":
        length = _num(el, "length", where, source, "positive")
        return _Element(kind, name, length, {}, where, source)
    if kind in ("heartline_roll", "corkscrew"):
        return _parse_roll(el, kind, name, where, source)
    radius = _num(el, "radius", where, source, "positive")
    if kind == "loop":
        shape = el.get("shape", "clothoid")
        if shape not in ("clothoid", "circle"):
            raise InputError(f"shape = {shape!r}; expected 'clothoid' or 'circle'",
                             source=source, where=f"{where}.shape")
        offset = _num(el, "offset", where, source, default=0.0)
        length = (4 if shape == "clothoid" else 2) * np.pi * radius
        e = _Element(kind, name, length, {"radius": radius, "shape": shape, "a": 0.0,
                                          "offset": offset}, where, source)
        _solve_loop_offset(e, source)
        return e
    if kind == "helix":
        turns = _num(el, "turns", where, source)
        if turns == 0:
            raise InputError("turns = 0; expected a nonzero number of turns (+ left, - right)",
                             source=source, where=f"{where}.turns")
        pitch = _num(el, "pitch", where, source)
        climb = math.atan2(pitch, 2 * math.pi * radius)
        total = 2 * math.pi * abs(turns)
        rate = math.copysign(math.cos(climb) / radius, turns)
        bank = _bank(el, where, source)
        hold_pitch = climb
    elif kind == "curve":
        ang = math.radians(_num(el, "angle_deg", where, source))
        if ang == 0:
            raise InputError("angle_deg = 0; expected a nonzero turn (+ left, - right)",
                             source=source, where=f"{where}.angle_deg")
        total, rate = abs(ang), math.copysign(1.0 / radius, ang)
        bank = _bank(el, where, source)
        hold_pitch = 0.0
    else:
        ang = _num(el, "angle_deg", where, source)
        if kind != "vertical" and ang < 0:
            raise InputError(f"angle_deg = {ang}; a {kind} takes the magnitude (>= 0), "
                             "the direction comes from the type", source=source,
                             where=f"{where}.angle_deg")
        ang = math.radians(ang) * (-1.0 if kind == "crest" else 1.0)
        if ang == 0:
            raise InputError("angle_deg = 0; expected a nonzero pitch change", source=source,
                             where=f"{where}.angle_deg")
        total, rate, bank, hold_pitch = abs(ang), math.copysign(1.0 / radius, ang), 0.0, 0.0
        kind = "vertical"
    turn_len = total / abs(rate)
    Lt = _num(el, "transition", where, source, "nonneg",
              default=min(DEFAULT_TRANSITION, turn_len))
    if Lt > turn_len * (1 + 1e-12):
        raise InputError(f"transition = {Lt} m is longer than the turn itself "
                         f"({turn_len:.6g} m = radius x angle); expected <= {turn_len:.6g} m",
                         source=source, where=f"{where}.transition")
    auto = bank == "auto"
    if (auto or bank or hold_pitch) and Lt == 0:
        raise InputError("bank or helix climb needs transition > 0 [m] to ramp in and out",
                         source=source, where=f"{where}.transition")
    if not auto and abs(bank) >= math.pi / 2:
        raise InputError(f"bank_deg = {math.degrees(bank)}; expected |bank_deg| < 90",
                         source=source, where=f"{where}.bank_deg")
    # inward bank: a left turn (rate > 0) rolls right-hand negative about t
    hold_roll = -math.copysign(bank, rate) if (bank and not auto) else 0.0
    params = {"rate": rate, "transition": Lt, "hold_roll": hold_roll, "hold_pitch": hold_pitch}
    heartline = 0.0
    length = turn_len + Lt
    if auto:
        params["auto"] = True
        params["design_speed"] = _num(el, "design_speed", where, source, "positive")
        # the steady bank of the core sets the shape of the curvature ramps
        kap_h = abs(rate) * math.cos(hold_pitch)
        phi_c = max(math.atan(params["design_speed"] ** 2 * kap_h / G0), 1e-3)
        params["shape"] = _BankShape(phi_c)
        length = turn_len + 2 * Lt * (1.0 - params["shape"].integral)
        params["max_roll_rate_deg"] = _num(el, "max_roll_rate_deg", where, source,
                                           "positive", default=DEFAULT_MAX_ROLL_RATE_DEG)
        heartline = _heartline(el, where, source, DEFAULT_HEARTLINE)
    elif "heartline" in el:
        heartline = _heartline(el, where, source, 0.0)
    for key in ("design_speed", "max_roll_rate_deg"):
        if key in el and not auto:
            raise InputError(f"{key} is used with bank = \"auto\" only", source=source,
                             where=f"{where}.{key}")
    return _Element(kind, name, length, params, where, source, heartline=heartline)


def _bank(el, where, source):
    """Inward bank [rad] from ``bank_deg``, or ``"auto"`` from ``bank = "auto"``."""
    if "bank" in el:
        if el["bank"] != "auto":
            raise InputError(f"bank = {el['bank']!r}; expected \"auto\" (or give bank_deg "
                             "[deg] instead)", source=source, where=f"{where}.bank")
        if "bank_deg" in el:
            raise InputError("give either bank = \"auto\" or bank_deg, not both",
                             source=source, where=f"{where}.bank_deg")
        return "auto"
    return math.radians(_num(el, "bank_deg", where, source, default=0.0))


def _heartline(el, where, source, default):
    h = _num(el, "heartline", where, source, "nonneg", default=default)
    if h > MAX_HEARTLINE:
        raise InputError(f"heartline = {h} m; expected 0 <= heartline <= {MAX_HEARTLINE} m",
                         source=source, where=f"{where}.heartline")
    return h


def _parse_roll(el, kind, name, where, source):
    """A heartline roll or a corkscrew: a roll about a straight axis (see module doc)."""
    roll = _num(el, "roll_deg", where, source, default=360.0)
    if not 0 < abs(roll) <= 720:
        raise InputError(f"roll_deg = {roll}; expected 0 < |roll_deg| <= 720 (+ rolls "
                         "right-handed about the direction of travel, left rail up first)",
                         source=source, where=f"{where}.roll_deg")
    roll = math.radians(roll)
    if kind == "heartline_roll":
        h = _heartline(el, where, source, DEFAULT_HEARTLINE)
        rate_key = "roll_rate_deg"
    else:
        h = _num(el, "radius", where, source, "positive")
        if not MIN_CORKSCREW_RADIUS <= h <= MAX_CORKSCREW_RADIUS:
            raise InputError(f"radius = {h} m; expected {MIN_CORKSCREW_RADIUS} <= radius <= "
                             f"{MAX_CORKSCREW_RADIUS} m", source=source, where=f"{where}.radius")
        rate_key = "pitch"
    given = [k for k in ("length", rate_key) if k in el]
    if len(given) != 1:
        raise InputError(f"give exactly one of length [m] and {rate_key} "
                         f"({'deg/m' if rate_key == 'roll_rate_deg' else 'm per turn'})",
                         source=source, where=f"{where}.{given[-1] if given else 'length'}")
    if "length" in el:
        U = _num(el, "length", where, source, "positive")
        Lt = _num(el, "transition", where, source, "positive", default=0.2 * U)
        if not Lt <= U / 2:
            raise InputError(f"transition = {Lt} m; expected 0 < transition <= length / 2 = "
                             f"{U / 2:.6g} m", source=source, where=f"{where}.transition")
        rate = abs(roll) / (U - Lt)
    else:
        if rate_key == "roll_rate_deg":
            rate = math.radians(_num(el, rate_key, where, source, "positive"))
        else:
            rate = 2 * math.pi / _num(el, rate_key, where, source, "positive")
        core = abs(roll) / rate
        Lt = _num(el, "transition", where, source, "positive", default=0.25 * core)
        if not Lt <= core:
            raise InputError(f"transition = {Lt} m; expected 0 < transition <= the roll's "
                             f"constant-rate length {core:.6g} m", source=source,
                             where=f"{where}.transition")
        U = core + Lt
    if not rate <= math.radians(MAX_ROLL_RATE_DEG):
        raise InputError(f"the roll rate is {math.degrees(rate):.3g} deg/m; expected at most "
                         f"{MAX_ROLL_RATE_DEG} deg/m (lengthen the element)", source=source,
                         where=f"{where}.{given[0]}")
    params = {"rate": math.copysign(rate, roll), "transition": Lt, "roll": roll}
    return _Element("roll", name, U, params, where, source, heartline=h, span=U)


def _solve_loop_offset(e, source):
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


# ------------------------------------------------------------------ geometry
def _parse_start(start, source):
    start = dict(start or {})
    for key in start:
        if key not in _START_KEYS:
            raise InputError(f"unknown key {key!r}; allowed: {', '.join(sorted(_START_KEYS))}",
                             source=source, where=f"start.{key}")
    pos = start.get("position", (0.0, 0.0, 0.0))
    try:
        pos = np.array(pos, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise InputError(f"position = {pos!r}; expected three numbers [m]", source=source,
                         where="start.position") from None
    if not np.all(np.isfinite(pos)):
        raise InputError(f"position = {pos!r}; expected finite numbers", source=source,
                         where="start.position")
    ang = [math.radians(_num(start, k, "start", source, default=0.0))
           for k in ("heading_deg", "pitch_deg", "roll_deg")]
    return pos, ang


def _rotation(psi, th, phi):
    """R = Rz(psi) Ry(-th) Rx(phi) for arrays of angles, (N, 3, 3)."""
    cps, sps = np.cos(psi), np.sin(psi)
    cth, sth = np.cos(th), np.sin(th)
    cph, sph = np.cos(phi), np.sin(phi)
    o, l = 0 * cps, 1 + 0 * cps
    Rz = _stack33(cps, -sps, o, sps, cps, o, o, o, l)
    Ry = _stack33(cth, o, -sth, o, l, o, sth, o, cth)
    Rx = _stack33(l, o, o, o, cph, -sph, o, sph, cph)
    return Rz @ Ry @ Rx


def _frame_from_angles(angles):
    """Frame R, rate w and w' (track axes) from [(a, a', a'')] of psi, theta, phi."""
    (psi, dpsi, ddpsi), (th, dth, ddth), (phi, dphi, ddphi) = angles
    cth, sth = np.cos(th), np.sin(th)
    cph, sph = np.cos(phi), np.sin(phi)
    R = _rotation(psi, th, phi)
    wt = dpsi * sth + dphi
    wb = -dth * cph + dpsi * cth * sph
    wn = dth * sph + dpsi * cth * cph
    dwt = ddpsi * sth + dpsi * cth * dth + ddphi
    dwb = (-ddth * cph + dth * sph * dphi + ddpsi * cth * sph
           - dpsi * sth * dth * sph + dpsi * cth * cph * dphi)
    dwn = (ddth * sph + dth * cph * dphi + ddpsi * cth * cph
           - dpsi * sth * dth * cph - dpsi * cth * sph * dphi)
    return R, np.stack([wt, wb, wn], 1), np.stack([dwt, dwb, dwn], 1)


class _Layout:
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
        the frame there comes from :meth:`_Element.centerline_state` instead.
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
        R, w, w1 = _frame_from_angles(self.angles(s))
        for e, m, u in self._heartline_parts(s):
            R[m], w[m], w1[m] = e.centerline_state(u)
        return R, w, w1

    def tangent(self, s):
        (psi, _, _), (th, _, _), _ = self.angles(s)
        t = np.stack([np.cos(psi) * np.cos(th), np.sin(psi) * np.cos(th), np.sin(th)], 1)
        for e, m, u in self._heartline_parts(s):
            t[m] = e.centerline_state(u, with_rate_derivative=False)[0][:, :, 0]
        return t


def _stack33(*c):
    return np.stack([np.stack(c[0:3], -1), np.stack(c[3:6], -1), np.stack(c[6:9], -1)], -2)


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
    r0, start_angles = _parse_start(start, source)
    els = [_parse_element(el, i, source) for i, el in enumerate(elements)]
    layout = _Layout(els, start_angles)
    # a loop is built for a level, unbanked start (its lateral offset is solved so)
    for e, s0 in zip(els, layout.s0[:-1]):
        if e.kind == "loop":
            (_, th, ph) = [a[0][0] for a in layout.angles(np.array([s0]))]
            if (abs(math.remainder(th, 2 * math.pi)) > 1e-9
                    or abs(math.remainder(ph, 2 * math.pi)) > 1e-9):
                raise InputError("a loop must start level and unbanked (pitch and roll 0); "
                                 "put a vertical curve before it", source=source,
                                 where=e.where)
    if closed and close_with:
        _close(layout, close_with, source)
    h, k = _knots(layout, r0, step)
    if closed:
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
        k = {key: v[:-1] for key, v in k.items()}
    knots = Knots(h=h, closed=bool(closed), **{key: k[key] for key in
                                              ("r", "r1", "r2", "n", "n1", "w", "w1")})
    extents = {e.name: (float(s0), float(s0 + e.length))
               for e, s0 in zip(els, layout.s0[:-1])}
    return knots, dict(gauge=float(gauge), rail_offset=float(rail_offset),
                       rail_radius=float(rail_radius), name=str(name),
                       drives=_resolve_drives(drives, extents, source),
                       source=None if source is None else str(source),
                       element_extents=extents)


# ---------------------------------------------------------------------- TOML
_TOP_KEYS = {"name", "gauge", "rail_offset", "rail_radius", "closed", "close_with", "step",
             "start", "elements", "drive"}
_DRIVE_KEYS = {"kind", "name", "s_start", "s_end", "element", "speed", "force"}


def _resolve_drives(drives, extents, source):
    """DriveSections from ``[[drive]]`` tables (by stations or by the names in
    ``extents``, element name -> (s_start, s_end) [m])."""
    out = []
    for i, d in enumerate(drives):
        if isinstance(d, DriveSection):
            out.append(d)
            continue
        where = f"drive[{i}]"
        if not isinstance(d, dict):
            raise InputError(f"expected a table, got {d!r}", source=source, where=where)
        for key in d:
            if key not in _DRIVE_KEYS:
                raise InputError(f"unknown key {key!r}; allowed: {', '.join(sorted(_DRIVE_KEYS))}",
                                 source=source, where=f"{where}.{key}")
        kind = d.get("kind")
        if kind not in DRIVE_KINDS:
            raise InputError(f"kind = {kind!r}; expected one of {', '.join(DRIVE_KINDS)}",
                             source=source, where=f"{where}.kind")
        if "element" in d:
            names = d["element"] if isinstance(d["element"], list) else [d["element"]]
            ext = extents
            for nm in names:
                if nm not in ext:
                    raise InputError(f"element = {nm!r} is not an element name; known: "
                                     f"{', '.join(ext)}", source=source, where=f"{where}.element")
            s_start = min(ext[nm][0] for nm in names)
            s_end = max(ext[nm][1] for nm in names)
        else:
            s_start = _num(d, "s_start", where, source, "nonneg")
            s_end = _num(d, "s_end", where, source, "positive")
        speed = _num(d, "speed", where, source, "nonneg")
        force = _num(d, "force", where, source, "positive")
        name = str(d.get("name", f"{kind}{i}"))
        try:
            out.append(DriveSection(kind, s_start, s_end, speed, force, name))
        except InputError as exc:
            raise InputError(exc.detail, source=source, where=where) from None
    return out


_NL2_TOP_KEYS = {"name", "nl2", "gauge", "rail_offset", "rail_radius", "closed", "close", "step",
                 "drive", "region"}
_REGION_KEYS = {"name", "s_start", "s_end"}


def _nl2_knots_from_toml(path, data, overrides):
    """A TOML file that wraps a NoLimits 2 export: ``nl2 = "layout.csv"``.

    Keys: ``nl2`` (the CSV, relative to the TOML file), rails (``gauge``,
    ``rail_offset``, ``rail_radius``), ``closed`` (default: detected),
    ``close = "straight"`` (close an open export with a straight), ``step``
    [m] (knot spacing, default 0.1), ``[[region]]`` tables (``name``,
    ``s_start``, ``s_end`` [m]) naming stretches of the layout as elements
    do (drives, scenarios and windows take the names), and ``[[drive]]``
    tables as in element builds (by ``s_start``/``s_end`` or a region name
    in ``element``).
    """
    from .nl2 import knots_from_nl2_csv
    for key in data:
        if key not in _NL2_TOP_KEYS:
            raise InputError(f"unknown key {key!r} in a track file that wraps an NL2 export; "
                             f"allowed: {', '.join(sorted(_NL2_TOP_KEYS))}", source=path,
                             where=key)
    csv = data["nl2"]
    if not isinstance(csv, str) or not csv:
        raise InputError(f"nl2 = {csv!r}; expected the CSV file name (relative to this file)",
                         source=path, where="nl2")
    csv_path = (path.parent / csv)
    if not csv_path.is_file():
        raise InputError(f"nl2 = {csv!r}: no such file {csv_path}", source=path, where="nl2")
    closed = data.get("closed")
    if closed is not None and not isinstance(closed, bool):
        raise InputError(f"closed = {closed!r}; expected true or false", source=path,
                         where="closed")
    step = data.get("step", 0.1)
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not 0.01 <= step <= 1.0:
        raise InputError(f"step = {step!r}; expected 0.01 <= step <= 1 m", source=path,
                         where="step")
    if data.get("close", "straight") != "straight":
        raise InputError(f"close = {data['close']!r}; expected \"straight\" (or leave it out)",
                         source=path, where="close")
    rails = {k: data[k] for k in ("gauge", "rail_offset", "rail_radius") if k in data}
    rails.update(overrides)
    knots, meta = knots_from_nl2_csv(csv_path, closed=closed, step=step,
                                     name=data.get("name", path.stem), close=data.get("close"),
                                     **rails)
    length = knots.h * knots.n_intervals
    regions = {}
    for i, reg in enumerate(data.get("region", [])):
        where = f"region[{i}]"
        if not isinstance(reg, dict):
            raise InputError(f"expected a table, got {reg!r}", source=path, where=where)
        for key in reg:
            if key not in _REGION_KEYS:
                raise InputError(f"unknown key {key!r}; allowed: {', '.join(sorted(_REGION_KEYS))}",
                                 source=path, where=f"{where}.{key}")
        if "name" not in reg or not isinstance(reg["name"], str):
            raise InputError("missing name (a string)", source=path, where=f"{where}.name")
        a = _num(reg, "s_start", where, path, "nonneg")
        b = _num(reg, "s_end", where, path, "positive")
        if not a < b <= length + 1e-9:
            raise InputError(f"[{a}, {b}] m; expected s_start < s_end <= the track length "
                             f"{length:.6g} m", source=path, where=f"{where}.s_end")
        if reg["name"] in regions:
            raise InputError(f"region {reg['name']!r} named twice", source=path,
                             where=f"{where}.name")
        regions[reg["name"]] = (a, b)
    meta.update(source=str(path), element_extents=regions,
                drives=_resolve_drives(data.get("drive", []), regions, path))
    return knots, meta


def read_track_toml(path, **overrides):
    """Knots and metadata (see :func:`build_knots`) of a TOML track: an
    element build (``[[elements]]``, ``[[drive]]``, ``start``) or a wrapped
    NoLimits 2 export (``nl2 = "file.csv"``, see :func:`_nl2_knots_from_toml`).
    ``Track.from_file`` constructs the track."""
    path = Path(path)
    data = read_toml(path, "track file")
    if "nl2" in data:
        return _nl2_knots_from_toml(path, data, overrides)
    for key in data:
        if key not in _TOP_KEYS:
            raise InputError(f"unknown key {key!r}; allowed: {', '.join(sorted(_TOP_KEYS))}",
                             source=path, where=key)
    if "elements" not in data or not isinstance(data["elements"], list):
        raise InputError("missing [[elements]] tables", source=path, where="elements")
    kw = dict(gauge=data.get("gauge", 1.1), rail_offset=data.get("rail_offset", 0.0),
              rail_radius=data.get("rail_radius", 0.0254), start=data.get("start"),
              closed=data.get("closed", False), name=data.get("name", path.stem),
              drives=data.get("drive", []), close_with=data.get("close_with", []),
              step=data.get("step", 0.05))
    if not isinstance(kw["closed"], bool):
        raise InputError(f"closed = {kw['closed']!r}; expected true or false", source=path,
                         where="closed")
    kw.update(overrides)
    return build_knots(data["elements"], source=path, **kw)

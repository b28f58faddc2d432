"""Twisted elements (heartline roll, corkscrew) and heartline auto banking.

Known answers: a heartline roll keeps the heart point on a straight line; a
corkscrew's core is a circular helix about its axis (curvature and torsion
in closed form); on an auto-banked turn a point mass at the heartline at the
design speed feels no lateral g.
"""
import math

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.tracks import Track
from coaster_exudyn.tracks.pointmass import point_mass_ride

HEADING, PITCH = 30.0, -20.0     # [deg] a pitched, turned start: the roll axis is general


def _axis():
    ps, th = math.radians(HEADING), math.radians(PITCH)
    return np.array([math.cos(ps) * math.cos(th), math.sin(ps) * math.cos(th), math.sin(th)])


def _build(el, **kw):
    els = [{"type": "straight", "length": 10.0}, dict(el, name="twist"),
           {"type": "straight", "length": 10.0}]
    return Track.from_elements(els, start={"heading_deg": HEADING, "pitch_deg": PITCH}, **kw)


ROLL = {"type": "heartline_roll", "roll_rate_deg": 8.0, "heartline": 1.2}
CORK = {"type": "corkscrew", "radius": 9.0, "pitch": 60.0}


@pytest.mark.parametrize("el", [ROLL, CORK], ids=["heartline_roll", "corkscrew"])
def test_frame_orthonormal_and_unit_speed(el):
    tr = _build(el)
    s = np.linspace(0.0, tr.length, 4001)
    R = tr.frame(s)
    # frames are built by Gram-Schmidt: orthonormal to rounding
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)
    # |dr/ds| = 1: the quintic Hermite of unit knot tangents; 1e-9 is the
    # interpolation error at h = 0.05 m with curvature rates of ~0.02 1/m^2
    np.testing.assert_allclose(np.linalg.norm(tr.position(s, der=1), axis=1), 1.0, atol=1e-9)
    # right-handed: t = b x n
    np.testing.assert_allclose(np.cross(R[:, :, 1], R[:, :, 2]), R[:, :, 0], atol=1e-12)


@pytest.mark.parametrize("el,h", [(ROLL, 1.2), (CORK, 9.0)], ids=["heartline_roll", "corkscrew"])
def test_heart_point_on_the_roll_axis(el, h):
    """r + h n stays on the straight axis through the start heart point (known answer)."""
    tr = _build(el)
    s = np.linspace(0.0, tr.length, 4001)
    r, R = tr.position_and_frame(s)
    H = r + h * R[:, :, 2]
    d = _axis()
    X = H - H[0]
    perp = X - np.outer(X @ d, d)
    # exact geometry; what remains is the Gauss integration of t and the
    # Hermite between knots (~1e-10 m over 60-100 m)
    assert np.abs(perp).max() < 1e-8
    # a full roll ends on the start line and frame: exit = start + axis length
    a, b = tr.element_extents["twist"]
    ra, Ra = tr.position_and_frame(a)
    rb, Rb = tr.position_and_frame(b)
    np.testing.assert_allclose(Rb, Ra, atol=1e-9)
    assert np.linalg.norm(np.cross(rb - ra, d)) < 1e-8


def test_heartline_roll_rate_matches_spec():
    """Core roll rate: 8 deg per metre of axis; per centerline metre the frame
    rolls at w_t = rho cos^2(alpha), tan(alpha) = h rho (helix torsion)."""
    tr = _build(ROLL)
    a, b = tr.element_extents["twist"]
    rho, h = math.radians(8.0), 1.2
    mid = np.linspace(a + 0.45 * (b - a), a + 0.55 * (b - a), 11)
    w = tr.angular_rate(mid)
    cos2 = 1.0 / (1.0 + (h * rho) ** 2)
    # the knots hold w exactly; the cubic Hermite between them is ~1e-9 rad/m off
    np.testing.assert_allclose(w[:, 0], rho * cos2, rtol=1e-7)
    # curvature of the centerline helix (radius h, c = 1/rho): h/(h^2 + c^2)
    c = 1.0 / rho
    np.testing.assert_allclose(tr.curvature(mid), h / (h * h + c * c), rtol=1e-6)
    # the roll (bank angle change) per metre of axis: 8 deg/m over the core
    d = _axis()
    r = tr.position(mid)
    du = np.diff(r @ d)
    dphi = np.diff(np.unwrap(_roll_about(tr, mid, d)))
    np.testing.assert_allclose(dphi / du, rho, rtol=1e-6)
    # 360 deg over the element: the unwrapped roll from entry to exit
    s = np.linspace(a, b, 2001)
    phi = np.unwrap(_roll_about(tr, s, d))
    assert phi[-1] - phi[0] == pytest.approx(2 * math.pi, abs=1e-8)


def _roll_about(tr, s, d):
    """Right-handed angle of n about the fixed axis d from the upward normal of d."""
    n = tr.frame(s)[:, :, 2]
    ea = np.array([0.0, 0.0, 1.0]) - d[2] * d
    ea /= np.linalg.norm(ea)
    eb = np.cross(d, ea)
    return np.arctan2(n @ eb, n @ ea)


def test_corkscrew_core_is_a_helix():
    tr = _build(CORK)
    a, b = tr.element_extents["twist"]
    R_, c = 9.0, 60.0 / (2 * math.pi)
    # the core (between the 15 m transitions of a 60 m core) is a circular helix
    mid = np.linspace(a + 0.4 * (b - a), a + 0.6 * (b - a), 21)
    np.testing.assert_allclose(tr.curvature(mid), R_ / (R_**2 + c**2), rtol=1e-6)
    np.testing.assert_allclose(tr.torsion(mid), c / (R_**2 + c**2), rtol=1e-5)
    # the frame rolls with the Frenet frame: w_t = torsion, n towards the axis
    np.testing.assert_allclose(tr.angular_rate(mid)[:, 0], c / (R_**2 + c**2), rtol=1e-7)
    # centerline at distance R from the axis everywhere in the element
    s = np.linspace(a, b, 2001)
    r0, R0 = tr.position_and_frame(a)
    H0 = r0 + R_ * R0[:, 2]
    X = tr.position(s) - H0
    d = _axis()
    dist = np.linalg.norm(X - np.outer(X @ d, d), axis=1)
    np.testing.assert_allclose(dist, R_, atol=1e-8)


def test_roll_parameters_equivalent():
    """length or roll rate describe the same element (transition given)."""
    a = _build({"type": "heartline_roll", "roll_rate_deg": 8.0, "transition": 10.0})
    b = _build({"type": "heartline_roll", "length": 55.0, "transition": 10.0})
    # 360 deg at 8 deg/m = 45 m core + 10 m transition = 55 m of axis
    assert a.length == pytest.approx(b.length, rel=1e-12)
    s = np.linspace(0, a.length, 501)
    np.testing.assert_allclose(a.position(s), b.position(s), atol=1e-9)


@pytest.mark.parametrize("el,where,match", [
    ({"type": "heartline_roll"}, "length", "exactly one"),
    ({"type": "heartline_roll", "length": 50.0, "roll_rate_deg": 8.0}, "roll_rate_deg",
     "exactly one"),
    ({"type": "heartline_roll", "length": 50.0, "roll_deg": 0.0}, "roll_deg", "0 < |roll_deg|"),
    ({"type": "heartline_roll", "length": 50.0, "transition": 30.0}, "transition",
     "length / 2"),
    ({"type": "heartline_roll", "length": 50.0, "heartline": 7.0}, "heartline", "<= 5"),
    ({"type": "heartline_roll", "length": 5.0}, "length", "at most 30"),
    ({"type": "corkscrew", "radius": 50.0, "length": 60.0}, "radius", "<= 30"),
    ({"type": "corkscrew", "length": 60.0}, "radius", "missing"),
    ({"type": "corkscrew", "radius": 9.0, "pitch": -3.0}, "pitch", "(0, inf) [m]"),
    ({"type": "corkscrew", "radius": 9.0, "length": 60.0, "bank": "auto"}, "bank",
     "unknown key"),
])
def test_bad_roll_input(el, where, match):
    with pytest.raises(InputError, match=re_escape(match)) as exc:
        _build(el, source="t.toml")
    assert exc.value.where == f"elements[1].{where}"
    assert exc.value.source == "t.toml"


def re_escape(s):
    import re
    return re.escape(s)


# ------------------------------------------------------------ auto banking
def _turn(**kw):
    el = {"type": "curve", "radius": 30.0, "angle_deg": 120.0, "bank": "auto",
          "design_speed": 15.0, "transition": 20.0, "name": "turn", **kw}
    return Track.from_elements([{"type": "straight", "length": 20.0}, el,
                                {"type": "straight", "length": 20.0}], source="t.toml")


@pytest.mark.parametrize("h", [1.2, 0.0])
def test_auto_bank_zero_lateral_at_heartline(h):
    tr = _turn(heartline=h)
    ride = point_mass_ride(tr, v0=15.0, heartline=h, step=0.1)
    # level turn: the heart point keeps 15 m/s. The bank comes from a cubic
    # spline through samples 0.02 m apart (error ~1e-7 rad) and the ride
    # differentiates the energy numerically: 1e-4 g is far below what a
    # misplaced roll gives (0.1 g needs a roll error of ~6 deg)
    assert np.abs(ride.g_lateral).max() < 1e-4
    # the steady part is banked at atan(v^2 / (g R)) inwards (left turn: phi < 0)
    a, b = tr.element_extents["turn"]
    mid = (a + b) / 2
    assert tr.bank_angle(mid) == pytest.approx(-math.atan(15.0**2 / (9.80665 * 30.0)),
                                               abs=1e-6)
    if h:
        # at the centerline the roll swings the rails under the rider: the
        # heartline's zero is not the centerline's (so the test can fail)
        cl = point_mass_ride(tr, v0=15.0, step=0.1)
        assert np.abs(cl.g_lateral).max() > 0.05


def test_auto_bank_helix_climbing():
    """A climbing helix: the design speed falls with height; still zero lateral g."""
    el = {"type": "helix", "radius": 20.0, "turns": 1.0, "pitch": 6.0, "bank": "auto",
          "design_speed": 18.0, "transition": 20.0, "name": "helix"}
    tr = Track.from_elements([{"type": "straight", "length": 20.0}, el,
                              {"type": "straight", "length": 20.0}])
    # 0.05 m stations: the ride differentiates v^2 numerically, and at the
    # end of the entry ramp (turn rate tan-shaped, see profiles.BankShape)
    # 0.1 m stations leave 0.015 g of differencing error (measured)
    ride = point_mass_ride(tr, v0=18.0, heartline=1.2, step=0.05)
    a, b = tr.element_extents["helix"]
    inside = (ride.s > a) & (ride.s < b)
    assert ride.v[inside].min() < 17.0          # it climbs: speed varies
    assert np.abs(ride.g_lateral).max() < 1e-4  # same reason as the level turn


def test_auto_bank_roll_rate_limit():
    tr = _turn(max_roll_rate_deg=4.0)
    a, b = tr.element_extents["turn"]
    s = np.linspace(a, b, 4001)
    # roll of the heartline frame per metre: w_t of an unpitched turn is phi'
    # per heartline metre scaled by ds/du >= 1, so |w_t| <= phi' <= limit
    assert np.degrees(np.abs(tr.angular_rate(s)[:, 0])).max() <= 4.0
    with pytest.raises(InputError, match="max_roll_rate_deg") as exc:
        _turn(max_roll_rate_deg=2.0)
    assert exc.value.where == "elements[1].transition"


@pytest.mark.parametrize("kw,where", [
    ({"bank": "yes"}, "bank"),
    ({"bank_deg": 30.0}, "bank_deg"),
    ({"design_speed": -1.0}, "design_speed"),
    # 80 deg of bank rolled in over 10 m (smootherstep: 1.875 x 80 / 10 =
    # 15 deg/m at most): faster than the default 10 deg/m
    ({"design_speed": 40.0, "transition": 10.0}, "transition"),
    ({"max_roll_rate_deg": 0.0}, "max_roll_rate_deg"),
    ({"heartline": -1.0}, "heartline"),
])
def test_bad_auto_bank(kw, where):
    with pytest.raises(InputError) as exc:
        _turn(**kw)
    assert exc.value.where == f"elements[1].{where}"


def test_auto_bank_design_speed_too_low_for_a_climb():
    el = {"type": "helix", "radius": 20.0, "turns": 1.0, "pitch": 10.0, "bank": "auto",
          "design_speed": 10.0, "transition": 20.0}
    with pytest.raises(InputError, match="does not carry") as exc:
        Track.from_elements([el])
    assert exc.value.where == "elements[0].design_speed"


def test_manual_bank_keys_unchanged():
    """design_speed belongs to bank = "auto"; a manual bank keeps its old geometry."""
    with pytest.raises(InputError, match="bank = ") as exc:
        Track.from_elements([{"type": "curve", "radius": 30.0, "angle_deg": 90.0,
                              "bank_deg": 20.0, "design_speed": 15.0}])
    assert exc.value.where == "elements[0].design_speed"

"""Track element tables: the keys of each element kind, their defaults and
ranges, read through :class:`coaster_exudyn.schema.Reader` into
:class:`.profiles.Element` objects.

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


The geometry of the profiles is in :mod:`.profiles`; :mod:`.layout` places
the elements and :mod:`.trackfile` reads a track file.
"""
from __future__ import annotations

import math

import numpy as np

from .. import G0
from ..errors import InputError
from ..schema import REQUIRED, Range, Reader
from .profiles import BankShape, Element, solve_loop_offset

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


#: Units of the numbers of track files, for the schema reader's messages.
UNITS = {"length": "[m]", "radius": "[m]", "offset": "[m]", "turns": "[-]", "pitch": "[m]",
         "angle_deg": "[deg]", "transition": "[m]", "design_speed": "[m/s]",
         "max_roll_rate_deg": "[deg/m]", "bank_deg": "[deg]", "heartline": "[m]",
         "roll_deg": "[deg]", "roll_rate_deg": "[deg/m]", "s_start": "[m]", "s_end": "[m]",
         "speed": "[m/s]", "force": "[N]", "heading_deg": "[deg]", "yaw_deg": "[deg]",
         "pitch_deg": "[deg]"}
_UNITS = UNITS   # the name coaster_exudyn.app.study imports


def number(r: Reader, key, sign: str = "any", default=REQUIRED) -> float:
    """The number at ``key`` of the table of ``r``, with the key's unit;
    ``sign`` is "any", "positive" (> 0) or "nonneg" (>= 0)."""
    lo = -math.inf if sign == "any" else 0.0
    return r.number(key, Range(lo, math.inf, lo_open=sign == "positive",
                               unit=UNITS.get(key, "")), default=default)


def parse_element(table, i, source) -> Element:
    """Element ``i`` of a track's ``[[elements]]`` as an :class:`Element`.

    The type picks the keys the table may have (an unknown key or a missing
    required one is an InputError at ``elements[i].<key>``) and the step that
    reads it: a straight, a turn (curve, vertical curve, helix), a loop or a
    roll about a straight axis.
    """
    where = f"elements[{i}]"
    kind = _element_type(table, source, where)
    r = Reader(table, where, source, _KEYS[kind] | _COMMON)
    r.raw("type")
    name = str(r.raw("name", f"{kind}{i}"))
    if kind == "straight":
        element = Element(kind, name, number(r, "length", "positive"), {}, where, source)
    elif kind == "loop":
        element = _parse_loop(r, name)
    elif kind in ("heartline_roll", "corkscrew"):
        element = _parse_roll(r, kind, name)
    else:
        element = _parse_turn(r, kind, name)
    r.done()
    return element


def _element_type(table, source, where) -> str:
    """The ``type`` of an element table, one of the known kinds."""
    if not isinstance(table, dict):
        raise InputError(f"expected a table with a 'type' key, got {table!r}", source=source,
                         where=where)
    kind = table.get("type")
    if kind not in _KEYS:
        raise InputError(f"unknown element type {kind!r}; expected one of "
                         f"{', '.join(sorted(_KEYS))}", source=source, where=f"{where}.type")
    return kind


def _parse_loop(r: Reader, name: str) -> Element:
    """A vertical loop: top radius, shape, lateral exit offset (solved here)."""
    radius = number(r, "radius", "positive")
    shape = r.string("shape", {"clothoid", "circle"}, default="clothoid")
    offset = number(r, "offset", default=0.0)
    length = (4 if shape == "clothoid" else 2) * np.pi * radius
    e = Element("loop", name, length, {"radius": radius, "shape": shape, "a": 0.0,
                                       "offset": offset}, r.where, r.source)
    solve_loop_offset(e, r.source)
    return e


def _parse_turn(r: Reader, kind: str, name: str) -> Element:
    """A curve, a vertical curve (``vertical``, ``valley``, ``crest``) or a helix:
    a turn at a constant rate with ramps, a held bank or climb, or an
    automatic bank."""
    radius = number(r, "radius", "positive")
    kind, total, rate, bank, hold_pitch = _turn_amount(r, kind, radius)
    turn_len = total / abs(rate)
    Lt = _turn_transition(r, turn_len, bank, hold_pitch)
    auto = bank == "auto"
    # inward bank: a left turn (rate > 0) rolls right-hand negative about t
    hold_roll = -math.copysign(bank, rate) if (bank and not auto) else 0.0
    params = {"rate": rate, "transition": Lt, "hold_roll": hold_roll, "hold_pitch": hold_pitch}
    heartline = 0.0
    length = turn_len + Lt
    if auto:
        length, heartline = _auto_bank_params(r, params, turn_len)
    elif "heartline" in r.table:
        heartline = _heartline(r, 0.0)
    for key in ("design_speed", "max_roll_rate_deg"):
        if key in r.table and not auto:
            raise r.error(f"{key} is used with bank = \"auto\" only", key)
    return Element(kind, name, length, params, r.where, r.source, heartline=heartline)


def _turn_amount(r: Reader, kind: str, radius: float):
    """(kind, total turn [rad], turn rate [rad/m], bank, held pitch [rad]) of a
    turn; vertical curves of all three kinds become ``"vertical"`` with a signed
    pitch change."""
    if kind == "helix":
        turns = number(r, "turns")
        if turns == 0:
            raise r.error("turns = 0; expected a nonzero number of turns (+ left, - right)",
                          "turns")
        pitch = number(r, "pitch")
        climb = math.atan2(pitch, 2 * math.pi * radius)
        total = 2 * math.pi * abs(turns)
        rate = math.copysign(math.cos(climb) / radius, turns)
        return kind, total, rate, _bank(r), climb
    if kind == "curve":
        ang = math.radians(number(r, "angle_deg"))
        if ang == 0:
            raise r.error("angle_deg = 0; expected a nonzero turn (+ left, - right)",
                          "angle_deg")
        return kind, abs(ang), math.copysign(1.0 / radius, ang), _bank(r), 0.0
    ang = number(r, "angle_deg")
    if kind != "vertical" and ang < 0:
        raise r.error(f"angle_deg = {ang}; a {kind} takes the magnitude (>= 0), "
                      "the direction comes from the type", "angle_deg")
    ang = math.radians(ang) * (-1.0 if kind == "crest" else 1.0)
    if ang == 0:
        raise r.error("angle_deg = 0; expected a nonzero pitch change", "angle_deg")
    return "vertical", abs(ang), math.copysign(1.0 / radius, ang), 0.0, 0.0


def _turn_transition(r: Reader, turn_len: float, bank, hold_pitch: float) -> float:
    """The ramp length [m] of a turn (default :data:`DEFAULT_TRANSITION`, at most
    the turn itself; nonzero when a bank or climb must ramp in)."""
    Lt = number(r, "transition", "nonneg", default=min(DEFAULT_TRANSITION, turn_len))
    if Lt > turn_len * (1 + 1e-12):
        raise r.error(f"transition = {Lt} m is longer than the turn itself "
                      f"({turn_len:.6g} m = radius x angle); expected <= {turn_len:.6g} m",
                      "transition")
    auto = bank == "auto"
    if (auto or bank or hold_pitch) and Lt == 0:
        raise r.error("bank or helix climb needs transition > 0 [m] to ramp in and out",
                      "transition")
    if not auto and abs(bank) >= math.pi / 2:
        raise r.error(f"bank_deg = {math.degrees(bank)}; expected |bank_deg| < 90", "bank_deg")
    return Lt


def _auto_bank_params(r: Reader, params: dict, turn_len: float) -> tuple[float, float]:
    """Add the automatic bank's design speed, ramp shape and roll-rate limit to
    ``params``; return the turn's length [m] and heartline height [m]."""
    rate, hold_pitch, Lt = params["rate"], params["hold_pitch"], params["transition"]
    params["auto"] = True
    params["design_speed"] = number(r, "design_speed", "positive")
    # the steady bank of the core sets the shape of the curvature ramps
    kap_h = abs(rate) * math.cos(hold_pitch)
    phi_c = max(math.atan(params["design_speed"] ** 2 * kap_h / G0), 1e-3)
    params["shape"] = BankShape(phi_c)
    length = turn_len + 2 * Lt * (1.0 - params["shape"].integral)
    params["max_roll_rate_deg"] = number(r, "max_roll_rate_deg", "positive",
                                         default=DEFAULT_MAX_ROLL_RATE_DEG)
    return length, _heartline(r, DEFAULT_HEARTLINE)


def _bank(r: Reader):
    """Inward bank [rad] from ``bank_deg``, or ``"auto"`` from ``bank = "auto"``."""
    if r.has("bank"):
        if r.raw("bank") != "auto":
            raise r.error(f"bank = {r.raw('bank')!r}; expected \"auto\" (or give bank_deg "
                          "[deg] instead)", "bank")
        if r.has("bank_deg"):
            raise r.error("give either bank = \"auto\" or bank_deg, not both", "bank_deg")
        return "auto"
    return math.radians(number(r, "bank_deg", default=0.0))


def _heartline(r: Reader, default: float) -> float:
    """The heartline height [m] above the rails, at most :data:`MAX_HEARTLINE`."""
    h = number(r, "heartline", "nonneg", default=default)
    if h > MAX_HEARTLINE:
        raise r.error(f"heartline = {h} m; expected 0 <= heartline <= {MAX_HEARTLINE} m",
                      "heartline")
    return h


def _parse_roll(r: Reader, kind: str, name: str) -> Element:
    """A heartline roll or a corkscrew: a roll about a straight axis (see module doc)."""
    roll = number(r, "roll_deg", default=360.0)
    if not 0 < abs(roll) <= 720:
        raise r.error(f"roll_deg = {roll}; expected 0 < |roll_deg| <= 720 (+ rolls "
                      "right-handed about the direction of travel, left rail up first)",
                      "roll_deg")
    roll = math.radians(roll)
    if kind == "heartline_roll":
        h = _heartline(r, DEFAULT_HEARTLINE)
        rate_key = "roll_rate_deg"
    else:
        h = number(r, "radius", "positive")
        if not MIN_CORKSCREW_RADIUS <= h <= MAX_CORKSCREW_RADIUS:
            raise r.error(f"radius = {h} m; expected {MIN_CORKSCREW_RADIUS} <= radius <= "
                          f"{MAX_CORKSCREW_RADIUS} m", "radius")
        rate_key = "pitch"
    given = [k for k in ("length", rate_key) if r.has(k)]
    if len(given) != 1:
        raise r.error(f"give exactly one of length [m] and {rate_key} "
                      f"({'deg/m' if rate_key == 'roll_rate_deg' else 'm per turn'})",
                      given[-1] if given else "length")
    if given[0] == "length":
        U, Lt, rate = _roll_by_length(r, roll)
    else:
        U, Lt, rate = _roll_by_rate(r, roll, rate_key)
    if not rate <= math.radians(MAX_ROLL_RATE_DEG):
        raise r.error(f"the roll rate is {math.degrees(rate):.3g} deg/m; expected at most "
                      f"{MAX_ROLL_RATE_DEG} deg/m (lengthen the element)", given[0])
    params = {"rate": math.copysign(rate, roll), "transition": Lt, "roll": roll}
    return Element("roll", name, U, params, r.where, r.source, heartline=h, span=U)


def _roll_by_length(r: Reader, roll: float):
    """(axis length [m], transition [m], core roll rate [rad/m]) of a roll given
    its ``length``."""
    U = number(r, "length", "positive")
    Lt = number(r, "transition", "positive", default=0.2 * U)
    if not Lt <= U / 2:
        raise r.error(f"transition = {Lt} m; expected 0 < transition <= length / 2 = "
                      f"{U / 2:.6g} m", "transition")
    return U, Lt, abs(roll) / (U - Lt)


def _roll_by_rate(r: Reader, roll: float, rate_key: str):
    """(axis length [m], transition [m], core roll rate [rad/m]) of a roll given
    its ``roll_rate_deg`` [deg/m] or (corkscrew) ``pitch`` [m per turn]."""
    if rate_key == "roll_rate_deg":
        rate = math.radians(number(r, rate_key, "positive"))
    else:
        rate = 2 * math.pi / number(r, rate_key, "positive")
    core = abs(roll) / rate
    Lt = number(r, "transition", "positive", default=0.25 * core)
    if not Lt <= core:
        raise r.error(f"transition = {Lt} m; expected 0 < transition <= the roll's "
                      f"constant-rate length {core:.6g} m", "transition")
    return core + Lt, Lt, rate


def parse_start(start, source):
    """``[start]``: position [m] and heading, pitch and roll [rad] of the track's
    first point (all zero by default)."""
    r = Reader(dict(start or {}), "start", source, _START_KEYS)
    pos = r.raw("position", (0.0, 0.0, 0.0))
    try:
        pos = np.array(pos, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise r.error(f"position = {pos!r}; expected three numbers [m]", "position") from None
    if not np.all(np.isfinite(pos)):
        raise r.error(f"position = {pos!r}; expected finite numbers", "position")
    ang = [math.radians(number(r, k, default=0.0)) for k in ("heading_deg", "pitch_deg", "roll_deg")]
    r.done()
    return pos, ang

"""Cross-field checks of a train model file: wheels on the rail, kingpins on
the rail axis, seats inside the car body, hitches ahead and behind.

Each check takes the already range-checked values and ``at``, a function
from a dotted key path to the file that holds that key (the model file, or
the base file it extends, see :func:`coaster_exudyn.schema.resolve_extends`),
and raises :class:`~coaster_exudyn.errors.InputError` naming file and key.
"""
from __future__ import annotations

import numpy as np

from ..contact.normal import WHEEL_TYPE_CODES
from ..errors import InputError
from .parts import SIDES

GEOMETRY_TOLERANCE = 1e-6
"""[m] wheel-to-rail and kingpin/rail-point consistency in the model file."""

_PLACE_OF_TYPE = {"running": "above the rail with axis along y",
                  "upstop": "below the rail with axis along y",
                  "side": "beside the rail with axis along z"}


def check_wheel(wheel, wtype, half_wb, rail_point, rail_radius, at, where):
    """Wheel at x = +-b and at R_w + R_R from the rail axis (x line through rail_point);
    running wheels above the rail, upstops below, side wheels beside it."""
    if abs(wheel.center[0] - wheel.fb_sign * half_wb) > GEOMETRY_TOLERANCE:
        raise InputError(f"{wheel.position} wheel must be at x = {wheel.fb_sign * half_wb} m "
                         f"(+-half_wheelbase), got {wheel.center[0]}",
                         source=at(f"{where}.center"), where=f"{where}.center")
    radial = wheel.center[1:] - rail_point[1:]
    expected = wtype.radius + rail_radius
    if abs(np.linalg.norm(radial) - expected) > GEOMETRY_TOLERANCE:
        raise InputError(f"wheel centre must be R_w + R_rail = {expected:.6g} m from the "
                         f"rail axis, got {np.linalg.norm(radial):.6g} m",
                         source=at(f"{where}.center"), where=f"{where}.center")
    # running above, upstop below, side beside the rail (axes y, y, z)
    direction = {"running": np.array([0.0, 1.0]), "upstop": np.array([0.0, -1.0])}
    if wheel.type in direction:
        ok = radial @ direction[wheel.type] > expected * (1 - 1e-9) and abs(wheel.axis[1]) > 1 - 1e-9
    else:
        ok = abs(radial[0]) > expected * (1 - 1e-9) and abs(wheel.axis[2]) > 1 - 1e-9
    if not ok:
        raise InputError(f"{wheel.type} wheel must be {_PLACE_OF_TYPE[wheel.type]}",
                         source=at(where), where=where)


def check_wheel_set(wheels, at, where):
    """One wheel of each type at the front and at the rear of a bogie."""
    combos = sorted((w.type, w.position) for w in wheels)
    expected = sorted((t, p) for t in WHEEL_TYPE_CODES for p in ("front", "rear"))
    if combos != expected:
        raise InputError(f"need one wheel per type and position, got {combos}",
                         source=at(where), where=where)


def check_kingpins(kingpins, bogie_types, rail, at, where):
    """Kingpins at (0, +-gauge/2, z_k) with z_k + rail_point_z = rail_offset."""
    for si, side in enumerate(SIDES):
        rp = bogie_types[side].rail_point
        expected = np.array([-rp[0], (0.5 if si == 0 else -0.5) * rail.gauge - rp[1],
                             rail.rail_offset - rp[2]])
        if np.max(np.abs(kingpins[si] - expected)) > GEOMETRY_TOLERANCE:
            raise InputError(f"{side} kingpin must be at {expected.tolist()} m so the bogie "
                             f"rail point lies on the rail axis (gauge {rail.gauge} m, "
                             f"rail_offset {rail.rail_offset} m), got {kingpins[si].tolist()}",
                             source=at(f"{where}[{si}]"), where=f"{where}[{si}]")


def check_hitches(car, front_axle, at):
    """The front hitch of a car ahead of its origin, the rear hitches (car and
    front axle) behind theirs."""
    if car.front_hitch[0] <= 0.0:
        raise InputError("front hitch must be ahead of p_c (x > 0)",
                         source=at("car.front_hitch"), where="car.front_hitch")
    if car.rear_hitch[0] >= 0.0 or front_axle.rear_hitch[0] >= 0.0:
        raise InputError("rear hitch must be behind the body origin (x < 0)",
                         source=at("car.rear_hitch"), where="car.rear_hitch")


def check_rider_count(car, at):
    """With ``[car.seats]``, an empty car or one rider per seat."""
    if car.seats is not None and car.rider_count not in (0, car.seats.n_seats):
        raise InputError(f"{car.seats.n_seats} seats in [car.seats] but rider_count = "
                         f"{car.rider_count}; allowed: 0 (empty car) or the number of seats",
                         source=at("car.rider_count"), where="car.rider_count")


def check_seats_in_body(seats, at, where):
    """Every heart and head point inside the car body box (``where`` is the
    ``[car.seats]`` table's path)."""
    if np.any(seats.box_max <= seats.box_min):
        raise InputError(f"box_max {seats.box_max.tolist()} must exceed box_min "
                         f"{seats.box_min.tolist()} in x, y and z",
                         source=at(f"{where}.box_max"), where=f"{where}.box_max")
    lo, hi = seats.box_min - GEOMETRY_TOLERANCE, seats.box_max + GEOMETRY_TOLERANCE
    box = f"[{seats.box_min.tolist()}, {seats.box_max.tolist()}] m (car axes, box_min/box_max)"
    n_per = len(seats.seats_y)
    for i, p in enumerate(seats.heart_points):
        bad = (p < lo) | (p > hi)
        if bad.any():
            axis = int(np.argmax(bad))
            key = (f"rows_x[{i // n_per}]", f"seats_y[{i % n_per}]", "heart_z")[axis]
            raise InputError(f"heart point of seat {seats.labels[i]} at {p.round(4).tolist()} m "
                             f"lies outside the car body box {box}",
                             source=at(f"{where}.{key}"), where=f"{where}.{key}")
        head = p + seats.head_offset
        if np.any((head < lo) | (head > hi)):
            raise InputError(f"head of seat {seats.labels[i]} at {head.round(4).tolist()} m "
                             f"lies outside the car body box {box}",
                             source=at(f"{where}.head_height"), where=f"{where}.head_height")

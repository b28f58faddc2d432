"""The train model file reader: one :class:`~coaster_exudyn.schema.Reader`
step per table of the file, each returning the table's dataclass.

:func:`read_train` reads a parsed (and merged, see
:func:`coaster_exudyn.schema.resolve_extends`) file into the fields of
:class:`~coaster_exudyn.train.Train`; ranges come from the modules that own
the laws (``contact.normal``, ``contact.rolling_resistance``,
``contact.polach``, ``contact.hertz``) and from the tables below.
"""
from __future__ import annotations

import math

import numpy as np

from ..contact import normal, polach, rolling_resistance
from ..contact.hertz import POISSON_RATIO_RANGE, YOUNGS_MODULUS_RANGE
from ..contact.normal import WHEEL_TYPE_CODES
from ..contact.polach import PolachParameters
from ..errors import InputError
from ..schema import Origins, Range, Reader
from . import checks
from .parts import (BOGIE_MOUNTS, SIDES, WHEEL_RANGES, BogieType, CarType, FrontAxle,
                    Materials, RailSpec, Seats, Wheel, WheelType)

#: The keys of each table of a train file, checked when the table is opened:
#: a misspelt key is an unknown key, not a missing one (see
#: :class:`coaster_exudyn.schema.Reader`).
TABLE_KEYS = {
    "": {"train", "rail", "materials", "wheel_types", "bogie_types", "front_axle", "car"},
    "train": {"name", "n_cars"},
    "rail": {"gauge", "rail_radius", "rail_offset"},
    "materials": {"tread_youngs_modulus", "tread_poisson_ratio", "rail_youngs_modulus",
                  "rail_poisson_ratio"},
    "wheel_types": set(WHEEL_TYPE_CODES),
    "wheel_type": {*WHEEL_RANGES, "law", *normal.RANGES, *rolling_resistance.RANGES, "polach",
                   *polach.RANGES},
    "bogie_types": set(SIDES),
    "bogie_type": {"half_wheelbase", "rail_point", "wheels", "mass", "com", "inertia"},
    "wheel": {"type", "position", "center", "axis"},
    "front_axle": {"mass", "com", "inertia", "rear_hitch", "kingpins", "bogie_mount"},
    "car": {"chassis_mass", "rider_count", "rider_mass", "com", "inertia", "front_hitch",
            "rear_hitch", "kingpins", "drag_area", "seats"},
    "seats": {"rows_x", "seats_y", "seat_names", "heart_z", "head_height", "recline_deg",
              "box_min", "box_max"},
}

MAX_RECLINE_DEG = 60.0
"""[deg] largest seat recline accepted in ``car.seats.recline_deg``."""


def _rng(lo=-math.inf, hi=math.inf, lo_open=False, unit=""):
    return Range(lo, hi, lo_open=lo_open, unit=unit)


INERTIA_RANGE = _rng(-1e6, 1e6, unit="[kg m^2]")
"""Every entry of an inertia tensor (before the tensor's own checks)."""

CAR_RANGES = {
    "chassis_mass": _rng(0.0, 1e5, lo_open=True, unit="[kg]"),
    "rider_mass": _rng(0.0, 300.0, unit="[kg]"),
    "com": _rng(-10.0, 10.0, unit="[m]"),
    "inertia": INERTIA_RANGE,
    "front_hitch": _rng(-10.0, 10.0, unit="[m]"),
    "rear_hitch": _rng(-10.0, 10.0, unit="[m]"),
    "kingpins": _rng(-10.0, 10.0, unit="[m]"),
}
"""The ``[car]`` values' ranges, of every entry of a vector or tensor (their
units label the study charts, also of one entry: ``car.front_hitch.0``)."""


class TrainReader(Reader):
    """:class:`coaster_exudyn.schema.Reader` with the train file's compound
    values (inertia tensors, unit vectors)."""

    def inertia(self, key) -> np.ndarray:
        """A symmetric positive definite (3, 3) inertia tensor [kg m^2] whose
        principal moments satisfy the triangle inequality."""
        J = self.array(key, (3, 3), INERTIA_RANGE)
        eig = np.linalg.eigvalsh(0.5 * (J + J.T)) if np.allclose(J, J.T) else None
        if eig is None or eig.min() <= 0.0 or eig.max() > eig.sum() - eig.max() + 1e-9 * eig.sum():
            raise self.error("inertia tensor must be symmetric positive definite and "
                             "satisfy the triangle inequality of principal moments", key)
        return J

    def unit_vector(self, key) -> np.ndarray:
        """A (3,) vector of length 1 (to 1e-9) [-]."""
        a = self.array(key, (3,), _rng(-1.0, 1.0, unit="[-]"))
        if abs(np.linalg.norm(a) - 1.0) > 1e-9:
            raise self.error(f"expected a unit vector, |{a.tolist()}| = {np.linalg.norm(a):.6g}",
                             key)
        return a


def read_train(data: dict, source=None, origins: Origins | None = None) -> dict:
    """The fields of :class:`~coaster_exudyn.train.Train` from a parsed model file.

    Parameters
    ----------
    data : dict
        The file's table, ``extends`` already resolved.
    source : str or Path, optional
        The file, for messages and ``Train.source``.
    origins : Origins, optional
        The file of each key when ``data`` merges several files.

    Raises
    ------
    InputError
        An unknown or missing key, a value out of range or inconsistent
        geometry, naming the file that holds the key.
    """
    top = TrainReader(data, "", source, TABLE_KEYS[""], origins)
    name, n_cars = _read_train_table(top.sub("train", TABLE_KEYS["train"]))
    rail = _read_rail(top.sub("rail", TABLE_KEYS["rail"]))
    materials = _read_materials(top.sub("materials", TABLE_KEYS["materials"]))
    wheel_types = _read_wheel_types(top.sub("wheel_types", TABLE_KEYS["wheel_types"]))
    bogie_types = _read_bogie_types(top.sub("bogie_types", TABLE_KEYS["bogie_types"]),
                                    wheel_types, rail)
    front_axle = _read_front_axle(top.sub("front_axle", TABLE_KEYS["front_axle"]),
                                  bogie_types, rail)
    car = _read_car(top.sub("car", TABLE_KEYS["car"]), bogie_types, rail)
    checks.check_hitches(car, front_axle, top.source_at)
    top.done()
    return dict(name=name, n_cars=n_cars, rail=rail, materials=materials,
                front_axle=front_axle, car=car, bogie_types=bogie_types,
                wheel_types=wheel_types, source=str(source))


def _read_train_table(tr: TrainReader) -> tuple[str, int]:
    """``[train]``: the name and the number of cars."""
    name = tr.string("name")
    n_cars = tr.integer("n_cars", 1, 50)
    tr.done()
    return name, n_cars


def _read_rail(rr: TrainReader) -> RailSpec:
    """``[rail]``: the rail the train is built for."""
    rail = RailSpec(gauge=rr.number("gauge", _rng(0.3, 3.0, unit="[m]")),
                    rail_radius=rr.number("rail_radius", _rng(0.01, 0.2, unit="[m]")),
                    rail_offset=rr.number("rail_offset", _rng(-2.0, 2.0, unit="[m]")))
    rr.done()
    return rail


def _read_materials(mr: TrainReader) -> Materials:
    """``[materials]``: the Hertz constants of tread and rail."""
    materials = Materials(
        tread_youngs_modulus=mr.number("tread_youngs_modulus", YOUNGS_MODULUS_RANGE),
        tread_poisson_ratio=mr.number("tread_poisson_ratio", POISSON_RATIO_RANGE),
        rail_youngs_modulus=mr.number("rail_youngs_modulus", YOUNGS_MODULUS_RANGE),
        rail_poisson_ratio=mr.number("rail_poisson_ratio", POISSON_RATIO_RANGE))
    mr.done()
    return materials


def _read_wheel_types(wt: TrainReader) -> dict:
    """``[wheel_types]``: the running, side and upstop wheel types."""
    wheel_types = {name: _read_wheel_type(wt.sub(name, TABLE_KEYS["wheel_type"]), name)
                   for name in WHEEL_TYPE_CODES}
    wt.done()
    return wheel_types


def _read_wheel_type(w: TrainReader, name: str) -> WheelType:
    """``[wheel_types.<name>]``: body values, normal law, c_rr or e, Polach set.

    Rolling resistance: exactly one of ``rolling_resistance`` (c_rr [-]) and
    ``rolling_offset`` (e [m]); the other follows from the radius. Polach:
    the five keys mu0, A, B, kA, kS, or ``polach = "<reference set>"``
    (:data:`coaster_exudyn.contact.polach.REFERENCE_SETS`) with any of the
    five keys given beside it replacing the set's value.
    """
    values = {key: w.number(key, rng) for key, rng in WHEEL_RANGES.items()}
    law = w.string("law", set(normal.LAW_OF_TYPE.values()))
    for key, rng in normal.RANGES.items():
        values[key] = w.number(key, rng)
    given = [k for k in ("rolling_resistance", "rolling_offset") if w.has(k)]
    if len(given) != 1:
        raise w.error(("give only one of rolling_resistance (c_rr [-]) and rolling_offset "
                       "(e [m]): the other follows from the radius, e = c_rr R_w")
                      if given else "missing key: give rolling_resistance (c_rr [-]) or "
                      "rolling_offset (e [m])",
                      given[1] if len(given) > 1 else "rolling_resistance")
    rr_key = given[0]
    rr = w.number(rr_key, rolling_resistance.RANGES[rr_key])
    c_rr = rr if rr_key == "rolling_resistance" else \
        rolling_resistance.coefficient_from_offset(rr, values["radius"])
    base = w.string("polach", set(polach.REFERENCE_SETS)) if w.has("polach") else None
    mapping = {k: w.raw(k) for k in polach.RANGES if w.has(k)}
    params = PolachParameters.from_mapping(mapping, source=w.source_of(), where=w.where,
                                           base=base)
    w.done()
    try:
        return WheelType(name=name, law=law, rolling_resistance=c_rr, polach=params, **values)
    except InputError as exc:   # cross-field checks (law of the type, eq. 2 linear): name the file
        raise InputError(exc.detail, source=w.source_at(exc.where), where=exc.where) from None


def _read_bogie_types(bt: TrainReader, wheel_types: dict, rail: RailSpec) -> dict:
    """``[bogie_types]``: the left and the right bogie."""
    bogie_types = {side: _read_bogie_type(bt.sub(side, TABLE_KEYS["bogie_type"]), side,
                                          wheel_types, rail)
                   for side in SIDES}
    bt.done()
    return bogie_types


def _read_bogie_type(b: TrainReader, side: str, wheel_types: dict, rail: RailSpec) -> BogieType:
    """``[bogie_types.<side>]``: wheelbase, rail point, six wheels on the rail, body."""
    half_wb = b.number("half_wheelbase", _rng(0.05, 1.0, unit="[m]"))
    rail_point = b.array("rail_point", (3,), _rng(-2.0, 2.0, unit="[m]"))
    raw_wheels = b.raw("wheels")
    if not isinstance(raw_wheels, list) or len(raw_wheels) != 6:
        raise b.error("expected a list of 6 wheels (running, side, upstop; front and rear)",
                      "wheels")
    wheels = []
    for i in range(len(raw_wheels)):
        wr = b.item("wheels", i, TABLE_KEYS["wheel"])
        wheel = Wheel(type=wr.string("type", set(WHEEL_TYPE_CODES)),
                      position=wr.string("position", {"front", "rear"}),
                      center=wr.array("center", (3,), _rng(-2.0, 2.0, unit="[m]")),
                      axis=wr.unit_vector("axis"))
        wr.done()
        checks.check_wheel(wheel, wheel_types[wheel.type], half_wb, rail_point,
                           rail.rail_radius, b.source_at, wr.where)
        wheels.append(wheel)
    checks.check_wheel_set(wheels, b.source_at, b.path("wheels"))
    bogie = BogieType(name=side, half_wheelbase=half_wb, rail_point=rail_point,
                      mass=b.number("mass", _rng(0.0, 1e4, lo_open=True, unit="[kg]")),
                      com=b.array("com", (3,), _rng(-2.0, 2.0, unit="[m]")),
                      inertia=b.inertia("inertia"), wheels=tuple(wheels))
    b.done()
    return bogie


def _read_front_axle(fr: TrainReader, bogie_types: dict, rail: RailSpec) -> FrontAxle:
    """``[front_axle]``: body, rear hitch, kingpins on the rail axis, bogie mount."""
    front_axle = FrontAxle(mass=fr.number("mass", _rng(0.0, 1e5, lo_open=True, unit="[kg]")),
                           com=fr.array("com", (3,), _rng(-5.0, 5.0, unit="[m]")),
                           inertia=fr.inertia("inertia"),
                           rear_hitch=fr.array("rear_hitch", (3,), _rng(-5.0, 5.0, unit="[m]")),
                           kingpins=fr.array("kingpins", (2, 3), _rng(-5.0, 5.0, unit="[m]")),
                           bogie_mount=fr.string("bogie_mount", BOGIE_MOUNTS,
                                                 default="pitch_joint"))
    checks.check_kingpins(front_axle.kingpins, bogie_types, rail, fr.source_at,
                          fr.path("kingpins"))
    fr.done()
    return front_axle


def _read_car(cr: TrainReader, bogie_types: dict, rail: RailSpec) -> CarType:
    """``[car]``: loaded body, hitches, kingpins on the rail axis, drag, seats."""
    car = CarType(chassis_mass=cr.number("chassis_mass", CAR_RANGES["chassis_mass"]),
                  rider_count=cr.integer("rider_count", 0, 40),
                  rider_mass=cr.number("rider_mass", CAR_RANGES["rider_mass"]),
                  com=cr.array("com", (3,), CAR_RANGES["com"]),
                  inertia=cr.inertia("inertia"),
                  front_hitch=cr.array("front_hitch", (3,), CAR_RANGES["front_hitch"]),
                  rear_hitch=cr.array("rear_hitch", (3,), CAR_RANGES["rear_hitch"]),
                  kingpins=cr.array("kingpins", (2, 3), CAR_RANGES["kingpins"]),
                  drag_area=cr.number("drag_area", _rng(0.0, 20.0, unit="[m^2]")),
                  seats=(_read_seats(cr.sub("seats", TABLE_KEYS["seats"]))
                         if "seats" in cr.table else None))
    checks.check_rider_count(car, cr.source_at)
    checks.check_kingpins(car.kingpins, bogie_types, rail, cr.source_at, cr.path("kingpins"))
    cr.done()
    return car


def _read_seats(sr: TrainReader) -> Seats:
    """``[car.seats]``: rows, seats per row, heart point, head height, body box."""

    def vector(key, lo, hi):
        raw = sr.raw(key)
        n = len(raw) if isinstance(raw, list) and raw else 1
        return sr.array(key, (n,), _rng(lo, hi, unit="[m]"))

    rows_x = vector("rows_x", -10.0, 10.0)
    if np.any(np.diff(rows_x) >= 0.0):
        raise sr.error(f"rows_x must be front row first (strictly decreasing x), got "
                       f"{rows_x.tolist()}", "rows_x")
    seats_y = vector("seats_y", -5.0, 5.0)
    names = sr.raw("seat_names")
    if (not isinstance(names, list) or len(names) != len(seats_y)
            or not all(isinstance(n, str) and n.isidentifier() for n in names)
            or len(set(names)) != len(names)):
        raise sr.error(f"expected {len(seats_y)} distinct names (letters, digits, _), one per "
                       f"entry of seats_y, got {names!r}", "seat_names")
    recline_range = _rng(-MAX_RECLINE_DEG, MAX_RECLINE_DEG, unit="[deg]")
    seats = Seats(rows_x=rows_x, seats_y=seats_y, seat_names=tuple(names),
                  heart_z=sr.number("heart_z", _rng(-10.0, 10.0, unit="[m]")),
                  head_height=sr.number("head_height", _rng(0.0, 1.5, unit="[m]")),
                  recline=math.radians(sr.number("recline_deg", recline_range, default=0.0)),
                  box_min=sr.array("box_min", (3,), _rng(-10.0, 10.0, unit="[m]")),
                  box_max=sr.array("box_max", (3,), _rng(-10.0, 10.0, unit="[m]")))
    checks.check_seats_in_body(seats, sr.source_at, sr.where)
    sr.done()
    return seats

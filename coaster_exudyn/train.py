"""The roller coaster train as data: ``Train.from_file("models/default.toml")``.

Topology of Zamora Agusti and Kecskemethy, "Self-excitability of roller
coaster trains along spatial trajectories", sec. 2.1 and Fig. 1: a front
axle (zero-car) with a left and a right bogie rigidly attached; every car
hangs on the body ahead by a spherical joint and rests on a left and a right
bogie with independent kingpins (yaw and pitch free). Each bogie has six
wheels: running, side (guide) and upstop, front (x = +b) and rear (x = -b).

All parameters are frozen dataclasses in SI units; arrays are read-only.
The file is validated once here, through :mod:`coaster_exudyn.schema`: an
unknown key, a missing key or a value out of range raises
:class:`~coaster_exudyn.errors.InputError` naming the file, the dotted key
and the allowed range with its unit. The file is the only source of the
model's parameters; the contact laws' ranges belong to their modules
(``contact.normal.RANGES``, ``contact.rolling_resistance.RANGES``,
``contact.polach.RANGES``) and a wheel type names a Polach reference set
only on purpose (``polach = "steel_dry"``).

Indexing used by every consumer (kernels, ideal and real system):

- car index ``c``: 0 = front axle, 1..n_cars = cars;
- bogie index ``2 c + side`` with side 0 = left (+y), 1 = right (-y);
- wheel order within a bogie as in the file (6 wheels).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .contact import normal, polach, rolling_resistance
from .contact.hertz import POISSON_RATIO_RANGE, YOUNGS_MODULUS_RANGE
from .contact.normal import WHEEL_TYPE_CODES
from .contact.polach import PolachParameters
from .errors import InputError, read_toml
from .schema import Range, Reader, check_number, resolve_extends, with_overrides

SIDES = ("left", "right")
CHECK_TRACK_TOLERANCE = 1e-3
"""[m] allowed mismatch of gauge and rail offset in check_track."""
RAIL_RADIUS_TOLERANCE = 1e-6
"""[m] allowed mismatch of the rail radius in check_track: the wheel centres
sit at R_w + R_R of the train file while the contact kernel measures the
penetration against the track's R_R, so any difference is a false
penetration of every wheel (1 mm is half the running wheels' static
deflection)."""
_GEOMETRY_TOLERANCE = 1e-6
"""[m] wheel-to-rail and kingpin/rail-point consistency in the model file."""


# ----------------------------------------------------------------------------
# validation helpers (the edge: everything is checked once here)

#: How the front axle's bogies may be held (``[front_axle] bogie_mount``).
BOGIE_MOUNTS = ("pitch_joint", "rigid")

def _rng(lo=-math.inf, hi=math.inf, lo_open=False, unit=""):
    return Range(lo, hi, lo_open=lo_open, unit=unit)


class _Reader(Reader):
    """:class:`coaster_exudyn.schema.Reader` with the train file's compound
    values (inertia tensors, unit vectors)."""

    def inertia(self, key) -> np.ndarray:
        J = self.array(key, (3, 3), _rng(-1e6, 1e6, unit="[kg m^2]"))
        eig = np.linalg.eigvalsh(0.5 * (J + J.T)) if np.allclose(J, J.T) else None
        if eig is None or eig.min() <= 0.0 or eig.max() > eig.sum() - eig.max() + 1e-9 * eig.sum():
            raise self.error("inertia tensor must be symmetric positive definite and "
                             "satisfy the triangle inequality of principal moments", key)
        return J

    def unit_vector(self, key) -> np.ndarray:
        a = self.array(key, (3,), _rng(-1.0, 1.0, unit="[-]"))
        if abs(np.linalg.norm(a) - 1.0) > 1e-9:
            raise self.error(f"expected a unit vector, |{a.tolist()}| = {np.linalg.norm(a):.6g}",
                             key)
        return a


# ----------------------------------------------------------------------------
# parameter dataclasses

@dataclass(frozen=True, eq=False)
class RailSpec:
    """Nominal rail geometry the train is built for.

    Attributes
    ----------
    gauge : float
        Distance between the left and right rail axes [m].
    rail_radius : float
        Radius of the tubular rail R_R [m].
    rail_offset : float
        Rail axes above the centerline along the track normal n [m].
    """
    gauge: float
    rail_radius: float
    rail_offset: float


@dataclass(frozen=True, eq=False)
class Materials:
    """Elastic constants for Hertz contact of the tread on the rail.

    Attributes
    ----------
    tread_youngs_modulus, rail_youngs_modulus : float
        Young's moduli of the PU tread and the steel rail [Pa].
    tread_poisson_ratio, rail_poisson_ratio : float
        Poisson's ratios [-].
    """
    tread_youngs_modulus: float
    tread_poisson_ratio: float
    rail_youngs_modulus: float
    rail_poisson_ratio: float


#: Ranges of a wheel type's body values (the contact-law values have theirs
#: in contact.normal, contact.rolling_resistance and contact.polach).
WHEEL_RANGES = {
    "radius": Range(0.02, 0.5, lo_open=True, unit="[m]"),
    "width": Range(0.005, 0.5, unit="[m]"),
    "mass": Range(0.0, 100.0, lo_open=True, unit="[kg]"),
    "polar_inertia": Range(0.0, 10.0, lo_open=True, unit="[kg m^2]"),
    "transverse_inertia": Range(0.0, 10.0, lo_open=True, unit="[kg m^2]"),
}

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


@dataclass(frozen=True, eq=False)
class WheelType:
    """A wheel type with its normal contact law and tangential parameters.

    Construction validates every value (also ``dataclasses.replace``): the
    ranges of :data:`WHEEL_RANGES`, :data:`coaster_exudyn.contact.normal.RANGES`
    and :data:`coaster_exudyn.contact.rolling_resistance.RANGES`; the
    Polach set validates itself.

    Attributes
    ----------
    name : str
        "running", "side" or "upstop".
    radius : float
        Wheel radius R_w [m].
    width : float
        Tread width [m].
    mass : float
        Wheel mass [kg].
    polar_inertia : float
        Moment of inertia about the wheel axis [kg m^2].
    transverse_inertia : float
        Moment of inertia about a diameter through the centre [kg m^2].
    law : str
        "power" (eq. 1 of the paper, F = k d^n + c d^(n-1) d_dot; running
        wheels) or "kelvin_voigt" (eq. 2, F = k (d + delta_0) + c d_dot; side
        and upstop wheels).
    k : float
        Stiffness [N/m^n] (eq. 1) or [N/m] (eq. 2).
    c : float
        Damping [N s/m^n] (eq. 1) or [N s/m] (eq. 2).
    exponent : float
        n of eq. (1) [-]; 1 for eq. (2).
    delta_0 : float
        Initial compression (preload) of eq. (2) [m]; 0 for eq. (1).
    rolling_resistance : float
        Rolling resistance coefficient c_rr = e / R_w per unit wheel load [-]
        (the ideal ride's); the real system's offset is :attr:`rolling_offset`.
    polach : PolachParameters
        Tangential law (mu0, A, B, kA, kS).
    """
    name: str
    radius: float
    width: float
    mass: float
    polar_inertia: float
    transverse_inertia: float
    law: str
    k: float
    c: float
    exponent: float
    delta_0: float
    rolling_resistance: float
    polach: PolachParameters

    def __post_init__(self):
        where = f"wheel_types.{self.name}"
        if self.name not in WHEEL_TYPE_CODES:
            raise InputError(f"{self.name!r} is not one of {list(WHEEL_TYPE_CODES)}", where=where)
        for key, rng in WHEEL_RANGES.items():
            check_number(getattr(self, key), rng, where=f"{where}.{key}")
        normal.check_law(self.name, self.law, self.k, self.c, self.exponent, self.delta_0,
                         where=where)
        check_number(self.rolling_resistance, rolling_resistance.RANGES["rolling_resistance"],
                     where=f"{where}.rolling_resistance")
        if not isinstance(self.polach, PolachParameters):
            raise InputError(f"expected PolachParameters, got {self.polach!r}",
                             where=f"{where}.polach")

    @property
    def rolling_offset(self) -> float:
        """Offset e = c_rr R_w of the normal force along the heading [m] (real system)."""
        return rolling_resistance.offset_from_coefficient(self.rolling_resistance, self.radius)

    @property
    def code(self) -> int:
        """Type code 0 running, 1 side, 2 upstop (:data:`~coaster_exudyn.contact.normal.WHEEL_TYPE_CODES`)."""
        return WHEEL_TYPE_CODES[self.name]


def _read_wheel_type(w: "_Reader", name: str) -> WheelType:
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
    params = PolachParameters.from_mapping(mapping, source=w.source_of(), where=w.where, base=base)
    w.done()
    try:
        return WheelType(name=name, law=law, rolling_resistance=c_rr, polach=params, **values)
    except InputError as exc:   # cross-field checks (law of the type, eq. 2 linear): name the file
        raise InputError(exc.detail, source=w.source_at(exc.where), where=exc.where) from None


@dataclass(frozen=True, eq=False)
class Wheel:
    """One wheel of a bogie type.

    Attributes
    ----------
    type : str
        Wheel type name ("running", "side", "upstop").
    position : str
        "front" (x = +b) or "rear" (x = -b).
    center : ndarray (3,)
        Wheel centre in bogie axes [m].
    axis : ndarray (3,)
        Unit vector of the wheel axis in bogie axes [-].
    """
    type: str
    position: str
    center: np.ndarray
    axis: np.ndarray

    @property
    def fb_sign(self) -> float:
        """+1 for front (F) wheels, -1 for rear (B) wheels."""
        return 1.0 if self.position == "front" else -1.0


@dataclass(frozen=True, eq=False)
class BogieType:
    """A bogie (wheel carrier) type; frame origin = kingpin point.

    Attributes
    ----------
    name : str
        "left" or "right".
    half_wheelbase : float
        b: front and rear wheels at x = +-b [m].
    rail_point : ndarray (3,)
        Virtual bogie point (reference of the rail coordinate s_b) in bogie
        axes; on the rail axis in the nominal configuration [m].
    mass : float
        Bogie frame mass without wheels [kg].
    com : ndarray (3,)
        Centre of mass in bogie axes [m].
    inertia : ndarray (3, 3)
        Inertia tensor about the CM in bogie axes [kg m^2].
    wheels : tuple of Wheel
        The six wheels.
    """
    name: str
    half_wheelbase: float
    rail_point: np.ndarray
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    wheels: tuple


@dataclass(frozen=True, eq=False)
class FrontAxle:
    """The front axle (zero-car), without its bogies.

    Attributes
    ----------
    mass : float
        [kg].
    com : ndarray (3,)
        CM in front-axle axes [m].
    inertia : ndarray (3, 3)
        About the CM, front-axle axes [kg m^2].
    rear_hitch : ndarray (3,)
        Spherical joint to car 1 in front-axle axes [m].
    kingpins : ndarray (2, 3)
        Bogie frame origins (left, right) in front-axle axes [m].
    bogie_mount : str
        How the two bogies are held (``[front_axle] bogie_mount``):
        ``"pitch_joint"`` (default): the left bogie on a pitch joint, the right
        one rigid, so the bogies follow a rail twist (a rolling track's two
        rail tangents differ in pitch by gauge x roll rate); ``"rigid"``: both
        rigid to the axle, the paper's model, which lifts a running wheel on a
        twisted rail (see :class:`coaster_exudyn.real.builder.RealOptions`).
    """
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    rear_hitch: np.ndarray
    kingpins: np.ndarray
    bogie_mount: str = "pitch_joint"


@dataclass(frozen=True, eq=False)
class Seats:
    """Where the riders of one car sit: the points at which loads are assessed.

    Seats are laid out in rows (front row first) of equal seats. Each seat has
    a rider reference point (the heart or chest point: where the ride
    accelerations are assessed) and a head point ``head_height`` above it
    along the seat z axis. All positions in car axes (origin p_c, x forward,
    y left, z up). Every point must lie inside the car body box, the one
    envelope the file gives for where riders can be.

    Attributes
    ----------
    rows_x : ndarray (n_rows,)
        x of the heart point of each row [m], front row first.
    seats_y : ndarray (n_per_row,)
        y of the heart point of each seat of a row [m] (same in every row).
    seat_names : tuple of str
        Name of each seat of a row ("left", "right", ...).
    heart_z : float
        z of the heart point [m].
    head_height : float
        Head above the heart point along the seat z axis [m].
    recline : float
        Seat axes pitched back about the car y axis by this angle [rad]
        (0: the seat shares its car's axes).
    box_min, box_max : ndarray (3,)
        Corners of the car body box in car axes [m]; every heart and head
        point must lie inside it.
    """
    rows_x: np.ndarray
    seats_y: np.ndarray
    seat_names: tuple
    heart_z: float
    head_height: float
    recline: float
    box_min: np.ndarray
    box_max: np.ndarray

    @property
    def n_seats(self) -> int:
        """Seats per car."""
        return len(self.rows_x) * len(self.seats_y)

    @property
    def labels(self) -> list[str]:
        """Seat labels within a car, row-major: ``"row1.left"``, ``"row1.right"``, ..."""
        return [f"row{r + 1}.{n}" for r in range(len(self.rows_x)) for n in self.seat_names]

    @property
    def heart_points(self) -> np.ndarray:
        """(n_seats, 3) heart points in car axes [m], in :attr:`labels` order."""
        return np.array([[x, y, self.heart_z] for x in self.rows_x for y in self.seats_y],
                        dtype=float).reshape(-1, 3)

    @property
    def seat_rotation(self) -> np.ndarray:
        """(3, 3) seat axes as columns in car axes (a pitch by -recline about y)."""
        c, s = math.cos(self.recline), math.sin(self.recline)
        # reclined back: the seat z axis tilts towards -x
        return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])

    @property
    def head_offset(self) -> np.ndarray:
        """(3,) head point minus heart point in car axes [m]."""
        return self.head_height * self.seat_rotation[:, 2]


@dataclass(frozen=True, eq=False)
class CarType:
    """A car (chassis with riders), without its bogies; origin = p_c.

    Attributes
    ----------
    chassis_mass : float
        Mass without riders [kg].
    rider_count : int
        Riders per car [-].
    rider_mass : float
        Mass per rider [kg].
    com : ndarray (3,)
        CM of the loaded car (chassis + riders) in car axes [m].
    inertia : ndarray (3, 3)
        Inertia of the loaded car about its CM, car axes [kg m^2].
    front_hitch, rear_hitch : ndarray (3,)
        Spherical joints in car axes [m]; the front hitch couples to the rear
        hitch of the body ahead (front axle or previous car).
    kingpins : ndarray (2, 3)
        Kingpin positions (left, right) in car axes [m].
    drag_area : float
        Aerodynamic c_d * A [m^2].
    seats : Seats or None
        Seat layout (``[car.seats]``); None when the file has none.
    """
    chassis_mass: float
    rider_count: int
    rider_mass: float
    com: np.ndarray
    inertia: np.ndarray
    front_hitch: np.ndarray
    rear_hitch: np.ndarray
    kingpins: np.ndarray
    drag_area: float
    seats: Seats | None = None

    @property
    def mass(self) -> float:
        """Loaded car mass [kg] (chassis + riders)."""
        return self.chassis_mass + self.rider_count * self.rider_mass


@dataclass(frozen=True, eq=False)
class WheelTable:
    """Plain arrays over all wheels of all bogies (for kernels).

    Wheel ``i`` sits on bogie ``bogie[i]`` (bogie index ``2 car + side``).
    Geometry in bogie axes [m]; laws as in :class:`WheelType`.
    """
    bogie: np.ndarray        # (nw,) int, host bogie index
    car: np.ndarray          # (nw,) int, 0 = front axle
    side: np.ndarray         # (nw,) int, 0 left, 1 right
    type_code: np.ndarray    # (nw,) int, 0 running, 1 side, 2 upstop
    fb_sign: np.ndarray      # (nw,) +1 front, -1 rear
    center: np.ndarray       # (nw, 3) [m] in bogie axes
    axis: np.ndarray         # (nw, 3) unit, bogie axes
    radius: np.ndarray       # (nw,) [m]
    half_wheelbase: np.ndarray  # (nw,) [m] b of the host bogie
    rail_point: np.ndarray   # (nw, 3) [m] host bogie rail point, bogie axes
    k: np.ndarray            # (nw,) [N/m^n]
    c: np.ndarray            # (nw,) [N s/m^n]
    exponent: np.ndarray     # (nw,) [-]
    delta_0: np.ndarray      # (nw,) [m]
    rolling_offset: np.ndarray      # (nw,) [m]
    rolling_resistance: np.ndarray  # (nw,) [-]
    mu0: np.ndarray          # (nw,) Polach
    A: np.ndarray
    B: np.ndarray            # [s/m]
    kA: np.ndarray
    kS: np.ndarray
    mass: np.ndarray         # (nw,) [kg]
    polar_inertia: np.ndarray       # (nw,) [kg m^2]

    def __len__(self):
        return len(self.bogie)


@dataclass(frozen=True, eq=False)
class Train:
    """A train: front axle + ``n_cars`` identical cars, their bogies and wheels.

    Build with :meth:`from_file`. Derived quantities are properties.
    """
    name: str
    n_cars: int
    rail: RailSpec
    materials: Materials
    front_axle: FrontAxle
    car: CarType
    # plain dicts (picklable for worker processes); treat as read-only
    bogie_types: dict = field(repr=False)   # "left"/"right" -> BogieType
    wheel_types: dict = field(repr=False)   # "running"/"side"/"upstop" -> WheelType
    source: str | None = None

    # -- loading -------------------------------------------------------------
    @classmethod
    def from_file(cls, path, overrides: dict | None = None) -> "Train":
        """Load and validate a train model TOML file (see models/default.toml).

        A file with ``extends = "default.toml"`` (relative to it) holds only its
        differences from that base (see :func:`coaster_exudyn.schema.resolve_extends`);
        ``overrides`` (dotted keys, ``{"wheel_types.*.mu0": 0.3}``) replace values
        of the merged file before it is read (a study case).
        """
        path = Path(path)
        return cls.from_dict(read_toml(path, "train model file"), path, overrides)

    @classmethod
    def from_dict(cls, data: dict, source=None, overrides: dict | None = None) -> "Train":
        """The train of a parsed model file ``data`` (read from ``source``).

        ``extends`` is resolved relative to ``source``; ``overrides`` as in
        :meth:`from_file`. Every error names the file that holds the key.
        """
        data, origins = resolve_extends(data, source, "train model file")
        if overrides:
            data = with_overrides(data, overrides, source=source)
        return cls._from_dict(data, source, origins)

    @classmethod
    def _from_dict(cls, data, source, origins=None) -> "Train":
        top = _Reader(data, "", source, TABLE_KEYS[""], origins)
        at = top.source_at
        tr = top.sub("train", TABLE_KEYS["train"])
        name = tr.string("name")
        n_cars = tr.integer("n_cars", 1, 50)
        tr.done()

        rr = top.sub("rail", TABLE_KEYS["rail"])
        rail = RailSpec(gauge=rr.number("gauge", _rng(0.3, 3.0, unit="[m]")),
                        rail_radius=rr.number("rail_radius", _rng(0.01, 0.2, unit="[m]")),
                        rail_offset=rr.number("rail_offset", _rng(-2.0, 2.0, unit="[m]")))
        rr.done()

        mr = top.sub("materials", TABLE_KEYS["materials"])
        materials = Materials(
            tread_youngs_modulus=mr.number("tread_youngs_modulus", YOUNGS_MODULUS_RANGE),
            tread_poisson_ratio=mr.number("tread_poisson_ratio", POISSON_RATIO_RANGE),
            rail_youngs_modulus=mr.number("rail_youngs_modulus", YOUNGS_MODULUS_RANGE),
            rail_poisson_ratio=mr.number("rail_poisson_ratio", POISSON_RATIO_RANGE))
        mr.done()

        wt = top.sub("wheel_types", TABLE_KEYS["wheel_types"])
        wheel_types = {wname: _read_wheel_type(wt.sub(wname, TABLE_KEYS["wheel_type"]), wname)
                       for wname in WHEEL_TYPE_CODES}
        wt.done()

        bt = top.sub("bogie_types", TABLE_KEYS["bogie_types"])
        bogie_types = {}
        for side in SIDES:
            b = bt.sub(side, TABLE_KEYS["bogie_type"])
            half_wb = b.number("half_wheelbase", _rng(0.05, 1.0, unit="[m]"))
            rail_point = b.array("rail_point", (3,), _rng(-2.0, 2.0, unit="[m]"))
            wheels = []
            raw_wheels = b.raw("wheels")
            if not isinstance(raw_wheels, list) or len(raw_wheels) != 6:
                raise InputError("expected a list of 6 wheels (running, side, upstop; "
                                 "front and rear)", source=at(f"bogie_types.{side}.wheels"),
                                 where=f"bogie_types.{side}.wheels")
            for i, raw in enumerate(raw_wheels):
                wr = b.item("wheels", i, TABLE_KEYS["wheel"])
                wheel = Wheel(type=wr.string("type", set(WHEEL_TYPE_CODES)),
                              position=wr.string("position", {"front", "rear"}),
                              center=wr.array("center", (3,), _rng(-2.0, 2.0, unit="[m]")),
                              axis=wr.unit_vector("axis"))
                wr.done()
                _check_wheel(wheel, wheel_types[wheel.type], half_wb, rail_point,
                             rail.rail_radius, at, f"bogie_types.{side}.wheels[{i}]")
                wheels.append(wheel)
            combos = sorted((w.type, w.position) for w in wheels)
            expected = sorted((t, p) for t in WHEEL_TYPE_CODES for p in ("front", "rear"))
            if combos != expected:
                raise InputError(f"need one wheel per type and position, got {combos}",
                                 source=at(f"bogie_types.{side}.wheels"),
                                 where=f"bogie_types.{side}.wheels")
            bogie_types[side] = BogieType(
                name=side, half_wheelbase=half_wb, rail_point=rail_point,
                mass=b.number("mass", _rng(0.0, 1e4, lo_open=True, unit="[kg]")),
                com=b.array("com", (3,), _rng(-2.0, 2.0, unit="[m]")),
                inertia=b.inertia("inertia"), wheels=tuple(wheels))
            b.done()
        bt.done()

        fr = top.sub("front_axle", TABLE_KEYS["front_axle"])
        front_axle = FrontAxle(mass=fr.number("mass", _rng(0.0, 1e5, lo_open=True, unit="[kg]")),
                               com=fr.array("com", (3,), _rng(-5.0, 5.0, unit="[m]")),
                               inertia=fr.inertia("inertia"),
                               rear_hitch=fr.array("rear_hitch", (3,), _rng(-5.0, 5.0, unit="[m]")),
                               kingpins=fr.array("kingpins", (2, 3), _rng(-5.0, 5.0, unit="[m]")),
                               bogie_mount=fr.string("bogie_mount", BOGIE_MOUNTS,
                                                     default="pitch_joint"))
        _check_kingpins(front_axle.kingpins, bogie_types, rail, at, "front_axle.kingpins")
        fr.done()

        cr = top.sub("car", TABLE_KEYS["car"])
        car = CarType(chassis_mass=cr.number("chassis_mass", _rng(0.0, 1e5, lo_open=True, unit="[kg]")),
                      rider_count=cr.integer("rider_count", 0, 40),
                      rider_mass=cr.number("rider_mass", _rng(0.0, 300.0, unit="[kg]")),
                      com=cr.array("com", (3,), _rng(-10.0, 10.0, unit="[m]")),
                      inertia=cr.inertia("inertia"),
                      front_hitch=cr.array("front_hitch", (3,), _rng(-10.0, 10.0, unit="[m]")),
                      rear_hitch=cr.array("rear_hitch", (3,), _rng(-10.0, 10.0, unit="[m]")),
                      kingpins=cr.array("kingpins", (2, 3), _rng(-10.0, 10.0, unit="[m]")),
                      drag_area=cr.number("drag_area", _rng(0.0, 20.0, unit="[m^2]")),
                      seats=_read_seats(cr) if "seats" in cr.table else None)
        if car.seats is not None and car.rider_count not in (0, car.seats.n_seats):
            raise InputError(f"{car.seats.n_seats} seats in [car.seats] but rider_count = "
                             f"{car.rider_count}; allowed: 0 (empty car) or the number of seats",
                             source=at("car.rider_count"), where="car.rider_count")
        _check_kingpins(car.kingpins, bogie_types, rail, at, "car.kingpins")
        if car.front_hitch[0] <= 0.0:
            raise InputError("front hitch must be ahead of p_c (x > 0)",
                             source=at("car.front_hitch"), where="car.front_hitch")
        if car.rear_hitch[0] >= 0.0 or front_axle.rear_hitch[0] >= 0.0:
            raise InputError("rear hitch must be behind the body origin (x < 0)",
                             source=at("car.rear_hitch"), where="car.rear_hitch")
        cr.done()
        top.done()
        return cls(name=name, n_cars=n_cars, rail=rail, materials=materials,
                   front_axle=front_axle, car=car, bogie_types=bogie_types,
                   wheel_types=wheel_types, source=str(source))

    # -- derived quantities --------------------------------------------------
    @property
    def n_bogies(self) -> int:
        """Number of bogies: 2 per car plus 2 of the front axle."""
        return 2 * (self.n_cars + 1)

    @property
    def n_bodies(self) -> int:
        """Rigid bodies of :meth:`body_names` order (front axle, cars, bogies)."""
        return 3 * (self.n_cars + 1)

    def bogie_mass(self, side: str) -> float:
        """Bogie frame plus its six wheels [kg]."""
        bt = self.bogie_types[side]
        return bt.mass + sum(self.wheel_types[w.type].mass for w in bt.wheels)

    @property
    def total_mass(self) -> float:
        """Whole train with riders, bogies and wheels [kg]."""
        bogies = sum(self.bogie_mass(s) for s in SIDES)
        return self.front_axle.mass + self.n_cars * self.car.mass + (self.n_cars + 1) * bogies

    @property
    def wheel_labels(self) -> list[tuple[int, str, str, str]]:
        """(car index (0 = front axle), "left"/"right", wheel type, "front"/"rear"),
        in :meth:`wheel_table` order."""
        return [(c, side, w.type, w.position)
                for c in range(self.n_cars + 1) for side in SIDES
                for w in self.bogie_types[side].wheels]

    def body_names(self) -> list[str]:
        """Names in body order: per car index c (0 = front axle) the body, then its
        left and right bogie: body index of bogie ``2 c + side`` is ``3 c + 1 + side``."""
        names = []
        for c in range(self.n_cars + 1):
            body = "front_axle" if c == 0 else f"car{c}"
            names += [body, f"{body}.bogie_left", f"{body}.bogie_right"]
        return names

    @property
    def seat_names(self) -> list[str]:
        """Names of every seat of the train, car by car: ``"car2.row1.left"``.
        Without ``[car.seats]`` each car has one seat ``"cm"`` at its CM."""
        labels = self.car.seats.labels if self.car.seats is not None else ["cm"]
        return [f"car{c + 1}.{lab}" for c in range(self.n_cars) for lab in labels]

    def seat_points(self) -> np.ndarray:
        """(n_seats_per_car, 3) heart points in car axes [m] (the CM without seats)."""
        if self.car.seats is None:
            return np.asarray(self.car.com, float).reshape(1, 3)
        return self.car.seats.heart_points

    def bogie_body_inertia(self, side: str):
        """Mass [kg], CM [m] (bogie axes) and inertia about that CM [kg m^2] of the
        bogie frame with its wheels taken as rigid (no spin)."""
        bt = self.bogie_types[side]
        parts = [(bt.mass, bt.com, bt.inertia)]
        for w in bt.wheels:
            wt = self.wheel_types[w.type]
            a = w.axis
            J = wt.transverse_inertia * np.eye(3) + (wt.polar_inertia - wt.transverse_inertia) * np.outer(a, a)
            parts.append((wt.mass, w.center, J))
        return combine_rigid_parts(parts)

    def wheel_table(self) -> WheelTable:
        """Plain arrays over all wheels of all bogies, in :attr:`wheel_labels` order."""
        rows = []
        for c in range(self.n_cars + 1):
            for si, side in enumerate(SIDES):
                bt = self.bogie_types[side]
                for w in bt.wheels:
                    rows.append((2 * c + si, c, si, w, self.wheel_types[w.type], bt))

        def col(f, dtype=float):
            a = np.array([f(*r) for r in rows], dtype=dtype)
            a.setflags(write=False)
            return a

        return WheelTable(
            bogie=col(lambda b, c, s, w, t, bt: b, int), car=col(lambda b, c, s, w, t, bt: c, int),
            side=col(lambda b, c, s, w, t, bt: s, int),
            type_code=col(lambda b, c, s, w, t, bt: t.code, int),
            fb_sign=col(lambda b, c, s, w, t, bt: w.fb_sign),
            center=col(lambda b, c, s, w, t, bt: w.center),
            axis=col(lambda b, c, s, w, t, bt: w.axis),
            radius=col(lambda b, c, s, w, t, bt: t.radius),
            half_wheelbase=col(lambda b, c, s, w, t, bt: bt.half_wheelbase),
            rail_point=col(lambda b, c, s, w, t, bt: bt.rail_point),
            k=col(lambda b, c, s, w, t, bt: t.k), c=col(lambda b, c, s, w, t, bt: t.c),
            exponent=col(lambda b, c, s, w, t, bt: t.exponent),
            delta_0=col(lambda b, c, s, w, t, bt: t.delta_0),
            rolling_offset=col(lambda b, c, s, w, t, bt: t.rolling_offset),
            rolling_resistance=col(lambda b, c, s, w, t, bt: t.rolling_resistance),
            mu0=col(lambda b, c, s, w, t, bt: t.polach.mu0),
            A=col(lambda b, c, s, w, t, bt: t.polach.A),
            B=col(lambda b, c, s, w, t, bt: t.polach.B),
            kA=col(lambda b, c, s, w, t, bt: t.polach.kA),
            kS=col(lambda b, c, s, w, t, bt: t.polach.kS),
            mass=col(lambda b, c, s, w, t, bt: t.mass),
            polar_inertia=col(lambda b, c, s, w, t, bt: t.polar_inertia))

    def check_track(self, track) -> None:
        """Raise InputError unless the track's rails are the ones the train is
        built for: gauge and rail offset within 1 mm (CHECK_TRACK_TOLERANCE),
        the rail radius equal within 1e-6 m (RAIL_RADIUS_TOLERANCE).

        The train file's ``[rail]`` table and the track file give the same
        rail; the track's value is what the contact kernel uses, the train's
        where the wheel centres sit (R_w + R_R from the rail axis)."""
        for key in ("gauge", "rail_radius", "rail_offset"):
            mine = getattr(self.rail, key)
            theirs = float(getattr(track, key))
            tol = RAIL_RADIUS_TOLERANCE if key == "rail_radius" else CHECK_TRACK_TOLERANCE
            if abs(mine - theirs) > tol:
                where_track = getattr(track, "source", None) or getattr(track, "name", "the track")
                raise InputError(
                    f"train is built for {key} = {mine} m but the track ({where_track}, key "
                    f"{key}) has {theirs} m (allowed difference {tol:g} m)",
                    source=self.source, where=f"rail.{key}")


MAX_RECLINE_DEG = 60.0
"""[deg] largest seat recline accepted in ``car.seats.recline_deg``."""


def _read_seats(car_reader) -> Seats:
    """``[car.seats]``: rows, seats per row, heart point, head height, body box."""
    sr = car_reader.sub("seats", TABLE_KEYS["seats"])

    def vector(key, lo, hi):
        raw = sr.raw(key)
        n = len(raw) if isinstance(raw, list) and raw else 1
        return sr.array(key, (n,), _rng(lo, hi, unit="[m]"))

    rows_x = vector("rows_x", -10.0, 10.0)
    if np.any(np.diff(rows_x) >= 0.0):
        raise InputError(f"rows_x must be front row first (strictly decreasing x), got "
                         f"{rows_x.tolist()}", source=sr.source_of(f"rows_x"), where=f"{sr.where}.rows_x")
    seats_y = vector("seats_y", -5.0, 5.0)
    names = sr.raw("seat_names")
    if (not isinstance(names, list) or len(names) != len(seats_y)
            or not all(isinstance(n, str) and n.isidentifier() for n in names)
            or len(set(names)) != len(names)):
        raise InputError(f"expected {len(seats_y)} distinct names (letters, digits, _), one per "
                         f"entry of seats_y, got {names!r}", source=sr.source_of(f"seat_names"),
                         where=f"{sr.where}.seat_names")
    seats = Seats(rows_x=rows_x, seats_y=seats_y, seat_names=tuple(names),
                  heart_z=sr.number("heart_z", _rng(-10.0, 10.0, unit="[m]")),
                  head_height=sr.number("head_height", _rng(0.0, 1.5, unit="[m]")),
                  recline=math.radians(sr.number("recline_deg", _rng(-MAX_RECLINE_DEG, MAX_RECLINE_DEG,
                                                          unit="[deg]"), default=0.0)),
                  box_min=sr.array("box_min", (3,), _rng(-10.0, 10.0, unit="[m]")),
                  box_max=sr.array("box_max", (3,), _rng(-10.0, 10.0, unit="[m]")))
    if np.any(seats.box_max <= seats.box_min):
        raise InputError(f"box_max {seats.box_max.tolist()} must exceed box_min "
                         f"{seats.box_min.tolist()} in x, y and z", source=sr.source_of(f"box_max"),
                         where=f"{sr.where}.box_max")
    lo, hi = seats.box_min - _GEOMETRY_TOLERANCE, seats.box_max + _GEOMETRY_TOLERANCE
    box = f"[{seats.box_min.tolist()}, {seats.box_max.tolist()}] m (car axes, box_min/box_max)"
    n_per = len(seats_y)
    for i, p in enumerate(seats.heart_points):
        bad = (p < lo) | (p > hi)
        if bad.any():
            axis = int(np.argmax(bad))
            key = (f"rows_x[{i // n_per}]", f"seats_y[{i % n_per}]", "heart_z")[axis]
            raise InputError(f"heart point of seat {seats.labels[i]} at {p.round(4).tolist()} m "
                             f"lies outside the car body box {box}", source=sr.source_of(f"{key}"),
                             where=f"{sr.where}.{key}")
        head = p + seats.head_offset
        if np.any((head < lo) | (head > hi)):
            raise InputError(f"head of seat {seats.labels[i]} at {head.round(4).tolist()} m "
                             f"lies outside the car body box {box}", source=sr.source_of(f"head_height"),
                             where=f"{sr.where}.head_height")
    sr.done()
    return seats


def combine_rigid_parts(parts):
    """Mass, CM and inertia about the CM of rigidly joined parts (m, c, J_c)."""
    m = sum(p[0] for p in parts)
    com = sum(p[0] * np.asarray(p[1]) for p in parts) / m
    J = np.zeros((3, 3))
    for mi, ci, Ji in parts:
        d = np.asarray(ci) - com
        J += Ji + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, com, J


def _check_wheel(wheel, wtype, half_wb, rail_point, rail_radius, at, where):
    """Wheel at x = +-b and at R_w + R_R from the rail axis (x line through rail_point);
    ``at(where)`` is the file that holds the key ``where``."""
    if abs(wheel.center[0] - wheel.fb_sign * half_wb) > _GEOMETRY_TOLERANCE:
        raise InputError(f"{wheel.position} wheel must be at x = {wheel.fb_sign * half_wb} m "
                         f"(+-half_wheelbase), got {wheel.center[0]}", source=at(f"{where}.center"),
                         where=f"{where}.center")
    radial = wheel.center[1:] - rail_point[1:]
    expected = wtype.radius + rail_radius
    if abs(np.linalg.norm(radial) - expected) > _GEOMETRY_TOLERANCE:
        raise InputError(f"wheel centre must be R_w + R_rail = {expected:.6g} m from the "
                         f"rail axis, got {np.linalg.norm(radial):.6g} m", source=at(f"{where}.center"),
                         where=f"{where}.center")
    # running above, upstop below, side beside the rail (axes y, y, z)
    direction = {"running": np.array([0.0, 1.0]), "upstop": np.array([0.0, -1.0])}
    if wheel.type in direction:
        ok = radial @ direction[wheel.type] > expected * (1 - 1e-9) and abs(wheel.axis[1]) > 1 - 1e-9
    else:
        ok = abs(radial[0]) > expected * (1 - 1e-9) and abs(wheel.axis[2]) > 1 - 1e-9
    if not ok:
        raise InputError(f"{wheel.type} wheel must be "
                         + {"running": "above the rail with axis along y",
                            "upstop": "below the rail with axis along y",
                            "side": "beside the rail with axis along z"}[wheel.type],
                         source=at(where), where=where)


def _check_kingpins(kingpins, bogie_types, rail, at, where):
    """Kingpins at (0, +-gauge/2, z_k) with z_k + rail_point_z = rail_offset."""
    for si, side in enumerate(SIDES):
        rp = bogie_types[side].rail_point
        expected = np.array([-rp[0], (0.5 if si == 0 else -0.5) * rail.gauge - rp[1],
                             rail.rail_offset - rp[2]])
        if np.max(np.abs(kingpins[si] - expected)) > _GEOMETRY_TOLERANCE:
            raise InputError(f"{side} kingpin must be at {expected.tolist()} m so the bogie "
                             f"rail point lies on the rail axis (gauge {rail.gauge} m, "
                             f"rail_offset {rail.rail_offset} m), got {kingpins[si].tolist()}",
                             source=at(f"{where}[{si}]"), where=f"{where}[{si}]")

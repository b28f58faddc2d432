"""The train's parameter dataclasses: rail, materials, wheel types, wheels,
bogies, front axle, seats, cars and the kernels' wheel table.

Frozen, SI units, read-only arrays; :mod:`.reader` builds them from a model
file and :class:`.model.Train` holds them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..contact import normal, rolling_resistance
from ..contact.normal import WHEEL_TYPE_CODES
from ..contact.polach import PolachParameters
from ..errors import InputError
from ..schema import Range, check_number

SIDES = ("left", "right")
"""Bogie sides in index order: 0 = left (+y), 1 = right (-y)."""

#: How the front axle's bogies may be held (``[front_axle] bogie_mount``).
BOGIE_MOUNTS = ("pitch_joint", "rigid")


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


def combine_rigid_parts(parts):
    """Mass, CM and inertia about the CM of rigidly joined parts (m, c, J_c)."""
    m = sum(p[0] for p in parts)
    com = sum(p[0] * np.asarray(p[1]) for p in parts) / m
    J = np.zeros((3, 3))
    for mi, ci, Ji in parts:
        d = np.asarray(ci) - com
        J += Ji + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, com, J

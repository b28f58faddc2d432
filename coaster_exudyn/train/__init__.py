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

Modules: :mod:`.parts` (the parameter dataclasses), :mod:`.reader` (the
file's tables, one read step each), :mod:`.checks` (cross-field geometry
checks), :mod:`.model` (:class:`Train`). A model file may ``extends`` another
and hold only its differences (``models/long.toml``).
"""
from .checks import GEOMETRY_TOLERANCE
from .model import CHECK_TRACK_TOLERANCE, RAIL_RADIUS_TOLERANCE, Train
from .parts import (BOGIE_MOUNTS, SIDES, WHEEL_RANGES, BogieType, CarType, FrontAxle,
                    Materials, RailSpec, Seats, Wheel, WheelTable, WheelType,
                    combine_rigid_parts)
from .reader import MAX_RECLINE_DEG, TABLE_KEYS

__all__ = ["Train", "RailSpec", "Materials", "WheelType", "Wheel", "BogieType", "FrontAxle",
           "Seats", "CarType", "WheelTable", "SIDES", "BOGIE_MOUNTS", "WHEEL_RANGES",
           "TABLE_KEYS", "MAX_RECLINE_DEG", "GEOMETRY_TOLERANCE", "CHECK_TRACK_TOLERANCE",
           "RAIL_RADIUS_TOLERANCE", "combine_rigid_parts"]

"""The train as one object: :class:`Train` with its loading constructors,
derived quantities (masses, labels, the kernels' wheel table) and the check
that a track has the rails the train is built for."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, read_toml
from ..schema import resolve_extends, with_overrides
from .parts import SIDES, CarType, FrontAxle, Materials, RailSpec, WheelTable, combine_rigid_parts
from .reader import read_train

CHECK_TRACK_TOLERANCE = 1e-3
"""[m] allowed mismatch of gauge and rail offset in check_track."""
RAIL_RADIUS_TOLERANCE = 1e-6
"""[m] allowed mismatch of the rail radius in check_track: the wheel centres
sit at R_w + R_R of the train file while the contact kernel measures the
penetration against the track's R_R, so any difference is a false
penetration of every wheel (1 mm is half the running wheels' static
deflection)."""


@dataclass(frozen=True, eq=False)
class Train:
    """A train: front axle + ``n_cars`` identical cars, their bogies and wheels.

    Build with :meth:`from_file` (or :meth:`from_dict` for a parsed file).
    Derived quantities are properties.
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
        return cls(**read_train(data, source, origins))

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

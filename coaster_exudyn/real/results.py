"""Results of a real-system run: one typed object, one directory on disk.

``RideResult.save(directory)`` writes ``arrays.npz`` (all time series),
``metadata.json`` (parameters, versions, seed, wall time, partial flag and
message) and, when the run wrote one, keeps the Exudyn solution file
``solution.txt`` beside them for replay in Exudyn's viewer.
``RideResult.load(directory)`` reads it back.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import jsonfile
from ..contact import kernel as contact_kernel

DIAG_NAMES = tuple(contact_kernel.DIAG_COLUMNS[i] for i in range(contact_kernel.D_NCOLS))
"""Column names of ``wheel_diag`` (the kernel's diagnostics, SI units)."""

_ARRAYS = ("t", "s_z", "v", "car_acc", "car_acc_ideal", "wheel_diag", "kinetic", "potential",
           "elastic", "dissipated", "drive_work", "drive_force", "constraint_residual")
_SEAT_ARRAYS = ("seat_acc", "seat_acc_ideal", "car_omega", "car_alpha", "car_omega_ideal",
                "car_alpha_ideal")
"""Per-seat arrays; absent (None) in results written before seats existed."""


@dataclass(frozen=True, eq=False)
class WheelSeries:
    """One wheel's diagnostics over time (:meth:`RideResult.wheel`), SI units."""
    label: tuple
    t: np.ndarray
    s: np.ndarray
    delta: np.ndarray
    delta_dot: np.ndarray
    normal_force: np.ndarray
    creep_force_heading: np.ndarray
    creep_force_lateral: np.ndarray
    creepage_x: np.ndarray
    creepage_y: np.ndarray
    spin: np.ndarray
    elastic_energy: np.ndarray
    contact_power: np.ndarray
    creep_power: np.ndarray
    rolling_resistance_power: np.ndarray
    rolling_speed: np.ndarray


@dataclass(eq=False)
class RideResult:
    """Time series of a real-system run.

    Attributes
    ----------
    t : (nt,) [s] time from the start of the run.
    s_z : (nt,) [m] prescribed front-axle centerline coordinate.
    v : (nt,) [m/s] prescribed speed ds_z/dt.
    car_acc : (nt, n_cars, 3) [g] chassis CM acceleration as a rider feels it
        (gravity included: standing still reads (0, 0, 1)), car axes x, y, z.
    car_acc_ideal : (nt, n_cars, 3) [g] the same for the ideal (rigid) train.
    wheel_diag : (nt, n_wheels, 14) kernel diagnostics, see DIAG_NAMES.
    kinetic, potential, elastic : (nt,) [J] energies (potential from z = 0).
    dissipated : (nt,) [J] energy dissipated by contact damping, creep and
        rolling resistance since the start.
    drive_work : (nt,) [J] work done by the prescribed drive since the start.
    drive_force : (nt,) [N] drive force on the front axle along t_CL.
    constraint_residual : (nt,) [m] drive constraint residual.
    wheel_labels : list of (car, side, wheel type, front/rear).
    metadata : dict, JSON-serializable; ``metadata["seats"]`` holds the seat
        geometry (``head_offset``, ``seat_rotation``, ``car_of_seat``).
    partial : bool, True when the run stopped early (see ``message``).
    seat_names : list of str, ``"car2.row1.left"``, the columns of ``seat_acc``.
    seat_acc : (nt, n_seats, 3) [g] felt load at each seat's reference (heart)
        point in seat axes, from the car's CM load, angular velocity and
        angular acceleration (:func:`coaster_exudyn.ideal.gloads.seat_felt_gloads`).
    seat_acc_ideal : (nt, n_seats, 3) [g] the same for the ideal train.
    car_omega, car_alpha : (nt, n_cars, 3) [rad/s], [rad/s^2] angular velocity
        and acceleration of each car in car axes; ``*_ideal`` for the ideal train.
    """
    t: np.ndarray
    s_z: np.ndarray
    v: np.ndarray
    car_acc: np.ndarray
    car_acc_ideal: np.ndarray
    wheel_diag: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    elastic: np.ndarray
    dissipated: np.ndarray
    drive_work: np.ndarray
    drive_force: np.ndarray
    constraint_residual: np.ndarray
    wheel_labels: list
    metadata: dict = field(default_factory=dict)
    partial: bool = False
    message: str = ""
    seat_names: list = field(default_factory=list)
    seat_acc: np.ndarray | None = None
    seat_acc_ideal: np.ndarray | None = None
    car_omega: np.ndarray | None = None
    car_alpha: np.ndarray | None = None
    car_omega_ideal: np.ndarray | None = None
    car_alpha_ideal: np.ndarray | None = None

    def seat_loads(self, ideal: bool = False):
        """The seat loads as a :class:`~coaster_exudyn.ideal.gloads.SeatLoads`
        (real train, or the ideal one with ``ideal=True``); None when the
        result has no seat arrays."""
        from ..ideal.gloads import SeatLoads
        acc = self.seat_acc_ideal if ideal else self.seat_acc
        if acc is None:
            return None
        seats = self.metadata.get("seats", {})
        return SeatLoads(t=self.t, s_z=self.s_z, names=list(self.seat_names), acc=acc,
                         car_omega=self.car_omega_ideal if ideal else self.car_omega,
                         car_alpha=self.car_alpha_ideal if ideal else self.car_alpha,
                         car_of_seat=np.asarray(seats.get("car_of_seat", []), int),
                         head_offset=np.asarray(seats.get("head_offset", [0.0, 0.0, 0.0]), float),
                         seat_rotation=np.asarray(seats.get("seat_rotation", np.eye(3)), float))

    @property
    def wheel_normal_force(self) -> np.ndarray:
        """(nt, n_wheels) [N] normal force of every wheel."""
        return self.wheel_diag[:, :, contact_kernel.D_FN]

    @property
    def t_start(self) -> float:
        """Start of the run on the ideal ride's clock [s] (``metadata["t_start"]``, 0 if not recorded)."""
        return float(self.metadata.get("t_start", 0.0) or 0.0)

    @property
    def ride_time(self) -> np.ndarray:
        """The sample times on the ideal ride's clock [s]: ``t`` + :attr:`t_start`."""
        return np.asarray(self.t, float) + self.t_start

    @property
    def n_cars(self) -> int:
        return int(self.car_acc.shape[1])

    def wheel_index(self, car: int, side: str, wheel_type: str, position: str) -> int:
        """Column of a wheel by its label; raises KeyError naming the label."""
        key = (car, side, wheel_type, position)
        for i, lab in enumerate(self.wheel_labels):
            if tuple(lab) == key:
                return i
        raise KeyError(f"no wheel {key}; labels are (car, side, type, front/rear)")

    def wheel(self, car, side: str, wheel_type: str, position: str) -> "WheelSeries":
        """Time series of one wheel by name, e.g. ``wheel("car1", "left", "running", "front")``.

        ``car`` is ``"front_axle"``, ``"car<i>"`` or the number (0 = front
        axle). The returned object has one (nt,) array per diagnostics
        column, named as in :data:`DIAG_NAMES` (``.normal_force`` [N],
        ``.delta`` [m], ...), so no kernel column number is needed outside
        the contact package.
        """
        if isinstance(car, str):
            if car == "front_axle":
                car = 0
            elif car.startswith("car") and car[3:].isdigit():
                car = int(car[3:])
            else:
                raise KeyError(f"car {car!r}: expected 'front_axle' or 'car<i>'")
        i = self.wheel_index(int(car), side, wheel_type, position)
        return WheelSeries(label=tuple(self.wheel_labels[i]), t=self.t,
                           **{name: self.wheel_diag[:, i, col] for col, name in enumerate(DIAG_NAMES)})

    def total_energy(self) -> np.ndarray:
        """T + V + elastic + dissipated - drive work [J]: constant if balanced."""
        return self.kinetic + self.potential + self.elastic + self.dissipated - self.drive_work

    def save(self, directory) -> Path:
        """Write arrays.npz and metadata.json into ``directory``."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        arrays = {k: getattr(self, k) for k in _ARRAYS}
        arrays.update({k: getattr(self, k) for k in _SEAT_ARRAYS if getattr(self, k) is not None})
        # uncompressed: 16 MB against 11.8 MB for 5 s of 3 cars, but 0.03 s
        # against 0.33 s to write (a case of the demo; a 0.3 s study case)
        np.savez(d / "arrays.npz", **arrays)
        return self.save_metadata(d)

    def save_metadata(self, directory) -> Path:
        """Write metadata.json into ``directory`` (also done by :meth:`save`)."""
        d = Path(directory)
        meta = dict(self.metadata)
        meta["seat_names"] = list(self.seat_names)
        meta.update(partial=self.partial, message=self.message,
                    wheel_labels=[list(x) for x in self.wheel_labels],
                    wheel_diag_columns=list(DIAG_NAMES))
        (d / "metadata.json").write_text(jsonfile.dumps(meta))
        return d

    @classmethod
    def load(cls, directory) -> "RideResult":
        d = Path(directory)
        with np.load(d / "arrays.npz") as z:
            arrays = {k: z[k] for k in _ARRAYS}
            arrays.update({k: z[k] for k in _SEAT_ARRAYS if k in z.files})
        meta = json.loads((d / "metadata.json").read_text())
        arrays["seat_names"] = list(meta.pop("seat_names", []))
        labels = [tuple(x) for x in meta.pop("wheel_labels")]
        partial = bool(meta.pop("partial", False))
        message = meta.pop("message", "")
        meta.pop("wheel_diag_columns", None)
        return cls(**arrays, wheel_labels=labels, metadata=meta, partial=partial, message=message)


def attach_seat_loads(result, track, train, a, car_omega, car_alpha, kin=None):
    """Add the seat arrays to ``result`` (real: from the recorded car motion;
    ideal: from the ideal kinematics at the result's s_z, v and ``a`` [m/s^2];
    ``kin`` that kinematics if solved already).

    The ideal part is computed like ``car_acc_ideal``: when it fails (an
    impossible station) it is nan and the real seat loads are kept.
    """
    from ..ideal.gloads import felt_gloads, seat_loads_from_car
    from ..ideal.kinematics import solve_kinematics
    real = seat_loads_from_car(result.t, result.s_z, result.car_acc, car_omega, car_alpha, train)
    n, nc = len(result.t), train.n_cars
    try:
        if not n:
            raise ValueError("no samples")
        if kin is None:
            kin = solve_kinematics(track, train, result.s_z)
        v = np.asarray(result.v, float)[:, None, None]
        a = np.asarray(a, float)[:, None, None]
        R = kin.car_rotation
        to_car = lambda w: np.einsum("...ji,...j->...i", R, w)  # noqa: E731  R^T w per car
        om_i = to_car(kin.car_omega * v)
        al_i = to_car(kin.d_car_omega * v * v + kin.car_omega * a)
        felt_i = felt_gloads(R, kin.dd_car_com * v * v + kin.d_car_com * a)
        ideal = seat_loads_from_car(result.t, result.s_z, felt_i, om_i, al_i, train).acc
    except Exception:  # the ideal comparison must not lose the real results
        om_i = al_i = np.full((n, nc, 3), np.nan)
        ideal = np.full_like(real.acc, np.nan)
    result.seat_names = list(real.names)
    result.seat_acc, result.seat_acc_ideal = real.acc, ideal
    result.car_omega, result.car_alpha = real.car_omega, real.car_alpha
    result.car_omega_ideal, result.car_alpha_ideal = om_i, al_i
    result.metadata["seats"] = dict(head_offset=real.head_offset.tolist(),
                                    seat_rotation=real.seat_rotation.tolist(),
                                    car_of_seat=real.car_of_seat.tolist())
    return result

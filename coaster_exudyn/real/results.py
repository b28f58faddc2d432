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

from ..contact import kernel as K

DIAG_NAMES = tuple(K.DIAG_COLUMNS[i] for i in range(K.D_NCOLS))
"""Column names of ``wheel_diag`` (the kernel's diagnostics, SI units)."""

_ARRAYS = ("t", "s_z", "v", "car_acc", "car_acc_ideal", "wheel_diag", "kinetic", "potential",
           "elastic", "dissipated", "drive_work", "drive_force", "constraint_residual")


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
    metadata : dict, JSON-serializable.
    partial : bool, True when the run stopped early (see ``message``).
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

    @property
    def wheel_normal_force(self) -> np.ndarray:
        """(nt, n_wheels) [N] normal force of every wheel."""
        return self.wheel_diag[:, :, K.D_FN]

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

    def total_energy(self) -> np.ndarray:
        """T + V + elastic + dissipated - drive work [J]: constant if balanced."""
        return self.kinetic + self.potential + self.elastic + self.dissipated - self.drive_work

    def save(self, directory) -> Path:
        """Write arrays.npz and metadata.json into ``directory``."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(d / "arrays.npz", **{k: getattr(self, k) for k in _ARRAYS})
        meta = dict(self.metadata)
        meta.update(partial=self.partial, message=self.message,
                    wheel_labels=[list(x) for x in self.wheel_labels],
                    wheel_diag_columns=list(DIAG_NAMES))
        (d / "metadata.json").write_text(json.dumps(meta, indent=2, default=_json_default))
        return d

    @classmethod
    def load(cls, directory) -> "RideResult":
        d = Path(directory)
        with np.load(d / "arrays.npz") as z:
            arrays = {k: z[k] for k in _ARRAYS}
        meta = json.loads((d / "metadata.json").read_text())
        labels = [tuple(x) for x in meta.pop("wheel_labels")]
        partial = bool(meta.pop("partial", False))
        message = meta.pop("message", "")
        meta.pop("wheel_diag_columns", None)
        return cls(**arrays, wheel_labels=labels, metadata=meta, partial=partial, message=message)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    return str(o)

"""The decay map's configuration file (layout in ``scripts/decay_map.toml``):
``track``, ``train``, ``[ride]``, ``[stations]``, ``[impulse]``, ``[run]``, ``[fit]``,
``[model]``, ``[stability]``, read by :class:`coaster_exudyn.schema.Reader` into a
:class:`DecayMapConfig`; the runs are in :mod:`coaster_exudyn.app.decay_map`."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import schema
from ..analysis.decay_map import CASES, DIRECTIONS
from ..errors import InputError, read_toml
from ..schema import Range


#: The ranges of the config's numbers (the one statement of what each may be).
RANGES = {
    "s_from": Range(unit="[m]"), "s_to": Range(unit="[m]"),
    "spacing": Range(0.0, 1e4, lo_open=True, unit="[m]"),
    "force": Range(0.0, 1e6, lo_open=True, unit="[N]"),
    "torque": Range(0.0, 1e6, lo_open=True, unit="[N m]"),
    "pulse_duration": Range(0.0, 1.0, lo_open=True, unit="[s]"),
    "pre": Range(0.0, 1e5, unit="[s]"), "post": Range(0.0, 60.0, lo_open=True, unit="[s]"),
    "step": Range(0.0, 0.01, lo_open=True, unit="[s]"),
    "output_step": Range(0.0, 0.1, lo_open=True, unit="[s]"),
    "fit_delay": Range(0.0, 1e5, unit="[s]"),
    "f_min": Range(0.0, 1e3, lo_open=True, unit="[Hz]"),
    "f_max": Range(0.0, 1e4, lo_open=True, unit="[Hz]"),
    "ride_s_start": Range(0.0, 1e5, unit="[m]"), "ride_v_start": Range(0.0, 1e5, unit="[m/s]"),
    "ride_laps": Range(0.0, 100.0, lo_open=True, unit="[-]"),
}

#: File layout: (table, key) -> DecayMapConfig field.
_FIELDS = {
    ("stations", "s_from"): "s_from", ("stations", "s_to"): "s_to",
    ("stations", "spacing"): "spacing",
    ("impulse", "body"): "body", ("impulse", "directions"): "directions",
    ("impulse", "force"): "force", ("impulse", "torque"): "torque",
    ("impulse", "duration"): "pulse_duration",
    ("run", "cases"): "cases", ("run", "pre"): "pre", ("run", "post"): "post",
    ("run", "step"): "step", ("run", "output_step"): "output_step",
    ("fit", "delay"): "fit_delay", ("fit", "f_min"): "f_min", ("fit", "f_max"): "f_max",
    ("model", "front_axle_bogie_pitch"): "front_axle_bogie_pitch",
    ("ride", "s_start"): "ride_s_start", ("ride", "v_start"): "ride_v_start",
    ("ride", "laps"): "ride_laps",
    ("stability", "enabled"): "stability", ("stability", "csv"): "stability_csv",
}
_WHERE = {f: f"{t}.{k}" for (t, k), f in _FIELDS.items()}


def simulate_default(name: str):
    """What a run of :func:`coaster_exudyn.real.simulate.simulate` uses for
    ``name`` (``step``, ``output_step``) when the config does not say: the
    default of :class:`coaster_exudyn.real.solver.SolverOptions`."""
    from ..real.solver import SolverOptions
    return getattr(SolverOptions(), name)


@dataclass(frozen=True)
class DecayMapConfig:
    """What to run: stations, pulse, window, fit and model options.

    Attributes
    ----------
    track, train : Path
        Track file (tracks/*.toml or NL2 CSV) and train file (models/*.toml).
    s_from, s_to : float
        First and last station of the front axle [m] (both included when
        ``s_to - s_from`` is a multiple of ``spacing``).
    spacing : float
        Distance between stations [m], > 0.
    directions : tuple of str
        Any of ``"lateral"``, ``"vertical"``, ``"yaw"``.
    cases : tuple of str
        ``"normal"`` (creep forces off) and/or ``"tangential"`` (on).
    body : str
        Body that takes the pulse (see :class:`~coaster_exudyn.excitation.impulse.Impulse`).
    force : float
        Peak force of the lateral and vertical pulses [N].
    torque : float
        Peak torque of the yaw pulse [N m].
    pulse_duration : float
        Half-sine length [s].
    pre, post : float
        Run time before the pulse starts and after it starts [s].
    fit_delay : float
        Time after the end of the pulse before the fit window starts [s].
    f_min : float
        Lowest frequency sought by the fit [Hz]; the fit window
        ``post - pulse_duration - fit_delay`` must be at least ``1 / f_min``.
    f_max : float
        Highest frequency sought [Hz]: the dominant mode is the most
        energetic one with f_min <= f <= f_max (see ``fit_decay``).
    front_axle_bogie_pitch : bool or None
        RealOptions: the front axle's left bogie on a pitch joint; None
        (default): as the train file's ``bogie_mount`` says.
    step, output_step : float or None
        Integration step and output sampling of each run [s]; None
        (default): ``simulate``'s defaults (:func:`simulate_default`).
    ride_s_start, ride_v_start, ride_laps : float
        The ideal ride (``simulate_ride``): start station [m], speed [m/s], laps.
    stability : bool
        Also compute the frozen-configuration stability map at the stations
        (``coaster_exudyn.real.linearize.stability_along_track``; slow).
    stability_csv : Path or None
        A ``scripts/stability_map.py`` CSV to plot beside the map instead.
    source : str or None
        The config file, for error messages.
    """

    track: Path
    train: Path
    s_from: float
    s_to: float
    spacing: float = 20.0
    directions: tuple = DIRECTIONS
    cases: tuple = CASES
    body: str = "car1"
    force: float = 2000.0
    torque: float = 2000.0
    pulse_duration: float = 0.02
    pre: float = 0.3
    post: float = 1.5
    fit_delay: float = 0.05
    f_min: float = 2.0
    f_max: float = 40.0
    front_axle_bogie_pitch: bool | None = None
    step: float | None = None
    output_step: float | None = None
    ride_s_start: float = 0.0
    ride_v_start: float = 1.0
    ride_laps: float = 1.0
    stability: bool = False
    stability_csv: Path | None = None
    source: str | None = None

    def __post_init__(self):
        src = self.source
        object.__setattr__(self, "track", Path(self.track))
        object.__setattr__(self, "train", Path(self.train))
        if self.stability_csv is not None:
            object.__setattr__(self, "stability_csv", Path(self.stability_csv))
        object.__setattr__(self, "directions", tuple(self.directions))
        object.__setattr__(self, "cases", tuple(self.cases))
        for key, rng in RANGES.items():
            value = getattr(self, key)
            if value is not None or key not in ("step", "output_step"):
                schema.check_number(value, rng, src, _WHERE.get(key, key))
        if self.s_to < self.s_from:
            raise InputError(f"s_to = {self.s_to} m must be >= s_from = {self.s_from} m",
                             source=src, where="stations.s_to")
        if not self.directions or any(d not in DIRECTIONS for d in self.directions):
            raise InputError(f"must be a non-empty list from {list(DIRECTIONS)}, got "
                             f"{list(self.directions)}", source=src, where="impulse.directions")
        if not self.cases or any(c not in CASES for c in self.cases):
            raise InputError(f"must be a non-empty list from {list(CASES)}, got "
                             f"{list(self.cases)}", source=src, where="run.cases")
        if self.front_axle_bogie_pitch is not None and not isinstance(
                self.front_axle_bogie_pitch, bool):
            raise InputError(f"expected true or false, got {self.front_axle_bogie_pitch!r}",
                             source=src, where="model.front_axle_bogie_pitch")
        if self.run_output_step < self.run_step:
            raise InputError(f"output_step = {self.run_output_step} s must be >= step = "
                             f"{self.run_step} s", source=src, where="run.output_step")
        if self.f_max <= self.f_min:
            raise InputError(f"f_max = {self.f_max} Hz must be > f_min = {self.f_min} Hz",
                             source=src, where="fit.f_max")
        window = self.post - self.pulse_duration - self.fit_delay
        if window < 1.0 / self.f_min:
            raise InputError(f"the fit window post - pulse_duration - fit_delay = {window:.4g} s "
                             f"is shorter than one period of the slowest oscillation sought "
                             f"(1 / f_min = {1.0 / self.f_min:.4g} s); allowed post >= "
                             f"{1.0 / self.f_min + self.pulse_duration + self.fit_delay:.4g} s",
                             source=src, where="run.post")
        from ..excitation.impulse import Impulse
        try:       # checks the body name once, here
            Impulse(body=self.body, s_position=0.0, duration=self.pulse_duration,
                    force=(1.0, 0.0, 0.0))
        except InputError as exc:
            raise InputError(exc.detail, source=src, where="impulse.body") from None

    @property
    def run_step(self) -> float:
        """The integration step of each run [s] (the config's or simulate's)."""
        return self.step if self.step is not None else simulate_default("step")

    @property
    def run_output_step(self) -> float:
        """The output sampling of each run [s] (the config's or simulate's);
        the analysis resamples every run onto this grid."""
        return self.output_step if self.output_step is not None else simulate_default("output_step")

    @property
    def stations(self) -> np.ndarray:
        """Front-axle stations [m]: s_from, s_from + spacing, ... <= s_to."""
        n = int(math.floor((self.s_to - self.s_from) / self.spacing + 1e-9)) + 1
        return self.s_from + self.spacing * np.arange(n)

    @classmethod
    def from_file(cls, path, **overrides) -> "DecayMapConfig":
        """Read a decay-map TOML (layout in ``scripts/decay_map.toml``).

        Paths are relative to the file. ``overrides`` (field name -> value,
        None: keep the file's) replace values from the file.
        """
        path = Path(path)
        data = read_toml(path, "decay-map config")
        tables = {}
        for (t, k) in _FIELDS:
            tables.setdefault(t, set()).add(k)
        top = schema.Reader(data, "", path, {"name", "description", "track", "train", *tables})
        kw = {"track": path.parent / top.string("track"),
              "train": path.parent / top.string("train")}
        top.raw("name", None)
        top.raw("description", None)
        overrides = {k: v for k, v in overrides.items() if v is not None}
        for t, keys in tables.items():
            r = schema.Reader(top.raw(t, {}), t, path, keys)
            for k in sorted(keys):
                name = _FIELDS[(t, k)]
                if not r.has(k):
                    if t == "stations" and k != "spacing" and name not in overrides:
                        raise r.error("missing key", k)
                    continue
                if name in RANGES:
                    kw[name] = r.number(k, RANGES[name])
                elif name in ("front_axle_bogie_pitch", "stability"):
                    kw[name] = r.boolean(k)
                elif name == "body":
                    kw[name] = r.string(k)
                elif name == "stability_csv":
                    kw[name] = path.parent / r.string(k)
                else:                                   # directions, cases: lists of names
                    value = r.raw(k)
                    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                        raise r.error(f"expected a list of names, got {value!r}", k)
                    kw[name] = tuple(value)
            r.done()
        top.done()
        kw.update(overrides)
        return cls(**kw, source=str(path))

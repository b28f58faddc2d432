"""Perturbation-decay map: the paper's hard excitation (sec. 2.3 b) along a ride.

At stations s_i along a ride section the real train is run twice over the
same short window: once along the ideal ride alone (the baseline) and once
with a standard short half-sine pulse (:class:`~coaster_exudyn.excitation.
impulse.Impulse`) on one body, starting when the ideal front axle reaches
s_i. The baseline is subtracted from the perturbed run, so the forced ride
response (curves, rail geometry, start procedure) cancels and what remains
is the train's free response to the pulse about its actual ride. Its decay
is fitted per car by :func:`coaster_exudyn.analysis.decay.fit_decay`:
envelope rate sigma [1/s] (positive = the response grows), dominant
frequency [Hz] and equivalent damping ratio zeta. Each station is run with
and without creep forces (``tangential`` True / False), so a creep force
that lowers the damping shows as a lower zeta in the tangential case.

Directions and signals
----------------------
``lateral``: a force along the body's y axis (the ideal configuration's car
axes at s_i); the response is the car's lateral felt acceleration difference
(car_acc[..., 1]). ``vertical``: a force along z; response car_acc[..., 2].
``yaw``: a torque about z; the response is again the lateral acceleration
(the recorder holds no car angular rates; a yaw motion of a car about a
point off its centre of mass moves the centre of mass laterally, so the
yaw modes are in that signal, mixed with the lateral ones).

The energy view
---------------
The creep force F_t of a wheel does the power P = F_t . v_k on the system,
where v_k is the slip velocity (the material velocity of the wheel at the
contact, the rail being at rest), v_k = V (s_x h + s_y l) with the rolling
speed V and the creepages s_x, s_y (:mod:`coaster_exudyn.contact.creepage`;
the kernel's lateral creep direction l = n x h is the wheel axis y). Writing
each quantity as baseline plus perturbation, F = F_0 + dF, v = v_0 + dv,

    P = F_0 . v_0 + (F_0 . dv + dF . v_0) + dF . dv.

The first term is the baseline's creep power; the terms linear in the
perturbation oscillate with it and integrate to nearly zero over a decay;
the quadratic term is the creep contribution to the rate of change of the
perturbation's own energy: for the linearized motion
M dq'' + D dq' + K dq = J^T dF, multiplying by dq'^T gives
dE_2/dt = -dq'^T D dq' - ... + dv . dF with dv = J dq'. So

    P_rel = sum over wheels of dF . dv = sum (dF_x dv_x + dF_y dv_y)

with dv_x = d(V s_x), dv_y = d(V s_y), is the power that the creep forces
put into the relative motion: negative where creep damps the perturbation,
positive where it feeds it (the self-excitation mechanism: a creep force
that grows against the slip it opposes, or a lateral/longitudinal coupling
that turns forward motion into vibration). Its integral over a run is
E_rel [J]; per region it is integrated with each wheel's own rail station
(``wheel_diag`` column ``s``) assigned to the track element it lies on, so
a region's energy is what the creep of the wheels *in* that region put in.
The spin creepage does no work here (the kernel applies no spin moment).
Normal-contact-only runs have no creep forces: their E_rel is 0.

Parallel runs
-------------
Runs are independent; they run in worker processes started with the
"spawn" context. Models with Exudyn user functions cannot be pickled, so a
worker receives only file paths, numbers and the ideal ride's arrays and
builds track, train and model itself (track and train once per process).
"""
from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import InputError, read_toml
from .schema import Range, check_keys, check_number

DIRECTIONS = ("lateral", "vertical", "yaw")
CASES = ("normal", "tangential")
_AXIS = {"lateral": 1, "vertical": 2, "yaw": 1}   # car_acc column of the response
_BODY_AXIS = {"lateral": 1, "vertical": 2, "yaw": 2}  # body axis of force / torque

CREEP_LOWERS_ZETA = 0.1
"""Relative drop of zeta (tangential against normal, same station, car and
direction) above which creep is said to lower the damping [-]. A threshold,
not a significance test: on the demo track (s = 150-300 m) the vertical
car-mode zeta of one car varies by 10-40 % between stations 30 m apart, so
a single flagged station is a hint and a run of flagged stations a finding."""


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
    front_axle_bogie_pitch : bool
        RealOptions: the front axle's left bogie on a pitch joint.
    step, output_step : float
        Integration step and output sampling of each run [s].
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
    front_axle_bogie_pitch: bool = True
    step: float = 1e-3
    output_step: float = 2e-3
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

        units = {"spacing": "[m]", "force": "[N]", "torque": "[N m]", "pulse_duration": "[s]",
                 "post": "[s]", "pre": "[s]", "f_min": "[Hz]", "f_max": "[Hz]", "step": "[s]",
                 "output_step": "[s]", "fit_delay": "[s]", "ride_laps": "[-]",
                 "ride_s_start": "[m]", "ride_v_start": "[m/s]", "s_from": "[m]", "s_to": "[m]"}
        for key, hi in (("spacing", 1e4), ("force", 1e6), ("torque", 1e6),
                        ("pulse_duration", 1.0), ("post", 60.0), ("f_min", 1e3),
                        ("f_max", 1e4),
                        ("step", 0.01), ("output_step", 0.1), ("ride_laps", 100.0)):
            check_number(getattr(self, key), Range(0.0, hi, lo_open=True, unit=units[key]),
                         src, key)
        for key in ("pre", "fit_delay", "ride_s_start", "ride_v_start"):
            check_number(getattr(self, key), Range(0.0, 1e5, unit=units[key]), src, key)
        for key in ("s_from", "s_to"):
            check_number(getattr(self, key), Range(-math.inf, math.inf, unit=units[key]), src, key)
        if self.s_to < self.s_from:
            raise InputError(f"s_to = {self.s_to} m must be >= s_from = {self.s_from} m",
                             source=src, where="s_to")
        if not self.directions or any(d not in DIRECTIONS for d in self.directions):
            raise InputError(f"must be a non-empty list from {list(DIRECTIONS)}, got "
                             f"{list(self.directions)}", source=src, where="directions")
        if not self.cases or any(c not in CASES for c in self.cases):
            raise InputError(f"must be a non-empty list from {list(CASES)}, got "
                             f"{list(self.cases)}", source=src, where="cases")
        if self.output_step < self.step:
            raise InputError(f"output_step = {self.output_step} s must be >= step = {self.step} s",
                             source=src, where="output_step")
        if self.f_max <= self.f_min:
            raise InputError(f"f_max = {self.f_max} Hz must be > f_min = {self.f_min} Hz",
                             source=src, where="f_max")
        window = self.post - self.pulse_duration - self.fit_delay
        if window < 1.0 / self.f_min:
            raise InputError(f"the fit window post - pulse_duration - fit_delay = {window:.4g} s "
                             f"is shorter than one period of the slowest oscillation sought "
                             f"(1 / f_min = {1.0 / self.f_min:.4g} s); allowed post >= "
                             f"{1.0 / self.f_min + self.pulse_duration + self.fit_delay:.4g} s",
                             source=src, where="post")
        from .excitation.impulse import Impulse
        try:       # checks the body name once, here
            Impulse(body=self.body, s_position=0.0, duration=self.pulse_duration,
                    force=(1.0, 0.0, 0.0))
        except InputError as exc:
            raise InputError(exc.detail, source=src, where="body") from None

    @property
    def stations(self) -> np.ndarray:
        """Front-axle stations [m]: s_from, s_from + spacing, ... <= s_to."""
        n = int(math.floor((self.s_to - self.s_from) / self.spacing + 1e-9)) + 1
        return self.s_from + self.spacing * np.arange(n)

    @classmethod
    def from_file(cls, path, **overrides) -> "DecayMapConfig":
        """Read a decay-map TOML (layout in ``scripts/decay_map.toml``).

        Paths are relative to the file. ``overrides`` (not None) replace
        values from the file.
        """
        path = Path(path)
        data = read_toml(path, "decay-map config")
        tables = {"stations": {"s_from", "s_to", "spacing"},
                  "impulse": {"body", "directions", "force", "torque", "duration"},
                  "run": {"cases", "pre", "post", "step", "output_step"},
                  "fit": {"delay", "f_min", "f_max"},
                  "model": {"front_axle_bogie_pitch"},
                  "ride": {"s_start", "v_start", "laps"},
                  "stability": {"enabled", "csv"}}
        top = {"name", "description", "track", "train", *tables}
        check_keys(data, top, path)
        for t, keys in tables.items():
            check_keys(data.get(t, {}), keys, path, t)
        for key in ("track", "train"):
            if key not in data:
                raise InputError("missing key", source=path, where=key)
        st = data.get("stations", {})
        for key in ("s_from", "s_to"):
            if key not in st and overrides.get(key) is None:
                raise InputError("missing key", source=path, where=f"stations.{key}")
        names = {("stations", "s_from"): "s_from", ("stations", "s_to"): "s_to",
                 ("stations", "spacing"): "spacing", ("impulse", "body"): "body",
                 ("impulse", "directions"): "directions", ("impulse", "force"): "force",
                 ("impulse", "torque"): "torque", ("impulse", "duration"): "pulse_duration",
                 ("run", "cases"): "cases", ("run", "pre"): "pre", ("run", "post"): "post",
                 ("run", "step"): "step", ("run", "output_step"): "output_step",
                 ("fit", "delay"): "fit_delay", ("fit", "f_min"): "f_min",
                 ("fit", "f_max"): "f_max",
                 ("model", "front_axle_bogie_pitch"): "front_axle_bogie_pitch",
                 ("ride", "s_start"): "ride_s_start", ("ride", "v_start"): "ride_v_start",
                 ("ride", "laps"): "ride_laps", ("stability", "enabled"): "stability",
                 ("stability", "csv"): "stability_csv"}
        kw = {"track": path.parent / data["track"], "train": path.parent / data["train"]}
        dotted = {}
        for (t, key), field_name in names.items():
            if key in data.get(t, {}):
                kw[field_name] = data[t][key]
                dotted[field_name] = f"{t}.{key}"
        if "stability_csv" in kw:
            kw["stability_csv"] = path.parent / kw["stability_csv"]
        kw.update({k: v for k, v in overrides.items() if v is not None})
        try:
            return cls(**kw, source=str(path))
        except InputError as exc:
            raise InputError(exc.detail, source=path,
                             where=dotted.get(exc.where, exc.where)) from None
        except TypeError as exc:
            raise InputError(str(exc), source=path) from None


@dataclass(frozen=True)
class RideArrays:
    """The ideal ride as plain arrays (picklable), see ``simulate_ride``."""

    t: np.ndarray
    s_z: np.ndarray
    v: np.ndarray
    a: np.ndarray


@dataclass(frozen=True)
class RunTask:
    """One run, as a worker receives it (paths, numbers, arrays only)."""

    track: str
    train: str
    ride: RideArrays
    station: float
    t_start: float
    duration: float
    case: str
    direction: str | None
    body: str
    force: float
    torque: float
    pulse_duration: float
    front_axle_bogie_pitch: bool
    step: float
    output_step: float


@lru_cache(maxsize=4)
def _model_files(track_path: str, train_path: str):
    from .tracks import Track
    from .train import Train
    return Track.from_file(track_path), Train.from_file(train_path)


_BODY_INDEX_PARTS = {"bogie_left": 1, "bogie_right": 2}


def body_kinematics_index(body: str) -> int:
    """Index of a named body in ``KinematicsSolution.body_*`` arrays."""
    if body == "front_axle":
        return 0
    car, _, part = body.partition(".")
    return 3 * int(car[3:]) + (_BODY_INDEX_PARTS[part] if part else 0)


def pulse_vector(track, train, station, body, direction, force, torque):
    """World-frame peak vector of the pulse: the body's ideal axis at the station.

    Returns
    -------
    (3,) ndarray and bool
        The vector [N or N m] and True for a torque.
    """
    from .ideal.kinematics import solve_kinematics
    kin = solve_kinematics(track, train, np.array([float(station)]))
    R = kin.body_rotation[0, body_kinematics_index(body)]
    axis = R[:, _BODY_AXIS[direction]]
    if direction == "yaw":
        return torque * axis, True
    return force * axis, False


def run_task(task: RunTask) -> dict:
    """Run one real-system window (worker side) and keep what the map needs.

    Returns
    -------
    dict
        ``t`` (nt,) [s], ``car_acc`` (nt, n_cars, 3) [g], ``creep`` (nt,
        n_wheels, 4): F_x, F_y [N], slip velocities V s_x, V s_y [m/s];
        ``wheel_s`` (nt, n_wheels) [m], ``wheel_car`` (n_wheels,),
        ``t_pulse`` [s] (run time of the pulse start), ``partial``,
        ``message``, ``wall`` [s].
    """
    from .contact import kernel as K
    from .errors import SimulationError
    from .excitation.impulse import Impulse
    from .real.builder import RealOptions
    from .real.ride import RideSpline
    from .real.simulate import simulate

    wall0 = time.perf_counter()
    track, train = _model_files(task.track, task.train)
    impulses = []
    t_pulse = math.nan
    if task.direction is not None:
        vec, is_torque = pulse_vector(track, train, task.station, task.body, task.direction,
                                      task.force, task.torque)
        kw = {"torque" if is_torque else "force": tuple(float(x) for x in vec)}
        imp = Impulse(body=task.body, s_position=float(task.station),
                      duration=task.pulse_duration, name=f"pulse_{task.direction}", **kw)
        t_pulse = imp.start_time(RideSpline(task.ride.t, task.ride.s_z), task.t_start)
        impulses.append(imp)
    partial, message = False, ""
    try:
        r = simulate(track, train, ride=task.ride, t_start=task.t_start, duration=task.duration,
                     step=task.step, output_step=task.output_step, progress=False, impulses=impulses,
                     options=RealOptions(tangential=(task.case == "tangential"),
                                         front_axle_bogie_pitch=task.front_axle_bogie_pitch))
    except SimulationError as exc:
        r = exc.partial_result
        partial, message = True, str(exc)
        if r is None:
            return {"partial": True, "message": message, "wall": time.perf_counter() - wall0}
    d = r.wheel_diag
    creep = np.stack([d[:, :, K.D_FX], d[:, :, K.D_FY],
                      d[:, :, K.D_V] * d[:, :, K.D_SX], d[:, :, K.D_V] * d[:, :, K.D_SY]], axis=-1)
    return {"t": r.t, "car_acc": r.car_acc, "creep": creep, "wheel_s": d[:, :, K.D_S],
            "wheel_car": np.array([int(lab[0]) for lab in r.wheel_labels]),
            "t_pulse": t_pulse, "partial": partial or r.partial,
            "message": message or r.message, "wall": time.perf_counter() - wall0}


def element_at(track, s) -> np.ndarray:
    """Name of the track element at each station (``""`` where none is known;
    :meth:`Track.element_names`)."""
    return track.element_names(s)


def _resampled(run: dict, t) -> dict:
    """A run's time series linearly interpolated onto the times ``t`` [s]."""
    def interp(a):
        flat = a.reshape(len(run["t"]), -1)
        return np.stack([np.interp(t, run["t"], col) for col in flat.T], axis=1).reshape(
            (len(t),) + a.shape[1:])
    return {**run, "t": t, "car_acc": interp(run["car_acc"]), "creep": interp(run["creep"]),
            "wheel_s": interp(run["wheel_s"])}


def relative_creep_power(pert: dict, base: dict) -> np.ndarray:
    """P_rel [W] per sample and wheel: (F - F_0) . (v_k - v_k0), module docstring.

    Returns
    -------
    (nt, n_wheels) ndarray
    """
    n = min(len(pert["t"]), len(base["t"]))
    d = pert["creep"][:n] - base["creep"][:n]
    return d[..., 0] * d[..., 2] + d[..., 1] * d[..., 3]


@dataclass
class DecayMap:
    """Result of :func:`run_decay_map`.

    Attributes
    ----------
    rows : list of dict
        One per station x direction x car x case: ``s`` [m], ``element``,
        ``direction``, ``car``, ``case``, ``sigma`` [1/s], ``frequency``
        [Hz], ``zeta`` [-], ``growing``, ``energy_fraction`` [-], ``rms``
        [g] of the response in the fit window, ``creep_energy`` [J] (E_rel
        of the car's wheels over the run after the pulse start).
    regions : list of dict
        Per element x direction x case: ``element``, ``s_start``,
        ``s_end`` [m], ``creep_energy`` [J] (P_rel of all wheels while on
        that element, summed over all stations' runs).
    flagged : list of dict
        Regions (element, direction, car, case) where sigma > 0 or where
        creep lowers zeta by more than :data:`CREEP_LOWERS_ZETA` relative.
    failures : list of str
        Runs that stopped early (station, case, direction, message).
    stability : dict or None
        ``s`` [m] and per case ``{case}_least_zeta``, ``{case}_freq_hz``.
    config : DecayMapConfig
    metadata : dict
    """

    rows: list
    regions: list
    flagged: list
    failures: list
    stability: dict | None
    config: DecayMapConfig
    metadata: dict = field(default_factory=dict)

    def column(self, key, **where) -> np.ndarray:
        """One column of the rows matching ``where`` (e.g. case="normal")."""
        sel = [r for r in self.rows if all(r[k] == v for k, v in where.items())]
        return np.array([r[key] for r in sel])

    def to_csv(self, directory) -> list:
        """Write decay_map.csv, decay_regions.csv, decay_flagged.csv,
        decay_meta.json (config, versions, wall times, failures) and
        decay_stability.csv when a frozen-configuration map is held.

        Returns
        -------
        list of Path
        """
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        files = []
        for name, rows, keys in (
                ("decay_map.csv", self.rows,
                 ["s", "element", "direction", "car", "case", "sigma", "frequency", "zeta",
                  "growing", "energy_fraction", "rms", "creep_energy"]),
                ("decay_regions.csv", self.regions,
                 ["element", "s_start", "s_end", "direction", "case", "creep_energy"]),
                ("decay_flagged.csv", self.flagged,
                 ["element", "s", "direction", "car", "case", "reason", "sigma", "zeta",
                  "zeta_normal"])):
            path = d / name
            with path.open("w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
                w.writeheader()
                for r in rows:
                    w.writerow({k: _fmt(r.get(k, "")) for k in keys})
            files.append(path)
        path = d / "decay_meta.json"
        path.write_text(json.dumps({**self.metadata, "failures": list(self.failures)}, indent=2,
                                   default=str))
        files.append(path)
        if self.stability is not None:
            path = d / "decay_stability.csv"
            names = list(self.stability)
            np.savetxt(path, np.column_stack([self.stability[k] for k in names]), delimiter=",",
                       header=",".join(names), comments="", fmt="%.9g")
            files.append(path)
        return files

    def summary_lines(self) -> list:
        """Human-readable summary: per direction and case the zeta range and
        the largest sigma; the flagged regions; the creep energy per region."""
        lines = []
        for direction in self.config.directions:
            for case in self.config.cases:
                sel = [r for r in self.rows if r["direction"] == direction and r["case"] == case
                       and math.isfinite(r["sigma"])]
                if not sel:
                    continue
                z = np.array([r["zeta"] for r in sel])
                top = max(sel, key=lambda r: r["sigma"])
                lines.append(f"{direction:8s} {case:10s}: zeta {z.min():.4f} .. {z.max():.4f}; "
                             f"largest sigma {top['sigma']:+.3f} 1/s at s = {top['s']:.1f} m "
                             f"({top['element']}, car {top['car']}, {top['frequency']:.2f} Hz)")
        if self.flagged:
            lines.append("flagged regions (sigma > 0 or creep lowers zeta by "
                         f"> {CREEP_LOWERS_ZETA:.0%}):")
            for f in self.flagged:
                lines.append(f"  {f['element']:14s} s = {f['s']:7.1f} m {f['direction']:8s} "
                             f"car {f['car']} {f['case']:10s} {f['reason']}: sigma "
                             f"{f['sigma']:+.3f} 1/s, zeta {f['zeta']:.4f}"
                             + (f" (normal {f['zeta_normal']:.4f})"
                                if math.isfinite(f.get("zeta_normal", math.nan)) else ""))
        else:
            lines.append("flagged regions: none (sigma <= 0 everywhere and creep does not "
                         f"lower zeta by > {CREEP_LOWERS_ZETA:.0%})")
        reg = [r for r in self.regions if r["case"] == "tangential"]
        if reg:
            lines.append("creep energy into the relative motion per region [J] "
                         "(> 0: creep feeds the vibration):")
            for r in reg:
                lines.append(f"  {r['element']:14s} [{r['s_start']:6.1f}, {r['s_end']:6.1f}] m "
                             f"{r['direction']:8s} {r['creep_energy']:+.4e}")
        return lines


def _fmt(v):
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    return v


def _ride_arrays(ride) -> RideArrays:
    t, s, v = (np.asarray(getattr(ride, k), float) for k in ("t", "s_z", "v"))
    a = getattr(ride, "a", None)
    return RideArrays(t, s, v, np.gradient(v, t) if a is None else np.asarray(a, float))


def check_stations(config, track, ride):
    """Stations inside the track and the ride's window; InputError otherwise.

    Each run needs ``pre`` seconds of ride before the station and ``post``
    after it.
    """
    s = config.stations
    src = config.source
    if not track.closed and (s[0] < 0 or s[-1] > track.length):
        raise InputError(f"stations [{s[0]:.6g}, {s[-1]:.6g}] m; allowed [0, "
                         f"{track.length:.6g}] m (the track)", source=src,
                         where="stations.s_from" if s[0] < 0 else "stations.s_to")
    rt, rs = np.asarray(ride.t, float), np.asarray(ride.s_z, float)
    lo = float(np.interp(rt[0] + config.pre, rt, rs))
    hi = float(np.interp(rt[-1] - config.post, rt, rs))
    if s[0] < lo - 1e-9 or s[-1] > hi + 1e-9 or hi < lo:
        raise InputError(f"stations [{s[0]:.6g}, {s[-1]:.6g}] m; allowed [{lo:.6g}, {hi:.6g}] m: "
                         f"the ideal ride (s_z from {rs[0]:.6g} to {rs[-1]:.6g} m) must cover "
                         f"pre = {config.pre} s before and post = {config.post} s after each "
                         f"station", source=src,
                         where="stations.s_from" if s[0] < lo - 1e-9 else "stations.s_to")


def make_tasks(config, ride) -> list:
    """All runs of the map: per station and case a baseline and one per direction."""
    rt, rs = np.asarray(ride.t, float), np.asarray(ride.s_z, float)
    arrays = _ride_arrays(ride)
    tasks = []
    for s in config.stations:
        t_s = float(np.interp(s, rs, rt))
        for case in config.cases:
            for direction in (None, *config.directions):
                tasks.append(RunTask(
                    track=str(config.track), train=str(config.train), ride=arrays,
                    station=float(s), t_start=t_s - config.pre,
                    duration=config.pre + config.post, case=case, direction=direction,
                    body=config.body, force=config.force, torque=config.torque,
                    pulse_duration=config.pulse_duration,
                    front_axle_bogie_pitch=config.front_axle_bogie_pitch, step=config.step,
                    output_step=config.output_step))
    return tasks


def execute(tasks, workers=None, progress=True) -> list:
    """Run tasks in spawned worker processes; results in task order."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    import multiprocessing

    workers = int(workers or os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"workers must be >= 1, got {workers}", where="workers")
    results = [None] * len(tasks)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), desc="decay map", unit="run", file=sys.stderr)
    if workers == 1:
        for i, task in enumerate(tasks):
            results[i] = run_task(task)
            if bar is not None:
                bar.update(1)
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=ctx) as pool:
            futures = {pool.submit(run_task, task): i for i, task in enumerate(tasks)}
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    results[i] = fut.result()
                except Exception as exc:   # a crashed worker is one failed case, not all
                    results[i] = {"partial": True, "message": f"{type(exc).__name__}: {exc}"}
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    return results


def _label(task):
    return (f"s = {task.station:.1f} m, {task.case}, "
            f"{task.direction or 'baseline'}")


def analyse(config, track, tasks, results, stability=None, metadata=None) -> DecayMap:
    """Fit the decay of every perturbed run against its baseline."""
    from .analysis.decay import fit_decay

    failures = [f"{_label(t)}: {r['message']}" for t, r in zip(tasks, results) if r["partial"]]
    base = {(t.station, t.case): r for t, r in zip(tasks, results) if t.direction is None}
    rows = []
    ext = getattr(track, "element_extents", None) or {}
    region_e = {}
    for task, res in zip(tasks, results):
        if task.direction is None:
            continue
        b = base[(task.station, task.case)]
        if res["partial"] or b["partial"]:
            continue
        # the recorder's samples follow the solver's steps (a step reduced after
        # a Newton failure moves them off the grid): both runs onto one grid
        t_end = min(float(res["t"][-1]), float(b["t"][-1]))
        t = np.arange(0.0, t_end + 1e-9, config.output_step)
        res, b = _resampled(res, t), _resampled(b, t)
        da = res["car_acc"] - b["car_acc"]
        n = len(t)
        t_fit = res["t_pulse"] + config.pulse_duration + config.fit_delay
        window = min(config.post - config.pulse_duration - config.fit_delay, float(t[-1]) - t_fit)
        p_rel = relative_creep_power(res, b)                       # (n, n_wheels)
        after = t >= res["t_pulse"]
        dt = config.output_step
        e_wheel = np.sum(p_rel[after], axis=0) * dt                # rectangle rule [J]
        element = element_at(track, task.station)[0]
        for c in range(da.shape[1]):
            try:
                fit = fit_decay(t, da[:, c, _AXIS[task.direction]], t_from=t_fit,
                                window=window, f_min=config.f_min, f_max=config.f_max,
                                where="fit")
            except InputError as exc:   # e.g. a run cut short: one failed fit, not all
                failures.append(f"{_label(task)}, car {c + 1}: fit: {exc}")
                continue
            rows.append({"s": task.station, "element": element, "direction": task.direction,
                         "car": c + 1, "case": task.case, "sigma": fit.sigma,
                         "frequency": fit.frequency, "zeta": fit.zeta, "growing": fit.growing,
                         "energy_fraction": fit.energy_fraction, "rms": fit.rms,
                         "creep_energy": float(np.sum(e_wheel[res["wheel_car"] == c + 1]))})
        # per region: each wheel's samples on the element it is on
        names = element_at(track, res["wheel_s"][:n][after].ravel())
        e = (p_rel[after] * dt).ravel()
        for name in np.unique(names):
            key = (name, task.direction, task.case)
            region_e[key] = region_e.get(key, 0.0) + float(np.sum(e[names == name]))
    regions = []
    for (name, direction, case), energy in sorted(
            region_e.items(), key=lambda kv: (ext.get(kv[0][0], (math.inf,))[0], kv[0][1:])):
        a, b_ = ext.get(name, (math.nan, math.nan))
        regions.append({"element": name, "s_start": a, "s_end": b_, "direction": direction,
                        "case": case, "creep_energy": energy})
    flagged = _flag(rows)
    return DecayMap(rows=rows, regions=regions, flagged=flagged, failures=failures,
                    stability=stability, config=config, metadata=dict(metadata or {}))


def _flag(rows) -> list:
    normal = {(r["s"], r["direction"], r["car"]): r for r in rows if r["case"] == "normal"}
    out = []
    for r in rows:
        zn = math.nan
        reasons = []
        if r["growing"]:
            reasons.append("sigma > 0")
        if r["case"] == "tangential":
            n = normal.get((r["s"], r["direction"], r["car"]))
            if n is not None and math.isfinite(n["zeta"]) and math.isfinite(r["zeta"]):
                zn = n["zeta"]
                if r["zeta"] < zn - CREEP_LOWERS_ZETA * abs(zn):
                    reasons.append("creep lowers zeta")
        if reasons:
            out.append({**r, "reason": " & ".join(reasons), "zeta_normal": zn})
    return out


def _stability_from_csv(path, cases):
    data = np.genfromtxt(path, delimiter=",", names=True)
    out = {"s": np.atleast_1d(data["s_m"])}
    for case in cases:
        for key in (f"{case}_least_zeta", f"{case}_freq_hz"):
            if key in data.dtype.names:
                out[key] = np.atleast_1d(data[key])
    return out


def run_decay_map(config: DecayMapConfig, *, workers=None, progress=True, ride=None,
                  raw_path=None) -> DecayMap:
    """Build the ideal ride, run every station's runs in parallel, fit, collect.

    Parameters
    ----------
    config : DecayMapConfig
    workers : int, optional
        Worker processes; default ``os.cpu_count()``; 1 runs in this process.
    progress : bool
        A progress line on stderr.
    ride : object with arrays ``t``, ``s_z``, ``v``, ``a``, optional
        The ideal ride; default ``simulate_ride`` with the config's ride
        settings.
    raw_path : path, optional
        Pickle the tasks (without the ride) and the raw run results there
        before the analysis (re-analyse with :func:`analyse`).

    Raises
    ------
    InputError
        Stations off the track or outside the ideal ride (naming the key and
        the allowed range).
    """
    from .ideal.dynamics import simulate_ride

    wall0 = time.perf_counter()
    track, train = _model_files(str(config.track), str(config.train))
    if ride is None:
        ride = simulate_ride(track, train, s_start=config.ride_s_start,
                             v_start=config.ride_v_start, laps=config.ride_laps, on_stall="flag")
    check_stations(config, track, ride)
    tasks = make_tasks(config, ride)
    results = execute(tasks, workers=workers, progress=progress)
    if raw_path is not None:   # the runs are the expensive part: keep them for re-analysis
        import pickle
        Path(raw_path).parent.mkdir(parents=True, exist_ok=True)
        with open(raw_path, "wb") as fh:
            pickle.dump({"tasks": [replace(t, ride=None) for t in tasks], "results": results}, fh)
    stability = None
    if config.stability_csv is not None:
        stability = _stability_from_csv(config.stability_csv, config.cases)
    elif config.stability:
        from .real.builder import RealOptions
        from .real.linearize import stability_along_track
        stability = {"s": config.stations}
        for case in config.cases:
            _, zeta, freq = stability_along_track(
                track, train, ride, config.stations,
                options=RealOptions(tangential=(case == "tangential"),
                                    front_axle_bogie_pitch=config.front_axle_bogie_pitch))
            stability[f"{case}_least_zeta"] = zeta
            stability[f"{case}_freq_hz"] = freq
    from . import __version__
    meta = {"version": __version__, "config": {k: (str(v) if isinstance(v, Path) else v)
                                               for k, v in asdict(config).items()},
            "n_runs": len(tasks), "workers": int(workers or os.cpu_count() or 1),
            "wall_s": time.perf_counter() - wall0,
            "run_wall_s": [float(r.get("wall", math.nan)) for r in results]}
    return analyse(config, track, tasks, results, stability=stability, metadata=meta)

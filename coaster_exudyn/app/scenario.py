"""Scenarios as data: one TOML file names track, train, excitation, contact
cases, ride window, solver step and analysis; :func:`run_scenario` runs it
and returns a :class:`ScenarioResult` that saves to and loads from one
directory.

The three excitation kinds of the paper (sec. 2.3): ``"soft"`` (the track
geometry alone), ``"hard"`` (force/torque pulses,
:mod:`coaster_exudyn.excitation.impulse`) and ``"external"`` (rail
irregularities and local defects, :mod:`coaster_exudyn.excitation.irregularity`
through :mod:`coaster_exudyn.excitation.deviation`). The analysis is that of
sec. 3: high-passed chassis g-loads, their spectrogram PSD with the maximum
over frequency vs time (Fig. 4) and over time vs frequency (Fig. 5),
compared across the contact cases; plus g-loads real vs ideal, the
acceleration envelope check, the ISO 2631-1 comfort values and the per-case
metrics of :mod:`.metrics`.

File layout (all tables optional except ``track`` and ``train``; paths are
relative to the scenario file)::

    name = "paper_soft"
    track = "../../tracks/demo.toml"
    train = "../../models/default.toml"

    [ride]        # ideal ride: s_start [m], v_start [m/s], laps | t_end [s] | s_end [m]
    [window]      # real run: t_start + duration [s]  or  s_from + (s_to | duration)
    [contact]     # cases = ["normal", "tangential"]  or  tangential = true
    [model]       # front_axle_bogie_pitch = true | false (RealOptions; default: the train file's bogie_mount)
    [solver]      # step, output_step [s], settle
    [excitation]  # kind = "soft" | "hard" | "external"
    [[excitation.impulses]]        # hard: body, s_position, duration, force | torque, name
    [excitation.irregularity]      # external: seed, ds, vertical = {...}, lateral = {...}
    [[excitation.defects]]         # external: rail ("left"|"right"|"both"), kind, position_m, length_m, size_m
    [analysis]    # cutoff_hz, order, window_s, overlap, figures = [...], comfort, envelope, bands_hz,
                  # limits = "path/to/limits.toml" (default: the shipped practised table)

Stations (``ride.s_start``, ``window.s_from``/``s_to``, an impulse's
``s_position``, a defect's ``position_m``) are numbers [m] or track element
references: ``"drop"`` (its start), ``"drop.end"``, ``"loop + 10.0"`` or a
table ``{element = "loop", offset = 10.0}`` (see
:func:`coaster_exudyn.app.inputs.resolve_position`).
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from coaster_exudyn.app.control import RunProgress, StopRequest, compiled_here, log
from coaster_exudyn import schema
from coaster_exudyn.app.inputs import load_track, load_train, resolve_position
from coaster_exudyn.errors import InputError, SimulationError, read_toml
from coaster_exudyn.schema import Range
from coaster_exudyn.excitation.impulse import Impulse

KINDS = ("soft", "hard", "external")
CASES = ("normal", "tangential")
from coaster_exudyn.app.figures import (FIGURE_CHOICE_HELP, FIGURES,  # noqa: F401
                                        SUMMARY_FIGURES, figure_names)

_TOP = {"name", "description", "track", "train", "ride", "window", "contact", "model", "solver",
        "excitation", "analysis"}
_TABLES = {
    "ride": {"s_start", "v_start", "laps", "t_end", "s_end", "drives", "drag", "rolling_resistance"},
    "window": {"t_start", "duration", "s_from", "s_to"},
    "contact": {"tangential", "cases"},
    "model": {"front_axle_bogie_pitch"},
    "solver": {"step", "output_step", "settle"},
    "excitation": {"kind", "impulses", "irregularity", "defects"},
    "analysis": {"cutoff_hz", "order", "window_s", "overlap", "figures", "comfort", "envelope",
                 "bands_hz", "limits", "vibration"},
}
_IRREG = {"seed", "ds", "vertical", "lateral"}
_SPECTRUM = {"kind", "amplitude", "wavelength_min_m", "wavelength_max_m", "omega_c", "omega_r",
             "exponent", "level"}
_DEFECT = {"rail", "kind", "position_m", "length_m", "size_m"}


#: Allowed values of the scenario file's numbers, by dotted key (units in brackets).
RANGES = {
    "ride.v_start": Range(0.0, math.inf, unit="[m/s]"),
    "ride.laps": Range(0.0, math.inf, lo_open=True, unit="[-]"),
    "ride.t_end": Range(0.0, math.inf, lo_open=True, unit="[s]"),
    "ride.s_end": Range(0.0, math.inf, lo_open=True, unit="[m]"),
    "window.t_start": Range(0.0, math.inf, unit="[s]"),
    "window.duration": Range(0.0, math.inf, lo_open=True, unit="[s]"),
    "solver.step": Range(0.0, math.inf, lo_open=True, unit="[s]"),
    "solver.output_step": Range(0.0, math.inf, lo_open=True, unit="[s]"),
    "analysis.overlap": Range(0.0, 1.0, hi_open=True, unit="[-]"),
    "analysis.cutoff_hz": Range(0.0, math.inf, lo_open=True, unit="[Hz]"),
    "analysis.window_s": Range(0.0, math.inf, lo_open=True, unit="[s]"),
    "excitation.irregularity.ds": Range(0.0, math.inf, lo_open=True, unit="[m]"),
}


def _check_keys(data, allowed, source, where):
    schema.check_keys(data, allowed, source, where)


def _number(data, key, source, where, default=None):
    """The number at ``where.key`` checked against :data:`RANGES` (schema reader)."""
    path = schema.join(where, key)
    if key not in data:
        return None if default is None else float(default)
    return schema.check_number(data[key], RANGES[path], source, path)


def _bool(data, key, source, where, default):
    return schema.Reader(data, where, source).boolean(key, default)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see the module docstring for the file layout).

    Attributes
    ----------
    name : str
    track_path, train_path : pathlib.Path
    ride : dict
        Keyword arguments of :func:`coaster_exudyn.ideal.dynamics.simulate_ride`.
    window : dict
        ``t_start``/``duration`` [s] or ``s_from``/``s_to`` [m].
    cases : tuple of str
        Contact cases, each ``"normal"`` or ``"tangential"``.
    front_axle_bogie_pitch : bool or None
        :class:`coaster_exudyn.real.builder.RealOptions` switch of the same
        name; None (not in the file) leaves it to the train file.
    step, output_step : float
        [s].
    settle : bool
    kind : str
        Excitation kind.
    impulses : tuple of Impulse
    irregularity : dict or None
        ``seed``, ``ds`` [m], ``vertical``/``lateral`` spectrum tables.
    defects : tuple of (rail, LocalDefect)
    analysis : dict
        cutoff_hz [Hz], order, window_s [s], overlap, figures, comfort,
        envelope (the per-car envelope figure's data), bands_hz (list of
        [lo, hi) [Hz] of the vibration band RMS), limits (path of the limits
        table of the assessment, or None for the shipped one).
    source : str
    train_overrides, track_overrides : dict
        Dotted keys of the train and track files replaced for this scenario
        (a study case), see :mod:`coaster_exudyn.app.inputs`.
    """

    name: str
    track_path: Path
    train_path: Path
    ride: dict
    window: dict
    cases: tuple
    step: float
    output_step: float
    settle: bool
    kind: str
    impulses: tuple = ()
    irregularity: dict | None = None
    defects: tuple = ()
    analysis: dict = field(default_factory=dict)
    source: str = ""
    front_axle_bogie_pitch: bool | None = None
    train_overrides: dict = field(default_factory=dict)
    track_overrides: dict = field(default_factory=dict)

    def load_track(self):
        """The scenario's track (with its overrides)."""
        return load_track(self.track_path, self.track_overrides)

    def load_train(self):
        """The scenario's train (with its overrides)."""
        return load_train(self.train_path, self.train_overrides)

    @classmethod
    def from_file(cls, path) -> "Scenario":
        """Read and validate a scenario TOML file.

        Raises
        ------
        InputError
            Naming the file and the key (unknown key, bad kind, bad value,
            missing or conflicting entries).
        """
        path = Path(path)
        data = read_toml(path, "scenario file")
        return cls.from_dict(data, source=path, base=path.parent)

    @classmethod
    def from_dict(cls, data: dict, source=None, base=None, train_overrides=None,
                  track_overrides=None) -> "Scenario":
        """Validate a scenario table; relative paths are resolved against ``base``.

        The track and the train are read (with their overrides) to check
        them and to resolve element names into stations.
        """
        src = source
        base = Path(base) if base is not None else Path.cwd()
        _check_keys(data, _TOP, src, "")
        for t, allowed in _TABLES.items():
            if t in data:
                _check_keys(data[t], allowed, src, t)
        paths = {}
        for key in ("track", "train"):
            if key not in data or not isinstance(data[key], str):
                raise InputError("missing or not a path string", source=src, where=key)
            p = Path(data[key])
            p = p if p.is_absolute() else base / p
            if not p.exists():
                raise InputError(f"file not found: {p}", source=src, where=key)
            paths[key] = p
        train_overrides = dict(train_overrides or {})
        track_overrides = dict(track_overrides or {})
        track = load_track(paths["track"], track_overrides)
        load_train(paths["train"], train_overrides)

        def station(table, key, where, default=None):
            if key not in table:
                return default
            return resolve_position(track, table[key], src, f"{where}.{key}")

        # ideal ride
        r = data.get("ride", {})
        ride = dict(s_start=station(r, "s_start", "ride", 0.0),
                    v_start=_number(r, "v_start", src, "ride", 1.0), on_stall="flag")
        stops = [k for k in ("laps", "t_end", "s_end") if k in r]
        if len(stops) > 1:
            raise InputError(f"give at most one of laps, t_end, s_end, got {stops}", source=src,
                             where=f"ride.{stops[1]}")
        for k in stops:
            ride[k] = _number(r, k, src, "ride")
        for k in ("drives", "drag", "rolling_resistance"):
            if k in r:
                ride[k] = _bool(r, k, src, "ride", True)
        # window
        w = data.get("window", {})
        by_s = "s_from" in w or "s_to" in w
        if "t_start" in w and "s_from" in w:
            raise InputError("give t_start or s_from, not both", source=src, where="window.s_from")
        if "s_to" in w and "duration" in w:
            raise InputError("give s_to or duration, not both", source=src, where="window.duration")
        if by_s:
            window = dict(s_from=station(w, "s_from", "window"), s_to=station(w, "s_to", "window"),
                          duration=_number(w, "duration", src, "window"))
            if window["s_from"] is None:
                raise InputError("missing (the start station of the window)", source=src,
                                 where="window.s_from")
            if window["s_to"] is not None and window["s_to"] <= window["s_from"]:
                raise InputError(f"need s_from < s_to, got {window['s_from']:.3f} m and "
                                 f"{window['s_to']:.3f} m", source=src, where="window.s_to")
        else:
            window = dict(t_start=_number(w, "t_start", src, "window", 0.0),
                          duration=_number(w, "duration", src, "window"))
        # contact cases
        c = data.get("contact", {})
        if "cases" in c and "tangential" in c:
            raise InputError("give cases or tangential, not both", source=src, where="contact.cases")
        if "cases" in c:
            cases = c["cases"]
            if (not isinstance(cases, list) or not cases or len(set(cases)) != len(cases)
                    or any(x not in CASES for x in cases)):
                raise InputError(f"must be a non-empty list of distinct {CASES}, got {cases!r}",
                                 source=src, where="contact.cases")
            cases = tuple(cases)
        else:
            cases = ("tangential",) if _bool(c, "tangential", src, "contact", True) else ("normal",)
        m = data.get("model", {})
        front_axle_bogie_pitch = (None if "front_axle_bogie_pitch" not in m else
                                  _bool(m, "front_axle_bogie_pitch", src, "model", False))
        # solver
        s = data.get("solver", {})
        step = _number(s, "step", src, "solver", 1e-3)
        output_step = _number(s, "output_step", src, "solver", 2e-3)
        if output_step < step:
            raise InputError(f"output_step {output_step} must be >= step {step}", source=src,
                             where="solver.output_step")
        settle = _bool(s, "settle", src, "solver", True)
        # excitation
        e = data.get("excitation", {})
        kind = e.get("kind", "soft")
        if kind not in KINDS:
            raise InputError(f"must be one of {KINDS}, got {kind!r}", source=src,
                             where="excitation.kind")
        for key, needs in (("impulses", "hard"), ("irregularity", "external"), ("defects", "external")):
            if key in e and kind != needs:
                raise InputError(f"only for kind = {needs!r} (kind is {kind!r})", source=src,
                                 where=f"excitation.{key}")
        impulses = ()
        if kind == "hard":
            items = e.get("impulses", [])
            if not isinstance(items, list) or not items:
                raise InputError("kind 'hard' needs a non-empty [[excitation.impulses]] list",
                                 source=src, where="excitation.impulses")
            impulses = []
            for i, it in enumerate(items):
                where = f"excitation.impulses[{i}]"
                if isinstance(it, dict) and "s_position" in it:
                    it = {**it, "s_position": station(it, "s_position", where)}
                impulses.append(Impulse.from_dict({"name": f"impulse{i + 1}", **it}, source=src,
                                                  where=where))
            impulses = tuple(impulses)
        irregularity, defects = None, ()
        if kind == "external":
            irregularity = _irregularity(e.get("irregularity"), src)
            defects = []
            for i, d in enumerate(e.get("defects", [])):
                where = f"excitation.defects[{i}]"
                if isinstance(d, dict) and "position_m" in d:
                    d = {**d, "position_m": station(d, "position_m", where)}
                defects.append(_defect(d, src, where))
            defects = tuple(defects)
        # analysis
        a = data.get("analysis", {})
        figures = a.get("figures", list(SUMMARY_FIGURES))
        if not isinstance(figures, list) or any(f not in FIGURES for f in figures):
            raise InputError(f"must be a list of {FIGURES}, got {figures!r}", source=src,
                             where="analysis.figures")
        order = a.get("order", 4)
        if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 10:
            raise InputError(f"must be an integer in [1, 10], got {order!r}", source=src,
                             where="analysis.order")
        overlap = _number(a, "overlap", src, "analysis", 0.5)
        from coaster_exudyn.app.metrics import DEFAULT_BANDS_HZ, check_bands
        bands = check_bands(a.get("bands_hz", [list(b) for b in DEFAULT_BANDS_HZ]), src,
                            "analysis.bands_hz")
        limits_path = None
        if "limits" in a:
            if not isinstance(a["limits"], str):
                raise InputError(f"must be a path string, got {a['limits']!r}", source=src,
                                 where="analysis.limits")
            limits_path = Path(a["limits"])
            limits_path = limits_path if limits_path.is_absolute() else base / limits_path
            if not limits_path.is_file():
                raise InputError(f"file not found: {limits_path}", source=src,
                                 where="analysis.limits")
            from coaster_exudyn.analysis.assessment import AssessmentLimits
            AssessmentLimits.from_file(limits_path)       # checked here, named by its file
        analysis = dict(cutoff_hz=_number(a, "cutoff_hz", src, "analysis", 0.5),
                        order=order, window_s=_number(a, "window_s", src, "analysis", 1.0),
                        overlap=overlap, figures=tuple(figures),
                        comfort=_bool(a, "comfort", src, "analysis", True),
                        envelope=_bool(a, "envelope", src, "analysis", True), bands_hz=bands,
                        limits=None if limits_path is None else str(limits_path),
                        vibration=_vibration_signal(a, src))
        name = data.get("name", Path(source).stem if source else "scenario")
        return cls(name=str(name), track_path=paths["track"], train_path=paths["train"], ride=ride,
                   window=window, cases=cases, step=step, output_step=output_step, settle=settle,
                   kind=kind, impulses=impulses, irregularity=irregularity, defects=defects,
                   analysis=analysis, source=str(source or ""),
                   front_axle_bogie_pitch=front_axle_bogie_pitch,
                   train_overrides=train_overrides, track_overrides=track_overrides)

    def with_duration(self, duration: float) -> "Scenario":
        """The same scenario with the real run cut to ``duration`` [s] from its start."""
        from dataclasses import replace
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not (
                math.isfinite(duration) and duration > 0):
            raise InputError(f"must be a finite number > 0 [s], got {duration!r}",
                             source=self.source, where="window.duration")
        return replace(self, window={**self.window, "duration": float(duration)})

    def with_figures(self, choice) -> "Scenario":
        """The same scenario drawing the figures of a ``--figures`` choice
        (:func:`coaster_exudyn.app.figures.figure_names`; ``"summary"`` or
        None: its own ``analysis.figures``)."""
        from dataclasses import replace
        names = figure_names(choice, self.analysis["figures"])
        return replace(self, analysis={**self.analysis, "figures": names})


def _spectrum(data, src, where):
    from coaster_exudyn.excitation.irregularity import IrregularitySpectrum
    _check_keys(data, _SPECTRUM, src, where)
    d = dict(data)
    try:
        if "level" in d:
            if d.get("kind", "german") != "german":
                raise InputError("level is only for kind = 'german'", where="level")
            return IrregularitySpectrum.german_high_speed(
                d["level"], where.rsplit(".", 1)[-1],
                d.get("wavelength_min_m", 1.0), d.get("wavelength_max_m", 80.0))
        return IrregularitySpectrum(**d)
    except InputError as exc:
        raise InputError(exc.detail, source=src, where=f"{where}.{exc.where}") from None
    except TypeError as exc:
        raise InputError(str(exc), source=src, where=where) from None


def _irregularity(data, src):
    where = "excitation.irregularity"
    if data is None:
        raise InputError("kind 'external' needs an [excitation.irregularity] table", source=src,
                         where=where)
    _check_keys(data, _IRREG, src, where)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"must be an integer >= 0, got {seed!r}", source=src, where=f"{where}.seed")
    out = dict(seed=seed, ds=_number(data, "ds", src, where, 0.05))
    for key in ("vertical", "lateral"):
        if key not in data:
            raise InputError("missing spectrum table", source=src, where=f"{where}.{key}")
        out[key] = _spectrum(data[key], src, f"{where}.{key}")
    return out


def _defect(data, src, where):
    from coaster_exudyn.excitation.irregularity import LocalDefect
    _check_keys(data, _DEFECT, src, where)
    d = dict(data)
    rail = d.pop("rail", "both")
    if rail not in ("left", "right", "both"):
        raise InputError(f"must be 'left', 'right' or 'both', got {rail!r}", source=src,
                         where=f"{where}.rail")
    try:
        return rail, LocalDefect(**d)
    except InputError as exc:
        raise InputError(exc.detail, source=src, where=f"{where}.{exc.where}") from None
    except TypeError as exc:
        raise InputError(str(exc), source=src, where=where) from None


VIBRATION_SIGNALS = ("relative", "paper_highpass")
"""``analysis.vibration``: the signal of the top-level maximum-PSD figures,
a_rel = real minus ideal g-load (default) or the paper's high-passed g-load
(``cutoff_hz``, ``order``), :mod:`coaster_exudyn.analysis.vibration`."""


def _vibration_signal(a, src):
    v = a.get("vibration", VIBRATION_SIGNALS[0])
    if v not in VIBRATION_SIGNALS:
        raise InputError(f"must be one of {VIBRATION_SIGNALS}, got {v!r}", source=src,
                         where="analysis.vibration")
    return v


def _window_times(scenario, ride):
    """(t_start, duration) [s] on the ride's clock."""
    w = scenario.window
    t, s = np.asarray(ride.t, float), np.asarray(ride.s_z, float)
    if "s_from" in w:
        def time_at(x, key):
            k = np.nonzero(s >= x)[0]
            if not len(k):
                raise InputError(f"the ideal ride never reaches {x} m (s_z max {s.max():.2f} m)",
                                 source=scenario.source, where=f"window.{key}")
            k = int(k[0])
            if k == 0:
                return float(t[0])
            return float(np.interp(x, s[k - 1:k + 1], t[k - 1:k + 1]))
        t0 = time_at(w["s_from"], "s_from")
        dur = float(t[-1]) - t0
        if w.get("s_to") is not None:
            dur = time_at(w["s_to"], "s_to") - t0
        if w.get("duration") is not None:   # a duration (or --duration) caps the window
            dur = min(dur, w["duration"])
        return t0, dur
    t0 = w["t_start"]
    dur = w["duration"] if w["duration"] is not None else float(t[-1]) - t0
    return t0, dur


def build_deviation(scenario, track):
    """The rail deviation callable of an ``external`` scenario, or None."""
    if scenario.kind != "external":
        return None, None
    from coaster_exudyn.excitation.deviation import rail_deviation_function
    from coaster_exudyn.excitation.irregularity import rail_deviations
    irr = scenario.irregularity
    left = [d for rail, d in scenario.defects if rail in ("left", "both")]
    right = [d for rail, d in scenario.defects if rail in ("right", "both")]
    dev = rail_deviations(track.length + irr["ds"], irr["ds"], irr["vertical"], irr["lateral"],
                          seed=irr["seed"], defects_left=left, defects_right=right)
    return rail_deviation_function(track, dev), dev


# -- the result ---------------------------------------------------------------

STATUSES = ("ok", "partial", "interrupted", "failed")
"""Case status: ran to the end with every analysis (``ok``); stopped early
by the physics (``partial``: derailment, Newton failure); stopped on request
(``interrupted``); or an analysis or setup error (``failed``)."""


@dataclass
class CaseOutcome:
    """One contact case of a scenario run.

    Attributes
    ----------
    case : str
        ``"normal"`` or ``"tangential"``.
    status : str
        One of :data:`STATUSES`.
    directory : str
        The case's :class:`coaster_exudyn.real.results.RideResult` directory,
        relative to the scenario result directory ("" when nothing was saved).
    message : str
        Why the run stopped early, if it did.
    errors : list of str
        Analysis errors (each an InputError message).
    metrics : dict
        Per-case metrics (:func:`coaster_exudyn.app.metrics.case_metrics`).
    verdict : dict
        The case's verdict (:meth:`coaster_exudyn.analysis.verdict.Verdict.to_dict`):
        its real window and the ideal whole ride, with the stall and the
        case's failures.
    """

    case: str
    status: str = "ok"
    directory: str = ""
    message: str = ""
    errors: list = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    verdict: dict = field(default_factory=dict)

    def failures(self) -> list:
        """Why this case did not run or analyse to the end (empty when it did)."""
        out = [] if self.status == "ok" else [f"{self.case}: {self.status}"
                                              + (f": {self.message}" if self.message else "")]
        return out + [f"{self.case}: {e}" for e in self.errors]

    @property
    def ok(self) -> bool:
        return self.status == "ok" and not self.errors


@dataclass
class ScenarioResult:
    """Everything a scenario run wrote, as one object on one directory.

    ``save(directory)`` writes ``summary.json``; the cases' RideResult
    directories (``real/<case>/``), CSVs and figures are written by the run
    itself. ``ScenarioResult.load(directory)`` reads the summary back and
    :meth:`ride_result` a case's time series.

    Attributes
    ----------
    name, source, track, train, kind : str
    t_start, duration : float
        Real-run window on the ideal ride's clock [s].
    ideal_ride_message : str
    stall : str
        Where and why the ideal ride stalled or rolled back ("" when it did
        not; :func:`coaster_exudyn.tracks.pointmass.stall_reason`).
    verdict : dict
        The run's one verdict (:meth:`coaster_exudyn.analysis.verdict.Verdict.to_dict`):
        the ideal whole ride and every case's real window.
    cases : dict of str -> CaseOutcome
    files : list of str
        Files written, relative to the directory.
    parameters : dict
        Overrides of the scenario and its train and track files (a study case).
    interrupted : bool
        Stopped on request (Ctrl-C); the cases not started are missing.
    error : str
        Setup error that stopped the run before any case, if any.
    directory : str
        Where it was saved or loaded.
    """

    name: str
    source: str = ""
    track: str = ""
    train: str = ""
    kind: str = "soft"
    t_start: float = math.nan
    duration: float = math.nan
    ideal_ride_message: str = ""
    stall: str = ""
    verdict: dict = field(default_factory=dict)
    cases: dict = field(default_factory=dict)
    files: list = field(default_factory=list)
    parameters: dict = field(default_factory=dict)
    interrupted: bool = False
    error: str = ""
    directory: str = ""

    @property
    def ok(self) -> bool:
        """Every case ran to the end with all its analyses (the ride may still
        FAIL its assessment: :attr:`verdict`)."""
        return (not self.interrupted and not self.error and not self.stall and bool(self.cases)
                and all(c.ok for c in self.cases.values()))

    def judgement(self):
        """The run's :class:`~coaster_exudyn.analysis.verdict.Verdict` from
        :attr:`verdict` (None before a run has judged it)."""
        from coaster_exudyn.analysis.verdict import Verdict
        return Verdict.from_dict(self.verdict) if self.verdict else None

    def save(self, directory) -> Path:
        """Write ``summary.json`` into ``directory``."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        data = {k: getattr(self, k) for k in ("name", "source", "track", "train", "kind",
                                              "t_start", "duration", "ideal_ride_message",
                                              "stall", "verdict", "files", "parameters",
                                              "interrupted", "error")}
        data["ok"] = self.ok
        data["partial"] = self.interrupted or any(c.status in ("partial", "interrupted")
                                                  for c in self.cases.values())
        data["cases"] = {k: vars(c) for k, c in self.cases.items()}
        (d / "summary.json").write_text(json.dumps(data, indent=2, default=_json_default))
        self.directory = str(d)
        return d / "summary.json"

    @classmethod
    def load(cls, directory) -> "ScenarioResult":
        """Read a saved result (``summary.json``)."""
        d = Path(directory)
        try:
            data = json.loads((d / "summary.json").read_text())
        except (OSError, ValueError) as exc:
            raise InputError(f"no readable summary.json: {exc}", source=d) from None
        data.pop("ok", None)
        data.pop("partial", None)
        cases = {k: CaseOutcome(**v) for k, v in data.pop("cases", {}).items()}
        return cls(**data, cases=cases, directory=str(d))

    def ride_result(self, case: str):
        """The RideResult of a case (time series), read from its directory."""
        from coaster_exudyn.real.results import RideResult
        c = self.cases.get(case)
        if c is None or not c.directory:
            raise KeyError(f"no saved time series for case {case!r}; cases: {list(self.cases)}")
        return RideResult.load(Path(self.directory) / c.directory)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    return str(o)


# -- the runner -----------------------------------------------------------------

def run_scenario(scenario, out_dir, progress=True, stop: StopRequest | None = None,
                 parameters=None) -> ScenarioResult:
    """Run a scenario: ideal ride, the real system per contact case, the analysis.

    Parameters
    ----------
    scenario : Scenario or path
    out_dir : path
        Output directory (created).
    progress : bool
        Progress bar (terminal) or lines on stderr.
    stop : StopRequest, optional
        Checked between phases and at every output step of a run; once
        requested the current case is saved as partial (status
        ``interrupted``), no further case starts and the figures and
        analyses still to do are skipped. Under its ``catch_sigint`` a
        Ctrl-C in the ideal ride, the analysis or the figures stops at once
        (:meth:`StopRequest.interruptible`).
    parameters : dict, optional
        Recorded in the result (a study case's overrides).

    Returns
    -------
    ScenarioResult
        Also saved to ``out_dir/summary.json``. Analysis errors are listed
        in each case's ``errors`` and make ``ok`` False. ``verdict`` is the
        run's one verdict (:func:`coaster_exudyn.analysis.verdict.judge` of
        the whole-ride assessment and every case's window, with the stall
        and the failures); each case holds its own.

    Raises
    ------
    InputError
        The scenario cannot start (bad file, window outside the ride).

    Files
    -----
    ``real/<case>/``: RideResult (``arrays.npz``, ``metadata.json``, Exudyn
    ``solution.txt``), ``psd/`` maximum-PSD CSVs, ``comfort.csv``,
    ``assessment.csv`` (every rule at every seat over the window, on the
    ride's clock), and with the matching ``analysis.figures`` (by default
    :data:`~coaster_exudyn.app.figures.SUMMARY_FIGURES`; ``Scenario.with_figures``
    chooses another set, and ``coaster-exudyn plot`` draws any set afterwards)
    ``gloads_real_vs_ideal.png``, ``wheel_forces.png``, ``energy_balance.png``;
    ``figures/max_psd_vs_time.png`` and ``figures/max_psd_vs_frequency.png``
    (all cases side by side), ``figures/g_loads_<case>_car<i>.png``,
    ``figures/g_loads_ideal_car<i>.png``, ``figures/envelope_<case>_car<i>.png``;
    ``track/`` (figure ``track``); ``ideal/ideal_ride.npz``,
    ``ideal/assessment.csv`` (every rule at every seat over the whole ideal
    ride) and with figure
    ``ideal_ride`` ``ideal/ideal_ride.png`` and ``ideal/ideal_ride.csv``;
    ``summary.json``.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_file(scenario)
    quiet = not progress
    stop = stop or StopRequest()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    an = scenario.analysis
    files = []
    track = scenario.load_track()
    train = scenario.load_train()
    result = ScenarioResult(name=scenario.name, source=scenario.source,
                            track=str(scenario.track_path), train=str(scenario.train_path),
                            kind=scenario.kind, parameters=dict(parameters or {}),
                            directory=str(out))
    try:
        with stop.interruptible():     # Ctrl-C in Python code raises here (app.control)
            _run_phases(scenario, track, train, out, quiet, stop, result, files)
    except KeyboardInterrupt:
        result.interrupted = True
        log(quiet, f"{scenario.name}: interrupted; saving what was computed, skipping the rest")
    result.files = sorted(str(Path(f).relative_to(out)) if Path(f).is_relative_to(out) else str(f)
                          for f in files) + ["summary.json"]
    result.save(out)
    return result


def _run_phases(scenario, track, train, out, quiet, stop, result, files):
    """The phases of :func:`run_scenario`, filling ``result`` and ``files``
    as they go (so that an interruption keeps what was done)."""
    from coaster_exudyn.app import cache
    an = scenario.analysis
    if "track" in an["figures"]:
        from coaster_exudyn.plotting.track_plots import write_track_figures
        log(quiet, f"{scenario.name}: figures: track")
        files += write_track_figures(track, out / "track")
    ride_kw = dict(scenario.ride)
    if not any(k in ride_kw for k in ("laps", "t_end", "s_end")):
        ride_kw["laps" if track.closed else "s_end"] = 1.0 if track.closed else track.length
    from coaster_exudyn.analysis.assessment import AssessmentLimits
    limits = AssessmentLimits.from_file(an.get("limits"))
    log(quiet, f"{scenario.name}: ideal ride of {train.name} on {track.name}")
    wall = time.perf_counter()
    ride = cache.ideal_ride(track, train, ride_kw,
                            track_source=(scenario.track_path, scenario.track_overrides))
    compiled = compiled_here()
    log(quiet, f"{scenario.name}: ideal ride done in {time.perf_counter() - wall:.1f} s"
               + (f" (first run: includes compiling {compiled} numba kernels)" if compiled else ""))
    files += _write_ideal(out / "ideal", ride, track, train, "ideal_ride" in an["figures"])
    result.ideal_ride_message = ride.message
    result.stall = stall_text(track, ride)
    if result.stall:
        log(quiet, f"{scenario.name}: the ideal ride stalls: {result.stall}")
    log(quiet, f"{scenario.name}: assessing every seat over the whole ideal ride")
    assessments, failures = {}, []
    try:
        assessments[IDEAL_LABEL] = a_ideal = assess_ideal_ride(track, train, ride, limits)
        files.append(a_ideal.to_csv(out / "ideal" / "assessment.csv"))
    except InputError as exc:
        failures.append(f"whole-ride assessment: {exc}")
    try:
        result.t_start, result.duration = _window_times(scenario, ride)
    except InputError as exc:
        if not result.stall:
            raise
        # the window lies beyond the stall: nothing to run, the stall is the verdict
        result.error = f"no real run: {exc.detail}"
        log(quiet, f"{scenario.name}: {result.error}")
    deviation, _ = build_deviation(scenario, track)
    results, psds = {}, {}
    for case in (scenario.cases if not result.error else ()):
        if stop.requested:
            result.interrupted = True
            break
        try:
            outcome, res, psd, case_files = _run_case(scenario, case, track, train, ride,
                                                      deviation, result.t_start, result.duration,
                                                      out, quiet, stop)
        except KeyboardInterrupt:     # in its analysis or figures: its saved run is kept
            saved = (out / "real" / case / "metadata.json").is_file()
            result.cases[case] = CaseOutcome(case=case, status="interrupted",
                                             directory=str(Path("real") / case) if saved else "",
                                             message="interrupted by the user")
            raise
        result.cases[case] = outcome
        files += case_files
        if outcome.status == "interrupted":
            result.interrupted = True
        if res is not None:
            results[case] = res
            try:
                log(quiet, f"{scenario.name}: assessing every seat over the {case} window")
                assessments[f"real {case}"] = a = assess_real_run(res, train, track,
                                                                  result.t_start, limits)
                files.append(a.to_csv(out / outcome.directory / "assessment.csv"))
            except InputError as exc:
                outcome.errors.append(f"assessment: {exc}")
        if psd is not None:
            psds[case] = psd
    if stop.requested:                  # the figures and analyses still to do are skipped
        result.interrupted = True
        return
    files += _scenario_figures(scenario, results, psds, result.t_start, out, track, quiet)
    files += _scenario_outputs(scenario, results, track, train, out, quiet, result, assessments)
    _judge(result, assessments, failures)


IDEAL_LABEL = "ideal (whole ride)"
"""Label of the whole-ride assessment in a verdict (the real windows are
``"real <case>"``)."""


def stall_text(track, ride) -> str:
    """Where and why the ideal ride stalled or rolled back, "" when it did not."""
    if not ride.stalled:
        return ""
    if ride.stall_s is None:
        return ride.message or "the ideal ride stalls"
    from coaster_exudyn.tracks.pointmass import stall_reason
    s_w = float(track.wrap(ride.stall_s)) if track.closed else float(ride.stall_s)
    t = f" at t = {ride.stall_t:.2f} s" if ride.stall_t is not None else ""
    return f"the ideal ride stalls{t}: {stall_reason(track, s_w)}"


def assess_ideal_ride(track, train, ride, limits=None):
    """:func:`coaster_exudyn.analysis.assessment.assess_ideal_ride` (the whole ride judged)."""
    from coaster_exudyn.analysis.assessment import assess_ideal_ride as assess
    return assess(track, train, ride, limits)


def assess_real_run(res, train, track, t_start, limits=None):
    """Every seat of a real run's window against every rule, on the ride's
    clock (times ``t_start`` + the run's own) [s]; the chassis CM of each car
    for a run saved without seats."""
    from coaster_exudyn.analysis.assessment import assess_seats, nominal_seat_stations
    loads = res.seat_loads()
    if loads is not None:
        names, acc, head = list(res.seat_names), res.seat_acc, loads.head_sideways()
        stations = nominal_seat_stations(train, res.s_z)
    else:
        names = [f"car{c + 1}.cm" for c in range(res.n_cars)]
        acc, head = res.car_acc, None
        stations = nominal_seat_stations(train, res.s_z, seat_x=[float(train.car.com[0])])
    return assess_seats(np.asarray(res.t, float) + t_start, acc, names, limits,
                        stations=stations, track=track, head_sideways=head)


def _judge(result, assessments, failures):
    """Each case's verdict (its window and the whole ride) and the run's."""
    from coaster_exudyn.analysis.verdict import judge, verdict_metrics
    stall = result.stall or None
    ideal = {k: v for k, v in assessments.items() if k == IDEAL_LABEL}
    for case, c in result.cases.items():
        own = {**ideal, **{k: v for k, v in assessments.items() if k == f"real {case}"}}
        v = judge(own, stall=stall, failures=tuple(failures + c.failures()))
        c.verdict = v.to_dict()
        c.metrics.update(verdict_metrics(v))
    every = list(failures) + [f for c in result.cases.values() for f in c.failures()]
    if result.error:
        every.append(result.error)
    if result.interrupted:
        every.append("interrupted")
    result.verdict = judge(assessments, stall=stall, failures=tuple(every)).to_dict()


def _write_ideal(d, ride, track, train, figures):
    d.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(d / "ideal_ride.npz", t=ride.t, s_z=ride.s_z, v=ride.v, a=ride.a)
    files = [d / "ideal_ride.npz"]
    if figures:
        files += _ideal_figures(d, ride, track, train)
    return files


def _ideal_figures(d, ride, track, train):
    """``ideal_ride.png`` (speed and rigid-train g-loads over the whole ride,
    track elements named) and its table ``ideal_ride.csv``."""
    from coaster_exudyn.ideal.gloads import rigid_train_gloads
    from coaster_exudyn.plotting.ride_plots import plot_ideal_ride
    gl = rigid_train_gloads((track, train), ride)
    files = [plot_ideal_ride(ride, gl, d / "ideal_ride.png", track=track)]
    header = "t_s,s_z_m,v_m_s,a_m_s2," + ",".join(
        f"car{c + 1}_{ax}_g" for c in range(train.n_cars) for ax in "xyz")
    table = np.column_stack([ride.t, ride.s_z, ride.v, ride.a, gl[1].reshape(len(ride.t), -1)])
    np.savetxt(d / "ideal_ride.csv", table, delimiter=",", header=header, comments="")
    files.append(d / "ideal_ride.csv")
    return files


def _run_case(scenario, case, track, train, ride, deviation, t_start, duration, out, quiet, stop):
    """Run and analyse one contact case: (CaseOutcome, RideResult, PSD, files)."""
    from coaster_exudyn.analysis.comfort import comfort_values
    from coaster_exudyn.analysis.envelope import check_acceleration_envelope
    from coaster_exudyn.analysis.psd import vibration_psd
    from coaster_exudyn.app.metrics import case_metrics
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate

    an = scenario.analysis
    figs = out / "figures"
    case_dir = out / "real" / case
    outcome = CaseOutcome(case=case, directory=str(Path("real") / case))
    log(quiet, f"{scenario.name}: real system, {case} contact, t = {t_start:.2f} s "
               f"+ {duration:.2f} s")
    bar = RunProgress(f"{scenario.name} [{case}]", stop=stop, quiet=quiet)
    try:
        res = simulate(track, train, ride=ride, t_start=t_start, duration=duration,
                       step=scenario.step,
                       output_step=scenario.output_step, out_dir=case_dir, progress=False,
                       settle=scenario.settle, deviation=deviation, impulses=scenario.impulses,
                       options=RealOptions(tangential=(case == "tangential"),
                                           front_axle_bogie_pitch=scenario.front_axle_bogie_pitch),
                       callback=bar)
    except SimulationError as exc:
        res = exc.partial_result
        outcome.status = "interrupted" if stop.requested else "partial"
        outcome.message = str(exc)
        log(quiet, f"  {case}: {exc}")
    finally:
        bar.close()
    if res is not None and res.metadata.get("ideal_gloads_error"):   # NaN comparison: not ok
        outcome.errors.append(f"rigid-train g-loads: {res.metadata['ideal_gloads_error']}")
    files = [case_dir / f for f in ("arrays.npz", "metadata.json", "solution.txt")
             if (case_dir / f).is_file()]
    if outcome.status == "interrupted":
        # stop fast: the partial record is saved; its analysis can be redone from it
        if res is not None and len(res.t) >= 8:
            try:
                outcome.metrics = case_metrics(res, bands_hz=an["bands_hz"])
            except InputError:
                pass
        return outcome, None, None, files
    if res is None or len(res.t) < 8:
        outcome.errors.append("too short a record to analyse (fewer than 8 samples)")
        return outcome, None, None, files
    acc = np.asarray(res.car_acc)
    psd = chk = cv = None
    log(quiet, f"{scenario.name}: analysis of the {case} case")
    try:
        psd = vibration_psd(res.t, acc, cutoff_hz=an["cutoff_hz"], order=an["order"],
                            window_s=min(an["window_s"], float(res.t[-1] - res.t[0])),
                            overlap=an["overlap"])
        files += psd.to_csv(case_dir / "psd")
    except InputError as exc:
        outcome.errors.append(f"PSD: {exc}")
    if an["comfort"]:
        try:
            cv = comfort_values(res.t, acc)
            files.append(cv.to_csv(case_dir / "comfort.csv"))
        except InputError as exc:
            outcome.errors.append(f"comfort: {exc}")
    if an["envelope"] and "envelope" in an["figures"]:
        # the per-car envelope figure's data only: the verdict is the per-seat
        # assessment (run_scenario)
        try:
            chk = check_acceleration_envelope(res.t, acc)
        except InputError as exc:
            outcome.errors.append(f"envelope: {exc}")
    try:
        outcome.metrics = case_metrics(res, comfort=cv, bands_hz=an["bands_hz"])
    except InputError as exc:
        outcome.errors.append(f"metrics: {exc}")
    files += _case_figures(an["figures"], case, res, acc, psd, chk, t_start, figs, case_dir,
                           track, quiet=quiet, label=scenario.name)
    if outcome.errors:
        log(quiet, f"  {case}: " + "; ".join(outcome.errors))
    return outcome, res, psd, files


def _case_figures(figures, case, res, acc, psd, chk, t_start, figs, case_dir, track=None,
                  quiet=True, label=""):
    """The figures of one contact case that ``figures`` names, every time
    axis on the ride's clock (``t_start`` + the run's time) with the track's
    elements named. Without figures matplotlib is not imported (1 s of a
    case process's start)."""
    if not figures:
        return []
    from coaster_exudyn.plotting import real_plots as rp
    from coaster_exudyn.plotting import vibration_plots as vp
    from coaster_exudyn.plotting.elements import RideClock
    log(quiet, f"{label}: figures: {case} contact")
    clock = RideClock.of_result(res, track)
    files = []
    if chk is not None and "envelope" in figures:
        for car in range(1, res.n_cars + 1):
            files.append(vp.plot_acceleration_envelope(chk, car, figs / f"envelope_{case}_car{car}.png"))
    if "g_loads" in figures:
        for car in range(res.n_cars):
            files.append(vp.plot_g_loads(res.t + t_start, acc, car,
                                         figs / f"g_loads_{case}_car{car + 1}.png",
                                         title=f"car {car + 1}: chassis g-loads, {case} contact",
                                         clock=clock))
    if "spectrograms" in figures and psd is not None:
        files += vp.plot_spectrograms(psd, figs / f"spectrograms_{case}", t_offset=t_start)
    if "real_vs_ideal" in figures:
        files.append(rp.plot_real_vs_ideal_gloads(res, case_dir / "gloads_real_vs_ideal.png",
                                                  track=track))
    if "wheel_forces" in figures:
        files.append(rp.plot_wheel_forces(res, case_dir / "wheel_forces.png", track=track))
    if "energy_balance" in figures:
        files.append(rp.plot_energy_balance(res, case_dir / "energy_balance.png", track=track))
    return files


def _scenario_outputs(scenario, results, track, train, out, quiet, result, assessments=None):
    """Relative vibration, animation and, last, the report of the finished
    cases (handed this run's ``assessments``: each thing is assessed once and
    the page's verdict is the run's, unless the report itself fails)."""
    an, files = scenario.analysis, []
    if not results:
        return files
    if "relative_vibration" in an["figures"]:
        from coaster_exudyn.plotting.vibration_plots import write_relative_vibration
        log(quiet, f"{scenario.name}: relative vibration")
        shortest = min(float(r.t[-1] - r.t[0]) for r in results.values())
        try:
            # the bands of the metrics (summary.json), so band_rms.csv holds the same numbers
            bands = [(f"{lo:g}-{hi:g} Hz", lo, hi) for lo, hi in an["bands_hz"]]
            files += write_relative_vibration(results, track, out / "vibration", train=train,
                                              bands=bands, window_s=min(an["window_s"], shortest),
                                              overlap=an["overlap"], cutoff_hz=an["cutoff_hz"],
                                              order=an["order"])
        except InputError as exc:
            _flag(result, "relative_vibration", exc, quiet)
    if "animation" in an["figures"]:
        from coaster_exudyn.plotting.animation import render_animation
        case = list(results)[-1]
        log(quiet, f"{scenario.name}: animation of the {case} case")
        try:
            files.append(render_animation(out / "real" / case, out / "animation.gif", frames=50))
        except InputError as exc:
            _flag(result, "animation", exc, quiet)
    if "report" in an["figures"]:
        # last: every error of the other outputs is among the failures it shows
        from coaster_exudyn.app.report import write_report
        log(quiet, f"{scenario.name}: report")
        try:
            files.append(write_report(out / "real", limits=an.get("limits"), scenario=result,
                                      assessments=assessments))
        except InputError as exc:
            _flag(result, "report", exc, quiet)
    return files


def _flag(result, what, exc, quiet):
    """An analysis error of the whole scenario: listed on every case, ok False."""
    for outcome in result.cases.values():
        outcome.errors.append(f"{what}: {exc}")
    log(quiet, f"  {what}: {exc}")


def _scenario_figures(scenario, results, psds, t_start, out, track=None, quiet=True):
    """The figures of all cases together (``figures/``): the ideal g-loads
    per car and the maximum PSD vs time and vs frequency of every case side
    by side, of a_rel or the paper's high pass (``analysis.vibration``)."""
    an, figs, files = scenario.analysis, out / "figures", []
    if not an["figures"] or not results:
        return files                                    # matplotlib not imported
    from coaster_exudyn.plotting import vibration_plots as vp
    from coaster_exudyn.plotting.elements import RideClock
    log(quiet, f"{scenario.name}: figures: all cases")
    clock = RideClock.of_result(next(iter(results.values())), track)
    if "g_loads" in an["figures"]:
        res = next(iter(results.values()))
        ideal = np.asarray(res.car_acc_ideal)
        if np.all(np.isfinite(ideal)):
            for car in range(res.n_cars):
                files.append(vp.plot_g_loads(res.t + t_start, ideal, car,
                                             figs / f"g_loads_ideal_car{car + 1}.png",
                                             title=f"car {car + 1}: ideal (rigid-train) g-loads",
                                             clock=clock))
    wanted = [w for w in ("max_psd_vs_time", "max_psd_vs_frequency") if w in an["figures"]]
    if not wanted:
        return files
    from coaster_exudyn.analysis.vibration import RelativeVibration
    shortest = min(float(r.t[-1] - r.t[0]) for r in results.values())
    signal = an.get("vibration", VIBRATION_SIGNALS[0])
    try:
        vib = {case: RelativeVibration.from_result(
                   r, None, method=signal, element_extents={},
                   bands=[(f"{lo:g}-{hi:g} Hz", lo, hi) for lo, hi in an["bands_hz"]],
                   window_s=min(an["window_s"], shortest), overlap=an["overlap"],
                   cutoff_hz=an["cutoff_hz"], order=an["order"])
               for case, r in results.items()}
    except InputError as exc:
        print(f"  max-PSD figures of {signal}: {exc}", file=sys.stderr, flush=True)
        return files
    if "max_psd_vs_time" in wanted:
        files.append(vp.plot_max_psd_vs_time(vib, figs / "max_psd_vs_time.png", t_offset=t_start,
                                             clock=clock))
    if "max_psd_vs_frequency" in wanted:
        files.append(vp.plot_max_psd_vs_frequency(vib, figs / "max_psd_vs_frequency.png"))
    return files

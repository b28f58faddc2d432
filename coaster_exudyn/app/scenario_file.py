"""The scenario file: one TOML file names track, train, excitation, contact
cases, ride window, solver step and analysis, read by
:class:`coaster_exudyn.schema.Reader` (one step per table) into a validated
:class:`Scenario`; :func:`coaster_exudyn.app.scenario_run.run_scenario` runs it.

The three excitation kinds of the paper (sec. 2.3): ``"soft"`` (the track
geometry alone), ``"hard"`` (force/torque pulses,
:mod:`coaster_exudyn.excitation.impulse`) and ``"external"`` (rail
irregularities and local defects, :mod:`coaster_exudyn.excitation.irregularity`
through :mod:`coaster_exudyn.excitation.deviation`).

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

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import InputError, read_toml
from ..excitation.impulse import Impulse
from ..schema import Range, Reader, join
from .figures import FIGURES, SUMMARY_FIGURES, figure_names
from .inputs import load_track, load_train, resolve_position

KINDS = ("soft", "hard", "external")
CASES = ("normal", "tangential")

#: The keys of each table of a scenario file, checked when the table is
#: opened (a misspelt key is an unknown key, naming the allowed ones).
TABLE_KEYS = {
    "": {"name", "description", "track", "train", "ride", "window", "contact", "model",
         "solver", "excitation", "analysis"},
    "ride": {"s_start", "v_start", "laps", "t_end", "s_end", "drives", "drag",
             "rolling_resistance"},
    "window": {"t_start", "duration", "s_from", "s_to"},
    "contact": {"tangential", "cases"},
    "model": {"front_axle_bogie_pitch"},
    "solver": {"step", "output_step", "settle"},
    "excitation": {"kind", "impulses", "irregularity", "defects"},
    "analysis": {"cutoff_hz", "order", "window_s", "overlap", "figures", "comfort", "envelope",
                 "bands_hz", "limits", "vibration"},
}
_IRREGULARITY_KEYS = {"seed", "ds", "vertical", "lateral"}
_SPECTRUM_KEYS = {"kind", "amplitude", "wavelength_min_m", "wavelength_max_m", "omega_c",
                  "omega_r", "exponent", "level"}
_DEFECT_KEYS = {"rail", "kind", "position_m", "length_m", "size_m"}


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

VIBRATION_SIGNALS = ("relative", "paper_highpass")
"""``analysis.vibration``: the signal of the top-level maximum-PSD figures,
a_rel = real minus ideal g-load (default) or the paper's high-passed g-load
(``cutoff_hz``, ``order``), :mod:`coaster_exudyn.analysis.vibration`."""


class ScenarioReader(Reader):
    """:class:`coaster_exudyn.schema.Reader` of a scenario table, with the
    file's numbers ranged by :data:`RANGES` and its stations resolved on the
    track."""

    def ranged(self, key, default=None) -> float | None:
        """The number at ``key`` in its range of :data:`RANGES` (by dotted
        key); ``default`` (None: no value) when absent."""
        return self.number(key, RANGES[self.path(key)], default)

    def station(self, track, key, default=None):
        """The station [m] at ``key`` (a number or a track element
        reference); ``default`` when absent."""
        if not self.has(key):
            return default
        return resolve_position(track, self.raw(key), self.source, self.path(key))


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

        Every table's keys are checked first; then the track and the train
        are read (with their overrides) to check them and to resolve element
        names into stations; then each table is read by its own step.
        """
        base = Path(base) if base is not None else Path.cwd()
        top = ScenarioReader(data, "", source, TABLE_KEYS[""])
        tables = {t: ScenarioReader(top.raw(t, {}), t, source, keys)
                  for t, keys in TABLE_KEYS.items() if t}
        paths = {key: _input_file(top, key, base) for key in ("track", "train")}
        train_overrides = dict(train_overrides or {})
        track_overrides = dict(track_overrides or {})
        track = load_track(paths["track"], track_overrides)
        load_train(paths["train"], train_overrides)
        ride = _read_ride(tables["ride"], track)
        window = _read_window(tables["window"], track)
        cases = _read_cases(tables["contact"])
        front_axle_bogie_pitch = _read_model(tables["model"])
        step, output_step, settle = _read_solver(tables["solver"])
        excitation = _read_excitation(tables["excitation"], track)
        analysis = _read_analysis(tables["analysis"], base)
        name = top.raw("name", Path(source).stem if source else "scenario")
        return cls(name=str(name), track_path=paths["track"], train_path=paths["train"],
                   ride=ride, window=window, cases=cases, step=step, output_step=output_step,
                   settle=settle, **excitation, analysis=analysis, source=str(source or ""),
                   front_axle_bogie_pitch=front_axle_bogie_pitch,
                   train_overrides=train_overrides, track_overrides=track_overrides)

    def with_duration(self, duration: float) -> "Scenario":
        """The same scenario with the real run cut to ``duration`` [s] from its start."""
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not (
                math.isfinite(duration) and duration > 0):
            raise InputError(f"must be a finite number > 0 [s], got {duration!r}",
                             source=self.source, where="window.duration")
        return replace(self, window={**self.window, "duration": float(duration)})

    def with_figures(self, choice) -> "Scenario":
        """The same scenario drawing the figures of a ``--figures`` choice
        (:func:`coaster_exudyn.app.figures.figure_names`; ``"summary"`` or
        None: its own ``analysis.figures``)."""
        names = figure_names(choice, self.analysis["figures"])
        return replace(self, analysis={**self.analysis, "figures": names})


# -- one step per table -----------------------------------------------------------

def _file_at(r, key, base) -> Path:
    """The path string at ``key`` of table ``r``, relative to ``base`` unless absolute."""
    value = r.raw(key, None)
    if not isinstance(value, str):
        raise r.error(f"must be a path string, got {value!r}", key)
    p = Path(value)
    return p if p.is_absolute() else base / p


def _input_file(top, key, base) -> Path:
    """The track or train file named at top-level ``key`` (it must exist)."""
    if not isinstance(top.raw(key, None), str):
        raise top.error("missing or not a path string", key)
    p = _file_at(top, key, base)
    if not p.exists():
        raise top.error(f"file not found: {p}", key)
    return p


def _read_ride(r, track) -> dict:
    """``[ride]``: the keyword arguments of the ideal ride
    (:func:`coaster_exudyn.ideal.dynamics.simulate_ride`): the start station
    ``s_start`` [m] (default 0) and speed ``v_start`` [m/s] (default 1), at
    most one of ``laps``, ``t_end`` [s], ``s_end`` [m] (none: the run's
    default of one lap or the whole track), the ``drives``, ``drag`` and
    ``rolling_resistance`` switches when given; a stall is flagged, not raised."""
    ride = dict(s_start=r.station(track, "s_start", 0.0), v_start=r.ranged("v_start", 1.0),
                on_stall="flag")
    stops = [k for k in ("laps", "t_end", "s_end") if r.has(k)]
    if len(stops) > 1:
        raise r.error(f"give at most one of laps, t_end, s_end, got {stops}", stops[1])
    for k in stops:
        ride[k] = r.ranged(k)
    for k in ("drives", "drag", "rolling_resistance"):
        if r.has(k):
            ride[k] = r.boolean(k, True)
    return ride


def _read_window(w, track) -> dict:
    """``[window]``: the real run's window, by time (``t_start`` [s], default
    0, and ``duration`` [s], default to the end of the ideal ride) or by
    station (``s_from`` [m] and ``s_to`` [m] or ``duration`` [s])."""
    if w.has("t_start") and w.has("s_from"):
        raise w.error("give t_start or s_from, not both", "s_from")
    if w.has("s_to") and w.has("duration"):
        raise w.error("give s_to or duration, not both", "duration")
    if not (w.has("s_from") or w.has("s_to")):
        return dict(t_start=w.ranged("t_start", 0.0), duration=w.ranged("duration"))
    window = dict(s_from=w.station(track, "s_from"), s_to=w.station(track, "s_to"),
                  duration=w.ranged("duration"))
    if window["s_from"] is None:
        raise w.error("missing (the start station of the window)", "s_from")
    if window["s_to"] is not None and window["s_to"] <= window["s_from"]:
        raise w.error(f"need s_from < s_to, got {window['s_from']:.3f} m and "
                      f"{window['s_to']:.3f} m", "s_to")
    return window


def _read_cases(c) -> tuple:
    """``[contact]``: the contact cases, a list ``cases`` of distinct
    :data:`CASES` or the switch ``tangential`` (default true: one tangential case)."""
    if c.has("cases") and c.has("tangential"):
        raise c.error("give cases or tangential, not both", "cases")
    if not c.has("cases"):
        return ("tangential",) if c.boolean("tangential", True) else ("normal",)
    cases = c.raw("cases")
    if (not isinstance(cases, list) or not cases or any(x not in CASES for x in cases)
            or len(set(cases)) != len(cases)):
        raise c.error(f"must be a non-empty list of distinct {CASES}, got {cases!r}", "cases")
    return tuple(cases)


def _read_model(m) -> bool | None:
    """``[model]``: ``front_axle_bogie_pitch``, or None (not given: the train file decides)."""
    return m.boolean("front_axle_bogie_pitch") if m.has("front_axle_bogie_pitch") else None


def _read_solver(s) -> tuple:
    """``[solver]``: (step [s], default 1e-3; output_step [s] >= step,
    default 2e-3; settle, default true)."""
    step = s.ranged("step", 1e-3)
    output_step = s.ranged("output_step", 2e-3)
    if output_step < step:
        raise s.error(f"output_step {output_step} must be >= step {step}", "output_step")
    return step, output_step, s.boolean("settle", True)


def _read_excitation(e, track) -> dict:
    """``[excitation]``: the fields ``kind`` (default ``"soft"``), ``impulses``
    (kind ``hard``), ``irregularity`` and ``defects`` (kind ``external``) of
    a :class:`Scenario`; a table of another kind than the one given is an error."""
    kind = e.string("kind", KINDS, "soft")
    for key, needs in (("impulses", "hard"), ("irregularity", "external"),
                       ("defects", "external")):
        if e.has(key) and kind != needs:
            raise e.error(f"only for kind = {needs!r} (kind is {kind!r})", key)
    out = dict(kind=kind, impulses=(), irregularity=None, defects=())
    if kind == "hard":
        out["impulses"] = _read_impulses(e, track)
    if kind == "external":
        out["irregularity"] = _read_irregularity(e)
        out["defects"] = _read_defects(e, track)
    return out


def _read_impulses(e, track) -> tuple:
    """``[[excitation.impulses]]``: a non-empty list of
    :class:`~coaster_exudyn.excitation.impulse.Impulse` (named ``impulse<i>``
    unless named), each ``s_position`` a station."""
    items = e.raw("impulses", [])
    if not isinstance(items, list) or not items:
        raise e.error("kind 'hard' needs a non-empty [[excitation.impulses]] list", "impulses")
    impulses = []
    for i in range(len(items)):
        r = ScenarioReader(items[i], join(e.path("impulses"), i), e.source)
        table = dict(r.table)
        if r.has("s_position"):
            table["s_position"] = r.station(track, "s_position")
        impulses.append(Impulse.from_dict({"name": f"impulse{i + 1}", **table},
                                          source=e.source, where=r.where))
    return tuple(impulses)


def _read_irregularity(e) -> dict:
    """``[excitation.irregularity]`` (required for kind ``external``): the
    random generator's ``seed`` (integer >= 0, default 0), the sample
    spacing ``ds`` [m] (default 0.05) and the ``vertical`` and ``lateral``
    spectra (required)."""
    if not e.has("irregularity"):
        raise e.error("kind 'external' needs an [excitation.irregularity] table", "irregularity")
    r = e.sub("irregularity", _IRREGULARITY_KEYS)
    seed = r.raw("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise r.error(f"must be an integer >= 0, got {seed!r}", "seed")
    out = dict(seed=seed, ds=r.ranged("ds", 0.05))
    for key in ("vertical", "lateral"):
        if not r.has(key):
            raise r.error("missing spectrum table", key)
        out[key] = _read_spectrum(r.sub(key, _SPECTRUM_KEYS))
    return out


def _read_spectrum(r):
    """One direction's :class:`~coaster_exudyn.excitation.irregularity.IrregularitySpectrum`:
    its fields, or the German high-speed spectrum of ``level`` (with
    ``wavelength_min_m``/``wavelength_max_m`` [m], default 1 and 80) for kind
    ``german``; the spectrum's own errors are named at their key in the file."""
    from ..excitation.irregularity import IrregularitySpectrum
    d = dict(r.table)
    try:
        if "level" in d:
            if d.get("kind", "german") != "german":
                raise InputError("level is only for kind = 'german'", where="level")
            return IrregularitySpectrum.german_high_speed(
                d["level"], r.where.rsplit(".", 1)[-1],
                d.get("wavelength_min_m", 1.0), d.get("wavelength_max_m", 80.0))
        return IrregularitySpectrum(**d)
    except InputError as exc:
        raise InputError(exc.detail, source=r.source, where=f"{r.where}.{exc.where}") from None
    except TypeError as exc:
        raise InputError(str(exc), source=r.source, where=r.where) from None


def _read_defects(e, track) -> tuple:
    """``[[excitation.defects]]``: (rail, LocalDefect) of each entry, its
    ``position_m`` a station."""
    items = e.raw("defects", [])
    if not isinstance(items, list):
        raise e.error(f"must be an array of tables [[excitation.defects]], got {items!r}",
                      "defects")
    defects = []
    for i in range(len(items)):
        r = ScenarioReader(items[i], join(e.path("defects"), i), e.source, _DEFECT_KEYS)
        table = dict(r.table)
        if r.has("position_m"):
            table["position_m"] = r.station(track, "position_m")
        defects.append(_defect(table, r))
    return tuple(defects)


def _defect(table, r):
    """(rail, LocalDefect) of one defect table (``rail`` ``"left"``,
    ``"right"`` or ``"both"``, default both); the defect's own errors are
    named at their key in the file."""
    from ..excitation.irregularity import LocalDefect
    rail = table.pop("rail", "both")
    if rail not in ("left", "right", "both"):
        raise r.error(f"must be 'left', 'right' or 'both', got {rail!r}", "rail")
    try:
        return rail, LocalDefect(**table)
    except InputError as exc:
        raise InputError(exc.detail, source=r.source, where=f"{r.where}.{exc.where}") from None
    except TypeError as exc:
        raise InputError(str(exc), source=r.source, where=r.where) from None


def _read_analysis(a, base) -> dict:
    """``[analysis]``: the high pass (``cutoff_hz`` [Hz], default 0.5;
    ``order``, default 4), the spectrogram (``window_s`` [s], default 1;
    ``overlap``, default 0.5), the ``figures`` (default
    :data:`~coaster_exudyn.app.figures.SUMMARY_FIGURES`), the ``comfort`` and
    ``envelope`` switches (default true), the vibration ``bands_hz``
    (default :data:`coaster_exudyn.app.metrics.DEFAULT_BANDS_HZ`), the
    assessment's ``limits`` table and the max-PSD figures' ``vibration`` signal."""
    from .metrics import DEFAULT_BANDS_HZ, check_bands
    figures = a.raw("figures", list(SUMMARY_FIGURES))
    if not isinstance(figures, list) or any(f not in FIGURES for f in figures):
        raise a.error(f"must be a list of {FIGURES}, got {figures!r}", "figures")
    order = a.integer("order", 1, 10, 4)
    overlap = a.ranged("overlap", 0.5)
    bands = check_bands(a.raw("bands_hz", [list(b) for b in DEFAULT_BANDS_HZ]), a.source,
                        a.path("bands_hz"))
    limits = _read_limits(a, base)
    return dict(cutoff_hz=a.ranged("cutoff_hz", 0.5), order=order,
                window_s=a.ranged("window_s", 1.0), overlap=overlap, figures=tuple(figures),
                comfort=a.boolean("comfort", True), envelope=a.boolean("envelope", True),
                bands_hz=bands, limits=limits,
                vibration=a.string("vibration", VIBRATION_SIGNALS, VIBRATION_SIGNALS[0]))


def _read_limits(a, base) -> str | None:
    """``analysis.limits``: the path of the assessment's limits table, read
    here so that its errors name its own file; None (not given) for the
    shipped table."""
    if not a.has("limits"):
        return None
    path = _file_at(a, "limits", base)
    if not path.is_file():
        raise a.error(f"file not found: {path}", "limits")
    from ..analysis.assessment import AssessmentLimits
    AssessmentLimits.from_file(path)
    return str(path)

"""Scenarios as data: one TOML file names track, train, excitation, contact
cases, ride window, solver step and analysis; :func:`run_scenario` runs it.

The three excitation kinds of the paper (sec. 2.3): ``"soft"`` (the track
geometry alone), ``"hard"`` (force/torque pulses, :mod:`.impulse`) and
``"external"`` (rail irregularities and local defects, :mod:`.irregularity`
through :mod:`.deviation`). The analysis is that of sec. 3: high-passed
chassis g-loads, their spectrogram PSD with the maximum over frequency vs
time (Fig. 4) and over time vs frequency (Fig. 5), compared across the
contact cases; plus g-loads real vs ideal, the acceleration envelope check
and the ISO 2631-1 comfort values.

File layout (all tables optional except ``track`` and ``train``; paths are
relative to the scenario file)::

    name = "paper_soft"
    track = "../../tracks/demo.toml"
    train = "../../models/default.toml"

    [ride]        # ideal ride: s_start [m], v_start [m/s], laps | t_end [s] | s_end [m]
    [window]      # real run: t_start + duration [s]  or  s_from + s_to [m]
    [contact]     # cases = ["normal", "tangential"]  or  tangential = true
    [model]       # front_axle_bogie_pitch = true | false (RealOptions; default: the train file's bogie_mount)
    [solver]      # step, output_step [s], settle
    [excitation]  # kind = "soft" | "hard" | "external"
    [[excitation.impulses]]        # hard: body, s_position, duration, force | torque, name
    [excitation.irregularity]      # external: seed, ds, vertical = {...}, lateral = {...}
    [[excitation.defects]]         # external: rail ("left"|"right"|"both"), kind, position_m, length_m, size_m
    [analysis]    # cutoff_hz, order, window_s, overlap, figures = [...], comfort, envelope
"""
from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from coaster_exudyn.errors import InputError, SimulationError, read_toml
from coaster_exudyn.excitation.impulse import Impulse
from coaster_exudyn.real.builder import RealOptions

KINDS = ("soft", "hard", "external")
CASES = ("normal", "tangential")
FIGURES = ("max_psd_vs_time", "max_psd_vs_frequency", "g_loads", "envelope", "spectrograms")

_TOP = {"name", "description", "track", "train", "ride", "window", "contact", "model", "solver",
        "excitation", "analysis"}
_TABLES = {
    "ride": {"s_start", "v_start", "laps", "t_end", "s_end", "drives", "drag", "rolling_resistance"},
    "window": {"t_start", "duration", "s_from", "s_to"},
    "contact": {"tangential", "cases"},
    "model": {"front_axle_bogie_pitch"},
    "solver": {"step", "output_step", "settle"},
    "excitation": {"kind", "impulses", "irregularity", "defects"},
    "analysis": {"cutoff_hz", "order", "window_s", "overlap", "figures", "comfort", "envelope"},
}
_IRREG = {"seed", "ds", "vertical", "lateral"}
_SPECTRUM = {"kind", "amplitude", "wavelength_min_m", "wavelength_max_m", "omega_c", "omega_r",
             "exponent", "level"}
_DEFECT = {"rail", "kind", "position_m", "length_m", "size_m"}


def _check_keys(data, allowed, source, where):
    if not isinstance(data, dict):
        raise InputError(f"must be a table, got {type(data).__name__}", source=source, where=where)
    for key in data:
        if key not in allowed:
            raise InputError(f"unknown key (expected one of {sorted(allowed)})", source=source,
                             where=f"{where}.{key}" if where else key)


def _number(data, key, source, where, default=None, positive=False, minimum=None):
    v = data.get(key, default)
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"must be a finite number, got {v!r}", source=source, where=f"{where}.{key}")
    if positive and v <= 0:
        raise InputError(f"must be > 0, got {v!r}", source=source, where=f"{where}.{key}")
    if minimum is not None and v < minimum:
        raise InputError(f"must be >= {minimum}, got {v!r}", source=source, where=f"{where}.{key}")
    return float(v)


def _bool(data, key, source, where, default):
    v = data.get(key, default)
    if not isinstance(v, bool):
        raise InputError(f"must be true or false, got {v!r}", source=source, where=f"{where}.{key}")
    return v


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
        cutoff_hz [Hz], order, window_s [s], overlap, figures, comfort, envelope.
    source : str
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
    def from_dict(cls, data: dict, source=None, base=None) -> "Scenario":
        """Validate a scenario table; relative paths are resolved against ``base``."""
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
        # ideal ride
        r = data.get("ride", {})
        ride = dict(s_start=_number(r, "s_start", src, "ride", 0.0, minimum=0.0),
                    v_start=_number(r, "v_start", src, "ride", 1.0, minimum=0.0), on_stall="flag")
        stops = [k for k in ("laps", "t_end", "s_end") if k in r]
        if len(stops) > 1:
            raise InputError(f"give at most one of laps, t_end, s_end, got {stops}", source=src,
                             where=f"ride.{stops[1]}")
        for k in stops:
            ride[k] = _number(r, k, src, "ride", positive=True)
        for k in ("drives", "drag", "rolling_resistance"):
            if k in r:
                ride[k] = _bool(r, k, src, "ride", True)
        # window
        w = data.get("window", {})
        by_t = "t_start" in w or "duration" in w
        by_s = "s_from" in w or "s_to" in w
        if by_t and by_s:
            raise InputError("give t_start/duration or s_from/s_to, not both", source=src,
                             where="window.s_from")
        if by_s:
            window = dict(s_from=_number(w, "s_from", src, "window"),
                          s_to=_number(w, "s_to", src, "window"))
            if None in window.values() or window["s_to"] <= window["s_from"]:
                raise InputError("need s_from < s_to [m]", source=src, where="window.s_to")
        else:
            window = dict(t_start=_number(w, "t_start", src, "window", 0.0, minimum=0.0),
                          duration=_number(w, "duration", src, "window", positive=True))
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
        step = _number(s, "step", src, "solver", 1e-3, positive=True)
        output_step = _number(s, "output_step", src, "solver", 2e-3, positive=True)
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
            impulses = tuple(Impulse.from_dict({"name": f"impulse{i + 1}", **it}, source=src,
                                               where=f"excitation.impulses[{i}]")
                             for i, it in enumerate(items))
        irregularity, defects = None, ()
        if kind == "external":
            irregularity = _irregularity(e.get("irregularity"), src)
            defects = tuple(_defect(d, src, f"excitation.defects[{i}]")
                            for i, d in enumerate(e.get("defects", [])))
        # analysis
        a = data.get("analysis", {})
        figures = a.get("figures", list(FIGURES[:4]))
        if not isinstance(figures, list) or any(f not in FIGURES for f in figures):
            raise InputError(f"must be a list of {FIGURES}, got {figures!r}", source=src,
                             where="analysis.figures")
        order = a.get("order", 4)
        if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 10:
            raise InputError(f"must be an integer in [1, 10], got {order!r}", source=src,
                             where="analysis.order")
        overlap = _number(a, "overlap", src, "analysis", 0.5, minimum=0.0)
        if overlap >= 1.0:
            raise InputError(f"must be in [0, 1), got {overlap}", source=src, where="analysis.overlap")
        analysis = dict(cutoff_hz=_number(a, "cutoff_hz", src, "analysis", 0.5, positive=True),
                        order=order, window_s=_number(a, "window_s", src, "analysis", 1.0, positive=True),
                        overlap=overlap, figures=tuple(figures),
                        comfort=_bool(a, "comfort", src, "analysis", True),
                        envelope=_bool(a, "envelope", src, "analysis", True))
        name = data.get("name", Path(source).stem if source else "scenario")
        return cls(name=str(name), track_path=paths["track"], train_path=paths["train"], ride=ride,
                   window=window, cases=cases, step=step, output_step=output_step, settle=settle,
                   kind=kind, impulses=impulses, irregularity=irregularity, defects=defects,
                   analysis=analysis, source=str(source or ""),
                   front_axle_bogie_pitch=front_axle_bogie_pitch)

    def with_duration(self, duration: float) -> "Scenario":
        """The same scenario with the real run cut to ``duration`` [s] from its start."""
        from dataclasses import replace
        return replace(self, window={**self.window, "duration": float(duration)})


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
    out = dict(seed=seed, ds=_number(data, "ds", src, where, 0.05, positive=True))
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
        dur = time_at(w["s_to"], "s_to") - t0
        if w.get("duration") is not None:   # a --duration override caps the window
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


def _log(progress, msg):
    if progress:
        print(msg, file=sys.stderr, flush=True)


def run_scenario(scenario, out_dir, progress=True) -> dict:
    """Run a scenario: ideal ride, the real system per contact case, the analysis.

    Parameters
    ----------
    scenario : Scenario or path
    out_dir : path
        Output directory (created).
    progress : bool
        Progress lines on stderr.

    Returns
    -------
    dict
        The summary also written to ``out_dir/summary.json``: window, per
        case its result directory, status message, peaks, comfort and
        envelope verdicts, and the list of files written (``files``).

    Files
    -----
    ``<case>/`` RideResult (``RideResult.save``), ``<case>/psd/`` maximum-PSD
    CSVs, ``<case>/comfort.csv``, ``<case>/envelope.csv``;
    ``figures/max_psd_vs_time.png`` and ``figures/max_psd_vs_frequency.png``
    (all cases side by side), ``figures/g_loads_<case>_car<i>.png`` and
    ``figures/g_loads_ideal_car<i>.png``, ``figures/envelope_<case>_car<i>.png``;
    ``ideal_ride.npz``, ``summary.json``.
    """
    from coaster_exudyn.analysis.comfort import comfort_values
    from coaster_exudyn.analysis.envelope import check_acceleration_envelope
    from coaster_exudyn.analysis.psd import vibration_psd
    from coaster_exudyn.ideal.dynamics import simulate_ride
    from coaster_exudyn.plotting import vibration_plots as vp
    from coaster_exudyn.real.simulate import simulate
    from coaster_exudyn.tracks import Track
    from coaster_exudyn.train import Train

    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_file(scenario)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs = out / "figures"
    files = []
    track = Track.from_file(scenario.track_path)
    train = Train.from_file(scenario.train_path)
    ride_kw = dict(scenario.ride)
    if not any(k in ride_kw for k in ("laps", "t_end", "s_end")):
        ride_kw["laps" if track.closed else "s_end"] = 1.0 if track.closed else track.length
    _log(progress, f"{scenario.name}: ideal ride of {train.name} on {track.name}")
    ride = simulate_ride(track, train, **ride_kw)
    np.savez_compressed(out / "ideal_ride.npz", t=ride.t, s_z=ride.s_z, v=ride.v, a=ride.a)
    files.append(out / "ideal_ride.npz")
    t_start, duration = _window_times(scenario, ride)
    deviation, _ = build_deviation(scenario, track)
    summary = dict(scenario=scenario.name, source=scenario.source, track=str(scenario.track_path),
                   train=str(scenario.train_path), kind=scenario.kind, t_start=t_start,
                   duration=duration, ideal_ride_message=ride.message, cases={})
    results, psds = {}, {}
    an = scenario.analysis
    for case in scenario.cases:
        _log(progress, f"{scenario.name}: real system, {case} contact, t = {t_start:.2f} s "
                       f"+ {duration:.2f} s")
        case_dir = out / case
        info = dict(directory=str(case_dir), partial=False, message="")
        try:
            res = simulate(track, train, ride=ride, t_start=t_start, duration=duration,
                           tangential=(case == "tangential"), step=scenario.step,
                           output_step=scenario.output_step, out_dir=case_dir, progress=progress,
                           settle=scenario.settle, deviation=deviation, impulses=scenario.impulses,
                           options=RealOptions(front_axle_bogie_pitch=scenario.front_axle_bogie_pitch))
        except SimulationError as exc:
            res = exc.partial_result
            info.update(partial=True, message=str(exc))
            _log(progress, f"  {case}: {exc}")
            if res is None or len(res.t) < 8:
                summary["cases"][case] = info
                continue
        results[case] = res
        info["wall_time_s"] = res.metadata.get("wall_time_s")
        info["real_time_factor"] = res.metadata.get("real_time_factor")
        acc = np.asarray(res.car_acc)
        info["g_min"] = acc.min(axis=(0, 1)).tolist()
        info["g_max"] = acc.max(axis=(0, 1)).tolist()
        try:
            psd = vibration_psd(res.t, acc, cutoff_hz=an["cutoff_hz"], order=an["order"],
                                window_s=min(an["window_s"], float(res.t[-1] - res.t[0])),
                                overlap=an["overlap"])
            psds[case] = psd
            files += psd.to_csv(case_dir / "psd")
            info["max_psd_g2_per_hz"] = psd.max_psd_vs_frequency.max(axis=(0, 2)).tolist()
        except InputError as exc:
            info["psd_error"] = str(exc)
        if an["comfort"]:
            try:
                cv = comfort_values(res.t, acc)
                files.append(cv.to_csv(case_dir / "comfort.csv"))
                info["comfort_total_rms_m_s2"] = cv.total_rms.tolist()
            except InputError as exc:
                info["comfort_error"] = str(exc)
        if an["envelope"]:
            try:
                chk = check_acceleration_envelope(res.t, acc)
                files.append(chk.to_csv(case_dir / "envelope.csv"))
                info["envelope_passed"] = bool(chk.passed)
                if "envelope" in an["figures"]:
                    for car in range(1, res.n_cars + 1):
                        files.append(vp.plot_acceleration_envelope(
                            chk, car, figs / f"envelope_{case}_car{car}.png"))
            except InputError as exc:
                info["envelope_error"] = str(exc)
        if "g_loads" in an["figures"]:
            for car in range(res.n_cars):
                files.append(vp.plot_g_loads(res.t + t_start, acc, car,
                                             figs / f"g_loads_{case}_car{car + 1}.png",
                                             title=f"car {car + 1}: chassis g-loads, {case} contact"))
        if "spectrograms" in an["figures"] and case in psds:
            files += psds[case].plot_spectrograms(figs / f"spectrograms_{case}")
        summary["cases"][case] = info
    if results and "g_loads" in an["figures"]:
        res = next(iter(results.values()))
        ideal = np.asarray(res.car_acc_ideal)
        if np.all(np.isfinite(ideal)):
            for car in range(res.n_cars):
                files.append(vp.plot_g_loads(res.t + t_start, ideal, car,
                                             figs / f"g_loads_ideal_car{car + 1}.png",
                                             title=f"car {car + 1}: ideal (rigid-train) g-loads"))
    if psds and "max_psd_vs_time" in an["figures"]:
        files.append(vp.plot_max_psd_vs_time(psds, figs / "max_psd_vs_time.png"))
    if psds and "max_psd_vs_frequency" in an["figures"]:
        files.append(vp.plot_max_psd_vs_frequency(psds, figs / "max_psd_vs_frequency.png"))
    summary["files"] = sorted(str(Path(f)) for f in files)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    summary["files"].append(str(out / "summary.json"))
    return summary

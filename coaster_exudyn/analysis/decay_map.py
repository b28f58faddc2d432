"""Perturbation-decay map analysis: the decay of each pulse response and the
creep power into the relative motion (the paper's hard excitation, sec. 2.3 b).

The runs themselves (:mod:`coaster_exudyn.app.decay_map`) give per station,
contact case and pulse direction a perturbed run and its baseline (the same
window without the pulse). Here the baseline is subtracted, so the forced
ride response (curves, rail geometry, start procedure) cancels and what
remains is the train's free response to the pulse about its actual ride.
Its decay is fitted per car by :func:`coaster_exudyn.analysis.decay.fit_decay`:
envelope rate sigma [1/s] (positive = the response grows), dominant
frequency [Hz] and equivalent damping ratio zeta.

A run is a dict of arrays (see :func:`coaster_exudyn.app.decay_runs.load_run`):
``t`` (nt,) [s], ``car_acc`` (nt, n_cars, 3) [g], ``creep`` (nt, n_wheels, 4):
F_x, F_y [N] and the slip velocities V s_x, V s_y [m/s], ``wheel_s``
(nt, n_wheels) [m], ``wheel_car`` (n_wheels,), ``t_pulse`` [s], ``partial``,
``message``.

Directions and signals
----------------------
``lateral``: the response is the car's lateral felt acceleration difference
(car_acc[..., 1]); ``vertical``: car_acc[..., 2]; ``yaw``: again the lateral
acceleration (the recorder holds no car angular rates; a yaw motion of a
car about a point off its centre of mass moves the centre of mass
laterally, so the yaw modes are in that signal, mixed with the lateral ones).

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

"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import jsonfile
from .decay import fit_decay
from ..errors import InputError
from ..tracks.track import element_index

DIRECTIONS = ("lateral", "vertical", "yaw")
"""Pulse directions: a force along the body's y or z axis, a torque about z."""

CASES = ("normal", "tangential")
"""Contact cases: creep forces off / on."""

RESPONSE_AXIS = {"lateral": 1, "vertical": 2, "yaw": 1}
"""car_acc column of each direction's response (module docstring)."""

CREEP_LOWERS_ZETA = 0.1
"""Relative drop of zeta (tangential against normal, same station, car and
direction) above which creep is said to lower the damping [-]. A threshold,
not a significance test: on the demo track (s = 150-300 m) the vertical
car-mode zeta of one car varies by 10-40 % between stations 30 m apart, so
a single flagged station is a hint and a run of flagged stations a finding."""


def element_at(track, s) -> np.ndarray:
    """Name of the track element at each station (``""`` where none is known;
    :meth:`Track.element_names`)."""
    return track.element_names(s)


def _resampled(run: dict, t) -> dict:
    """A run's time series linearly interpolated onto the times ``t`` [s]
    (cut, not interpolated, when its samples are those times: ``np.interp``
    returns a sample itself at its own time, so the result is the same)."""
    rt = np.asarray(run["t"])
    if len(rt) >= len(t) and np.array_equal(rt[:len(t)], t):
        n = len(t)
        return {**run, "t": t, "car_acc": run["car_acc"][:n], "creep": run["creep"][:n],
                "wheel_s": run["wheel_s"][:n]}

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
    """A decay map: the fits of every run, per region the creep energy, the flags.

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
    config : coaster_exudyn.app.decay_map.DecayMapConfig
        What was run (its ``directions``, ``cases``, ``stations``, pulse and fit settings).
    metadata : dict
    """

    rows: list
    regions: list
    flagged: list
    failures: list
    stability: dict | None
    config: object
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
        path.write_text(jsonfile.dumps({**self.metadata, "failures": list(self.failures)}))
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
        if not self.rows:
            return ["no decay fitted: every run or fit failed (listed below)"]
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


def run_label(task) -> str:
    """``s = 150.0 m, normal, lateral`` (``baseline`` for the run without pulse)."""
    return f"s = {task.station:.1f} m, {task.case}, {task.direction or 'baseline'}"


@dataclass(frozen=True)
class PulseFit:
    """What one pulse run gives the map (:func:`fit_pulse`): its rows (one
    per car), the failed fits, and the creep energy per element it passed
    [J], ``((element, energy), ...)`` in the order they are summed."""

    rows: tuple
    failures: tuple
    region_energy: tuple


def fit_pulse(config, track, task, res, base) -> PulseFit:
    """Fit the decay of one perturbed run against its baseline (both done,
    not partial): the per-car rows and the creep energy per element."""
    ext = getattr(track, "element_extents", None) or {}
    labels = list(ext) + [""]            # element_index's -1 (no element): ""
    # the recorder's samples follow the solver's steps (a step reduced after
    # a Newton failure moves them off the grid): both runs onto one grid
    t_end = min(float(res["t"][-1]), float(base["t"][-1]))
    t = np.arange(0.0, t_end + 1e-9, config.run_output_step)
    res, b = _resampled(res, t), _resampled(base, t)
    da = res["car_acc"] - b["car_acc"]
    n = len(t)
    t_fit = res["t_pulse"] + config.pulse_duration + config.fit_delay
    window = min(config.post - config.pulse_duration - config.fit_delay, float(t[-1]) - t_fit)
    p_rel = relative_creep_power(res, b)                       # (n, n_wheels)
    after = t >= res["t_pulse"]
    dt = config.run_output_step
    e_wheel = np.sum(p_rel[after], axis=0) * dt                # rectangle rule [J]
    element = element_at(track, task.station)[0]
    rows, failures = [], []
    for c in range(da.shape[1]):
        try:
            fit = fit_decay(t, da[:, c, RESPONSE_AXIS[task.direction]], t_from=t_fit,
                            window=window, f_min=config.f_min, f_max=config.f_max,
                            where="fit")
        except InputError as exc:   # e.g. a run cut short: one failed fit, not all
            failures.append(f"{run_label(task)}, car {c + 1}: fit: {exc}")
            continue
        rows.append({"s": task.station, "element": element, "direction": task.direction,
                     "car": c + 1, "case": task.case, "sigma": fit.sigma,
                     "frequency": fit.frequency, "zeta": fit.zeta, "growing": fit.growing,
                     "energy_fraction": fit.energy_fraction, "rms": fit.rms,
                     "creep_energy": float(np.sum(e_wheel[res["wheel_car"] == c + 1]))})
    # per region: each wheel's samples on the element it is on (by index,
    # the elements in the order of their names: 0.25 s less than by name)
    idx = element_index(res["wheel_s"][:n][after].ravel(), ext,
                        track.length if track.closed else None)
    e = (p_rel[after] * dt).ravel()
    energy = tuple((labels[k], float(np.sum(e[idx == k])))
                   for k in sorted(np.unique(idx).tolist(), key=lambda k: labels[k]))
    return PulseFit(tuple(rows), tuple(failures), energy)


def analyse(config, track, tasks, results, stability=None, metadata=None,
            fitted=None) -> DecayMap:
    """Fit the decay of every perturbed run against its baseline.

    Parameters
    ----------
    config : DecayMapConfig
        ``run_output_step`` (the grid every run is resampled onto),
        ``pulse_duration``, ``fit_delay``, ``post`` [s],
        ``f_min``, ``f_max`` [Hz] are used.
    track : Track
        Names the element at each station and wheel position.
    tasks : list
        Each with ``station`` [m], ``case`` and ``direction`` (None: the baseline).
    results : list of dict
        The runs (module docstring), in the order of ``tasks``.
    stability, metadata : dict, optional
        Kept in the result.
    fitted : dict, optional
        ``{task index: PulseFit}`` fitted already (:func:`fit_pulse` of the
        same runs, e.g. while the map's other runs ran); the rest are fitted here.
    """
    fitted = fitted or {}
    failures = [f"{run_label(t)}: {r['message']}" for t, r in zip(tasks, results) if r["partial"]]
    base = {(t.station, t.case): r for t, r in zip(tasks, results) if t.direction is None}
    rows = []
    ext = getattr(track, "element_extents", None) or {}
    region_e = {}
    for i, (task, res) in enumerate(zip(tasks, results)):
        if task.direction is None:
            continue
        b = base[(task.station, task.case)]
        if res["partial"] or b["partial"]:
            continue
        part = fitted.get(i) or fit_pulse(config, track, task, res, b)
        rows.extend(dict(r) for r in part.rows)
        failures.extend(part.failures)
        for name, energy in part.region_energy:
            key = (name, task.direction, task.case)
            region_e[key] = region_e.get(key, 0.0) + energy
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


def stability_from_csv(path, cases) -> dict:
    """The frozen-configuration map of a ``scripts/stability_map.py`` CSV:
    ``s`` [m] and per case ``{case}_least_zeta``, ``{case}_freq_hz``."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    out = {"s": np.atleast_1d(data["s_m"])}
    for case in cases:
        for key in (f"{case}_least_zeta", f"{case}_freq_hz"):
            if key in data.dtype.names:
                out[key] = np.atleast_1d(data[key])
    return out



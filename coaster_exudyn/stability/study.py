"""Stability studies: a speed sweep per case over a grid of train parameters.

The stability case kind of the study files (``coaster-exudyn study``, the
executor :func:`coaster_exudyn.app.execution.execute`: in this process, on
a local process pool or on Dask, resumable, Ctrl-C). A study file with a
``[stability]`` table instead of a ``scenario``; every case is one speed
sweep (:func:`.sweep.speed_sweep` or :func:`.sweep.impulse_sweep`) of the
train with the case's overrides, and the study draws the stability chart:
the critical speed, or the least damped mode's sigma and zeta at the top
speed where no mode crosses, against each varied parameter. Layout (paths
relative to the study file)::

    name = "stability_mu0"

    [stability]
    track = "../../tracks/straight.toml"    # an open straight
    train = "../../models/default.toml"
    speeds = "6:60:6"        # first:last:step [m/s] or a list [6.0, 12.0]
    measure = "eigen"        # "eigen": linearized steady ride; "impulse": decay fits
    creep = true             # the Polach creep forces (false: normal contact only)
    f_min = 2.0              # band of the tracked modes [Hz]
    f_max = 60.0
    duration = 2.0           # stationary ride the section must hold [s]
    bisect = true            # bisect a crossing (false: interpolate)
    n_families = 12          # least damped modes followed (eigen measure)

    [set]                    # optional, as a scenario study's
    "train.wheel_types.*.kS" = 0.1

    [axes]                   # a grid, or [[cases]] (a list)
    "train.wheel_types.*.mu0" = [0.3, 0.45, 0.6, 0.8, 1.0, 1.2]

A key is ``train.<dotted key of the train file>`` (``*`` for every entry of
a table, as the scenario studies) or ``stability.<key>`` (a key of the
``[stability]`` table, e.g. ``stability.creep``). Every case is built and
checked (train file, speeds against the section) before the first sweep: a
bad key or value is an :class:`InputError` naming the study file, the axis
or ``set`` key, the case and the allowed range.

Each case writes ``DIR/cases/<key>/``: ``stability_sweep.csv`` (sigma,
frequency and zeta of every mode family at every speed),
``critical_speeds.csv`` and ``case.json`` (the chart row as its metrics).
The study writes ``DIR/results.csv`` and ``results.nc`` (one row per case:
the parameters, ``critical_speed_m_s`` (nan: none in the sweep), the least
damped mode's ``least_sigma_1_s``, ``least_frequency_hz`` and
``least_zeta`` at ``top_speed_m_s``), ``failed.txt`` and per varied
parameter ``stability_chart_<n>.csv`` and ``plots/stability_chart_<n>.png``
(in a grid of several axes: that axis with the others at their first value).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .. import __version__, schema
from ..app.records import file_digest
from ..app.study import STOP_FILE, GridCases, read_grid
from ..errors import InputError, read_toml

_TOP = {"name", "description", "stability", "set", "axes", "cases"}
_KEYS = ("track", "train", "speeds", "measure", "creep", "f_min", "f_max", "duration", "bisect",
         "n_families")
MEASURES = ("eigen", "impulse")
"""``eigen``: the linearized steady ride (measure 1, one linearization per
speed); ``impulse``: the time-domain decay of impulses (measure 2, two runs
of the real system per speed)."""
_FREQUENCY = schema.Range(0.0, 500.0, unit="Hz")
_DURATION = schema.Range(0.1, 60.0, unit="s")
_PREFIXES = ("train.", "stability.")


@dataclass(frozen=True)
class SweepSettings:
    """The ``[stability]`` table of a stability study (module doc).

    ``track`` and ``train`` are absolute paths; ``speeds`` [m/s] a tuple.
    """

    track: str
    train: str
    speeds: tuple
    measure: str = "eigen"
    creep: bool = True
    f_min: float = 2.0
    f_max: float = 60.0
    duration: float = 2.0
    bisect: bool = True
    n_families: int = 12


def read_settings(table, source, base, where="stability") -> SweepSettings:
    """Validate a ``[stability]`` table; paths relative to ``base``."""
    from .sweep import parse_speeds
    r = schema.Reader(table, where, source, keys=_KEYS)

    def path(key):
        p = Path(r.string(key))
        p = p if p.is_absolute() else Path(base) / p
        if not p.is_file():
            raise r.error(f"file not found: {p}", key)
        return str(p.resolve())

    track, train = path("track"), path("train")
    raw = r.raw("speeds")
    if isinstance(raw, str):
        try:
            speeds = parse_speeds(raw, where=r.path("speeds"))
        except InputError as exc:
            raise r.error(exc.detail, "speeds") from None
    elif isinstance(raw, list) and raw and all(schema.is_numeric([x]) for x in raw):
        speeds = [float(x) for x in raw]
    else:
        raise r.error(f"expected first:last:step or a list of speeds [m/s], got {raw!r}", "speeds")
    out = SweepSettings(
        track=track, train=train, speeds=tuple(float(x) for x in speeds),
        measure=r.string("measure", MEASURES, default="eigen"),
        creep=r.boolean("creep", default=True),
        f_min=r.number("f_min", _FREQUENCY, default=2.0),
        f_max=r.number("f_max", _FREQUENCY, default=60.0),
        duration=r.number("duration", _DURATION, default=2.0),
        bisect=r.boolean("bisect", default=True),
        n_families=r.integer("n_families", 1, 200, default=12))
    r.done()
    if not out.f_min < out.f_max:
        raise r.error(f"f_min {out.f_min:g} Hz must be below f_max {out.f_max:g} Hz", "f_min")
    return out


def split_case(params: dict, source, where_of=lambda k: k):
    """(stability overrides, train overrides) of a case's dotted keys."""
    stab, train = {}, {}
    for k, v in params.items():
        if k.startswith("train."):
            train[k[len("train."):]] = v
        elif k.startswith("stability.") and k[len("stability."):] in _KEYS:
            stab[k[len("stability."):]] = v
        else:
            raise InputError(f"unknown parameter key {k!r}: a stability study varies "
                             f"train.<key of the train file> or stability.<one of {list(_KEYS)}>",
                             source=source, where=where_of(k))
    return stab, train


@dataclass(frozen=True)
class StabilityCaseSpec:
    """What a worker needs to run one case (picklable): the settings with the
    case's ``stability.*`` overrides applied, the train overrides."""

    index: int
    key: str
    settings: SweepSettings
    train_overrides: dict
    parameters: dict
    axes: dict
    directory: str
    stop_file: str = ""
    figures: tuple = ()


def case_key(settings: SweepSettings, params: dict) -> str:
    """Hash of what determines a case's result: the track and train files'
    contents, the settings, the parameters and the package version."""
    blob = json.dumps(dict(track=file_digest(settings.track), train=file_digest(settings.train),
                           settings={k: v for k, v in asdict(settings).items()
                                     if k not in ("track", "train")},
                           parameters=params, version=__version__), sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def build_case(settings: SweepSettings, params: dict, source):
    """(settings, track, train, train overrides) of one case, validated:
    the train file with the overrides, the speeds against the section."""
    from ..app.inputs import load_track, load_train
    from .steady import CHECK_DURATION
    from .sweep import check_speeds
    stab, train_over = split_case(params, source)
    if stab:
        table = {k: v for k, v in asdict(settings).items()}
        table.update(stab)
        table["speeds"] = list(table["speeds"])
        settings = read_settings(table, source, Path(source).parent)
    track = load_track(settings.track)
    train = load_train(settings.train, train_over)
    duration = max(settings.duration, CHECK_DURATION) if settings.measure == "impulse" \
        else settings.duration
    check_speeds(settings.speeds, track, train, duration=duration, where="stability.speeds")
    return settings, track, train, train_over


@dataclass(frozen=True)
class StabilityStudy(GridCases):
    """A stability study file (module doc).

    Attributes
    ----------
    name, source : str
    settings : SweepSettings
    fixed : dict
    axes : tuple of (key, values)
    case_list : tuple of dict
    """

    name: str
    source: str
    settings: SweepSettings
    fixed: dict = field(default_factory=dict)
    axes: tuple = ()
    case_list: tuple = ()

    @classmethod
    def from_file(cls, path) -> "StabilityStudy":
        path = Path(path)
        data = read_toml(path, "study file")
        schema.check_keys(data, _TOP, path)
        if "stability" not in data:
            raise InputError("missing: a stability study needs a [stability] table", source=path,
                             where="stability")
        settings = read_settings(data["stability"], path, path.parent)
        fixed, axes, case_list = read_grid(data, path)
        return cls(name=str(data.get("name", path.stem)), source=str(path), settings=settings,
                   fixed=fixed, axes=axes, case_list=case_list)

    def _where(self, i, key):
        if key in self.fixed:
            return f"set.{key}"
        return f"axes.{key}" if self.axes else f"cases[{i}].{key}"

    def resolve(self, out_dir) -> list:
        """Build and check every case; a StabilityCaseSpec per case.

        Raises
        ------
        InputError
            Naming the study file, the key (``axes.<key>``, ``set.<key>``,
            ``cases[i].<key>`` or ``stability.speeds``), the case and the
            reader's message with the allowed range.
        """
        out = Path(out_dir)
        specs = []
        for i, axes in enumerate(self.case_axes()):
            params = {**self.fixed, **axes}
            split_case(params, self.source, lambda k, i=i: self._where(i, k))
            try:
                settings, _, _, train_over = build_case(self.settings, params, self.source)
            except InputError as exc:
                raise self._error(exc, i, params) from None
            key = case_key(settings, params)
            specs.append(StabilityCaseSpec(index=i, key=key, settings=settings,
                                           train_overrides=train_over, parameters=params,
                                           axes=axes, directory=str(out / "cases" / key),
                                           stop_file=str(out / STOP_FILE)))
        return specs

    def _error(self, exc, i, params):
        """The error of case ``i`` naming the one key whose value alone is
        bad, or the ``[stability]`` key when the base settings are."""
        try:
            build_case(self.settings, {}, self.source)
        except InputError as base:
            inner = ": ".join(p for p in (base.source, base.where)
                              if p and p != self.source and not p.startswith("stability"))
            return InputError(f"every case: {inner + ': ' if inner else ''}{base.detail}",
                              source=self.source,
                              where=base.where if (base.where or "").startswith("stability")
                              else "stability")
        where, shown = None, params
        for k, v in params.items():
            try:
                build_case(self.settings, {k: v}, self.source)
            except InputError:
                where, shown = self._where(i, k), {k: v}
                break
        desc = ", ".join(f"{k} = {v!r}" for k, v in shown.items()) or "no parameters"
        inner = ": ".join(p for p in (exc.source, exc.where) if p and p != self.source)
        return InputError(f"case {i} ({desc}): {inner + ': ' if inner else ''}{exc.detail}",
                          source=self.source, where=where or ("axes" if self.axes else f"cases[{i}]"))


def is_stability_study(path) -> bool:
    """Whether the study file ``path`` has a ``[stability]`` table (a file
    that cannot be read is left to the scenario study's reader to report)."""
    try:
        return "stability" in read_toml(Path(path), "study file")
    except (InputError, OSError):
        return False


# -- running the cases (workers) -------------------------------------------------

class _Stopped(Exception):
    """A stop was requested between two speeds of a sweep."""


CONTACT = {True: "tangential", False: "normal"}
"""The study table's ``contact`` column of a sweep with and without creep."""


def sweep_case(track, train, settings: SweepSettings, progress=None):
    """The SweepResult of one case's settings (``progress(message)`` per speed)."""
    from ..real.builder import RealOptions
    from .sweep import impulse_sweep, speed_sweep
    options = RealOptions(tangential=settings.creep)
    if settings.measure == "impulse":
        return impulse_sweep(track, train, settings.speeds, options=options, f_min=settings.f_min,
                             f_max=settings.f_max, bisect=settings.bisect, progress=progress)
    return speed_sweep(track, train, settings.speeds, options=options, f_min=settings.f_min,
                       f_max=settings.f_max, n_families=settings.n_families,
                       duration=settings.duration, bisect=settings.bisect, progress=progress)


def chart_metrics(sweep) -> dict:
    """The chart row of a sweep as the case's metrics (study table columns)."""
    from .chart import chart_row
    return dict(chart_row(None, sweep).metrics(), n_crossings=len(sweep.critical))


def run_stability_case(spec: StabilityCaseSpec, stop=None) -> dict:
    """Run one case's sweep and record it (``case.json``, the sweep CSVs).

    Returns the record: index, key, parameters, status (``done``,
    ``failed``, ``interrupted``), error, ``cases`` (the one contact case
    with the chart metrics), wall time [s]. A stop is seen between two
    speeds (a linearization of the default train takes 0.04-0.6 s).
    """
    from ..app.control import StopRequest
    from ..app.records import DONE, INTERRUPTED, write_json
    wall0 = time.perf_counter()
    stop = stop or StopRequest(spec.stop_file or None)
    d = Path(spec.directory)
    d.mkdir(parents=True, exist_ok=True)
    record = dict(index=spec.index, key=spec.key, parameters=spec.parameters, axes=spec.axes,
                  version=__version__, kind="stability", measure=spec.settings.measure,
                  status="running", error="", cases={}, pid=os.getpid(), started_unix=time.time())
    write_json(d / "case.json", record)

    def progress(_message):
        if stop.requested:
            raise _Stopped()

    try:
        if stop.requested:
            raise _Stopped()
        from ..app.inputs import load_track, load_train
        track = load_track(spec.settings.track)
        train = load_train(spec.settings.train, spec.train_overrides)
        sweep = sweep_case(track, train, spec.settings, progress)
        sweep.to_csv(d / "stability_sweep.csv")
        sweep.critical_csv(d / "critical_speeds.csv")
        metrics = chart_metrics(sweep)
        metrics["sweep_wall_time_s"] = float(sweep.meta.get("wall_time_s", float("nan")))
        record["cases"] = {CONTACT[spec.settings.creep]: dict(status=DONE, message="", errors=[],
                                                               metrics=metrics)}
        record["status"] = DONE
    except _Stopped:
        record.update(status=INTERRUPTED, error="interrupted")
    except Exception as exc:  # a failing case must not stop the study
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}",
                      traceback=traceback.format_exc())
    record["wall_time_s"] = time.perf_counter() - wall0
    record["finished_unix"] = time.time()
    write_json(d / "case.json", record)
    return record


def warm_worker() -> None:
    """What every case imports, loaded once per worker."""
    from ..real import linearize  # noqa: F401
    from . import steady, sweep  # noqa: F401


# -- the study: run, table, charts ----------------------------------------------------

def chart_groups(study, specs):
    """Per varied parameter, the specs of its chart in order of the value:
    in a grid the specs with every other axis at its first value, in a list
    the cases that set the parameter."""
    groups = {}
    first = {k: v[0] for k, v in study.axes}
    for p in study.parameter_names:
        if study.axes:
            sel = [s for s in specs if all(s.axes[k] == first[k] for k in first if k != p)]
        else:
            sel = [s for s in specs if p in s.axes]
        try:
            sel = sorted(sel, key=lambda s: float(s.axes[p]))
        except (TypeError, ValueError):
            pass
        if sel:
            groups[p] = sel
    return groups


def write_charts(study, specs, result, out, plots=True) -> list:
    """``stability_chart_<n>.csv`` (and ``plots/stability_chart_<n>.png``)
    per varied parameter from the cases done; the paths written."""
    from ..app.study import parameter_unit
    from .chart import ChartRow, chart_csv
    rows_of = {r["case"]: r for r in result.rows if r["status"] == "done"}
    files = []
    for n, (p, sel) in enumerate(chart_groups(study, specs).items()):
        rows = []
        for s in sel:
            r = rows_of.get(s.index)
            if r is None:
                continue
            rows.append(ChartRow.from_metrics(s.axes[p], r))
        if not rows:
            continue
        files.append(chart_csv(rows, p, out / f"stability_chart_{n}.csv"))
        if plots and len(rows) > 1:
            from ..plotting.stability_plots import plot_parameter_chart
            s = study.settings
            title = (f"{Path(s.train).stem} on {Path(s.track).stem}, creep "
                     f"{'on' if s.creep else 'off'}, {s.measure} measure: {p}")
            unit = parameter_unit(p).strip("[]")
            files.append(plot_parameter_chart(rows, p, out / "plots" / f"stability_chart_{n}.png",
                                              unit=unit if unit != "-" else "", title=title))
    return files


def collect(study, specs, out_dir):
    """The study table of the cases' records (results.csv, results.nc,
    failed.txt): :func:`coaster_exudyn.app.results.collect`, a row per case
    (its one contact case)."""
    from ..app.results import collect as collect_study
    return collect_study(study, specs, out_dir, contact_of=lambda spec: CONTACT[spec.settings.creep])


def run_stability_study(study, out_dir, *, workers=None, dask=None, scheduler=None, quiet=False,
                        plots=True):
    """Run every case not done yet; (StudyResult, chart files, exit code).

    ``workers``, ``dask``, ``scheduler``, ``quiet`` as
    :func:`coaster_exudyn.app.execution.run_study`. Exit code: 0 all cases
    done, 1 some failed, 130 interrupted (run again to resume).
    """
    from ..app.execution import execute
    from ..errors import EXIT_INTERRUPTED
    from ..app.records import write_json
    if not isinstance(study, StabilityStudy):
        study = StabilityStudy.from_file(study)
    out = Path(out_dir)
    specs = study.resolve(out)              # every case checked before any sweep
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "study.json", dict(name=study.name, source=study.source, kind="stability",
                                        settings=asdict(study.settings),
                                        parameters=study.parameter_names,
                                        cases=[dict(index=s.index, key=s.key, axes=s.axes)
                                               for s in specs]))
    interrupted, _ = execute(specs, run_stability_case, out, workers=workers, dask=dask,
                             scheduler=scheduler, quiet=quiet, name=f"stability study {study.name}",
                             warm=(warm_worker, ()))
    result = collect(study, specs, out)
    stopped = interrupted or result.interrupted
    # a Ctrl-C writes the charts' tables, not their figures (run again to resume)
    files = write_charts(study, specs, result, out, plots=plots and not stopped)
    if stopped:
        return result, files, EXIT_INTERRUPTED
    return result, files, 0 if not result.failed else 1


def summary_lines(result) -> list:
    """One line per case: its parameters and its chart row (:meth:`ChartRow.summary`)."""
    from .chart import ChartRow
    lines = []
    for r in result.rows:
        desc = ", ".join(f"{p} = {r.get(p)!r}" for p in result.parameters if r.get(p) is not None)
        if r["status"] != "done":
            lines.append(f"case {r['case']} ({desc}): {r['status']}: {r['error']}")
            continue
        lines.append(f"case {r['case']} ({desc}): {ChartRow.from_metrics(None, r).summary()}")
    return lines

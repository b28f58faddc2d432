"""Study files: a base scenario run over parameter axes.

File layout (paths relative to the study file)::

    name = "creep_sensitivity"
    scenario = "../scenarios/creep_section.toml"   # the base scenario

    [set]        # optional: overrides applied to every case
    "window.duration" = 2.0

    [axes]       # a grid: every combination, the first axis slowest
    "train.wheel_types.*.mu0" = [0.3, 0.6]
    "ride.v_start" = [1.0, 2.0]

    # ... or a list of cases instead of [axes]:
    [[cases]]
    "train.wheel_types.*.kA" = 0.3
    "train.wheel_types.*.kS" = 0.1

Each key is dotted: ``train.<key>`` a key of the scenario's train model
file, ``track.<key>`` of its track file (TOML element builds), anything else
a key of the scenario file (``ride.v_start``, ``window.s_from``,
``excitation.irregularity.seed``). A ``*`` component applies to every entry
of a table, an integer one indexes a list (``track.elements.3.radius``).
Keys may be quoted (as above) or written as nested tables. A
``window.duration`` of the study replaces the base scenario's
``window.s_to`` and a ``window.s_to`` its ``window.duration``
(:data:`REPLACES`), so a study can cut an s-window to a time.

Every case is built through the normal readers (scenario, train, track)
before the first run: a bad key or value is an :class:`InputError` naming
the study file, the axis (or the ``set.<key>``), the case and what the
reader allows.

A study file with a ``[stability]`` table instead of a ``scenario`` is the
stability case kind: each case a speed sweep of the train's stability
(:mod:`coaster_exudyn.stability.study`, which shares :func:`read_grid` and
:class:`GridCases` with this module and runs on the same executor).
"""
from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__, schema
from .inputs import POSITION_KEYS, split_parameters
from .records import file_digest
from ..errors import InputError, read_toml

_TOP = {"name", "description", "scenario", "set", "axes", "cases"}


def _flatten(table, prefix=""):
    """Nested TOML tables -> {dotted key: leaf}; position tables stay leaves."""
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v and not set(v) <= POSITION_KEYS:
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


#: A study key that replaces the base scenario's exclusive alternative: the
#: window's end is ``s_to`` or ``duration``, whichever the study gives.
REPLACES = {"window.duration": "window.s_to", "window.s_to": "window.duration"}


def build_scenario(scenario_path, params: dict):
    """The Scenario of one case: the scenario file with ``params`` applied
    (validated by :meth:`coaster_exudyn.app.scenario_file.Scenario.from_dict`).
    A key of :data:`REPLACES` removes its alternative from the file (unless
    ``params`` gives both)."""
    from .inputs import with_overrides
    from .scenario_file import Scenario
    path = Path(scenario_path)
    scen, train, track = split_parameters(params)
    data = read_toml(path, "scenario file")
    for key, other in REPLACES.items():
        table, name = other.split(".")
        if key in scen and other not in scen and isinstance(data.get(table), dict):
            data[table].pop(name, None)
    data = with_overrides(data, scen, source=path)
    return Scenario.from_dict(data, source=path, base=path.parent, train_overrides=train,
                              track_overrides=track)


def scenario_of(result):
    """The Scenario a saved result (a ScenarioResult) was run from (a study
    case's overrides applied), or None when its file is gone."""
    from .scenario_file import Scenario
    source = result.source
    if not source or not Path(source).is_file():
        return None
    params = result.parameters or {}
    return build_scenario(source, params) if params else Scenario.from_file(source)


#: Scenario keys that are stations (a number [m] or an element reference).
_STATIONS = {"ride.s_start", "window.s_from", "window.s_to"}


def parameter_unit(key: str) -> str:
    """The unit of a study's dotted key as its Range states it (``"[m/s]"``
    for ``ride.v_start``, ``"[-]"`` for ``train.wheel_types.*.mu0``); ""
    where the package has no Range table for the key."""
    import re
    parts = key.split(".")
    unit = ""
    if parts[0] == "train":
        from ..contact import normal, polach, rolling_resistance
        from ..train import WHEEL_RANGES
        if len(parts) == 4 and parts[1] == "wheel_types":
            for table in (WHEEL_RANGES, normal.RANGES, rolling_resistance.RANGES, polach.RANGES):
                if parts[3] in table:
                    unit = table[parts[3]].unit
        elif len(parts) >= 3 and parts[1] == "car":     # car.com.0: the entry's unit
            from ..train.reader import CAR_RANGES
            unit = CAR_RANGES[parts[2]].unit if parts[2] in CAR_RANGES else ""
    elif parts[0] == "track":
        from ..tracks.elements import _UNITS
        if len(parts) == 4 and parts[1] == "elements":
            unit = _UNITS.get(parts[3], "")
    else:
        from .scenario_file import RANGES
        unit = "[m]" if key in _STATIONS else RANGES[key].unit if key in RANGES else ""
    m = re.match(r"\[[^\]]*\]", unit)         # "[-] and kS <= kA" -> "[-]"
    return m.group(0) if m else unit


def case_key(scenario, params: dict) -> str:
    """Hash of what determines a case's result: the contents of its scenario,
    train and track files, its parameters and the package version."""
    blob = json.dumps(dict(scenario=file_digest(scenario.source),
                           train=file_digest(scenario.train_path),
                           track=file_digest(scenario.track_path),
                           parameters=params, version=__version__),
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class CaseSpec:
    """What a worker needs to rebuild and run one case (picklable).

    Attributes
    ----------
    index : int
        Case number in the study (0-based).
    key : str
        :func:`case_key`.
    scenario_path : str
    parameters : dict
        Dotted key -> value (the study's ``set`` and the case's axes).
    axes : dict
        The varied parameters only.
    directory : str
        The case's result directory.
    stop_file : str
        Present when the study is asked to stop.
    figures : tuple of str
        The case's ``analysis.figures`` (a forking pool loads matplotlib
        before the fork only if a case draws).
    """

    index: int
    key: str
    scenario_path: str
    parameters: dict
    axes: dict
    directory: str
    stop_file: str = ""
    figures: tuple = ()


def read_grid(data: dict, path):
    """The ``[set]``, ``[axes]`` or ``[[cases]]`` of a study file (a scenario
    study or a stability study, :mod:`coaster_exudyn.stability.study`):
    (fixed, axes, case_list) as :class:`Study` holds them."""
    if ("axes" in data) == ("cases" in data):
        raise InputError("give either [axes] (a grid) or [[cases]] (a list)", source=path,
                         where="axes")
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise InputError("must be a table of dotted keys", source=path, where="set")
    fixed = _flatten(fixed)
    axes, case_list = (), ()
    if "axes" in data:
        if not isinstance(data["axes"], dict) or not data["axes"]:
            raise InputError("must be a non-empty table of dotted key = [values]",
                             source=path, where="axes")
        flat = _flatten(data["axes"])
        for k, v in flat.items():
            if not isinstance(v, list) or not v:
                raise InputError(f"an axis is a non-empty list of values, got {v!r}",
                                 source=path, where=f"axes.{k}")
            if k in fixed:
                raise InputError("is both an axis and in [set]", source=path, where=f"axes.{k}")
        axes = tuple((k, tuple(v)) for k, v in flat.items())
    else:
        items = data["cases"]
        if not isinstance(items, list) or not items or not all(isinstance(c, dict) for c in items):
            raise InputError("must be a non-empty list of tables ([[cases]])", source=path,
                             where="cases")
        case_list = tuple(_flatten(c) for c in items)
    return fixed, axes, case_list


class GridCases:
    """The cases of a study's grid or list (``axes``, ``case_list``)."""

    def case_axes(self) -> list:
        """The varied parameters of each case (dotted key -> value)."""
        if self.axes:
            keys = [k for k, _ in self.axes]
            return [dict(zip(keys, combo)) for combo in itertools.product(*(v for _, v in self.axes))]
        return [dict(c) for c in self.case_list]

    @property
    def parameter_names(self) -> list:
        """Every varied key, in file order."""
        if self.axes:
            return [k for k, _ in self.axes]
        names = []
        for c in self.case_list:
            names += [k for k in c if k not in names]
        return names


@dataclass(frozen=True)
class Study(GridCases):
    """A validated study file (see the module docstring).

    Attributes
    ----------
    name, source : str
    scenario_path : pathlib.Path
    fixed : dict
        Dotted key -> value for every case.
    axes : tuple of (key, values)
        Grid axes (empty for a list of cases).
    case_list : tuple of dict
        The cases of a list study (empty for a grid).
    """

    name: str
    source: str
    scenario_path: Path
    fixed: dict = field(default_factory=dict)
    axes: tuple = ()
    case_list: tuple = ()

    @classmethod
    def from_file(cls, path) -> "Study":
        """Read a study file (structure only; :meth:`resolve` checks the values)."""
        path = Path(path)
        data = read_toml(path, "study file")
        if "stability" in data:
            raise InputError("a stability study (a [stability] table instead of a scenario): "
                             "run it with `coaster-exudyn study` or "
                             "coaster_exudyn.stability.study.run_stability_study",
                             source=path, where="stability")
        schema.check_keys(data, _TOP, path)
        if not isinstance(data.get("scenario"), str):
            raise InputError("missing or not a path string", source=path, where="scenario")
        sp = Path(data["scenario"])
        sp = sp if sp.is_absolute() else path.parent / sp
        if not sp.is_file():
            raise InputError(f"scenario file not found: {sp}", source=path, where="scenario")
        fixed, axes, case_list = read_grid(data, path)
        return cls(name=str(data.get("name", path.stem)), source=str(path), scenario_path=sp,
                   fixed=fixed, axes=axes, case_list=case_list)

    def resolve(self, out_dir) -> list:
        """Build and validate every case; a CaseSpec per case.

        Raises
        ------
        InputError
            Naming the study file, the axis (``axes.<key>`` or
            ``cases[i].<key>``), the case and the reader's message (which
            states the allowed range).
        """
        out = Path(out_dir)
        specs = []
        for i, axes in enumerate(self.case_axes()):
            params = {**self.fixed, **axes}
            try:
                scenario = build_scenario(self.scenario_path, params)
            except InputError as exc:
                # name the [set] key whose value alone is bad, else the axis
                # whose value alone is bad; else the whole case (values that
                # are only wrong together, e.g. kS > kA)
                self._check_set(i)
                for k, v in axes.items():
                    try:
                        build_scenario(self.scenario_path, {**self.fixed, k: v})
                    except InputError as alone:
                        raise self._error(alone, i, {k: v}, self._axis_where(i, k)) from None
                where = (self._axis_where(i, next(iter(axes))) if len(axes) == 1 else
                         "axes" if self.axes else f"cases[{i}]")
                raise self._error(exc, i, axes, where) from None
            key = case_key(scenario, params)
            specs.append(CaseSpec(index=i, key=key, scenario_path=str(self.scenario_path),
                                  parameters=params, axes=axes,
                                  directory=str(out / "cases" / key),
                                  stop_file=str(out / STOP_FILE),
                                  figures=scenario.analysis["figures"]))
        return specs

    def _check_set(self, i):
        """Raise the error of the ``[set]`` overrides alone, if they have one
        (naming ``set.<key>`` when one key alone is bad)."""
        if not self.fixed:
            return
        try:
            build_scenario(self.scenario_path, self.fixed)
        except InputError as exc:
            for k, v in self.fixed.items():
                try:
                    build_scenario(self.scenario_path, {k: v})
                except InputError as alone:
                    raise self._error(alone, None, {k: v}, f"set.{k}") from None
            raise self._error(exc, None, self.fixed, "set") from None

    def _axis_where(self, i, key):
        return f"axes.{key}" if self.axes else f"cases[{i}].{key}"

    def _error(self, exc, i, shown, where):
        desc = ", ".join(f"{k} = {v!r}" for k, v in shown.items()) or "no parameters"
        inner = ": ".join(p for p in (exc.source, exc.where) if p)
        case = f"every case ({desc})" if i is None else f"case {i} ({desc})"
        return InputError(f"{case}: {inner + ': ' if inner else ''}{exc.detail}",
                          source=self.source, where=where)


STOP_FILE = ".stop"
"""Name of the stop file in a study directory (see :mod:`.control`)."""

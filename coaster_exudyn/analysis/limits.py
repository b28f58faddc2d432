"""The limits table of the acceleration assessment (ASTM F2291 / EN 13814 as
practised): directions with their duration curves, the combined, reversal,
airtime, onset, restraint and head rules' settings, read from TOML
(:func:`default_limits_path`, the shipped table of practised figures) by
:class:`AssessmentLimits.from_file`; see :mod:`coaster_exudyn.analysis.assessment`
for the rules and their sources."""
from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from coaster_exudyn import schema
from coaster_exudyn.errors import InputError, read_toml


DIRECTIONS = ("x_plus", "x_minus", "y_plus", "y_minus", "z_plus", "z_minus")
AXES = "xyz"
MAX_DURATION_S = 90.0
"""[s] the limit curves end here (their last value is held up to it)."""
_SECTIONS = {"assessment", "limits", "combined", "reversal", "airtime_exit", "onset",
             "restraint", "head"}


def default_limits_path() -> Path:
    """Path of the shipped table (practised figures, secondary sources)."""
    return Path(str(resources.files("coaster_exudyn") / "data" / "acceleration_limits.toml"))


# ----------------------------------------------------------------- the table
@dataclass(frozen=True)
class DirectionLimit:
    """Limit curve of one direction: allowed g-load against event duration.

    Attributes
    ----------
    direction : str
        "x_plus", ..., "z_minus".
    durations_s : tuple of float
        Strictly increasing durations of the curve's points [s].
    limits_g : tuple of float
        Allowed g-load at those durations [g], signed like the direction,
        magnitude non-increasing; linear in between, the last value held.
    description, source : str
    """
    direction: str
    durations_s: tuple
    limits_g: tuple
    description: str = ""
    source: str = ""

    @property
    def axis(self) -> int:
        """Seat axis index 0, 1, 2 for x, y, z."""
        return AXES.index(self.direction[0])

    @property
    def sign(self) -> float:
        """+1 for *_plus, -1 for *_minus."""
        return 1.0 if self.direction.endswith("plus") else -1.0

    def allowed(self, duration_s):
        """Allowed g-load [g] (signed) for events of ``duration_s`` [s]."""
        return np.interp(duration_s, self.durations_s, self.limits_g)

    @property
    def short_limit(self) -> float:
        """The limit at the shortest assessed duration (the 0.2 s limit) [g]."""
        return float(self.limits_g[0])


class _Section:
    """Reads one table of the limits file; errors name file and dotted key."""

    def __init__(self, data, where, source, allowed):
        schema.check_keys(data, allowed, source, where)
        self.data, self.where, self.source = data, where, source

    def number(self, key, default, lo, hi, lo_open=True, unit=""):
        return schema.check_number(self.data.get(key, default),
                                   schema.Range(lo, hi, lo_open=lo_open, unit=unit),
                                   self.source, f"{self.where}.{key}")

    def text(self, key):
        value = self.data.get(key, "")
        if not isinstance(value, str):
            raise InputError(f"expected a string, got {value!r}", source=self.source,
                             where=f"{self.where}.{key}")
        return value

    def axes(self, key, default):
        value = self.data.get(key, default)
        if not (isinstance(value, list) and all(v in ("x", "y") for v in value)):
            raise InputError(f"expected a list of 'x' and 'y', got {value!r}",
                             source=self.source, where=f"{self.where}.{key}")
        return tuple(value)


@dataclass(frozen=True)
class RestraintArea:
    """One area of the restraint-class diagram: a polygon in the (x, z) plane [g]."""
    name: str
    polygon: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class AssessmentLimits:
    """The limits table and the rule settings (see the shipped file).

    Build with :meth:`from_file`; every number is validated there.
    """
    directions: tuple
    lowpass_hz: float = 5.0
    lowpass_order: int = 4
    zero_phase: bool = False
    min_sample_rate_hz: float = 150.0
    min_duration_s: float = 0.2
    level_step_g: float = 0.1
    combined_pairs: tuple = (("x", "z"), ("y", "z"))
    reversal_axes: tuple = ("x", "y")
    reversal_window_s: float = 0.2
    reversal_fraction: float = 0.5
    airtime_min_s: float = 0.2
    airtime_to_g: float = 2.0
    airtime_min_rise_s: float = 0.133
    onset_window_s: float = 0.1
    onset_limit_g_per_s: float = 10.0
    onset_advice_g_per_s: float = 5.0
    restraint_lowpass_hz: float = 1.0
    restraint_tolerance_g: float = 0.05
    restraint_areas: tuple = ()
    head_limit_g: float | None = None
    sources: dict = field(default_factory=dict)
    source: str = ""

    def direction(self, name: str) -> DirectionLimit:
        """The curve of one direction; KeyError names the ones in the table."""
        for d in self.directions:
            if d.direction == name:
                return d
        raise KeyError(f"no direction {name!r} in {self.source}; "
                       f"have {[d.direction for d in self.directions]}")

    @classmethod
    def from_file(cls, path=None) -> "AssessmentLimits":
        """Read and validate a limits table (default: the shipped one).

        Raises
        ------
        InputError
            Unknown or missing key, value out of range, durations not
            increasing, limit magnitudes increasing with duration; the
            message names the file and the dotted key.
        """
        path = default_limits_path() if path is None else Path(path)
        return cls.from_dict(read_toml(path, "limits table"), source=path)

    @classmethod
    def from_dict(cls, data: dict, source=None) -> "AssessmentLimits":
        """Validate a parsed table (same layout as the TOML file)."""
        src = "" if source is None else str(source)
        schema.check_keys(data, _SECTIONS, src)
        a = _Section(data.get("assessment", {}), "assessment", src,
                     {"lowpass_hz", "lowpass_order", "zero_phase", "min_sample_rate_hz",
                      "min_duration_s", "level_step_g"})
        ar = schema.Reader(a.data, "assessment", src)
        order = ar.integer("lowpass_order", 1, 10, default=4)
        zero_phase = ar.boolean("zero_phase", default=False)
        settings = dict(
            lowpass_hz=a.number("lowpass_hz", 5.0, 0.0, 1e3, unit="[Hz]"),
            lowpass_order=order, zero_phase=zero_phase,
            min_sample_rate_hz=a.number("min_sample_rate_hz", 150.0, 0.0, 1e6, unit="[Hz]"),
            min_duration_s=a.number("min_duration_s", 0.2, 0.0, 10.0, unit="[s]"),
            level_step_g=a.number("level_step_g", 0.1, 0.0, 1.0, unit="[g]"))
        dirs = _read_directions(data.get("limits", {}), src)
        sources = {d.direction: d.source for d in dirs}

        c = _Section(data.get("combined", {}), "combined", src, {"pairs", "source"})
        pairs = c.data.get("pairs", [["x", "z"], ["y", "z"]])
        if not (isinstance(pairs, list) and all(
                isinstance(p, list) and len(p) == 2 and p[0] in AXES and p[1] in AXES
                and p[0] != p[1] for p in pairs)):
            raise InputError(f"expected a list of axis pairs like ['x', 'z'], got {pairs!r}",
                             source=src, where="combined.pairs")
        sources["combined"] = c.text("source")
        r = _Section(data.get("reversal", {}), "reversal", src,
                     {"axes", "window_s", "fraction", "source"})
        sources["reversal"] = r.text("source")
        e = _Section(data.get("airtime_exit", {}), "airtime_exit", src,
                     {"min_airtime_s", "to_g", "min_rise_s", "source"})
        sources["airtime_exit"] = e.text("source")
        o = _Section(data.get("onset", {}), "onset", src,
                     {"window_s", "limit_g_per_s", "advice_g_per_s", "source"})
        sources["onset"] = o.text("source")
        rs = _Section(data.get("restraint", {}), "restraint", src,
                      {"lowpass_hz", "tolerance_g", "areas", "source"})
        sources["restraint_area"] = rs.text("source")
        h = _Section(data.get("head", {}), "head", src, {"limit_g", "source"})
        sources["head_sideways"] = h.text("source")
        head_limit = h.number("limit_g", 1.0, 0.0, 20.0, unit="[g]") if "limit_g" in h.data else None
        settings.update(
            combined_pairs=tuple(tuple(p) for p in pairs),
            reversal_axes=r.axes("axes", ["x", "y"]),
            reversal_window_s=r.number("window_s", 0.2, 0.0, 5.0, unit="[s]"),
            reversal_fraction=r.number("fraction", 0.5, 0.0, 1.0, unit="[-]"),
            airtime_min_s=e.number("min_airtime_s", 0.2, 0.0, 10.0, unit="[s]"),
            airtime_to_g=e.number("to_g", 2.0, 0.0, 10.0, unit="[g]"),
            airtime_min_rise_s=e.number("min_rise_s", 0.133, 0.0, 5.0, unit="[s]"),
            onset_window_s=o.number("window_s", 0.1, 0.0, 5.0, unit="[s]"),
            onset_limit_g_per_s=o.number("limit_g_per_s", 10.0, 0.0, 1e3, unit="[g/s]"),
            onset_advice_g_per_s=o.number("advice_g_per_s", 5.0, 0.0, 1e3, unit="[g/s]"),
            restraint_lowpass_hz=rs.number("lowpass_hz", 1.0, 0.0, 100.0, unit="[Hz]"),
            restraint_tolerance_g=rs.number("tolerance_g", 0.05, 0.0, 1.0, lo_open=False, unit="[g]"),
            restraint_areas=_read_areas(rs.data.get("areas", []), src),
            head_limit_g=head_limit)
        return cls(directions=tuple(dirs), sources=sources, source=src, **settings)


def _read_directions(limits, src):
    if not isinstance(limits, dict) or not limits:
        raise InputError("no limit curves given", source=src, where="limits")
    unknown = set(limits) - set(DIRECTIONS)
    if unknown:
        raise InputError(f"unknown direction; expected one of {list(DIRECTIONS)}", source=src,
                         where=f"limits.{sorted(unknown)[0]}")
    dirs = []
    for name in DIRECTIONS:
        if name not in limits:
            continue
        where = f"limits.{name}"
        sec = _Section(limits[name], where, src, {"description", "durations_s", "limits_g",
                                                  "source"})
        for key in ("durations_s", "limits_g"):
            if key not in sec.data:
                raise InputError("missing key", source=src, where=f"{where}.{key}")
        try:
            dur = np.asarray(sec.data["durations_s"], dtype=float)
            lim = np.asarray(sec.data["limits_g"], dtype=float)
        except (TypeError, ValueError):
            raise InputError("durations_s and limits_g must be lists of numbers", source=src,
                             where=where) from None
        if dur.ndim != 1 or dur.size == 0 or dur.size != lim.size:
            raise InputError(f"durations_s and limits_g must be lists of equal, non-zero "
                             f"length; got {dur.size} and {lim.size}", source=src, where=where)
        if (not np.all(np.isfinite(dur)) or np.any(dur <= 0) or np.any(np.diff(dur) <= 0)
                or dur[-1] > MAX_DURATION_S):
            raise InputError(f"durations must be finite, > 0, strictly increasing and at most "
                             f"{MAX_DURATION_S:g} s, got {dur.tolist()}", source=src,
                             where=f"{where}.durations_s")
        sign = 1.0 if name.endswith("plus") else -1.0
        if np.any(~np.isfinite(lim)) or np.any(sign * lim <= 0):
            raise InputError(f"limits must be finite and {'> 0' if sign > 0 else '< 0'} for "
                             f"this direction, got {lim.tolist()}", source=src,
                             where=f"{where}.limits_g")
        rise = np.flatnonzero(np.diff(sign * lim) > 0)
        if rise.size:
            i = int(rise[0]) + 1
            raise InputError(f"limit magnitudes must not increase with duration: "
                             f"{lim[i - 1]:g} g at {dur[i - 1]:g} s, then {lim[i]:g} g at "
                             f"{dur[i]:g} s (limits_g[{i}])", source=src,
                             where=f"{where}.limits_g")
        dirs.append(DirectionLimit(name, tuple(dur.tolist()), tuple(lim.tolist()),
                                   sec.text("description"), sec.text("source")))
    return dirs


def _read_areas(areas, src):
    if not isinstance(areas, list):
        raise InputError("expected a list of areas", source=src, where="restraint.areas")
    out = []
    for i, area in enumerate(areas):
        where = f"restraint.areas[{i}]"
        sec = _Section(area, where, src, {"name", "polygon"})
        try:
            poly = np.asarray(sec.data.get("polygon"), dtype=float)
        except (TypeError, ValueError):
            poly = np.zeros((0,))
        if poly.ndim != 2 or poly.shape[0] < 3 or poly.shape[1] != 2 or not np.all(np.isfinite(poly)):
            raise InputError("polygon must list at least 3 points [x_g, z_g]", source=src,
                             where=f"{where}.polygon")
        out.append(RestraintArea(str(sec.text("name") or i + 2), poly))
    return tuple(out)

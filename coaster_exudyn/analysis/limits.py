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

from .. import schema
from ..errors import InputError, read_toml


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
        top = schema.Reader(data, "", src, keys=_SECTIONS)

        def section(name, keys):
            return schema.Reader(top.raw(name, {}), name, src, keys=keys)

        a = section("assessment", {"lowpass_hz", "lowpass_order", "zero_phase",
                                   "min_sample_rate_hz", "min_duration_s", "level_step_g"})
        order = a.integer("lowpass_order", 1, 10, default=4)
        zero_phase = a.boolean("zero_phase", default=False)
        settings = dict(
            lowpass_hz=a.number("lowpass_hz", _range(0.0, 1e3, "[Hz]"), 5.0),
            lowpass_order=order, zero_phase=zero_phase,
            min_sample_rate_hz=a.number("min_sample_rate_hz", _range(0.0, 1e6, "[Hz]"), 150.0),
            min_duration_s=a.number("min_duration_s", _range(0.0, 10.0, "[s]"), 0.2),
            level_step_g=a.number("level_step_g", _range(0.0, 1.0, "[g]"), 0.1))
        dirs = _read_directions(top.raw("limits", {}), src)
        sources = {d.direction: d.source for d in dirs}

        c = section("combined", {"pairs", "source"})
        pairs = c.raw("pairs", [["x", "z"], ["y", "z"]])
        if not (isinstance(pairs, list) and all(
                isinstance(p, list) and len(p) == 2 and p[0] in AXES and p[1] in AXES
                and p[0] != p[1] for p in pairs)):
            raise c.error(f"expected a list of axis pairs like ['x', 'z'], got {pairs!r}",
                          "pairs")
        sources["combined"] = c.string("source", default="")
        r = section("reversal", {"axes", "window_s", "fraction", "source"})
        sources["reversal"] = r.string("source", default="")
        e = section("airtime_exit", {"min_airtime_s", "to_g", "min_rise_s", "source"})
        sources["airtime_exit"] = e.string("source", default="")
        o = section("onset", {"window_s", "limit_g_per_s", "advice_g_per_s", "source"})
        sources["onset"] = o.string("source", default="")
        rs = section("restraint", {"lowpass_hz", "tolerance_g", "areas", "source"})
        sources["restraint_area"] = rs.string("source", default="")
        h = section("head", {"limit_g", "source"})
        sources["head_sideways"] = h.string("source", default="")
        settings.update(
            combined_pairs=tuple(tuple(p) for p in pairs),
            reversal_axes=_axes(r, "axes", ["x", "y"]),
            reversal_window_s=r.number("window_s", _range(0.0, 5.0, "[s]"), 0.2),
            reversal_fraction=r.number("fraction", _range(0.0, 1.0, "[-]"), 0.5),
            airtime_min_s=e.number("min_airtime_s", _range(0.0, 10.0, "[s]"), 0.2),
            airtime_to_g=e.number("to_g", _range(0.0, 10.0, "[g]"), 2.0),
            airtime_min_rise_s=e.number("min_rise_s", _range(0.0, 5.0, "[s]"), 0.133),
            onset_window_s=o.number("window_s", _range(0.0, 5.0, "[s]"), 0.1),
            onset_limit_g_per_s=o.number("limit_g_per_s", _range(0.0, 1e3, "[g/s]"), 10.0),
            onset_advice_g_per_s=o.number("advice_g_per_s", _range(0.0, 1e3, "[g/s]"), 5.0),
            restraint_lowpass_hz=rs.number("lowpass_hz", _range(0.0, 100.0, "[Hz]"), 1.0),
            restraint_tolerance_g=rs.number("tolerance_g",
                                            _range(0.0, 1.0, "[g]", lo_open=False), 0.05),
            restraint_areas=_read_areas(rs.raw("areas", []), src),
            head_limit_g=h.number("limit_g", _range(0.0, 20.0, "[g]"), None))
        for reader in (top, a, c, r, e, o, rs, h):
            reader.done()
        return cls(directions=tuple(dirs), sources=sources, source=src, **settings)


def _range(lo, hi, unit, lo_open=True):
    """The allowed interval of a setting of the table: (lo, hi] by default."""
    return schema.Range(lo, hi, lo_open=lo_open, unit=unit)


def _axes(reader, key, default):
    """A list of seat axes 'x' and 'y' (the reversal rule's)."""
    value = reader.raw(key, default)
    if not (isinstance(value, list) and all(v in ("x", "y") for v in value)):
        raise reader.error(f"expected a list of 'x' and 'y', got {value!r}", key)
    return tuple(value)


def _read_directions(limits, src):
    """The limit curves of the table ``limits`` (one per direction)."""
    if not isinstance(limits, dict) or not limits:
        raise InputError("no limit curves given", source=src, where="limits")
    schema.Reader(limits, "limits", src, keys=DIRECTIONS)
    dirs = []
    for name in DIRECTIONS:
        if name not in limits:
            continue
        where = f"limits.{name}"
        sec = schema.Reader(limits[name], where, src,
                            keys={"description", "durations_s", "limits_g", "source"})
        raw_dur, raw_lim = sec.raw("durations_s"), sec.raw("limits_g")
        try:
            dur = np.asarray(raw_dur, dtype=float)
            lim = np.asarray(raw_lim, dtype=float)
        except (TypeError, ValueError):
            raise sec.error("durations_s and limits_g must be lists of numbers") from None
        if dur.ndim != 1 or dur.size == 0 or dur.size != lim.size:
            raise sec.error(f"durations_s and limits_g must be lists of equal, non-zero "
                            f"length; got {dur.size} and {lim.size}")
        if (not np.all(np.isfinite(dur)) or np.any(dur <= 0) or np.any(np.diff(dur) <= 0)
                or dur[-1] > MAX_DURATION_S):
            raise sec.error(f"durations must be finite, > 0, strictly increasing and at most "
                            f"{MAX_DURATION_S:g} s, got {dur.tolist()}", "durations_s")
        sign = 1.0 if name.endswith("plus") else -1.0
        if np.any(~np.isfinite(lim)) or np.any(sign * lim <= 0):
            raise sec.error(f"limits must be finite and {'> 0' if sign > 0 else '< 0'} for "
                            f"this direction, got {lim.tolist()}", "limits_g")
        rise = np.flatnonzero(np.diff(sign * lim) > 0)
        if rise.size:
            i = int(rise[0]) + 1
            raise sec.error(f"limit magnitudes must not increase with duration: "
                            f"{lim[i - 1]:g} g at {dur[i - 1]:g} s, then {lim[i]:g} g at "
                            f"{dur[i]:g} s (limits_g[{i}])", "limits_g")
        dirs.append(DirectionLimit(name, tuple(dur.tolist()), tuple(lim.tolist()),
                                   sec.string("description", default=""),
                                   sec.string("source", default="")))
        sec.done()
    return dirs


def _read_areas(areas, src):
    """The areas of the restraint-class diagram (``restraint.areas``)."""
    if not isinstance(areas, list):
        raise InputError("expected a list of areas", source=src, where="restraint.areas")
    out = []
    for i, area in enumerate(areas):
        sec = schema.Reader(area, f"restraint.areas[{i}]", src, keys={"name", "polygon"})
        try:
            poly = np.asarray(sec.raw("polygon", None), dtype=float)
        except (TypeError, ValueError):
            poly = np.zeros((0,))
        if poly.ndim != 2 or poly.shape[0] < 3 or poly.shape[1] != 2 or not np.all(np.isfinite(poly)):
            raise sec.error("polygon must list at least 3 points [x_g, z_g]", "polygon")
        out.append(RestraintArea(str(sec.string("name", default="") or i + 2), poly))
        sec.done()
    return tuple(out)

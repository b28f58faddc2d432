"""The track file reader: a TOML element build or a TOML wrapping a
NoLimits 2 export, read through :class:`coaster_exudyn.schema.Reader`.

:func:`read_track_toml` reads a file, :func:`read_track_table` an already
parsed (and, for a study case, overridden) table; both return the knots and
metadata that :class:`.track.Track` is built from.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import read_toml
from ..schema import Range, Reader
from .elements import number
from .knots import DEFAULT_RAILS
from .layout import build_knots, resolve_drives

#: The keys of an element build and of a wrapped NoLimits 2 export.
_TOP_KEYS = {"name", "gauge", "rail_offset", "rail_radius", "closed", "close_with", "step",
             "start", "elements", "drive"}

_NL2_TOP_KEYS = {"name", "nl2", "gauge", "rail_offset", "rail_radius", "closed", "close", "step",
                 "drive", "region"}
_REGION_KEYS = {"name", "s_start", "s_end"}


def read_track_toml(path, **overrides):
    """Knots and metadata (see :func:`.layout.build_knots`) of a TOML track file;
    ``overrides`` (``gauge=...``) replace the file's arguments of the build.
    ``Track.from_file`` constructs the track."""
    path = Path(path)
    return read_track_table(read_toml(path, "track file"), path, **overrides)


def read_track_table(data: dict, path, **overrides):
    """Knots and metadata of a parsed track file ``data`` (read from ``path``):
    an element build (``[[elements]]``, ``[[drive]]``, ``start``) or a wrapped
    NoLimits 2 export (``nl2 = "file.csv"``, see :func:`_nl2_knots_from_table`).

    A study case passes the file's table with dotted keys replaced
    (:func:`coaster_exudyn.app.inputs.load_track`); rails not in the file are
    :data:`.knots.DEFAULT_RAILS`.
    """
    path = Path(path)
    if "nl2" in data:
        return _nl2_knots_from_table(path, data, overrides)
    r = Reader(data, "", path, _TOP_KEYS)
    elements = r.raw("elements", None)
    if not isinstance(elements, list):
        raise r.error("missing [[elements]] tables", "elements")
    kw = dict(**_rails(r, DEFAULT_RAILS), start=r.raw("start", None),
              closed=r.boolean("closed", default=False), name=r.string("name", default=path.stem),
              drives=r.raw("drive", []), close_with=r.raw("close_with", []),
              step=r.number("step", Range(0.001, 1.0, unit="[m]"), default=0.05))
    r.done()
    kw.update(overrides)
    return build_knots(elements, source=path, **kw)


def _rails(r: Reader, defaults: dict) -> dict:
    """``gauge``, ``rail_offset`` and ``rail_radius`` [m] of the file, each
    ``defaults[key]`` when absent (None: left to the builder); the ranges are
    :func:`.knots.check_rails`'."""
    rails = {key: r.number(key, default=defaults.get(key))
             for key in ("gauge", "rail_offset", "rail_radius")}
    return {key: value for key, value in rails.items() if value is not None}


def _nl2_knots_from_table(path, data, overrides):
    """A TOML file that wraps a NoLimits 2 export: ``nl2 = "layout.csv"``.

    Keys: ``nl2`` (the CSV, relative to the TOML file), rails (``gauge``,
    ``rail_offset``, ``rail_radius``), ``closed`` (default: detected),
    ``close = "straight"`` (close an open export with a straight), ``step``
    [m] (knot spacing, default 0.1), ``[[region]]`` tables (``name``,
    ``s_start``, ``s_end`` [m]) naming stretches of the layout as elements
    do (drives, scenarios and windows take the names), and ``[[drive]]``
    tables as in element builds (by ``s_start``/``s_end`` or a region name
    in ``element``).
    """
    from .nl2 import knots_from_nl2_csv
    r = Reader(data, "", path, _NL2_TOP_KEYS)
    csv = r.raw("nl2")
    if not isinstance(csv, str) or not csv:
        raise r.error(f"nl2 = {csv!r}; expected the CSV file name (relative to this file)", "nl2")
    csv_path = (path.parent / csv)
    if not csv_path.is_file():
        raise r.error(f"nl2 = {csv!r}: no such file {csv_path}", "nl2")
    closed = r.boolean("closed") if r.has("closed") else None
    step = r.number("step", Range(0.01, 1.0, unit="[m]"), default=0.1)
    close = r.string("close", {"straight"}) if r.has("close") else None
    rails = _rails(r, {})
    rails.update(overrides)
    knots, meta = knots_from_nl2_csv(csv_path, closed=closed, step=step,
                                     name=r.string("name", default=path.stem), close=close,
                                     **rails)
    regions = _read_regions(r, knots.h * knots.n_intervals)
    meta.update(source=str(path), element_extents=regions,
                drives=resolve_drives(r.raw("drive", []), regions, path))
    r.done()
    return knots, meta


def _read_regions(r: Reader, length: float) -> dict:
    """``[[region]]`` tables: name -> (s_start, s_end) [m] within the track length [m]."""
    raw = r.raw("region", [])
    if not isinstance(raw, list):
        raise r.error(f"expected [[region]] tables, got {raw!r}", "region")
    regions = {}
    for i in range(len(raw)):
        g = r.item("region", i, _REGION_KEYS)
        name = g.string("name")
        a = number(g, "s_start", "nonneg")
        b = number(g, "s_end", "positive")
        if not a < b <= length + 1e-9:
            raise g.error(f"[{a}, {b}] m; expected s_start < s_end <= the track length "
                          f"{length:.6g} m", "s_end")
        if name in regions:
            raise g.error(f"region {name!r} named twice", "name")
        g.done()
        regions[name] = (a, b)
    return regions

"""Input files with overrides: train and track built from their TOML tables
with dotted keys replaced, and track positions given by element name.

A study varies keys of the files a scenario uses (``wheel_types.running.mu0``
of the train file, ``elements.3.radius`` of a track file). Each case is built
from the file's table with its overrides applied and read by the normal
validating reader (:meth:`coaster_exudyn.train.Train.from_file`,
:func:`coaster_exudyn.tracks.trackfile.read_track_table`), never by changing a
built object, so a value out of range is the reader's error and worker
processes can rebuild the case from (file path, overrides) alone.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

from ..errors import InputError, read_toml
from ..schema import set_dotted, split_key, with_overrides  # noqa: F401 (the app's override API)

_TRACK_CACHE: dict = {}
_TRACK_CACHE_SIZE = 8


def split_parameters(params: dict):
    """(scenario, train, track) overrides of a study case's dotted parameters
    (``train.<key>``, ``track.<key>``, any other key the scenario file's)."""
    scen, train, track = {}, {}, {}
    for k, v in params.items():
        if k.startswith("train."):
            train[k[len("train."):]] = v
        elif k.startswith("track."):
            track[k[len("track."):]] = v
        else:
            scen[k] = v
    return scen, train, track


def load_train(path, overrides: dict | None = None):
    """The train of a model file with dotted-key overrides, validated."""
    from ..train import Train
    return Train.from_file(path, overrides)


def load_track(path, overrides: dict | None = None):
    """The track of a track file with dotted-key overrides (TOML files only:
    an element build or a wrapped NoLimits 2 export), validated by the track
    file's reader; the last few are cached by (path, overrides)."""
    path = Path(path)
    key = (str(path.resolve()), path.stat().st_mtime_ns if path.exists() else 0,
           json.dumps(overrides or {}, sort_keys=True, default=str))
    if key in _TRACK_CACHE:
        return _TRACK_CACHE[key]
    from ..tracks import Track
    from ..tracks.trackfile import read_track_table
    if not overrides:
        track = Track.from_file(path)
    else:
        if path.suffix.lower() != ".toml":
            raise InputError("track overrides need a TOML track file (.toml)", source=path,
                             where=next(iter(overrides)))
        data = with_overrides(read_toml(path, "track file"), overrides, source=path)
        knots, meta = read_track_table(data, path)
        track = Track(knots, **meta)
    if len(_TRACK_CACHE) >= _TRACK_CACHE_SIZE:
        _TRACK_CACHE.pop(next(iter(_TRACK_CACHE)))
    _TRACK_CACHE[key] = track
    return track


# -- positions by element name ----------------------------------------------

def element_extents(track) -> dict:
    """Element name -> (s_start, s_end) [m] of a track built from elements
    (empty for a NoLimits 2 spline, which has no named elements)."""
    return dict(getattr(track, "element_extents", None) or {})


_POSITION = re.compile(r"^\s*([A-Za-z_][\w\-]*)\s*(?:\.(start|end))?\s*"
                       r"(?:([+-])\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?))?\s*$")
POSITION_KEYS = {"element", "offset", "at"}


def resolve_position(track, spec, source=None, where="position") -> float:
    """A centerline station [m] from a number or an element reference.

    Parameters
    ----------
    track : Track
    spec : float or str or dict
        A station [m]; ``"drop"`` (start of element ``drop``), ``"drop.end"``,
        ``"loop + 10.0"``, ``"loop.end - 5"``; or a table
        ``{element = "loop", offset = 10.0, at = "start" | "end"}`` [m].
    source, where : for the error message.

    Raises
    ------
    InputError
        Unknown element (listing the known names), a malformed reference, or
        a station outside the track [0, length] m.
    """
    if isinstance(spec, bool):
        raise InputError(f"must be a station [m] or an element name, got {spec!r}",
                         source=source, where=where)
    if isinstance(spec, (int, float)):
        s = float(spec)
    else:
        if isinstance(spec, str):
            m = _POSITION.match(spec)
            if not m:
                raise InputError(f"{spec!r} is not a station: expected a number [m], "
                                 "'element', 'element.end', 'element + offset' or "
                                 "'element.end - offset'", source=source, where=where)
            name, at, sign, num = m.groups()
            at = at or "start"
            offset = (-1.0 if sign == "-" else 1.0) * float(num) if num else 0.0
        elif isinstance(spec, dict):
            bad = set(spec) - POSITION_KEYS
            if bad or "element" not in spec:
                raise InputError(f"a position table has keys {sorted(POSITION_KEYS)} with "
                                 f"'element' required, got {sorted(spec)}", source=source,
                                 where=where)
            name, at = spec["element"], spec.get("at", "start")
            offset = spec.get("offset", 0.0)
            if at not in ("start", "end"):
                raise InputError(f"at must be 'start' or 'end', got {at!r}", source=source,
                                 where=f"{where}.at")
            if isinstance(offset, bool) or not isinstance(offset, (int, float)):
                raise InputError(f"offset must be a number [m], got {offset!r}", source=source,
                                 where=f"{where}.offset")
        else:
            raise InputError(f"must be a station [m] or an element name, got {spec!r}",
                             source=source, where=where)
        ext = element_extents(track)
        if name not in ext:
            known = ", ".join(ext) if ext else "none (the track has no named elements)"
            raise InputError(f"no track element {name!r}; known: {known}", source=source,
                             where=where)
        s = ext[name][0 if at == "start" else 1] + float(offset)
    length = float(track.length)
    if not 0.0 <= s <= length:
        raise InputError(f"station {s:.3f} m is outside the track [0, {length:.3f}] m",
                         source=source, where=where)
    return s

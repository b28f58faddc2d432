"""Compute once, reuse: the ideal ride of a (track, train, ride options).

The ideal ride (:func:`coaster_exudyn.ideal.dynamics.simulate_ride`, and the
kinematics tables it is built on) depends on the track, on the train's
rigid-body data and on the ride options, not on the creep law of the wheels.
The cases of a study, the runs of a decay map and the contact cases of a
scenario mostly share it, so :func:`ideal_ride` keys it by a hash of those
inputs (:func:`ride_key`) and keeps it

- in memory, within a process (a study's pool worker keeps the rides of
  its earlier cases: the workers stay warm), and
- on disk, in a cache directory of the study or decay map
  (``DIR/cache/ideal_ride_<key>.pkl``, :func:`use_directory`), across
  processes and across starts of the same study.

What the key holds: the track file's content and the overrides applied to it
(a study's ``track.*`` keys), every field of the train (masses, inertias,
geometry, wheel radii and contact stiffness, rolling resistance, drag area,
...) except the wheels' tangential (Polach) law, which the ideal ride does
not use, the ride options, the package version and the source of the ideal
ride's and the track's modules (``coaster_exudyn/ideal/*.py``,
``coaster_exudyn/tracks/*.py``, so that a changed integrator or track
evaluation is not answered from an old cache). A study that varies
``train.wheel_types.*.mu0`` computes one ideal ride; one that varies
``train.car.mass`` one per mass.

The cached object is the :class:`~coaster_exudyn.ideal.dynamics.IdealRide`
itself (pickled), whatever its internals; callers must not change it.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import pickle
from pathlib import Path

import numpy as np

from .records import file_digest

DIRECTORY = "cache"
"""Name of the cache directory inside a study's or decay map's directory."""

MEMORY_ENTRIES = 8
"""Ideal rides kept in memory per process (the oldest is dropped first)."""

#: (class name, field name) of train fields that do not change the ideal ride.
IGNORED_TRAIN_FIELDS = {("WheelType", "polach")}

_memory: dict = {}
_directory: list = [None]
_counts = {"computed": 0, "memory": 0, "disk": 0}


def use_directory(path) -> None:
    """Keep ideal rides on disk in ``path`` from now on in this process
    (created when first written); None: in memory only."""
    _directory[0] = None if path is None else Path(path)


def counts() -> dict:
    """How often :func:`ideal_ride` computed a ride, found it in memory, or
    read it from disk in this process (a copy)."""
    return dict(_counts)


def clear_memory() -> None:
    """Forget the rides kept in memory (the disk cache stays)."""
    _memory.clear()


def _canonical(obj):
    """A JSON-able value that is equal for equal inputs (floats exact)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        name = type(obj).__name__
        return {"__class__": name,
                **{f.name: _canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                   if (name, f.name) not in IGNORED_TRAIN_FIELDS and f.name != "source"}}
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        return ["ndarray", str(a.dtype), list(a.shape), hashlib.sha256(a.tobytes()).hexdigest()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return repr(v) if not math.isfinite(v) else v.hex()
    if obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, Path):
        return str(obj)
    return repr(obj)


_code: list = []


def _code_digest() -> str:
    """Digest of the ideal ride's source files (read once per process): the
    ride's modules and the track's, whose geometry, drive sections and
    stall reasons it integrates and quotes."""
    if not _code:
        h = hashlib.sha256()
        package = Path(__file__).resolve().parents[1]
        for p in sorted([*(package / "ideal").glob("*.py"), *(package / "tracks").glob("*.py")]):
            h.update(f"{p.parent.name}/{p.name}".encode())
            h.update(p.read_bytes())
        _code.append(h.hexdigest())
    return _code[0]




def ride_key(train, ride_kw: dict, track_source) -> str:
    """The cache key of an ideal ride (module docstring).

    Parameters
    ----------
    train : Train
    ride_kw : dict
        Keyword arguments of ``simulate_ride``.
    track_source : (path, dict)
        The track file and the overrides applied to it.
    """
    from .. import __version__
    path, overrides = track_source
    blob = json.dumps(dict(track=file_digest(path), track_overrides=_canonical(overrides or {}),
                           train=_canonical(train), ride=_canonical(dict(ride_kw)),
                           version=__version__, code=_code_digest()),
                      sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def ideal_ride(track, train, ride_kw: dict, *, track_source):
    """``simulate_ride(track, train, **ride_kw)``, computed once per key.

    Parameters
    ----------
    track, train : Track, Train
    ride_kw : dict
        Keyword arguments of :func:`coaster_exudyn.ideal.dynamics.simulate_ride`.
    track_source : (path, dict)
        The file ``track`` was read from and the overrides applied to it
        (they key the track: a track object is not hashed).

    Returns
    -------
    IdealRide
        Shared with other callers of the same key: do not change it.
    """
    key = ride_key(train, ride_kw, track_source)
    if key in _memory:
        _counts["memory"] += 1
        return _memory[key]
    directory = _directory[0]
    path = None if directory is None else directory / f"ideal_ride_{key}.pkl"
    ride = None
    if path is not None and path.is_file():
        try:
            with path.open("rb") as fh:
                ride = pickle.load(fh)
            _counts["disk"] += 1
        except Exception:   # a torn or foreign file: compute again (and replace it)
            ride = None
    if ride is None:
        from ..ideal.dynamics import simulate_ride
        ride = simulate_ride(track, train, **ride_kw)
        _counts["computed"] += 1
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
            with tmp.open("wb") as fh:
                pickle.dump(ride, fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
    while len(_memory) >= MEMORY_ENTRIES:
        _memory.pop(next(iter(_memory)))
    _memory[key] = ride
    return ride

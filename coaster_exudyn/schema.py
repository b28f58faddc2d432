"""One reader for every input file: types, ranges, units, unknown keys, defaults.

The train model files (:mod:`coaster_exudyn.train`), the track element files
(:mod:`coaster_exudyn.tracks.elements`), scenario and study files
(:mod:`coaster_exudyn.app.scenario`, :mod:`coaster_exudyn.app.study`), the
acceleration-limit tables (:mod:`coaster_exudyn.analysis.assessment`) and the
law modules' parameter sets (:meth:`coaster_exudyn.contact.polach.PolachParameters.from_mapping`)
all read their TOML tables through this module, so every bad value gives the
same kind of :class:`~coaster_exudyn.errors.InputError`: the file, the dotted
key and the allowed range with its unit, e.g.::

    models/x.toml: wheel_types.running.A: value 0.0 out of range (0, 1] [-]

A :class:`Range` is the one statement of what a parameter may be; the module
that owns a law (``contact.polach``, ``contact.normal``, ...) owns its ranges,
and the readers only refer to them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError

REQUIRED = object()
"""Default marker of :class:`Reader` accessors: the key is required (no default)."""


@dataclass(frozen=True)
class Range:
    """An interval of allowed values of one parameter, with its unit.

    Attributes
    ----------
    lo, hi : float
        Bounds (may be infinite).
    lo_open, hi_open : bool
        Whether the bound itself is excluded.
    unit : str
        SI unit for messages ("m", "N/m^n", "-"); empty for none.
    """

    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""

    def contains(self, value: float) -> bool:
        """Whether the finite ``value`` lies in the range."""
        if not math.isfinite(value):
            return False
        low_ok = value > self.lo if self.lo_open else value >= self.lo
        high_ok = value < self.hi if self.hi_open else value <= self.hi
        return low_ok and high_ok

    def __str__(self) -> str:
        def fmt(v):
            return ("-inf" if v < 0 else "inf") if math.isinf(v) else f"{v:g}"
        text = (f"{'(' if self.lo_open or math.isinf(self.lo) else '['}{fmt(self.lo)}, "
                f"{fmt(self.hi)}{')' if self.hi_open or math.isinf(self.hi) else ']'}")
        return f"{text} {self.unit}" if self.unit else text


ANY = Range()
POSITIVE = Range(0.0, math.inf, lo_open=True)
NONNEGATIVE = Range(0.0, math.inf)


def join(where: str, key) -> str:
    """Dotted key path: ``join("ride", "v_start") == "ride.v_start"``; list
    indices as ``[i]``."""
    if isinstance(key, int):
        return f"{where}[{key}]"
    return f"{where}.{key}" if where else str(key)


def check_number(value, rng: Range = ANY, source=None, where: str | None = None) -> float:
    """``value`` as a float if it is a finite number (not a bool) in ``rng``.

    Raises
    ------
    InputError
        Naming ``source`` and ``where`` and stating ``rng``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"expected a number in {rng}, got {value!r}", source=source, where=where)
    value = float(value)
    if not rng.contains(value):
        raise InputError(f"value {value!r} out of range {rng}", source=source, where=where)
    return value


def is_numeric(values) -> bool:
    """True when every value of a column is a number (not a bool) or None (a
    row without the key), and one at least is a number: the column of a
    study table that is plotted or stored as floats."""
    vals = [v for v in values if v is not None]
    return bool(vals) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                              for v in vals)


def check_keys(table, allowed, source=None, where: str = "") -> None:
    """Raise InputError unless ``table`` is a table whose keys are all in ``allowed``."""
    if not isinstance(table, dict):
        raise InputError(f"expected a table, got {type(table).__name__}", source=source,
                         where=where or None)
    unknown = sorted(str(k) for k in table if k not in allowed)
    if unknown:
        raise InputError(f"unknown key {unknown[0]!r}; allowed keys: {sorted(allowed)}",
                         source=source, where=join(where, unknown[0]))


class Reader:
    """Reads one TOML table, remembering the dotted key path for errors.

    Every accessor marks its key as known; :meth:`done` then rejects any key
    of the table that no accessor asked for (a misspelt key is an error, not
    a silently ignored line).

    Parameters
    ----------
    table : dict
        The parsed table.
    where : str
        Its dotted key path in the file ("" for the top level).
    source : str or Path
        The file, for messages.
    keys : set of str, optional
        Every key the table may have. Given, an unknown key is reported when
        the table is opened, before any accessor can report the key it
        replaced as missing (``masss = 4.5`` is an unknown ``masss``, not a
        missing ``mass``).
    """

    def __init__(self, table, where: str, source, keys=None):
        if not isinstance(table, dict):
            raise InputError(f"expected a table, got {table!r}", source=source,
                             where=where or None)
        self.table = table
        self.where = where
        self.source = source
        self.keys = None if keys is None else frozenset(keys)
        self.used: set[str] = set()
        if self.keys is not None:
            check_keys(table, self.keys, source, where)

    def path(self, key) -> str:
        """Dotted path of ``key`` in this table."""
        return join(self.where, key)

    def error(self, message: str, key=None) -> InputError:
        """An InputError at ``key`` of this table (or the table itself)."""
        return InputError(message, source=self.source,
                          where=self.path(key) if key is not None else (self.where or None))

    def has(self, key) -> bool:
        """Whether the table gives ``key`` (marks it known)."""
        self.used.add(key)
        return key in self.table

    def raw(self, key, default=REQUIRED):
        """The value of ``key`` unchecked; a missing required key is an error."""
        self.used.add(key)
        if key not in self.table:
            if default is REQUIRED:
                raise self.error("missing key", key)
            return default
        return self.table[key]

    def number(self, key, rng: Range = ANY, default=REQUIRED) -> float:
        """A finite float in ``rng``; ``default`` (unchecked, may be None) when absent."""
        if key not in self.table and default is not REQUIRED:
            self.used.add(key)
            return default if default is None else float(default)
        return check_number(self.raw(key), rng, self.source, self.path(key))

    def integer(self, key, lo: int, hi: int, default=REQUIRED) -> int:
        """An int in [lo, hi]."""
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"expected an integer in [{lo}, {hi}], got {value!r}", key)
        if not lo <= value <= hi:
            raise self.error(f"value {value} out of range [{lo}, {hi}]", key)
        return value

    def boolean(self, key, default=REQUIRED) -> bool:
        """true or false."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(f"expected true or false, got {value!r}", key)
        return value

    def string(self, key, choices=None, default=REQUIRED) -> str:
        """A string, one of ``choices`` when given."""
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.error(f"expected a string, got {value!r}", key)
        if choices is not None and value not in choices:
            raise self.error(f"{value!r} is not one of {sorted(choices)}", key)
        return value

    def array(self, key, shape, rng: Range = ANY) -> np.ndarray:
        """A read-only float array of ``shape`` with every entry in ``rng``."""
        value = self.raw(key)
        try:
            a = np.array(value, dtype=float)
        except (TypeError, ValueError):
            a = None
        if a is None or a.shape != tuple(shape):
            raise self.error(f"expected an array of shape {tuple(shape)}, got {value!r}", key)
        if not all(rng.contains(float(v)) for v in a.ravel()):
            raise self.error(f"values {value!r} out of range {rng}", key)
        a.setflags(write=False)
        return a

    def sub(self, key, keys=None) -> "Reader":
        """The Reader of the sub-table ``key`` (required) with its ``keys``."""
        return Reader(self.raw(key), self.path(key), self.source, keys)

    def done(self) -> None:
        """Raise InputError for the first key no accessor asked for."""
        if self.keys is not None and not self.used <= self.keys:
            raise RuntimeError(f"{self.where or 'top level'}: the reader asked for keys not in "
                               f"its declared keys: {sorted(self.used - self.keys)}")
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            raise self.error(f"unknown key {unknown[0]!r}; allowed keys: {sorted(self.used)}",
                             unknown[0])

"""One reader for every input file: types, ranges, units, unknown keys, defaults.

The train model files (:mod:`coaster_exudyn.train`), the track files
(:mod:`coaster_exudyn.tracks.trackfile`, :mod:`coaster_exudyn.tracks.elements`),
the impulses of a scenario (:mod:`coaster_exudyn.excitation.impulse`), scenario and study files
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

Two things every reader gets here too: a file may ``extends = "base.toml"``
and hold only its differences (:func:`resolve_extends`; the errors then name
the file that holds the key, through :class:`Origins`), and a study case
replaces dotted keys of a parsed file before it is read (:func:`with_overrides`,
``wheel_types.*.mu0``, ``elements.3.radius``).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, read_toml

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


def parent_path(where: str) -> str:
    """The dotted path of the table holding ``where``: ``"a.b[2].c"`` -> ``"a.b[2]"``
    -> ``"a.b"`` -> ``"a"`` -> ``""``."""
    cut = max(where.rfind("."), where.rfind("["))
    return where[:cut] if cut > 0 else ""


# ----------------------------------------------------------------------------
# a file that extends another: ``extends = "default.toml"``

EXTENDS = "extends"
"""Top-level key of a data file naming the file it extends (relative to it)."""


@dataclass
class Origins:
    """Which file holds each key of a table merged from a chain of files.

    Attributes
    ----------
    files : dict of str to str
        Dotted key path (as :func:`join` writes it) -> the file that gave it.
    default : str or None
        The file that was read (the last of the chain), for the top level and
        for keys of no file (a missing key).
    """

    files: dict = field(default_factory=dict)
    default: str | None = None

    def of(self, where: str | None):
        """The file holding ``where``, or that of its nearest enclosing table."""
        where = where or ""
        while where:
            if where in self.files:
                return self.files[where]
            where = parent_path(where)
        return self.default


def _mark(value, where: str, source: str, files: dict) -> None:
    """Record ``source`` as the file of ``where`` and of everything under it."""
    files[where] = source
    if isinstance(value, dict):
        for k, v in value.items():
            _mark(v, join(where, k), source, files)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _mark(v, join(where, i), source, files)


def _merge(base: dict, over: dict, where: str, source: str, files: dict) -> dict:
    """``base`` with ``over`` merged in: tables merge key by key, any other value
    (number, string, array, array of tables) replaces the base's."""
    out = dict(base)
    for key, value in over.items():
        path = join(where, key)
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            files[path] = source
            out[key] = _merge(base[key], value, path, source, files)
            continue
        for stale in [p for p in files if p == path or p.startswith((path + ".", path + "["))]:
            del files[stale]
        out[key] = copy.deepcopy(value)
        _mark(value, path, source, files)
    return out


def resolve_extends(data: dict, source, what: str = "file", _chain=()) -> tuple[dict, Origins]:
    """A parsed data file with the file it ``extends`` merged under it.

    ``extends = "default.toml"`` (a path relative to the file) makes the file
    a variant of that base: its tables merge into the base's key by key and
    any other value replaces the base's, so the file holds only its
    differences. A base may extend another. The merged table is then read by
    the file's normal reader (:class:`Reader`), with ``origins`` naming for
    each key the file it came from.

    Returns
    -------
    data : dict
        The merged table (without the ``extends`` key).
    origins : Origins

    Raises
    ------
    InputError
        ``extends`` not a file name, the base file missing, or a cycle of
        files extending each other, naming the file and the key ``extends``.
    """
    src = None if source is None else str(source)
    files: dict = {}
    if EXTENDS not in data:
        _mark(data, "", src, files)
        return data, Origins(files, src)
    data = dict(data)
    name = data.pop(EXTENDS)
    if not isinstance(name, str) or not name:
        raise InputError(f"expected the name of the file this one extends (relative to it), "
                         f"got {name!r}", source=source, where=EXTENDS)
    if source is None:
        raise InputError("extends needs the path of the file it is in (to find the base "
                         "file relative to it)", where=EXTENDS)
    here = Path(source).resolve()
    base_path = Path(source).parent / name
    chain = (*_chain, here)
    if base_path.resolve() in chain:
        cycle = " -> ".join(str(p) for p in (*chain[chain.index(base_path.resolve()):],
                                             base_path.resolve()))
        raise InputError(f"extends = {name!r} closes a cycle of files extending each other: "
                         f"{cycle}", source=source, where=EXTENDS)
    if not base_path.is_file():
        raise InputError(f"extends = {name!r}: no such file {base_path}", source=source,
                         where=EXTENDS)
    base, base_origins = resolve_extends(read_toml(base_path, what), base_path, what, chain)
    files = dict(base_origins.files)
    files[""] = src
    return _merge(base, data, "", src, files), Origins(files, src)


def read_extending(path, what: str = "file") -> tuple[dict, Origins]:
    """Parse a TOML data file and merge the file it ``extends`` under it
    (see :func:`resolve_extends`)."""
    return resolve_extends(read_toml(path, what), Path(path), what)


# ----------------------------------------------------------------------------
# dotted-key overrides: ``wheel_types.*.mu0 = 0.3``

def split_key(key: str) -> list:
    """``"elements.3.radius"`` -> ``["elements", 3, "radius"]``."""
    parts = []
    for p in str(key).split("."):
        if not p:
            raise InputError(f"empty component in dotted key {key!r}", where=key)
        parts.append(int(p) if p.isdigit() else p)
    return parts


def set_dotted(data: dict, key: str, value, source=None, create: bool = True) -> None:
    """Set ``data[k1][k2]...`` for a dotted key, in place.

    A ``*`` component applies the rest of the key to every entry of that
    table (``wheel_types.*.mu0``); an integer component indexes a list
    (``elements.3.radius``). Missing tables are created when ``create``;
    the file's reader then decides whether the key is allowed.
    """
    parts = split_key(key)

    def walk(node, i, done):
        k = parts[i]
        last = i == len(parts) - 1
        if k == "*":
            if not isinstance(node, dict) or not node:
                raise InputError(f"'*' needs a table with entries at {'.'.join(map(str, done)) or 'top'}",
                                 source=source, where=key)
            for name in node:
                walk_into(node, name, i, done, last)
            return
        walk_into(node, k, i, done, last)

    def walk_into(node, k, i, done, last):
        here = ".".join(map(str, done + [k]))
        if isinstance(k, int):
            if not isinstance(node, list) or not 0 <= k < len(node):
                n = len(node) if isinstance(node, list) else 0
                raise InputError(f"no list entry {k} (the list has {n} entries)", source=source,
                                 where=here)
        elif not isinstance(node, dict):
            raise InputError(f"{'.'.join(map(str, done))} is not a table", source=source, where=here)
        if last:
            node[k] = copy.deepcopy(value)
            return
        if isinstance(k, str) and k not in node:
            if not create:
                raise InputError(f"no key {k!r} here (known: {sorted(node)})", source=source,
                                 where=here)
            node[k] = {}
        walk(node[k], i + 1, done + [k])

    walk(data, 0, [])


def with_overrides(data: dict, overrides: dict, source=None) -> dict:
    """A deep copy of ``data`` with every dotted key of ``overrides`` set."""
    out = copy.deepcopy(data)
    for key, value in overrides.items():
        set_dotted(out, key, value, source=source)
    return out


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
    origins : Origins, optional
        For a table merged from files that extend each other
        (:func:`resolve_extends`): the file of each key, which the errors
        name instead of ``source``.
    """

    def __init__(self, table, where: str, source, keys=None, origins: Origins | None = None):
        self.origins = origins
        self.where = where
        self.source = source
        if not isinstance(table, dict):
            raise InputError(f"expected a table, got {table!r}", source=self.source_of(),
                             where=where or None)
        self.table = table
        self.keys = None if keys is None else frozenset(keys)
        self.used: set[str] = set()
        if self.keys is not None:
            unknown = sorted(str(k) for k in table if k not in self.keys)
            check_keys(table, self.keys, self.source_of(unknown[0] if unknown else None), where)

    def path(self, key) -> str:
        """Dotted path of ``key`` in this table."""
        return join(self.where, key)

    def source_of(self, key=None):
        """The file that holds ``key`` of this table (or the table itself)."""
        return self.source_at(self.path(key) if key is not None else self.where)

    def source_at(self, where: str | None):
        """The file that holds the dotted key path ``where`` (of the whole file)."""
        return self.source if self.origins is None else self.origins.of(where)

    def error(self, message: str, key=None) -> InputError:
        """An InputError at ``key`` of this table (or the table itself)."""
        return InputError(message, source=self.source_of(key),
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
        return check_number(self.raw(key), rng, self.source_of(key), self.path(key))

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
        return type(self)(self.raw(key), self.path(key), self.source, keys, self.origins)

    def item(self, key, index: int, keys=None) -> "Reader":
        """The Reader of entry ``index`` of the array of tables ``key`` (already read)."""
        return type(self)(self.table[key][index], join(self.path(key), index), self.source,
                          keys, self.origins)

    def done(self) -> None:
        """Raise InputError for the first key no accessor asked for."""
        if self.keys is not None and not self.used <= self.keys:
            raise RuntimeError(f"{self.where or 'top level'}: the reader asked for keys not in "
                               f"its declared keys: {sorted(self.used - self.keys)}")
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            raise self.error(f"unknown key {unknown[0]!r}; allowed keys: {sorted(self.used)}",
                             unknown[0])

"""JSON files as every reader takes them (RFC 8259).

Python's :func:`json.dumps` writes a NaN or an infinity as the bare words
``NaN`` and ``Infinity``, which are not JSON: JavaScript's ``JSON.parse``,
``jq`` and most other tools refuse the whole file. A run writes such values
where nothing was measured (an interrupted run's window, an undefined
metric), so every JSON file of the package goes through :func:`dumps`: a
non-finite number is written as ``null`` ("no value"), numpy arrays and
scalars as plain JSON values, anything else as its text. Readers of the
package's own files take ``null`` back as "no value" where a number was
expected (:func:`number`).
"""
from __future__ import annotations

import json
import math

import numpy as np


def plain(obj):
    """``obj`` with numpy values made Python ones and non-finite floats None
    (recursively through dicts, lists and tuples)."""
    if isinstance(obj, dict):
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps(obj, **kw) -> str:
    """JSON text of ``obj`` (:func:`plain`; ``indent=2`` unless given; any
    other object as ``str``); never a bare NaN or Infinity."""
    kw.setdefault("indent", 2)
    return json.dumps(plain(obj), allow_nan=False, default=str, **kw)


def number(value) -> float:
    """A saved number back as a float: ``null`` (None) is NaN."""
    return math.nan if value is None else float(value)

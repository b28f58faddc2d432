"""The record of one job of the executor: ``case.json`` in its directory.

A study case and a decay-map run each write one (:func:`write_json`, atomic)
when they start (status ``running``) and when they end (``done``,
``failed`` or ``interrupted``); :func:`read_case` is the one reader of it,
for the executor (what is left to run), the study table and the decay map.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

DONE = "done"
"""Status of a job that ran to its end (a physics stop included)."""

INTERRUPTED = "interrupted"
"""Status of a job stopped on request (Ctrl-C); the next start runs it again."""


def write_json(path, data) -> None:
    """Write ``data`` as JSON to ``path`` atomically (a temporary file replaced)."""
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str))
    os.replace(tmp, path)


def read_case(directory) -> dict | None:
    """The ``case.json`` record of a job's directory, or None."""
    try:
        return json.loads((Path(directory) / "case.json").read_text())
    except (OSError, ValueError):
        return None

"""The body loads of the real system: gravity, and the d'Alembert loads that
replace it while the train settles.

Each rigid body carries one Exudyn ``LoadMassProportional`` whose vector is
an acceleration field [m/s^2] (the force is m times it):

- gravity: ``RealOptions.gravity`` (:func:`gravity_vectors`);
- d'Alembert: g - a_cm, a_cm the acceleration of the body's centre of mass
  in the ideal motion (:func:`dalembert_vectors`), so the wheels carry the
  loads of the moving train (crest unloading, valley and curve loading)
  rather than those of the train at rest.

:func:`applied_loads` applies one set for the duration of a ``with`` block
and restores gravity after.
"""
from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from .bodies import point_acceleration

LOADS = ("dalembert", "gravity")
"""Names of the settling loads."""


def gravity_vectors(handles) -> list:
    """Gravity [m/s^2] of every body (``handles.gravity``, the model's)."""
    g = np.asarray(handles.gravity, float)
    return [g.copy() for _ in handles.body_nodes]


def dalembert_vectors(handles):
    """g - a_cm [m/s^2] of every body in the ideal motion, or None if a body
    has no ideal acceleration (an initial state without accelerations)."""
    g = np.asarray(handles.gravity, float)
    out = []
    for st, (_m, com, _J) in zip(handles.body_states, handles.body_props):
        a_cm = point_acceleration(st, st.rotation @ np.asarray(com, float))
        if a_cm is None:
            return None
        out.append(g - a_cm)
    return out


def load_vectors(handles, loads: str):
    """The vectors of ``loads`` (one of :data:`LOADS`); None if unavailable."""
    if loads == "dalembert":
        return dalembert_vectors(handles)
    if loads == "gravity":
        return gravity_vectors(handles)
    raise ValueError(f"loads must be one of {LOADS}, got {loads!r}")


def _set(mbs, handles, vectors):
    for ln, vec in zip(handles.gravity_loads, vectors):
        mbs.SetLoadParameter(ln, "loadVector", list(map(float, vec)))


@contextmanager
def applied_loads(mbs, handles, vectors):
    """Body loads ``vectors`` (per body, [m/s^2]) inside the block, gravity after.

    Without a gravity load on every body (zero gravity: Exudyn adds none)
    or with ``vectors`` None nothing is changed.
    """
    active = vectors is not None and all(ln is not None for ln in handles.gravity_loads)
    if active:
        _set(mbs, handles, vectors)
    try:
        yield active
    finally:
        if active:
            _set(mbs, handles, gravity_vectors(handles))

"""Uniform knot data of a track and its rail geometry (the kernel layer).

:class:`Knots` holds the plain arrays the track builders
(:mod:`.elements`, :mod:`.nl2`) produce and :class:`.track.Track` evaluates;
it imports neither, so the builders and the track do not import each other
in a circle.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import _hermite

#: Default rail geometry: 1.1 m gauge, rail axis on the centerline plane,
#: 2 inch (0.0254 m radius) tube rails, typical of steel coasters.
DEFAULT_RAILS = dict(gauge=1.1, rail_offset=0.0, rail_radius=0.0254)


@dataclass(frozen=True)
class Knots:
    """Uniform knot data of a track (plain arrays, the kernel layer).

    Arrays have one row per knot; closed tracks have ``N`` knots with knot
    ``N`` identified with knot 0, open tracks ``N + 1`` knots.
    """

    h: float
    r: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    n: np.ndarray
    n1: np.ndarray
    w: np.ndarray
    w1: np.ndarray
    closed: bool

    @property
    def n_intervals(self) -> int:
        return len(self.r) if self.closed else len(self.r) - 1

    def __post_init__(self):
        # Per-interval monomial coefficients: one gather + Horner per call.
        c = _hermite.interval_coefficients
        object.__setattr__(self, "pos_coef", c("quintic", self.h, self.r, self.r1, self.r2,
                                                closed=self.closed))
        object.__setattr__(self, "up_coef", c("cubic", self.h, self.n, self.n1,
                                               closed=self.closed))
        object.__setattr__(self, "w_coef", c("cubic", self.h, self.w, self.w1,
                                              closed=self.closed))


def check_rails(gauge, rail_offset, rail_radius, source=None):
    """Validate rail geometry values (raises InputError naming the key)."""
    for key, val, ok, expect in (
            ("gauge", gauge, lambda v: 0 < v < 5, "0 < gauge < 5 m"),
            ("rail_offset", rail_offset, lambda v: abs(v) < 5, "|rail_offset| < 5 m"),
            ("rail_radius", rail_radius, lambda v: 0 < v < 0.5, "0 < rail_radius < 0.5 m")):
        try:
            good = np.isfinite(val) and ok(val)
        except TypeError:
            good = False
        if not good:
            raise InputError(f"{key} = {val!r}; expected {expect}", source=source, where=key)

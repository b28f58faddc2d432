"""The ideal ride as a run saves it (``ideal/ideal_ride.npz``: t [s], s_z [m],
v [m/s], a [m/s^2]), read back with IdealRide's own interpolant, so that what
is judged or drawn from the file is the ride the run had."""
from __future__ import annotations

import numpy as np

from ..errors import InputError


class SavedRide:
    """``t``, ``s_z``, ``v``, ``a`` of a saved ride and ``at(t)``, the quintic
    Hermite of :func:`coaster_exudyn.ideal.dynamics.quintic_hermite` (what
    :func:`coaster_exudyn.ideal.gloads.seat_gloads` asks of a ride)."""

    def __init__(self, path):
        from .dynamics import quintic_hermite
        with np.load(path) as z:
            self.t, self.s_z, self.v, self.a = (np.asarray(z[k], float)
                                                for k in ("t", "s_z", "v", "a"))
        if len(self.t) < 2:
            raise InputError("the saved ideal ride has fewer than 2 samples", source=path)
        self._poly = quintic_hermite(self.t, self.s_z, self.v, self.a)

    def at(self, t):
        """s_z(t) [m], v(t) [m/s], a(t) [m/s^2]; ``t`` clipped to the ride."""
        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return self._poly(tt), self._poly(tt, 1), self._poly(tt, 2)

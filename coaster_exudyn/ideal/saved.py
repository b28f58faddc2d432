"""The ideal ride as a run saves it (``ideal/ideal_ride.npz``: t [s], s_z [m],
v [m/s], a [m/s^2]), read back with IdealRide's own interpolant, so that what
is judged or drawn from the file is the ride the run had."""
from __future__ import annotations

import numpy as np

from ..errors import InputError


class SavedRide:
    """``t``, ``s_z``, ``v``, ``a`` of a saved ride and ``at(t)``, the quintic
    Hermite of :func:`coaster_exudyn.ideal.dynamics.quintic_hermite` (what
    :func:`coaster_exudyn.ideal.gloads.seat_gloads` asks of a ride).

    With ``track`` and ``train`` (and the run's ``message`` and whether it
    ``stalled``: then it ends where it stopped) it also holds
    what the ride figure reads of an
    :class:`~coaster_exudyn.ideal.dynamics.IdealRide`: ``length``,
    ``closed``, ``s_z_wrapped``, ``message``, ``stalled``, ``stall_s``,
    ``options``."""

    def __init__(self, path, track=None, train=None, message="", stalled=False):
        from .dynamics import quintic_hermite
        with np.load(path) as z:
            self.t, self.s_z, self.v, self.a = (np.asarray(z[k], float)
                                                for k in ("t", "s_z", "v", "a"))
        if len(self.t) < 2:
            raise InputError("the saved ideal ride has fewer than 2 samples", source=path)
        self._poly = quintic_hermite(self.t, self.s_z, self.v, self.a)
        if track is not None:
            self.length, self.closed = float(track.length), bool(track.closed)
        self.message = message
        self.stalled = bool(stalled)
        self.stall_s = float(self.s_z[-1]) if self.stalled else None
        self.options = dict(train=getattr(train, "name", ""), track=getattr(track, "name", ""))

    @property
    def s_z_wrapped(self):
        """s_z [m] wrapped into [0, length) on a closed track."""
        return np.mod(self.s_z, self.length) if self.closed else self.s_z

    def at(self, t):
        """s_z(t) [m], v(t) [m/s], a(t) [m/s^2]; ``t`` clipped to the ride."""
        tt = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
        return self._poly(tt), self._poly(tt, 1), self._poly(tt, 2)

"""The drive of the real system: the front axle held on the ideal ride.

One scalar constraint t_CL(s_z(t))^T (x_fa - r_CL(s_z(t))) = 0 on the front
axle node (Exudyn's linear ``ObjectConnectorCoordinateVector``, its row
and offset rewritten for each step's time by the mbs's pre-step function,
or, in a run with the extrapolated Newton start, by that start's hook at
each step's first Newton call (one Python call a step instead of two): no
Python call in Newton's iterations), so the front axle keeps its
other 5 mobilities relative to the centerline frame. It is a dot product with
the unit tangent and stays well-posed where t_CL is vertical or upside down
(tried on a point driven through a vertical loop).

:class:`Drive` owns the prescribed station s_z(t) and its one piece of state:
whether it is *frozen* at a station (the train held still while it settles,
or for a frozen-configuration linearization) or follows s_z(t). Everything
that must know (the constraint, impulses that stay off while settling) asks
the drive object.
"""
from __future__ import annotations

from contextlib import contextmanager

import exudyn.itemInterface as eii
import numpy as np

from ..contact import kernel as contact_kernel
from .contact_model import centerline_table


class Drive:
    """Prescribed centerline station s_z(t) of the front axle, or a frozen one.

    Parameters
    ----------
    track : Track
    drive_s : callable or piecewise cubic
        ``drive_s(t) -> s_z`` [m]. An object with ``breaks`` (n,) [s] and
        ``coefs`` (4, n - 1) (scipy ``CubicSpline.x`` and ``.c`` layout) is
        evaluated in compiled code (:func:`~coaster_exudyn.contact.kernel.drive_point`),
        once per step (:meth:`sync`, from the pre-step function).
    """

    def __init__(self, track, drive_s):
        self.track = track
        self.drive_s = drive_s
        self._frozen = False
        self._frozen_s = 0.0
        self._point_t = None        # time of the memoized point (None: none)
        self._point = None
        self.object = None          # Exudyn object number once added
        self._mbs = self._row = self._synced = self._pre_step = None
        self.fast = hasattr(drive_s, "breaks") and hasattr(drive_s, "coefs")
        if self.fast:
            self._cl, self._cl_h = centerline_table(track)
            self._breaks = np.ascontiguousarray(drive_s.breaks, float)
            self._coefs = np.ascontiguousarray(drive_s.coefs, float)
            self._length, self._closed = float(track.length), bool(track.closed)

    # ------------------------------------------------------------ state
    @property
    def frozen(self) -> bool:
        """True while the drive holds the front axle at :attr:`frozen_s`."""
        return self._frozen

    @property
    def frozen_s(self):
        """The held station [m], or None when the drive follows s_z(t)."""
        return self._frozen_s if self._frozen else None

    def freeze(self, s):
        """Hold the front axle at station ``s`` [m] (time no longer enters)."""
        self._frozen_s = float(s)
        self._frozen = True
        self._point_t = None
        self.sync(0.0)

    def release(self):
        """Follow the prescribed s_z(t) again (the constraint is written for
        t = 0, where every run's clock starts; each step then rewrites it)."""
        self._frozen = False
        self._point_t = None
        self.sync(0.0)

    @contextmanager
    def held(self, s):
        """``with drive.held(s): ...`` frozen at s inside, released after."""
        self.freeze(s)
        try:
            yield self
        finally:
            self.release()

    # ------------------------------------------------------------ target
    def point(self, t):
        """(s_z [m], r_CL (3,) [m], unit tangent t_CL (3,)) of the target at time t [s].

        The last point is memoized by its time (reset by :meth:`freeze` and
        :meth:`release`), so :meth:`sync` writes the constraint's
        parameters once per time.
        """
        t = float(t)
        if t == self._point_t:
            return self._point
        if self.fast:
            p = contact_kernel.drive_point(t, self._breaks, self._coefs, self._frozen, self._frozen_s,
                              self._cl, self._cl_h, self._length, self._closed)
        else:
            s = self._frozen_s if self._frozen else float(self.drive_s(t))
            p = s, np.asarray(self.track.position(s), float), np.asarray(self.track.position(s, der=1), float)
        self._point_t, self._point = t, p
        return p

    # ------------------------------------------------------------ Exudyn
    def add_to(self, mbs, front_axle_node) -> int:
        """Add the drive constraint on ``front_axle_node``; returns its object number.

        The constraint is Exudyn's linear ``ObjectConnectorCoordinateVector``
        (no Python user function): t^T x - t^T r = 0 with the row t_CL and
        the offset t_CL^T r_CL as its parameters, which :meth:`sync` writes
        for the time of each step from the mbs's pre-step function (it gets
        the step's end time, the time at which the step's constraint
        equations are evaluated, also after a step reduction).
        """
        gnode = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        mg = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=gnode))
        mf = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=front_axle_node))
        n_node = len(mbs.GetNodeParameter(front_axle_node, "referenceCoordinates"))
        self._mbs = mbs
        self._row = np.zeros((1, n_node))
        self._synced = None
        self.object = int(mbs.AddObject(eii.ObjectConnectorCoordinateVector(
            markerNumbers=[mg, mf], scalingMarker0=np.zeros((1, 0)), scalingMarker1=self._row,
            offset=[0.0])))
        self.sync(0.0)

        def pre_step(mbs_, t):
            self.sync(t)
            return True

        self._pre_step = pre_step
        mbs.SetPreStepUserFunction(pre_step)
        return self.object

    @contextmanager
    def pre_step_off(self):
        """``with drive.pre_step_off(): ...`` the mbs's pre-step function
        removed inside (someone else calls :meth:`sync` each step:
        :class:`~coaster_exudyn.real.solver.NewtonStart`'s ``pre_step``),
        the drive's again after."""
        self._mbs.SetPreStepUserFunction(0)
        try:
            yield self
        finally:
            self._mbs.SetPreStepUserFunction(self._pre_step)

    def check_pre_step(self):
        """Raise if the mbs's pre-step function is no longer the drive's
        (something else replaced it: the target would stand still)."""
        f = self._mbs.GetPreStepUserFunction() if self._mbs is not None else None
        f = f.get("function") if isinstance(f, dict) else f
        if f is not self._pre_step:
            raise RuntimeError("the mbs's pre-step user function was replaced; the drive's "
                               "constraint needs it (coaster_exudyn.real.drive.Drive.add_to)")

    def sync(self, t):
        """Write the constraint's row t_CL^T and offset t_CL^T r_CL for time t [s].

        Exudyn hands the linear constraint the front axle node's total
        coordinates (as it did the user function this replaced), so
        ``scalingMarker1 q - offset`` is t_CL^T (x_fa - r_CL). Nothing is
        written when the target is the one already written.
        """
        if self.object is None:
            return
        p = self.point(t)
        if p is self._synced:
            return
        _s, r, tt = p
        self._row[0, 0], self._row[0, 1], self._row[0, 2] = tt[0], tt[1], tt[2]
        self._mbs.SetObjectParameter(self.object, "scalingMarker1", self._row)
        self._mbs.SetObjectParameter(self.object, "offset",
                                     [float(tt[0] * r[0] + tt[1] * r[1] + tt[2] * r[2])])
        self._synced = p

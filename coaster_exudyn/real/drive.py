"""The drive of the real system: the front axle held on the ideal ride.

One scalar constraint t_CL(s_z(t))^T (x_fa - r_CL(s_z(t))) = 0 on the front
axle node (``ObjectConnectorCoordinateVector``), so the front axle keeps its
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

from ..contact import kernel as K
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
        one call per constraint evaluation.
    """

    def __init__(self, track, drive_s):
        self.track = track
        self.drive_s = drive_s
        self._frozen = False
        self._frozen_s = 0.0
        self._point_t = None        # time of the memoized point (None: none)
        self._point = None
        self.object = None          # Exudyn object number once added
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

    def release(self):
        """Follow the prescribed s_z(t) again."""
        self._frozen = False
        self._point_t = None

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
        :meth:`release`): within a time step the solver evaluates the
        constraint and its Jacobian at one time several times (both per
        Newton iteration, 3-7 iterations), each time through the compiled
        call with its nine arguments. With the one reused
        Jacobian array a solver-only creep run took 0.79-0.89 of the CPU
        time of a fresh point and array per call (two interleaved runs).
        """
        t = float(t)
        if t == self._point_t:
            return self._point
        if self.fast:
            p = K.drive_point(t, self._breaks, self._coefs, self._frozen, self._frozen_s,
                              self._cl, self._cl_h, self._length, self._closed)
        else:
            s = self._frozen_s if self._frozen else float(self.drive_s(t))
            p = s, np.asarray(self.track.position(s), float), np.asarray(self.track.position(s, der=1), float)
        self._point_t, self._point = t, p
        return p

    # ------------------------------------------------------------ Exudyn
    def add_to(self, mbs, front_axle_node) -> int:
        """Add the drive constraint on ``front_axle_node``; returns its object number."""
        gnode = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        mg = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=gnode))
        mf = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=front_axle_node))
        point = self.point
        n_node = len(mbs.GetNodeParameter(front_axle_node, "referenceCoordinates"))
        # one Jacobian array, rewritten when the time changes: Exudyn copies
        # what the user function returns, so handing back the same array is safe
        jac = np.zeros((1, n_node))
        jac_t = [None]

        def drive_constraint(mbs_, t, item, q, q_t, velocityLevel):
            _, r, tt = point(t)
            # MarkerNodeCoordinates hands the constraint the node's *total*
            # coordinates (measured: unlike GenericODE2, which gets displacements)
            return [float(tt[0] * (q[0] - r[0]) + tt[1] * (q[1] - r[1]) + tt[2] * (q[2] - r[2]))]

        def drive_jac(mbs_, t, item, q, q_t, velocityLevel):
            p = point(t)
            if jac_t[0] is not p:
                tt = p[2]
                jac[0, 0], jac[0, 1], jac[0, 2] = tt[0], tt[1], tt[2]
                jac_t[0] = p
            return jac

        self.object = int(mbs.AddObject(eii.ObjectConnectorCoordinateVector(
            markerNumbers=[mg, mf], scalingMarker0=np.zeros((1, 1)),
            constraintUserFunction=drive_constraint, jacobianUserFunction=drive_jac)))
        return self.object

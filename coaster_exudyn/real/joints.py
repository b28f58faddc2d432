"""The joints of the real system (paper sect. 2.2, Fig. 1).

- each car hangs on the body ahead by a spherical joint at the hitch
  (:func:`add_hitches`);
- each car bogie sits on a kingpin: an ``ObjectJointGeneric`` that locks the
  translations and the relative rotation about the bogie's x axis, leaving
  yaw about the car's z axis and pitch about the bogie's y axis free (with
  the bogie's marker first, Exudyn's constraint y_0^T z_1 = 0 is
  y_bogie^T z_car = 0: a Cardan joint, yaw then pitch); with the front axle's
  pitch joint, its left bogie sits on a revolute joint about the bogie's y
  axis (:func:`add_kingpins`).
"""
from __future__ import annotations

import exudyn.itemInterface as eii
import numpy as np

from .bodies import Bodies, InitialState

KINGPIN_AXES = [1, 1, 1, 1, 0, 0]
"""Constrained axes of a car kingpin: translations and roll locked, yaw and pitch free."""
PITCH_AXES = [1, 1, 1, 1, 0, 1]
"""Constrained axes of the front axle's pitch joint: only the bogie's y rotation free."""


def add_hitches(mbs, train, init: InitialState, bodies: Bodies) -> list:
    """Spherical joints at the hitches (world positions from the ideal state);
    returns their object numbers, car 1 first."""
    sph = []
    car = train.car
    prev_body, prev_state, prev_hitch = bodies.front_axle_body, init.front_axle, train.front_axle.rear_hitch
    for i in range(train.n_cars):
        p_world = prev_state.position + prev_state.rotation @ np.asarray(prev_hitch, float)
        m0 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=prev_body, localPosition=list(map(float, prev_hitch))))
        st = init.cars[i]
        local = st.rotation.T @ (p_world - st.position)
        m1 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=bodies.car_bodies[i],
                                                  localPosition=list(map(float, local))))
        sph.append(int(mbs.AddObject(eii.ObjectJointSpherical(markerNumbers=[m0, m1]))))
        prev_body, prev_state, prev_hitch = bodies.car_bodies[i], st, car.rear_hitch
    return sph


def add_kingpins(mbs, train, bodies: Bodies) -> list:
    """Kingpins (marker 0 on the bogie, its y axis; marker 1 on the carrier,
    its z axis) and the front axle's pitch joint if its left bogie is a body;
    returns their object numbers, the pitch joint first."""
    car = train.car
    carriers = []
    if bodies.front_bogie_bodies:
        carriers.append((bodies.front_axle_body, train.front_axle.kingpins, bodies.front_bogie_bodies,
                         PITCH_AXES))
    carriers += [(bodies.car_bodies[i], car.kingpins, bodies.bogie_bodies[2 * i:2 * i + 2], KINGPIN_AXES)
                 for i in range(train.n_cars)]
    kp = []
    for carrier, kingpins, bogies, axes in carriers:
        for si, bb in enumerate(bogies):
            mb = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=bb, localPosition=[0.0, 0.0, 0.0]))
            mc = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=carrier,
                                                   localPosition=list(map(float, kingpins[si]))))
            kp.append(int(mbs.AddObject(eii.ObjectJointGeneric(
                markerNumbers=[mb, mc], constrainedAxes=axes))))
    return kp

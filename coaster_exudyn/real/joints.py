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

import exudyn as exu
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


def joint_labels(handles) -> list:
    """Names of the joints, in :func:`joint_violations` order: the hitches
    ("hitch of car 1" ...), the front axle's pitch joint if its left bogie
    is a body, then the car kingpins, left and right bogie of each car
    ("kingpin car 1 left bogie" ..., the order of
    :func:`~coaster_exudyn.real.joints.add_kingpins`)."""
    labels = [f"hitch of car {i + 1}" for i in range(len(handles.spherical_joints))]
    n_pitch = len(handles.front_bogie_bodies)
    labels += ["front axle left-bogie pitch joint"] * n_pitch
    labels += [f"kingpin car {k // 2 + 1} {('left', 'right')[k % 2]} bogie"
               for k in range(len(handles.kingpin_joints) - n_pitch)]
    return labels


def _locked_rotation_residual(axes, A0, A1) -> float:
    """Largest |residual| [-] (the sine of the angle error) of Exudyn's
    rotation constraints of an ``ObjectJointGeneric`` with ``constrainedAxes``
    ``axes`` between marker frames A0, A1 (columns: marker axes in world),
    for the two kinds :mod:`~coaster_exudyn.real.joints` builds (Exudyn
    1.13.6, CObjectJointGeneric): one rotation locked (a universal joint,
    free axes f1 < f2): A0 e_f1 . A1 e_f2; two locked (a revolute joint,
    free axis f): A0 e_f . A1 e_l for both locked l."""
    free = [i for i in range(3) if not axes[3 + i]]
    locked = [i for i in range(3) if axes[3 + i]]
    if len(free) == 2:
        return float(abs(A0[:, free[0]] @ A1[:, free[1]]))
    if len(free) == 1:
        return float(max(abs(A0[:, free[0]] @ A1[:, lk]) for lk in locked))
    raise ValueError(f"constrainedAxes {list(axes)}: not a kingpin or pitch joint")


def joint_violations(mbs, handles, configuration=exu.ConfigurationType.Initial):
    """Violations of each joint's constraints in ``configuration`` (hitches,
    then kingpins, :func:`joint_labels` order): (distance [m] between the
    joint's two markers, largest residual [-] of its locked rotations:
    about the angle error [rad] for small ones; 0 for the spherical
    hitches). Both are zero where the joints hold; a start configuration far
    from zero is a bad initial state (a body placed or rotated off the ideal
    one), which no settle can repair."""
    pos = exu.OutputVariableType.Position
    rot = exu.OutputVariableType.RotationMatrix

    def out(m, kind):
        return np.asarray(mbs.GetMarkerOutput(m, kind, configuration=configuration), float)

    gaps, angles = [], []
    for obj in handles.spherical_joints:
        m0, m1 = mbs.GetObject(obj)["markerNumbers"]
        gaps.append(float(np.linalg.norm(out(m1, pos) - out(m0, pos))))
        angles.append(0.0)
    for obj in handles.kingpin_joints:
        item = mbs.GetObject(obj)
        m0, m1 = item["markerNumbers"]
        gaps.append(float(np.linalg.norm(out(m1, pos) - out(m0, pos))))
        A0 = out(m0, rot).reshape(3, 3) @ np.asarray(item["rotationMarker0"], float)
        A1 = out(m1, rot).reshape(3, 3) @ np.asarray(item["rotationMarker1"], float)
        angles.append(_locked_rotation_residual(list(item["constrainedAxes"]), A0, A1))
    return np.array(gaps), np.array(angles)


def joint_violation_phrase(mbs, handles):
    """The start configuration's (a failed settle's) largest joint
    violations, in distance [mm] and in locked rotation [rad], with their
    joints, as a phrase for the error message."""
    try:
        gaps, angles = joint_violations(mbs, handles)
    except Exception as exc:  # pragma: no cover - the message must not fail
        return f"(joint violations not computed: {exc})"
    if not len(gaps):
        return "no joints"
    labels = joint_labels(handles)
    j, k = int(np.argmax(gaps)), int(np.argmax(angles))
    return (f"largest joint violation of the start configuration {1e3 * gaps[j]:.1f} mm "
            f"({labels[j]}), in rotation {angles[k]:.3g} rad ({labels[k]})")

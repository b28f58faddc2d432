"""Guide-wheel squeeze of a car's rigid axle in curves (ideal configuration).

Why the side wheels squeeze
---------------------------
A car of the paper's train (Zamora Agusti and Kecskemethy, "Self-excitability
of roller coaster trains along spatial trajectories", sec. 2.1) hangs on
the body ahead by its front hitch and rests, at its central point p_c on the
centerline, on a left and a right bogie whose kingpins sit on one rigid
axle, gauge apart along the car's y axis. In a curve of plan radius R the
car's x axis is a chord from p_c to the hitch, yawed against the track
tangent at p_c by about alpha = L_h / (2 R) (L_h the hitch distance, 2.15 m
for the default car). The axle is then not radial, and along it the two
rails lie gauge / cos(alpha) apart: the bogies (free in yaw and pitch, rigid
in the lateral direction) hold their rail points inboard of both rails by
gauge (1 / cos alpha - 1) / 2 each, and the guide (side) wheels, outboard of
the rails, overlap them by that amount in sum

    delta_sq = gauge (1 / cos alpha - 1) ~ gauge alpha^2 / 2,

1.4 mm for the default car on the demo's R 21 m plan radius and 2.8 mm on
R 15 m, besides the guide wheels' own preload delta_0. A real train has the
same geometry; its guide-wheel mounts (the polyurethane tyre and the
absorber of eq. (2)) take the squeeze as load, and that load rolls. The
front axle has no squeeze: it is held on the track frame at s_z, its
kingpins on the rails exactly.

What this module gives
----------------------
:func:`side_wheel_squeeze` measures delta_sq per car from the ideal
kinematics (the lateral offsets of both bogies' rail points from their rail
axes, so it holds on any track, banked or twisted, not only on circles), and
:func:`squeeze_side_load` the extra guide-wheel load it makes with the
absorbers' stiffness k and preload delta_0 (a negative delta_0 is a
clearance): with the car centred between the rails, each of the 2 x 2 guide
wheels of a car's axle is compressed by delta_0 + delta_sq / 2. The ideal
ride (:mod:`coaster_exudyn.ideal.dynamics`) adds the rolling resistance of
that load; the real system has it by its contact law. ``tests/
test_ideal_guidance.py`` checks the analytic circle value and the real
system's settled guide-wheel forces against it.
"""
from __future__ import annotations

import numpy as np


def side_wheel_squeeze(track, train, kin) -> np.ndarray:
    """Overlap of the guide wheels with the rails per car axle [m], (N, n_cars).

    Parameters
    ----------
    track : Track
    train : Train
    kin : KinematicsSolution
        Ideal configuration at N stations.

    Returns
    -------
    delta_sq : (N, n_cars) float
        u_right - u_left with u the offset of a bogie's rail point from its
        rail axis along the track's b (left) axis at the bogie's corrected
        station s*: positive when the rails lie farther apart along the axle
        than the bogies hold them (the guide wheels, outboard of the rails,
        are squeezed), negative for a gap.
    """
    out = np.empty((len(kin.s_z), train.n_cars))
    for c in range(train.n_cars):
        u = []
        for si, side in enumerate(("left", "right")):
            k = 3 * (c + 1) + 1 + si
            rail_point = np.asarray(train.bogie_types[side].rail_point, float)
            rp = kin.body_position[:, k] + np.einsum("nij,j->ni", kin.body_rotation[:, k],
                                                     rail_point)
            s = track.wrap(kin.s_star[:, c, si]) if track.closed else kin.s_star[:, c, si]
            r = np.asarray(track.rail_axis(s, side), float)
            b = np.asarray(track.frame(s), float)[..., :, 1]
            u.append(np.einsum("ni,ni->n", rp - r, b))
        out[:, c] = u[1] - u[0]
    return out


def squeeze_side_load(delta_sq, k, delta_0) -> np.ndarray:
    """Guide-wheel load of one car axle from the squeeze, beyond the preload [N].

    Parameters
    ----------
    delta_sq : array
        Squeeze of the axle [m] (:func:`side_wheel_squeeze`).
    k : float
        Guide-wheel absorber stiffness [N/m] (eq. 2).
    delta_0 : float
        Guide-wheel preload [m] (negative: clearance).

    Returns
    -------
    load : array [N]
        Sum over the axle's four guide wheels of k max(delta_0 + delta_sq / 2, 0)
        minus the preload load 4 k max(delta_0, 0) the ride already counts.
    """
    d = np.asarray(delta_sq, float)
    return 4.0 * k * (np.maximum(delta_0 + 0.5 * d, 0.0) - max(delta_0, 0.0))

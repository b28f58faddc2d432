"""The frozen map's missing terms: the d'Alembert load of the frame that follows the ride.

:func:`coaster_exudyn.real.linearize.linearize_at` settles the train under
the moving train's loads m (g - a_cm) (``loads="dalembert"``), then puts
gravity back and linearizes. The wheel and joint forces of that state
balance the inertial load -m a_cm, but the load itself, and with it its
dependence on the configuration, is not in K. On a steady curve the
train is at rest in a frame rotating at Omega = v / R about the curve's
axis; there the inertial load is the centrifugal field
m Omega x ((r - c) x Omega), which depends on where each body's centre of
mass is: a body whose centre of mass lies off its pivot is a pendulum in
that field (a follower, position-dependent load). Its stiffness is the
Hessian of the centrifugal potential of each rigid body,

    V_c(q) = -1/2 m |omega x (r_cm(q) - c)|^2 - 1/2 omega^T R(q) J R(q)^T omega,

(omega the body's angular velocity in the ideal motion, c the nearest point
of its instantaneous screw axis, c = r_cm + omega x v_cm / |omega|^2, so
omega x (omega x (r_cm - c)) is the centripetal part of a_cm; J about the
centre of mass), and the Coriolis forces of that frame add the gyroscopic
damping 2 m J_cm^T [omega x] J_cm on each body's centre of mass (J_cm the
Jacobian of r_cm). On a steady circle this is exact; along a general ride
each body's own osculating rotation is used (the alpha x r part of the
field and the frame's translation are left out). Measured on the demo
track's turnaround transition (s = 300 m on the track before issue 25's
change moved it to 302-308 m; docs/stability.md) the osculating
rotation is not a valid ride frame: a body's angular velocity holds the
bank's roll rate, and with the terms a soft bogie roll diverges that the
frozen map kept oscillatory. Use them on steady curves (constant curvature
and bank).

Measured (default train, ``Track.circle(30)``, s_z = 50 m, 20 m/s, 1.36 g,
no creep; docs/stability.md): the frozen map's positive real eigenvalue
+0.167 1/s is car 2's right bogie yawing about its kingpin (J_zz 3.78 kg m^2),
whose frozen yaw stiffness is -0.106 N m/rad (sigma = sqrt(0.106 / 3.78));
the bogie's centre of mass lies 0.01 m off the kingpin axis, and the
centrifugal pendulum stiffness m (v^2 / R) d = 83 kg x 13.3 m/s^2 x 0.01 m
= 11 N m/rad is 100 times larger and of the stabilizing sign. With these
terms no eigenvalue is positive and the bogie yaw is a 0.27 Hz undamped
oscillation (1.686 rad/s; sqrt((k + m (v^2/R) d) / J) = 1.70), which a
stationary ride on the circle shows to 0.1 % (0.26855 Hz against 0.26834,
tests/test_stability_circle.py). With creep forces a slower divergence of
the same bogie remains at 20 m/s, +0.030 1/s (frozen: +0.102); it is not in
the time domain: the linearized state (normal-contact settle) is not the
ride's, whose creep forces yaw that bogie until a guide wheel touches, and
linearized at the ride's own state
(:func:`coaster_exudyn.stability.circle.steady_state_linearization`) no
eigenvalue is near zero.

Units: K_c [N/m, N, N m] and D_c [N s/m, ...] on the ODE2 coordinates of
the nodes (3 positions, 4 Euler parameters each).
"""
from __future__ import annotations

import numpy as np

HESSIAN_STEP = 1e-5
"""Central-difference step [m or -] of the Hessian of V_c: V_c is a
polynomial of degree 4 in the Euler parameters and 2 in the positions, so the
truncation error is step^2 times its fourth derivatives (~1e-10 relative),
round-off ~ eps |V_c| / step^2 (~1e-6 of m Omega^2 R^2 / step^2 x step^2)."""

OMEGA_MIN = 1e-9
"""Angular speed [rad/s] below which a body gets no terms (a straight)."""


def _rotation(ep):
    """Rotation matrix of Euler parameters (p0, p1, p2, p3) in the quadratic
    form of exudyn.rigidBodyUtilities.EulerParameters2RotationMatrix
    (diagonal 1 - 2 (p_j^2 + p_k^2)). Off the unit sphere the forms of R(p)
    differ, and so does the Hessian along the sphere's tangent by a multiple
    of the norm constraint's curvature; the probe of the module doc used this
    form with the norm constraints' multipliers in K_g."""
    p0, p1, p2, p3 = ep
    return np.array([
        [1.0 - 2.0 * (p2 * p2 + p3 * p3), 2.0 * (p1 * p2 - p0 * p3), 2.0 * (p1 * p3 + p0 * p2)],
        [2.0 * (p1 * p2 + p0 * p3), 1.0 - 2.0 * (p1 * p1 + p3 * p3), 2.0 * (p2 * p3 - p0 * p1)],
        [2.0 * (p1 * p3 - p0 * p2), 2.0 * (p2 * p3 + p0 * p1), 1.0 - 2.0 * (p1 * p1 + p2 * p2)]])


def centrifugal_potential(x, mass, com, J, omega, center) -> float:
    """V_c [J] of one rigid body at node coordinates x = (position, Euler parameters) (module doc)."""
    x = np.asarray(x, float)
    R = _rotation(x[3:7])
    r = x[:3] + R @ np.asarray(com, float) - np.asarray(center, float)
    w = np.asarray(omega, float)
    u = np.cross(w, r)
    return float(-0.5 * mass * u @ u - 0.5 * w @ R @ np.asarray(J, float) @ R.T @ w)


def screw_axis_point(r_cm, v_cm, omega):
    """The point c of the instantaneous screw axis nearest to r_cm [m]."""
    w = np.asarray(omega, float)
    return np.asarray(r_cm, float) + np.cross(w, np.asarray(v_cm, float)) / float(w @ w)


def body_terms(x, mass, com, J, omega, center, step=HESSIAN_STEP):
    """(K_c, D_c, Q_c) of one body: the Hessian of V_c on the unit sphere of
    the Euler parameters (7 x 7), the Coriolis damping (7 x 7) and the
    generalized centrifugal force -grad V_c (7,)."""
    x = np.asarray(x, float)
    f = lambda y: centrifugal_potential(y, mass, com, J, omega, center)   # noqa: E731
    E = np.eye(7) * step
    H = np.zeros((7, 7))
    g = np.zeros(7)
    for a in range(7):
        g[a] = (f(x + E[a]) - f(x - E[a])) / (2 * step)
        for b in range(a, 7):
            H[a, b] = H[b, a] = (f(x + E[a] + E[b]) - f(x + E[a] - E[b]) - f(x - E[a] + E[b])
                                 + f(x - E[a] - E[b])) / (4 * step * step)
    # the curvature of the unit sphere |p| = 1: along a tangent t of the Euler
    # parameters p the second derivative of V_c on the sphere is
    # t^T H t - (grad V_c . p) |t|^2 (a great circle has p'' = -|t|^2 p);
    # Exudyn's generalized forces of moments and offset points are tangent
    # (G^T tau, G p = 0), so this is the stiffness that belongs to them
    e = x[3:7]
    H[3:7, 3:7] -= float(g[3:7] @ e) / float(e @ e) * np.eye(4)
    tangent = np.eye(4) - np.outer(e, e) / float(e @ e)
    com = np.asarray(com, float)
    Jc = np.zeros((3, 7))
    for a in range(7):
        Jc[:, a] = (_rotation(x[3:7] + E[a, 3:7]) - _rotation(x[3:7] - E[a, 3:7])) @ com / (2 * step) \
            + E[a, :3] / step
    Jc[:, 3:7] = Jc[:, 3:7] @ tangent
    w = np.asarray(omega, float)
    W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    return H, 2.0 * mass * Jc.T @ W @ Jc, -g


def ride_frame_terms(mbs, handles, *, coriolis=True, step=HESSIAN_STEP):
    """K_c and D_c (n_ode2 x n_ode2) of every rigid body of a built real system.

    The configuration is Exudyn's initial one (reference + initial
    coordinates: after ``RealRun.settle``), omega and the screw axis from
    each body's ideal state (``handles.body_states``).

    Returns
    -------
    K_c, D_c : numpy.ndarray
    info : dict
        ``max_force`` [N]: the largest centrifugal force m |omega x (omega x (r_cm - c))|.

    The rotation columns of K_c and D_c act on tangents of the unit sphere
    (the null-space basis of the constraint elimination spans them).
    """
    import exudyn as exu
    sd = mbs.systemData
    q = (np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Reference), float)
         + np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial), float))
    n = len(q)
    K_c, D_c = np.zeros((n, n)), np.zeros((n, n))
    max_force = 0.0
    for node, (m, com, J), st in zip(handles.body_nodes, handles.body_props, handles.body_states):
        w = np.asarray(st.omega, float)
        if np.linalg.norm(w) < OMEGA_MIN:
            continue
        arm = np.asarray(st.rotation, float) @ np.asarray(com, float)
        r_cm = np.asarray(st.position, float) + arm
        v_cm = np.asarray(st.velocity, float) + np.cross(w, arm)
        c = screw_axis_point(r_cm, v_cm, w)
        i0 = int(mbs.GetNodeODE2Index(node))
        idx = np.arange(i0, i0 + 7)
        H, G, _ = body_terms(q[idx], m, com, J, w, c, step)
        K_c[np.ix_(idx, idx)] += H
        if coriolis:
            D_c[np.ix_(idx, idx)] += G
        max_force = max(max_force, float(m * np.linalg.norm(np.cross(w, np.cross(w, r_cm - c)))))
    return K_c, D_c, dict(max_force=max_force)


def ride_frame_terms_of(coriolis=True):
    """The ``frame_terms`` of :func:`~coaster_exudyn.real.linearize.linearize_at`
    that add the ride frame's centrifugal stiffness and (with ``coriolis``)
    its Coriolis damping (:func:`ride_frame_terms`)."""
    def terms(mbs, handles):
        K_c, D_c, info = ride_frame_terms(mbs, handles, coriolis=coriolis)
        return K_c, D_c, dict(ride_frame=True, coriolis=bool(coriolis),
                              max_centrifugal_force=info["max_force"])
    return terms


def linearize_in_ride_frame(track, train, s_z, v, a=0.0, tangential=None, options=None, *,
                            coriolis=True, geometric_stiffness=True, kin=None):
    """:func:`~coaster_exudyn.real.linearize.linearize_at` (settled under the
    d'Alembert loads) with the ride frame's terms added: K + K_g + K_c,
    D + D_c (:func:`ride_frame_terms`). ``lin.info`` has ``ride_frame =
    True``, ``coriolis`` and ``max_centrifugal_force`` [N]."""
    from .linearize import linearize_at
    return linearize_at(track, train, s_z, v, a, tangential=tangential, options=options,
                        settle=True, loads="dalembert", geometric_stiffness=geometric_stiffness,
                        kin=kin, frame_terms=ride_frame_terms_of(coriolis))


def ride_frame_map(track, train, ride, s_stations, tangential=None, *, options=None, details=None,
                   coriolis=True, **kw):
    """:func:`~coaster_exudyn.real.linearize.stability_along_track` with the
    ride frame's terms at each station (:func:`linearize_in_ride_frame`): (s,
    least zeta, its frequency [Hz]). Along a general ride each body's
    osculating rotation stands for the ride frame (module doc)."""
    from .linearize import stability_along_track
    return stability_along_track(track, train, ride, s_stations, tangential, options=options,
                                 details=details, settle=True, loads="dalembert",
                                 frame_terms=ride_frame_terms_of(coriolis), **kw)

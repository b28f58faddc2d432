"""The start of a run: velocities and accelerations consistent with the ideal motion.

After the settle (:mod:`~coaster_exudyn.real.statics`) the bodies sit in
their deflected configuration. :func:`transported_velocities` carries the
ideal velocities onto it, :func:`project_velocities` makes them satisfy
every velocity constraint, and :func:`set_initial_accelerations` takes the
initial accelerations from the ideal motion. Each step removed a start
transient (0.8 g, 4.8 g; tests/test_real_start.py).
"""
from __future__ import annotations

import exudyn as exu
import numpy as np

from ..contact import kernel as contact_kernel


def _ep_G(p):
    """G(p) (3, 4) with omega = G(p) p_t for Euler parameters (world frame),
    the kernel's :func:`~coaster_exudyn.contact.kernel.ep_G` as an array."""
    return np.array(contact_kernel.ep_G(float(p[0]), float(p[1]), float(p[2]), float(p[3]))).reshape(3, 4)


def transported_velocities(mbs, handles, q0, q1, v0):
    """Velocities of the settled configuration moving with the ideal motion.

    The ideal velocities belong to the ideal configuration. Imposed on the
    settled one (every body shifted by its deflection u, up to ~7 mm under
    5 g), they violate the velocity level of the joints and the drive by
    omega x u (0.01 m/s at 1 rad/s of pitch rate in a pull-out), which the
    integrator takes up as an impulse: a start spike growing like 1/step.
    Here each body keeps its ideal angular velocity omega and gets
    v = v_ideal + omega x u, i.e. the deflected train is carried along
    rigidly by the ideal motion; Euler-parameter rates follow from the
    settled parameters, p_t = G(p)^T omega / 4.
    """
    qt = v0.copy()
    for node in handles.body_nodes:
        o = mbs.GetNodeODE2Index(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
        p_ideal = ref[3:7] + q0[o + 3:o + 7]
        omega = _ep_G(p_ideal) @ v0[o + 3:o + 7]
        u = q1[o:o + 3] - q0[o:o + 3]
        qt[o:o + 3] = v0[o:o + 3] + np.cross(omega, u)
        p = ref[3:7] + q1[o + 3:o + 7]
        qt[o + 3:o + 7] = _ep_G(p).T @ omega / 4.0
    return qt


def project_velocities(mbs, handles):
    """Make the initial velocities satisfy every velocity constraint exactly.

    The transported velocities (:func:`transported_velocities`) still leave
    (omega_A - omega_B) x u at each joint between bodies A and B whose ideal
    angular velocities differ (a bogie pitching against its car in a
    curvature transition), again an impulse at the start. The smallest
    correction dq_t with C_q (q_t - dq_t) + C_t = 0 is
    dq_t = C_q^T (C_q C_q^T)^-1 (C_q q_t + C_t), with C_q from Exudyn's
    linearization and C_t nonzero only for the rheonomic drive constraint
    (by a forward difference in time). Returns the largest |dq_t|.
    """
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.staticSolver.verboseMode = 0
    out = mbs.ComputeLinearizedSystem(ss, projectIntoConstraintNullspace=False,
                                      returnConstraintJacobian=True)
    C = np.array(out[3], float).T
    if C.size == 0:
        return 0.0
    qt = np.array(sd.GetODE2Coordinates_t(configuration=init))
    q = np.array(sd.GetODE2Coordinates(configuration=init))
    node = handles.front_axle_node
    o = mbs.GetNodeODE2Index(node)
    x = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)[:3] + q[o:o + 3]
    eps = 1e-6

    def drive_c(t):
        _s, r, tt = handles.drive.point(t)
        return float(np.dot(tt, x - np.asarray(r)))

    Ct = np.zeros(C.shape[0])
    ae = int(sd.GetObjectLTGAE(handles.drive_object)[0])
    Ct[ae] = (drive_c(eps) - drive_c(0.0)) / eps
    residual = C @ qt + Ct
    dq = C.T @ np.linalg.lstsq(C @ C.T, residual, rcond=None)[0]
    sd.SetODE2Coordinates_t(qt - dq, configuration=init)
    return float(np.abs(dq).max())


def set_initial_accelerations(mbs, handles):
    """Initial accelerations of the rigid bodies from the ideal motion.

    Exudyn's start of generalized-alpha computes initial accelerations from
    the equations of motion, which does not see the drive's prescribed
    acceleration (its rheonomic constraint is given on position level only):
    the run then starts with the settled state's zero longitudinal
    acceleration and catches up over ~50 ms (0.8 g on the first drop). Here
    q_tt is set from the ideal body accelerations instead: translation from
    the origin's acceleration, Euler parameters from
    p_tt = G^T alpha / 4 - |p_t|^2 p (G G^T = 4 I, G p = 0, p^T p = 1).
    Rolling coordinates start with zero spin acceleration. Returns False
    (nothing set) if a body has no ideal acceleration.
    """
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    qtt = np.array(sd.GetODE2Coordinates_tt(configuration=init))
    qt = np.array(sd.GetODE2Coordinates_t(configuration=init))
    q = np.array(sd.GetODE2Coordinates(configuration=init))
    for node, st in zip(handles.body_nodes, handles.body_states):
        if st.acceleration is None or st.alpha is None:
            return False
        o = mbs.GetNodeODE2Index(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
        p = ref[3:7] + q[o + 3:o + 7]
        pt = qt[o + 3:o + 7]
        qtt[o:o + 3] = st.acceleration
        qtt[o + 3:o + 7] = _ep_G(p).T @ st.alpha / 4.0 - (pt @ pt) * p
    sd.SetODE2Coordinates_tt(qtt, configuration=init)
    return True

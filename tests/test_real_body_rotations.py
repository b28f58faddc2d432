"""Every rigid body of the real system starts at its ideal rotation, also
where the train heads along -x (half-turn rotations), and the settle works
there (coaster_exudyn.real.bodies.euler_parameters)."""
from __future__ import annotations

import warnings

import exudyn as exu
import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.contact.normal import RUNNING
from coaster_exudyn.real.bodies import euler_parameters
from coaster_exudyn.real.run import RealRun


def _rot(axis, angle):
    """Rotation matrix of ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    S = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * S + (1.0 - np.cos(angle)) * S @ S


def _ep_error(p, R):
    return np.abs(np.array(contact_kernel.ep_rotation(*p)).reshape(3, 3) - R).max()


def test_euler_parameters_of_every_rotation():
    # half turns (tr R = -1: a body heading along -x on an unbanked track is
    # Rz(pi) Ry(theta)), near half turns, and random rotations: reproduced to
    # round-off. Exudyn's RotationMatrix2EulerParameters (1.13.6) divides by
    # 2 (1 + tr R)^(1/2) unless |1 + tr R| <= 1e-15 and got up to 1.99 wrong
    # in R for the ideal configurations of the demo track (bodies.py)
    rng = np.random.default_rng(7)
    mats = [_rot([0, 0, 1], np.pi) @ _rot([0, 1, 0], th) for th in np.linspace(-1.5, 1.5, 601)]
    mats += [_rot(rng.normal(size=3), np.pi - d) for d in (0.0, 1e-12, 1e-9, 1e-6) for _ in range(50)]
    mats += [_rot(rng.normal(size=3), rng.uniform(0.0, np.pi)) for _ in range(2000)]
    worst = 0.0
    for R in mats:
        p = euler_parameters(R)
        assert abs(p @ p - 1.0) < 1e-15
        worst = max(worst, _ep_error(p, R))
    assert worst < 1e-14          # measured 1.0e-15
    # the main branch keeps Exudyn's sign convention (p0 > 0)
    assert euler_parameters(_rot([1, 2, 3], 0.3))[0] > 0.0


def _node_rotation_errors(run):
    """Largest |R(node) - R(ideal)| per body of a built run, at the start."""
    mbs, h = run.mbs, run.handles
    init = exu.ConfigurationType.Initial
    out = []
    for node, st in zip(h.body_nodes, h.body_states):
        R = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix,
                                         configuration=init), float).reshape(3, 3)
        out.append(np.abs(R - st.rotation).max())
    return np.array(out)


# stations of the demo track where a body started wrong before (1 m scan of
# the lap, single-station kinematics as a run uses them; the long train at
# 35 stations in the stretches heading along -x, the default train at
# s = 539 m). Measured |R(node) - R(ideal)| before: 465 m car 6 0.97;
# 500 m car 4 0.96; 880 m car 6 1.76; default 539 m car 3's bogies 0.93.
@pytest.mark.parametrize("which, s", [("long", 465.0), ("long", 500.0), ("long", 880.0),
                                      ("default", 539.0)])
def test_bodies_start_at_their_ideal_rotation(which, s, train, long_train, demo_track):
    tr = long_train if which == "long" else train
    run = RealRun.at_station(demo_track, tr, s, 10.0).build()
    err = _node_rotation_errors(run)
    assert err.max() < 1e-12, f"body {int(err.argmax())} starts {err.max():.3g} off its ideal rotation"


def test_long_train_settles_statically_at_465(long_train, demo_track):
    # the reported failure: at s = 465 m (the valley before the airtime hill,
    # heading along -x) car 6 started rotated (Exudyn's conversion of a half
    # turn, 1 + tr R = -1.1e-15), its front hitch 2.6 m and its kingpins 0.5 m
    # off their joints; the static solve diverged (first Newton step 2.1 m),
    # the relaxation failed ('matrix is not factorized'). Now the static
    # solve converges and the wheels carry the statics: measured
    # running-wheel deflections 0.3-2.4 mm (valley, 10 m/s: ~1.3 g)
    run = RealRun.at_station(demo_track, long_train, 465.0, 10.0).build()
    with warnings.catch_warnings():
        warnings.simplefilter("error")       # no fallback to the relaxation
        run.settle()
    assert run.settle_method == "static"
    c = run.handles.contact
    sd = run.mbs.systemData
    ltg = np.asarray(sd.GetObjectLTGODE2(run.handles.contact_object), int)
    init = exu.ConfigurationType.Initial
    c.forces(np.asarray(sd.GetODE2Coordinates(configuration=init))[ltg],
             np.asarray(sd.GetODE2Coordinates_t(configuration=init))[ltg])
    running = c.wheel_links[:, contact_kernel.WHEEL_LINK_TYPE] == RUNNING
    delta = c.diag[running, contact_kernel.D_DELTA]
    assert np.all(delta > 0.0) and delta.max() < 4e-3

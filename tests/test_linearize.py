"""Frozen-configuration linearization of the real system (GitHub issue 6, part 5).

Tier 1: the procedure (Exudyn's linearization, geometric stiffness,
null-space projection, eigen-analysis with rigid-mode skipping) against
systems with a known answer built in Exudyn itself. Tier 2: the train
standing on a straight against the quarter-car estimate, and the moving
state (creep damping ~ 1/v must be in D).
"""
from __future__ import annotations

import numpy as np
import pytest
import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.rigidBodyUtilities import RigidBodyInertia
from scipy import linalg

from coaster_exudyn import G0
from coaster_exudyn.analysis.stability import modal_damping
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.linearize import (constraint_nullspace, exudyn_linearization,
                                           linearize_at)

# The mode counts and frequencies below are those of the paper's rigid front
# axle (mirror-symmetric); with the train files' default pitch joint on the
# left bogie the moving state has one rigid mode fewer (measured 63 of 64:
# one more upstop spin held after settling)
RIGID_FRONT_AXLE = RealOptions(front_axle_bogie_pitch=False)


def _project(M, D, K, C, K_g):
    N = constraint_nullspace(C)
    return N @ M @ N.T, N @ D @ N.T, N @ (K + K_g) @ N.T


def test_rigid_body_on_cartesian_springs_gives_known_modes():
    """m on k_i, d_i to ground: w_i = sqrt(k_i/m), zeta_i = d_i / (2 sqrt(k_i m)).

    An Euler-parameter rigid body (7 coordinates, 1 norm constraint, so the
    projection is exercised) whose 3 rotations have no stiffness: 3 double
    zero eigenvalues that the rigid-mode threshold must skip.
    """
    m = 12.0
    k = np.array([1.0e4, 4.0e4, 9.0e4])
    d = np.array([20.0, 50.0, 300.0])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.CreateGround()
    body = mbs.CreateRigidBody(
        inertia=RigidBodyInertia(mass=m, inertiaTensor=np.diag([0.3, 0.4, 0.5])),
        referencePosition=[0.5, -0.2, 1.0], nodeType=exu.NodeType.RotationEulerParameters)
    m0 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.5, -0.2, 1.0]))
    m1 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[m0, m1], stiffness=list(k), damping=list(d)))
    mbs.Assemble()
    M, K, D, C, K_g = exudyn_linearization(mbs)
    assert C.shape == (1, 7)
    Mr, Dr, Kr = _project(M, D, K, C, K_g)
    assert Mr.shape == (6, 6)
    md = modal_damping(M=Mr, D=Dr, K=Kr)
    assert md.n_rigid == 6
    order = np.argsort(md.natural_frequency_hz)
    w = 2 * np.pi * md.natural_frequency_hz[order]
    # exact linear system: only round-off (1e-12 relative) separates them
    np.testing.assert_allclose(w, np.sqrt(k / m), rtol=1e-9)
    np.testing.assert_allclose(md.zeta[order], d / (2 * np.sqrt(k * m)), rtol=1e-9)


def test_pendulum_needs_the_geometric_stiffness():
    """Rigid body on a spherical joint under gravity: w^2 = m g L / (m L^2 + J).

    Exudyn's own linearization has no d(C_q^T lambda)/dq and gives w = 0 here:
    the whole stiffness is that term, so its sign and size are tested.
    """
    m, L, J, g = 2.0, 0.8, 0.05, 9.81
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.CreateGround()
    body = mbs.CreateRigidBody(
        inertia=RigidBodyInertia(mass=m, inertiaTensor=np.diag([J, J, 0.02])),
        referencePosition=[0.0, 0.0, -L], gravity=[0.0, 0.0, -g],
        nodeType=exu.NodeType.RotationEulerParameters)
    mbs.CreateSphericalJoint(itemNumbers=[ground, body], position=[0.0, 0.0, 0.0],
                             useGlobalFrame=True)
    mbs.Assemble()
    # the multipliers of the hanging state (a static solve is singular without K_g)
    sd = mbs.systemData
    sd.SetAECoordinates([0.0, 0.0, 0.0, -m * g], configuration=exu.ConfigurationType.Initial)
    M, K, D, C, K_g = exudyn_linearization(mbs)
    _, _, K_plain = _project(M, D, K, C, np.zeros_like(K_g))
    assert np.abs(K_plain).max() < 1e-9          # Exudyn alone: no pendulum stiffness
    Mr, Dr, Kr = _project(M, D, K, C, K_g)
    md = modal_damping(M=Mr, D=Dr, K=Kr)
    w = 2 * np.pi * np.sort(md.natural_frequency_hz)
    # two swing modes; central differences on smooth constraints: ~1e-9
    np.testing.assert_allclose(w, np.sqrt(m * g * L / (m * L * L + J)) * np.ones(2), rtol=1e-6)


@pytest.fixture(scope="module")
def standing(straight, train):
    return linearize_at(straight, train, 20.0, 0.0, tangential=False,
                        options=RIGID_FRONT_AXLE)


def test_train_at_rest_is_passive(standing):
    md = standing.modal()
    # without creep forces each wheel spin is free: a double zero per wheel
    assert md.n_rigid == 2 * len(standing.coordinates["spin"])
    # 26 body DOFs (5 front axle + 3 x 3 cars + 6 x 2 bogies) remain
    assert md.zeta.size == standing.n_dof - len(standing.coordinates["spin"])
    # passive at rest: no growing mode; -1e-9 leaves round-off of eig
    assert md.zeta.min() >= -1e-9
    assert md.zeta.min() > 0.01               # contact damping everywhere


def _quarter_car_hz(train):
    """Quarter-car bounce estimate [Hz] on the running wheels.

    Mean running-wheel load W = m_total g / n_running; eq. (1) with c = 0,
    W = k delta^n, gives the static deflection delta = (W / k)^(1/n) and
    the tangent stiffness k_t = dF/d delta = n k delta^(n-1) (n = 1.5:
    1.5 k delta^0.5); the sprung mass on one wheel is m = W / g, so
    w^2 = k_t / m = n g / delta. Side wheels act laterally; upstop wheels
    whose preload deflection delta_0 is below delta have lifted off the
    rail statically (gap delta - delta_0) and add nothing.
    """
    wt = train.wheel_table()
    running = train.wheel_types["running"]
    upstop = train.wheel_types["upstop"]
    n_run = int((wt.type_code == 0).sum())
    W = train.total_mass * G0 / n_run
    delta = (W / running.k) ** (1.0 / running.exponent)
    assert delta > upstop.delta_0, "upstops in contact: add k_up to the estimate"
    k_t = running.exponent * running.k * delta ** (running.exponent - 1.0)
    return np.sqrt(k_t / (W / G0)) / (2 * np.pi)


def test_bounce_frequency_matches_quarter_car(standing, train):
    lin = standing
    heave = np.zeros(lin.M_full.shape[0])
    for name, idx in lin.coordinates.items():
        if name != "spin":
            heave[idx[2]] = 1.0                 # every body up by 1 m
    y = lin.basis @ heave
    # a vertical translation of the whole train is compatible with all joints
    assert np.linalg.norm(lin.basis.T @ y - heave) < 1e-9
    m_total = y @ lin.M @ y
    assert m_total == pytest.approx(train.total_mass, rel=1e-9)
    f_qc = _quarter_car_hz(train)
    # Rayleigh quotient of the heave shape: sum of tangent stiffnesses over
    # the total mass; it differs from the mean-load estimate only by the
    # unequal loads (k_t ~ W^(1/3)), measured 0.5 %
    f_heave = np.sqrt(y @ lin.K @ y / m_total) / (2 * np.pi)
    assert f_heave == pytest.approx(f_qc, rel=0.02)
    # the bounce modes: effective mass in heave > 10 % (undamped modes)
    w2, phi = linalg.eigh(lin.K, lin.M)
    eff = (phi.T @ lin.M @ y) ** 2 / m_total
    bounce = np.sqrt(w2[(eff > 0.1) & (w2 > 1.0)]) / (2 * np.pi)
    assert bounce.size >= 1
    # heave couples with car pitch (CM ahead of the kingpins, hitch support)
    # and the loads differ between the front axle and the cars: the heave
    # modes spread over 13.6-16.4 Hz, +-15 % of f_qc; the lowest measured -6 %
    assert bounce.min() == pytest.approx(f_qc, rel=0.15)


def test_moving_state_has_creep_damping_inversely_proportional_to_speed(straight, train):
    """Linearized at the moving state, not at rest: the spin coordinates' D.

    A wheel's rolling coordinate feels only the creep force, whose slope in
    the slip velocity is C / v (creepage = slip / v for v >> v_eps = 0.1
    m/s): D on the spins must halve when v doubles. A linearization at rest
    (velocities ignored) would give the same D at both speeds.
    """
    d = {}
    for v in (10.0, 20.0):
        lin = linearize_at(straight, train, 20.0, v, tangential=True, geometric_stiffness=False,
                           options=RIGID_FRONT_AXLE)
        sp = lin.coordinates["spin"]
        running = np.nonzero(train.wheel_table().type_code == 0)[0]
        d[v] = np.diag(lin.D_full)[sp[running]]
        md = lin.modal()
        # the cyclic angle leaves one zero per wheel; the upstop wheels have
        # lifted off (see _quarter_car_hz), so their spins stay free (2 zeros)
        n_up = int((train.wheel_table().type_code == 2).sum())
        assert md.n_rigid == len(sp) + n_up
    assert np.all(d[10.0] > 0)
    # v_eps shifts 1/v by (v_eps/v)^2 ~ 1e-4 and the settled loads (so C)
    # are the same: measured 2.0000 on half of the wheels and 2.023-2.025 on
    # the other half (left with a small creepage after settling, off the
    # linear Polach slope); a linearization at rest would give 1
    np.testing.assert_allclose(d[10.0] / d[20.0], 2.0, rtol=0.03)


def test_gravity_and_dalembert_settling_differ_on_a_curve(train):
    """Issue 11's bug: loads="gravity" gave a stiffness bit-identical to the
    default, because the settle swapped in the d'Alembert loads anyway.

    On a banked R 20 m circle at 15 m/s the d'Alembert loads m (g - a_cm)
    press the cars into the outer rail and the running wheels harder
    than gravity alone; the running wheels' tangent stiffness
    1.5 k delta^0.5 grows with the load, so K must differ (by far more
    than rounding: measured 30 % of its largest entry; 0 before the fix)."""
    from coaster_exudyn.tracks import Track
    from conftest import rail_kw
    track = Track.circle(20.0, bank=0.5, **rail_kw(train))
    K = {}
    for loads in ("dalembert", "gravity"):
        lin = linearize_at(track, train, 10.0, 15.0, tangential=False, loads=loads,
                           geometric_stiffness=False)
        K[loads] = lin.K_full
    diff = np.abs(K["dalembert"] - K["gravity"]).max()
    assert diff > 1e-3 * np.abs(K["gravity"]).max(), diff

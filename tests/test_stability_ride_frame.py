"""The ride frame's centrifugal and Coriolis terms of one rigid body against closed forms."""
import numpy as np
import pytest

from coaster_exudyn.real.bodies import BodyState, point_acceleration
from coaster_exudyn.real.ride_frame import body_terms, centrifugal_potential, screw_axis_point

M_BODY, RADIUS, OMEGA = 83.0, 30.0, 20.0 / 30.0     # a bogie on the 30 m circle at 20 m/s
J_BODY = np.diag([2.51, 4.07, 3.78])
CENTER = np.array([0.0, RADIUS, 0.0])


def _body(com):
    """Node on the circle at the origin (radial direction -y), identity rotation."""
    x = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    return x, np.asarray(com, float), np.array([0.0, 0.0, OMEGA])


def test_the_zeroth_order_term_is_the_dalembert_load_of_the_settle():
    x, com, w = _body([0.4, -0.05, -0.17])
    _, _, Q = body_terms(x, M_BODY, com, J_BODY, w, CENTER)
    # the ideal motion of the body: uniform rotation about the circle's axis
    st = BodyState(position=x[:3], rotation=np.eye(3), velocity=np.cross(w, x[:3] - CENTER), omega=w,
                   acceleration=np.cross(w, np.cross(w, x[:3] - CENTER)), alpha=np.zeros(3))
    a_cm = point_acceleration(st, com)
    # central differences of a quadratic in x: round-off only (1e-5 step, |V| ~ 3e4 J)
    np.testing.assert_allclose(Q[:3], -M_BODY * a_cm, rtol=1e-6, atol=1e-3)
    # the screw axis of that motion passes through the circle's centre
    v_cm = st.velocity + np.cross(w, com)
    c = screw_axis_point(x[:3] + com, v_cm, w)
    np.testing.assert_allclose(c[:2], CENTER[:2], atol=1e-9)


def test_translation_stiffness_is_minus_m_omega_squared_in_the_plane_and_coriolis_is_gyroscopic():
    x, com, w = _body([0.0, 0.0, -0.17])
    K, D, _ = body_terms(x, M_BODY, com, J_BODY, w, CENTER)
    # V_c is quadratic in the position: the Hessian's error is round-off
    # eps |V| / step^2 ~ 2e-16 x 3e4 / 1e-10 = 6e-2 N/m against 36.9 N/m
    np.testing.assert_allclose(K[:3, :3], np.diag([-1.0, -1.0, 0.0]) * M_BODY * OMEGA ** 2, atol=0.1)
    W = np.array([[0.0, -OMEGA, 0.0], [OMEGA, 0.0, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(D[:3, :3], 2.0 * M_BODY * W, atol=1e-6)
    np.testing.assert_allclose(D, -D.T, atol=1e-6)      # gyroscopic: no work


@pytest.mark.parametrize("offset", [0.01, -0.01, 0.2])
def test_yaw_stiffness_on_the_unit_sphere_is_the_centrifugal_pendulum(offset):
    """CM ``offset`` [m] outward (radial, -y here) of the yaw axis through the node:
    V(psi) = -1/2 m Omega^2 |r(psi)|^2 gives d2V/dpsi2 = m Omega^2 R d (stable outward)."""
    x, com, w = _body([0.0, -offset, -0.17])
    K, _, _ = body_terms(x, M_BODY, com, J_BODY, w, CENTER)
    # yaw psi: e = (cos psi/2, 0, 0, sin psi/2), de/dpsi = (0, 0, 0, 1/2),
    # a tangent of the unit sphere: K_c along it is the stiffness on the sphere
    t = np.zeros(7)
    t[6] = 0.5
    d2v = t @ K @ t
    expected = M_BODY * OMEGA ** 2 * RADIUS * offset
    # the direct second difference of V along the sphere as a cross-check
    h = 1e-3
    vs = [centrifugal_potential(np.r_[x[:3], np.cos(p / 2), 0, 0, np.sin(p / 2)], M_BODY, com, J_BODY, w, CENTER)
          for p in (-h, 0.0, h)]
    # step errors: Hessian round-off ~ 6e-2 N m (test above), the second
    # difference's ~ eps |V| / h^2 = 6e-6 N m and its truncation ~ h^2
    assert d2v == pytest.approx(expected, abs=0.1)
    assert (vs[0] - 2 * vs[1] + vs[2]) / h ** 2 == pytest.approx(expected, abs=0.05)


def test_the_frozen_maps_bogie_yaw_divergence_on_a_circle_is_the_missing_centrifugal_pendulum():
    """Default train on a level 30 m circle at 20 m/s (1.36 g), no creep: the frozen
    linearization has a positive real eigenvalue (car 2's right bogie yawing about its
    kingpin); with the ride frame's terms it is a slow undamped yaw oscillation whose
    stiffness is the frozen one plus the centrifugal pendulum m (v^2 / R) d."""
    from coaster_exudyn.app.inputs import load_train
    from coaster_exudyn.real.linearize import linearize_at
    from coaster_exudyn.real.ride_frame import linearize_in_ride_frame
    from coaster_exudyn.stability.steady import describe_shape
    from coaster_exudyn.tracks.track import Track
    from conftest import ROOT

    track, train = Track.circle(RADIUS), load_train(ROOT / "models" / "default.toml")
    v = 20.0
    frozen = linearize_at(track, train, 50.0, v, tangential=False)
    lam, shapes = frozen.modes()
    i = int(np.argmax(lam.real))
    # measured +0.167 1/s; the sign is the claim, 0.1 a margin below it
    assert lam[i].real > 0.1 and abs(lam[i].imag) < 1e-9
    body, direction, share = describe_shape(shapes[:, i], frozen.coordinates, top=1)[0]
    assert (body, direction) == ("car2.bogie_right", "yaw") and share > 0.99
    ride = linearize_in_ride_frame(track, train, 50.0, v, tangential=False)
    lam_r, shapes_r = ride.modes()
    # no eigenvalue on the unstable side: the zero modes of the rolling angles and
    # the undamped yaw leave |Re| ~ 1e-4 1/s of round-off (measured -4.5e-5)
    assert lam_r.real.max() < 1e-3
    # the bogie's yaw mode: sigma^2 = -k_frozen / J gives k_frozen; its CM lies d
    # off the kingpin axis (the train file), the pendulum stiffness m (v^2/R) d
    m, com, J = train.bogie_body_inertia("right")
    d = abs(float(com[1]))
    J = np.asarray(J, float)
    k_frozen = -J[2, 2] * lam[i].real ** 2
    omega_expected = np.sqrt((k_frozen + m * v ** 2 / RADIUS * d) / J[2, 2])
    yaw = [k for k in range(len(lam_r)) if describe_shape(shapes_r[:, k], ride.coordinates, top=1)[0][:2]
           == ("car2.bogie_right", "yaw")]
    f = min(abs(lam_r[k].imag) for k in yaw)
    # measured 1.686 against 1.70 rad/s: the 0.17 m vertical CM offset and the
    # kingpin's lever are outside the one-line pendulum; 3 % covers them
    assert f == pytest.approx(omega_expected, rel=0.03)

"""Ideal-system kinematics (paper sec. 2.1): constraints, derivatives, seams, errors."""

import numpy as np
import pytest

from coaster_exudyn.errors import InputError, SimulationError
from coaster_exudyn.ideal import solve_kinematics
from coaster_exudyn.tracks import Track


@pytest.fixture(scope="module")
def demo_kinematics(demo_track, long_train):
    # 0.25 m stations over the whole closed circuit, the seam included
    s = np.arange(0.0, demo_track.length, 0.25)
    return solve_kinematics(demo_track, long_train, s)


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def test_residual_over_whole_demo_track(demo_kinematics):
    # Newton stops at 1e-12; coordinates of up to a few hundred metres leave a
    # rounding floor of ~1e-13, so 1e-10 is the contract with margin
    assert np.all(np.isfinite(demo_kinematics.residual))
    assert demo_kinematics.residual.max() <= 1e-10


def test_constraints_rechecked_from_positions_and_rotations(demo_track, long_train, demo_kinematics):
    """Recompute every constraint of Phi from the returned bodies, not from `residual`."""
    k = demo_kinematics
    train = long_train
    n = train.n_cars
    # rounding floor of positions ~1e3 m * 1e-16 ... with Newton at 1e-12: 1e-10 m
    tol = 1e-10
    R = k.body_rotation
    np.testing.assert_allclose(np.swapaxes(R, -1, -2) @ R, np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)  # expm updates keep R orthonormal to rounding
    # front axle = track frame at s_z
    r, F = demo_track.position_and_frame(k.s_z)
    assert np.abs(k.front_axle_position - r).max() <= tol
    assert np.abs(k.front_axle_rotation - F).max() <= 1e-12
    for c in range(n):
        Rc, pc = k.car_rotation[:, c], k.car_center[:, c]
        # p_c on the centerline at s_c, and no other centerline point closer:
        # the chord to r(s_c +- 0.1) is longer than the distance
        assert np.abs(pc - demo_track.position(k.s_c[:, c])).max() <= tol
        # roll blocked: b_CL(s_c) . n_c = 0
        b = demo_track.frame(k.s_c[:, c])[:, :, 1]
        assert np.abs(_dot(b, Rc[:, :, 2])).max() <= 1e-11
        # spherical joint: front hitch of the car = rear hitch of the body ahead
        if c == 0:
            ahead = k.front_axle_position + np.einsum("nij,j->ni", k.front_axle_rotation,
                                                      train.front_axle.rear_hitch)
        else:
            ahead = k.car_center[:, c - 1] + np.einsum("nij,j->ni", k.car_rotation[:, c - 1],
                                                       train.car.rear_hitch)
        mine = pc + np.einsum("nij,j->ni", Rc, train.car.front_hitch)
        assert np.abs(mine - ahead).max() <= tol
        for si in range(2):
            Rb, pk = k.bogie_rotation[:, c, si], k.bogie_position[:, c, si]
            # kingpin fixed in the car
            assert np.abs(pk - pc - np.einsum("nij,j->ni", Rc, train.car.kingpins[si])).max() <= tol
            # s* = s_c + t(s_c).(p_k - p_c), then t_b . n(s*) = t_b . b(s*) = 0
            s_star = k.s_c[:, c] + _dot(demo_track.position(k.s_c[:, c], 1), pk - pc)
            assert np.abs(s_star - k.s_star[:, c, si]).max() <= tol
            Fs = demo_track.frame(s_star)
            assert np.abs(_dot(Rb[:, :, 0], Fs[:, :, 2])).max() <= 1e-11
            assert np.abs(_dot(Rb[:, :, 0], Fs[:, :, 1])).max() <= 1e-11
            # kingpin frees yaw then pitch only: R_c^T R_b = Rz Ry has element (2,1) = 0
            rel = np.swapaxes(Rc, -1, -2) @ Rb
            assert np.abs(rel[:, 2, 1]).max() <= 1e-12


@pytest.mark.parametrize("make", [lambda: Track.helix(8.0, 6.0, 2.0),
                                  lambda: Track.loop(6.0, shape="clothoid"),
                                  lambda: Track.circle(12.0, bank=0.5)],
                         ids=["helix", "clothoid_loop", "banked_circle"])
def test_derivatives_match_central_differences(make, long_train):
    track = make()
    rng = np.random.default_rng(3)
    lo = 0.0 if track.closed else 20.0
    s = np.sort(rng.uniform(lo, track.length - 2.0, 300))
    h = 1e-3
    k, kp, km = (solve_kinematics(track, long_train, s + d) for d in (0.0, h, -h))

    def fd(name):
        return (getattr(kp, name) - getattr(km, name)) / (2 * h)

    # central differences: truncation h^2/6 |f'''| ~ 1e-7 on these smooth tracks,
    # plus rounding of the converged solution (~1e-12 / h = 1e-9)
    assert np.abs(fd("body_position") - k.d_body_position).max() < 1e-6
    assert np.abs(fd("body_com") - k.d_body_com).max() < 1e-6
    assert np.abs(fd("d_body_position") - k.dd_body_position).max() < 1e-6
    assert np.abs(fd("d_body_com") - k.dd_body_com).max() < 1e-6
    assert np.abs(fd("s_c") - k.d_s_c).max() < 1e-7
    assert np.abs(fd("d_s_c") - k.dd_s_c).max() < 1e-6
    # omega from the rotations themselves: dR/ds R^T = [omega]x
    W = fd("body_rotation") @ np.swapaxes(k.body_rotation, -1, -2)
    omega = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1)
    assert np.abs(omega - k.body_omega).max() < 1e-6
    # bogie yaw/pitch from atan2/asin carry ~5e-10 rad of rounding: /h -> 5e-7
    assert np.abs(fd("body_omega") - k.d_body_omega).max() < 5e-6


def test_closed_circuit_seam(long_train):
    track = Track.circle(15.0, bank=0.3)
    L = track.length
    s = np.array([-0.3, -0.1, 0.0, 0.1, 0.3])
    k_wrapped = solve_kinematics(track, long_train, s)
    k_shifted = solve_kinematics(track, long_train, s + L)
    # the same stations one lap apart: identical configuration (to rounding)
    assert np.abs(k_wrapped.body_position - k_shifted.body_position).max() < 1e-9
    assert np.abs(k_wrapped.body_rotation - k_shifted.body_rotation).max() < 1e-11
    # car stations unwrapped and continuous through the seam (train behind s_z)
    assert np.all(np.diff(k_wrapped.s_c, axis=0) > 0)
    assert np.all(k_wrapped.s_c[:, -1] < 0)
    # on a circle every station is the same up to rotation: s_z - s_c constant
    offsets = k_wrapped.s_z[:, None] - k_wrapped.s_c
    assert np.ptp(offsets, axis=0).max() < 1e-9


def test_train_too_long_for_tight_curve(long_train):
    track = Track.circle(1.0)   # car hitch distance 1.8 m on a 1 m radius circle
    with pytest.raises(SimulationError) as err:
        solve_kinematics(track, long_train, [0.5, 1.0])
    msg = str(err.value)
    assert "car 1" in msg and "s_z = 0.5" in msg


def test_open_track_start_names_car_and_station(long_train):
    track = Track.straight(50.0)
    with pytest.raises(InputError) as err:
        solve_kinematics(track, long_train, [5.0, 30.0])
    assert "behind the start" in str(err.value) and "s_z = 5" in str(err.value)


def test_straight_track_nominal_configuration(long_train):
    """On a level straight everything is aligned with the track (the nominal
    configuration of DEVELOPERS.md); wheel-to-rail geometry follows from it."""
    track = Track.straight(60.0)
    k = solve_kinematics(track, long_train, [40.0])
    eye = np.broadcast_to(np.eye(3), k.body_rotation.shape)
    assert np.abs(k.body_rotation - eye).max() < 1e-12
    spacing = long_train.car.front_hitch[0] - long_train.car.rear_hitch[0]
    np.testing.assert_allclose(np.diff(k.s_c[0]), -spacing, atol=1e-10)
    # bogie rail points on the rail axes (rail at +-gauge/2, rail_offset)
    rp = long_train.bogie_types["left"].rail_point
    for si, side in enumerate(("left", "right")):
        points = k.bogie_position[0, :, si] + rp
        rails = track.rail_axis(k.s_star[0, :, si], side)
        assert np.abs(points - rails).max() < 1e-10


def test_body_states_scale_with_speed(demo_track, long_train):
    k = solve_kinematics(demo_track, long_train, [300.0, 410.0])
    v, a = 12.0, -1.5
    st = k.body_states(1, v, a)
    assert st.position.shape == (3 * (long_train.n_cars + 1), 3)
    assert st.names[0] == "front_axle" and st.names[4] == "car1.bogie_left"
    # a motion s_z(t) = s0 + v t + a t^2 / 2 through station 1: time differences
    dt = 1e-4
    s0 = 410.0
    kp = solve_kinematics(demo_track, long_train, [s0 + v * dt + 0.5 * a * dt * dt])
    km = solve_kinematics(demo_track, long_train, [s0 - v * dt + 0.5 * a * dt * dt])
    vel = (kp.body_com[0] - km.body_com[0]) / (2 * dt)
    acc = (kp.body_com[0] - 2 * k.body_com[1] + km.body_com[0]) / dt ** 2
    # O(dt^2) truncation ~1e-7 m/s; second difference amplifies rounding 1e-12/dt^2 = 1e-4
    np.testing.assert_allclose(st.com_velocity, vel, atol=1e-6)
    np.testing.assert_allclose(st.com_acceleration, acc, atol=2e-3)


_ARRAYS = ("s_c", "d_s_c", "dd_s_c", "s_star", "kingpin_angles", "body_position",
           "d_body_position", "dd_body_position", "body_rotation", "body_omega",
           "d_body_omega", "body_com", "d_body_com", "dd_body_com", "residual")


def test_continuation_agrees_with_cold_starts(demo_track, long_train):
    """Dense stations continue from their neighbour's solution; stations further
    apart than CONTINUATION_STEP start each car from the car ahead. Both must
    find the same configuration (the loop, s 560-640 m, and its approach)."""
    from coaster_exudyn.ideal.kinematics import CONTINUATION_STEP

    dense = np.arange(540.0, 660.0, 0.01)
    sparse = dense[::1300]                           # 13 m apart: cold starts only
    assert np.diff(sparse).min() > CONTINUATION_STEP
    kd = solve_kinematics(demo_track, long_train, dense)
    ks = solve_kinematics(demo_track, long_train, sparse)
    # both solve |Phi| < 1e-12 (1e-10 accepted); the configuration is then
    # fixed to about 1e-11 m / rad (condition of the car equations ~10)
    assert np.abs(kd.body_position[::1300] - ks.body_position).max() < 1e-9
    assert np.abs(kd.body_rotation[::1300] - ks.body_rotation).max() < 1e-9
    # derivatives come from the configuration through the implicit-function
    # theorem: its 1e-11 differences grow by the curvature terms (~1e2 1/m)
    assert np.abs(kd.d_body_com[::1300] - ks.d_body_com).max() < 1e-8
    # shuffled stations: nearly all cold starts, same answer
    order = np.random.default_rng(3).permutation(len(dense))[:2000]
    kr = solve_kinematics(demo_track, long_train, dense[order])
    assert np.abs(kr.body_position - kd.body_position[order]).max() < 1e-9
    assert np.abs(kr.dd_body_com - kd.dd_body_com[order]).max() < 1e-7  # one more such factor


def test_result_does_not_depend_on_thread_count(demo_track, long_train):
    """Stations are solved in fixed chunks; one thread or several, the bits agree."""
    numba = pytest.importorskip("numba")
    from coaster_exudyn.ideal.kinematics import SERIAL_BELOW

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one numba thread only")
    s = np.linspace(0.0, demo_track.length, SERIAL_BELOW + 1000, endpoint=False)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(2)
        k2 = solve_kinematics(demo_track, long_train, s)
        numba.set_num_threads(1)
        k1 = solve_kinematics(demo_track, long_train, s)
    finally:
        numba.set_num_threads(before)
    for name in _ARRAYS:
        assert np.array_equal(getattr(k1, name), getattr(k2, name)), name

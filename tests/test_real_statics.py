"""Statics of the real system (GitHub issue 4): the train standing on a level straight.

Normal contact only, v = 0, after the start transient: the wheel loads must be
what rigid-body statics of the articulated train says, the guide wheels must
carry only their preload, and the cars must feel exactly 1 g upwards.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn import G0
from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.builder import RealOptions, front_axle_inertia
from coaster_exudyn.real.simulate import simulate

from conftest import constant_speed_ride

from coaster_exudyn.contact.normal import RUNNING, SIDE, UPSTOP  # noqa: E402  (wheel-type codes)
DURATION = 1.0   # [s]; the slowest start oscillation (car pitch, ~8 Hz, ~7 % damped) has decayed by then


@pytest.fixture(scope="module")
def standing(straight, train):
    # the paper's rigid front axle: the mirror-symmetric model that the
    # symmetry checks below assume (the train file's default pitch joint sits
    # on the left bogie only, which breaks left/right symmetry by ~2e-5)
    r = simulate(straight, train, ride=constant_speed_ride(20.0, 0.0), duration=DURATION, progress=False,
                 options=RealOptions(tangential=False, front_axle_bogie_pitch=False))
    # average over the last 0.1 s (about one period of the residual pitch oscillation)
    late = r.t >= DURATION - 0.1
    return r, r.wheel_diag[late].mean(axis=0), late


def expected_bogie_loads(train):
    """Vertical load [N] on each bogie (index 2 car + side) by planar statics.

    Each car rests on its kingpins (both at the same x) and, with its front
    hitch, on the rear hitch of the body ahead; the car behind hangs on its
    rear hitch. Walking from the last car forward, the moment balance about
    the kingpin gives the hitch force H_i:
        H_i (x_fh - x_kp) = W (x_cm - x_kp) + H_{i+1} (x_rh - x_kp),
    the kingpin carries W + H_{i+1} - H_i, shared equally by the left and
    right bogie (the car is symmetric), each bogie adding its own weight.
    The front axle with its rigid bogies carries its weight plus H_1.
    """
    car = train.car
    W = car.mass * G0
    x_kp = float(car.kingpins[0][0])
    x_fh, x_rh, x_cm = float(car.front_hitch[0]), float(car.rear_hitch[0]), float(car.com[0])
    m_fa = front_axle_inertia(train)[0]
    loads = np.zeros(2 * (train.n_cars + 1))
    H_behind = 0.0
    for i in range(train.n_cars, 0, -1):
        H = (W * (x_cm - x_kp) + H_behind * (x_rh - x_kp)) / (x_fh - x_kp)
        kingpin = W + H_behind - H
        for si, side in enumerate(("left", "right")):
            loads[2 * i + si] = 0.5 * kingpin + train.bogie_body_inertia(side)[0] * G0
        H_behind = H
    loads[0] = loads[1] = 0.5 * (m_fa * G0 + H_behind)
    return loads


def _net_vertical(train, fn):
    """Running minus upstop normal forces per bogie [N] (n = +-z on a level straight)."""
    wt = train.wheel_table()
    sign = np.where(wt.type_code == RUNNING, 1.0, np.where(wt.type_code == UPSTOP, -1.0, 0.0))
    return np.bincount(wt.bogie, weights=sign * fn, minlength=train.n_bogies)


def test_total_vertical_load_is_train_weight(standing, train):
    r, d, _ = standing
    net = _net_vertical(train, d[:, contact_kernel.D_FN]).sum()
    # 0.5 % (the bound): measured 5e-5 %; a lost body or a wrong
    # force sign is a >= 2 % error (lightest body: a bogie of 83 kg of 3714 kg)
    assert net == pytest.approx(train.total_mass * G0, rel=5e-3)


def test_bogie_loads_follow_statics(standing, train):
    r, d, _ = standing
    net = _net_vertical(train, d[:, contact_kernel.D_FN])
    expected = expected_bogie_loads(train)
    assert expected.sum() == pytest.approx(train.total_mass * G0, rel=1e-12)  # the model itself
    # 0.2 %: the statics above neglect the tilt of the bodies on their
    # unequal wheel deflections (~1 mrad, moving CMs 0.15-0.6 m above the
    # pins by < 1 mm over 2.15 m lever arms: < 0.05 %; measured at most
    # 0.004 %) and the residual start oscillation; swapping a hitch and a
    # kingpin lever or dropping the hitch load changes bogie loads by 10-50 %
    np.testing.assert_allclose(net, expected, rtol=2e-3)
    # left/right symmetry: the model is mirror-symmetric, only round-off breaks it
    np.testing.assert_allclose(net[0::2], net[1::2], rtol=1e-6)


def test_car_bogie_front_and_rear_wheels_share_equally(standing, train):
    r, d, _ = standing
    wt = train.wheel_table()
    fn = d[:, contact_kernel.D_FN]
    for b in range(2, train.n_bogies):
        sel = (wt.bogie == b) & (wt.type_code == RUNNING)
        front = fn[sel & (wt.fb_sign > 0)].sum()
        rear = fn[sel & (wt.fb_sign < 0)].sum()
        # 0.5 %: the car bogies pitch freely on their kingpins over their
        # own CM (both at x = 0), so only residual motion makes a difference
        # (measured 0.03 %); a bogie locked in pitch would carry the car's
        # moment and differ by tens of percent
        assert front == pytest.approx(rear, rel=5e-3), b


def test_side_wheels_balance_and_carry_preload(standing, train):
    r, d, _ = standing
    wt = train.wheel_table()
    fn = d[:, contact_kernel.D_FN]
    side = wt.type_code == SIDE
    preload = wt.k * wt.delta_0
    # 1 % of the 500 N preload (a 10 um lateral offset): measured at most
    # 0.02 % (bogie yaw of ~1e-6 rad); a wrong normal sign or a lost preload
    # is a 100 % error
    np.testing.assert_allclose(fn[side], preload[side], rtol=1e-2)
    # left side wheels push +y, right ones -y: the lateral sum on the train
    # vanishes (n = +-b exactly on a straight); 1e-6 of one preload is round-off
    left = side & (wt.bogie % 2 == 0)
    right = side & (wt.bogie % 2 == 1)
    assert abs(fn[left].sum() - fn[right].sum()) < 1e-6 * preload[side].max() * side.sum()
    # per bogie, front and rear side wheels (opposite yaw moments) sum to 2 k delta_0
    for b in range(train.n_bogies):
        sel = side & (wt.bogie == b)
        # 0.1 %: yaw of a bogie shifts load between its front and rear side
        # wheels but not their sum (measured 1e-4 %)
        assert fn[sel].sum() == pytest.approx(preload[sel].sum(), rel=1e-3)


def test_upstop_wheels_follow_running_wheel_deflection(standing, train):
    r, d, _ = standing
    wt = train.wheel_table()
    fn, delta = d[:, contact_kernel.D_FN], d[:, contact_kernel.D_DELTA]
    for w in np.nonzero(wt.type_code == UPSTOP)[0]:
        mate = np.nonzero((wt.bogie == wt.bogie[w]) & (wt.type_code == RUNNING)
                          & (wt.fb_sign == wt.fb_sign[w]))[0][0]
        # the running wheel's deflection opens the upstop gap by the same
        # amount (both on one rigid bogie across the same rail tube)
        expected = wt.k[w] * max(wt.delta_0[w] - delta[mate], 0.0)
        # 3 N (6 um at 5e5 N/m): second-order pitch of the bogie,
        # r theta^2 / 2 with theta ~ 4 mrad and r ~ 0.13 m, ~1 um = 0.5 N (measured 1 N)
        assert abs(fn[w] - expected) < 3.0, (w, fn[w], expected)


def test_cars_feel_one_g_up(standing):
    r, _, late = standing
    dev = np.abs(r.car_acc[late] - np.array([0.0, 0.0, 1.0])).max()
    # 2e-3 g: the residual of the start transient after 0.9 s (measured
    # 1.8e-4 g; up to ~1e-2 g at t = 0); a gravity sign or frame error is >= 1 g
    assert dev < 2e-3, dev


def test_upstops_stand_clear_at_rest(standing, train):
    """models/default.toml's comment (issue 11: it called delta_0 a preload):
    the running wheels' static deflection exceeds the upstops' delta_0 = 1 mm,
    so with the rigid front axle every upstop stands clear and carries no
    load: 0.6-1.0 mm under the cars, 0.14 mm under the front axle's lightly
    loaded front wheels."""
    _, d, _ = standing
    wt = train.wheel_table()
    up = wt.type_code == UPSTOP
    run = wt.type_code == RUNNING
    assert np.all(d[up, contact_kernel.D_FN] == 0.0)
    cars = wt.car > 0
    # the numbers the comment states, to their rounding (0.05 mm)
    delta = d[run & cars, contact_kernel.D_DELTA]
    assert 1.55e-3 < delta.min() and delta.max() < 2.05e-3
    clearance = -(d[up, contact_kernel.D_DELTA] + wt.delta_0[up])
    assert 0.55e-3 < clearance[cars[up]].min() and clearance[cars[up]].max() < 1.05e-3
    assert 0.1e-3 < clearance[~cars[up]].min() < 0.2e-3

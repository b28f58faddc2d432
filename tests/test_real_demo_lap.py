"""The real system over the dynamic part of a demo circuit (GitHub issue 4).

On the first demo circuit (tracks/demo_strong_excitation.toml, whose
turnaround bank rolls in faster than its curvature, so that rigid-train
statics itself lifts running wheels there), from the drop's pull-out through
the whole banked turnaround (s_z 185 -> 315 m, ~5 s of ride,
normal contact only, the left front-axle bogie on its pitch joint, see
tests/test_real_twist.py): no wheel leaves its rail except where the ideal
(rigid-train) g-loads say it must.

The window used to run on to the end of the helix (142 -> 715 m, ~30 s of
ride, ~126 s of wall time on a quiet machine). The turnaround alone keeps
what is checked: its bank ramp is where the running wheels lift (1083
lifted samples where statics demands it, against the required 100), and
it holds the extremes that the long window had (earlier measurements in
this file: largest gap 11 mm in the turnaround's bank ramp, largest statics
share of a lifted wheel 0.19); measured on the short window: 11.3 mm and
0.188.

"Must" is rigid-train statics per car: with felt loads g_y, g_z [g] at the
car's CM (height h above the rail plane, gauge g), the share of the car's
weight on its left running wheels is g_z/2 - g_y h/g (right: + g_y h/g).
Where that share is negative the running wheels of that side must unload
and the upstops take over; where it is positive they should stay on.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.ideal.dynamics import simulate_ride
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate

from conftest import ROOT, track_from_file

S_FROM, S_TO = 185.0, 315.0   # [m] the drop's pull-out .. past the turnaround


@pytest.fixture(scope="module")
def lap(train):
    track = track_from_file(ROOT / "tracks" / "demo_strong_excitation.toml")
    # up to just past the window only (with the guide-wheel squeeze in its
    # losses the ideal train stalls at s = 891 m on this circuit anyway)
    ride = simulate_ride(track, train, s_start=0.0, v_start=1.0, s_end=S_TO + 20.0)
    t0, t1 = np.interp([S_FROM, S_TO], ride.s_z, ride.t)
    r = simulate(track, train, ride=ride, t_start=float(t0), duration=float(t1 - t0), progress=False,
                 options=RealOptions(tangential=False, front_axle_bogie_pitch=True))
    return train, r


def test_the_run_completes_and_balances_energy(lap):
    _, r = lap
    assert not r.partial and r.s_z[-1] > S_TO - 1.0
    # T + V + E_el + D - W_drive over 5 s of ride with 1.3 MJ of kinetic
    # energy: measured 37 J (23 J over the 30 s window); 1e-4 T (130 J) is
    # the tolerance of the shorter energy tests (step-size and output-rate
    # effects accumulate with time)
    assert np.ptp(r.total_energy()) < 1e-4 * r.kinetic.max()


def test_no_wheel_leaves_its_rail(lap):
    _, r = lap
    gap = -r.wheel_diag[:, :, contact_kernel.D_DELTA]
    # measured 11 mm (left running wheels in the turnaround's bank ramp,
    # where the cars tip onto their upstops); the derailment limit is 20 mm
    assert gap.max() < 0.015


def test_running_wheels_lift_only_where_the_ideal_loads_say(lap):
    train, r = lap
    gap = -r.wheel_diag[:, :, contact_kernel.D_DELTA]
    h, gauge = float(train.car.com[2]), float(train.rail.gauge)
    lifted_where_expected = 0
    for w, (car, side, wtype, _pos) in enumerate(r.wheel_labels):
        if wtype != "running" or car == 0:   # the front axle has no car g-load
            continue
        gy, gz = r.car_acc_ideal[:, car - 1, 1], r.car_acc_ideal[:, car - 1, 2]
        share = gz / 2 - (1.0 if side == "left" else -1.0) * gy * h / gauge
        lifted = gap[:, w] > 1e-3    # 1 mm: clearly off, beyond numerical noise
        # lift-off only where rigid statics leaves less than a quarter of the
        # car's weight on that side (measured at most 0.188: the roll of the
        # sprung car lags the rigid one and the upstop preload pulls the
        # wheels together); at rest the share is 0.5
        assert np.all(share[lifted] < 0.25), (car, side, share[lifted].max())
        lifted_where_expected += int(np.sum(lifted & (share < 0.0)))
    # and it does happen where statics demands it (the premise of the test)
    assert lifted_where_expected > 100

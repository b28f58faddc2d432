"""The long train (models/long.toml, 6 cars, 84 wheels) in the real system."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn import G0
from coaster_exudyn.contact import kernel as K
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.tracks import Track

from conftest import ROOT, constant_speed_ride, rail_kw


def test_long_train_stands_on_its_wheels(long_train):
    train = long_train
    track = Track.straight(60.0, **rail_kw(train))
    r = simulate(track, train, ride=constant_speed_ride(40.0, 0.0), duration=0.3,
                 progress=False, options=RealOptions(tangential=False, front_axle_bogie_pitch=True))
    wt = train.wheel_table()
    assert len(wt) == 84 == r.wheel_normal_force.shape[1]
    F = r.wheel_normal_force[-25:].mean(axis=0)
    vertical = F[wt.type_code == 0].sum() - F[wt.type_code == 2].sum()
    # the same 0.5 % as the default train's statics test: a missing body
    # (a 87 kg bogie of a 5.9 t train) would be 1.5 %
    assert vertical == pytest.approx(train.total_mass * G0, rel=5e-3)


def test_long_train_runs_the_drop_on_the_rigid_train(long_train):
    from coaster_exudyn.ideal.dynamics import simulate_ride
    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, long_train, s_start=0.0, v_start=1.0, laps=1.0)
    # the front axle at s_z = 175 m: all six cars in the drop's pull-out.
    # (From 150 m the rear cars start in the crest's airtime, -0.12 g, riding
    # on their soft upstops: they leave the rigid train's x-load by 0.6 g
    # for ~0.1 s, a real effect of the upstop clearance, not of the start.)
    t0 = float(np.interp(175.0, ride.s_z, ride.t))
    # 0.7 s: up to the turnaround, whose bank ramp excites the cars for real
    r = simulate(track, long_train, ride=ride, t_start=t0, duration=0.7,
                 progress=False, options=RealOptions(tangential=True, front_axle_bogie_pitch=True))
    # through the pull-out every car follows the rigid train within 0.1 g
    # (measured 0.06 g, the last car entering the pull-out's curvature ramp;
    # before the start velocities were made consistent with the settled
    # train it was 2.2 g) and no wheel is more than 10 mm off its rail:
    # measured 5.2 mm, an upstop whose gap is its ~1.7 mm clearance plus the
    # running wheel's compression under the pull-out's 4 g (~4 mm)
    assert np.abs(r.car_acc - r.car_acc_ideal).max() < 0.1
    assert (-r.wheel_diag[:, :, K.D_DELTA]).max() < 10e-3

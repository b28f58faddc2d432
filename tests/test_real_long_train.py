"""The long train (models/long.toml, 6 cars, 84 wheels) in the real system."""
from __future__ import annotations

import numpy as np

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate

# its statics, energy balance, repeatability and a short creep run:
# tests/test_registry.py, which runs the same set on every models/*.toml


def test_long_train_runs_the_drop_on_the_rigid_train(long_train, demo_track):
    from coaster_exudyn.ideal.dynamics import simulate_ride
    track = demo_track
    # the ideal ride up to just past the real window only (the ODE runs forward
    # from the station: its first 200 m do not depend on where it stops)
    ride = simulate_ride(track, long_train, s_start=0.0, v_start=1.0, s_end=230.0)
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
    assert (-r.wheel_diag[:, :, contact_kernel.D_DELTA]).max() < 10e-3

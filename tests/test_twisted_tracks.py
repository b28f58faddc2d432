"""The real train on twisted tracks the package builds itself (issue 15).

A heartline roll at 8 deg/m and a corkscrew of 9 m radius, each ridden at a
constant 17 m/s by the default (3-car) and the long (6-car) train, the front
axle held as the train files say (its left bogie on a pitch joint). Each run
covers 2 s from the roll's entry transition into its constant-rate core,
where the twist is sustained. Checked: no failure, the energy balance, no
wheel further from its rail than its clearance, and the 5 Hz low-passed car
g-loads against the rigid (ideal) train's.

With normal and tangential contact (creep, spin, rolling resistance) these
hold. Before the kernel projected each wheel axis exactly on its rail (issue
10), Exudyn's Newton iteration stalled with creep a few metres into the
heartline roll's core (relative residual ~1.3e-3 for 25 iterations at every
step down to 1.6e-5 s, the issue 15 failure on a real layout); the paper's
first-order wheel stations s_b +- b t_b^T t_R are least consistent where the
rails twist.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.analysis.filters import butterworth_lowpass
from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.tracks import Track

from conftest import constant_speed_ride, rail_kw

V = 17.0          # [m/s]
DURATION = 2.0    # [s]: 34 m
LEAD = 6.0        # [m] the front axle starts this far before the element


def _roll_track(train):
    els = [{"type": "straight", "length": 40.0},
           {"type": "heartline_roll", "name": "twist", "roll_rate_deg": 8.0, "heartline": 1.2,
            "transition": 12.0},
           {"type": "straight", "length": 40.0}]
    return Track.from_elements(els, name="heartline_roll", **rail_kw(train))


def _corkscrew_track(train):
    # 100 m of axis per turn keeps the centerline within atan(2 pi 9 / 100) =
    # 29 deg of the axis; the 25 m transitions turn it there at ~0.5 g
    els = [{"type": "straight", "length": 40.0},
           {"type": "corkscrew", "name": "twist", "radius": 9.0, "pitch": 100.0,
            "transition": 25.0},
           {"type": "straight", "length": 40.0}]
    return Track.from_elements(els, name="corkscrew", **rail_kw(train))


def _run(track, train, tangential=False, duration=DURATION):
    s0 = track.element_extents["twist"][0] - LEAD
    return simulate(track, train, ride=constant_speed_ride(s0, V, t_end=10.0),
                    duration=duration, options=RealOptions(tangential=tangential), progress=False)


CASES = [("heartline_roll", "train"), ("heartline_roll", "long_train"),
         ("corkscrew", "train"), ("corkscrew", "long_train")]


@pytest.fixture(scope="module", params=CASES, ids=[f"{a}-{b}" for a, b in CASES])
def case(request):
    kind, train_name = request.param
    train = request.getfixturevalue(train_name)
    track = (_roll_track if kind == "heartline_roll" else _corkscrew_track)(train)
    return kind, train, track, _run(track, train, tangential=True)


def test_the_window_is_twisted(case):
    kind, _, track, r = case
    # the premise: the front axle reaches the core of the roll, where it rolls
    # at the element's rate (8 deg/m heartline: 7.8 deg/m of centerline; the
    # corkscrew's 9 m / 100 m helix: torsion 1.7 deg/m)
    w_t = np.abs(track.angular_rate(r.s_z)[:, 0])
    assert np.degrees(w_t.max()) > (7.0 if kind == "heartline_roll" else 1.5)


def test_no_failure_and_wheels_on_their_rails(case):
    _, train, _, r = case
    assert not r.partial and r.t[-1] == pytest.approx(DURATION, abs=1e-6)
    gap = -r.wheel_diag[:, :, contact_kernel.D_DELTA]
    # a wheel may stand off by its clearance (upstops ~1.7 mm, plus their
    # share of a rail twist across the bogie's wheelbase): measured 3.5-4.4 mm
    # (an upstop); 5 mm is well below the 20 mm derailment limit and far
    # below what a rigid front axle needs on this twist (> 15 mm)
    assert gap.max() < 5e-3


def test_energy_balance(case):
    _, _, _, r = case
    # damping, creep and rolling resistance dissipate; dissipated never decreases
    assert np.diff(r.dissipated).min() > -1e-2
    e = r.kinetic + r.potential + r.elastic - r.drive_work + r.dissipated
    # 1e-4 of the kinetic energy (55-100 J), as for the banked circle of
    # tests/test_real_energy.py (the drive force swings in curves and its power
    # is integrated at the output samples): measured 4.9-8.9 J with creep
    # (25-52 kJ dissipated); a missing term (the wheels' spin energy ~4 kJ,
    # or a dissipation channel) is far larger
    assert np.abs(e - e[0]).max() < 1e-4 * r.kinetic.mean()


def test_lowpassed_gloads_follow_the_rigid_train(case):
    _, _, _, r = case
    fs = 1.0 / (r.t[1] - r.t[0])
    real = butterworth_lowpass(r.car_acc, 5.0, fs, axis=0)
    ideal = butterworth_lowpass(r.car_acc_ideal, 5.0, fs, axis=0)
    late = r.t > 0.3     # after the start transient (tests/test_real_start.py)
    err = np.abs(real - ideal)[late]
    # 0.05 g: measured at most 0.009 g with creep on both tracks and
    # trains; the 5 Hz low pass leaves the contact vibration (12-16 Hz) out, so
    # what remains is the train's compliance on the twist. 0.05 g is half the
    # real-against-rigid bound of tests/test_real_long_train.py
    assert err.max() < 0.05

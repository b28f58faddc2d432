"""Convergence of the real system (GitHub issue 4).

1. Towards the ideal system as the contact stiffness grows. The ideal
   system puts every wheel on its rail with zero deflection, so the real
   system's position error along each running wheel's normal is its
   deflection D_DELTA. For the power law F = k delta^n of the running wheels
   at a load that does not depend on k, delta = (F/k)^(1/n): with n = 1.5 the
   error falls like k^(-2/3). We test that exponent on the log-log slope.

   The stiffness is scaled with the preload *forces* k delta_0 of the side
   and upstop wheels held (delta_0 / s): their preload is a force the wheel
   suspension applies, and with delta_0 held fixed the overlap of the
   preloaded upstop and running wheels squeezes the rail with a force that
   grows with k, so the deflection stops falling; RealOptions.contact_stiffness_scale
   does that division (guarded by the test below).

2. In the step size: halving the default step changes the car g-loads on a
   dynamic section of the demo track by less than a stated bound.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.tracks import Track

from conftest import constant_speed_ride, rail_kw

SCALES = (1.0, 10.0, 100.0)
from coaster_exudyn.contact.normal import RUNNING  # noqa: E402  (wheel-type code)


def stiffer(train, s):
    """The train with every wheel's k and c times s and preload overlap delta_0 / s."""
    wts = {name: dataclasses.replace(w, k=w.k * s, c=w.c * s, delta_0=w.delta_0 / s)
           for name, w in train.wheel_types.items()}
    return dataclasses.replace(train, wheel_types=wts)


def _slope(scales, errors):
    return float(np.polyfit(np.log(scales), np.log(errors), 1)[0])


def _running_deflection(r, train, last=0.1):
    run = train.wheel_table().type_code == RUNNING
    late = r.t >= r.t[-1] - last
    return float(r.wheel_diag[late][:, run, contact_kernel.D_DELTA].mean())


@pytest.fixture(scope="module")
def standing_errors(straight, train):
    return [_running_deflection(simulate(straight, stiffer(train, s), ride=constant_speed_ride(20.0, 0.0),
                                         duration=0.1, progress=False,
                                         options=RealOptions(tangential=False)), train)
            for s in SCALES]


@pytest.fixture(scope="module")
def curve_errors(train):
    # gentle banked curve at 10 m/s: dynamic loads (1.1 g, lateral) that do
    # not depend on the contact stiffness; x100 needs a 4x smaller step
    circle = Track.circle(100.0, bank=0.1, **rail_kw(train))
    return [_running_deflection(simulate(circle, stiffer(train, s), ride=constant_speed_ride(20.0, 10.0),
                                         duration=0.3, progress=False,
                                         options=RealOptions(tangential=False),
                                         step=2.5e-4 if s >= 100 else 1e-3), train)
            for s in SCALES]


def test_standing_error_falls_like_k_to_minus_two_thirds(standing_errors, train):
    errs = standing_errors
    assert all(e > 0 for e in errs)
    assert all(a > b for a, b in zip(errs, errs[1:]))
    # slope -2/3 +- 0.03: statics give exactly -1/n = -0.667 (measured
    # -0.6667); the band covers the residual start oscillation in the 0.1 s
    # average; a linear law (-1) or a stiffness that does not reach the
    # kernel (0) is far outside
    assert _slope(SCALES, errs) == pytest.approx(-2.0 / 3.0, abs=0.03)
    # x1 level: (mean wheel load 2.3 kN / k)^(1/n) = 1.8 mm; 20 % covers the
    # unequal bogie loads around the mean wheel load (measured 0.6 %)
    wt = train.wheel_table()
    run = wt.type_code == RUNNING
    mean_load = 9.80665 * train.total_mass / run.sum()
    k, n = wt.k[run][0], wt.exponent[run][0]
    assert errs[0] == pytest.approx((mean_load / k) ** (1.0 / n), rel=0.2)


def test_curve_error_falls_like_k_to_minus_two_thirds(curve_errors):
    errs = curve_errors
    # same band as standing: measured -0.667; the loads on the curve (weight
    # and centripetal force of the prescribed ride) do not depend on k
    assert _slope(SCALES, errs) == pytest.approx(-2.0 / 3.0, abs=0.03)
    assert errs[-1] < 1e-4   # 0.1 mm at x100: the real train is on the ideal path


def test_contact_stiffness_scale_option_converges(straight, train, standing_errors):
    errs = [_running_deflection(simulate(straight, train, ride=constant_speed_ride(20.0, 0.0), duration=0.1,
                                         progress=False, options=RealOptions(
                                             tangential=False, contact_stiffness_scale=s)), train)
            for s in SCALES]
    # the option must give what scaling the train gives (within 1 %: the same model)
    np.testing.assert_allclose(errs, standing_errors, rtol=1e-2)


T_DROP = 57.0     # [s] on the demo ride: the first drop (s_z ~ 135-190 m, 6 -> 22 m/s)
WINDOW = 1.5      # [s]
T_SETTLE = 0.2    # [s] the start transient is excluded from the comparison


def _step_pair(demo_track, train, demo_ride, pitch):
    return [simulate(demo_track, train, ride=demo_ride, t_start=T_DROP, duration=WINDOW,
                     step=h, progress=False,
                     options=RealOptions(tangential=True, front_axle_bogie_pitch=pitch)) for h in (1e-3, 5e-4)]


@pytest.fixture(scope="module")
def step_pair(demo_track, train, demo_ride):
    # the paper's rigid front axle; the default pitch joint: see below
    return _step_pair(demo_track, train, demo_ride, False)


def test_halving_the_step_with_the_pitch_joint_front_axle(demo_track, train, demo_ride):
    """With the left front bogie on its pitch joint (the train files' default).

    This test was an expected failure: one isolated output sample at t =
    0.97 s (s_z = 136 m, over the drop crest, where the front axle's wheels
    unload) differed by 0.16 g in x for car 2 between the steps. It went
    away with the static settle (the 0.6 s relaxation before it started the
    run 0.1-0.15 mm and up to 160 N per wheel off the statics); measured
    after it: 0.0015 g with the old Newton tolerances, 5e-5 g with ten times
    tighter ones. The 0.01 g bound is the rigid front axle's below."""
    a, b = _step_pair(demo_track, train, demo_ride, True)
    sel = a.t >= T_SETTLE
    assert float(np.abs(a.car_acc[sel] - b.car_acc[sel]).max()) < 0.01


def test_halving_the_step_changes_gloads_little(step_pair):
    a, b = step_pair
    np.testing.assert_allclose(a.t, b.t)     # same output grid (2 ms)
    sel = a.t >= T_SETTLE
    assert np.ptp(a.car_acc[sel][:, :, 2]) > 0.3   # the window has dynamics (g-load swing)
    diff = float(np.abs(a.car_acc[sel] - b.car_acc[sel]).max())
    # 0.01 g: measured ~1e-3 g (scripts/step_study.py: 2e-3 / 1e-3 / 5e-4
    # differ from 2.5e-4 by 3.8e-3 / 9e-4 / 7e-4 g); 1 % of 1 g is ten times
    # below the 0.1 g resolution ride analyses use (ASTM F2291 envelopes);
    # a first-order or unstable integration, or output read before Newton
    # converged, differs by > 0.05 g at the 10-60 Hz contact frequencies
    assert diff < 0.01, diff

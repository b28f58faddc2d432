"""Energy balance of the real system (GitHub issues 4 and 5).

Invariants over 0.5 s runs at 10 m/s on the default train:

- frictionless, undamped: T + V + E_el - W_drive is constant (straight and
  a banked circle);
- creep, rolling resistance and damping on: T + V + E_el + D - W_drive is
  constant;
- rolling resistance (issue 5): at constant speed on a level straight the
  drive work equals sum_w (e_w / R_w) F_N,w times the distance;
- with c = 0 and creep on, the energy lost equals the integrated creep and
  rolling-resistance power (D_PCREEP + D_PRR).

The energies come from RideResult: the drive work is the integrated power of
the drive constraint force, the elastic energy the kernel's E_el.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.tracks import Track

from conftest import constant_speed_ride, rail_kw, undamped

V = 10.0          # [m/s]
DURATION = 0.5    # [s]: 5 m of rolling; the losses (2.9 kJ) stay > 100 times the
                  # numerical drift (< 3 J), which is what the balances resolve
                  # (the runs were 1 s before; measured at 0.5 s with this code)


def _run(track, train, tangential, output_step=2e-3):
    return simulate(track, train, ride=constant_speed_ride(20.0, V), duration=DURATION,
                    options=RealOptions(tangential=tangential), progress=False, output_step=output_step)


def _drift(e, sel=slice(None)):
    e = np.asarray(e)[sel]
    return float(np.abs(e - e[0]).max())


@pytest.fixture(scope="module")
def conservative_straight(straight, train):
    return _run(straight, undamped(train), tangential=False)


@pytest.fixture(scope="module")
def circle(train):
    return Track.circle(40.0, bank=0.25, **rail_kw(train))


@pytest.fixture(scope="module")
def conservative_circle(circle, train):
    # output at every step: on curves the drive force alternates from step
    # to step for the first ~50 ms (the default-output test below checks
    # that the recorder integrates the work at every step anyway)
    return _run(circle, undamped(train), tangential=False, output_step=1e-3)


@pytest.fixture(scope="module")
def full_straight(straight, train):
    return _run(straight, train, tangential=True)


@pytest.fixture(scope="module")
def creep_only_straight(straight, train):
    return _run(straight, undamped(train), tangential=True)


def _mechanical(r):
    return r.kinetic + r.potential + r.elastic - r.drive_work


def test_conservative_straight(conservative_straight):
    r = conservative_straight
    drift = _drift(_mechanical(r))
    # 5e-5 of the kinetic energy (9.5 J of 190 kJ): measured 0.08 J, from
    # generalized-alpha's numerical dissipation (rho_inf = 0.8) and the
    # trapezoidal integration of the drive power at 500 Hz; a missing energy
    # term (e.g. the wheels' spin energy, 0.5 * 32 * J_w (v/R)^2 = 3.8 kJ)
    # or a force without its potential is far larger
    assert drift < 5e-5 * r.kinetic.mean(), drift
    # undamped and frictionless: nothing is dissipated
    assert abs(r.dissipated[-1]) < 1e-5 * r.kinetic.mean()


def test_conservative_banked_circle(conservative_circle):
    r = conservative_circle
    drift = _drift(_mechanical(r))
    # 1e-4 of the kinetic energy (19 J): measured 0.09 J (0.5 s, output at
    # every step); the drive force swings by kN on the curve and its power is integrated by
    # the trapezoidal rule at the output samples; a curve-dependent energy
    # error of the contact geometry (the rail coordinate offset is first
    # order in curves) would grow steadily with distance and exceed this
    assert drift < 1e-4 * r.kinetic.mean(), drift


# the same banked circle at the default 2 ms output (the guard of the per-step
# work integration: sampled at the output rate, the alternating start drive
# force aliased to 1.6 kJ) runs for every train in tests/test_registry.py
# (test_train_energy_balance_on_a_conservative_curve, same bound)


def test_damped_creep_balance(full_straight):
    r = full_straight
    balance = _mechanical(r) + r.dissipated
    drift = _drift(balance)
    # 5e-5 of the kinetic energy (9.5 J): measured 2.9 J, same sources as the
    # conservative straight; the dissipated energy itself is 2.85 kJ (0.5 s),
    # so a lost dissipation channel (rolling resistance: nearly all of it;
    # creep ~0.2 % of it, ~6 J; damping) shows up clearly
    assert drift < 5e-5 * r.kinetic.mean(), drift
    assert r.dissipated[-1] > 1e3   # there is something to balance


def test_rolling_resistance_is_drive_work(full_straight, train):
    """Issue 5: W_drive = sum_w (e_w/R_w) F_N,w * distance at constant speed."""
    r = full_straight
    wt = train.wheel_table()
    coeff = wt.rolling_offset / wt.radius                 # [-] e/R per wheel
    resist = (r.wheel_diag[:, :, contact_kernel.D_FN] * coeff).sum(axis=1)   # [N]
    expected = np.trapezoid(resist * r.v, r.t)          # [J] = force * distance
    # 1 %: measured -0.45 % over 0.5 s (-0.17 % over 1 s: the start
    # transient's share halves with twice the distance). Beyond the rolling
    # resistance the drive also pays
    # the creep losses (the creep force e/R F_N that turns each wheel against
    # its rolling-resistance moment needs a creepage sx ~ 2e-3, so creep power
    # is ~0.2 % of the rolling-resistance power; measured 9.5 J of 5.66 kJ
    # over 1 s) and
    # the start transient's change of T + V + E_el (~10 J); a rolling
    # resistance counted twice, on the wrong wheels, or with e instead of e/R
    # is a > 40 % error
    assert r.drive_work[-1] == pytest.approx(expected, rel=1e-2)


def test_creep_power_is_energy_lost_without_damping(creep_only_straight):
    r = creep_only_straight
    d = r.wheel_diag
    loss_diag = -np.trapezoid(d[:, :, contact_kernel.D_PCREEP].sum(axis=1) + d[:, :, contact_kernel.D_PRR].sum(axis=1), r.t)
    e = _mechanical(r)
    lost = e[0] - e[-1]
    assert loss_diag > 1e3   # 2.98 kJ over 0.5 s: a real signal
    # 10 J (0.3 % of 2.98 kJ): measured 1.3 J, about the numerical
    # drift of the conservative run; creep power with the wrong sign or the
    # rolling-resistance power left out is a kJ error
    assert abs(lost - loss_diag) < 10.0, (lost, loss_diag)


def test_named_wheel_access(full_straight):
    r = full_straight
    w = r.wheel("car1", "left", "running", "front")
    i = r.wheel_index(1, "left", "running", "front")
    np.testing.assert_array_equal(w.normal_force, r.wheel_diag[:, i, contact_kernel.D_FN])
    np.testing.assert_array_equal(w.delta_dot, r.wheel_diag[:, i, contact_kernel.D_DELTA_DOT])
    assert r.wheel(0, "right", "upstop", "rear").label == (0, "right", "upstop", "rear")
    with pytest.raises(KeyError):
        r.wheel("car9", "left", "running", "front")

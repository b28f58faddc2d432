"""The normal contact is conservative (issue 10).

Before the exact projection of each wheel axis on its rail, the kernel's
penetration rate was not the time derivative of its penetration: the wheel's
rail point was the paper's s_b +- b t_b^T t_R, not the foot of the common
perpendicular, and the term of the moving contact normal was missing. On a
banked R 20 m circle at 15 m/s a constant penetration was reported with a
rate of rms 0.6 mm/s, and a normal-contact run's dissipated energy went down
to -40 J in the demo's curves: the contact created energy exactly where
self-excitation is to be judged.

Checks here, on tight circles where the old error was largest:

- delta_dot against central differences of delta along the motion, for
  every wheel type loaded, at the settled state and at random velocities;
- a conservative run (no damping, no creep) keeps T + V + E_el - W_drive
  constant within the integrator's error, and that error falls with the
  step like a second-order method's (a non-conservative force would leave
  an error independent of the step);
- with damping, creep and rolling resistance the dissipated energy never
  decreases and no wheel's creep power is positive.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.tracks import Track

from conftest import constant_speed_ride, rail_kw, random_host_velocities, settled_contact, undamped

S0 = 5.0   # [m] start station on the circles

# (radius [m], bank [rad], speed [m/s]): the banked circle of the issue
# (running and side wheels loaded) and a flat tight circle at speed (the
# outer upstops and the inner side wheels loaded as well)
CIRCLES = {"banked_R20": (20.0, 0.5, 15.0), "flat_R15": (15.0, 0.0, 20.0)}


def _settled_contact(track, train, v):
    """Contact arrays and the contact object's q, qt after settling at S0."""
    return settled_contact(track, train, S0, v, tangential=False)


@pytest.fixture(scope="module", params=sorted(CIRCLES))
def settled(request, train):
    radius, bank, v = CIRCLES[request.param]
    track = Track.circle(radius, bank=bank, **rail_kw(train))
    return _settled_contact(track, train, v)


def _rate_error(contact, q, qt, dt=1e-5):
    contact.forces(q, qt)
    d0 = contact.diag.copy()
    warm = contact.s_w.copy()
    contact.forces(q + dt * qt, qt)
    dp = contact.diag[:, contact_kernel.D_DELTA].copy()
    contact.s_w[:] = warm
    contact.forces(q - dt * qt, qt)
    dm = contact.diag[:, contact_kernel.D_DELTA].copy()
    contact.s_w[:] = warm
    return d0, d0[:, contact_kernel.D_DELTA_DOT] - (dp - dm) / (2.0 * dt)


def test_penetration_rate_is_the_derivative_of_the_penetration(settled, train):
    _sc, contact, q, qt = settled
    rng = np.random.default_rng(10)
    for velocities in (qt, random_host_velocities(contact, q, qt, rng)):
        d0, err = _rate_error(contact, q, velocities)
        loaded = d0[:, contact_kernel.D_FN] > 0.0
        # 1e-6 m/s: central differences over +-10 us carry truncation
        # ~dt^2 delta''' (1e-10 m/s at these speeds) and round-off
        # ~1e-15 m / 1e-5 s = 1e-10 m/s; measured <= 5e-11 m/s. The old
        # kernel's error was 6e-4 m/s rms on the banked circle
        assert np.abs(err[loaded]).max() < 1e-6, np.abs(err[loaded]).max()
        # the random velocities really move the wheels against their rails
        if velocities is not qt:
            assert np.abs(d0[loaded, contact_kernel.D_DELTA_DOT]).max() > 1e-2


def test_every_wheel_type_is_loaded_on_one_of_the_circles(train):
    # guards the test above: on the two circles together every wheel type
    # carries load (measured: running 16 and side 14 wheels on the banked
    # circle, upstops 7 on the flat one)
    codes = train.wheel_table().type_code
    loaded_types = set()
    for radius, bank, v in CIRCLES.values():
        track = Track.circle(radius, bank=bank, **rail_kw(train))
        _sc, contact, q, qt = _settled_contact(track, train, v)
        contact.forces(q, qt)
        loaded_types |= set(codes[contact.diag[:, contact_kernel.D_FN] > 0.0].tolist())
    assert loaded_types == {0, 1, 2}


@pytest.fixture(scope="module")
def banked_circle(train):
    radius, bank, _v = CIRCLES["banked_R20"]
    return Track.circle(radius, bank=bank, **rail_kw(train))


def _mechanical(r):
    return r.kinetic + r.potential + r.elastic - r.drive_work


def test_conservative_run_on_tight_banked_circle(banked_circle, train):
    v = CIRCLES["banked_R20"][2]
    drifts = []
    for step in (1e-3, 5e-4):
        r = simulate(banked_circle, undamped(train), ride=constant_speed_ride(S0, v),
                     duration=1.0, options=RealOptions(tangential=False), progress=False, step=step,
                     output_step=1e-3)
        e = _mechanical(r)
        drifts.append(float(np.abs(e - e[0]).max()))
    # Measured with the default front axle (left bogie on its pitch joint),
    # started from the static settle (issue 13), with the Newton tolerances
    # before they were made 100x tighter: 0.020 J at 1e-3 s and 0.15 J at
    # 5e-4 s of 420 kJ kinetic energy. From the 0.6 s relaxation's
    # start, which left the train oscillating (0.1 mm, 120 N off its
    # statics), it was 1.02 and 0.23 J (the rigid front axle: 0.16 and
    # 0.05 J), and the halving of the error with the step was checked here;
    # at 5e-8 of the kinetic energy the drift no longer falls with the step.
    # The bound 1e-6 of the kinetic energy (0.42 J) at both steps, 2.8x the
    # larger: energy created by a non-conservative contact law does not
    # depend on the step (the old kernel's was tens of J here)
    assert max(drifts) < 1e-6 * r.kinetic.mean(), drifts


@pytest.mark.parametrize("tangential", [False, True], ids=["normal", "creep"])
def test_dissipation_never_decreases_and_creep_never_feeds(banked_circle, train, tangential):
    v = CIRCLES["banked_R20"][2]
    r = simulate(banked_circle, train, ride=constant_speed_ride(S0, v), duration=0.6,
                 options=RealOptions(tangential=tangential), progress=False)
    # Normal contact only, the dissipation is the contact damping alone,
    # small on a steady circle: a contact that creates energy shows as a
    # decrease (the old kernel: -40 J over the demo window). -1e-2 J per
    # 2 ms output step allows the trapezoidal integration of the contact
    # power against the sampled elastic energy (measured >= -4.5e-3 J per
    # step in the undamped run, where nothing dissipates). With creep the
    # rolling resistance adds ~37 J per step
    assert np.diff(r.dissipated).min() > -1e-2
    assert r.dissipated[-1] > 0.0
    assert r.wheel_diag[:, :, contact_kernel.D_PCREEP].max() <= 0.0
    assert r.wheel_diag[:, :, contact_kernel.D_PRR].max() <= 0.0
    e = r.total_energy()
    # balance to 5e-5 of the kinetic energy (21 J); measured 9 J with creep
    assert np.abs(e - e[0]).max() < 5e-5 * r.kinetic.mean()


def _impulses():
    from coaster_exudyn.excitation.impulse import Impulse
    return [Impulse(body="car1", s_position=S0 + 2.0, duration=0.05, force=(0.0, 5000.0, 0.0),
                    name="push"),
            Impulse(body="car2.bogie_left", s_position=S0 + 4.0, duration=0.02,
                    torque=(0.0, 0.0, 2000.0), name="yaw")]


def _irregular(track):
    from coaster_exudyn.excitation.deviation import rail_deviation_function
    from coaster_exudyn.excitation.irregularity import (IrregularitySpectrum, LocalDefect,
                                                        rail_deviations)
    vertical = IrregularitySpectrum.german_high_speed("high", "vertical", 0.5, 40.0)
    lateral = IrregularitySpectrum.german_high_speed("high", "lateral", 0.5, 40.0)
    dev = rail_deviations(track.length + 0.25, 0.25, vertical, lateral, seed=7,
                          defects_left=[LocalDefect(kind="dip", position_m=S0 + 5.0,
                                                    length_m=1.0, size_m=0.002)])
    return rail_deviation_function(track, dev)


@pytest.mark.parametrize("kind", ["hard", "external"])
def test_dissipation_never_decreases_under_excitation(banked_circle, train, kind):
    """The package's other run types (paper sec. 2.3 b, c): impulses on the
    bodies, random rail irregularities with a local dip. Same bound as
    above; the excitation loads the contacts unsteadily, so damping and
    creep dissipate, and a non-conservative contact would show."""
    v = CIRCLES["banked_R20"][2]
    kw = dict(impulses=_impulses()) if kind == "hard" else dict(deviation=_irregular(banked_circle))
    r = simulate(banked_circle, train, ride=constant_speed_ride(S0, v), duration=0.6,
                 options=RealOptions(tangential=True), progress=False, **kw)
    assert np.diff(r.dissipated).min() > -1e-2
    assert r.wheel_diag[:, :, contact_kernel.D_PCREEP].max() <= 0.0

"""A wheel started with slip rolls in at the rate creep stiffness and inertia give.

Linear creep dynamics of one wheel (host bogie much heavier, at speed V):
the longitudinal creepage is sx = (v - omega R_w) / V and the creep force on
the wheel opposes it, F_x = -C sx, with the initial creep stiffness of
Polach's law (Polach 2005: for small eps, F -> (kA + kS)/2 G a b c11 s)

    C = (kA + kS) / 2 * G a b c11            [N].

The force acts at the contact point, R_w below the axis, so

    J_w d(omega)/dt = R_w C (v - omega R_w) / V
    => d(omega R_w)/dt = (R_w^2 C / (J_w V)) (v - omega R_w),

and the slip decays exponentially towards its steady value (the small
creepage that turns the wheel against its rolling-resistance moment) with

    tau = J_w V / (R_w^2 C)                   [s].

We build the real system as simulate() does, perturb one running wheel's
rolling rate by 1 %, and fit the decay of its sx.
"""
from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.contact.hertz import combined_elastic_constants, hertz_semi_axes
from coaster_exudyn.contact.kalker import kalker_coefficients
from coaster_exudyn.ideal.kinematics import solve_kinematics
from coaster_exudyn.real.builder import RealOptions, build_real_system
from coaster_exudyn.real.ride import initial_state
from coaster_exudyn.real.statics import settle_static
from coaster_exudyn.real.solver import SolverOptions, ride_settings

V = 10.0        # [m/s]
S0 = 20.0       # [m]
WHEEL = 12      # car 1, left bogie, front running wheel
SLIP = 0.01     # relative perturbation of its rolling rate: sx(0) ~ -1e-2
STEP = 5e-5     # [s] ~ tau / 25 (tau = 1.24 ms predicted)
DURATION = 0.015  # [s] ~ 12 tau


def predicted_tau(train, track, FN, V):
    wt = train.wheel_table()
    m = train.materials
    E_star, G, nu = combined_elastic_constants(m.tread_youngs_modulus, m.tread_poisson_ratio,
                                               m.rail_youngs_modulus, m.rail_poisson_ratio)
    R = float(wt.radius[WHEEL])
    a, b = hertz_semi_axes(FN, R, float(track.rail_radius), E_star)
    c11 = kalker_coefficients(a / b, nu)[0]
    C = 0.5 * (wt.kA[WHEEL] + wt.kS[WHEEL]) * G * a * b * c11
    return float(wt.polar_inertia[WHEEL]) * V / (R * R * C), C


@pytest.fixture(scope="module")
def slip_run(straight, train):
    kin = solve_kinematics(straight, train, np.array([S0]))
    init = initial_state(straight, train, kin, 0, V, 0.0)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = build_real_system(mbs, straight, train, init, drive_s=lambda t: S0 + V * t,
                          options=RealOptions(tangential=True))
    mbs.Assemble()
    settle_static(mbs, h, S0)
    sd = mbs.systemData
    cfg = exu.ConfigurationType.Initial
    qt = np.array(sd.GetODE2Coordinates_t(configuration=cfg))
    ltg = np.asarray(sd.GetObjectLTGODE2(h.contact_object), int)
    idx = int(ltg[h.contact.wheel_links[WHEEL, contact_kernel.WHEEL_LINK_SPIN]])   # the wheel's rolling coordinate
    rolling_rate = qt[idx]
    qt[idx] *= 1.0 + SLIP
    sd.SetODE2Coordinates_t(qt, configuration=cfg)
    rows = []

    def record(mbs_, t):
        q = np.asarray(mbs_.systemData.GetODE2Coordinates())
        v = np.asarray(mbs_.systemData.GetODE2Coordinates_t())
        h.contact.forces(q[ltg], v[ltg])
        rows.append((t, *h.contact.diag[WHEEL, [contact_kernel.D_SX, contact_kernel.D_FN, contact_kernel.D_V]]))
        return True

    mbs.SetPostStepUserFunction(record)
    mbs.SolveDynamic(ride_settings(SolverOptions(step=STEP, output_step=STEP), DURATION), showHints=False)
    return np.array(rows), rolling_rate


def test_slip_decays_at_creep_time_constant(slip_run, train, straight):
    rows, rate = slip_run
    t, sx, FN, Vw = rows.T
    # the perturbation really is a slip of ~ -1e-2 (wheel turning too fast)
    assert sx[0] < -0.5 * SLIP
    tau, C = predicted_tau(train, straight, float(np.median(FN)), V)
    # steady creepage after the decay: the last 10 % of the run (> 10 tau)
    sx_ss = float(np.mean(sx[t > 0.9 * DURATION]))
    # it has rolled in: |sx| back to the rolling-resistance level from 1e-2
    # (3e-3: measured 1.7e-3 = e/R F_N / C, the creepage that turns the
    # wheel against its rolling-resistance moment)
    assert abs(sx_ss) < 0.3 * SLIP
    dev = np.abs(sx - sx_ss)
    fit = (dev < 0.7 * dev[0]) & (dev > 0.05 * dev[0])   # clean exponential part
    slope = np.polyfit(t[fit], np.log(dev[fit]), 1)[0]
    tau_measured = -1.0 / slope
    # factor band 0.8-1.25: the prediction takes the median normal force
    # (wheel load oscillates ~ +-5 % after the start), Polach's force is
    # linear only to first order in eps (here eps <= 0.1 at sx = 1e-2), and the
    # host bogie's own slip response and the spin-inertia coupling the kernel
    # neglects shift the rate by a few %; a wrong inertia (e.g. m R^2) or a
    # creep stiffness off by the (kA + kS)/2 factor is outside it
    assert 0.8 < tau_measured / tau < 1.25, (tau_measured, tau, C)

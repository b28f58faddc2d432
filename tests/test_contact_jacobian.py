"""The contact Jacobian against differences of the contact forces.

:func:`coaster_exudyn.contact.kernel.contact_jacobian` gives Exudyn's
Newton the matrix -f_q df/dq - f_qt df/dqt of all wheels' generalized
forces, by forward differences wheel by wheel inside the compiled code. It
does not enter a run's solution, only Newton's convergence rate, so an
error in it shows as slow steps, not as wrong results; these tests catch
it directly. The linearization (stability map, decay rates) takes its K
and D from the same function with central differences
(``ContactArrays.central_jacobian``): there the matrix is the result. The reference here is independent of the kernel's own
differencing: central differences of the whole force vector
(:func:`~coaster_exudyn.contact.kernel.contact_forces`) coordinate by
coordinate, so every coupling the kernel leaves out (a wheel on another
host, another wheel's rolling coordinate) would show as well.

State: the default train settled on a banked R 20 m circle at 15 m/s with
creep on, and random host and rolling rates on top (creepages of a few
per cent, so the creep forces are in their nonlinear range).
"""
from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from coaster_exudyn.contact import kernel as K
from coaster_exudyn.ideal.kinematics import solve_kinematics
from coaster_exudyn.real.builder import RealOptions, build_real_system
from coaster_exudyn.real.simulate import _RideSpline, initial_state, settle_static
from coaster_exudyn.tracks import Track

from conftest import constant_speed_ride, rail_kw

S0, V = 5.0, 15.0   # [m], [m/s] on the circle


@pytest.fixture(scope="module")
def state(train):
    track = Track.circle(20.0, bank=0.5, **rail_kw(train))
    ride = constant_speed_ride(S0, V)
    kin = solve_kinematics(track, train, np.array([S0]))
    init = initial_state(track, train, kin, 0, V, 0.0)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = build_real_system(mbs, track, train, init, drive_s=_RideSpline(ride.t, ride.s_z).shifted(0.0),
                          options=RealOptions(tangential=True))
    mbs.Assemble()
    settle_static(mbs, h, S0)
    sd = mbs.systemData
    cfg = exu.ConfigurationType.Initial
    ltg = np.asarray(sd.GetODE2Coordinates(configuration=cfg))
    idx = np.asarray(sd.GetObjectLTGODE2(h.contact_object), int)
    q = ltg[idx]
    qt = np.asarray(sd.GetODE2Coordinates_t(configuration=cfg))[idx]
    c = h.contact
    rng = np.random.default_rng(7)
    qt = qt.copy()
    for o in c.host_off:                       # host rates ~0.05 m/s, ~0.1 rad/s
        qt[o:o + 3] += rng.normal(0.0, 0.05, 3)
        p = c.qref[o + 3:o + 7] + q[o + 3:o + 7]
        dp = rng.normal(0.0, 0.05, 4)
        qt[o + 3:o + 7] += dp - (dp @ p) / (p @ p) * p
    spins = c.wi[:, K.WI_SPIN]
    qt[spins] *= 1.0 + rng.normal(0.0, 0.02, len(spins))   # ~2 % slip
    return SC, c, q, qt


def _forces(c, q, qt):
    warm = c.s_w.copy()
    f = np.asarray(c.forces(q, qt), float)
    c.s_w[:] = warm            # every evaluation from the same warm starts
    return f


def _reference(c, q, qt, velocity, eps):
    n = len(q)
    J = np.zeros((n, n))
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = eps
        if velocity:
            fp, fm = _forces(c, q, qt + dq), _forces(c, q, qt - dq)
        else:
            fp, fm = _forces(c, q + dq, qt), _forces(c, q - dq, qt)
        J[:, j] = -(fp - fm) / (2.0 * eps)
    return J


def _kernel(c, q, qt, f_q, f_qt):
    warm = c.s_w.copy()
    J = c.jacobian(q.tolist(), qt.tolist(), f_q, f_qt)
    assert np.array_equal(c.s_w, warm)          # the Jacobian leaves the warm starts
    return J


def test_the_state_has_creep_in_its_nonlinear_range(state):
    _sc, c, q, qt = state
    _forces(c, q, qt)
    loaded = c.diag[:, K.D_FN] > 0.0
    # guards the tests below: loaded running, side and upstop wheels or not,
    # the creepages must be beyond the linear range of Polach's law
    # (measured: 31 wheels loaded, creepage up to 4.7 %)
    assert loaded.sum() >= 16
    creep = np.hypot(c.diag[loaded, K.D_SX], c.diag[loaded, K.D_SY])
    assert creep.max() > 5e-3, creep.max()


# largest error allowed, relative to the largest entry. Forward (Newton's
# matrix): eps f''/(2 f'), for the Hertz law 1e-7 m / (4 delta) = 2.5e-4
# at delta = 0.1 mm, the creep forces 1e-5 m/s over their regularization
# speed 0.1 m/s; measured 1.1e-5 (positions) and 2e-6 (velocities).
# Central (the linearization's): measured 2.4e-7 and 4e-9, the
# reference's own error being of that order. A left-out coupling or a
# wrong factor would be of the order of the entries.
TOLERANCE = {False: 1e-3, True: 1e-5}


@pytest.mark.parametrize("central", [False, True], ids=["forward", "central"])
@pytest.mark.parametrize("velocity", [False, True], ids=["dq", "dqt"])
def test_contact_jacobian_matches_central_differences_of_the_forces(state, velocity, central):
    _sc, c, q, qt = state
    # reference steps 1e-6 (positions) and 1e-4 (velocities): central
    # differences of the whole force vector, truncation ~eps^2
    J_ref = _reference(c, q, qt, velocity, 1e-4 if velocity else 1e-6)
    c.central_jacobian = central
    try:
        J = _kernel(c, q, qt, 0.0 if velocity else 1.0, 1.0 if velocity else 0.0)
    finally:
        c.central_jacobian = False
    scale = np.abs(J_ref).max()
    err = np.abs(J - J_ref)
    assert err.max() < TOLERANCE[central] * scale, (err.max(), scale)
    # every block the reference sees is there: no entry of 1 % of the
    # largest is missing from the kernel's matrix
    big = np.abs(J_ref) > 1e-2 * scale
    assert np.all(np.abs(J[big]) > 0.5 * np.abs(J_ref[big]))


def test_contact_jacobian_combines_the_two_factors(state):
    _sc, c, q, qt = state
    # Exudyn asks for f_q df/dq + f_qt df/dqt with its integrator's
    # factors (1 and gamma / (beta h) ~ 1e3 here): one call must be the
    # weighted sum of the two parts, up to round-off of the sum
    f_q, f_qt = 1.0, 1.2e3
    J = _kernel(c, q, qt, f_q, f_qt)
    parts = f_q * _kernel(c, q, qt, 1.0, 0.0) + f_qt * _kernel(c, q, qt, 0.0, 1.0)
    assert np.allclose(J, parts, rtol=1e-12, atol=1e-9 * np.abs(parts).max())

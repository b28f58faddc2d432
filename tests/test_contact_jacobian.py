"""The contact Jacobian against differences of the contact forces.

:func:`coaster_exudyn.contact.kernel.contact_jacobian` gives Exudyn's
Newton the matrix -f_q df/dq - f_qt df/dqt of all wheels' generalized
forces, by forward differences bogie by bogie inside the compiled code. It
does not enter a run's solution, only Newton's convergence rate, so an
error in it shows as slow steps, not as wrong results; these tests catch
it directly. The linearization (stability map, decay rates) takes its K
and D from the same function with central differences
(``ContactArrays.central_jacobian``): there the matrix is the result.
The reference here is independent of the kernel's own differencing: central differences of the whole force vector
(:func:`~coaster_exudyn.contact.kernel.contact_forces`) coordinate by
coordinate, so every coupling the kernel leaves out (a wheel on another
host, another wheel's rolling coordinate) would show as well.

State: the default train settled on a banked R 20 m circle at 15 m/s with
creep on, and random host and rolling rates on top (creepages of a few
per cent, so the creep forces are in their nonlinear range).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.tracks import Track

from conftest import rail_kw, random_host_velocities, settled_contact

S0, V = 5.0, 15.0   # [m], [m/s] on the circle


@pytest.fixture(scope="module")
def state(train):
    track = Track.circle(20.0, bank=0.5, **rail_kw(train))
    SC, c, q, qt = settled_contact(track, train, S0, V, tangential=True)
    rng = np.random.default_rng(7)
    qt = random_host_velocities(c, q, qt, rng)
    spins = c.wheel_links[:, contact_kernel.WHEEL_LINK_SPIN]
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
    warm, diag = c.s_w.copy(), c.diag.copy()
    J = c.jacobian(q.tolist(), qt.tolist(), f_q, f_qt)
    # the Jacobian leaves the warm starts and the diagnostics as they were
    assert np.array_equal(c.s_w, warm) and np.array_equal(c.diag, diag)
    return J


def test_the_state_has_creep_in_its_nonlinear_range(state):
    _sc, c, q, qt = state
    _forces(c, q, qt)
    loaded = c.diag[:, contact_kernel.D_FN] > 0.0
    # guards the tests below: loaded running, side and upstop wheels or not,
    # the creepages must be beyond the linear range of Polach's law
    # (measured: 31 wheels loaded, creepage up to 4.7 %)
    assert loaded.sum() >= 16
    creep = np.hypot(c.diag[loaded, contact_kernel.D_SX], c.diag[loaded, contact_kernel.D_SY])
    assert creep.max() > 5e-3, creep.max()


# largest error allowed in each row, relative to the row's largest entry
# (so a wrong small block, a rolling coordinate's row or a creep term, is
# not hidden under the Hertz stiffness). Forward differences (Newton's
# matrix) err by eps f''/(2 f'): for the Hertz law 1e-7 m / (4 delta) =
# 2.5e-4 at delta = 0.1 mm, for the creep forces 1e-5 m/s over their
# regularization speed 0.1 m/s; measured 2.9e-4 (positions) and 1.9e-5
# (velocities), so 2e-3 allows wheels down to delta ~ 0.013 mm. Central
# differences (the linearization's) err by ~eps^2 times the ratio of the
# third to the first derivative: measured 2e-6 and 9e-8, so 2e-5. A
# left-out coupling or a wrong factor would be of the order of the row's
# entries.
TOLERANCE = {False: 2e-3, True: 2e-5}


def _without_rolling_coordinates(c):
    """The same contact with the wheels of the first bogie without rolling
    coordinates (the kernel's 14-column branch: spin index -1)."""
    wheel_links = c.wheel_links.copy()
    wheel_links[c.wheel_links[:, contact_kernel.WHEEL_LINK_BOGIE] == 0, contact_kernel.WHEEL_LINK_SPIN] = -1
    return dataclasses.replace(c, wheel_links=wheel_links)


@pytest.mark.parametrize("spins", ["all", "bogie0_without"])
@pytest.mark.parametrize("central", [False, True], ids=["forward", "central"])
@pytest.mark.parametrize("velocity", [False, True], ids=["dq", "dqt"])
def test_contact_jacobian_matches_central_differences_of_the_forces(state, velocity, central, spins):
    _sc, c, q, qt = state
    if spins != "all":
        c = _without_rolling_coordinates(c)
    # reference steps 1e-6 (positions) and 1e-4 (velocities): central
    # differences of the whole force vector, truncation ~eps^2
    J_ref = _reference(c, q, qt, velocity, 1e-4 if velocity else 1e-6)
    c.central_jacobian = central
    try:
        J = _kernel(c, q, qt, 0.0 if velocity else 1.0, 1.0 if velocity else 0.0)
    finally:
        c.central_jacobian = False
    row_scale = np.abs(J_ref).max(axis=1)
    rows = row_scale > 0.0
    err = np.abs(J - J_ref).max(axis=1)
    worst = (err[rows] / row_scale[rows]).max()
    assert worst < TOLERANCE[central], worst
    # rows the forces do not depend on (bodies without wheels, unloaded
    # wheels' rolling coordinates) are exactly zero in the kernel's matrix
    assert np.all(J[~rows] == 0.0)
    # the test sees the rolling coordinates: they have rows of their own
    spins_used = c.wheel_links[:, contact_kernel.WHEEL_LINK_SPIN][c.wheel_links[:, contact_kernel.WHEEL_LINK_SPIN] >= 0]
    assert rows[spins_used].sum() >= 8


def test_contact_jacobian_combines_the_two_factors(state):
    """One call with both factors is the weighted sum of the two parts
    (linearity in f_q, f_qt; that each factor multiplies its own columns is
    the test above, which asks for one part at a time)."""
    _sc, c, q, qt = state
    # Exudyn asks for f_q df/dq + f_qt df/dqt with its integrator's
    # factors (1 and gamma / (beta h) ~ 1e3 here): one call must be the
    # weighted sum of the two parts, up to round-off of the sum
    f_q, f_qt = 1.0, 1.2e3
    J = _kernel(c, q, qt, f_q, f_qt)
    parts = f_q * _kernel(c, q, qt, 1.0, 0.0) + f_qt * _kernel(c, q, qt, 0.0, 1.0)
    assert np.allclose(J, parts, rtol=1e-12, atol=1e-9 * np.abs(parts).max())

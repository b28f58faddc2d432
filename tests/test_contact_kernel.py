"""The contact kernel's building blocks against independent evaluations.

- The rail tables: the kernel's quintic interval polynomials
  (:func:`~coaster_exudyn.contact.kernel.rail_eval`) reproduce the knots they
  are made of and the track's own rail axes between them.
- The wheel-axis projection ends with a Taylor step when the Newton update
  is below ``PROJECTION_TAYLOR_STEP``: from a close warm start it must land
  where the full iteration from far away lands.
- One force call computes each host's and bogie's frame once for the run of
  wheels they carry: the forces must not depend on the order of the wheels.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real.contact_model import rail_tables
from coaster_exudyn.tracks import Track

from conftest import rail_kw, random_host_velocities, settled_contact


@pytest.fixture(scope="module")
def circle(train):
    """A tight banked circle (R 15 m): the largest curvature and twist of
    the shipped tests, where interpolation and projection errors are largest."""
    return Track.circle(15.0, bank=0.5, **rail_kw(train))


def _tables(track):
    knots, h = rail_tables(track)
    return knots, contact_kernel.rail_coefficients(knots, h), h


@pytest.mark.parametrize("closed_wrap", [False, True])
def test_rail_tables_reproduce_their_knots(circle, closed_wrap):
    knots, rail, h = _tables(circle)
    idx = np.arange(0, knots.shape[1] - 1, 37)
    for side in (0, 1):
        for i in idx:
            s = i * h + (circle.length if closed_wrap else 0.0)
            r, r1, r2 = contact_kernel.rail_eval(rail, side, s, h, circle.length, True)
            # round-off of the Horner sums of terms ~|r| = 15 m (a few ulp)
            np.testing.assert_allclose(r, knots[side, i, 0:3], rtol=0, atol=1e-12)
            np.testing.assert_allclose(r1, knots[side, i, 3:6], rtol=0, atol=1e-11)
            np.testing.assert_allclose(r2, knots[side, i, 6:9], rtol=0, atol=1e-9)


def test_rail_tables_follow_the_track_between_knots(circle):
    _knots, rail, h = _tables(circle)
    rng = np.random.default_rng(3)
    s = rng.uniform(0.0, circle.length, 200)
    exact = circle.rail_axes(s)
    for side in (0, 1):
        got = np.array([np.concatenate(contact_kernel.rail_eval(rail, side, si, h, circle.length, True))
                        for si in s])
        # quintic Hermite on 5 cm knots: error ~ (h kappa)^6 R, 1e-14 m at
        # R 15 m; the bound leaves room for the track's own curve (its
        # knots are not a circle's exact arcs), far below the contact's
        # micrometre scale
        np.testing.assert_allclose(got[:, 0:3], exact[side, :, 0:3], rtol=0, atol=1e-9)
        np.testing.assert_allclose(got[:, 3:6], exact[side, :, 3:6], rtol=0, atol=1e-7)


@pytest.mark.parametrize("offset", [3e-7, -8e-7])
@pytest.mark.parametrize("where", ["circle", "demo"])
def test_projection_taylor_step_lands_on_the_full_iteration(circle, demo_track, where, offset):
    # on the demo track: the turnaround's entry, the heartline roll and
    # the two curves where |r'.r''| is largest (0.0039 1/m at 904 and 943
    # m, sampled every 0.5 m): the terms of the Taylor step's error bound
    # that a circle of constant bank lacks
    track, stations = {"circle": (circle, (3.0, 40.0, 77.0)),
                       "demo": (demo_track, (200.0, 741.0, 904.0, 943.0))}[where]
    _knots, rail, h = _tables(track)
    L = track.length
    assert abs(offset) < contact_kernel.PROJECTION_TAYLOR_STEP
    for side in (0, 1):
        for s_true in stations:
            r, r1, _r2 = contact_kernel.rail_eval(rail, side, s_true, h, L, True)
            t = np.asarray(r1) / np.linalg.norm(r1)
            # a wheel axis across the rail, 0.14 m off it along a normal
            n = np.cross(t, [0.0, 0.0, 1.0]); n /= np.linalg.norm(n)
            y = np.cross(n, t)
            c = tuple(np.asarray(r) + 0.14 * np.cross(t, y) + 0.03 * y)
            y = tuple(y)
            far = contact_kernel.project_wheel_axis(rail, side, c, y, s_true + 0.02, h, L, True)
            s_far = far[0]
            near = contact_kernel.project_wheel_axis(rail, side, c, y, s_far + offset, h, L, True)
            # the docstring's bounds: Newton 0.05 ds^2 < 5e-14 m in s, the
            # series 1e-19 m in r and 2e-13 in the tangent; the full
            # iteration itself stops within 1e-13 (1 + s) of the root
            tol_s = 1e-13 * (1.0 + s_true) + 5e-14
            assert abs(near[0] - s_far) < tol_s
            np.testing.assert_allclose(near[1], far[1], rtol=0, atol=2 * tol_s)
            np.testing.assert_allclose(near[2], far[2], rtol=0, atol=2e-13 + 2 * tol_s)
            assert abs(near[3] - far[3]) < 2 * tol_s
            # the Taylor point is where the rail is: as evaluating it there
            r_at, _r1_at, _ = contact_kernel.rail_eval(rail, side, near[0], h, L, True)
            np.testing.assert_allclose(near[1], r_at, rtol=0, atol=1e-13 * (1.0 + np.abs(r_at).max()))
            # and the full iteration is at the common perpendicular
            d = np.asarray(c) - np.asarray(far[1])
            d_perp = d - (d @ np.asarray(y)) * np.asarray(y)
            assert abs(d_perp @ np.asarray(far[2])) < 1e-12


def test_forces_do_not_depend_on_the_order_of_the_wheels(demo_track, train):
    SC, c, q, qt = settled_contact(demo_track, train, 150.0, 20.0, True)
    qt = random_host_velocities(c, q, qt, np.random.default_rng(5))
    f_ref = c.forces(q, qt).copy()
    diag_ref = c.diag.copy()
    perm = np.random.default_rng(2).permutation(c.n_wheels)
    s_w = c.s_w[perm].copy()
    diag = np.zeros_like(c.diag)
    f = contact_kernel.contact_forces(np.asarray(q, float), np.asarray(qt, float), c.qref, c.host_off, c.bogie_links,
                         c.bogie_params, np.ascontiguousarray(c.wheel_links[perm]), np.ascontiguousarray(c.wheel_params[perm]),
                         c.rail, c.rail_h, c.length, c.closed, c.opt, s_w, diag)
    # the same sums in another order: round-off of the ~1e3 N forces
    np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(diag, diag_ref[perm], rtol=1e-12, atol=1e-12)
    for central in (False, True):
        J = contact_kernel.contact_jacobian(np.asarray(q, float), np.asarray(qt, float), c.qref, c.host_off,
                               c.bogie_links, c.bogie_params, np.ascontiguousarray(c.wheel_links[perm]),
                               np.ascontiguousarray(c.wheel_params[perm]), c.rail, c.rail_h, c.length,
                               c.closed, c.opt, s_w, diag, 1.0, 0.01, central)
        c.central_jacobian = central
        J_ref = c.jacobian(q, qt, 1.0, 0.01)
        c.central_jacobian = False
        # the same differences summed in another order
        np.testing.assert_allclose(J, J_ref, rtol=1e-9, atol=1e-9 * np.abs(J_ref).max())
    del SC

"""The real-system run in explicit phases (issue 11): RealRun's phase order,
the drive's frozen state, and the settle's gravity (that of the options, not
standard gravity). That loads="gravity" and "dalembert" settle different
states is tests/test_linearize.py::test_gravity_and_dalembert_settling_differ_on_a_curve."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.drive import Drive
from coaster_exudyn.real.run import RealRun, _RideSpline

from conftest import constant_speed_ride


def test_phases_run_in_order(straight, train):
    """Each phase refuses to run before the ones it needs."""
    run = RealRun.at_station(straight, train, 20.0, 0.0)
    with pytest.raises(RuntimeError, match="'new'"):
        run.settle()
    with pytest.raises(RuntimeError, match="'new'"):
        run.start()
    run.build()
    with pytest.raises(RuntimeError, match="'built'"):
        run.build()
    with pytest.raises(RuntimeError, match="'built'"):
        run.result()


def test_drive_freeze_and_release(straight):
    """Frozen: the target stays at the held station whatever t; released: it
    follows s_z(t) again. The compiled path (piecewise cubic) and the Python
    path (a callable) give the same target."""
    spline = _RideSpline(*(lambda r: (r.t, r.s_z))(constant_speed_ride(20.0, 10.0)))
    fast, slow = Drive(straight, spline.shifted(0.0)), Drive(straight, lambda t: 20.0 + 10.0 * t)
    assert fast.fast and not slow.fast
    for d in (fast, slow):
        assert not d.frozen and d.frozen_s is None
        # a cubic spline through a straight line is that line (to round-off)
        assert d.point(0.5)[0] == pytest.approx(25.0, abs=1e-9)
        with d.held(30.0):
            assert d.frozen and d.frozen_s == 30.0
            for t in (0.0, 0.5, 3.0):
                s, r, tt = d.point(t)
                assert s == 30.0
                # Track.straight runs along x from the origin (its own test)
                np.testing.assert_allclose(r, [30.0, 0.0, 0.0], atol=1e-12)
                np.testing.assert_allclose(tt, [1.0, 0.0, 0.0], atol=1e-12)
        assert not d.frozen
        assert d.point(1.0)[0] == pytest.approx(30.0, abs=1e-9)


@pytest.mark.slow
def test_settle_keeps_a_non_standard_gravity(straight, train):
    """Issue 11's second half of the bug: the settle restored standard gravity
    whatever ``RealOptions.gravity`` said.

    With g = 5 m/s^2 the train settled at rest on a level straight must
    (a) carry its weight m_total g on the contact forces (the drive acts
    along the track, the joints are internal: nothing else holds it up), and
    (b) still have every body's gravity load at (0, 0, -5) afterwards. With
    standard gravity swapped in, (a) would be off by 96 % and (b) fails.
    """
    g = 5.0
    run = RealRun.at_station(straight, train, 20.0, 0.0, options=RealOptions(gravity=(0.0, 0.0, -g)))
    run.build().settle("dalembert")
    mbs, h = run.mbs, run.handles
    for ln in h.gravity_loads:
        np.testing.assert_array_equal(mbs.GetLoadParameter(ln, "loadVector"), [0.0, 0.0, -g])
    import exudyn as exu
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    ltg = np.asarray(sd.GetObjectLTGODE2(h.contact_object), int)
    q = np.asarray(sd.GetODE2Coordinates(configuration=init))[ltg]
    f = h.contact.forces(q, np.zeros_like(q))
    n_host = len(h.hosts)
    lift = f[:7 * n_host].reshape(n_host, 7)[:, 2].sum()
    weight = sum(m for m, _c, _J in h.body_props) * g
    # measured 0.69 % short (18443 of 18570 N): the settle ends with < 1 %
    # of its start amplitude left (SETTLE_TIME's doc) and q_t = 0 here drops
    # the damping forces of that residual motion; standard gravity instead
    # would be 96 % off, so 2 % separates the two with room
    assert lift == pytest.approx(weight, rel=0.02)


def test_failed_ideal_comparison_is_flagged(straight, train, monkeypatch):
    """A failure of the rigid-train comparison keeps the real results but is
    not silent: NaN in car_acc_ideal, the reason in the metadata (which makes
    a scenario case fail, app/scenario.py) and a RuntimeWarning."""
    from coaster_exudyn.real import simulate as sim

    def broken(*args, **kw):
        raise ValueError("no kinematics here")

    monkeypatch.setattr(sim, "ideal_car_gloads", broken)
    with pytest.warns(RuntimeWarning, match="no kinematics here"):
        r = sim.simulate(straight, train, ride=constant_speed_ride(20.0, 0.0), duration=0.01,
                         settle=False, progress=False, options=RealOptions(tangential=False))
    assert len(r.t) > 0 and np.all(np.isfinite(r.car_acc))
    assert np.all(np.isnan(r.car_acc_ideal))
    assert "no kinematics here" in r.metadata["ideal_gloads_error"]

"""The impulse's load (coaster_exudyn.excitation.impulse.PulseLoad): a
constant Exudyn load whose vector is written at each step's start gives the
run of a load user function evaluated by Exudyn, to the bit, with and
without the extrapolated Newton start; a dormant one changes nothing."""
from __future__ import annotations

import math

import numpy as np
import pytest

from coaster_exudyn.excitation.impulse import Impulse
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.ride import RideSpline
from coaster_exudyn.real.run import RealRun
from coaster_exudyn.real.solver import SolverOptions

from conftest import constant_speed_ride

T_END = 0.08
PULSE = Impulse(body="car1", s_position=10.0 + 10.0 * 0.031, duration=0.02,
                force=(0.0, 3000.0, 1500.0), name="kick")


def _run(straight, train, solver, *, user_function=False, dormant=False):
    ride = constant_speed_ride(10.0, 10.0, t_end=1.0)
    spline = RideSpline(ride.t, ride.s_z)
    impulses = () if user_function else (PULSE,)
    run = RealRun.along_ride(straight, train, spline, 0.0, RealOptions(tangential=True),
                             impulses=impulses)

    def user_function_load(r):
        # the way before PulseLoad: Exudyn calls the function at every
        # residual with the step's time
        import exudyn.itemInterface as eii
        body = PULSE.body_number(r.handles)
        m = r.mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localPosition=[0.0] * 3))
        t_imp, T, peak = PULSE.start_time(spline, 0.0), PULSE.duration, list(PULSE.force)

        def f(mbs, t, load):
            if not (t_imp <= t < t_imp + T):
                return [0.0, 0.0, 0.0]
            x = math.sin(math.pi * (t - t_imp) / T)
            return [x * peak[0], x * peak[1], x * peak[2]]
        r.mbs.AddLoad(eii.LoadForceVector(markerNumber=m, loadVector=[0.0] * 3, bodyFixed=False,
                                          loadVectorUserFunction=f))

    run.build(before_assemble=user_function_load if user_function else None)
    if dormant:
        run.pulse_loads[0].armed = False
    run.settle("dalembert")
    run.start()
    run.integrate(T_END, solver)
    assert not run.partial, run.message
    return run.result()


@pytest.mark.parametrize("extrapolated", [True, False], ids=["extrapolated", "exudyn_start"])
def test_pulse_load_is_the_user_function_load_to_the_bit(straight, train, extrapolated):
    solver = SolverOptions(extrapolated_newton_start=extrapolated)
    a = _run(straight, train, solver)
    b = _run(straight, train, solver, user_function=True)
    # the pulse acts: car 1's lateral g-load moves by far more than round-off
    quiet = _run(straight, train, solver, dormant=True)
    assert np.max(np.abs(a.car_acc[:, 0, 1] - quiet.car_acc[:, 0, 1])) > 1e-3
    for name in ("t", "car_acc", "wheel_diag"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_a_dormant_pulse_is_the_run_without_it_to_the_bit(straight, train):
    """A load that stays zero adds +0.0 to the residual: a decay map's
    baseline built with its pulses dormant is the run without them."""
    from coaster_exudyn.real.simulate import simulate
    solver = SolverOptions()
    a = _run(straight, train, solver, dormant=True)
    ride = constant_speed_ride(10.0, 10.0, t_end=1.0)
    b = simulate(straight, train, ride=ride, duration=T_END, progress=False,
                 options=RealOptions(tangential=True))
    for name in ("t", "car_acc", "wheel_diag"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)

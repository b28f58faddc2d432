"""The extrapolated Newton start of the ride integration (``solver.NewtonStart``).

Exudyn's Newton starts every step at zero accelerations and zero Lagrange
multipliers; the package starts it from both extrapolated from the last two
steps. It is a solver strategy: the run must converge to the same solution
(to the Newton tolerance) in fewer iterations. The window is the demo
track's banked turnaround at constant speed, where the modified Newton's
Jacobian goes stale fastest (the bodies turn at ~1.3 rad/s in pitch and
yaw; docs/solver.md, "Newton settings tried").
"""
import numpy as np
import pytest

from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.real.solver import DEFAULT_STEP, SolverOptions, newton_absolute_tolerance
from conftest import constant_speed_ride

DURATION = 0.3       # [s] 300 steps of 1 ms


@pytest.fixture(scope="module")
def runs(demo_track, train):
    a, _b = demo_track.element_extents["turnaround"]
    ride = constant_speed_ride(float(a) + 30.0, 20.0)
    return {on: simulate(demo_track, train, ride=ride, t_start=0.0, duration=DURATION, progress=False,
                         options=RealOptions(tangential=True),
                         solver=SolverOptions(extrapolated_newton_start=on))
            for on in (True, False)}


def test_both_runs_complete_and_only_one_is_extrapolated(runs):
    on, off = runs[True], runs[False]
    assert not on.partial and not off.partial, (on.message, off.message)
    n_on, n_off = on.metadata["newton"], off.metadata["newton"]
    assert n_on["steps"] == n_off["steps"] >= round(DURATION / DEFAULT_STEP)
    # every step but the first (no multipliers yet) and the first after it
    # (no history of two steps) starts extrapolated; Exudyn's zero start otherwise
    assert n_on["extrapolated_starts"] >= n_on["steps"] - 3
    assert n_off["extrapolated_starts"] == 0
    # the switch each run was given is the one its metadata records
    assert on.metadata["solver"]["extrapolated_newton_start"] is True
    assert off.metadata["solver"]["extrapolated_newton_start"] is False


def test_the_solution_is_the_same_to_the_newton_tolerance(runs):
    on, off = runs[True], runs[False]
    # both stop at 1e-10 of the same initial residual (~50 kN): measured
    # 1.0e-6 g apart; 1e-4 g is 20 times below the step study's 0.002 g goal
    assert np.abs(on.car_acc - off.car_acc).max() < 1e-4
    fn_on, fn_off = on.wheel_normal_force, off.wheel_normal_force
    # measured 6e-10 of the largest wheel force apart
    assert np.abs(fn_on - fn_off).max() < 1e-4 * np.abs(fn_off).max()


def test_the_absolute_tolerance_is_set_with_the_start(runs, train):
    # 1e-10 of the default train's weight (3714 kg): 3.64e-6 N, the scale
    # of Exudyn's relative threshold from its zero start (1e-10 of 48-51 kN)
    assert newton_absolute_tolerance(train) == pytest.approx(1e-10 * 3714.0 * 9.81, rel=1e-3)


def test_fewer_newton_iterations(runs):
    n_on, n_off = runs[True].metadata["newton"], runs[False].metadata["newton"]
    # measured 4.04 against 6.54 iterations a step in this window (a count,
    # not a time: the same on every machine); 20 % is well inside that
    assert n_on["iterations_per_step"] < 0.8 * n_off["iterations_per_step"]

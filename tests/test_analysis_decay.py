"""Decay fit (analysis.decay) against closed-form and Exudyn free responses."""
import math

import numpy as np
import pytest

from coaster_exudyn.analysis.decay import (damping_ratio, fit_decay,
                                           fit_decay_envelope)
from coaster_exudyn.errors import InputError


def damped(t, zeta, f_n, phase=0.3):
    wn = 2 * math.pi * f_n
    wd = wn * math.sqrt(1 - zeta ** 2)
    return np.exp(-zeta * wn * t) * np.cos(wd * t + phase), -zeta * wn, wd


def test_damping_ratio_of_a_pole_pair():
    # closed form of the oscillator's pole: s = -zeta wn +- i wn sqrt(1 - zeta^2)
    wn, zeta = 10.0, 0.2
    assert damping_ratio(-zeta * wn, wn * math.sqrt(1 - zeta ** 2)) == pytest.approx(zeta, rel=1e-12)
    assert damping_ratio(3.0, 0.0) == -1.0          # real growing pole
    assert math.isnan(damping_ratio(0.0, 0.0))


def test_pencil_is_exact_on_a_damped_sine():
    t = np.arange(0.0, 1.5, 2e-3)
    x, sigma, wd = damped(t, 0.05, 12.0)
    fit = fit_decay(t, x, f_min=2.0)
    # a noise-free sum of exponentials is the pencil's model: exact to
    # rounding of the SVD/eigen solve, 1e-8 leaves six orders of margin
    assert fit.sigma == pytest.approx(sigma, rel=1e-8)
    assert fit.frequency == pytest.approx(wd / (2 * math.pi), rel=1e-8)
    assert fit.zeta == pytest.approx(0.05, rel=1e-8)
    assert fit.amplitude == pytest.approx(1.0, rel=1e-6)
    assert not fit.growing


def test_pencil_picks_the_dominant_of_two_modes_and_survives_noise():
    t = np.arange(0.0, 1.5, 2e-3)
    x, sigma, wd = damped(t, 0.05, 12.0)
    x = x + 0.3 * np.exp(-80 * t) * np.cos(2 * math.pi * 40 * t)   # a fast contact-like mode
    rng = np.random.default_rng(1)
    x = x + 0.01 * rng.standard_normal(len(t))                      # 1 % of the peak
    fit = fit_decay(t, x, t_from=0.05, f_min=2.0)
    # white noise of 1 % of the amplitude over ~700 samples: the rate error of
    # a least-squares fit is ~ noise / (amplitude sqrt(n)) relative, ~1e-3;
    # 1 % is ten times that
    assert fit.zeta == pytest.approx(0.05, rel=0.01)
    assert fit.frequency == pytest.approx(wd / (2 * math.pi), rel=1e-3)


def test_band_selects_the_mode_of_interest():
    # a stronger, faster-decaying 28 Hz mode beside a 10 Hz one: without a
    # band the energy picks 28 Hz, with f_max = 20 Hz the 10 Hz mode
    t = np.arange(0.0, 1.2, 2e-3)
    x10, s10, wd10 = damped(t, 0.08, 10.0)
    x28, s28, wd28 = damped(t, 0.05, 28.0)
    x = x10 + 3.0 * x28
    assert fit_decay(t, x, f_min=2.0).frequency == pytest.approx(wd28 / (2 * math.pi), rel=1e-6)
    fit = fit_decay(t, x, f_min=2.0, f_max=20.0)
    # noise-free sum of exponentials: exact to rounding (see above)
    assert fit.zeta == pytest.approx(0.08, rel=1e-6)
    assert fit.frequency == pytest.approx(wd10 / (2 * math.pi), rel=1e-6)
    assert math.isnan(fit_decay(t, x, f_min=2.0, f_max=5.0).sigma)   # nothing in the band
    with pytest.raises(InputError, match="decay.f_max"):
        fit_decay(t, x, f_min=2.0, f_max=1.0)


def test_envelope_cross_check_on_one_mode():
    t = np.arange(0.0, 1.5, 2e-3)
    x, sigma, wd = damped(t, 0.05, 12.0)
    env = fit_decay_envelope(t, x, f_min=2.0)
    pen = fit_decay(t, x, f_min=2.0)
    # the discrete Hilbert envelope ripples by ~0.5 % at the window's ends
    # (trimmed); measured agreement 0.2 %, 2 % leaves margin
    assert env.zeta == pytest.approx(pen.zeta, rel=0.02)
    assert env.frequency == pytest.approx(pen.frequency, rel=1e-3)


def test_growing_sine_is_flagged():
    t = np.arange(0.0, 1.0, 2e-3)
    x = np.exp(0.5 * t) * np.sin(2 * math.pi * 8.0 * t)
    fit = fit_decay(t, x, f_min=2.0)
    assert fit.growing
    assert fit.sigma == pytest.approx(0.5, rel=1e-8)   # exact model, see above
    assert fit.zeta < 0


def test_window_shorter_than_one_period_is_an_input_error():
    t = np.arange(0.0, 1.5, 2e-3)
    x, _, _ = damped(t, 0.05, 12.0)
    with pytest.raises(InputError, match=r"window.*allowed \[0\.5, "):
        fit_decay(t, x, window=0.3, f_min=2.0)
    with pytest.raises(InputError, match="decay.t_from"):
        fit_decay(t, x, t_from=2.0, f_min=2.0)
    with pytest.raises(InputError, match="decay.f_min"):
        fit_decay(t, x, f_min=0.0)


def test_zero_response_gives_nan_not_a_fit():
    t = np.arange(0.0, 1.0, 2e-3)
    fit = fit_decay(t, np.zeros_like(t), f_min=2.0)
    assert math.isnan(fit.sigma) and fit.rms == 0.0 and not fit.growing


def exudyn_oscillator(m, k, d, x0, t_end, step):
    """Free response of a mass on a CoordinateSpringDamper, generalized-alpha."""
    import exudyn as exu
    import exudyn.itemInterface as eii

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(eii.NodePoint(referenceCoordinates=[0.0, 0.0, 0.0],
                                     initialCoordinates=[x0, 0.0, 0.0]))
    mbs.AddObject(eii.ObjectMassPoint(mass=m, nodeNumber=node))
    ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    m_xyz = [mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=i))
             for i in range(3)]
    mbs.AddObject(eii.CoordinateSpringDamper(markerNumbers=[m_ground, m_xyz[0]],
                                             stiffness=k, damping=d))
    for i in (1, 2):   # y and z held: a one-coordinate oscillator
        mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[m_ground, m_xyz[i]]))
    sensor = mbs.AddSensor(eii.SensorNode(nodeNumber=node, storeInternal=True,
                                          outputVariableType=exu.OutputVariableType.Displacement))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = int(round(t_end / step))
    s.timeIntegration.endTime = t_end
    # spectral radius 1: the trapezoidal limit of generalized-alpha, no
    # numerical damping (its period error at 200+ steps per period is ~1e-5)
    s.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    s.timeIntegration.verboseMode = 0
    s.solution.file.write = False
    s.solution.sensors.writePeriod = step
    s.timeIntegration.newton.relativeTolerance = 1e-10
    exu.SolveDynamic(mbs, s, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    data = mbs.GetSensorStoredData(sensor)
    return data[:, 0], data[:, 1]


@pytest.mark.parametrize("zeta", [0.05, -0.03])
def test_exudyn_oscillator_damping_is_recovered(zeta):
    m, f_n = 80.0, 6.0
    k = m * (2 * math.pi * f_n) ** 2
    d = 2 * zeta * math.sqrt(k * m)          # negative d: a negatively damped oscillator
    t, x = exudyn_oscillator(m, k, d, x0=0.01, t_end=1.5, step=5e-4)
    fit = fit_decay(t, x, t_from=0.0, f_min=2.0)
    # the criterion: within 5 %; the integrator's error (trapezoidal,
    # 333 steps per period) is ~1e-5 in frequency and the damping it adds is 0,
    # so the fit should land far inside it
    assert fit.zeta == pytest.approx(zeta, rel=0.05)
    assert fit.frequency == pytest.approx(f_n * math.sqrt(1 - zeta ** 2), rel=1e-3)
    assert fit.growing == (zeta < 0)

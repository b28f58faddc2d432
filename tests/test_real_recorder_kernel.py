"""The recorder's compiled per-step work (``real._record``): its sums over
the wheels are numpy's, bit for bit (the recorded arrays stay those of the
Python recorder it replaced), its sample arrays keep what was recorded when
they grow, and a run's samples are the solver's state at the output times."""
import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.real import _record
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.run import RealRun
from conftest import constant_speed_ride


@pytest.mark.parametrize("n", [0, 1, 7, 8, 9, 15, 16, 17, 48, 84, 127, 128, 129, 255, 256, 257,
                               1000, 4099])
def test_pairwise_sum_is_numpys_bit_for_bit(n):
    # a strided column, as the recorder sums diag[:, D_POWER]; magnitudes
    # over ten decades so that the order of the additions shows in the bits
    rng = np.random.default_rng(n)
    d = rng.standard_normal((n, contact_kernel.D_NCOLS)) * 10.0 ** rng.integers(-5, 5, (n, contact_kernel.D_NCOLS))
    for col in (contact_kernel.D_POWER, contact_kernel.D_EEL):
        expected = d[:, col].sum()
        got = _record.pairwise_sum(d[:, col], 0, n)
        assert np.float64(got).tobytes() == expected.tobytes(), (n, col, got, expected)
    # the sign of a zero sum too: a column of -0.0 (wheels without contact power)
    z = np.full((n, 2), -0.0)
    assert np.float64(_record.pairwise_sum(z[:, 0], 0, n)).tobytes() == z[:, 0].sum().tobytes(), n


def test_samples_are_the_state_at_output_times_and_survive_growth(straight, train):
    """The last sample of a run is the state Exudyn ends in (its time, the
    contact's diagnostics there, the drive's multiplier), and the arrays
    grown beyond their first capacity hold the same rows."""
    ride = constant_speed_ride(20.0, 5.0)
    run = RealRun.along_ride(straight, train, ride, 0.0, RealOptions(tangential=True)).build()
    run.settle().start().integrate(0.02)
    rec, sd = run.recorder, run.mbs.systemData
    assert rec.n == 11                      # t = 0, 0.002, ..., 0.02 at the 2 ms output step
    # the solver's times are sums of 1e-3 s steps: round-off of ~1e-15 s, far below 1e-12 s
    np.testing.assert_allclose(rec.rows["t"], np.arange(11) * 2e-3, atol=1e-12)
    # the last step is an output step: its row is the final state
    c = run.handles.contact
    assert c.evaluated
    np.testing.assert_array_equal(rec.rows["diag"][-1], c.diag)
    assert rec.rows["lam"][-1] == -sd.GetAECoordinates()[rec.ae]
    # elastic energy: numpy's sum of the wheels' column
    assert rec.rows["el"][-1] == c.diag[:, contact_kernel.D_EEL].sum()
    before = {k: v.copy() for k, v in rec.rows.items()}
    rec._allocate(2 * rec.capacity)
    after = rec.rows
    assert rec.capacity >= 2 * 11 and set(after) == set(before)
    for k in before:
        np.testing.assert_array_equal(after[k], before[k], err_msg=k)

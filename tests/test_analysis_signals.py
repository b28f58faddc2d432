"""Known answers of the shared signal helpers (coaster_exudyn.analysis.signals)
and the layering rule that analysis never imports plotting."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from coaster_exudyn.analysis import signals
from coaster_exudyn.app.metrics import band_rms as metrics_band_rms

FS = 400.0
ANALYSIS = Path(signals.__file__).parent
BANDS = ((0.5, 5.0), (5.0, 20.0), (20.0, 80.0))


def _t(duration):
    return np.arange(int(round(duration * FS))) / FS


def _line(amp, f, t):
    """A cosine on the record's bin f = k fs / (2 n) with the DCT-II basis'
    phase (samples at (n + 1/2) / fs): one basis vector of the split."""
    return amp * np.cos(2 * np.pi * f * (t + 0.5 / FS))


def test_lines_on_the_record_bins_give_amplitude_over_sqrt2_per_band():
    t = _t(20.0)                          # bins every 1 / (2 T) = 0.025 Hz
    lines = {2.0: 0.03, 5.0: 0.02, 12.5: 0.07, 40.0: 0.01, 120.0: 0.05}   # [Hz]: [g]
    x = 0.4 + sum(_line(a, f, t) for f, a in lines.items())
    rms = signals.band_rms(t, x, BANDS)
    # each line is one orthonormal basis vector: its mean square a^2/2 sits in
    # one coefficient, nothing leaks; the 5 Hz line on the common edge counts in
    # [5, 20) only; 120 Hz and the mean (0 Hz) lie in no band. Round-off only
    want = np.sqrt([0.03**2 / 2, (0.02**2 + 0.07**2) / 2, 0.01**2 / 2])
    np.testing.assert_allclose(rms, want, rtol=1e-12)
    # bands that tile [0, fs/2] add up to the mean square, mean included
    tiles = signals.band_rms(t, x, [(0.0, 5.0), (5.0, 20.0), (20.0, FS / 2)])
    assert np.sum(tiles**2) == pytest.approx(np.mean(x**2), rel=1e-12)


@pytest.mark.parametrize("f0", [7.3, 12.0, 12.37])
@pytest.mark.parametrize("phase", [0.0, 0.3, 1.2])
def test_a_sine_off_the_basis_leaks_as_the_rectangular_window_predicts(f0, phase):
    """No window: a sinusoid not on a basis vector leaks with the Dirichlet
    tail of the rectangular window, |c_k|^2 ~ 1/(k - k0)^2 in the odd bins
    beside it. Summed beyond an edge d bins away (d = 2 T delta) that is at
    most about 2 / (pi^2 d) of its power, the most for the worst phase; the
    mirror term 1 / (k + k0) of the even extension adds up to a third of that
    towards DC (measured: 1.25 times the estimate at 7.3 Hz, phase 0, in
    0.5-5 Hz), so the tolerance is 1.5 times the estimate."""
    t, amp, T = _t(20.0), 0.05, 20.0
    x = amp * np.sin(2 * np.pi * f0 * t + phase)
    low, mid, high = signals.band_rms(t, x, BANDS) ** 2 / (amp**2 / 2)   # power fractions
    d_lo, d_hi = 2 * T * (f0 - 5.0), 2 * T * (20.0 - f0)
    est = lambda d: 1.5 * 2 / (np.pi**2 * d)                             # noqa: E731
    # the record's mean square is A^2/2 to 1 / (2 pi f0 T) (not whole periods)
    rec = 1.0 / (2 * np.pi * f0 * T)
    assert abs(mid - 1.0) <= est(d_lo) + est(d_hi) + rec
    assert low <= est(d_lo) and high <= est(d_hi)
    # 12 Hz, 20 s: 0.14 % of the power, 0.07 % of the band RMS at most
    assert abs(np.sqrt(mid) - 1.0) < 2e-3


def test_white_noise_splits_by_bandwidth():
    """The orthonormal DCT of white Gaussian noise of variance s^2 has
    independent N(0, s^2) coefficients, so n times a band's mean square over
    s^2 is chi-square with K degrees of freedom, K the band's bins
    (bandwidth times 2 T): its expectation is s^2 K / n = s^2 (hi - lo) /
    (fs / 2). The bounds are the 1e-6 and 1 - 1e-6 quantiles (5.3 sigma;
    1800 bins in 5-20 Hz: +-17 %): a factor 2 anywhere fails them."""
    from scipy import stats
    sigma, T = 0.02, 60.0
    t = _t(T)
    x = sigma * np.random.default_rng(7).normal(size=t.size)
    bands = BANDS + ((80.0, 200.0),)
    ms = signals.band_rms(t, x, bands) ** 2
    width = np.array([hi - lo for lo, hi in bands])
    k = np.round(width * 2 * T)                    # bins in each band
    q = stats.chi2.ppf([[1e-6, 1 - 1e-6]], k[:, None])
    share = ms / sigma**2                          # expected: width / (fs / 2)
    assert np.all(q[:, 0] / t.size <= share) and np.all(share <= q[:, 1] / t.size)
    np.testing.assert_allclose(share, width / (FS / 2), rtol=0.18)


def test_band_rms_is_the_periodogram_of_the_mirrored_record():
    """The definition's other form: the one-sided periodogram of the record
    followed by its mirror image (2 n samples, bins k fs / (2 n)), summed over
    the band, with numpy's FFT. Equal to round-off."""
    t = _t(3.0)
    rng = np.random.default_rng(5)
    x = rng.normal(size=(t.size, 2)) + np.linspace(0.0, 3.0, t.size)[:, None]
    y = np.concatenate([x, x[::-1]])
    n2 = y.shape[0]
    power = np.abs(np.fft.rfft(y, axis=0)) ** 2 / n2**2
    power[1:(n2 + 1) // 2] *= 2.0
    f = np.fft.rfftfreq(n2, 1.0 / FS)
    want = np.sqrt([power[(f >= lo) & (f < hi)].sum(axis=0) for lo, hi in BANDS])
    np.testing.assert_allclose(signals.band_rms(t, x, BANDS), want, rtol=1e-10)


def test_a_drift_across_the_record_stays_out_of_the_bands():
    """Why the even extension: a linear drift D over a record of T seconds
    has cosine coefficients -4 D / (pi k)^2 (odd k), so [lo, ...) gets the
    mean square 8 D^2 / pi^4 sum_{odd k >= K} k^-4 = 4 D^2 / (3 pi^4 K^3),
    K = 2 T lo. T = 23.6 s, 0.5-5 Hz: 1.0e-3 D. (The periodic extension joins
    the ends by a jump D and gives 0.06 D; not what the record holds.)"""
    T, D = 23.6, 1.0
    t = _t(T)
    rms = signals.band_rms(t, D * t / T, [(0.5, 5.0)])[0]
    K = 2 * T * 0.5
    assert rms <= 1.05 * D * np.sqrt(4 / (3 * np.pi**4 * K**3))
    assert rms < 1.1e-3 * D


def test_a_band_without_a_bin_is_nan():
    t = _t(2.0)                          # bins every 0.25 Hz, up to 199.75 Hz
    x = np.sin(2 * np.pi * 10.0 * t)
    rms = signals.band_rms(t, x, [(5.26, 5.45), (210.0, 300.0), (150.0, 300.0)])
    assert np.isnan(rms[0]) and np.isnan(rms[1]) and np.isfinite(rms[2])


def test_a_non_uniform_grid_is_resampled_like_every_consumer_does():
    # a run's first output step is 3 ms, then 2 ms (the recorder's grid)
    t = np.concatenate([[0.0], 0.003 + 0.002 * np.arange(5000)])
    x = np.sin(2 * np.pi * 11.0 * t)
    tu, xu = signals.resample_uniform(t, x)
    fs = 1.0 / np.median(np.diff(tu))
    np.testing.assert_allclose(signals.band_rms(t, x, BANDS),
                               np.sqrt(signals.band_mean_square(xu, fs, BANDS)), rtol=1e-15)
    assert metrics_band_rms(t, x, BANDS) == pytest.approx(signals.band_rms(t, x, BANDS),
                                                          rel=1e-15)


def test_band_mask_is_half_open_and_tolerates_edge_roundoff():
    f = np.arange(11) * 0.5 * (1 - 1e-12)   # 5 Hz bin a few ulp low
    m = signals.band_mask(f, 5.0, 10.0)
    assert m[10] and not m[9]


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            mod = ("." * node.level) + (node.module or "")
            yield mod
            for a in node.names:
                yield f"{mod}.{a.name}"
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


@pytest.mark.parametrize("path", sorted(ANALYSIS.glob("*.py")), ids=lambda p: p.name)
def test_analysis_never_imports_plotting(path):
    # any import, also inside functions, of the plotting package or matplotlib
    bad = [m for m in _imports(path) if "plotting" in m or m.startswith("matplotlib")]
    assert not bad, f"{path.name} imports {bad}"

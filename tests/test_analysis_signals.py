"""Known answers of the shared signal helpers (coaster_exudyn.analysis.signals)
and the layering rule that analysis never imports plotting."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from coaster_exudyn.analysis import signals
from coaster_exudyn.analysis import vibration as vib
from coaster_exudyn.app.metrics import band_rms as metrics_band_rms

FS = 400.0
ANALYSIS = Path(signals.__file__).parent


def _sine(amp, f0, duration=20.0, phase=0.3):
    t = np.arange(int(round(duration * FS))) / FS
    return t, amp * np.sin(2 * np.pi * f0 * t + phase)


def test_periodogram_band_rms_of_an_on_bin_sine_is_amplitude_over_sqrt2():
    amp, f0 = 0.07, 12.0                 # 12 Hz: whole periods in 20 s, one bin
    t, x = _sine(amp, f0)
    f, p = signals.periodogram_psd(x, FS)
    rms = signals.band_rms(f, p, [(0.5, 5.0), (5.0, 20.0), (20.0, 80.0)])
    # all the power sits in the 12 Hz bin: round-off only (~1e-16 relative)
    assert rms[1] == pytest.approx(amp / np.sqrt(2), rel=1e-12)
    assert np.all(rms[[0, 2]] < 1e-12 * amp)


def test_periodogram_integrates_to_the_mean_square_dc_included():
    rng = np.random.default_rng(3)
    x = rng.normal(size=1001) + 0.4      # odd N: no Nyquist bin
    f, p = signals.periodogram_psd(x, FS)
    # Parseval of the DFT is exact; the tolerance is summation round-off
    assert np.sum(p) * (f[1] - f[0]) == pytest.approx(np.mean(x ** 2), rel=1e-12)


def test_one_band_rule_for_metrics_and_vibration():
    """The study metrics (whole-record periodogram) and the vibration
    analysis (Welch) integrate their PSDs with the same half-open rule, so a
    sine of known amplitude gives A/sqrt(2) in its band in both."""
    amp = 0.05
    t, x = _sine(amp, 12.0)              # on a bin of both (1 s and 20 s records)
    acc = np.zeros((t.size, 1, 3))
    acc[:, 0, 2] = x
    bands = ((0.5, 5.0), (5.0, 20.0), (20.0, 80.0))
    m = metrics_band_rms(t, acc, bands)
    v = vib.relative_vibration(t, acc, bands=[("b%d" % i,) + b for i, b in enumerate(bands)])
    # on-bin: nothing leaks from the periodogram; each 1 s Hann segment keeps
    # A^2/2 exactly (see test_analysis_vibration): round-off only
    np.testing.assert_allclose(m[:, 0, 2], [0, amp / np.sqrt(2), 0], atol=1e-12)
    np.testing.assert_allclose(v.band_rms[:, 0, 2], [0, amp / np.sqrt(2), 0], atol=1e-12)


def test_a_line_on_a_band_edge_belongs_to_the_upper_band():
    amp = 0.05
    t, x = _sine(amp, 5.0)
    f, p = signals.periodogram_psd(x, FS)
    low, high = signals.band_rms(f, p, [(0.5, 5.0), (5.0, 20.0)])
    assert high == pytest.approx(amp / np.sqrt(2), rel=1e-12)   # round-off
    assert low < 1e-12 * amp
    # Welch with a Hann window spreads the line over +-1 bin with weights
    # 1/4 : 1/16 (the window's DFT is 1/2, -1/4, -1/4): the 4 Hz bin of
    # [0.5, 5) gets 1/6 of the power, [5, 20) keeps 5/6 (round-off)
    wf, wp, _, _ = signals.welch_psd(x, FS, window_s=1.0, overlap=0.5)
    wlow, whigh = signals.band_rms(wf, wp, [(0.5, 5.0), (5.0, 20.0)])
    assert whigh == pytest.approx(amp / np.sqrt(2) * np.sqrt(5 / 6), rel=1e-9)
    assert wlow == pytest.approx(amp / np.sqrt(2) * np.sqrt(1 / 6), rel=1e-9)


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

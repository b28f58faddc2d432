"""Spectrogram PSD: sine peak, Parseval, burst localization, pipeline."""
import json

import numpy as np
import pytest

from coaster_exudyn.analysis.psd import (resample_uniform, spectrogram_psd,
                                         vibration_psd)
from coaster_exudyn.errors import InputError

FS = 200.0


def test_sine_peaks_at_its_frequency_and_parseval():
    t = np.arange(0.0, 40.0, 1.0 / FS)
    amp, f0 = 0.3, 12.5
    f, tt, p = spectrogram_psd(amp * np.sin(2 * np.pi * f0 * t), FS,
                               "hann", window_s=2.0, overlap=0.5)
    df = f[1] - f[0]
    assert df == pytest.approx(0.5)
    assert np.all(f[np.argmax(p, axis=0)] == pytest.approx(f0, abs=0.5 * df))
    # density scaling: sum(P) df is the window-weighted mean square of each
    # segment; for an integer number of periods per window and a periodic
    # Hann window that is A^2/2 exactly, so only round-off remains
    power = p.sum(axis=0) * df
    np.testing.assert_allclose(power, amp**2 / 2, rtol=1e-9)


def test_parseval_white_noise():
    rng = np.random.default_rng(5)
    x = rng.normal(0.0, 0.2, 200_000)
    f, tt, p = spectrogram_psd(x, FS, "hann", window_s=1.0, overlap=0.5)
    power = p.sum(axis=0).mean() * (f[1] - f[0])
    # each 200-sample segment estimates the variance with a relative standard
    # deviation of about sqrt(2/200 * 1.9) = 0.14 (Hann-weighted); averaged over
    # ~2000 half-overlapping segments that is ~0.4 %; 2 % is 5 sigma
    assert power == pytest.approx(0.2**2, rel=0.02)


def test_max_psd_vs_time_localizes_a_burst():
    t = np.arange(0.0, 30.0, 1.0 / FS)
    acc = np.zeros((t.size, 2, 3))
    acc[:, :, 2] = 1.0  # static 1 g, removed by the high pass
    burst1 = (t >= 10.0) & (t < 12.0)
    burst2 = (t >= 20.0) & (t < 21.0)
    acc[burst1, 0, 2] += 0.05 * np.sin(2 * np.pi * 8.0 * t[burst1])
    acc[burst2, 1, 1] += 0.05 * np.sin(2 * np.pi * 8.0 * t[burst2])
    res = vibration_psd(t, acc, cutoff_hz=1.0, order=4, window_s=0.5,
                        overlap=0.75)
    assert res.psd.shape == (2, 3, res.frequencies.size, res.times.size)
    peak_t = res.times[np.argmax(res.max_psd_vs_time[0, 2])]
    assert 10.0 <= peak_t <= 12.0
    peak_t = res.times[np.argmax(res.max_psd_vs_time[1, 1])]
    assert 20.0 <= peak_t <= 21.0
    # windows centred more than 0.5 s from the burst (half a window plus
    # 0.25 s) see only the ringing of the zero-phase 1 Hz high pass excited by
    # the burst's abrupt edges: 1.6e-4 of the peak when measured; demanding
    # 1e-3 still separates "burst here" from "burst elsewhere" by 3 decades
    far = (res.times < 9.5) | (res.times > 12.5)
    top = res.max_psd_vs_time[0, 2].max()
    assert res.max_psd_vs_time[0, 2, far].max() < 1e-3 * top
    # the burst frequency is where max PSD vs frequency peaks (df = 2 Hz)
    f_peak = res.frequencies[np.argmax(res.max_psd_vs_frequency[0, 2])]
    assert f_peak == pytest.approx(8.0, abs=1.0)
    assert res.parameters["resampled"] is False


def test_nonuniform_time_is_resampled(tmp_path):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.004, 0.006, 4000))
    acc = np.zeros((t.size, 1, 3))
    acc[:, 0, 1] = np.sin(2 * np.pi * 5.0 * t)
    res = vibration_psd(t, acc, cutoff_hz=0.5, order=2, window_s=2.0,
                        overlap=0.5)
    assert res.parameters["resampled"] is True
    assert res.parameters["fs_hz"] == pytest.approx(200.0, rel=0.02)
    f_peak = res.frequencies[np.argmax(res.max_psd_vs_frequency[0, 1])]
    assert f_peak == pytest.approx(5.0, abs=0.5)
    files = res.to_csv(tmp_path)
    assert [p.name for p in files] == ["max_psd_vs_time.csv",
                                       "max_psd_vs_frequency.csv",
                                       "psd_parameters.json"]
    header = files[0].read_text().splitlines()[0].split(",")
    assert header[:3] == ["time_s", "car1_x_g2_per_hz", "car1_y_g2_per_hz"]
    assert json.loads(files[2].read_text())["window"] == "hann"
    # the tables say which signal they hold (a scenario's a_rel figures are another)
    assert "high-passed" in json.loads(files[2].read_text())["signal"]


def test_resample_keeps_uniform_grid():
    t = np.arange(0.0, 1.0, 0.01)
    tu, xu = resample_uniform(t, np.sin(t))
    assert tu is t


def test_bad_overlap_and_window():
    x = np.zeros(1000)
    with pytest.raises(InputError):
        spectrogram_psd(x, FS, overlap=1.0)
    with pytest.raises(InputError):
        spectrogram_psd(x, FS, window="no-such-window")

"""Vibration as real minus ideal: known answers for a_rel, band RMS, Welch
bounds, band edges and the per-element assignment."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from coaster_exudyn.analysis import vibration as vib
from coaster_exudyn.analysis.psd import vibration_psd
from coaster_exudyn.errors import InputError

FS = 500.0          # [Hz], the real system's output rate
DT = 1.0 / FS


def _t(duration):
    # times as a run records them (k * dt), so 1/median(diff) is a few ulp
    # off 500 Hz: the case that put the 5 Hz bin into "0.5-5 Hz" before
    return np.arange(int(round(duration * FS))) * DT


def _result(t, acc, ideal, s_z=None):
    return SimpleNamespace(t=t, car_acc=acc, car_acc_ideal=ideal,
                           s_z=np.zeros_like(t) if s_z is None else s_z)


# -- a_rel -------------------------------------------------------------------

def test_a_rel_of_the_ideal_itself_is_zero():
    t = _t(4.0)
    rng = np.random.default_rng(0)
    ideal = rng.normal(size=(t.size, 3, 3)) + [0.0, 0.0, 1.0]
    a = vib.relative_acceleration(_result(t, ideal.copy(), ideal))
    # x - x is exactly 0 in floating point
    assert a.shape == (t.size, 3, 3) and np.all(a == 0.0)
    res = vib.RelativeVibration.from_result(_result(t, ideal.copy(), ideal))
    assert np.all(res.band_rms == 0.0) and np.all(res.welch_psd == 0.0)


def test_a_rel_needs_a_finite_ideal():
    t = _t(2.0)
    acc = np.zeros((t.size, 2, 3))
    bad = acc.copy()
    bad[10, 1, 2] = np.nan
    for ideal in (None, bad, acc[:, :1]):
        with pytest.raises(InputError) as exc:
            vib.relative_acceleration(_result(t, acc, ideal))
        assert exc.value.where == "car_acc_ideal"


# -- band RMS -------------------------------------------------------------------

def _line(amp, f, t):
    """A cosine on the record's bin f = k fs / (2 n) with the DCT-II basis'
    phase: one basis vector of the band split, so nothing leaks."""
    return amp * np.cos(2 * np.pi * f * (t + 0.5 * DT))


def test_band_rms_of_lines_is_amplitude_over_sqrt2():
    t = _t(20.0)
    acc = np.zeros((t.size, 2, 3))
    acc[:, 0, 2] = _line(0.05, 12.0, t) + _line(0.02, 2.5, t) + 0.3     # mean: in no band
    res = vib.relative_vibration(t, acc, window_s=1.0, overlap=0.5)
    # one basis vector per line: round-off only (see test_analysis_signals for
    # lines off the basis and their leakage)
    np.testing.assert_allclose(res.band_rms[:, 0, 2], [0.02 / np.sqrt(2), 0.05 / np.sqrt(2),
                                                       0.0], rtol=1e-12, atol=1e-14)
    assert np.all(res.band_rms[:, 1] == 0.0) and np.all(res.band_rms[:, 0, :2] == 0.0)
    assert res.welch_frequencies[np.argmax(res.welch_psd[0, 2])] == pytest.approx(12.0)


def test_bands_that_tile_add_up_to_the_mean_square_and_welch_to_the_variance():
    t = _t(60.0)
    rng = np.random.default_rng(3)
    acc = 0.01 * rng.normal(size=(t.size, 1, 3)) + 0.002
    tiles = (("low", 0.0, 5.0), ("mid", 5.0, 20.0), ("high", 20.0, 250.0))
    res = vib.relative_vibration(t, acc, bands=tiles)
    # Parseval of the orthonormal DCT: exact, mean included; round-off only
    np.testing.assert_allclose(np.sum(res.band_rms**2, axis=0), np.mean(acc**2, axis=0),
                               rtol=1e-12)
    # the Welch PSD (the figures' estimate) integrates to the variance of a
    # stationary signal: ~110 Hann segments of 500 samples estimate it to
    # ~sqrt(1.9 / (110 * 500)) = 0.6 %; 3 % is 5 sigma
    total = np.sum(res.welch_psd, axis=-1) * (res.welch_frequencies[1]
                                              - res.welch_frequencies[0])
    np.testing.assert_allclose(total, np.var(acc, axis=0), rtol=0.03)


def test_band_edges_are_half_open_and_not_counted_twice():
    t = _t(10.0)
    acc = np.zeros((t.size, 1, 3))
    # a line exactly on the 5 Hz bin: by the half-open convention all of it
    # belongs to "5-20 Hz"
    acc[:, 0, 1] = _line(0.1, 5.0, t) + _line(0.02, 3.0, t)
    res = vib.relative_vibration(t, acc, bands=(("a", 0.5, 5.0), ("b", 5.0, 20.0),
                                                ("ab", 0.5, 20.0)))
    f = vib.record_frequencies(t.size, res.parameters["fs_hz"])
    on_edge = np.argmin(np.abs(f - 5.0))
    assert vib.band_mask(f, 5.0, 20.0)[on_edge]
    assert not vib.band_mask(f, 0.5, 5.0)[on_edge]
    a, b, ab = res.band_rms[:, 0, 1] ** 2
    # one basis vector per line, round-off only: the 5 Hz line in "b" alone
    # (double-counted, "a" would hold 0.1^2/2 too; dropped, "b" would be 0)
    assert a == pytest.approx(0.02**2 / 2, rel=1e-12)
    assert b == pytest.approx(0.1**2 / 2, rel=1e-12)
    assert a + b == pytest.approx(ab, rel=1e-12)


# -- Welch bounds -----------------------------------------------------------------

def test_hann_half_overlap_degrees_of_freedom():
    rho = vib.overlap_correlation("hann", 500, 250)
    # Harris (1978): Hann at 50 % overlap is correlated 1/6 (exact for the
    # periodic window: mean of sin^2 cos^2 over half a period / mean sin^4)
    assert rho[0] == pytest.approx(1 / 6, rel=1e-12) and rho.size == 1
    k = 20
    assert vib.welch_dof("hann", 500, 250, k) == pytest.approx(
        2 * k / (1 + 2 * (1 - 1 / k) / 36), rel=1e-12)


def test_welch_bounds_contain_white_noise_psd_at_their_rate():
    sigma, conf = 0.02, 0.9
    true_psd = 2 * sigma**2 / FS       # one-sided white noise [g^2/Hz]
    rng = np.random.default_rng(11)
    inside = []
    for _ in range(8):
        acc = sigma * rng.normal(size=(int(20 * FS), 1, 3))
        res = vib.relative_vibration(_t(20.0), acc, window_s=0.5, confidence=conf)
        lo, hi = res.welch_lower[..., 1:-1], res.welch_upper[..., 1:-1]
        inside.append(((lo <= true_psd) & (true_psd <= hi)).ravel())
    rate = np.mean(np.concatenate(inside))
    # 8 runs x 3 axes x 124 bins = 2976 estimates; neighbouring Hann bins are
    # correlated (about half the bins independent), so the rate scatters by
    # sqrt(0.9 * 0.1 / 1500) = 0.8 %; 2.5 % is 3 sigma. Measured 0.890; with
    # nu = K (half the degrees of freedom) the rate is 0.974 and fails. The 5 %
    # overlap correction of nu (2K -> 1.89K, rate 0.883) is below what this
    # test resolves: test_hann_half_overlap_degrees_of_freedom checks it.
    assert rate == pytest.approx(conf, abs=0.025)


# -- validation ---------------------------------------------------------------------

@pytest.mark.parametrize("kw, where", [
    (dict(bands={"bad": (20.0, 5.0)}), "bands.bad"),
    (dict(bands={"flat": (5.0, 5.0)}), "bands.flat"),
    (dict(bands={"fast": (20.0, 300.0)}), "bands.fast.hi"),
    (dict(bands={"thin": (5.26, 5.45)}), "bands.thin"),   # bins every 0.25 Hz
    (dict(window_s=3.0), "window_s"),
    (dict(window_s=0.01), "window_s"),
    (dict(overlap=1.0), "overlap"),
    (dict(method="bandpass"), "method"),
])
def test_bad_input_names_the_key(kw, where):
    t = _t(2.0)
    with pytest.raises(InputError) as exc:
        vib.relative_vibration(t, np.zeros((t.size, 1, 3)), **kw)
    assert exc.value.where == where
    assert "allowed" in str(exc.value) or "need" in str(exc.value)


# -- per element ------------------------------------------------------------------

def test_dct_bands_partition_the_signal():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(3001, 2, 3))
    tiles = ((0.0, 5.0), (5.0, 20.0), (20.0, 250.0))
    parts = vib.dct_band_signals(x, FS, tiles)
    # orthonormal DCT: the parts add up to x and their energies to x's energy
    np.testing.assert_allclose(parts.sum(axis=0), x, atol=1e-12)
    np.testing.assert_allclose(np.sum(parts**2, axis=(0, 1)), np.sum(x**2, axis=0),
                               rtol=1e-12)


def test_per_element_assignment_by_each_cars_station():
    t = _t(10.0)
    v, lag = 10.0, 7.0                      # [m/s], car 2 trails car 1 by 7 m
    s1 = 5.0 + v * t                        # car 1 from 5 m to 105 m
    stations = np.column_stack([s1, s1 - lag])
    extents = {"A": (0.0, 50.0), "B": (50.0, 80.0), "C": (80.0, 200.0)}
    amp = 0.04
    acc = np.zeros((t.size, 2, 3))
    for c in range(2):
        on_b = (stations[:, c] >= 50.0) & (stations[:, c] < 80.0)
        acc[:, c, 2] = np.where(on_b, amp * np.sin(2 * np.pi * 10.0 * t), 0.0)
    res = vib.relative_vibration(t, acc, stations=stations, element_extents=extents)
    assert res.element_names == ("A", "B", "C")
    # samples at 500 Hz: car 1 on A for (50-5)/10 s; car 2 starts at -2 m,
    # outside every element for 0.2 s (100 samples), then 5 s on A
    np.testing.assert_array_equal(res.element_samples[:, 0], [2250, 1500, 1250])
    np.testing.assert_array_equal(res.element_samples[:, 1], [2500, 1500, 900])
    b = res.band_index("5-20 Hz")
    for car in range(2):
        # the sine is switched on and off at the element ends: the brick-wall
        # band split rings there, spreading ~1 % of the burst's energy outside
        # 5-20 Hz and a little into A and C next to the edges; 2 % on B's RMS
        # and 5 % of the burst on the neighbours
        assert res.element_band_rms[1, b, car, 2] == pytest.approx(amp / np.sqrt(2),
                                                                   rel=0.02)
        assert np.all(res.element_band_rms[[0, 2], b, car, 2] < 0.05 * amp)
        assert res.largest_element("5-20 Hz", car + 1, "z")[0] == "B"
    assert np.all(res.element_band_rms[:, :, :, :2] == 0.0)
    # B lasts 3 s = 15 periods of 5 Hz: it stops counting above 15 periods
    assert res.largest_element("5-20 Hz", 1, "z", min_periods=14.9)[0] == "B"
    assert res.largest_element("5-20 Hz", 1, "z", min_periods=15.1)[0] != "B"


def test_elements_dwell_weighted_mean_square_is_the_whole_records():
    """The per-element band RMS splits the band signals whose RMS over the
    record is the band RMS, so sum_e (samples_e / n) rms_e^2, with the
    samples outside every element as one more part, is band_rms^2 exactly
    (round-off): per band, car and axis."""
    t = _t(12.0)
    rng = np.random.default_rng(8)
    s1 = 3.0 + 9.0 * t                       # car 1 from 3 m to 111 m
    stations = np.column_stack([s1, s1 - 6.0])   # car 2 starts at -3 m: outside for 1/3 s
    extents = {"A": (0.0, 40.0), "B": (40.0, 47.5), "C": (47.5, 120.0)}
    acc = 0.01 * rng.normal(size=(t.size, 2, 3))
    acc[:, :, 2] += 0.03 * np.sin(2 * np.pi * 8.3 * t)[:, None] * (s1 > 50.0)[:, None]
    res = vib.relative_vibration(t, acc, stations=stations, element_extents=extents)
    n = t.size
    outside = n - res.element_samples.sum(axis=0)           # (n_cars,)
    assert outside[0] == 0 and outside[1] == round(3.0 / 9.0 * FS)
    parts = vib.dct_band_signals(res.signal, FS, [b[1:] for b in res.bands])
    off = stations[:, 1] < 0.0
    ms_out = np.zeros_like(res.band_rms)
    ms_out[:, 1] = np.mean(parts[:, off, 1] ** 2, axis=1) * outside[1] / n
    w = res.element_samples[:, None, :, None] / n           # (n_el, 1, n_cars, 1)
    ms = np.nansum(w * res.element_band_rms**2, axis=0) + ms_out
    np.testing.assert_allclose(ms, res.band_rms**2, rtol=1e-11)


def test_from_result_uses_the_tracks_elements():
    t = _t(4.0)
    track = SimpleNamespace(closed=True, length=100.0,
                            element_extents={"first": (0.0, 60.0), "second": (60.0, 100.0)})
    acc = np.zeros((t.size, 1, 3))
    r = _result(t, acc + 0.01 * np.sin(2 * np.pi * 30.0 * t)[:, None, None], acc,
                s_z=50.0 + 10.0 * t)          # 50 -> 90 m: 1 s on first, 3 s on second
    res = vib.RelativeVibration.from_result(r, track)
    assert res.parameters["station"] == "front_axle"
    np.testing.assert_array_equal(res.element_samples[:, 0], [500, 1500])


# -- the paper's method stays available -------------------------------------------

def test_paper_highpass_method_equals_vibration_psd():
    t = _t(6.0)
    rng = np.random.default_rng(4)
    acc = 0.01 * rng.normal(size=(t.size, 2, 3)) + [0.0, 0.0, 1.0]
    acc[:, :, 1] += 0.3 * np.sin(2 * np.pi * 0.8 * t)[:, None]   # a "curve entry"
    ideal = np.zeros_like(acc)
    ref = vibration_psd(t, acc, cutoff_hz=0.5, order=4, window_s=1.0, overlap=0.5)
    res = vib.RelativeVibration.from_result(_result(t, acc, ideal), method="paper_highpass")
    np.testing.assert_allclose(res.max_psd_vs_frequency, ref.max_psd_vs_frequency, rtol=1e-12)
    np.testing.assert_allclose(res.max_psd_vs_time, ref.max_psd_vs_time, rtol=1e-12)
    # against a_rel with the ideal equal to the rigid part, the high pass keeps
    # the 0.8 Hz ride: its 0.5-5 Hz band is far above a_rel's
    rigid = np.zeros_like(acc)
    rigid[:, :, 1] = 0.3 * np.sin(2 * np.pi * 0.8 * t)[:, None]
    rigid[:, :, 2] = 1.0
    rel = vib.RelativeVibration.from_result(_result(t, acc, rigid))
    assert np.all(res.band_rms[0, :, 1] > 10 * rel.band_rms[0, :, 1])


# -- a short real run -----------------------------------------------------------------

@pytest.fixture(scope="module")
def steady_straight_run(straight, train):
    from conftest import constant_speed_ride
    from coaster_exudyn.real.builder import RealOptions
    from coaster_exudyn.real.simulate import simulate
    # the rigid front axle: mirror-symmetric (the default pitch joint sits on
    # the left front bogie only, which leaves 0.8 mg of lateral a_rel)
    return simulate(straight, train, ride=constant_speed_ride(20.0, 10.0), duration=0.4, progress=False,
                    options=RealOptions(tangential=True, front_axle_bogie_pitch=False))


def test_a_rel_of_a_steady_run_on_a_straight_is_zero(steady_straight_run):
    r = steady_straight_run
    a = vib.relative_acceleration(r)
    # the ideal train at constant speed on a level straight feels (0, 0, 1) g;
    # the prescribed s_z(t) goes through a cubic spline whose second
    # derivative is ~1e-8 m/s^2 off zero (measured 5e-9 g)
    np.testing.assert_allclose(r.car_acc_ideal, np.broadcast_to([0.0, 0.0, 1.0],
                                                                r.car_acc_ideal.shape),
                               atol=1e-6)
    # lateral: the train and track are mirror-symmetric, so only round-off
    # (measured 7e-10 g)
    assert np.abs(a[:, :, 1]).max() < 1e-7
    # x and z: the start leaves a short bounce (measured 13 mg peak in z at
    # t = 0.04 s, car 2; 1.8 mg left after t = 0.2 s: the car-pitch mode,
    # ~8 Hz, ~7 % damped, see test_real_statics). 20 mg is below the 0.05 g
    # resolution of ride plots (test_real_start); 3 mg after 0.2 s is 3e-3 of
    # the 1 g the riders feel. A sign or frame error in a_rel would leave
    # ~1 g in z, a wrong time alignment ~the bounce itself, not its decay.
    assert np.abs(a).max() < 0.02
    assert np.abs(a[r.t > 0.2]).max() < 3e-3
    res = vib.RelativeVibration.from_result(r, window_s=0.2,
                                            bands=(("5-20 Hz", 5.0, 20.0),
                                                   ("20-80 Hz", 20.0, 80.0)))
    assert np.all(res.band_rms < 5e-3)

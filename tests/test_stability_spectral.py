"""Temporal or spatial: the peak classification on constructed signals (issue 28)."""
import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.stability.spectral import (FIXED_FREQUENCY, FIXED_WAVELENGTH, UNCLASSIFIED,
                                               classify_peaks, ride_spectrum)

F_MODE = 7.0          # [Hz] a fixed-frequency component (a mode)
WAVELENGTH = 4.0      # [m] a fixed-wavelength component (a track irregularity)
FS = 200.0            # [Hz]
T_END = 40.0          # [s] record; 8 s Welch segments -> 0.125 Hz bins


def _signal(v, seed, a_mode=0.02, a_track=0.03, noise=0.002):
    t = np.arange(0.0, T_END, 1.0 / FS)
    rng = np.random.default_rng(seed)
    x = (a_mode * np.sin(2 * np.pi * F_MODE * t + 0.3)
         + a_track * np.sin(2 * np.pi * v / WAVELENGTH * t + 1.1)
         + noise * rng.standard_normal(t.size))
    return t, x


def _spectra(speeds):
    return [ride_spectrum(*_signal(v, i), v, segment_s=8.0, f_max=30.0) for i, v in enumerate(speeds)]


def test_fixed_frequency_and_fixed_wavelength_peaks_are_told_apart():
    speeds = (10.0, 15.0, 22.0)          # track-forced at 2.5, 3.75, 5.5 Hz
    classes = classify_peaks(_spectra(speeds))
    by_speed = {v: sorted((c.frequency, c.kind, c.wavelength) for c in classes if c.speed == v)
                for v in speeds}
    for v in speeds:
        peaks = by_speed[v]
        # exactly the two components: the noise floor (2e-3 against 2e-2) has
        # no peak of 5 % of the largest prominence
        assert len(peaks) == 2, peaks
        kinds = {round(f, 1): k for f, k, _ in peaks}
        f_track = v / WAVELENGTH
        (f_a, k_a, lam_a), (f_b, k_b, lam_b) = peaks
        track_peak, mode_peak = ((f_a, k_a, lam_a), (f_b, k_b, lam_b)) if abs(f_a - f_track) < abs(
            f_b - f_track) else ((f_b, k_b, lam_b), (f_a, k_a, lam_a))
        # the parabolic refinement puts a windowed sinusoid within 0.1 bin
        # (0.0125 Hz) of its frequency; 0.02 Hz leaves a margin
        assert abs(track_peak[0] - f_track) < 0.02, kinds
        assert abs(mode_peak[0] - F_MODE) < 0.02, kinds
        assert track_peak[1] == FIXED_WAVELENGTH and mode_peak[1] == FIXED_FREQUENCY
        # the wavelength axis: lambda = v / f; 0.02 Hz at 2.5-5.5 Hz is < 1 %
        assert track_peak[2] == pytest.approx(WAVELENGTH, rel=0.01)


def test_band_rms_is_the_same_on_both_axes_and_is_a_sines_amplitude_over_root_two():
    v = 15.0
    spec = ride_spectrum(*_signal(v, 0, noise=0.0), v, segment_s=8.0)
    f_track = v / WAVELENGTH
    # a Hann-windowed sinusoid's PSD spreads over +-2 bins (0.25 Hz): a
    # +-0.5 Hz band holds it all; Welch's density scaling keeps the power
    # to the window's equivalent noise bandwidth (< 1 % here)
    rms_f = spec.band_rms(f_track - 0.5, f_track + 0.5)
    rms_w = spec.band_rms_wavelength(v / (f_track + 0.5), v / (f_track - 0.5))
    assert rms_f == pytest.approx(0.03 / np.sqrt(2), rel=0.02)
    assert rms_w == pytest.approx(rms_f, rel=1e-12)
    # densities: P_s(k) dk = P(f) df with k = f / v
    assert np.trapezoid(spec.psd_spatial, spec.wavenumber) == pytest.approx(
        np.trapezoid(spec.psd, spec.f), rel=1e-12)


def test_speeds_too_close_to_separate_leave_the_peaks_unclassified():
    # at 10 and 10.2 m/s the track-forced peak at 7 Hz would move 0.14 Hz,
    # less than twice the 0.19 Hz tolerance (1.5 bins of 0.125 Hz): no
    # separable pair, so no class
    specs = _spectra((10.0, 10.2))
    kinds = {c.kind for c in classify_peaks(specs) if abs(c.frequency - F_MODE) < 0.1}
    assert kinds == {UNCLASSIFIED}


def test_bad_input_names_the_key():
    t, x = _signal(10.0, 0)
    with pytest.raises(InputError) as e:
        ride_spectrum(t, x, -1.0)
    assert e.value.where == "speed"
    with pytest.raises(InputError) as e:
        classify_peaks(_spectra((10.0,)))
    assert e.value.where == "spectra"
    with pytest.raises(InputError) as e:
        classify_peaks(_spectra((10.0, 10.0)))
    assert e.value.where == "spectra"


def test_figure_and_bad_ride_input(tmp_path):
    from coaster_exudyn.plotting.stability_plots import plot_speed_spectra
    from coaster_exudyn.stability.spectral import measure_speed_spectra
    specs = _spectra((10.0, 15.0, 22.0))
    path = plot_speed_spectra(specs, classify_peaks(specs), tmp_path / "s.png", f_max=30.0)
    assert path.stat().st_size > 10_000          # a drawn PNG, not an empty file
    # t_from outside the ride: an error before any simulation
    with pytest.raises(InputError) as e:
        measure_speed_spectra(None, None, [10.0], None, duration=2.0, t_from=2.0, segment_s=0.5)
    assert e.value.where == "t_from"

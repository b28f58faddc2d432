"""Temporal or spatial: which spectral peaks keep their frequency and which their wavelength.

A vibration of the train ridden at speed v over a section has two kinds of
spectral peaks (issue 28; the paper's motivation, Zamora Agusti and
Kecskemethy, "Self-excitability of roller coaster trains along spatial
trajectories"):

- **fixed-frequency** (modal, or self-excited): a resonance or a limit
  cycle of the train keeps its frequency f when the speed changes; on a
  wavelength axis lambda = v / f it moves with v;
- **fixed-wavelength** (track-forced): rail irregularities of wavelength
  lambda force the frequency f = v / lambda, which scales with the speed;
  on the wavelength axis the peak stays.

Criterion (:func:`classify_peaks`)
----------------------------------
A peak at f_i of the ride at v_i is compared with every other ride j:

    fixed-frequency match: ride j has a peak within tol_ij of f_i,
    fixed-wavelength match: ride j has a peak within tol_ij of f_i v_j / v_i,

with tol_ij = ``resolution_factor`` (df_i + df_j) / 2, df the frequency
resolution (bin width) of each PSD: a peak's frequency is known to half a
bin on each side, and the factor (default 1.5) leaves a margin for a peak
between bins. The two hypotheses are separable for the pair only if their
predictions differ by more than 2 tol_ij, i.e. |f_i (v_j / v_i - 1)| > 2 tol_ij;
otherwise the pair is not counted. A peak is classed by the majority of the
separable pairs that match one hypothesis only (ties and no such pairs:
"unclassified"). With three or more speeds one accidental coincidence does
not decide.

Densities on the two axes: P_s(k) = v P(f) for the spatial frequency
k = f / v [1/m] (P_s dk = P df), so the band RMS is the same on both axes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import signal as _signal

from ..errors import InputError

FIXED_FREQUENCY = "fixed-frequency"
FIXED_WAVELENGTH = "fixed-wavelength"
UNCLASSIFIED = "unclassified"

RESOLUTION_FACTOR = 1.5
"""Tolerance of a peak match in units of the mean bin width [-] (module doc)."""


@dataclass
class RideSpectrum:
    """Welch PSD of one signal of a ride at constant speed.

    Attributes
    ----------
    speed : float
        [m/s].
    f : numpy.ndarray
        Frequencies [Hz].
    psd : numpy.ndarray
        One-sided PSD [unit^2/Hz] of the signal (unit: g for a_rel).
    df : float
        Bin width [Hz].
    peaks : numpy.ndarray
        Peak frequencies [Hz] (:func:`spectral_peaks`).
    """

    speed: float
    f: np.ndarray
    psd: np.ndarray
    df: float
    peaks: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def wavenumber(self) -> np.ndarray:
        """Spatial frequency k = f / v [1/m]."""
        return self.f / self.speed

    @property
    def wavelength(self) -> np.ndarray:
        """lambda = v / f [m] (inf at f = 0)."""
        with np.errstate(divide="ignore"):
            return self.speed / self.f

    @property
    def psd_spatial(self) -> np.ndarray:
        """P_s(k) = v P(f) [unit^2 m] (module doc)."""
        return self.speed * self.psd

    def band_rms(self, f_lo: float, f_hi: float) -> float:
        """RMS [unit] of the signal in [f_lo, f_hi] Hz (trapezoid of the PSD)."""
        m = (self.f >= f_lo) & (self.f <= f_hi)
        return float(np.sqrt(np.trapezoid(self.psd[m], self.f[m]))) if m.sum() > 1 else 0.0

    def band_rms_wavelength(self, lam_lo: float, lam_hi: float) -> float:
        """RMS [unit] in the wavelength band [lam_lo, lam_hi] m (f = v / lambda)."""
        return self.band_rms(self.speed / lam_hi, self.speed / lam_lo)


def ride_spectrum(t, x, speed, *, segment_s=None, f_max=None, n_peaks=6, prominence=0.05) -> RideSpectrum:
    """Welch PSD of ``x`` on uniform times ``t`` [s] of a ride at ``speed`` [m/s].

    Parameters
    ----------
    segment_s : float, optional
        Welch segment length [s] (Hann window, half overlap); the bin width
        is 1 / segment_s. Default: a quarter of the record (at least 8 samples).
    f_max : float, optional
        Peaks are searched below this frequency [Hz] (default Nyquist).
    n_peaks, prominence
        Passed to :func:`spectral_peaks`.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if speed <= 0 or not np.isfinite(speed):
        raise InputError(f"speed = {speed!r} m/s; expected > 0", where="speed")
    if t.ndim != 1 or t.shape != x.shape or len(t) < 16:
        raise InputError("t and x must be equal 1-D arrays of >= 16 samples", where="t")
    dt = np.diff(t)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise InputError("t must be uniformly increasing", where="t")
    fs = 1.0 / dt.mean()
    nper = int(round((segment_s or (t[-1] - t[0]) / 4.0) * fs))
    nper = max(8, min(nper, len(x)))
    f, p = _signal.welch(x - x.mean(), fs=fs, window="hann", nperseg=nper, noverlap=nper // 2,
                         detrend="linear", scaling="density")
    spec = RideSpectrum(float(speed), f, p, float(fs / nper))
    spec.peaks = spectral_peaks(spec, f_max=f_max, n_peaks=n_peaks, prominence=prominence)
    return spec


def spectral_peaks(spec: RideSpectrum, *, f_max=None, n_peaks=6, prominence=0.05) -> np.ndarray:
    """The ``n_peaks`` highest local maxima of the PSD [Hz], ascending.

    A maximum counts when its prominence is at least ``prominence`` times the
    PSD's largest value (scipy ``find_peaks``); the peak frequency is refined
    by a parabola through the bin and its neighbours on log PSD (an accuracy
    well inside half a bin for a windowed sinusoid).
    """
    p = np.asarray(spec.psd, float)
    m = np.ones_like(p, bool) if f_max is None else spec.f <= f_max
    m[0] = False                                   # the mean
    if not m.any() or p[m].max() <= 0:
        return np.zeros(0)
    q = np.where(m, p, 0.0)
    idx, props = _signal.find_peaks(q, prominence=prominence * q.max())
    idx = idx[np.argsort(-props["prominences"])][:n_peaks]
    out = []
    for i in idx:
        if 0 < i < len(p) - 1 and min(p[i - 1], p[i], p[i + 1]) > 0:
            a, b, c = np.log(p[i - 1:i + 2])
            den = a - 2 * b + c
            off = 0.5 * (a - c) / den if den < 0 else 0.0
            out.append(spec.f[i] + float(np.clip(off, -0.5, 0.5)) * spec.df)
        else:
            out.append(float(spec.f[i]))
    return np.sort(np.array(out))


@dataclass
class PeakClass:
    """One spectral peak and its class (module doc).

    speed [m/s], frequency [Hz], wavelength [m]; kind: FIXED_FREQUENCY,
    FIXED_WAVELENGTH or UNCLASSIFIED; votes: (fixed-frequency pairs,
    fixed-wavelength pairs, separable pairs).
    """

    speed: float
    frequency: float
    wavelength: float
    kind: str
    votes: tuple


def _has_peak_near(peaks, f, tol) -> bool:
    return bool(len(peaks)) and float(np.min(np.abs(np.asarray(peaks) - f))) <= tol


def classify_peaks(spectra, resolution_factor=RESOLUTION_FACTOR) -> list:
    """Class every peak of rides at different speeds (criterion: module doc).

    Parameters
    ----------
    spectra : sequence of RideSpectrum
        At least two rides with different speeds (three or more recommended).

    Returns
    -------
    list of PeakClass
        Every peak of every ride, in the order of ``spectra`` and frequency.
    """
    spectra = list(spectra)
    if len(spectra) < 2:
        raise InputError("classify_peaks needs the spectra of at least two speeds", where="spectra")
    speeds = [s.speed for s in spectra]
    if len(set(np.round(speeds, 9))) < len(speeds):
        raise InputError(f"speeds {speeds} m/s repeat; every ride needs its own speed", where="spectra")
    out = []
    for i, si in enumerate(spectra):
        for f in si.peaks:
            n_ff = n_fw = n_sep = 0
            for j, sj in enumerate(spectra):
                if j == i:
                    continue
                tol = resolution_factor * 0.5 * (si.df + sj.df)
                f_wave = f * sj.speed / si.speed
                if abs(f_wave - f) <= 2.0 * tol:
                    continue                           # not separable at these two speeds
                n_sep += 1
                ff = _has_peak_near(sj.peaks, f, tol)
                fw = _has_peak_near(sj.peaks, f_wave, tol)
                n_ff += ff and not fw
                n_fw += fw and not ff
            kind = UNCLASSIFIED
            if n_ff > n_fw and n_ff > n_sep / 2:
                kind = FIXED_FREQUENCY
            elif n_fw > n_ff and n_fw > n_sep / 2:
                kind = FIXED_WAVELENGTH
            out.append(PeakClass(si.speed, float(f), si.speed / f if f > 0 else np.inf, kind,
                                 (n_ff, n_fw, n_sep)))
    return out


def periodic_deviations(devs, wavelength_m, amplitude_m, *, vertical=True):
    """``devs`` (RailDeviations) plus a sinusoid of ``wavelength_m`` [m] and
    ``amplitude_m`` [m] on both rails, in phase (a known track-forced line:
    a corrugation, or supports at a constant pitch)."""
    from dataclasses import replace
    if not (wavelength_m > 0 and np.isfinite(wavelength_m)):
        raise InputError(f"wavelength = {wavelength_m!r} m; expected > 0", where="wavelength")
    line = amplitude_m * np.sin(2 * np.pi * np.asarray(devs.s, float) / wavelength_m)
    key = "vertical" if vertical else "lateral"
    return replace(devs, **{f"{key}_left": getattr(devs, f"{key}_left") + line,
                            f"{key}_right": getattr(devs, f"{key}_right") + line})


@dataclass
class SpeedSpectra:
    """The a_rel spectra of one section ridden at several speeds.

    spectra: channel ("car1.y", ...) -> list of RideSpectrum (one per speed);
    classes: channel -> list of PeakClass; wall_time_s per speed;
    signals: channel -> list of (t [s], a_rel [g]) per speed, on uniform times.
    """

    speeds: list
    spectra: dict
    classes: dict
    wall_time_s: list
    signals: dict = field(default_factory=dict)


def measure_speed_spectra(track, train, speeds, deviation, *, duration, t_from, segment_s,
                          options=None, axes=("y", "z"), f_max=40.0, cars=None) -> SpeedSpectra:
    """Ride the same section at each speed over the same rail deviation and class the peaks.

    Each speed is a stationary ride (:func:`~coaster_exudyn.stability.ride.stationary_ride`)
    of ``duration`` [s]; a_rel of each car (``cars``: indices, default all)
    along ``axes`` [g] from ``t_from`` [s] (after the start's transient) is
    the signal. ``deviation``: ``deviation(s, side)`` of
    :func:`~coaster_exudyn.excitation.deviation.rail_deviation_function`.
    """
    import time

    from ..analysis.vibration import relative_acceleration
    from ..real.simulate import simulate
    from .ride import stationary_ride
    if not 0 <= t_from < duration:
        raise InputError(f"t_from = {t_from!r} s; allowed [0, {duration}) s", where="t_from")
    speeds = [float(v) for v in speeds]
    rides = [stationary_ride(track, train, v, duration=duration) for v in speeds]   # checks first
    signals, walls = {}, []
    for v, ride in zip(speeds, rides):
        w0 = time.perf_counter()
        res = simulate(track, train, ride=ride, duration=duration, progress=False, options=options,
                       deviation=deviation)
        a = relative_acceleration(res)
        t = np.asarray(res.t, float)
        keep = t >= t_from
        # the recorder's output times are uniform to the solver's step
        # arithmetic; the spectra need exactly uniform ones
        dt = float(np.median(np.diff(t[keep])))
        t_u = t[keep][0] + dt * np.arange(int(np.floor((t[keep][-1] - t[keep][0]) / dt + 1e-9)) + 1)
        k = {"x": 0, "y": 1, "z": 2}
        for c in (range(a.shape[1]) if cars is None else cars):
            for ax in axes:
                signals.setdefault(f"car{c + 1}.{ax}", []).append(
                    (t_u, np.interp(t_u, t[keep], a[keep, c, k[ax]])))
        walls.append(time.perf_counter() - w0)
    spectra = {ch: [ride_spectrum(tt, x, v, segment_s=segment_s, f_max=f_max)
                    for v, (tt, x) in zip(speeds, sig)] for ch, sig in signals.items()}
    classes = {ch: classify_peaks(sp) for ch, sp in spectra.items()}
    return SpeedSpectra(speeds, spectra, classes, walls, signals)

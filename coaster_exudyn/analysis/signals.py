"""Generic signal helpers: uniform grids, PSD estimates, bands, band RMS.

The building blocks the analyses share, on plain arrays in any unit [u]:

- :func:`is_uniform`, :func:`resample_uniform`: the uniform time grid every
  spectral estimate needs;
- :func:`spectrogram_psd` (short-time PSD), :func:`welch_psd` (Welch [1]_,
  with its equivalent degrees of freedom :func:`welch_dof` (Percival and
  Walden [3]_) and chi-square bounds :func:`chi2_bounds` (Bendat and
  Piersol [2]_)): spectral *estimates* for figures, not band RMS;
- half-open bands [lo, hi): :func:`band_mask`, and :func:`band_rms`, the one
  band-RMS definition of the package (the RMS of the record's content in
  the band, by the orthonormal DCT-II of the whole record; its square on a
  uniform record :func:`band_mean_square`, its band signals in time
  :func:`dct_band_signals`, its bins :func:`record_frequencies`).

The PSDs are one-sided with density scaling: for a signal in [u] they are in
[u^2/Hz]. A Welch PSD summed over a band times the bin spacing is not the
band RMS: its Hann segments weight every sample by where it falls in its
segments, remove each segment's mean and resolve no finer than 1/window_s.

References
----------
.. [1] P. D. Welch, "The use of fast Fourier transform for the estimation of
   power spectra: a method based on time averaging over short, modified
   periodograms", IEEE Trans. Audio Electroacoustics 15(2), 1967, 70-73.
.. [2] J. S. Bendat, A. G. Piersol, "Random Data: Analysis and Measurement
   Procedures", 4th ed., Wiley, 2010, ch. 8 (errors of spectral estimates).
.. [3] D. B. Percival, A. T. Walden, "Spectral Analysis for Physical
   Applications", Cambridge University Press, 1993, sec. 6.17.
"""
from __future__ import annotations

import numpy as np
from scipy import fft as sfft
from scipy import signal, stats

from ..errors import InputError

UNIFORM_RTOL = 1e-6
"""Relative spread of time steps below which a grid counts as uniform [-]."""


# ------------------------------------------------------------ grids
def is_uniform(t) -> bool:
    """True when the steps of ``t`` [s] agree to :data:`UNIFORM_RTOL`."""
    dt = np.diff(np.asarray(t, dtype=float))
    if dt.size == 0:
        return True
    med = np.median(dt)
    return bool(med > 0 and np.max(np.abs(dt - med)) <= UNIFORM_RTOL * med)


def resample_uniform(t, x, fs_hz: float | None = None):
    """Resample a series on a non-uniform time grid to a uniform one.

    Linear interpolation between the given samples (``numpy.interp`` along
    axis 0). Linear interpolation is a mild low pass (sinc^2 response of the
    local step), so sample finely enough - at least several samples per
    period of the highest frequency of interest. A grid that is already
    uniform (see :func:`is_uniform`) is returned unchanged.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Strictly increasing sample times [s].
    x : array_like, shape (nt, ...)
        Samples (any unit).
    fs_hz : float, optional
        Sample rate of the new grid [Hz]; default 1 / median step.

    Returns
    -------
    t_uniform : numpy.ndarray, shape (nu,)
        Uniform times from t[0] [s].
    x_uniform : numpy.ndarray, shape (nu, ...)
        Interpolated samples.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.size < 2 or x.shape[0] != t.size:
        raise InputError(f"t must be 1-D with >= 2 samples matching x along "
                         f"axis 0; got t {t.shape}, x {x.shape}", where="t")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise InputError("t must be strictly increasing", where="t")
    if fs_hz is None and is_uniform(t):
        return t, x
    step = np.median(dt) if fs_hz is None else 1.0 / fs_hz
    n = int(np.floor((t[-1] - t[0]) / step * (1 + 1e-12))) + 1
    tu = t[0] + step * np.arange(n)
    flat = x.reshape(t.size, -1)
    xu = np.column_stack([np.interp(tu, t, flat[:, j])
                          for j in range(flat.shape[1])])
    return tu, xu.reshape((n,) + x.shape[1:])


# ------------------------------------------------------------- PSDs
def spectrogram_psd(x, fs_hz: float, window: str = "hann",
                    window_s: float = 1.0, overlap: float = 0.5,
                    axis: int = 0):
    """One-sided short-time PSD with density scaling.

    Parameters
    ----------
    x : array_like
        Uniformly sampled signal, e.g. g-load [g].
    fs_hz : float
        Sample rate [Hz].
    window : str, optional
        Window name understood by ``scipy.signal.get_window`` ("hann",
        "hamming", "blackman", "boxcar", ...).
    window_s : float, optional
        Segment (window) length [s]; the frequency resolution is 1/window_s.
    overlap : float, optional
        Overlap fraction of consecutive segments, in [0, 1).
    axis : int, optional
        Time axis of ``x``.

    Returns
    -------
    frequencies : numpy.ndarray, shape (nf,)
        [Hz], 0 .. fs/2.
    times : numpy.ndarray, shape (nt,)
        Segment centres, measured from the first sample [s].
    psd : numpy.ndarray
        Shape of ``x`` with the time axis replaced by (nf, nt) as the last
        two axes; [unit(x)^2/Hz], e.g. [g^2/Hz]. Each segment's mean is
        removed before the FFT.
    """
    x = np.asarray(x, dtype=float)
    nperseg = int(round(window_s * fs_hz))
    if nperseg < 4:
        raise InputError(f"window of {window_s!r} s at {fs_hz:g} Hz has "
                         f"{nperseg} samples; need >= 4", where="window_s")
    if not 0.0 <= overlap < 1.0:
        raise InputError(f"overlap must be a fraction in [0, 1), got "
                         f"{overlap!r}", where="overlap")
    if x.shape[axis] < nperseg:
        raise InputError(f"signal has {x.shape[axis]} samples, fewer than one "
                         f"window of {nperseg}", where="window_s")
    noverlap = min(int(round(overlap * nperseg)), nperseg - 1)
    try:
        win = signal.get_window(window, nperseg)
    except ValueError as exc:
        raise InputError(f"unknown window {window!r}: {exc}",
                         where="window") from exc
    f, tt, p = signal.spectrogram(x, fs=fs_hz, window=win, nperseg=nperseg,
                                  noverlap=noverlap, detrend="constant",
                                  return_onesided=True, scaling="density",
                                  mode="psd", axis=axis)
    return f, tt, p


def overlap_correlation(window, nperseg: int, noverlap: int) -> np.ndarray:
    """rho_j = sum_n w_n w_{n+jD} / sum_n w_n^2 for j = 1, 2, ... while the
    shifted windows still overlap (D = nperseg - noverlap) [-]."""
    w = signal.get_window(window, nperseg) if isinstance(window, str) else np.asarray(window)
    step = nperseg - noverlap
    e = np.dot(w, w)
    return np.array([np.dot(w[:nperseg - j * step], w[j * step:]) / e
                     for j in range(1, (nperseg - 1) // step + 1)])


def welch_dof(window, nperseg: int, noverlap: int, n_segments: int) -> float:
    """Equivalent degrees of freedom of a Welch PSD estimate (Welch 1967,
    sec. 6.17 of Percival and Walden 1993), for the bins between DC and
    Nyquist.

    nu = 2 K / (1 + 2 sum_{j=1}^{K-1} (1 - j/K) rho_j^2), rho_j from
    :func:`overlap_correlation`; Hann at 50 %: about 1.89 K.
    """
    k = int(n_segments)
    rho = overlap_correlation(window, nperseg, noverlap)[:max(k - 1, 0)]
    j = np.arange(1, rho.size + 1)
    return float(2 * k / (1.0 + 2.0 * np.sum((1.0 - j / k) * rho**2)))


def chi2_bounds(psd, dof, confidence: float = 0.9):
    """Two-sided chi-square confidence bounds of a PSD estimate (Bendat and
    Piersol 2010, ch. 8).

    Parameters
    ----------
    psd : array_like
        Estimates S_hat [unit^2/Hz].
    dof : float or array_like
        Equivalent degrees of freedom, broadcast against ``psd``.
    confidence : float
        1 - alpha, in (0, 1).

    Returns
    -------
    lower, upper : numpy.ndarray
        nu S_hat / chi2_{nu; 1-alpha/2} and nu S_hat / chi2_{nu; alpha/2}.
    """
    if not 0.0 < confidence < 1.0:
        raise InputError(f"confidence = {confidence!r}; allowed (0, 1)",
                         where="confidence")
    alpha = 1.0 - confidence
    psd = np.asarray(psd, dtype=float)
    dof = np.asarray(dof, dtype=float)
    lower = dof * psd / stats.chi2.ppf(1.0 - alpha / 2, dof)
    upper = dof * psd / stats.chi2.ppf(alpha / 2, dof)
    return lower, upper


def welch_psd(x, fs_hz: float, window: str = "hann", window_s: float = 1.0,
              overlap: float = 0.5, axis: int = 0):
    """One-sided Welch PSD (density scaling, segment mean removed).

    Returns
    -------
    frequencies : numpy.ndarray, shape (nf,)
        [Hz].
    psd : numpy.ndarray
        ``x``'s shape with the time axis replaced by frequency as the last
        axis [unit^2/Hz].
    dof : numpy.ndarray, shape (nf,)
        Equivalent degrees of freedom per bin (:func:`welch_dof`; half at DC
        and Nyquist).
    n_segments : int
    """
    x = np.asarray(x, dtype=float)
    nperseg = int(round(window_s * fs_hz))
    noverlap = min(int(round(overlap * nperseg)), nperseg - 1)
    f, p = signal.welch(x, fs=fs_hz, window=window, nperseg=nperseg,
                        noverlap=noverlap, detrend="constant", return_onesided=True,
                        scaling="density", axis=axis, average="mean")
    if axis not in (-1, x.ndim - 1):
        p = np.moveaxis(p, axis, -1)
    n_seg = (x.shape[axis] - noverlap) // (nperseg - noverlap)
    nu = welch_dof(window, nperseg, noverlap, n_seg)
    dof = np.full(f.size, nu)
    dof[0] = nu / 2
    if nperseg % 2 == 0:
        dof[-1] = nu / 2
    return f, p, dof, n_seg


# ------------------------------------------------------------ bands
EDGE_TOL = 1e-6
"""Band edges are compared with the bins after moving them down by this
fraction of the bin spacing: a bin meant to sit on an edge lies a few ulp
either side of it when fs comes from 1/median(dt) (4.9999999999 Hz for
5 Hz), and must still fall into the band above."""


def band_mask(frequencies, lo: float, hi: float) -> np.ndarray:
    """Bins of the half-open band [lo, hi) [Hz] on a uniform grid (a bin
    within :data:`EDGE_TOL` bin spacings of an edge counts as on it)."""
    f = np.asarray(frequencies, dtype=float)
    tol = EDGE_TOL * (f[1] - f[0]) if f.size > 1 else 0.0
    return (f >= lo - tol) & (f < hi - tol)


def record_frequencies(n: int, fs_hz: float) -> np.ndarray:
    """Frequencies of the record's band split [Hz]: f_k = k fs / (2 n),
    k = 0 .. n-1, the basis of the orthonormal DCT-II of ``n`` samples; the
    spacing is 1 / (2 T) with T = n / fs the record length [s]."""
    return np.arange(int(n)) * (fs_hz / (2.0 * int(n)))


def band_mean_square(x, fs_hz: float, bands, axis: int = 0) -> np.ndarray:
    """Mean square of a uniformly sampled record's content in half-open
    bands [lo, hi) [u^2]: the definition of :func:`band_rms`, squared, on a
    record that is already uniform.

    ``sum(c_k^2 for f_k in [lo, hi)) / n``, c the orthonormal DCT-II of the
    n samples along ``axis``, f_k from :func:`record_frequencies`, the bins
    chosen by :func:`band_mask`.

    Parameters
    ----------
    x : array_like
        Uniformly sampled record [u].
    fs_hz : float
        Sample rate [Hz].
    bands : sequence of (lo, hi)
        Band edges [Hz].
    axis : int, optional
        Time axis of ``x``.

    Returns
    -------
    numpy.ndarray, shape (n_bands,) + x's shape without ``axis``
        [u^2]; NaN for a band that holds no bin (above fs/2, or narrower
        than the bin spacing 1 / (2 T) between two bins).
    """
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    n = x.shape[0]
    c2 = sfft.dct(x, type=2, norm="ortho", axis=0) ** 2
    f = record_frequencies(n, fs_hz)
    out = np.empty((len(bands),) + x.shape[1:])
    for i, (lo, hi) in enumerate(bands):
        m = band_mask(f, lo, hi)
        out[i] = np.sum(c2[m], axis=0) / n if m.any() else np.nan
    return out


def band_rms(t, x, bands) -> np.ndarray:
    """Band RMS of a record: the one definition of the package.

    The RMS of the record's content in each half-open band [lo, hi) [Hz]:
    the record is resampled to a uniform grid (:func:`resample_uniform`,
    step the median step of ``t``), split into bands by the orthonormal
    DCT-II of the whole record, and the band RMS is the RMS over the whole
    record of the band's part (:func:`dct_band_signals`), computed from the
    coefficients as sqrt(:func:`band_mean_square`). Equivalently: the sum of
    the one-sided periodogram bins in [lo, hi) of the record followed by its
    mirror image (2 n samples, bins k fs / (2 n)): the DCT-II is, up to a
    phase factor per bin, the DFT of that even extension.

    Choices and why:

    - Exact by Parseval: the DCT is orthonormal, so bands that tile
      [0, fs/2] add up in mean square to ``mean(x**2)`` of the record, and
      the band signal's mean square over the samples of track elements,
      weighted by their sample counts, adds up to this value (the per-element
      band RMS of :mod:`coaster_exudyn.analysis.vibration` splits the same
      band signal).
    - No window: every sample counts alike (a window weights the record's
      ends less, so its band RMS is not the RMS of the record, and the
      element split above would no longer add up). The price is the
      rectangular window's leakage: a sinusoid d bins (d = 2 T delta,
      delta [Hz] from the edge) inside a band leaks about 2 / (pi^2 d) of
      its power across that edge at the worst phase, less at others
      (T = 23.6 s, delta = 1 Hz: 0.4 %; the tests bound it by 1.5 times
      that). A cosine exactly on a bin f_k with the basis' phase,
      cos(2 pi f_k (t - t_0 + dt/2)), is exact.
    - The even extension (DCT) rather than the periodic one (DFT of the
      record, whose bins lie at k fs / n): the record is a window of a ride,
      its first and last samples are unrelated; the periodic extension
      joins them with a jump whose 1/f tail lands in every band (a drift D
      over a 23.6 s record: 0.06 D of RMS in 0.5-5 Hz), the even extension
      has no jump (the same drift: 1e-3 D).
    - No detrending, mean kept: the DC bin (0 Hz) belongs to a band with
      lo = 0 only, so bands above 0 Hz do not see the mean, and all bands
      together give the mean square of the record as it is.
    - Half-open bands with :func:`band_mask`: a bin on a common edge belongs
      to the upper band only.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Strictly increasing sample times [s]; a non-uniform grid is linearly
        resampled (a uniform one is used as it is).
    x : array_like, shape (nt, ...)
        The record [u], time along axis 0.
    bands : sequence of (lo, hi)
        Band edges [Hz], 0 <= lo < hi.

    Returns
    -------
    numpy.ndarray, shape (n_bands,) + x.shape[1:]
        [u]; NaN for a band that holds no bin of the record (see
        :func:`band_mean_square`).
    """
    tu, xu = resample_uniform(t, x)
    fs = 1.0 / float(np.median(np.diff(tu)))
    return np.sqrt(band_mean_square(xu, fs, bands, axis=0))


def dct_band_signals(x, fs_hz: float, bands, axis: int = 0) -> np.ndarray:
    """Split a uniformly sampled signal into half-open bands [lo, hi) [Hz]
    by its orthonormal DCT-II (bins :func:`record_frequencies`): the band
    signals whose RMS over the whole record is :func:`band_rms`.

    Parameters
    ----------
    x : array_like
        Uniformly sampled signal [u].
    fs_hz : float
        Sample rate [Hz].
    bands : sequence of (lo, hi)
        Band edges [Hz].
    axis : int, optional
        Time axis of ``x``.

    Returns
    -------
    numpy.ndarray, shape (n_bands,) + x.shape
        Band signals [u]; for bands that tile [0, fs/2] they add up to
        ``x`` and their squares sum to x's energy (orthogonality).
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[axis]
    c = sfft.dct(x, type=2, norm="ortho", axis=axis)
    f = record_frequencies(n, fs_hz)
    shape = [1] * x.ndim
    shape[axis] = n
    out = np.empty((len(bands),) + x.shape)
    for i, (lo, hi) in enumerate(bands):
        m = band_mask(f, lo, hi).reshape(shape)
        out[i] = sfft.idct(c * m, type=2, norm="ortho", axis=axis)
    return out

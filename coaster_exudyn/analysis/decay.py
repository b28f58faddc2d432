"""Decay of a free response: envelope rate, dominant frequency, damping ratio.

After a short impulse, the difference between a perturbed and an
unperturbed run is (to first order) the free response of the system about
its ride, a sum of damped modes

    x(t) = sum_k A_k exp(sigma_k t) cos(omega_k t + phi_k),

and the quantity of interest is the mode that dominates it: its envelope
rate sigma [1/s] (positive = the response grows), its damped frequency
f = omega / (2 pi) [Hz] and its equivalent damping ratio

    zeta = -sigma / sqrt(sigma^2 + omega^2)

(the ratio of a linear oscillator with poles sigma +- i omega; zeta < 0 when
the response grows, zeta = -1 or +1 for a real pole).

Method: matrix pencil
---------------------
:func:`fit_decay` uses the matrix-pencil method of Hua and Sarkar (1990):
the samples x_n = x(t_0 + n dt) of a sum of M damped exponentials satisfy
x_n = sum_k b_k z_k^n with poles z_k = exp(s_k dt); the poles are the
eigenvalues of the pencil formed by the two shifted sub-matrices of the
signal's right singular vectors (the SVD of the Hankel matrix of the
samples, truncated to the M significant singular values, which filters the
noise). The amplitudes b_k follow from one linear least-squares solve; the
dominant mode is the pole pair with the largest signal energy
sum_n |b_k z_k^n|^2 in the window.

Why a pencil and not the log of an envelope: the perturbed response of a
train holds several modes at once (car bounce and pitch, 10-20 Hz; contact
modes, 60-90 1/s; the slow drift modes of the frozen configuration). The
Hilbert envelope of such a signal beats at the difference frequencies, and a
line through log |H x| mixes the rates of all modes; a peak envelope needs a
single clean oscillation. The pencil separates the modes and gives each its
own rate, and on a single damped sine it is exact to rounding (tested). The
Hilbert-envelope regression is kept as :func:`fit_decay_envelope`, a second
method to cross-check the pencil on one-mode signals.

A window must hold at least one period of the slowest oscillation sought
(``window >= 1 / f_min``): a shorter window cannot tell a slow oscillation
from a drift, and the fit of its rate is arbitrary.

References
----------
Y. Hua and T. K. Sarkar, "Matrix pencil method for estimating parameters of
exponentially damped/undamped sinusoids in noise", IEEE Transactions on
Acoustics, Speech and Signal Processing 38(5), 814-824, 1990.

T. K. Sarkar and O. Pereira, "Using the matrix pencil method to estimate the
parameters of a sum of complex exponentials", IEEE Antennas and Propagation
Magazine 37(1), 48-55, 1995.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class DecayFit:
    """The dominant mode of a free response.

    Attributes
    ----------
    sigma : float
        Envelope rate [1/s]; positive = the response grows.
    frequency : float
        Damped frequency of the mode [Hz] (0 for a real pole).
    zeta : float
        Equivalent damping ratio -sigma / sqrt(sigma^2 + omega^2) [-].
    amplitude : float
        Amplitude of the mode at the start of the window (units of x).
    energy_fraction : float
        Share of the window's signal energy sum x^2 carried by the mode [-].
    rms : float
        RMS of x in the window (units of x); 0 means nothing to fit.
    t_from, window : float
        Start [s] and length [s] of the fitted window.
    method : str
        ``"pencil"`` or ``"envelope"``.
    """

    sigma: float
    frequency: float
    zeta: float
    amplitude: float
    energy_fraction: float
    rms: float
    t_from: float
    window: float
    method: str

    @property
    def growing(self) -> bool:
        """True when the dominant mode grows (sigma > 0)."""
        return bool(self.sigma > 0.0)


def damping_ratio(sigma, omega):
    """Equivalent damping ratio of the pole pair sigma +- i omega.

    Parameters
    ----------
    sigma : float or array
        Real part of the pole [1/s].
    omega : float or array
        Damped angular frequency [rad/s].

    Returns
    -------
    float or array
        zeta = -sigma / sqrt(sigma^2 + omega^2) [-]; nan for sigma = omega = 0.
    """
    sigma = np.asarray(sigma, float)
    mag = np.hypot(sigma, np.asarray(omega, float))
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(mag > 0, -sigma / np.where(mag > 0, mag, 1.0), np.nan)
    return float(z) if z.ndim == 0 else z


def _window(t, x, t_from, window, f_min, where, f_max=math.inf):
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t.ndim != 1 or x.shape != t.shape or len(t) < 8:
        raise InputError(f"t and x must be 1-D arrays of the same length >= 8, got shapes "
                         f"{t.shape} and {x.shape}", where=f"{where}.x")
    dt = np.diff(t)
    if not np.all(dt > 0) or not np.allclose(dt, dt[0], rtol=1e-6, atol=1e-12):
        raise InputError("t must be uniformly sampled and increasing", where=f"{where}.t")
    if not (math.isfinite(f_min) and f_min > 0):
        raise InputError(f"must be a finite number > 0 [Hz], got {f_min!r}", where=f"{where}.f_min")
    if not f_max > f_min:
        raise InputError(f"must be > f_min = {f_min} Hz, got {f_max!r}", where=f"{where}.f_max")
    t_from = float(t[0]) if t_from is None else float(t_from)
    span = float(t[-1]) - t_from
    window = span if window is None else float(window)
    if not (t[0] <= t_from < t[-1]):
        raise InputError(f"t_from = {t_from} s outside the signal [{t[0]:.6g}, {t[-1]:.6g}] s",
                         where=f"{where}.t_from")
    if not (1.0 / f_min <= window <= span + 0.5 * dt[0]):
        raise InputError(f"window = {window:.6g} s; allowed [{1.0 / f_min:.6g}, {span:.6g}] s: "
                         f"at least one period of the slowest oscillation sought (1 / f_min, "
                         f"f_min = {f_min:g} Hz) and within the signal after t_from",
                         where=f"{where}.window")
    sel = (t >= t_from - 1e-12) & (t <= t_from + window + 1e-9 * max(1.0, window))
    if not np.all(np.isfinite(x[sel])):
        raise InputError("x has non-finite values in the window", where=f"{where}.x")
    return t[sel], x[sel], float(dt[0]), t_from, window


def _no_signal(t_from, window, method):
    return DecayFit(math.nan, math.nan, math.nan, 0.0, 0.0, 0.0, t_from, window, method)


def fit_decay(t, x, *, t_from=None, window=None, f_min=1.0, f_max=math.inf, max_order=24,
              rel_tol=1e-3, max_samples=600, where="decay") -> DecayFit:
    """Dominant mode of a free response by the matrix-pencil method.

    Parameters
    ----------
    t : (n,) array
        Uniform sample times [s].
    x : (n,) array
        Free response (perturbed minus unperturbed run), any unit.
    t_from : float, optional
        Start of the fitted window [s], after the end of the pulse;
        default ``t[0]``.
    window : float, optional
        Length of the fitted window [s]; default to the end of the signal.
        Allowed ``[1 / f_min, t[-1] - t_from]``.
    f_min : float
        Lowest frequency of interest [Hz]; sets the shortest window.
    f_max : float
        Highest frequency of interest [Hz]. The dominant mode is chosen
        among the poles with f_min <= f <= f_max only: a response of a
        train holds several modes of similar energy, and without a band
        the choice jumps between them from one run to the next (measured
        on the demo track: lateral fits alternating between ~10 Hz car
        modes and ~28 Hz modes, with the odd real pole or one near the
        Nyquist frequency); the band makes the map follow one family.
        Default: no upper limit.
    max_order : int
        Most modes (poles) kept from the SVD; a real oscillation takes two.
    rel_tol : float
        Singular values below ``rel_tol`` times the largest are noise [-].
    max_samples : int
        The window is decimated by an integer factor to at most this many
        samples (the SVD costs O(n^3)); anti-aliasing is the caller's
        business (simulated responses are smooth at the output step).
    where : str
        Key prefix for error messages.

    Returns
    -------
    DecayFit
        nan rate and frequency when x is identically zero in the window or
        no pole lies in the band.

    Raises
    ------
    InputError
        Bad arrays, or a window outside ``[1 / f_min, t[-1] - t_from]``.
    """
    tw, xw, dt, t_from, window = _window(t, x, t_from, window, f_min, where, f_max)
    rms = float(np.sqrt(np.mean(xw ** 2)))
    if rms == 0.0:
        return _no_signal(t_from, window, "pencil")
    step = max(1, int(math.ceil(len(xw) / max_samples)))
    y = xw[::step] / rms
    h = dt * step
    n = len(y)
    L = n // 3
    hank = np.lib.stride_tricks.sliding_window_view(y, L + 1)       # (n - L, L + 1)
    _, sv, vh = np.linalg.svd(hank, full_matrices=False)
    m = int(min(max_order, np.count_nonzero(sv > rel_tol * sv[0]), L))
    m = max(m, 1)
    v = vh[:m].conj().T                                               # (L + 1, m)
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    z = z[np.abs(z) > 0]
    s = np.log(z.astype(complex)) / h
    vander = z[None, :] ** np.arange(n)[:, None]
    b = np.linalg.lstsq(vander, y.astype(complex), rcond=None)[0]
    energy = np.sum(np.abs(vander * b[None, :]) ** 2, axis=0)
    # a real oscillation is a conjugate pair: take the pair's members together
    # (the one with omega >= 0 represents it, its energy counted twice)
    f = np.abs(s.imag) / (2 * math.pi)
    keep = (s.imag >= -1e-9 / h) & (f >= f_min * (1 - 1e-9)) & (f <= f_max)
    pair_energy = np.where(np.abs(s.imag) > 1e-9 / h, 2.0 * energy, energy)
    idx = np.flatnonzero(keep)
    if not len(idx):
        return DecayFit(math.nan, math.nan, math.nan, 0.0, 0.0, rms, t_from, window, "pencil")
    k = int(idx[np.argmax(pair_energy[idx])])
    sigma, omega = float(s[k].real), float(abs(s[k].imag))
    amp = float(abs(b[k]) * (2.0 if omega > 1e-9 / h else 1.0) * rms)
    frac = float(min(1.0, pair_energy[k] / max(np.sum(y ** 2), 1e-300)))
    return DecayFit(sigma, omega / (2 * math.pi), damping_ratio(sigma, omega), amp, frac, rms,
                    t_from, window, "pencil")


def fit_decay_envelope(t, x, *, t_from=None, window=None, f_min=1.0, trim=0.15,
                       where="decay") -> DecayFit:
    """One-mode decay from the log of the Hilbert envelope (cross-check).

    A straight line through log |H x(t)| over the window (``trim`` of the
    window cut at each end, where the discrete Hilbert transform's edge
    error sits) gives sigma; the mean slope of the unwrapped analytic phase
    gives omega. Valid for a single damped oscillation only (see the module
    docstring); parameters as in :func:`fit_decay`.
    """
    from scipy.signal import hilbert

    tw, xw, dt, t_from, window = _window(t, x, t_from, window, f_min, where)
    rms = float(np.sqrt(np.mean(xw ** 2)))
    if rms == 0.0:
        return _no_signal(t_from, window, "envelope")
    analytic = hilbert(xw)
    n = len(xw)
    cut = int(trim * n)
    sl = slice(cut, n - cut)
    tt = tw[sl] - t_from
    sigma, log_a0 = np.polyfit(tt, np.log(np.abs(analytic[sl])), 1)
    omega = abs(np.polyfit(tt, np.unwrap(np.angle(analytic[sl])), 1)[0])
    return DecayFit(float(sigma), float(omega / (2 * math.pi)), damping_ratio(sigma, omega),
                    float(np.exp(log_a0)), 1.0, rms, t_from, window, "envelope")

"""Butterworth filters for g-load time series: zero-phase, and single-pass.

The paper (sec. 3) high-pass filters the chassis g-loads "to eliminate the
low-frequency components corresponding to the ideal movement along a curve"
before the PSD; the acceleration-envelope check low-pass filters them at
5 Hz. Both are Butterworth filters run forward and backward
(``scipy.signal.sosfiltfilt``), so they add no phase shift, the magnitude
response is that of the designed filter *squared* (-6 dB at the cutoff instead
of -3 dB) and the effective order is doubled.

The acceleration assessment of ASTM F2291 / EN 13814 as practised runs the
4-pole, 5 Hz low pass once, forward in time (:func:`butterworth_lowpass_causal`,
-3 dB at the cutoff, the phase lag of a causal filter, like a recorder's
anti-alias filter); :func:`assessment_lowpass` selects it or, as a stated
option, the zero-phase filter.

References
----------
.. [1] S. Butterworth, "On the theory of filter amplifiers", Wireless
   Engineer 7, 1930, pp. 536-541.
.. [2] F. Gustafsson, "Determining the initial states in forward-backward
   filtering", IEEE Trans. Signal Processing 44(4), 1996, pp. 988-992
   (the padding/initial-state scheme of ``sosfiltfilt``).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

from ..errors import InputError


def _design(order: int, cutoff_hz: float, fs_hz: float, btype: str):
    if not (isinstance(order, (int, np.integer)) and order >= 1):
        raise InputError(f"filter order must be an integer >= 1, got {order!r}",
                         where="order")
    if not (np.isfinite(fs_hz) and fs_hz > 0.0):
        raise InputError(f"sample rate must be > 0 Hz, got {fs_hz!r}",
                         where="fs_hz")
    nyquist = 0.5 * fs_hz
    if not (np.isfinite(cutoff_hz) and 0.0 < cutoff_hz < nyquist):
        raise InputError(
            f"cutoff must lie in (0, {nyquist:g}) Hz (below the Nyquist "
            f"frequency of the {fs_hz:g} Hz sample rate), got {cutoff_hz!r} Hz",
            where="cutoff")
    return signal.butter(int(order), cutoff_hz, btype=btype, fs=fs_hz,
                         output="sos")


def _apply(sos, x, axis: int):
    x = np.asarray(x, dtype=float)
    # sosfiltfilt pads 3 * (2 * n_sections + 1) samples at each end (its
    # default padlen); a shorter record cannot be filtered that way.
    padlen = 3 * (2 * len(sos) + 1)
    n = x.shape[axis] if x.ndim else 0
    if n <= padlen:
        raise InputError(
            f"need more than {padlen} samples along axis {axis} for this "
            f"filter order, got {n}", where="x")
    return signal.sosfiltfilt(sos, x, axis=axis, padlen=padlen)


def butterworth_highpass(x, cutoff_hz: float, fs_hz: float, order: int = 4,
                         axis: int = 0) -> np.ndarray:
    """Zero-phase Butterworth high pass.

    Parameters
    ----------
    x : array_like
        Signal sampled uniformly at ``fs_hz`` (any unit, e.g. [g]).
    cutoff_hz : float
        Cutoff frequency of the designed filter [Hz]; the forward-backward
        response is -6 dB there. Must be in (0, fs_hz/2).
    fs_hz : float
        Sample rate [Hz].
    order : int, optional
        Order of the designed filter (the magnitude roll-off is 2*order*20
        dB/decade after forward-backward filtering).
    axis : int, optional
        Time axis of ``x``.

    Returns
    -------
    numpy.ndarray
        Filtered signal, same shape and unit as ``x``.

    Raises
    ------
    InputError
        Cutoff not below Nyquist, bad order, or too few samples.
    """
    return _apply(_design(order, cutoff_hz, fs_hz, "highpass"), x, axis)


def butterworth_lowpass(x, cutoff_hz: float, fs_hz: float, order: int = 4,
                        axis: int = 0) -> np.ndarray:
    """Zero-phase Butterworth low pass.

    Parameters
    ----------
    x : array_like
        Signal sampled uniformly at ``fs_hz`` (any unit, e.g. [g]).
    cutoff_hz : float
        Cutoff frequency of the designed filter [Hz]; the forward-backward
        response is -6 dB there. Must be in (0, fs_hz/2).
    fs_hz : float
        Sample rate [Hz].
    order : int, optional
        Order (number of poles) of the designed filter.
    axis : int, optional
        Time axis of ``x``.

    Returns
    -------
    numpy.ndarray
        Filtered signal, same shape and unit as ``x``.

    Raises
    ------
    InputError
        Cutoff not below Nyquist, bad order, or too few samples.
    """
    return _apply(_design(order, cutoff_hz, fs_hz, "lowpass"), x, axis)


def zero_phase_gain(f_hz, cutoff_hz: float, fs_hz: float, order: int = 4,
                    btype: str = "highpass") -> np.ndarray:
    """Magnitude response of the forward-backward filter at ``f_hz``.

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz].
    cutoff_hz, fs_hz, order : see :func:`butterworth_highpass`.
    btype : {"highpass", "lowpass"}

    Returns
    -------
    numpy.ndarray
        |H(f)|^2 of the designed digital filter [-].
    """
    sos = _design(order, cutoff_hz, fs_hz, btype)
    _, h = signal.sosfreqz(sos, worN=np.atleast_1d(np.asarray(f_hz, float)),
                           fs=fs_hz)
    return np.abs(h) ** 2


def butterworth_lowpass_causal(x, cutoff_hz: float, fs_hz: float, order: int = 4,
                               axis: int = 0) -> np.ndarray:
    """Single-pass (causal) Butterworth low pass, started at steady state.

    The filter state starts as if the first sample had been held forever
    (``scipy.signal.sosfilt_zi`` times ``x[0]``), so a trace starting at
    1 g does not ring from an implied jump up from 0.

    Parameters
    ----------
    x : array_like
        Signal sampled uniformly at ``fs_hz`` (any unit, e.g. [g]).
    cutoff_hz : float
        -3 dB frequency [Hz], in (0, fs_hz/2).
    fs_hz : float
        Sample rate [Hz].
    order : int, optional
        Number of poles.
    axis : int, optional
        Time axis of ``x``.

    Returns
    -------
    numpy.ndarray
        Filtered signal, same shape and unit as ``x`` (delayed: the group
        delay of a 4-pole filter at low frequency is 2.6 / (2 pi f_c) s,
        about 83 ms at 5 Hz).
    """
    sos = _design(order, cutoff_hz, fs_hz, "lowpass")
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    if x.shape[0] < 1:
        raise InputError("need at least one sample", where="x")
    zi = signal.sosfilt_zi(sos)                          # (n_sections, 2)
    zi = zi.reshape(zi.shape + (1,) * (x.ndim - 1)) * x[0][None, None]
    y, _ = signal.sosfilt(sos, x, axis=0, zi=zi)
    return np.moveaxis(y, 0, axis)


def assessment_lowpass(x, cutoff_hz: float, fs_hz: float, order: int = 4, axis: int = 0,
                       zero_phase: bool = False) -> np.ndarray:
    """The assessment's low pass: single pass (default) or zero phase.

    Parameters
    ----------
    x, cutoff_hz, fs_hz, order, axis : see :func:`butterworth_lowpass_causal`.
    zero_phase : bool, optional
        Run the filter forward and backward (:func:`butterworth_lowpass`:
        no delay, -6 dB at the cutoff, twice the roll-off) instead of the
        practised single pass.
    """
    if zero_phase:
        return butterworth_lowpass(x, cutoff_hz, fs_hz, order=order, axis=axis)
    return butterworth_lowpass_causal(x, cutoff_hz, fs_hz, order=order, axis=axis)

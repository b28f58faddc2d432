"""ISO 2631-1 frequency weightings Wk, Wd; weighted r.m.s. and VDV.

The weighting is the product of four analogue transfer functions in
s = j 2 pi f (ISO 2631-1:1997, "Mechanical vibration and shock - Evaluation
of human exposure to whole-body vibration", Annex A, Table A.2):

- band-limiting high pass  Hh = 1 / (1 + sqrt2 w1/s + (w1/s)^2),
- band-limiting low pass   Hl = 1 / (1 + sqrt2 s/w2 + (s/w2)^2),
- a-v transition           Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2),
- upward step              Hs = (w5/w6)^2 (1 + s/(Q5 w5) + s^2/w5^2)
                                        / (1 + s/(Q6 w6) + s^2/w6^2),

with w_i = 2 pi f_i. Wk (vertical z, seated): f1 0.4, f2 100, f3 = f4 12.5
Hz, Q4 0.63, f5 2.37, f6 3.35 Hz, Q5 = Q6 0.91. Wd (horizontal x, y): f1 0.4,
f2 100, f3 = f4 2.0 Hz, Q4 0.63, no upward step (Hs = 1).

Time-domain weighting (:func:`iso2631_filter`) is done in the frequency
domain: the record (mean removed, zero-padded to at least twice its length)
is transformed with the real FFT, multiplied by the complex analogue response
H(j 2 pi f_k) at the FFT bins, and transformed back. This reproduces the
analogue magnitude *and* phase exactly at every bin up to the Nyquist
frequency (no bilinear-transform warping), i.e. it is the analogue filter
started at rest, except that (a) the impulse response is time-aliased beyond
the padded length (its slowest pole, the 0.4 Hz high pass, decays with a
time constant of 1/(0.707 * 2 pi * 0.4) = 0.56 s, so with >= 1 record length
of zero padding the aliasing is negligible for records longer than a few
seconds) and (b) content above Nyquist is absent, as in any sampled filter.
Sample at >= 250 Hz to keep the 100 Hz band limit meaningful, or accept that
the weighting is cut at fs/2.

Seat axis multiplying factors (ISO 2631-1:1997, 8.2.3 for health / comfort
of a seated person): kx = ky = 1.4, kz = 1.

References
----------
.. [1] ISO 2631-1:1997, "Mechanical vibration and shock - Evaluation of
   human exposure to whole-body vibration - Part 1: General requirements",
   Annex A (weighting definitions), Table 3 (tabulated values), 6.3 (VDV).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import G0
from ..errors import InputError


@dataclass(frozen=True)
class IsoWeighting:
    """Parameters of an ISO 2631-1 frequency weighting [Hz and -].

    Attributes
    ----------
    name : str
        "Wk" or "Wd".
    f1, f2 : float
        Band-limiting high- and low-pass corner frequencies [Hz].
    f3, f4 : float
        a-v transition frequencies [Hz].
    q4 : float
        a-v transition quality factor [-].
    f5, f6 : float or None
        Upward-step frequencies [Hz] (None: no upward step).
    q5, q6 : float or None
        Upward-step quality factors [-].
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    f6: float | None = None
    q5: float | None = None
    q6: float | None = None


WK = IsoWeighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 3.35, 0.91, 0.91)
"""Wk: vertical (z) for health, comfort and perception (ISO 2631-1, Table A.2)."""
WD = IsoWeighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63)
"""Wd: horizontal (x, y) (ISO 2631-1, Table A.2)."""

AXIS_WEIGHTINGS = (WD, WD, WK)
"""Weighting per car axis x, y, z."""
AXIS_FACTORS = (1.4, 1.4, 1.0)
"""Seat axis multiplying factors kx, ky, kz [-] (ISO 2631-1, 8.2.3)."""


def _weighting(name) -> IsoWeighting:
    if isinstance(name, IsoWeighting):
        return name
    table = {"wk": WK, "k": WK, "wd": WD, "d": WD}
    try:
        return table[str(name).lower()]
    except KeyError:
        raise InputError(f"weighting must be 'Wk' or 'Wd', got {name!r}",
                         where="weighting") from None


def iso2631_response(f_hz, weighting="Wk") -> np.ndarray:
    """Complex analogue response H(j 2 pi f) of an ISO 2631-1 weighting.

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz], >= 0 (H(0) = 0 because of the high pass).
    weighting : {"Wk", "Wd"} or IsoWeighting

    Returns
    -------
    numpy.ndarray of complex
        H [-], same shape as ``f_hz``.
    """
    w = _weighting(weighting)
    f = np.asarray(f_hz, dtype=float)
    s = 2j * np.pi * f
    w1, w2, w3, w4 = (2 * np.pi * x for x in (w.f1, w.f2, w.f3, w.f4))
    q = 1.0 / np.sqrt(2.0)
    # Hh written as s^2/(s^2 + s w1/q + w1^2) so that s = 0 gives 0, not 0/0
    hh = s**2 / (s**2 + s * w1 / q + w1**2)
    hl = 1.0 / (1.0 + s / (q * w2) + (s / w2) ** 2)
    ht = (1.0 + s / w3) / (1.0 + s / (w.q4 * w4) + (s / w4) ** 2)
    h = hh * hl * ht
    if w.f5 is not None:
        w5, w6 = 2 * np.pi * w.f5, 2 * np.pi * w.f6
        h = h * (w5 / w6) ** 2 * (1.0 + s / (w.q5 * w5) + (s / w5) ** 2) \
            / (1.0 + s / (w.q6 * w6) + (s / w6) ** 2)
    return h


def iso2631_magnitude(f_hz, weighting="Wk") -> np.ndarray:
    """|H(f)| of an ISO 2631-1 weighting [-] (compare Table 3, /1000)."""
    return np.abs(iso2631_response(f_hz, weighting))


def iso2631_filter(a, fs_hz: float, weighting="Wk", axis: int = 0
                   ) -> np.ndarray:
    """Frequency-weight an acceleration record (FFT method, module doc).

    Parameters
    ----------
    a : array_like
        Uniformly sampled acceleration [m/s^2] (any unit; output has it).
    fs_hz : float
        Sample rate [Hz].
    weighting : {"Wk", "Wd"} or IsoWeighting
    axis : int, optional
        Time axis.

    Returns
    -------
    numpy.ndarray
        Weighted acceleration a_w, same shape and unit as ``a``.
    """
    a = np.asarray(a, dtype=float)
    if not fs_hz > 0:
        raise InputError(f"sample rate must be > 0 Hz, got {fs_hz!r}",
                         where="fs_hz")
    n = a.shape[axis]
    if n < 2:
        raise InputError("need at least 2 samples", where="a")
    # the weighting has no DC gain; removing the mean first avoids the step
    # transient that zero padding a 1 g offset would otherwise create
    a0 = a - a.mean(axis=axis, keepdims=True)
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    spec = np.fft.rfft(a0, n=nfft, axis=axis)
    h = iso2631_response(np.fft.rfftfreq(nfft, d=1.0 / fs_hz), weighting)
    shape = [1] * a.ndim
    shape[axis] = h.size
    out = np.fft.irfft(spec * h.reshape(shape), n=nfft, axis=axis)
    return np.take(out, np.arange(n), axis=axis)


def weighted_rms(a_w, axis: int = 0) -> np.ndarray:
    """r.m.s. of a weighted acceleration, sqrt(mean(a_w^2)) [unit(a_w)]."""
    a_w = np.asarray(a_w, dtype=float)
    return np.sqrt(np.mean(a_w**2, axis=axis))


def vibration_dose_value(a_w, fs_hz: float, axis: int = 0) -> np.ndarray:
    """VDV = (integral a_w^4 dt)^(1/4) (ISO 2631-1, eq. 6.3).

    Parameters
    ----------
    a_w : array_like
        Weighted acceleration [m/s^2], uniformly sampled.
    fs_hz : float
        Sample rate [Hz]; the integral is the rectangle sum times 1/fs_hz.

    Returns
    -------
    numpy.ndarray
        VDV [m/s^1.75].
    """
    a_w = np.asarray(a_w, dtype=float)
    return (np.sum(a_w**4, axis=axis) / fs_hz) ** 0.25


@dataclass(frozen=True)
class ComfortResult:
    """ISO 2631-1 weighted values per car and car axis.

    Attributes
    ----------
    rms : numpy.ndarray, shape (n_cars, 3)
        k * weighted r.m.s. acceleration along x, y, z [m/s^2].
    vdv : numpy.ndarray, shape (n_cars, 3)
        k * vibration dose value along x, y, z [m/s^1.75].
    total_rms : numpy.ndarray, shape (n_cars,)
        Vibration total value sqrt(sum of the three squared rms) [m/s^2]
        (ISO 2631-1, 6.5).
    duration_s : float
        Record length [s].
    """

    rms: np.ndarray
    vdv: np.ndarray
    total_rms: np.ndarray
    duration_s: float

    def to_csv(self, path) -> Path:
        """Write one row per car: rms and VDV per axis and the total value."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["car", "rms_x_m_s2", "rms_y_m_s2", "rms_z_m_s2",
                        "vdv_x_m_s175", "vdv_y_m_s175", "vdv_z_m_s175",
                        "total_rms_m_s2"])
            for i in range(self.rms.shape[0]):
                w.writerow([i + 1] + [f"{v:.6g}" for v in self.rms[i]]
                           + [f"{v:.6g}" for v in self.vdv[i]]
                           + [f"{self.total_rms[i]:.6g}"])
        return path


def comfort_values(t, acc_g, axis_factors=AXIS_FACTORS) -> ComfortResult:
    """Weighted r.m.s. and VDV of chassis g-loads, per car and axis.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Sample times [s]; non-uniform grids are linearly resampled
        (:func:`coaster_exudyn.analysis.signals.resample_uniform`).
    acc_g : array_like, shape (nt, n_cars, 3)
        g-loads in car axes x, y, z [g]; converted to [m/s^2] with g0.
        Wd weights x and y, Wk weights z.
    axis_factors : sequence of 3 floats, optional
        kx, ky, kz [-]; default 1.4, 1.4, 1.0.

    Returns
    -------
    ComfortResult
    """
    from .psd import car_axes_array
    from .signals import resample_uniform
    acc_g = car_axes_array(acc_g, "acc_g")
    tu, au = resample_uniform(t, acc_g)
    fs = 1.0 / np.median(np.diff(tu))
    a = au * G0
    k = np.asarray(axis_factors, dtype=float)
    rms = np.empty(acc_g.shape[1:])
    vdv = np.empty(acc_g.shape[1:])
    for j, w in enumerate(AXIS_WEIGHTINGS):
        a_w = k[j] * iso2631_filter(a[:, :, j], fs, w, axis=0)
        rms[:, j] = weighted_rms(a_w)
        vdv[:, j] = vibration_dose_value(a_w, fs)
    return ComfortResult(rms=rms, vdv=vdv,
                         total_rms=np.sqrt(np.sum(rms**2, axis=1)),
                         duration_s=float(tu[-1] - tu[0] + 1.0 / fs))

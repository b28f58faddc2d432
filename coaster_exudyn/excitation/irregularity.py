"""Rail irregularities and local defects (paper, sec. 2.3, scenario c).

Random deviations of a rail from its design axis (vertical and lateral, each
rail) are modelled as a stationary Gaussian process in the arc length s with
a given one-sided PSD S(Omega) in spatial angular frequency Omega = 2 pi /
lambda [rad/m], band-limited to wavelengths [lambda_min, lambda_max] [m].
Synthesis is the spectral representation (sum of cosines) of Shinozuka and
Deodatis,

    z(s) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k s + phi_k),

with phases phi_k uniform in [0, 2 pi) from a seeded numpy Generator, on the
frequency grid Omega_k = k dOmega, dOmega = 2 pi / L_p of a period L_p >=
max(length, 4 lambda_max), evaluated on the uniform s grid by one inverse
real FFT. The variance is sum_k S(Omega_k) dOmega, i.e. the integral of S over
the band; the process is Gaussian as the number of cosines grows (central
limit theorem) and ergodic in its variance (deterministic amplitudes).

Spectra:

- ``"erri"``: S = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2)),
  the form of the German high-speed / ORE-ERRI track spectra (Omega_r, Omega_c
  [rad/m], A [m rad]); :meth:`IrregularitySpectrum.german_high_speed` gives
  the values quoted in the vehicle-track literature for railway track.
- ``"power_law"``: S = A (Omega / 1 rad/m)^(-p), A [m^2/(rad/m)].

Roller coaster tube rails are far smoother and shorter in wavelength content
than railway track; pick A and the band from measured data where possible.

Local defects (dip, bump, step) are smooth deterministic shapes added on top.

References
----------
.. [1] M. Shinozuka, G. Deodatis, "Simulation of stochastic processes by
   spectral representation", Appl. Mech. Rev. 44(4), 1991, 191-204.
.. [2] W. Zhai, "Vehicle-Track Coupled Dynamics: Theory and Applications",
   Springer, 2020, ch. 3 (track irregularity PSDs, German spectrum values).
.. [3] ORE B176, "Bogies with steered or steering wheelsets", Report RP1,
   1989 (the rational PSD form).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import integrate

from ..errors import InputError

_KINDS = ("erri", "power_law")
_GERMAN = {  # (A [m rad]) for Omega_c = 0.8246, Omega_r = 0.0206 rad/m
    ("low", "vertical"): 4.032e-7, ("low", "lateral"): 2.119e-7,
    ("high", "vertical"): 1.080e-6, ("high", "lateral"): 6.125e-7}


@dataclass(frozen=True)
class IrregularitySpectrum:
    """One-sided PSD of a rail deviation in spatial frequency.

    Attributes
    ----------
    kind : {"erri", "power_law"}
    amplitude : float
        A: [m rad] for "erri", [m^2/(rad/m)] at Omega = 1 rad/m for
        "power_law".
    wavelength_min_m, wavelength_max_m : float
        Band [m]; S is zero outside 2 pi / lambda_max <= Omega <= 2 pi /
        lambda_min.
    omega_c : float
        Corner frequency Omega_c [rad/m] ("erri").
    omega_r : float
        Low corner Omega_r [rad/m] ("erri").
    exponent : float
        p [-] ("power_law").
    """

    kind: str
    amplitude: float
    wavelength_min_m: float
    wavelength_max_m: float
    omega_c: float = 0.8246
    omega_r: float = 0.0206
    exponent: float = 2.0

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise InputError(f"kind must be one of {_KINDS}, got "
                             f"{self.kind!r}", where="kind")
        for name in ("amplitude", "wavelength_min_m", "wavelength_max_m",
                     "omega_c", "omega_r"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)
                    and v > 0):
                raise InputError(f"must be a finite number > 0, got {v!r}",
                                 where=name)
        if not self.wavelength_min_m < self.wavelength_max_m:
            raise InputError(
                f"wavelength_min_m ({self.wavelength_min_m}) must be below "
                f"wavelength_max_m ({self.wavelength_max_m})",
                where="wavelength_min_m")
        if not (math.isfinite(self.exponent) and 0 <= self.exponent <= 10):
            raise InputError(f"exponent must be in [0, 10], got "
                             f"{self.exponent!r}", where="exponent")

    @classmethod
    def erri(cls, amplitude, omega_c, omega_r, wavelength_min_m,
             wavelength_max_m) -> "IrregularitySpectrum":
        """Rational (ORE/ERRI, German) form with the given constants."""
        return cls("erri", amplitude, wavelength_min_m, wavelength_max_m,
                   omega_c=omega_c, omega_r=omega_r)

    @classmethod
    def power_law(cls, amplitude, exponent, wavelength_min_m,
                  wavelength_max_m) -> "IrregularitySpectrum":
        """S = A (Omega / 1 rad/m)^(-p)."""
        return cls("power_law", amplitude, wavelength_min_m, wavelength_max_m,
                   exponent=exponent)

    @classmethod
    def german_high_speed(cls, level: str = "low",
                          direction: str = "vertical",
                          wavelength_min_m: float = 1.0,
                          wavelength_max_m: float = 80.0
                          ) -> "IrregularitySpectrum":
        """German high-speed railway track spectrum (values as in [2]).

        Parameters
        ----------
        level : {"low", "high"}
            Low or high irregularity level.
        direction : {"vertical", "lateral"}
            Vertical profile or lateral alignment.
        wavelength_min_m, wavelength_max_m : float
            Band [m].
        """
        try:
            a = _GERMAN[(level, direction)]
        except KeyError:
            raise InputError(f"level must be 'low' or 'high' and direction "
                             f"'vertical' or 'lateral', got {level!r}, "
                             f"{direction!r}", where="level") from None
        return cls.erri(a, 0.8246, 0.0206, wavelength_min_m, wavelength_max_m)

    @property
    def omega_band(self) -> tuple[float, float]:
        """(Omega_min, Omega_max) [rad/m]."""
        return (2 * np.pi / self.wavelength_max_m,
                2 * np.pi / self.wavelength_min_m)

    def psd(self, omega) -> np.ndarray:
        """S(Omega) [m^2/(rad/m)] at Omega [rad/m]; zero outside the band."""
        om = np.asarray(omega, dtype=float)
        lo, hi = self.omega_band
        inside = (om >= lo) & (om <= hi)
        o = np.where(inside, om, 1.0)
        if self.kind == "erri":
            s = self.amplitude * self.omega_c**2 / (
                (o**2 + self.omega_r**2) * (o**2 + self.omega_c**2))
        else:
            s = self.amplitude * o ** (-self.exponent)
        return np.where(inside, s, 0.0)

    def variance(self, n: int = 20001) -> float:
        """Integral of S over the band [m^2] (trapezoid on a log grid)."""
        lo, hi = self.omega_band
        om = np.geomspace(lo, hi, n)
        return float(integrate.trapezoid(self.psd(om), om))


def _rng(seed) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def synthesize_profile(spectrum: IrregularitySpectrum, length_m: float,
                       ds_m: float, seed=None):
    """One realization of a rail deviation on a uniform s grid.

    Parameters
    ----------
    spectrum : IrregularitySpectrum
    length_m : float
        Length of the profile [m].
    ds_m : float
        Grid step [m]; must satisfy lambda_min >= 2 ds (Nyquist).
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        Same seed, same profile.

    Returns
    -------
    s : numpy.ndarray, shape (n,)
        0, ds, ..., <= length [m].
    z : numpy.ndarray, shape (n,)
        Deviation [m].
    """
    if not (length_m > 0 and ds_m > 0 and math.isfinite(length_m)):
        raise InputError(f"length_m and ds_m must be > 0, got {length_m!r}, "
                         f"{ds_m!r}", where="ds_m")
    if spectrum.wavelength_min_m < 2 * ds_m:
        raise InputError(f"wavelength_min_m = {spectrum.wavelength_min_m} m "
                         f"is below 2 ds = {2 * ds_m} m (Nyquist)",
                         where="ds_m")
    n = int(math.floor(length_m / ds_m + 1e-9)) + 1
    period = max(n * ds_m, 4.0 * spectrum.wavelength_max_m)
    nfft = 1 << int(math.ceil(math.log2(period / ds_m)))
    d_omega = 2 * np.pi / (nfft * ds_m)
    omega = d_omega * np.arange(nfft // 2 + 1)
    amp = np.sqrt(2.0 * spectrum.psd(omega) * d_omega)
    amp[-1] = 0.0  # the Nyquist bin has no independent phase
    phase = _rng(seed).uniform(0.0, 2 * np.pi, omega.size)
    # irfft: x_j = (1/N)(C_0 + 2 Re sum C_k e^{i 2 pi k j/N}), so a cosine of
    # amplitude a_k needs C_k = (N/2) a_k e^{i phi_k}
    coeff = 0.5 * nfft * amp * np.exp(1j * phase)
    z = np.fft.irfft(coeff, n=nfft)[:n]
    return ds_m * np.arange(n), z


@dataclass(frozen=True)
class RailDeviations:
    """Deviations of both rails from their design axes on a uniform s grid.

    Attributes
    ----------
    s : numpy.ndarray, shape (n,)
        Arc length [m].
    lateral_left, lateral_right : numpy.ndarray, shape (n,)
        Along the track b axis (towards the left rail) [m].
    vertical_left, vertical_right : numpy.ndarray, shape (n,)
        Along the track n axis (up) [m].
    seed : object
        The seed the realization came from.
    """

    s: np.ndarray
    lateral_left: np.ndarray
    lateral_right: np.ndarray
    vertical_left: np.ndarray
    vertical_right: np.ndarray
    seed: object = None


def rail_deviations(length_m: float, ds_m: float,
                    vertical: IrregularitySpectrum,
                    lateral: IrregularitySpectrum, seed=None,
                    defects_left=(), defects_right=()) -> RailDeviations:
    """Random deviations of both rails, plus optional local defects.

    The four profiles are independent realizations (streams spawned from one
    ``numpy.random.SeedSequence(seed)``); correlation between the rails
    (cross level, gauge) is not modelled. Defects are added to the vertical
    profile of their rail.

    Parameters
    ----------
    length_m, ds_m : float
        Length and grid step [m].
    vertical, lateral : IrregularitySpectrum
        Spectra of the vertical profile and the lateral alignment.
    seed : int or None
        Reproducible from the same integer seed.
    defects_left, defects_right : sequence of LocalDefect
        Vertical local defects of each rail.

    Returns
    -------
    RailDeviations
    """
    streams = np.random.SeedSequence(seed).spawn(4)
    s, vl = synthesize_profile(vertical, length_m, ds_m,
                               np.random.default_rng(streams[0]))
    _, vr = synthesize_profile(vertical, length_m, ds_m,
                               np.random.default_rng(streams[1]))
    _, ll = synthesize_profile(lateral, length_m, ds_m,
                               np.random.default_rng(streams[2]))
    _, lr = synthesize_profile(lateral, length_m, ds_m,
                               np.random.default_rng(streams[3]))
    return RailDeviations(s, ll, lr, vl + defect_profile(s, defects_left),
                          vr + defect_profile(s, defects_right), seed)


_DEFECT_KINDS = ("dip", "bump", "step")


@dataclass(frozen=True)
class LocalDefect:
    """A smooth local rail defect.

    Attributes
    ----------
    kind : {"dip", "bump", "step"}
        dip: cosine dip of depth ``size_m`` (downwards); bump: cosine bump of
        height ``size_m``; step: half-cosine ramp changing the level by
        ``size_m`` (signed).
    position_m : float
        Centre of the dip/bump or of the step's ramp [m].
    length_m : float
        Full length of the dip/bump, or of the ramp [m].
    size_m : float
        Depth/height (> 0 for dip and bump) or signed step height [m].
    """

    kind: str
    position_m: float
    length_m: float
    size_m: float

    def __post_init__(self):
        if self.kind not in _DEFECT_KINDS:
            raise InputError(f"kind must be one of {_DEFECT_KINDS}, got "
                             f"{self.kind!r}", where="kind")
        if not (math.isfinite(self.length_m) and self.length_m > 0):
            raise InputError(f"length_m must be > 0, got {self.length_m!r}",
                             where="length_m")
        if not math.isfinite(self.position_m):
            raise InputError("position_m must be finite", where="position_m")
        ok = (self.size_m > 0 if self.kind != "step" else self.size_m != 0)
        if not (math.isfinite(self.size_m) and ok):
            raise InputError(f"size_m must be {'> 0' if self.kind != 'step' else 'non-zero'} "
                             f"for a {self.kind}, got {self.size_m!r}",
                             where="size_m")

    def shape(self, s) -> np.ndarray:
        """Deviation [m] of this defect at positions s [m]."""
        s = np.asarray(s, dtype=float)
        u = (s - self.position_m) / self.length_m + 0.5  # 0..1 over the shape
        inside = (u >= 0) & (u <= 1)
        if self.kind == "step":
            ramp = 0.5 * (1 - np.cos(np.pi * np.clip(u, 0.0, 1.0)))
            return self.size_m * ramp
        bump = np.where(inside, 0.5 * (1 - np.cos(2 * np.pi * u)), 0.0)
        sign = -1.0 if self.kind == "dip" else 1.0
        return sign * self.size_m * bump


def defect_profile(s, defects) -> np.ndarray:
    """Sum of local defect shapes at positions s [m] -> deviation [m]."""
    s = np.asarray(s, dtype=float)
    out = np.zeros_like(s)
    for d in defects:
        out = out + d.shape(s)
    return out

"""Spectrogram PSD of chassis g-loads: maximum PSD vs time and vs frequency.

This is the analysis of the paper's section 3 (Figs. 4 and 5): the g-loads
of each chassis centre of mass, in car axes, are high-pass filtered to remove
the quasi-static motion along the curves; a short-time PSD (spectrogram) is
formed; its maximum over frequency gives "maximum PSD vs time" (Fig. 4) and
its maximum over time gives "maximum PSD vs frequency" (Fig. 5), for the
lateral (y) and vertical (z) directions of every car.

The PSD is one-sided with density scaling, so for a signal in [g] it is in
[g^2/Hz] and integrating one spectrogram column over frequency gives the
(window-weighted) mean square of that segment (Parseval).

References
----------
.. [1] A. Zamora Agusti, A. Kecskemethy, "Self-excitability of roller
   coaster trains along spatial trajectories", sec. 3, Figs. 4 and 5.
.. [2] P. D. Welch, "The use of fast Fourier transform for the estimation of
   power spectra", IEEE Trans. Audio Electroacoustics 15(2), 1967, 70-73
   (segment, window, |FFT|^2 / (fs sum w^2) density scaling).

Notes
-----
The high pass keeps the rigid ride's curve entries (1-2 Hz): on the demo
track their PSD is about 100 times that of the real-minus-ideal vibration
below 5 Hz. :mod:`coaster_exudyn.analysis.vibration` analyses
a_rel = car_acc - car_acc_ideal instead and keeps this method as
``method="paper_highpass"``. Figures of a :class:`VibrationPSD` are drawn by
:mod:`coaster_exudyn.plotting.vibration_plots` (analysis never imports
plotting). The grid and spectrogram helpers live in
:mod:`coaster_exudyn.analysis.signals`; ``is_uniform``, ``resample_uniform``
and ``spectrogram_psd`` are imported here for the callers that know them
from this module.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import jsonfile
from .filters import butterworth_highpass
from .signals import (UNIFORM_RTOL, is_uniform,  # noqa: F401
                      resample_uniform, spectrogram_psd)
from ..errors import InputError

AXES = ("x", "y", "z")
"""Car axes in the order of the last dimension of the g-load arrays."""

def car_axes_array(acc, name: str = "acc") -> np.ndarray:
    """``acc`` as a float array of shape (nt, n_cars, 3) (car axes x, y, z),
    or an InputError naming the argument."""
    acc = np.asarray(acc, dtype=float)
    if acc.ndim != 3 or acc.shape[2] != 3:
        raise InputError(f"{name} must have shape (nt, n_cars, 3), got {acc.shape}",
                         where=name)
    return acc


def max_psd_vs_time(psd) -> np.ndarray:
    """Maximum over frequency of a spectrogram (..., nf, nt) -> (..., nt)."""
    return np.max(np.asarray(psd), axis=-2)


def max_psd_vs_frequency(psd) -> np.ndarray:
    """Maximum over time of a spectrogram (..., nf, nt) -> (..., nf)."""
    return np.max(np.asarray(psd), axis=-1)


@dataclass(frozen=True)
class VibrationPSD:
    """Spectrogram PSD of the chassis g-loads of every car (paper, sec. 3).

    Attributes
    ----------
    times : numpy.ndarray, shape (nt,)
        Segment centre times [s] (same clock as the input ``t``).
    frequencies : numpy.ndarray, shape (nf,)
        [Hz].
    psd : numpy.ndarray, shape (n_cars, 3, nf, nt)
        PSD of the high-passed g-load along car axes x, y, z [g^2/Hz].
    max_psd_vs_time : numpy.ndarray, shape (n_cars, 3, nt)
        Maximum over frequency [g^2/Hz] (paper, Fig. 4).
    max_psd_vs_frequency : numpy.ndarray, shape (n_cars, 3, nf)
        Maximum over time [g^2/Hz] (paper, Fig. 5).
    t : numpy.ndarray, shape (ns,)
        Uniform sample times used [s].
    acc_filtered : numpy.ndarray, shape (ns, n_cars, 3)
        High-passed g-loads on ``t`` [g].
    parameters : dict
        cutoff_hz [Hz], order, window, window_s [s], overlap, fs_hz [Hz],
        resampled (True when ``t`` was non-uniform and was interpolated).
    """

    times: np.ndarray
    frequencies: np.ndarray
    psd: np.ndarray
    max_psd_vs_time: np.ndarray
    max_psd_vs_frequency: np.ndarray
    t: np.ndarray
    acc_filtered: np.ndarray
    parameters: dict = field(default_factory=dict)

    @property
    def n_cars(self) -> int:
        """Number of cars."""
        return self.psd.shape[0]

    def axis_index(self, axis: str) -> int:
        """Index of car axis ``"x"``, ``"y"`` or ``"z"``."""
        try:
            return AXES.index(axis)
        except ValueError:
            raise InputError(f"axis must be one of {AXES}, got {axis!r}",
                             where="axis") from None

    def to_csv(self, directory) -> list[Path]:
        """Write the two maximum-PSD tables and the parameters.

        Files: ``max_psd_vs_time.csv`` (column ``time_s``, then
        ``car{i}_{axis}_g2_per_hz``), ``max_psd_vs_frequency.csv`` (column
        ``frequency_hz``, same value columns) and ``psd_parameters.json``.

        Returns
        -------
        list of pathlib.Path
            The files written.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        names = [f"car{i + 1}_{a}_g2_per_hz"
                 for i in range(self.n_cars) for a in AXES]
        written = []
        for fname, key, x, values in (
                ("max_psd_vs_time.csv", "time_s", self.times,
                 self.max_psd_vs_time),
                ("max_psd_vs_frequency.csv", "frequency_hz", self.frequencies,
                 self.max_psd_vs_frequency)):
            path = out / fname
            cols = values.reshape(-1, values.shape[-1])
            with path.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow([key] + names)
                for k in range(x.size):
                    w.writerow([f"{x[k]:.9g}"] + [f"{v:.9g}" for v in cols[:, k]])
            written.append(path)
        path = out / "psd_parameters.json"
        # what the tables hold, beside them (the scenario's figures of a_rel
        # are another signal, ~1e4 times smaller: vibration/)
        path.write_text(jsonfile.dumps(dict(
            self.parameters,
            signal="chassis g-load high-passed at cutoff_hz (the paper's method)",
            time_s="centre of each spectrogram segment from the record's first sample")))
        written.append(path)
        return written


def vibration_psd(t, acc, cutoff_hz: float = 0.5, order: int = 4,
                  window_s: float = 1.0, overlap: float = 0.5,
                  window: str = "hann", fs_hz: float | None = None
                  ) -> VibrationPSD:
    """High-pass the chassis g-loads and form their spectrogram PSD.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Sample times [s]; a non-uniform grid is linearly interpolated to a
        uniform one first (:func:`resample_uniform`, noted in
        ``parameters["resampled"]``).
    acc : array_like, shape (nt, n_cars, 3)
        Chassis-CM g-loads in car axes x, y, z [g].
    cutoff_hz : float, optional
        High-pass cutoff [Hz] that removes the quasi-static motion along
        the curves (zero-phase, see :func:`butterworth_highpass`).
    order : int, optional
        Butterworth order.
    window_s : float, optional
        Spectrogram window length [s].
    overlap : float, optional
        Overlap fraction in [0, 1).
    window : str, optional
        Window name (scipy.signal.get_window).
    fs_hz : float, optional
        Sample rate to resample to [Hz]; default: keep a uniform grid, or
        1/median step of a non-uniform one.

    Returns
    -------
    VibrationPSD
    """
    acc = car_axes_array(acc)
    resampled = not is_uniform(t) or fs_hz is not None
    tu, au = resample_uniform(t, acc, fs_hz)
    fs = 1.0 / np.median(np.diff(tu))
    filtered = butterworth_highpass(au, cutoff_hz, fs, order=order, axis=0)
    # time axis to the end so the spectrogram is (n_cars, 3, nf, nt)
    f, tt, p = spectrogram_psd(np.moveaxis(filtered, 0, -1), fs, window,
                               window_s, overlap, axis=-1)
    params = dict(cutoff_hz=float(cutoff_hz), order=int(order),
                  window=str(window), window_s=float(window_s),
                  overlap=float(overlap), fs_hz=float(fs),
                  resampled=bool(resampled), unit="g^2/Hz",
                  scaling="density, one-sided")
    return VibrationPSD(times=tt + tu[0], frequencies=f, psd=p,
                        max_psd_vs_time=max_psd_vs_time(p),
                        max_psd_vs_frequency=max_psd_vs_frequency(p),
                        t=tu, acc_filtered=filtered, parameters=params)

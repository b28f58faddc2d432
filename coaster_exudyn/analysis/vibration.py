"""Vibration as real minus ideal: spectra, band RMS and where the train shakes.

The real train's felt accelerations ``car_acc`` contain the rigid ride along
the curves (the ideal motion) plus the vibration of the elastic contacts. The
paper removes the first part with a 0.5 Hz high pass ([1]_, sec. 3); this
package has the ideal motion exactly (``car_acc_ideal``, the rigid train at
the same times, in the same car axes), so the primary signal here is

    a_rel(t) = car_acc(t) - car_acc_ideal(t)            [g]

for every car and car axis x, y, z. On the demo track the high pass keeps
the curve entries (1-2 Hz) of the rigid ride: in the ``make demo`` window
(s_z = 142 m + 5 s, default train, normal contact) the maximum PSD below
5 Hz of the high-passed g-loads is 90-170 times that of a_rel laterally and
350-850 times vertically (cars 1-3, measured with this module), and its
0.5-5 Hz band RMS is the same with and without creep to 2 digits, so the
high-passed figure shows the track, not the vibration. The paper's method
stays available as ``method="paper_highpass"``.

What :func:`relative_vibration` computes from the signal:

- the spectrogram PSD and its maxima over time and over frequency (the
  layout of the paper's Figs. 4 and 5);
- the Welch PSD [2]_ with chi-square confidence bounds: the spectral
  estimate of the figures;
- band RMS in named bands: the package's one definition,
  :func:`coaster_exudyn.analysis.signals.band_rms` (the RMS of the record's
  content in the band, orthonormal DCT-II of the whole record, no window,
  exact by Parseval); the same number as ``summary.json``'s ``vib_rms_*``
  (largest over the cars) and the report's table;
- the band RMS per named track element, each car assigned to the element
  under its own station: the same band signals, RMS over the element's
  samples.

The generic pieces (Welch estimate, degrees of freedom, chi-square bounds,
band masks, band RMS, DCT band signals) are in
:mod:`coaster_exudyn.analysis.signals`; this module applies them to the
g-loads of a ride.

Conventions
-----------
Bands are half-open, [lo, hi): a bin at exactly 5 Hz belongs to "5-20 Hz",
never to "0.5-5 Hz", so adjacent bands never count a bin twice, and bands
that tile [0, fs/2] add up in mean square to the mean square of the signal.
The Welch PSD integrated over a band is not the band RMS and is not used
for it: its 1 s Hann segments remove each segment's mean, weight the
segments' ends less and resolve 1 Hz, so below about 1 Hz it misses content
(paper run, per car and axis: 19 % below to 2 % above the band RMS in
0.5-5 Hz, 11 % below to 9 % above in 5-20 Hz, 16 % below to 17 % above in
20-80 Hz).

Confidence bounds (Bendat and Piersol [3]_, ch. 8): with nu equivalent
degrees of freedom the PSD estimate S_hat satisfies, with probability
1 - alpha,

    nu S_hat / chi2_{nu; 1 - alpha/2}  <=  S  <=  nu S_hat / chi2_{nu; alpha/2}

(chi2_{nu; p} the p-quantile). For K segments with overlap, Welch [2]_
(also Percival and Walden [4]_, sec. 6.17) gives

    nu = 2 K / (1 + 2 sum_{j=1}^{K-1} (1 - j/K) rho_j^2),
    rho_j = sum_n w_n w_{n + jD} / sum_n w_n^2,

with window w, segment step D. For a Hann window at 50 % overlap rho_1 = 1/6
and rho_j = 0 for j >= 2, so nu = 2K / (1 + (K-1)/(18 K)), about 1.89 K; the
code evaluates rho_j from the window actually used. The DC and Nyquist bins
have half these degrees of freedom (real periodogram values); their bounds
use nu/2.

Per element: see :mod:`coaster_exudyn.analysis.element_bands`, an exact
orthogonal partition of the band RMS by the element under each car.

References
----------
.. [1] A. Zamora Agusti, A. Kecskemethy, "Self-excitability of roller
   coaster trains along spatial trajectories", sec. 3, Figs. 4 and 5.
.. [2] P. D. Welch, "The use of fast Fourier transform for the estimation of
   power spectra: a method based on time averaging over short, modified
   periodograms", IEEE Trans. Audio Electroacoustics 15(2), 1967, 70-73.
.. [3] J. S. Bendat, A. G. Piersol, "Random Data: Analysis and Measurement
   Procedures", 4th ed., Wiley, 2010, ch. 8 (errors of spectral estimates).
.. [4] D. B. Percival, A. T. Walden, "Spectral Analysis for Physical
   Applications", Cambridge University Press, 1993, sec. 6.17.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import jsonfile
from .filters import butterworth_highpass
from .psd import (AXES, car_axes_array, max_psd_vs_frequency,
                  max_psd_vs_time)
from .signals import (EDGE_TOL, band_mask,  # noqa: F401
                      band_mean_square, band_rms, chi2_bounds,
                      dct_band_signals, is_uniform,
                      overlap_correlation, record_frequencies,
                      resample_uniform, spectrogram_psd, welch_dof,
                      welch_psd)
from .element_bands import (band_rms_by_element,  # noqa: F401
                            car_stations, element_band_rms,
                            element_of_station)
from ..errors import InputError

DEFAULT_BANDS = (("0.5-5 Hz", 0.5, 5.0), ("5-20 Hz", 5.0, 20.0),
                 ("20-80 Hz", 20.0, 80.0))
"""Named bands (name, lo [Hz], hi [Hz]), half-open [lo, hi): rigid-ride
leakage and car-body modes; wheel-contact bounce; higher contact modes."""

METHODS = ("relative", "paper_highpass")
"""``relative``: a_rel = car_acc - car_acc_ideal (default).
``paper_highpass``: car_acc through a zero-phase Butterworth high pass, the
paper's method ([1]_ sec. 3)."""

MIN_SEGMENT_SAMPLES = 8
"""Fewest samples per Welch / spectrogram segment accepted."""


# --------------------------------------------------------------- signals
def relative_acceleration(result) -> np.ndarray:
    """Felt acceleration of the real train minus that of the ideal train.

    Parameters
    ----------
    result : RideResult
        Needs ``car_acc`` and ``car_acc_ideal``, both (nt, n_cars, 3) [g] in
        car axes x, y, z at the same times ``t``.

    Returns
    -------
    numpy.ndarray, shape (nt, n_cars, 3)
        a_rel = car_acc - car_acc_ideal [g], every car.

    Raises
    ------
    InputError
        ``car_acc_ideal`` missing, of another shape, or not finite (the ideal
        g-loads failed in the run: ``simulate`` fills them with NaN then).
    """
    acc = car_axes_array(getattr(result, "car_acc", None), "car_acc")
    ideal = getattr(result, "car_acc_ideal", None)
    if ideal is None:
        raise InputError("the result has no ideal g-loads; a_rel needs them",
                         where="car_acc_ideal")
    ideal = car_axes_array(ideal, "car_acc_ideal")
    if ideal.shape != acc.shape:
        raise InputError(f"car_acc_ideal has shape {ideal.shape}, car_acc "
                         f"{acc.shape}; they must match", where="car_acc_ideal")
    bad = ~np.isfinite(ideal)
    if bad.any():
        raise InputError(f"car_acc_ideal is not finite in {int(bad.any(axis=(1, 2)).sum())} "
                         f"of {ideal.shape[0]} samples (the ideal g-loads failed in the "
                         "run); a_rel needs finite values everywhere",
                         where="car_acc_ideal")
    return acc - ideal


# ----------------------------------------------------------------- bands
def normalize_bands(bands) -> tuple:
    """Bands as a tuple of (name, lo, hi); accepts a mapping name -> (lo, hi)
    or a sequence of (name, lo, hi). Checks 0 <= lo < hi (InputError naming
    ``bands.<name>``)."""
    items = bands.items() if hasattr(bands, "items") else (
        (b[0], b[1:]) for b in bands)
    out = []
    for name, edges in items:
        try:
            lo, hi = (float(e) for e in edges)
        except (TypeError, ValueError):
            raise InputError(f"band {name!r} must be (lo, hi) in Hz, got {edges!r}",
                             where=f"bands.{name}") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo < hi):
            raise InputError(f"band {name!r} = [{lo:g}, {hi:g}) Hz; need "
                             f"0 <= lo < hi", where=f"bands.{name}")
        out.append((str(name), lo, hi))
    if not out:
        raise InputError("need at least one band", where="bands")
    if len({b[0] for b in out}) != len(out):
        raise InputError(f"band names must be unique, got {[b[0] for b in out]}",
                         where="bands")
    return tuple(out)


def check_bands_resolvable(bands, fs_hz: float, df_hz: float) -> None:
    """InputError unless every band lies below Nyquist (hi <= fs/2: the
    record's bins :func:`~coaster_exudyn.analysis.signals.record_frequencies`
    end below fs/2) and holds at least one frequency bin of spacing
    ``df_hz`` [Hz] (the record's, 1 / (2 T))."""
    nyq = 0.5 * fs_hz
    for name, lo, hi in bands:
        if hi > nyq * (1 + 1e-9):
            raise InputError(f"band {name!r} reaches {hi:g} Hz but the sample rate "
                             f"{fs_hz:g} Hz resolves up to {nyq:g} Hz; allowed: "
                             f"hi <= fs/2 = {nyq:g} Hz", where=f"bands.{name}.hi")
        k = np.arange(np.floor(lo / df_hz) - 1, np.ceil(hi / df_hz) + 2)
        if not np.any(band_mask(k * df_hz, lo, hi)):
            raise InputError(f"band {name!r} = [{lo:g}, {hi:g}) Hz holds no frequency "
                             f"bin at the record's resolution {df_hz:g} Hz (1 / (2 T), "
                             f"T = {0.5 / df_hz:g} s); allowed: hi - lo >= {df_hz:g} Hz "
                             "or a longer record", where=f"bands.{name}")


# ------------------------------------------------------------- result
@dataclass(frozen=True)
class RelativeVibration:
    """Vibration of every car: spectra, band RMS, band RMS per track element.

    Attributes
    ----------
    method : str
        ``"relative"`` (a_rel = car_acc - car_acc_ideal) or
        ``"paper_highpass"`` (high-passed car_acc), see :data:`METHODS`.
    t : numpy.ndarray, shape (ns,)
        Uniform sample times [s].
    signal : numpy.ndarray, shape (ns, n_cars, 3)
        The analysed signal in car axes x, y, z [g].
    times : numpy.ndarray, shape (nt,)
        Spectrogram segment centres [s] (clock of ``t``).
    frequencies : numpy.ndarray, shape (nf,)
        Spectrogram bins [Hz].
    spectrogram : numpy.ndarray, shape (n_cars, 3, nf, nt)
        [g^2/Hz].
    max_psd_vs_time, max_psd_vs_frequency : numpy.ndarray
        (n_cars, 3, nt) and (n_cars, 3, nf) [g^2/Hz]: the paper's Figs. 4, 5.
    welch_frequencies : numpy.ndarray, shape (nw,)
        [Hz].
    welch_psd, welch_lower, welch_upper : numpy.ndarray, shape (n_cars, 3, nw)
        Welch PSD and its confidence bounds [g^2/Hz].
    welch_dof : numpy.ndarray, shape (nw,)
        Equivalent degrees of freedom per bin [-].
    bands : tuple of (str, float, float)
        (name, lo [Hz], hi [Hz]), half-open.
    band_rms : numpy.ndarray, shape (n_bands, n_cars, 3)
        RMS of the signal's content in each band over the whole record
        (:func:`coaster_exudyn.analysis.signals.band_rms`) [g].
    element_names : tuple of str
    element_extents : numpy.ndarray, shape (n_elements, 2)
        [s0, s1) of each element [m].
    element_band_rms : numpy.ndarray, shape (n_elements, n_bands, n_cars, 3)
        RMS over the car's samples on the element of the band signals
        whose RMS over the whole record is ``band_rms`` [g]; NaN where the
        car never was on the element.
    element_samples : numpy.ndarray, shape (n_elements, n_cars)
        Samples of each car on each element.
    parameters : dict
        Method, window, window_s [s], overlap, fs_hz [Hz], confidence,
        welch_segments, station kind, resampled, band_rms (its definition).
    """

    method: str
    t: np.ndarray
    signal: np.ndarray
    times: np.ndarray
    frequencies: np.ndarray
    spectrogram: np.ndarray
    max_psd_vs_time: np.ndarray
    max_psd_vs_frequency: np.ndarray
    welch_frequencies: np.ndarray
    welch_psd: np.ndarray
    welch_lower: np.ndarray
    welch_upper: np.ndarray
    welch_dof: np.ndarray
    bands: tuple
    band_rms: np.ndarray
    element_names: tuple
    element_extents: np.ndarray
    element_band_rms: np.ndarray
    element_samples: np.ndarray
    parameters: dict = field(default_factory=dict)

    # the plotting module reads these like VibrationPSD's
    @property
    def psd(self) -> np.ndarray:
        """Alias of :attr:`spectrogram` (n_cars, 3, nf, nt) [g^2/Hz]."""
        return self.spectrogram

    @property
    def n_cars(self) -> int:
        return int(self.signal.shape[1])

    @property
    def band_names(self) -> tuple:
        return tuple(b[0] for b in self.bands)

    def band_index(self, band: str) -> int:
        try:
            return self.band_names.index(band)
        except ValueError:
            raise InputError(f"band must be one of {self.band_names}, got {band!r}",
                             where="band") from None

    def element_dwell(self) -> np.ndarray:
        """Time each car spends on each element, (n_elements, n_cars) [s]."""
        return self.element_samples / self.parameters["fs_hz"]

    def largest_element(self, band: str, car: int, axis: str,
                        min_periods: float = 1.0) -> tuple[str, float]:
        """Element with the largest band RMS of car ``car`` (1-based) along
        ``axis``: (name, rms [g]); ("", nan) when none qualifies.

        Only elements on which the car stays at least ``min_periods`` periods
        of the band's lowest frequency count: an RMS over a fraction of a
        period (a 4 m straight passed in 0.15 s, in a 0.5-5 Hz band) is the
        local phase of one oscillation, not a level.
        """
        b = self.band_index(band)
        j = AXES.index(axis)
        lo = self.bands[b][1]
        v = self.element_band_rms[:, b, car - 1, j].copy()
        if v.size and lo > 0:
            v[self.element_dwell()[:, car - 1] * lo < min_periods] = np.nan
        if v.size == 0 or np.all(np.isnan(v)):
            return "", float("nan")
        k = int(np.nanargmax(v))
        return self.element_names[k], float(v[k])

    @classmethod
    def from_result(cls, result, track=None, *, train=None, method: str = "relative",
                    bands=DEFAULT_BANDS, window_s: float = 1.0, overlap: float = 0.5,
                    window: str = "hann", confidence: float = 0.9,
                    cutoff_hz: float = 0.5, order: int = 4, element_extents=None,
                    stations=None) -> "RelativeVibration":
        """Analyse a :class:`~coaster_exudyn.real.results.RideResult`.

        Parameters
        ----------
        result : RideResult
        track : Track, optional
            For the per-element band RMS: its ``element_extents`` (name ->
            (s0, s1) [m]) unless ``element_extents`` is given. Without either
            there are no elements.
        train : Train, optional
            Assign each car by its own station s_c (ideal kinematics);
            default: the front axle's s_z for every car.
        method : {"relative", "paper_highpass"}
        bands : mapping or sequence
            Named half-open bands [Hz], default :data:`DEFAULT_BANDS`.
        window_s : float
            Spectrogram and Welch segment length [s]; resolution 1/window_s
            (the band RMS does not depend on it).
        overlap : float
            Segment overlap fraction in [0, 1).
        window : str
            ``scipy.signal.get_window`` name.
        confidence : float
            Level of the Welch bounds in (0, 1).
        cutoff_hz, order :
            High pass of ``method="paper_highpass"`` [Hz], Butterworth order.
        element_extents : mapping, optional
            name -> (s0, s1) [m], overriding the track's.
        stations : tuple (numpy.ndarray, str), optional
            The output of :func:`car_stations` for this result, to reuse
            (the ideal kinematics at every sample costs ~0.1 s per run).
        """
        if method == "relative":
            acc = relative_acceleration(result)
        elif method == "paper_highpass":
            acc = car_axes_array(result.car_acc, "car_acc")
        else:
            raise InputError(f"method = {method!r}; allowed: {', '.join(METHODS)}",
                             where="method")
        extents = element_extents
        if extents is None and track is not None:
            extents = getattr(track, "element_extents", None)
        given, (stations, kind) = stations, (None, "none")
        if extents:
            if given is not None:
                stations, kind = given
            elif track is None:
                raise InputError("element_extents need the track (stations wrap on "
                                 "closed tracks)", where="track")
            else:
                stations, kind = car_stations(result, track, train)
        return relative_vibration(
            result.t, acc, stations=stations, element_extents=extents, method=method,
            bands=bands, window_s=window_s, overlap=overlap, window=window,
            confidence=confidence, cutoff_hz=cutoff_hz, order=order, station_kind=kind)

    # ------------------------------------------------------------ CSV
    def to_csv(self, directory) -> list[Path]:
        """Write the tables and parameters into ``directory``.

        Files: ``max_psd_vs_time.csv`` (``time_s``, then
        ``car{i}_{axis}_g2_per_hz``), ``max_psd_vs_frequency.csv``
        (``frequency_hz``, same columns), ``welch_psd.csv`` (``frequency_hz``,
        ``dof``, then ``car{i}_{axis}_{psd|lower|upper}_g2_per_hz``),
        ``band_rms.csv`` (band, lo_hz, hi_hz, car, axis, rms_g),
        ``element_band_rms.csv`` (element, s_start_m, s_end_m, car,
        dwell_s, axis, band, periods (dwell times the band's lo: below 1 the
        RMS is not a level, see :meth:`largest_element`), rms_g) and
        ``vibration_parameters.json``.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        cols = [f"car{i + 1}_{a}" for i in range(self.n_cars) for a in AXES]
        written = []

        def table(name, header, rows):
            path = out / name
            with path.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(header)
                w.writerows(rows)
            written.append(path)

        def fmt(v):
            return f"{v:.9g}"

        for name, key, x, values in (
                ("max_psd_vs_time.csv", "time_s", self.times, self.max_psd_vs_time),
                ("max_psd_vs_frequency.csv", "frequency_hz", self.frequencies,
                 self.max_psd_vs_frequency)):
            v = values.reshape(-1, values.shape[-1])
            table(name, [key] + [c + "_g2_per_hz" for c in cols],
                  [[fmt(x[k])] + [fmt(u) for u in v[:, k]] for k in range(x.size)])
        stack = np.stack([self.welch_psd, self.welch_lower, self.welch_upper], axis=2)
        stack = stack.reshape(-1, self.welch_frequencies.size)
        header = ["frequency_hz", "dof"] + [f"{c}_{q}_g2_per_hz" for c in cols
                                             for q in ("psd", "lower", "upper")]
        table("welch_psd.csv", header,
              [[fmt(f), fmt(d)] + [fmt(u) for u in stack[:, k]]
               for k, (f, d) in enumerate(zip(self.welch_frequencies, self.welch_dof))])
        table("band_rms.csv", ["band", "lo_hz", "hi_hz", "car", "axis", "rms_g"],
              [[nm, fmt(lo), fmt(hi), c + 1, a, fmt(self.band_rms[b, c, j])]
               for b, (nm, lo, hi) in enumerate(self.bands)
               for c in range(self.n_cars) for j, a in enumerate(AXES)])
        dwell = self.element_dwell() if self.element_names else np.zeros((0, self.n_cars))
        table("element_band_rms.csv",
              ["element", "s_start_m", "s_end_m", "car", "dwell_s", "axis", "band",
               "periods", "rms_g"],
              [[el, fmt(self.element_extents[e, 0]), fmt(self.element_extents[e, 1]), c + 1,
                fmt(dwell[e, c]), a, nm, fmt(dwell[e, c] * lo),
                fmt(self.element_band_rms[e, b, c, j])]
               for e, el in enumerate(self.element_names) for c in range(self.n_cars)
               if self.element_samples[e, c]
               for j, a in enumerate(AXES) for b, (nm, lo, _) in enumerate(self.bands)])
        path = out / "vibration_parameters.json"
        path.write_text(jsonfile.dumps(self.parameters))
        written.append(path)
        return written


def relative_vibration(t, acc, *, stations=None, element_extents=None,
                       method: str = "relative", bands=DEFAULT_BANDS,
                       window_s: float = 1.0, overlap: float = 0.5,
                       window: str = "hann", confidence: float = 0.9,
                       cutoff_hz: float = 0.5, order: int = 4,
                       fs_hz: float | None = None, station_kind: str = "given"
                       ) -> RelativeVibration:
    """Spectra, band RMS and per-element band RMS of a (nt, n_cars, 3) signal.

    The array form of :meth:`RelativeVibration.from_result`: ``acc`` is
    a_rel already (``method="relative"``) or the raw car_acc, which is
    high-passed here (``method="paper_highpass"``).

    Parameters
    ----------
    t : array_like, shape (nt,)
        Sample times [s]; a non-uniform grid is linearly interpolated to a
        uniform one (``parameters["resampled"]``).
    acc : array_like, shape (nt, n_cars, 3)
        [g], car axes x, y, z.
    stations : array_like, shape (nt, n_cars), optional
        Station of each car at each sample [m] (same times as ``t``).
    element_extents : mapping of str to (float, float), optional
        Element name -> [s0, s1) [m].
    fs_hz : float, optional
        Resample to this rate [Hz].

    Other parameters as :meth:`RelativeVibration.from_result`.

    Raises
    ------
    InputError
        ``window_s`` shorter than 8 samples or longer than the record
        (``window_s``), ``overlap`` outside [0, 1), a band with lo >= hi, above
        Nyquist or without a bin of the record (``bands.<name>``), bad
        ``method``.
    """
    bands, acc, t, tu, au, fs, resampled = _uniform_record(
        t, acc, method, bands, window_s, overlap, cutoff_hz, order, fs_hz)
    moved = np.moveaxis(au, 0, -1)            # (n_cars, 3, ns)
    f, tt, p = spectrogram_psd(moved, fs, window, window_s, overlap, axis=-1)
    welch_f, welch_p, dof, n_seg = welch_psd(moved, fs, window, window_s, overlap, axis=-1)
    lower, upper = chi2_bounds(welch_p, dof, confidence)
    edges = [(lo, hi) for _, lo, hi in bands]
    brms = band_rms(tu, au, edges)            # tu is uniform: used as it is

    names, ext_arr, e_rms, e_samples = band_rms_by_element(
        element_extents, stations, t, acc.shape[:2], tu if resampled else None, au, fs, edges)
    params = _parameters(method, window, window_s, overlap, fs, resampled, confidence,
                         n_seg, dof, bands, station_kind, cutoff_hz, order)
    return RelativeVibration(
        method=method, t=tu, signal=au, times=tt + tu[0], frequencies=f, spectrogram=p,
        max_psd_vs_time=max_psd_vs_time(p), max_psd_vs_frequency=max_psd_vs_frequency(p),
        welch_frequencies=welch_f, welch_psd=welch_p, welch_lower=lower, welch_upper=upper,
        welch_dof=dof, bands=bands, band_rms=brms, element_names=names,
        element_extents=ext_arr, element_band_rms=e_rms, element_samples=e_samples,
        parameters=params)


def _uniform_record(t, acc, method, bands, window_s, overlap, cutoff_hz, order, fs_hz):
    """The checked inputs of :func:`relative_vibration` and the analysed
    signal on a uniform clock: (bands, acc, t, tu, au, fs [Hz], resampled),
    ``au`` high-passed for ``method="paper_highpass"``."""
    if method not in METHODS:
        raise InputError(f"method = {method!r}; allowed: {', '.join(METHODS)}",
                         where="method")
    bands = normalize_bands(bands)
    acc = car_axes_array(acc)
    t = np.asarray(t, dtype=float)
    resampled = not is_uniform(t) or fs_hz is not None
    tu, au = resample_uniform(t, acc, fs_hz)
    fs = 1.0 / np.median(np.diff(tu))
    duration = tu.size / fs
    nperseg = int(round(window_s * fs))
    if not (MIN_SEGMENT_SAMPLES <= nperseg <= tu.size):
        raise InputError(f"window_s = {window_s!r} s is {nperseg} samples at {fs:g} Hz; "
                         f"allowed: {MIN_SEGMENT_SAMPLES / fs:g} s to the record length "
                         f"{duration:g} s", where="window_s")
    if not 0.0 <= overlap < 1.0:
        raise InputError(f"overlap = {overlap!r}; allowed [0, 1)", where="overlap")
    check_bands_resolvable(bands, fs, record_frequencies(tu.size, fs)[1])
    if method == "paper_highpass":
        au = butterworth_highpass(au, cutoff_hz, fs, order=order, axis=0)
    return bands, acc, t, tu, au, fs, resampled


def _parameters(method, window, window_s, overlap, fs, resampled, confidence, n_seg, dof,
                bands, station_kind, cutoff_hz, order):
    """``RelativeVibration.parameters``: how the analysis was made."""
    params = dict(method=method, signal=("car_acc - car_acc_ideal" if method == "relative"
                                          else f"car_acc high-passed at {cutoff_hz:g} Hz "
                                               f"(Butterworth order {order}, zero phase)"),
                  window=str(window), window_s=float(window_s), overlap=float(overlap),
                  fs_hz=float(fs), resampled=bool(resampled), confidence=float(confidence),
                  welch_segments=int(n_seg), welch_dof=float(dof[1]),
                  bands=[list(b) for b in bands], band_edges="half-open [lo, hi)",
                  station=station_kind, unit="g", psd_unit="g^2/Hz",
                  band_rms="RMS of the record's content in the band: orthonormal DCT-II "
                           "of the whole record, no window, mean kept "
                           "(coaster_exudyn.analysis.signals.band_rms)")
    if method == "paper_highpass":
        params.update(cutoff_hz=float(cutoff_hz), order=int(order))
    return params

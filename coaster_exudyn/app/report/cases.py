"""What the report computes of one real run: its seat assessment, the
vibration (real minus ideal seat g-loads: PSD and band r.m.s.) and the
ISO 2631-1 comfort values with the standard's comfort words.

References
----------
.. [1] ISO 2631-1:1997, "Mechanical vibration and shock - Evaluation of
   human exposure to whole-body vibration - Part 1: General requirements",
   Annex C (comfort reactions to vibration environments).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..metrics import DEFAULT_BANDS_HZ as BANDS_HZ  # the package's one band set
from .reading import load_run

PSD_SEGMENT_S = 1.0
"""[s] Welch segment length of the relative PSD (1 Hz resolution)."""

ISO_COMFORT = ((0.0, 0.315, "not uncomfortable"),
               (0.315, 0.63, "a little uncomfortable"),
               (0.5, 1.0, "fairly uncomfortable"),
               (0.8, 1.6, "uncomfortable"),
               (1.25, 2.5, "very uncomfortable"),
               (2.0, math.inf, "extremely uncomfortable"))
"""ISO 2631-1:1997 Annex C: likely comfort reactions to the overall
vibration total value [m/s^2]; the standard's ranges overlap."""


def comfort_words(a_v) -> str:
    """The ISO 2631-1 Annex C reaction(s) to a vibration total value [m/s^2];
    two words where the standard's ranges overlap ("-" for nan)."""
    if a_v is None or not np.isfinite(a_v):
        return "-"
    return " / ".join(w for lo, hi, w in ISO_COMFORT if lo <= a_v < hi)


def seat_vibration(t, real, ideal, bands=BANDS_HZ, segment_s=PSD_SEGMENT_S):
    """PSD and band r.m.s. of real minus ideal g-loads (the vibration).

    Parameters
    ----------
    t : ndarray (nt,) [s]
    real, ideal : ndarray (nt, n, 3) [g]
    bands : sequence of (f_lo, f_hi) [Hz]
    segment_s : float
        Welch segment of the PSD figure [s] (Hann window, half overlap,
        mean removed).

    Returns
    -------
    f : ndarray (nf,) [Hz]
    psd : ndarray (n, 3, nf) [g^2/Hz], one-sided Welch density: the figure's
        spectral estimate, not the source of ``band_rms``
    band_rms : ndarray (n, 3, n_bands) [g]: the package's band RMS of the
        whole record (:func:`coaster_exudyn.analysis.signals.band_rms`, the
        same numbers as ``band_rms.csv`` and ``summary.json``); nan for a band
        that holds no bin (above Nyquist).
    """
    from ...analysis.signals import band_rms, resample_uniform, welch_psd
    d = np.asarray(real, float) - np.asarray(ideal, float)
    tu, du = resample_uniform(t, d)
    fs = 1.0 / float(np.median(np.diff(tu)))
    # one segment when the record is shorter than segment_s
    f, p, _, _ = welch_psd(du, fs, window_s=min(segment_s, len(tu) / fs), overlap=0.5, axis=0)
    rms = np.moveaxis(band_rms(t, d, bands), 0, -1)          # (n, 3, n_bands)
    return f, p, rms


@dataclass(eq=False)
class CaseReport:
    """Everything the report shows of one real run."""
    name: str
    run_dir: Path
    result: object
    track: object
    train: object
    assessment: object
    vibration: tuple
    comfort: object
    seats: list
    comfort_vibration: object = None
    """ISO 2631-1 values of the vibration alone (real minus ideal), or None."""

    @property
    def worst(self):
        return self.assessment.worst()

    @property
    def n_failed(self) -> int:
        return sum(1 for f in self.assessment.findings if f.passed is False)


def analyse_case(run_dir, name=None, limits=None, assessment=None, train_overrides=None,
                 track_overrides=None) -> CaseReport:
    """Load a run (its track and train with a study case's overrides) and
    compute its assessment (unless ``assessment``, the caller's of the same
    run, is given), vibration and comfort values."""
    from ...analysis.assessment import AssessmentLimits, assess_seats, nominal_seat_stations
    from ...analysis.comfort import comfort_values
    result, track, train = load_run(run_dir, train_overrides, track_overrides)
    limits = limits if isinstance(limits, AssessmentLimits) else AssessmentLimits.from_file(limits)
    loads = result.seat_loads()
    if loads is not None:
        names, acc, ideal = list(result.seat_names), result.seat_acc, result.seat_acc_ideal
        head = loads.head_sideways()
        stations = nominal_seat_stations(train, result.s_z)
    else:  # a run saved before seats existed: the chassis CM of each car
        names = [f"car{c + 1}.cm" for c in range(result.n_cars)]
        acc, ideal, head = result.car_acc, result.car_acc_ideal, None
        stations = nominal_seat_stations(train, result.s_z, seat_x=[float(train.car.com[0])])
    # on the ride clock (the ideal ride's, as the whole-ride assessment): the
    # run's t counts from its window's start
    t_ride = result.ride_time
    a = assessment if assessment is not None else assess_seats(
        t_ride, acc, names, limits, stations=stations, track=track, head_sideways=head)
    vib = seat_vibration(result.t, acc, ideal) if np.all(np.isfinite(ideal)) else None
    comfort = comfort_values(result.t, acc)
    comfort_vib = (comfort_values(result.t, np.asarray(acc) - np.asarray(ideal))
                   if vib is not None else None)
    return CaseReport(name or Path(run_dir).name, Path(run_dir), result, track, train, a, vib,
                      comfort, names, comfort_vib)

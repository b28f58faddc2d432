"""Per-case metrics of a real-system run: one flat table row per case.

The numbers a study compares across its cases, all from a saved
:class:`coaster_exudyn.real.results.RideResult` and its analyses:

- ``g_max_car{c}_{x,y,z}``, ``g_min_car{c}_{x,y,z}`` [g]: extreme chassis
  g-loads per car and car axis (unfiltered, gravity felt);
- ``verdict_passed`` (1/0), ``worst_margin_rel`` [-] and ``findings_failed``:
  the case's one verdict (the per-seat assessment of its window and of the
  whole ideal ride, :func:`coaster_exudyn.analysis.verdict.verdict_metrics`;
  added by the scenario run); the worst margin is that of the verdict's
  worst finding, over its limit's magnitude (negative: it fails);
  ``window_verdict_passed``, ``window_worst_margin_rel``,
  ``window_findings_failed``: the same of the case's real window alone
  (its cases share the whole ride, whose finding is often the worst);
- ``comfort_total_rms_car{c}_m_s2`` [m/s^2]: ISO 2631-1 vibration total value;
- ``vib_rms_{x,y,z}_{lo}_{hi}hz_g`` [g]: band RMS of the vibration as real
  minus ideal, a_rel = car_acc - car_acc_ideal, over the band [lo, hi) Hz,
  the largest over the cars (:func:`band_rms`);
- ``wheel_force_max_n``, ``running_wheel_force_min_n`` [N]: largest normal
  force of any wheel, smallest of any running wheel (0: a wheel lifted);
- ``wheel_gap_max_m`` [m]: largest gap of any wheel to its rail (negative:
  every wheel stayed pressed against its rail);
- ``energy_drift_j`` [J], ``energy_drift_rel`` [-]: largest change of
  T + V + elastic + dissipated - drive work from its start value, and that
  over the start kinetic energy;
- ``wall_time_s`` [s], ``real_time_factor`` [-], ``simulated_s`` [s].
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

DEFAULT_BANDS_HZ = ((0.5, 5.0), (5.0, 20.0), (20.0, 80.0))
"""Vibration bands [Hz]: quasi-static body modes, car bounce/pitch on the
running wheels, bogie and wheel modes."""

AXES = "xyz"


def check_bands(bands, source=None, where="bands_hz") -> tuple:
    """Validate a list of [lo, hi) bands [Hz]: 0 <= lo < hi, finite."""
    if not isinstance(bands, (list, tuple)) or not bands:
        raise InputError(f"must be a non-empty list of [lo, hi] pairs [Hz], got {bands!r}",
                         source=source, where=where)
    out = []
    for i, b in enumerate(bands):
        ok = (isinstance(b, (list, tuple)) and len(b) == 2
              and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                      and math.isfinite(x) for x in b))
        if not ok or not 0.0 <= b[0] < b[1]:
            raise InputError(f"must be [lo, hi] with 0 <= lo < hi [Hz], got {b!r}",
                             source=source, where=f"{where}[{i}]")
        out.append((float(b[0]), float(b[1])))
    return tuple(out)


def band_rms(t, x, bands_hz) -> np.ndarray:
    """RMS of a record in frequency bands [lo, hi) [Hz]: the package's one
    band-RMS definition, :func:`coaster_exudyn.analysis.signals.band_rms`
    (the record's content in the band by the orthonormal DCT-II of the
    whole record, no window, mean kept, exact by Parseval), with the bands
    checked by :func:`check_bands`. The same numbers as the vibration
    analysis' ``band_rms.csv`` and the report's band-RMS table.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Sample times [s]; a non-uniform grid is linearly resampled.
    x : array_like, shape (nt, ...)
        Signal (any unit), time along axis 0.
    bands_hz : sequence of (lo, hi)
        Bands [Hz].

    Returns
    -------
    numpy.ndarray, shape (n_bands, ...)
        Band RMS in the unit of ``x``; NaN for a band that holds no bin of
        the record (above fs/2, or narrower than 1 / (2 T)).
    """
    from ..analysis import signals
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t.ndim != 1 or len(t) < 4 or x.shape[0] != len(t):
        raise InputError(f"need at least 4 samples with t (nt,) and x (nt, ...), got "
                         f"{t.shape} and {x.shape}", where="band_rms")
    return signals.band_rms(t, x, check_bands(bands_hz))


def case_metrics(result, comfort=None, bands_hz=DEFAULT_BANDS_HZ, verdict=None) -> dict:
    """The metrics row of one run (see the module docstring for the keys).

    Parameters
    ----------
    result : RideResult
    comfort : ComfortResult, optional
    verdict : Verdict, optional
        Adds its :func:`~coaster_exudyn.analysis.verdict.verdict_metrics`.
    bands_hz : sequence of (lo, hi)

    Returns
    -------
    dict of str -> float
    """
    from ..contact import kernel as contact_kernel
    acc = np.asarray(result.car_acc, float)
    n_cars = acc.shape[1]
    m = {}
    for c in range(n_cars):
        for a, ax in enumerate(AXES):
            m[f"g_max_car{c + 1}_{ax}"] = float(acc[:, c, a].max())
            m[f"g_min_car{c + 1}_{ax}"] = float(acc[:, c, a].min())
    if verdict is not None:
        from ..analysis.verdict import verdict_metrics
        m.update(verdict_metrics(verdict))
    for c in range(n_cars):
        m[f"comfort_total_rms_car{c + 1}_m_s2"] = (math.nan if comfort is None
                                                   else float(comfort.total_rms[c]))
    ideal = np.asarray(result.car_acc_ideal, float)
    bands = check_bands(bands_hz)
    if ideal.shape == acc.shape and np.all(np.isfinite(ideal)):
        rms = band_rms(result.t, acc - ideal, bands)       # (n_bands, n_cars, 3)
    else:
        rms = np.full((len(bands), n_cars, 3), np.nan)
    for b, (lo, hi) in enumerate(bands):
        for a, ax in enumerate(AXES):
            m[f"vib_rms_{ax}_{lo:g}_{hi:g}hz_g"] = float(rms[b, :, a].max())
    diag = np.asarray(result.wheel_diag, float)
    fn = diag[:, :, contact_kernel.D_FN]
    running = np.array([lab[2] == "running" for lab in result.wheel_labels])
    m["wheel_force_max_n"] = float(fn.max())
    m["running_wheel_force_min_n"] = float(fn[:, running].min()) if running.any() else math.nan
    m["wheel_gap_max_m"] = float((-diag[:, :, contact_kernel.D_DELTA]).max())
    e = result.total_energy()
    drift = float(np.abs(e - e[0]).max())
    m["energy_drift_j"] = drift
    m["energy_drift_rel"] = drift / float(result.kinetic[0]) if result.kinetic[0] > 0 else math.nan
    meta = result.metadata
    m["wall_time_s"] = float(meta.get("wall_time_s", math.nan))
    m["real_time_factor"] = float(meta.get("real_time_factor", math.nan))
    m["simulated_s"] = float(result.t[-1] - result.t[0]) if len(result.t) else 0.0
    return m

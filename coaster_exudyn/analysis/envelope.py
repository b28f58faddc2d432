"""Duration envelope of g-loads per car and axis (the chassis-CM view of one rule).

Not a verdict: the per-seat assessment (:mod:`coaster_exudyn.analysis.assessment`)
judges a ride and :mod:`coaster_exudyn.analysis.verdict` folds it into the
package's one verdict. This module is the data of the per-car envelope
figure (``figures/envelope_<case>_car<i>.png``): the assessment's duration
rule (:func:`~coaster_exudyn.analysis.assessment.worst_duration_margin`, the
same reading of the limit curve) applied to each car's chassis g-loads: the g-loads are low-pass filtered as the limits
table says (4-pole Butterworth at 5 Hz, single pass unless
``assessment.zero_phase``), sliced at levels 0.1 g apart, and every event
(run beyond a level) lasting at least 0.2 s must stay within the
direction's limit curve at its duration (linear between the table's points;
default table :func:`default_limits_path`: the practised figures of ASTM
F2291 / EN 13814 from secondary sources, Rohde 2024 and Cargill 2019, not
checked against the standards' text). A row reports the event with the
least margin.

Before: a step-function envelope of illustrative numbers, filtered forward
and backward; the limits file now holds curves, and this check reads them.

References
----------
.. [1] ASTM F2291, "Standard Practice for Design of Amusement Rides and
   Devices" (acceleration limits by axis and duration).
.. [2] EN 13814-1:2019, "Safety of amusement rides and amusement devices -
   Part 1: Design and manufacture".
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .assessment import (AssessmentLimits, DirectionLimit,  # noqa: F401
                         MAX_DURATION_S, default_limits_path, events,
                         worst_duration_margin)
from .filters import assessment_lowpass
from ..errors import InputError

DIRECTIONS = ("x_plus", "x_minus", "y_plus", "y_minus", "z_plus", "z_minus")

AccelerationLimits = AssessmentLimits
"""The limits table (one reader for the envelope and the seat assessment)."""


def excursions(x, level: float, sign: float):
    """Runs of consecutive samples with sign*x > sign*level.

    Returns
    -------
    starts, lengths : numpy.ndarray of int
        Start index and number of samples of each run.
    """
    above = (sign * np.asarray(x, dtype=float)) > sign * level
    padded = np.concatenate(([False], above, [False])).astype(np.int8)
    edges = np.diff(padded)
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    return starts, ends - starts


@dataclass(frozen=True)
class EnvelopeRow:
    """Outcome of one car and direction.

    Attributes
    ----------
    car : int
        Car number, 1-based.
    direction : str
    passed : bool
    peak_g : float
        Extreme filtered g-load in this direction [g] (signed).
    failed_limit_g : float
        Limit at the duration of the worst event [g] (nan if passed).
    failed_duration_s : float
        Duration of that event [s] (nan if passed).
    allowed_duration_s : float
        Longest duration allowed at the event's level [s] (nan if passed).
    failure_time_s : float
        Start time of that event [s] (nan if passed).
    """

    car: int
    direction: str
    passed: bool
    peak_g: float
    failed_limit_g: float = math.nan
    failed_duration_s: float = math.nan
    allowed_duration_s: float = math.nan
    failure_time_s: float = math.nan


@dataclass(frozen=True)
class EnvelopeCheck:
    """Pass/fail table of the envelope check, with the filtered signals.

    Attributes
    ----------
    rows : tuple of EnvelopeRow
        One per car and direction of the table.
    t : numpy.ndarray, shape (nt,)
        Uniform sample times [s].
    acc_filtered : numpy.ndarray, shape (nt, n_cars, 3)
        Low-passed g-loads [g].
    limits : AccelerationLimits
    """

    rows: tuple
    t: np.ndarray
    acc_filtered: np.ndarray
    limits: AccelerationLimits

    @property
    def passed(self) -> bool:
        """True when every car passes in every direction."""
        return all(r.passed for r in self.rows)

    def row(self, car: int, direction: str) -> EnvelopeRow:
        """The row of car (1-based) and direction."""
        for r in self.rows:
            if r.car == car and r.direction == direction:
                return r
        raise KeyError((car, direction))

    def to_csv(self, path) -> Path:
        """Write the pass/fail table, one row per car and direction."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["car", "direction", "passed", "peak_g",
                        "failed_limit_g", "failed_duration_s",
                        "allowed_duration_s", "failure_time_s"])
            for r in self.rows:
                w.writerow([r.car, r.direction, r.passed, f"{r.peak_g:.6g}",
                            f"{r.failed_limit_g:.6g}",
                            f"{r.failed_duration_s:.6g}",
                            f"{r.allowed_duration_s:.6g}",
                            f"{r.failure_time_s:.6g}"])
        return path


def _longest_allowed(lim: DirectionLimit, level: float) -> float:
    """Longest duration [s] for which |level| stays within the curve (0 if never)."""
    d = np.linspace(lim.durations_s[0], MAX_DURATION_S, 20001)
    ok = np.abs(lim.allowed(d)) >= abs(level) - 1e-9
    return float(d[ok].max()) if ok.any() else 0.0


def _check_direction(t, x, lim: DirectionLimit, limits, car):
    peak = float(x[np.argmax(lim.sign * x)])
    worst = worst_duration_margin(t, x, lim, limits.level_step_g, limits.min_duration_s)
    if worst is None or worst[0] >= -1e-9:
        return EnvelopeRow(car, lim.direction, True, peak)
    _, level, allowed, ts, T, _ = worst
    return EnvelopeRow(car, lim.direction, False, peak, allowed, T,
                       _longest_allowed(lim, level), ts)


def check_acceleration_envelope(t, acc, limits: AccelerationLimits | None = None,
                                filter_signal: bool = True) -> EnvelopeCheck:
    """Check chassis g-loads against an acceleration envelope.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Sample times [s]; non-uniform grids are linearly resampled.
    acc : array_like, shape (nt, n_cars, 3)
        g-loads in car axes x, y, z [g].
    limits : AccelerationLimits, optional
        Default: the shipped table.
    filter_signal : bool, optional
        Apply the table's Butterworth low pass first (default; single pass
        unless the table sets ``assessment.zero_phase``).

    Returns
    -------
    EnvelopeCheck

    Raises
    ------
    InputError
        Sample rate below the table's ``min_sample_rate_hz``, bad shapes.
    """
    from .psd import car_axes_array
    from .signals import resample_uniform
    limits = AccelerationLimits.from_file() if limits is None else limits
    acc = car_axes_array(acc)
    tu, au = resample_uniform(t, acc)
    dt = float(np.median(np.diff(tu)))
    fs = 1.0 / dt
    if fs < limits.min_sample_rate_hz * (1 - 1e-9):
        raise InputError(f"sample rate {fs:g} Hz is below the "
                         f"{limits.min_sample_rate_hz:g} Hz the assessment "
                         f"requires", source=limits.source,
                         where="assessment.min_sample_rate_hz")
    if filter_signal:
        if limits.lowpass_hz >= 0.5 * fs:
            raise InputError(f"cutoff {limits.lowpass_hz:g} Hz is not below the Nyquist "
                             f"frequency of the {fs:g} Hz sample rate", source=limits.source,
                             where="assessment.lowpass_hz")
        au = assessment_lowpass(au, limits.lowpass_hz, fs, order=limits.lowpass_order,
                                axis=0, zero_phase=limits.zero_phase)
    rows = []
    for car in range(acc.shape[1]):
        for lim in limits.directions:
            rows.append(_check_direction(tu, au[:, car, lim.axis], lim, limits, car + 1))
    return EnvelopeCheck(tuple(rows), tu, au, limits)


def sustained_level(x, dt: float, durations_s, sign: float = 1.0):
    """Largest level exceeded continuously for each duration.

    S(D) = sign * max_t min_{tau in [t, t+D]} sign*x(tau), over the windows
    [t, t+D] inside the record (nan when D is longer than it): the curve to
    compare with the envelope (a direction fails where S lies beyond the
    step function). Used by the envelope plot.

    Parameters
    ----------
    x : array_like, shape (nt,)
        g-load [g].
    dt : float
        Sample step [s].
    durations_s : array_like
        Durations [s].
    sign : float
        +1 for a *_plus direction, -1 for *_minus.

    Returns
    -------
    numpy.ndarray
        S(D) [g].
    """
    from .assessment import _sustained
    y = sign * np.asarray(x, dtype=float)
    out = []
    for d in np.asarray(durations_s, dtype=float):
        # windows inside the record only (no padding with the edge samples,
        # as the assessment's rules); nan for a duration longer than the record
        held = _sustained(y, int(max(1, round(d / dt))))
        out.append(np.max(held) if held.size else np.nan)
    return sign * np.asarray(out)

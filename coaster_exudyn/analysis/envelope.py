"""Acceleration-envelope check of chassis g-loads, per car and axis.

In the manner of ASTM F2291 and EN 13814-1 as practised (REFERENCE.md
section 4; the procedure below is practitioner practice, not a standard's
text): the g-loads are low-pass filtered with a 4-pole Butterworth filter at
5 Hz, run forward and backward (zero phase; the forward-backward magnitude is
the designed one squared, -6 dB at 5 Hz), on data sampled at >= 150 Hz;
excursions shorter than 200 ms are not assessed.

The limits are data, read from a TOML table (default:
``coaster_exudyn/data/acceleration_limits.toml``, ILLUSTRATIVE values that
the user must replace with the applicable standard's table). Per direction
(``z_plus``, ``z_minus``, ``y_plus``, ...) the envelope is a step function of
the excursion duration T: the allowed g-load is ``limits_g[i]`` for the
smallest ``durations_s[i] >= T``. Equivalently, with D_{-1} = min_duration:
an excursion beyond ``limits_g[i]`` may last at most ``durations_s[i-1]``;
a failure is an excursion beyond ``limits_g[0]`` lasting >= min_duration, or
beyond ``limits_g[i]`` (i >= 1) lasting longer than ``durations_s[i-1]``.
An excursion's length is its number of consecutive samples beyond the level
times the sample step.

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
from importlib import resources
from pathlib import Path

import numpy as np

from coaster_exudyn.analysis.filters import butterworth_lowpass
from coaster_exudyn.errors import InputError, read_toml

DIRECTIONS = ("x_plus", "x_minus", "y_plus", "y_minus", "z_plus", "z_minus")
_AXIS_OF = {d: "xyz".index(d[0]) for d in DIRECTIONS}
_ASSESSMENT_KEYS = {"lowpass_hz", "lowpass_order", "min_duration_s",
                    "min_sample_rate_hz"}
_DIRECTION_KEYS = {"description", "durations_s", "limits_g"}


def default_limits_path() -> Path:
    """Path of the shipped (illustrative) limits table."""
    return Path(str(resources.files("coaster_exudyn") / "data"
                    / "acceleration_limits.toml"))


@dataclass(frozen=True)
class DirectionLimit:
    """Envelope of one direction.

    Attributes
    ----------
    direction : str
        "x_plus", ..., "z_minus".
    durations_s : tuple of float
        Strictly increasing excursion durations [s]; the last may be inf.
    limits_g : tuple of float
        Allowed g-load for excursions up to the matching duration [g],
        signed like the direction, non-increasing in magnitude.
    description : str
    """

    direction: str
    durations_s: tuple
    limits_g: tuple
    description: str = ""

    @property
    def axis(self) -> int:
        """Car axis index 0, 1, 2 for x, y, z."""
        return _AXIS_OF[self.direction]

    @property
    def sign(self) -> float:
        """+1 for *_plus, -1 for *_minus."""
        return 1.0 if self.direction.endswith("plus") else -1.0


@dataclass(frozen=True)
class AccelerationLimits:
    """Limits table and assessment settings (see the module doc).

    Attributes
    ----------
    directions : tuple of DirectionLimit
    lowpass_hz : float
        Low-pass cutoff [Hz].
    lowpass_order : int
        Poles of the designed Butterworth filter.
    min_duration_s : float
        Excursions shorter than this are not assessed [s].
    min_sample_rate_hz : float
        Lowest accepted sample rate [Hz].
    source : str
        File the table came from.
    """

    directions: tuple
    lowpass_hz: float = 5.0
    lowpass_order: int = 4
    min_duration_s: float = 0.2
    min_sample_rate_hz: float = 150.0
    source: str = ""

    @classmethod
    def from_file(cls, path=None) -> "AccelerationLimits":
        """Read and validate a limits TOML table (default: the shipped one).

        Raises
        ------
        InputError
            Unknown key, missing key, non-monotone durations or limits,
            wrong sign; names the file and the key.
        """
        path = default_limits_path() if path is None else Path(path)
        data = read_toml(path, "limits table")
        return cls.from_dict(data, source=path)

    @classmethod
    def from_dict(cls, data: dict, source=None) -> "AccelerationLimits":
        """Validate a parsed table (same layout as the TOML file)."""
        src = "" if source is None else str(source)
        unknown = set(data) - {"assessment", "limits"}
        if unknown:
            raise InputError(f"unknown key(s) {sorted(unknown)}; expected "
                             f"'assessment' and 'limits'", source=src,
                             where=sorted(unknown)[0])
        assess = data.get("assessment", {})
        unknown = set(assess) - _ASSESSMENT_KEYS
        if unknown:
            key = sorted(unknown)[0]
            raise InputError(f"unknown key; expected one of "
                             f"{sorted(_ASSESSMENT_KEYS)}", source=src,
                             where=f"assessment.{key}")
        settings = {}
        for key, default, lo in (("lowpass_hz", 5.0, 0.0),
                                 ("min_duration_s", 0.2, 0.0),
                                 ("min_sample_rate_hz", 150.0, 0.0)):
            value = assess.get(key, default)
            if not (isinstance(value, (int, float)) and value > lo
                    and math.isfinite(value)):
                raise InputError(f"must be a finite number > {lo:g}, got "
                                 f"{value!r}", source=src,
                                 where=f"assessment.{key}")
            settings[key] = float(value)
        order = assess.get("lowpass_order", 4)
        if not (isinstance(order, int) and 1 <= order <= 10):
            raise InputError(f"must be an integer in [1, 10], got {order!r}",
                             source=src, where="assessment.lowpass_order")
        limits = data.get("limits", {})
        unknown = set(limits) - set(DIRECTIONS)
        if unknown:
            key = sorted(unknown)[0]
            raise InputError(f"unknown direction; expected one of "
                             f"{list(DIRECTIONS)}", source=src,
                             where=f"limits.{key}")
        if not limits:
            raise InputError("no directions given", source=src,
                             where="limits")
        dirs = []
        for name in DIRECTIONS:
            if name not in limits:
                continue
            entry = limits[name]
            where = f"limits.{name}"
            unknown = set(entry) - _DIRECTION_KEYS
            if unknown:
                raise InputError(f"unknown key; expected one of "
                                 f"{sorted(_DIRECTION_KEYS)}", source=src,
                                 where=f"{where}.{sorted(unknown)[0]}")
            for key in ("durations_s", "limits_g"):
                if key not in entry:
                    raise InputError("missing key", source=src,
                                     where=f"{where}.{key}")
            dur = np.asarray(entry["durations_s"], dtype=float)
            lim = np.asarray(entry["limits_g"], dtype=float)
            if dur.ndim != 1 or dur.size == 0 or dur.size != lim.size:
                raise InputError(f"durations_s and limits_g must be lists of "
                                 f"equal, non-zero length; got {dur.size} and "
                                 f"{lim.size}", source=src, where=where)
            if np.any(dur <= 0) or np.any(np.diff(dur) <= 0):
                raise InputError(f"durations must be > 0 and strictly "
                                 f"increasing, got {dur.tolist()}",
                                 source=src, where=f"{where}.durations_s")
            sign = 1.0 if name.endswith("plus") else -1.0
            if np.any(~np.isfinite(lim)) or np.any(sign * lim <= 0):
                raise InputError(f"limits must be finite and "
                                 f"{'> 0' if sign > 0 else '< 0'} for this "
                                 f"direction, got {lim.tolist()}",
                                 source=src, where=f"{where}.limits_g")
            if np.any(np.diff(sign * lim) > 0):
                raise InputError(f"limit magnitudes must not increase with "
                                 f"duration, got {lim.tolist()}", source=src,
                                 where=f"{where}.limits_g")
            dirs.append(DirectionLimit(name, tuple(dur.tolist()),
                                       tuple(lim.tolist()),
                                       str(entry.get("description", ""))))
        return cls(directions=tuple(dirs), lowpass_order=order, source=src,
                   **settings)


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
        Level of the first violated envelope step [g] (nan if passed).
    failed_duration_s : float
        Length of that excursion [s] (nan if passed).
    allowed_duration_s : float
        Longest excursion allowed beyond that level [s] (nan if passed).
    failure_time_s : float
        Start time of that excursion [s] (nan if passed).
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


def _check_direction(t, x, lim: DirectionLimit, min_duration_s, dt, car):
    sign = lim.sign
    peak = float(x[np.argmax(sign * x)])
    allowed = (min_duration_s,) + lim.durations_s[:-1]
    for i, (level, allow) in enumerate(zip(lim.limits_g, allowed)):
        starts, lengths = excursions(x, level, sign)
        dur = lengths * dt
        # first step: an excursion counts once it lasts >= min_duration;
        # later steps: allowed for "up to" the previous duration
        bad = dur >= allow - 1e-9 * dt if i == 0 else dur > allow + 1e-9 * dt
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            return EnvelopeRow(car, lim.direction, False, peak, level,
                               float(dur[k]), float(allow),
                               float(t[starts[k]]))
    return EnvelopeRow(car, lim.direction, True, peak)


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
        Default: the shipped illustrative table.
    filter_signal : bool, optional
        Apply the table's zero-phase Butterworth low pass first (default).

    Returns
    -------
    EnvelopeCheck

    Raises
    ------
    InputError
        Sample rate below the table's ``min_sample_rate_hz``, bad shapes.
    """
    from coaster_exudyn.analysis.psd import car_axes_array, resample_uniform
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
        au = butterworth_lowpass(au, limits.lowpass_hz, fs,
                                 order=limits.lowpass_order, axis=0)
    rows = []
    for car in range(acc.shape[1]):
        for lim in limits.directions:
            rows.append(_check_direction(tu, au[:, car, lim.axis], lim,
                                         limits.min_duration_s, dt, car + 1))
    return EnvelopeCheck(tuple(rows), tu, au, limits)


def sustained_level(x, dt: float, durations_s, sign: float = 1.0):
    """Largest level exceeded continuously for each duration.

    S(D) = sign * max_t min_{tau in [t, t+D]} sign*x(tau): the curve to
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
    from scipy.ndimage import minimum_filter1d
    y = sign * np.asarray(x, dtype=float)
    out = []
    for d in np.asarray(durations_s, dtype=float):
        n = int(min(max(1, round(d / dt)), y.size))
        out.append(np.max(minimum_filter1d(y, n, mode="nearest")))
    return sign * np.asarray(out)

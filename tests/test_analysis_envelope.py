"""Acceleration-envelope check: plateaus, spikes, table validation.

Updated with the limits file (issue 14): the shipped table now holds the
practised limit curves (linear between points, starting at the 0.2 s
assessment threshold) instead of illustrative step envelopes, and the low
pass runs once forward (as practised) instead of forward-backward; the
expected durations, levels and times below follow from those.
"""
import numpy as np
import pytest

from coaster_exudyn.analysis.envelope import (AccelerationLimits,
                                              check_acceleration_envelope,
                                              default_limits_path,
                                              sustained_level)
from coaster_exudyn.errors import InputError

FS = 200.0
T = np.arange(0.0, 40.0, 1.0 / FS)


def _ride(z_pulses=(), car_count=1):
    acc = np.zeros((T.size, car_count, 3))
    acc[:, :, 2] = 1.0
    for start, length, level in z_pulses:
        acc[(T >= start) & (T < start + length), 0, 2] = level
    return acc


LIMITS = AccelerationLimits.from_file()


def test_shipped_table_is_valid_and_not_the_standard():
    text = default_limits_path().read_text()
    assert "NOT the text" in text
    z_plus = [d for d in LIMITS.directions if d.direction == "z_plus"][0]
    # the curves start at the 0.2 s below which events are not assessed
    assert z_plus.limits_g[0] == 6.0 and z_plus.durations_s[0] == 0.2
    assert LIMITS.lowpass_hz == 5.0 and LIMITS.lowpass_order == 4
    assert LIMITS.min_duration_s == 0.2


def test_half_second_plateau_above_limit_fails():
    check = check_acceleration_envelope(T, _ride([(10.0, 0.5, 7.0)]), LIMITS)
    row = check.row(1, "z_plus")
    assert not row.passed and not check.passed
    assert row.failed_limit_g == 6.0
    # the single-pass 5 Hz filter overshoots the 7 g step by ~11 %: the worst
    # event is a slice above 7 g lasting just over the 0.2 s threshold, which
    # no duration allows (allowed_duration 0); its start is delayed by the
    # filter's group delay and the overshoot's rise (~0.3 s after 10 s)
    assert 0.2 <= row.failed_duration_s < 0.55 and row.allowed_duration_s == 0.0
    assert row.peak_g > 7.0
    assert 10.0 < row.failure_time_s < 10.4


def test_tenth_second_spike_above_limit_passes():
    check = check_acceleration_envelope(T, _ride([(10.0, 0.1, 7.0)]), LIMITS)
    assert check.row(1, "z_plus").passed
    assert check.passed


def test_unfiltered_spike_of_0p19_s_passes_0p2_s_fails():
    # without the low pass the excursion length is exact to one sample
    # (5 ms); 0.19 s is below the 0.2 s assessment threshold, 0.25 s above
    ok = check_acceleration_envelope(T, _ride([(10.0, 0.19, 7.0)]), LIMITS,
                                     filter_signal=False)
    bad = check_acceleration_envelope(T, _ride([(10.0, 0.25, 7.0)]), LIMITS,
                                      filter_signal=False)
    assert ok.row(1, "z_plus").passed
    assert not bad.row(1, "z_plus").passed


def test_duration_steps_of_the_envelope():
    # -1.3 g: within -1.5 g up to 4 s, then the curve rises linearly to -1.1 g
    # at 7 s and crosses -1.3 g at 5.5 s
    # (unfiltered: the filter's ringing after the step crosses the plateau
    # level and splits its slice, which would test the filter, not the curve)
    short = check_acceleration_envelope(T, _ride([(10.0, 5.0, -1.3)]), LIMITS, filter_signal=False)
    long = check_acceleration_envelope(T, _ride([(10.0, 6.5, -1.3)]), LIMITS, filter_signal=False)
    assert short.row(1, "z_minus").passed
    row = long.row(1, "z_minus")
    assert not row.passed
    # the -1.3 g slice lasts the 6.5 s plateau (one 5 ms sample of rounding);
    # allowed at that duration -1.5 + 0.4 (6.5 - 4) / 3 = -1.167 g
    assert row.failed_duration_s == pytest.approx(6.5, abs=0.006)
    assert row.failed_limit_g == pytest.approx(-1.5 + 0.4 * 2.5 / 3.0, abs=1e-3)
    # the linear curve crosses -1.3 g at 5.5 s (grid of 4.5 ms in _longest_allowed)
    assert row.allowed_duration_s == pytest.approx(5.5, abs=0.005)
    # 3.5 g: allowed up to 4.5 s (between 4 g at 4 s and 3 g at 5 s)
    assert check_acceleration_envelope(
        T, _ride([(5.0, 4.0, 3.5)]), LIMITS).row(1, "z_plus").passed
    assert not check_acceleration_envelope(
        T, _ride([(5.0, 5.0, 3.5)]), LIMITS).row(1, "z_plus").passed


def test_sustained_level_curve():
    x = _ride([(10.0, 2.0, 4.5)])[:, 0, 2]
    s = sustained_level(x, 1.0 / FS, [0.5, 1.9, 5.0])
    np.testing.assert_allclose(s, [4.5, 4.5, 1.0])


def test_to_csv(tmp_path):
    check = check_acceleration_envelope(T, _ride(car_count=2), LIMITS)
    lines = check.to_csv(tmp_path / "env.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 6
    assert lines[0].startswith("car,direction,passed")


def test_sample_rate_too_low():
    t = np.arange(0.0, 10.0, 0.01)
    with pytest.raises(InputError, match="150"):
        check_acceleration_envelope(t, np.ones((t.size, 1, 3)), LIMITS)


BASE = """
[assessment]
lowpass_hz = 5.0
[limits.z_plus]
durations_s = [1.0, 4.0]
limits_g = [6.0, 5.0]
"""


@pytest.mark.parametrize("replace,where", [
    (("lowpass_hz", "lowpas_hz"), "assessment.lowpas_hz"),
    (("[limits.z_plus]", "[limits.z_up]"), "limits.z_up"),
    (("limits_g =", "limit_g ="), "limits.z_plus.limit_g"),
    (("[1.0, 4.0]", "[4.0, 1.0]"), "limits.z_plus.durations_s"),
    (("[6.0, 5.0]", "[5.0, 6.0]"), "limits.z_plus.limits_g"),
    (("[6.0, 5.0]", "[-6.0, -5.0]"), "limits.z_plus.limits_g"),
])
def test_table_validation_names_file_and_key(tmp_path, replace, where):
    path = tmp_path / "limits.toml"
    path.write_text(BASE.replace(*replace))
    with pytest.raises(InputError) as info:
        AccelerationLimits.from_file(path)
    assert info.value.where == where
    assert info.value.source == str(path)
    assert str(path) in str(info.value)


def test_sustained_level_is_not_padded_at_the_record_end():
    # 4.5 g over the last 0.3 s: held 0.3 s inside the record, not 0.5 s (as
    # padding the record with its last sample made it before, issue 25)
    x = np.ones(T.size)
    x[-int(0.3 * FS):] = 4.5
    s = sustained_level(x, 1.0 / FS, [0.3, 0.5, 2 * T[-1]])
    assert s[0] == 4.5 and s[1] < 4.5 and np.isnan(s[2])

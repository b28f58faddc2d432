"""The NoLimits 2 telemetry reader, and the package's felt-g convention checked
against the g-forces NL2 recorded on a real ride (tests/data/SOURCES.md).

The known answer: the recording's own kinematics (view positions against the
time integrated from ds / v) differentiated twice, turned into a felt load by
``ideal.gloads.felt_gloads`` in the recorded car frame, must reproduce NL2's
recorded ``gforce`` columns (mapped to car axes by the reader).

Two things of NL2 had to be measured on the recording before the comparison
agrees (both inferred from the data, neither documented by NL2):

- NL2's ``speed`` is the train's speed along its track, while the position
  is the view, above the rails. Timing the steps of the view with that speed
  makes them too short in tight vertical curves (in the 7.8 m loop at record
  832 the unfiltered felt load comes out 5.7 g against 4.4 g recorded). A
  point ``SPEED_POINT_BELOW`` = 1.3 m below the view (car z) gives the best
  match of the g-loads in z (1.2 and 1.4 m are within 0.003 g RMS per axis
  of it) and, independently of the g-loads, nearly the most even time steps
  (the standard deviation of dt over the moving samples is 6.1 ms with the
  view itself, 2.92 ms at 1.3 m, the minimum 2.84 ms at 1.5 m; the
  recorder follows rendered frames at about 10 per second).
- NL2's recorded g is smoothed: a first-order low-pass of time constant
  ``TAU`` = 0.15 s applied to the kinematic load brings the RMS difference
  from (0.110, 0.062, 0.180) g to (0.064, 0.036, 0.039) g (x, y, z); 0.14 and
  0.16 s are within 0.004 g per axis of it. The comparison filters the kinematic load,
  never the recording.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from coaster_exudyn import G0
from coaster_exudyn.errors import InputError
from coaster_exudyn.ideal.gloads import felt_gloads
from coaster_exudyn.tracks.nl2 import TELEMETRY_COLUMNS, read_nl2_telemetry

RECORDING = Path(__file__).resolve().parent / "data" / "nl2_telemetry_ride_recording.csv"
HEADER = ",".join(f'"{c}"' for c in TELEMETRY_COLUMNS)
SPEED_POINT_BELOW = 1.3     # [m], the view above the point that moves at the recorded speed
TAU = 0.15                  # [s], NL2's smoothing of the recorded g (fitted, see module doc)

# the view looking along NL2 +Z (world x), upright: a half turn about NL2 Y,
# since the view's -Z is forward; quaternion (x, y, z, w)
Q_FORWARD = (0.0, 1.0, 0.0, 0.0)


def _row(i, pos, q=Q_FORWARD, speed=5.0, g=(0.0, 1.0, 0.0)):
    return ",".join(str(x) for x in (i, *pos, *q, speed, *g))


def _write(tmp_path, rows, header=HEADER):
    p = tmp_path / "rec.csv"
    p.write_text("\n".join([header] + rows) + "\n")
    return p


def _straight(n=8, step=0.5, speed=5.0):
    """A straight along NL2 +Z, 2 m high, at constant speed (dt = step / speed)."""
    return [_row(i, (0.0, 2.0, i * step), speed=speed) for i in range(n)]


def _kinematic_felt(tel, k=3):
    """felt_gloads of the recorded point from its positions against tel.t
    (an interpolating spline: the positions are single precision, ~1e-5 m,
    which over steps of ~0.1 s is ~1e-3 m/s^2, 1e-4 g)."""
    acc = make_interp_spline(tel.t, tel.position, k=k)(tel.t, 2)
    return acc, felt_gloads(tel.rotation, acc)


def _lowpass(t, u, tau):
    """First-order low-pass y' = (u - y) / tau, exact for u linear between
    the (irregular) samples, started at u[0]."""
    y = np.empty_like(u)
    y[0] = u[0]
    for i in range(1, len(t)):
        h = t[i] - t[i - 1]
        if h <= 0:
            y[i] = y[i - 1]
            continue
        e = np.exp(-h / tau)
        y[i] = e * y[i - 1] + u[i] - e * u[i - 1] - (u[i] - u[i - 1]) * (tau / h) * (1 - e)
    return y


def _rms(d):
    return np.sqrt(np.mean(d**2, axis=0))


# --- the reader on hand-written files ---------------------------------------------------

def test_straight_at_constant_speed(tmp_path):
    tel = read_nl2_telemetry(_write(tmp_path, _straight()))
    np.testing.assert_array_equal(tel.record, np.arange(8))
    # NL2 (X, Y, Z) -> world (Z, X, Y)
    np.testing.assert_allclose(tel.position[3], [1.5, 0.0, 2.0], atol=1e-12)
    # the view looking along NL2 +Z is the car along world x, upright
    np.testing.assert_allclose(tel.rotation, np.broadcast_to(np.eye(3), (8, 3, 3)), atol=1e-12)
    np.testing.assert_allclose(tel.s, 0.5 * np.arange(8), atol=1e-12)
    np.testing.assert_allclose(tel.t, 0.1 * np.arange(8), atol=1e-12)
    # recorded gforce_y = 1 (NL2 up) is car z
    np.testing.assert_allclose(tel.gforce, np.broadcast_to([0.0, 0.0, 1.0], (8, 3)))
    # and the package's felt load from the kinematics is the same (0, 0, 1)
    acc, felt = _kinematic_felt(tel)
    np.testing.assert_allclose(acc, 0.0, atol=1e-9)
    np.testing.assert_allclose(felt, tel.gforce, atol=1e-10)
    assert tel.source == str(tmp_path / "rec.csv")


def test_gforce_and_yaw_mapping(tmp_path):
    """gforce (x, y, z)_nl2 = (left, up, forward) -> car (z, x, y); the view
    turned 90 deg to NL2 +X (world y, left) is the car yawed +90 deg."""
    c = s = np.sqrt(0.5)
    # view -Z onto NL2 +X: a rotation of -90 deg about NL2 Y
    q = (0.0, -s, 0.0, c)
    rows = [_row(i, (0.5 * i, 2.0, 0.0), q=q, g=(0.1, 0.9, -0.2)) for i in range(4)]
    tel = read_nl2_telemetry(_write(tmp_path, rows))
    np.testing.assert_allclose(tel.gforce[0], [-0.2, 0.1, 0.9], atol=1e-12)
    yaw90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(tel.rotation[0], yaw90, atol=1e-12)
    np.testing.assert_allclose(tel.rotation[0][:, 0] @ (tel.position[1] - tel.position[0]), 0.5,
                               atol=1e-12)


def test_time_from_rest_at_constant_acceleration(tmp_path):
    """v = 0 at the first sample: dt = ds / mean(v) is exact for constant
    acceleration, so the time comes back exactly."""
    acc, t = 2.0, 0.1 * np.arange(6)
    rows = [_row(i, (0.0, 2.0, 0.5 * acc * ti**2), speed=acc * ti) for i, ti in enumerate(t)]
    tel = read_nl2_telemetry(_write(tmp_path, rows))
    np.testing.assert_allclose(tel.t, t, atol=1e-12)
    _, felt = _kinematic_felt(tel)
    np.testing.assert_allclose(felt, np.broadcast_to([acc / G0, 0.0, 1.0], (6, 3)), atol=1e-9)


def test_speed_point_on_a_straight_changes_nothing(tmp_path):
    p = _write(tmp_path, _straight())
    a, b = read_nl2_telemetry(p), read_nl2_telemetry(p, speed_point=(0.3, -0.2, -1.3))
    np.testing.assert_allclose(a.t, b.t, atol=1e-12)
    with pytest.raises(InputError, match="speed_point"):
        read_nl2_telemetry(p, speed_point=(0.0, 1.0))


def test_missing_column(tmp_path):
    header = HEADER.replace(',"rotation_quaternion_w"', "")
    rows = [",".join(r.split(",")[:7] + r.split(",")[8:]) for r in _straight()]
    with pytest.raises(InputError, match="missing columns rotation_quaternion_w") as exc:
        read_nl2_telemetry(_write(tmp_path, rows, header))
    assert exc.value.where == "row 1 (header)"
    assert exc.value.source == str(tmp_path / "rec.csv")


@pytest.mark.parametrize("bad", ["nan", "inf", "abc"])
def test_non_finite_value(tmp_path, bad):
    rows = _straight()
    rows[2] = rows[2].replace("5.0", bad, 1)                # the speed of data row 3
    with pytest.raises(InputError, match="speed") as exc:
        read_nl2_telemetry(_write(tmp_path, rows))
    assert exc.value.where == "row 4"       # header is row 1, data row 3 is file row 4


def test_non_unit_quaternion(tmp_path):
    rows = _straight()
    rows[4] = _row(4, (0.0, 2.0, 2.0), q=(0.0, 1.01, 0.0, 0.0))
    with pytest.raises(InputError, match="norm 1.01") as exc:
        read_nl2_telemetry(_write(tmp_path, rows))
    assert exc.value.where == "row 6"


def test_negative_speed(tmp_path):
    rows = _straight()
    rows[1] = _row(1, (0.0, 2.0, 0.5), speed=-1.0)
    with pytest.raises(InputError, match=">= 0") as exc:
        read_nl2_telemetry(_write(tmp_path, rows))
    assert exc.value.where == "row 3"


def test_motion_without_speed(tmp_path):
    rows = _straight()
    rows[2] = _row(2, (0.0, 2.0, 1.0), speed=0.0)
    rows[3] = _row(3, (0.0, 2.0, 1.5), speed=0.0)
    with pytest.raises(InputError, match="undefined") as exc:
        read_nl2_telemetry(_write(tmp_path, rows))
    assert exc.value.where == "row 5"       # the step from data row 3 to data row 4


def test_standing_still_takes_no_time(tmp_path):
    rows = [_row(i, (0.0, 2.0, 0.0), speed=0.0) for i in range(3)] + [
        _row(3, (0.0, 2.0, 0.05), speed=1.0)]
    tel = read_nl2_telemetry(_write(tmp_path, rows))
    np.testing.assert_allclose(tel.t, [0.0, 0.0, 0.0, 0.1], atol=1e-12)


def test_standing_train_jitter_takes_no_time(tmp_path):
    # a standing train whose float32 position jitters by 2e-5 m (below STOP_DS)
    rows = [_row(0, (0.0, 2.0, 0.0), speed=0.0), _row(1, (0.0, 2.0, 2e-5), speed=0.0),
            _row(2, (0.0, 2.0, 0.05), speed=1.0)]
    tel = read_nl2_telemetry(_write(tmp_path, rows))
    np.testing.assert_allclose(tel.t, [0.0, 0.0, (0.05 - 2e-5) / 0.5], atol=1e-9)


def test_record_numbers_must_be_integers(tmp_path):
    rows = _straight()
    rows[3] = "3.5" + rows[3][1:]
    with pytest.raises(InputError, match="integer") as exc:
        read_nl2_telemetry(_write(tmp_path, rows))
    assert exc.value.where == "row 5"


@pytest.mark.parametrize("bad", ["abc", (0.0, 1.0), (0.0, float("nan"), 0.0)])
def test_speed_point_is_checked(tmp_path, bad):
    with pytest.raises(InputError, match="speed_point"):
        read_nl2_telemetry(_write(tmp_path, _straight()), speed_point=bad)


def test_too_few_rows(tmp_path):
    with pytest.raises(InputError, match="at least 2"):
        read_nl2_telemetry(_write(tmp_path, _straight(n=1)))


# --- the recording ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def ride():
    tel = read_nl2_telemetry(RECORDING, speed_point=(0.0, 0.0, -SPEED_POINT_BELOW))
    acc, felt = _kinematic_felt(tel)
    return tel, acc, felt


def test_recording_reads():
    tel = read_nl2_telemetry(RECORDING)
    assert len(tel.record) == 1438
    np.testing.assert_array_equal(tel.record, np.arange(1438))
    # SOURCES.md: 1194.93 m of polyline, about 141 s from ds / v of the view
    assert tel.s[-1] == pytest.approx(1194.93, abs=0.01)
    assert tel.t[-1] == pytest.approx(141.2, abs=0.1)
    # car x along the motion (SOURCES.md: 0.998 for the view's -Z)
    step = np.diff(tel.position, axis=0)
    step /= np.linalg.norm(step, axis=1, keepdims=True)
    assert np.mean(np.sum(tel.rotation[:-1, :, 0] * step, 1)) > 0.99
    # 115 samples upside down (SOURCES.md)
    assert np.sum(tel.rotation[:, 2, 2] < 0) == 115
    # record 1, the first moving sample (0.157 m/s): gravity along car z,
    # the launch's 0.028 g along car x (longitudinal), nothing lateral
    assert tel.gforce[1, 2] == pytest.approx(1.0, abs=1e-4)
    assert abs(tel.gforce[1, 1]) < 2e-3
    assert tel.gforce[1, 0] == pytest.approx(0.028, abs=1e-3)


def test_constant_speed_lift_matches_gravity_in_car_axes(ride):
    """On the longest run at constant speed (records 103-563: the station
    exit and the chain lift at 8 km/h, 2.2222 m/s) the felt load is gravity
    turned into the pitched car frame plus small curve loads. Measured RMS
    difference (x, y, z): (0.0025, 0.00002, 0.0007) g filtered, max (0.018,
    0.0001, 0.004) g; unfiltered RMS (0.0097, 0.00004, 0.0023) g. Tolerance
    0.01 g RMS per axis: four times the largest filtered RMS. With gravity's
    sign flipped the RMS difference is (0.87, 0.003, 1.80) g; with the car's
    x and y swapped (0.44, 0.44, 0.0007) g."""
    tel, acc, felt = ride
    v = tel.speed
    const = np.abs(np.diff(v)) < 1e-6
    # the longest run of equal speeds
    edges = np.flatnonzero(np.diff(np.concatenate([[0], const.astype(int), [0]])))
    starts, ends = edges[::2], edges[1::2]
    j = int(np.argmax(ends - starts))
    run = slice(starts[j], ends[j] + 1)
    assert (run.start, run.stop) == (103, 564)
    assert v[run][0] == pytest.approx(2.2222, abs=1e-4)
    d = _lowpass(tel.t, felt, TAU)[run] - tel.gforce[run]
    assert np.all(_rms(d) < 0.01), _rms(d)
    flipped = felt_gloads(tel.rotation, acc - [0.0, 0.0, 2 * G0])
    dw = _lowpass(tel.t, flipped, TAU)[run] - tel.gforce[run]
    assert _rms(dw)[2] > 1.5


def test_whole_ride_matches_recorded_gforce(ride):
    """Every moving sample (record 0 has gforce (0, 0, 0), before NL2's first
    physics step, and is left out).

    Measured (x, y, z) [g]: RMS (0.064, 0.036, 0.039), max (0.44, 0.22,
    0.28). The largest x difference is at record 1, the first moving sample:
    the tyres accelerate the car at 0.47 g from rest, NL2's recorded x rises
    over records 1-4 (0.03, 0.21, 0.38, 0.47 g) as a smoothing started from
    0 g would, while this test's filter starts at the kinematic load. y and
    z peak at records 975 and 918, in fast curves (around 918 the recorded z
    changes by 0.5-0.6 g from one sample to the next, 0.1 s apart).
    Tolerances: RMS (0.08, 0.05, 0.05) g and max (0.55, 0.3, 0.35) g, 25-40 %
    above the measured, far below a wrong convention. Measured RMS with a
    wrong convention, each against those tolerances (the test checks that
    each exceeds three times the RMS tolerance in some axis):

    - gravity's sign flipped: (0.79, 0.70, 1.69) g;
    - R instead of R^T (world axes for car axes): (0.62, 0.66, 1.00) g;
    - car x and y swapped: (0.33, 0.32, 0.039) g; y and z: (0.064, 1.46, 1.46) g;
    - lateral mirrored (y -> -y): y 0.28 g; longitudinal mirrored: x 0.63 g;
    - the gforce columns read in the quaternion's view frame (x right, z
      backward) instead of NL2's named axes: (0.63, 0.28, 0.039) g.
    """
    tel, acc, felt = ride
    moving = slice(1, None)
    rms_tol = np.array([0.08, 0.05, 0.05])
    max_tol = np.array([0.55, 0.3, 0.35])

    def diff(f, g=tel.gforce):
        return (_lowpass(tel.t, f, TAU) - g)[moving]

    d = diff(felt)
    assert np.all(_rms(d) < rms_tol), _rms(d)
    assert np.all(np.max(np.abs(d), axis=0) < max_tol), np.max(np.abs(d), axis=0)

    wrong = {
        "gravity flipped": diff(felt_gloads(tel.rotation, acc - [0.0, 0.0, 2 * G0])),
        "R for R^T": diff(felt_gloads(np.swapaxes(tel.rotation, 1, 2), acc)),
        "x <-> y": diff(felt[:, [1, 0, 2]]),
        "y <-> z": diff(felt[:, [0, 2, 1]]),
        "y mirrored": diff(felt * [1.0, -1.0, 1.0]),
        "x mirrored": diff(felt * [-1.0, 1.0, 1.0]),
        "view-frame gforce": diff(felt, tel.gforce * [-1.0, -1.0, 1.0]),
    }
    for name, dw in wrong.items():
        assert np.any(_rms(dw) > 3 * rms_tol), (name, _rms(dw))

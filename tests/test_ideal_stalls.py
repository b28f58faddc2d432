"""Stalls anywhere on the track (issue 25): the ideal ride, the point mass and
``coaster-exudyn track`` report a train that stops in the middle of a track,
even where a drive further on would set it moving again."""
import numpy as np
import pytest

from coaster_exudyn import G0
from coaster_exudyn.cli import main
from coaster_exudyn.ideal import simulate_ride
from coaster_exudyn.ideal.ride_laws import STALL_SPEED
from coaster_exudyn.tracks import Track
from coaster_exudyn.tracks.pointmass import point_mass_ride, ride_stall

from test_ideal_dynamics import short_car_train

# an open track: a platform whose tyres set 3 m/s, a hill of 8.9 m that 3 m/s
# cannot climb (v^2 / 2 g = 0.46 m), and a station drive beyond the hill that
# sets a stopped point mass moving again (the old check, "speed 0 to the end",
# did not fire on it)
HILL = """
name = "stall_hill"
closed = false
[start]
position = [0.0, 0.0, 0.0]
heading_deg = 0.0
[[elements]]
type = "straight"
name = "platform"
length = 20.0
[[elements]]
type = "straight"
name = "run"
length = 10.0
[[elements]]
type = "valley"
name = "climb"
radius = 20.0
angle_deg = 20.0
transition = 4.0
[[elements]]
type = "straight"
name = "slope"
length = 15.0
[[elements]]
type = "crest"
name = "hill"
radius = 20.0
angle_deg = 40.0
transition = 4.0
[[elements]]
type = "straight"
name = "down"
length = 15.0
[[elements]]
type = "valley"
name = "dip"
radius = 20.0
angle_deg = 20.0
transition = 4.0
[[elements]]
type = "straight"
name = "far"
length = 40.0
[[drive]]
kind = "station"
name = "platform"
element = "platform"
speed = 3.0
force = 10000.0
[[drive]]
kind = "station"
name = "far_station"
element = "far"
speed = 2.0
force = 10000.0
"""


@pytest.fixture(scope="module")
def hill_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("stall") / "hill.toml"
    path.write_text(HILL)
    return path


@pytest.fixture(scope="module")
def hill(hill_file):
    return Track.from_file(hill_file)


def test_point_mass_stall_in_the_middle_is_found(hill):
    ride = point_mass_ride(hill, v0=1.0)
    assert ride.v[-1] > 1.0            # the far station sets it moving again
    s_stop = ride_stall(ride, hill)
    assert s_stop is not None
    # the tyres set 3 m/s; frictionless, the mass stops where the centerline
    # has risen v^2 / (2 g); the profile is sampled every 0.25 m
    s_climb = float(ride.s[np.argmax(hill.elevation(ride.s) >= 3.0 ** 2 / (2 * G0))])
    assert abs(s_stop - s_climb) <= 0.25
    assert hill.element_at(s_stop) == "climb"


def test_track_command_warns_and_exits_1(hill_file, tmp_path, capsys):
    rc = main(["track", str(hill_file), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 1
    assert "stalls" in err and "element 'climb'" in err and "s = 36." in err


def test_ideal_ride_stalls_mid_track_with_where_and_why(hill):
    from coaster_exudyn.train import Train
    from conftest import ROOT

    train = Train.from_file(ROOT / "models" / "default.toml")
    ride = simulate_ride(hill, train, s_start=15.0, v_start=0.0, s_end=hill.length,
                         on_stall="flag")
    assert ride.stalled and ride.s_z[-1] == pytest.approx(ride.stall_s)
    pm = ride_stall(point_mass_ride(hill, v0=1.0), hill)
    # the front axle stops ahead of where a point mass would: it leads the
    # train's centre of mass (about half the 10 m train), while the losses
    # shorten the climb (measured 1.3 m ahead)
    assert pm < ride.stall_s < pm + 3.0
    assert "stalled" in ride.message and "element 'climb'" in ride.message
    assert abs(ride.v[-1]) <= STALL_SPEED + 1e-9
    # the reason is computed once, by the ride: the message ends with it and
    # the scenario's stall line quotes it
    from coaster_exudyn.app.scenario_run import stall_text
    from coaster_exudyn.tracks.pointmass import stall_reason
    assert ride.stall_reason == stall_reason(hill, ride.stall_s)
    assert ride.message.endswith("; " + ride.stall_reason)
    assert stall_text(ride) == (f"the ideal ride stalls at t = {ride.stall_t:.2f} s: "
                                f"{ride.stall_reason}")


def test_a_start_at_rest_that_never_breaks_away_gives_its_reason_beside_the_message(hill):
    # at rest on the level platform, no drive under the train's start: a
    # stall at t = 0 with a message of its own and the track's reason beside
    ride = simulate_ride(hill, short_car_train(), s_start=25.0, v_start=0.0, s_end=hill.length,
                         drives=False, on_stall="flag")
    assert ride.stalled and ride.stall_t == 0.0 and "nothing moves it" in ride.message
    assert "element 'run'" in ride.stall_reason and ride.stall_reason not in ride.message
    from coaster_exudyn.app.scenario_run import stall_text
    assert stall_text(ride).endswith(ride.stall_reason)


def test_conservative_chain_stalls_where_its_energy_is_spent(hill):
    train = short_car_train()
    s0, v0 = 22.0, 3.0
    ride = simulate_ride(hill, train, s_start=s0, v_start=v0, s_end=hill.length,
                         drives=False, drag=False, rolling_resistance=False, on_stall="flag")
    assert ride.stalled
    offsets = np.arange(train.n_cars + 1) * 0.1
    z_mean = np.mean([hill.elevation(ride.stall_s - d) for d in offsets])
    # all of 1/2 v0^2 but the 1/2 STALL_SPEED^2 left at the stop is height;
    # chord against arc of the 0.1 m cars (1e-6 m) and the ODE tolerance
    assert z_mean == pytest.approx((v0 ** 2 - STALL_SPEED ** 2) / (2 * G0), abs=1e-5)


def test_a_train_that_creeps_to_rest_on_the_level_stalls():
    """Rolling resistance on the level slows the train to v -> 0 without a
    roll-back (the smoothed sign makes the approach asymptotic): it used to
    run to t_end without a stall."""
    track = Track.straight(100.0)
    train = short_car_train()
    ride = simulate_ride(track, train, s_start=10.0, v_start=1.0, t_end=200.0, drives=False,
                         drag=False, on_stall="flag")
    assert ride.stalled and ride.t[-1] < 10.0
    # constant deceleration a[0] above 3 SPEED_EPS; the smoothed sign below
    # that (down to 76 % of the force at the stall speed) adds at most 0.5 mm
    d = (1.0 - STALL_SPEED ** 2) / (2.0 * abs(ride.a[0]))
    assert ride.stall_s == pytest.approx(10.0 + d, abs=1e-3)


def test_a_stop_at_a_terminus_is_not_a_stall():
    track = Track.straight(60.0)
    from dataclasses import replace

    from coaster_exudyn.tracks.drives import DriveSection
    track = replace(track, drives=(DriveSection("brake", 40.0, 60.0, 0.0, 2e4, "end"),))
    ride = point_mass_ride(track, v0=3.0)
    assert ride.v[-1] < STALL_SPEED and ride_stall(ride, track) is None
    flagged = simulate_ride(track, short_car_train(), s_start=20.0, v_start=3.0,
                            s_end=track.length, drag=False, rolling_resistance=False)
    assert not flagged.stalled and "stopped by the brake section 'end'" in flagged.message
    assert flagged.stall_reason == ""

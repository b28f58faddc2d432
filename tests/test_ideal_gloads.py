"""Rigid-train g-loads, the ride figure and the ``ideal`` command."""

import numpy as np

from coaster_exudyn import G0, cli
from coaster_exudyn.ideal import rigid_train_gloads, simulate_ride, solve_kinematics
from coaster_exudyn.plotting.ride_plots import plot_ideal_ride
from coaster_exudyn.tracks import Track

from conftest import ROOT, track_from_file



def highest_point(track):
    s = track.stations(0.25)
    return float(s[np.argmax(track.elevation(s))])


def _coast(track, train, s0, v0, t_end):
    return simulate_ride(track, train, s_start=s0, v_start=v0, t_end=t_end, drives=False,
                         drag=False, rolling_resistance=False)


def test_level_straight_at_constant_speed_feels_one_g_up(train):
    track = Track.straight(200.0)
    ride = _coast(track, train, 20.0, 10.0, 5.0)
    t, acc = rigid_train_gloads((track, train), ride)
    assert acc.shape == (len(t), train.n_cars, 3)
    # level and straight: no acceleration at all, only gravity felt as +1 g up;
    # 1e-7 g allows the rounding of M'(s) (~1e-9 kg/m) in the ODE
    np.testing.assert_allclose(acc, np.broadcast_to([0.0, 0.0, 1.0], acc.shape), atol=1e-7)


def test_flat_circle_lateral_load_is_centripetal(train):
    R, v = 30.0, 10.0
    track = Track.circle(R)
    ride = _coast(track, train, 0.0, v, 3.0)
    # level circle: M(s) constant, so the speed stays v
    np.testing.assert_allclose(ride.v, v, rtol=1e-9)
    t, acc = rigid_train_gloads((track, train), ride)
    # the car CMs run on circles of radius R (1 +- 1e-3) (CM 0.6 m ahead of p_c):
    # lateral felt load v^2 / (R g0) to 0.5 %; left turn -> +y; vertical exactly 1
    np.testing.assert_allclose(acc[:, :, 1], v * v / (R * G0), rtol=5e-3)
    np.testing.assert_allclose(acc[:, :, 2], 1.0, atol=1e-9)


def test_interpolated_kinematics_matches_exact(train):
    track = track_from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, train, s_start=highest_point(track), v_start=4.0, t_end=12.0,
                         drives=False, drag=False, rolling_resistance=False)
    grid = np.linspace(0.0, track.length, int(track.length / 0.25) + 1)
    kin = solve_kinematics(track, train, grid)
    _, exact = rigid_train_gloads((track, train), ride)
    _, interp = rigid_train_gloads(kin, ride)
    err = np.abs(exact - interp).max(axis=(1, 2))
    # cubic splines on a 0.25 m grid: O(h^4) where the kinematics is smooth ...
    assert np.median(err) < 1e-5
    # ... but the track frame's angular rate is only C1, so the g-loads have
    # kinks (clothoid ends) where a spline overshoots by a few 1e-2 g at 26 m/s
    assert err.max() < 0.05


def test_plot_and_cli_write_files(tmp_path, train):
    track = track_from_file(ROOT / "tracks" / "demo.toml")
    ride = simulate_ride(track, train, s_start=highest_point(track), v_start=4.0, t_end=4.0,
                         drives=False, drag=False, rolling_resistance=False)
    path = plot_ideal_ride(ride, rigid_train_gloads((track, train), ride), tmp_path / "r.png")
    assert path.stat().st_size > 10_000
    out = tmp_path / "cli"
    rc = cli.main(["ideal", str(ROOT / "tracks" / "demo.toml"), "--train",
                   str(ROOT / "models" / "default.toml"), "--out", str(out), "--t-end", "8"])
    assert rc == 0
    for name in ("ideal_ride.npz", "summary.json", "ideal_ride.png"):
        assert (out / name).exists()
    data = np.load(out / "ideal_ride.npz")
    assert data["gloads"].shape[1:] == (train.n_cars, 3)

"""Ideal one-DOF ride dynamics: invariants, point-mass limit, drives, stalls."""
import tomllib

import numpy as np
import pytest

from coaster_exudyn import G0
from coaster_exudyn.errors import InputError, SimulationError
from coaster_exudyn.ideal import simulate_ride
from coaster_exudyn.ideal.dynamics import tabulate
from coaster_exudyn.tracks import Track
from coaster_exudyn.train import Train

from conftest import ROOT



@pytest.fixture(scope="module")
def demo_tables(demo_track, train):
    return tabulate(demo_track, train)


def highest_point(track):
    s = track.stations(0.25)
    return float(s[np.argmax(track.elevation(s))])


def short_car_train(n_cars=3, car_mass=500.0, hitch=0.05):
    """Cars of 0.1 m with all mass in the centerline points p_c (negligible
    bogies, wheels and rotational inertia): a chain of point masses."""
    data = tomllib.loads((ROOT / "models" / "default.toml").read_text())
    tiny = [[1e-9, 0, 0], [0, 1e-9, 0], [0, 0, 1e-9]]
    data["train"].update(name="short", n_cars=n_cars)
    data["front_axle"].update(mass=car_mass, com=[0.0, 0.0, 0.0], inertia=tiny,
                              rear_hitch=[-hitch, 0.0, 0.0])
    data["car"].update(chassis_mass=car_mass, rider_count=0, com=[0.0, 0.0, 0.0],
                       inertia=tiny, front_hitch=[hitch, 0.0, 0.0], rear_hitch=[-hitch, 0.0, 0.0])
    for side in ("left", "right"):
        data["bogie_types"][side].update(mass=1e-9, com=[0.0, 0.0, 0.0], inertia=tiny)
    for w in data["wheel_types"].values():
        w.update(mass=1e-9, polar_inertia=1e-12, transverse_inertia=1e-12)
    return Train.from_dict(data, "short-car test train")


def test_no_dissipation_conserves_energy_over_full_lap(demo_track, train, demo_tables):
    # from the lift top (highest point) with 4 m/s once round the closed
    # circuit, through the seam, everything non-conservative off
    s0 = highest_point(demo_track)
    ride = simulate_ride(demo_track, train, s_start=s0, v_start=4.0, laps=1,
                         drives=False, drag=False, rolling_resistance=False,
                         tables=demo_tables)
    assert not ride.stalled
    assert ride.s_z[-1] == pytest.approx(s0 + demo_track.length, abs=1e-6)
    E = ride.kinetic + ride.potential
    # the ODE uses the derivative of the same Hermite splines it reports, so
    # only the integration error remains: the default DOP853 tolerances
    # (rtol 1e-11) give 1e-7 .. 4e-7 on this lap (measured)
    assert np.abs(E - E[0]).max() / ride.kinetic.max() <= 1e-6
    assert np.all(ride.dissipated == 0.0) and np.all(ride.drive_work == 0.0)


def test_short_cars_move_like_point_mass_through_loop():
    track = Track.loop(6.0, shape="clothoid")
    train = short_car_train()
    s0, v0 = 5.0, 20.0
    ride = simulate_ride(track, train, s_start=s0, v_start=v0, s_end=track.length - 1.0,
                         drives=False, drag=False, rolling_resistance=False)
    assert not ride.stalled
    # mass-averaged height of the four point masses 0.1 m apart along the chord
    offsets = np.arange(train.n_cars + 1) * 0.1

    def z_mean(s):
        return np.mean([track.elevation(s - d) for d in offsets], axis=0)

    dh = z_mean(s0) - z_mean(ride.s_z)
    expected = np.sqrt(v0 ** 2 + 2 * G0 * dh)
    assert dh.min() < -10.0          # the ride really went over the loop
    # chord vs arc of 0.1 m (1e-6 m), 1e-9 kg parts and the ODE tolerance
    np.testing.assert_allclose(ride.v, expected, atol=1e-4)


def test_energy_balance_with_drives_drag_and_rolling(demo_track, train, demo_tables):
    ride = simulate_ride(demo_track, train, s_start=20.0, v_start=0.0, t_end=45.0,
                         tables=demo_tables, on_stall="flag")
    bal = ride.energy_balance
    # dissipation and drive work are ODE states: the balance holds to the tolerance
    assert np.abs(bal - bal[0]).max() <= 1e-6 * np.abs(ride.potential).max()
    assert np.all(np.diff(ride.dissipated) >= -1e-9)
    # the lift chain holds the train just below its chain speed on the straight
    # part of the lift (regularization band 0.2 m/s, load ~30 % of the chain force)
    lift = next(d for d in demo_track.drives if d.kind == "lift")
    on = (ride.s_z > lift.s_start + 20.0) & (ride.s_z < lift.s_end - 20.0)
    assert on.sum() > 100
    assert np.all(ride.v[on] <= lift.speed + 1e-9) and np.all(ride.v[on] > lift.speed - 0.2)


def test_stall_is_reported_with_position(demo_track, train, demo_tables):
    kw = dict(s_start=20.0, v_start=2.0, t_end=60.0, drives=False, tables=demo_tables)
    with pytest.raises(SimulationError) as err:
        simulate_ride(demo_track, train, **kw)
    assert "stalled" in str(err.value) and "s_z =" in str(err.value)
    ride = err.value.partial_result
    assert ride.stalled
    # 2 m/s climbs about v^2/(2 g) = 0.2 m up the lift before rolling back
    lift = next(d for d in demo_track.drives if d.kind == "lift")
    assert lift.s_start < ride.stall_s < lift.s_end
    flagged = simulate_ride(demo_track, train, on_stall="flag", **kw)
    assert flagged.stalled and flagged.stall_s == pytest.approx(ride.stall_s)


def test_interpolant_is_smooth_and_consistent(demo_track, train, demo_tables):
    ride = simulate_ride(demo_track, train, s_start=20.0, v_start=0.0, t_end=10.0,
                         tables=demo_tables)
    s, v, a = ride.at(ride.t)
    np.testing.assert_allclose(s, ride.s_z, atol=1e-12)   # interpolates the samples
    np.testing.assert_allclose(v, ride.v, atol=1e-12)
    # C1 (indeed C2) across knots: left and right limits agree
    knots = ride.t[1:-1:50]
    for eps in (1e-9,):
        sl, vl, al = ride.at(knots - eps)
        sr, vr, ar = ride.at(knots + eps)
        assert np.abs(vl - vr).max() < 1e-6 and np.abs(al - ar).max() < 1e-5


def test_bad_arguments():
    track = Track.straight(50.0)
    train = short_car_train()
    with pytest.raises(InputError):
        simulate_ride(track, train, s_start=0.0, v_start=1.0, t_end=1.0)  # train off the track
    with pytest.raises(InputError):
        simulate_ride(track, train, s_start=10.0, v_start=1.0)            # no end given
    with pytest.raises(InputError):
        simulate_ride(track, train, s_start=10.0, v_start=1.0, laps=1)    # open track laps
    with pytest.raises(InputError, match="s_end"):
        simulate_ride(track, train, s_start=20.0, v_start=1.0, s_end=20.0)  # never reached
    with pytest.raises(InputError, match="t_end"):
        simulate_ride(track, train, s_start=20.0, v_start=1.0, t_end=0.0)
    circle = Track.circle(radius=30.0)
    for laps in (0.0, -1.0):       # would run to the 1e5 s horizon (reported by a user)
        with pytest.raises(InputError, match="laps"):
            simulate_ride(circle, train, s_start=0.0, v_start=1.0, laps=laps)


def test_a_train_at_rest_that_nothing_moves_has_stalled_at_its_start():
    """On the level without a drive a train at v = 0 stays there: no stop
    event would ever end the run (it ran to the 1e5 s horizon with s_end
    given, reported by a user). It is a stall at t = 0."""
    track = Track.straight(50.0)
    train = short_car_train()
    ride = simulate_ride(track, train, s_start=20.0, v_start=0.0, s_end=40.0, on_stall="flag")
    assert ride.stalled and ride.stall_t == 0.0 and ride.stall_s == 20.0
    assert "at rest" in ride.message and ride.t[-1] < 0.1
    with pytest.raises(SimulationError, match="at rest"):
        simulate_ride(track, train, s_start=20.0, v_start=0.0, t_end=5.0)
    # moving, the same train coasts and reaches its end
    moving = simulate_ride(track, train, s_start=20.0, v_start=3.0, s_end=25.0)
    assert not moving.stalled and moving.s_z[-1] == pytest.approx(25.0, abs=1e-6)


def test_compiled_drive_laws_match_documented_laws():
    """The ODE's compiled force kernel applies drive_force with the in-section share."""
    from coaster_exudyn.ideal import ride_laws
    from coaster_exudyn.ideal.dynamics import (_KIND_CODES, GROUP_COLUMNS, _generalized_forces,
                                               drive_force)

    kinds = ["lift", "launch", "brake", "station"]
    speeds = np.array([3.5, 20.0, 8.0, 1.0])
    fmax = np.array([8e4, 2e5, 8e4, 1e4])
    codes = np.array([_KIND_CODES[k] for k in kinds])
    ng = 3                                   # front axle + 2 cars, all inside
    row = np.zeros(4 + GROUP_COLUMNS * ng + (ng - 1))
    row[4 + GROUP_COLUMNS * ng:] = [-2.0, -4.0]   # car offsets s_c - s_z [m]
    for v in np.linspace(-1.0, 25.0, 131):
        for k in range(4):
            sel = slice(k, k + 1)
            q_drive, q_diss = _generalized_forces(
                row, 50.0, v, ng, 1000.0, True, 0.0, 0.0, 0.0, 0.0, 0.0, np.zeros(ng),
                False, False, np.array([10.0]), np.array([90.0]), speeds[sel], fmax[sel],
                codes[sel], 0.2, 0.5, ride_laws.SPEED_EPS, ride_laws.LOAD_EPS)
            expected = drive_force(kinds[k], speeds[k], fmax[k], v, 0.2)
            # same closed-form law in two implementations: rounding only
            assert q_drive == pytest.approx(float(expected), rel=1e-12, abs=1e-9)
            assert q_diss == 0.0

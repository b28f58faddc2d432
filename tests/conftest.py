"""Shared fixtures and the registry of shipped data files.

Paths are built from ``ROOT`` (the repository, found from this file), never
from the working directory. The registry lists are globs, not hand lists:
a model, track, scenario, study or script added to the repository is tested
without editing a test.
"""
from __future__ import annotations

import dataclasses
import functools
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from coaster_exudyn.train import Train
from coaster_exudyn.tracks import Track

ROOT = Path(__file__).resolve().parents[1]

# -- the registry: every shipped data file, discovered ----------------------------
MODEL_FILES = sorted((ROOT / "models").glob("*.toml"))
TRACK_FILES = sorted((ROOT / "tracks").glob("*.toml"))
SCENARIO_FILES = sorted((ROOT / "scripts" / "scenarios").glob("*.toml"))
STUDY_FILES = sorted((ROOT / "scripts" / "studies").glob("*.toml"))
DECAY_MAP_FILES = sorted((ROOT / "scripts").glob("decay_map*.toml"))
# scripts; a leading underscore marks a helper module of the scripts (the
# benches' shared code), which runs through the scripts that import it
SCRIPT_FILES = sorted(p for p in (ROOT / "scripts").glob("*.py") if not p.name.startswith("_"))


def file_id(path):
    """Test id of a registry file: its name without suffix."""
    return Path(path).stem


@functools.lru_cache(maxsize=None)
def track_from_file(path):
    """``Track.from_file`` once per session and file (a Track is not changed
    after it is built; the demo tracks take seconds to build)."""
    return Track.from_file(Path(path))


def constant_speed_ride(s0, v, t_end=20.0, n=2001):
    """Prescribed ride s_z(t) = s0 + v t [m] at constant speed v [m/s]."""
    t = np.linspace(0.0, t_end, n)
    return SimpleNamespace(t=t, s_z=s0 + v * t, v=v + 0.0 * t)


def undamped(train):
    """The same train with contact damping c = 0 on every wheel type."""
    wts = {k: dataclasses.replace(w, c=0.0) for k, w in train.wheel_types.items()}
    return dataclasses.replace(train, wheel_types=wts)


def rail_kw(train):
    return dict(gauge=train.rail.gauge, rail_radius=train.rail.rail_radius,
                rail_offset=train.rail.rail_offset)


def random_host_velocities(contact, q, qt, rng):
    """qt plus random host rates (~0.05 m/s, ~0.1 rad/s); the Euler-parameter
    rates stay orthogonal to the parameters (the kinematic identity
    omega = G p_t the kernel uses needs p^T p_t = 0)."""
    out = qt.copy()
    for o in contact.host_off:
        out[o:o + 3] += rng.normal(0.0, 0.05, 3)                 # [m/s]
        p = contact.qref[o + 3:o + 7] + q[o + 3:o + 7]
        dp = rng.normal(0.0, 0.05, 4)                            # ~0.1 rad/s
        out[o + 3:o + 7] += dp - (dp @ p) / (p @ p) * p
    return out


def settled_contact(track, train, s0, v, tangential):
    """A real system settled (static solve) at station s0 [m] with the ideal
    velocities for speed v [m/s] along ``constant_speed_ride``: its
    SystemContainer (keep it alive), the contact arrays and the contact
    object's displacement coordinates q and velocities qt."""
    import exudyn as exu
    from coaster_exudyn.ideal.kinematics import solve_kinematics
    from coaster_exudyn.real.builder import RealOptions, build_real_system
    from coaster_exudyn.real.ride import RideSpline, initial_state
    from coaster_exudyn.real.statics import settle_static
    ride = constant_speed_ride(s0, v)
    kin = solve_kinematics(track, train, np.array([s0]))
    init = initial_state(track, train, kin, 0, v, 0.0)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = build_real_system(mbs, track, train, init, drive_s=RideSpline(ride.t, ride.s_z).shifted(0.0),
                          options=RealOptions(tangential=tangential))
    mbs.Assemble()
    settle_static(mbs, h, s0)
    sd = mbs.systemData
    cfg = exu.ConfigurationType.Initial
    ltg = np.asarray(sd.GetObjectLTGODE2(h.contact_object), int)
    q = np.asarray(sd.GetODE2Coordinates(configuration=cfg))[ltg]
    qt = np.asarray(sd.GetODE2Coordinates_t(configuration=cfg))[ltg]
    return SC, h.contact, q, qt


@pytest.fixture(scope="session")
def train():
    return Train.from_file(ROOT / "models" / "default.toml")


@pytest.fixture(scope="session")
def long_train():
    return Train.from_file(ROOT / "models" / "long.toml")


@pytest.fixture(scope="session")
def straight(train):
    return Track.straight(200.0, **rail_kw(train))


@pytest.fixture(scope="session")
def shipped_straight():
    """``tracks/straight.toml``: the 400 m level straight of the stationary rides."""
    return Track.from_file(ROOT / "tracks" / "straight.toml")


@pytest.fixture(scope="session")
def demo_track():
    return track_from_file(ROOT / "tracks" / "demo.toml")


@pytest.fixture(scope="session")
def demo_ride(demo_track, train):
    """Ideal ride over one lap of the demo track (0.3 s with the compiled
    kernels; shared because several test files read the same lap)."""
    from coaster_exudyn.ideal.dynamics import simulate_ride
    return simulate_ride(demo_track, train, s_start=0.0, v_start=1.0, laps=1.0, on_stall="flag")


def straight_track_toml(name="straight", element="all", length=200.0) -> str:
    """A level straight as a track file's text (the shortest track a command
    can ride; 1.1 m gauge, the default train's rail radius)."""
    return f"""name = "{name}"
gauge = 1.1
rail_offset = 0.0
rail_radius = 0.0254
closed = false
[start]
position = [0.0, 0.0, 2.0]
heading_deg = 0.0
[[elements]]
type = "straight"
name = "{element}"
length = {length}
"""


STRAIGHT_AND_CURVE_TOML = """
name = "straight_and_curve"
gauge = 1.1
rail_offset = 0.0
rail_radius = 0.0254
[[elements]]
type = "straight"
name = "approach"
length = 60.0
[[elements]]
type = "curve"
name = "bend"
radius = 40.0
angle_deg = 60.0
bank_deg = 20.0
transition = 10.0
"""
"""A 60 m straight into a banked 40 m curve: a short open track whose ideal
ride depends on the train (the cache and decay-map tests)."""

"""Rail twist and the front axle's bogies (issue: ride any real layout).

Where the track rolls at a rate w_t, the two rail tangents differ in pitch by
gauge x w_t (1.1 m x 0.127 rad/m = 0.14 rad at the turnaround entry of
tracks/demo_strong_excitation.toml, the first ~10 m of its turnaround). Each
bogie of a car follows its rail on its kingpin; a front axle with both bogies
rigid to it (the paper's model, ``[front_axle] bogie_mount = "rigid"``)
cannot: over the +-0.22 m half wheelbase its four running wheels would need
+-15 mm of warp. The default mount (``"pitch_joint"``) lets the left bogie
pitch. These tests pin both behaviours at a low, quasi-static speed (5 m/s),
so that dynamics cannot be blamed.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from coaster_exudyn.contact import kernel as contact_kernel
from coaster_exudyn.errors import InputError, SimulationError
from coaster_exudyn.real.builder import RealOptions, front_axle_pitch_joint
from coaster_exudyn.real.results import RideResult
from coaster_exudyn.real.recorder import DERAIL_LIMIT
from coaster_exudyn.real.simulate import simulate
from coaster_exudyn.train import Train

from conftest import ROOT, track_from_file

V, DURATION = 5.0, 2.6   # [m/s], [s]: 13 m of track


def _train_with_mount(tmp_path, mount):
    text = (ROOT / "models" / "default.toml").read_text()
    assert 'bogie_mount = "pitch_joint"' in text
    p = tmp_path / f"train_{mount}.toml"
    p.write_text(text.replace('bogie_mount = "pitch_joint"', f'bogie_mount = "{mount}"'))
    return p


@pytest.fixture(scope="module")
def setup():
    track = track_from_file(ROOT / "tracks" / "demo_strong_excitation.toml")
    train = Train.from_file(ROOT / "models" / "default.toml")
    # from 3.5 m before the turnaround (its bank ramp) to 9.5 m into it
    s0 = track.element_extents["turnaround"][0] - 3.5
    t = np.linspace(0.0, 10.0, 1001)
    ride = SimpleNamespace(t=t, s_z=s0 + V * t, v=V + 0.0 * t, s0=s0)
    return track, train, ride


def test_track_twist_is_what_the_tests_assume(setup):
    track, _, ride = setup
    s = np.linspace(ride.s0 + 2.0, ride.s0 + 13.0, 111)
    # the premise of the file: a roll rate above 0.1 rad/m in this window
    assert np.abs(track.angular_rate(s)[:, 0]).max() > 0.1


def test_mount_from_the_train_file_and_the_override(tmp_path, setup):
    _, train, _ = setup
    rigid = Train.from_file(_train_with_mount(tmp_path, "rigid"))
    assert train.front_axle.bogie_mount == "pitch_joint"
    assert front_axle_pitch_joint(train, RealOptions()) is True
    assert front_axle_pitch_joint(rigid, RealOptions()) is False
    # an explicit option wins over the file, both ways
    assert front_axle_pitch_joint(train, RealOptions(front_axle_bogie_pitch=False)) is False
    assert front_axle_pitch_joint(rigid, RealOptions(front_axle_bogie_pitch=True)) is True
    with pytest.raises(InputError) as exc:
        Train.from_file(_train_with_mount(tmp_path, "welded"))
    assert exc.value.where == "front_axle.bogie_mount"


def test_rigid_front_axle_lifts_a_running_wheel(setup, tmp_path):
    track, _, ride = setup
    rigid = Train.from_file(_train_with_mount(tmp_path, "rigid"))
    out = tmp_path / "run"
    with pytest.raises(SimulationError) as info:
        simulate(track, rigid, ride=ride, duration=DURATION, progress=False,
                 options=RealOptions(tangential=False), out_dir=out)
    msg = str(info.value)
    # the message names the body and wheel; the partial result is kept
    assert "front axle" in msg and "running wheel left its rail" in msg
    r = info.value.partial_result
    assert r.partial and len(r.t) > 0
    assert r.s_z[-1] > ride.s0 + 4.0     # it got into the twist before failing
    # and nothing computed is lost: the partial result is on disk, marked
    saved = RideResult.load(out)
    assert saved.partial and saved.message == r.message and len(saved.t) == len(r.t)
    assert (out / "solution.txt").is_file()
    # the metadata says what was built
    assert saved.metadata["options"]["front_axle_bogie_pitch"] is False


def test_default_front_axle_follows_the_twist(setup):
    track, train, ride = setup
    # no options: the train file's pitch joint
    r = simulate(track, train, ride=ride, duration=DURATION, progress=False,
                 options=RealOptions(tangential=False))
    assert r.metadata["options"]["front_axle_bogie_pitch"] is True
    gap = -r.wheel_diag[:, :, contact_kernel.D_DELTA]
    # every wheel stays within 3 mm of its rail: measured 2.3 mm, the upstop
    # clearance (~1.7 mm) plus the upstops' share of the twist; the rigid
    # axle reaches the 20 mm derailment limit here
    assert gap.max() < 3e-3 < DERAIL_LIMIT
    # and the real cars follow the rigid train after the 0.3 s start
    # transient: measured 0.008 g; 0.05 g still separates this from the
    # 0.15-0.25 g the same twist excites at 22 m/s
    late = r.t > 0.3
    assert np.abs(r.car_acc[late] - r.car_acc_ideal[late]).max() < 0.05

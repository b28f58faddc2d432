"""Replay of a saved run: the rebuilt model matches the solution file, the
poses read from it are Exudyn's, and the viewer is set up on the train."""
from __future__ import annotations

import json
from types import SimpleNamespace

import exudyn as exu
import numpy as np
import pytest
from exudyn.utilities import SetSolutionState

from coaster_exudyn.cli import main as cli
from coaster_exudyn.errors import InputError
from coaster_exudyn.real.builder import RealOptions
from coaster_exudyn.real.replay import (configure_viewer, load_saved_run, rebuild,
                                        rotation_from_euler_parameters, train_poses)
from coaster_exudyn.real.results import RideResult
from coaster_exudyn.real.simulate import simulate


_SAVED = {}


@pytest.fixture(scope="module")
def saved(tmp_path_factory, demo_track, train):
    """A 0.1 s run saved to disk, made once per session (also used by
    tests/test_animation.py, which imports this fixture)."""
    if "dir" not in _SAVED:
        out = tmp_path_factory.mktemp("run")
        track = demo_track
        t = np.linspace(0.0, 5.0, 501)
        ride = SimpleNamespace(t=t, s_z=150.0 + 10.0 * t)
        simulate(track, train, ride=ride, duration=0.1, progress=False,
                 out_dir=out, options=RealOptions(tangential=False, front_axle_bogie_pitch=True))
        _SAVED["dir"] = out
    return _SAVED["dir"]


def test_rebuild_matches_the_solution_file(saved):
    SC, mbs, handles, sol = rebuild(saved)
    # one frame per output step (2 ms over 0.1 s, plus the initial one), each
    # with the model's coordinates: a wrong model would differ in count
    assert 50 <= len(sol["data"]) <= 52
    assert sol["data"].shape[1] >= 1 + len(mbs.systemData.GetODE2Coordinates())
    # the pitch option adds one body: the rebuilt model honours the options
    assert len(handles.front_bogie_bodies) == 1
    # the stored coordinates stay small displacements from the reference:
    # the rebuilt reference is the one of the run (no 10 m jumps)
    q = sol["data"][-1, 1:1 + int(sol["columnsExported"][0])]
    pos = [mbs.GetNodeODE2Index(n) for n in handles.body_nodes]
    assert np.abs(np.array([q[o:o + 3] for o in pos])).max() < 2.0   # ~1 m in 0.1 s at 10 m/s


def test_euler_parameters_give_exudyns_rotation():
    from exudyn.rigidBodyUtilities import EulerParameters2RotationMatrix
    rng = np.random.default_rng(3)
    ep = rng.normal(size=(20, 4))
    ep /= np.linalg.norm(ep, axis=1, keepdims=True)
    mine = rotation_from_euler_parameters(ep)
    theirs = np.array([EulerParameters2RotationMatrix(e) for e in ep])
    # the same closed-form expression: equal to rounding
    np.testing.assert_allclose(mine, theirs, atol=1e-14)


def test_poses_are_exudyns_and_wheels_sit_on_the_rails(saved):
    run = load_saved_run(saved, graphics=False)
    mbs, h = run.mbs, run.handles
    row = len(run.times) - 1
    poses = train_poses(mbs, h, run.coordinates([row]))
    SetSolutionState(mbs, run.solution, row, exu.ConfigurationType.Current)
    cur = exu.ConfigurationType.Current
    # bodies: Exudyn's own node output for the same coordinates; equal to
    # rounding (both are reference + displacement, the same rotation formula)
    for node, p, R in ([(h.front_axle_node, poses.front_axle_position[0], poses.front_axle_rotation[0])]
                       + [(n, poses.car_position[0, c], poses.car_rotation[0, c])
                          for c, n in enumerate(h.car_nodes)]
                       + [(n, poses.bogie_position[0, 2 + b], poses.bogie_rotation[0, 2 + b])
                          for b, n in enumerate(h.bogie_nodes)]):
        np.testing.assert_allclose(mbs.GetNodeOutput(node, exu.OutputVariableType.Position,
                                                     configuration=cur), p, atol=1e-9)
        np.testing.assert_allclose(np.reshape(mbs.GetNodeOutput(
            node, exu.OutputVariableType.RotationMatrix, configuration=cur), (3, 3)), R, atol=1e-9)
    # a wheel of the right front bogie, rigid to the front axle: Exudyn's
    # body point output at kingpin + wheel centre (the host mapping)
    wt = run.train.wheel_table()
    w = int(np.nonzero(wt.bogie == 1)[0][0])
    local = np.asarray(run.train.front_axle.kingpins[1], float) + wt.center[w]
    np.testing.assert_allclose(
        mbs.GetObjectOutputBody(h.front_axle_body, exu.OutputVariableType.Position,
                                localPosition=local.tolist(), configuration=cur),
        poses.wheel_center[0, w], atol=1e-9)
    # every wheel centre is R_w + R_R - delta from its rail axis along the
    # contact normal, with delta and the rail coordinate the kernel reported
    # at that time: independent of Exudyn, it checks world placement against
    # the track. 1e-8 m: the same geometry as the kernel's, up to its rail
    # tables' interpolation and the file's 10 significant digits (measured
    # 6e-11 m here, 5e-9 m over a 2 s run through the demo's pull-out).
    res = RideResult.load(saved)
    k = int(np.argmin(np.abs(res.t - run.times[row])))
    s_w = res.wheel_diag[k, :, 0]
    delta = res.wheel_diag[k, :, 1]
    track = run.track
    for w in range(len(wt)):
        side = ("left", "right")[int(wt.bogie[w]) % 2]
        r = np.asarray(track.rail_axis(float(s_w[w]), side), float)
        t_r = np.asarray(track.rail_axis(float(s_w[w]), side, der=1), float)
        n = np.cross(t_r, poses.wheel_axis[0, w])
        n /= np.linalg.norm(n)
        gap = abs((poses.wheel_center[0, w] - r) @ n)
        assert gap == pytest.approx(wt.radius[w] + track.rail_radius - delta[w], abs=1e-8)


def test_viewer_follows_the_chosen_car(saved):
    run = load_saved_run(saved, graphics=True)
    view = configure_viewer(run, follow="car2", zoom=4.0, camera="chase")
    vs = run.SC.visualizationSettings
    cam = vs.view0.camera
    # the camera tracks a marker on car 2's body, position and orientation
    assert cam.trackMarker == view["marker"]
    assert int(run.mbs.GetMarker(view["marker"])["bodyNumber"]) == int(run.handles.car_bodies[1])
    assert list(cam.trackMarkerOrientation) == [1.0, 1.0, 1.0]
    # the view starts there, not fitted to the 1 km track
    assert not vs.general.autoFitScene
    assert vs.openGL.advanced.initialZoom == pytest.approx(4.0)
    A = np.array(vs.openGL.advanced.initialModelRotation)
    np.testing.assert_allclose(A @ A.T, np.eye(3), atol=1e-6)      # a rotation (float32 settings)
    assert np.linalg.det(A) == pytest.approx(1.0, abs=1e-6)
    assert A[2, 1] > 0.5 and A[2, 2] > 0.0    # screen up is body up, the viewer above
    assert A[0, 2] < 0.0                      # ... and behind the car (x forward)
    # the wheels' ground object draws 48 discs whose colours follow their
    # loads: at least the loaded running and the free upstop wheels differ
    SetSolutionState(run.mbs, run.solution, 10, exu.ConfigurationType.Visualization,
                     sendRedrawSignal=False)
    g = run.SC.renderer.GetGraphicsData(flatShapes=True)   # cylinders as triangles
    tri = g["triangles"]
    mine = tri["items"][:, 2] == view["wheel_object"]
    assert mine.sum() > 48
    colours = np.unique(np.round(tri["colors"][mine].reshape(-1, 4), 3), axis=0)
    assert len(colours) >= 2
    # Exudyn's software raytracer draws the view the viewer opens with:
    # the followed car's body fills the middle of the picture
    vs.view0.window.renderWindowSize = [160, 90]
    img = np.asarray(run.SC.renderer.RedrawAndGetImage(useRaytracer=True))
    middle = img[30:60, 55:105]
    assert (middle.min(axis=2) < 200).mean() > 0.3     # not the white background


def test_viewer_rejects_an_unknown_car(saved):
    run = load_saved_run(saved, graphics=False)
    with pytest.raises(InputError, match="car4") as err:
        configure_viewer(run, follow="car4")
    assert err.value.where == "follow"


def test_cli_check(saved, capsys):
    assert cli(["replay", str(saved), "--check", "--follow", "front_axle"]) == 0
    out = capsys.readouterr().out
    assert "match the rebuilt model" in out and "follows front_axle" in out


def test_bad_directory_names_the_missing_file(tmp_path):
    with pytest.raises(InputError, match="metadata.json"):
        rebuild(tmp_path)


def test_mismatching_solution_is_refused(saved, tmp_path):
    meta = json.loads((saved / "metadata.json").read_text())
    meta["options"]["front_axle_bogie_pitch"] = False     # a different model
    (tmp_path / "metadata.json").write_text(json.dumps(meta))
    (tmp_path / "solution.txt").write_text((saved / "solution.txt").read_text())
    with pytest.raises(InputError, match="ODE2 coordinates"):
        rebuild(tmp_path)


def test_replay_without_a_display_is_an_error_not_an_abort(saved):
    """Exudyn's renderer aborts the process when there is no display (the
    README walk: exit 134, 'terminate called without an active
    exception'); replay says so and exits 2 (a subprocess: an abort here
    would take pytest with it)."""
    import os
    import subprocess
    import sys

    from coaster_exudyn.commands.replay import has_display
    from conftest import ROOT
    if not sys.platform.startswith("linux"):
        pytest.skip("macOS and Windows always have a display: replay would open its window")
    assert not has_display({}) and has_display({"DISPLAY": ":0"})
    assert has_display({"WAYLAND_DISPLAY": "wayland-0"})
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run([sys.executable, "-m", "coaster_exudyn", "replay", str(saved)],
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "no display" in proc.stderr and "--check" in proc.stderr

"""Headless animation of a saved run: frames, camera, encoded files, bad input."""
from __future__ import annotations

import shutil

import imageio.v2 as iio2
import imageio.v3 as iio3
import numpy as np
import pytest

from coaster_exudyn.cli import main as cli
from coaster_exudyn.errors import InputError
from coaster_exudyn.plotting.animation import (camera_azimuth, prepare_scene, render_animation,
                                               select_rows)
from coaster_exudyn.real.replay import load_saved_run
from test_replay import saved  # noqa: F401  (the saved 0.1 s run, made once)

SIZE = (320, 180)


@pytest.fixture(scope="module")
def run(saved):  # noqa: F811
    return load_saved_run(saved, graphics=False)


def test_select_rows():
    t = np.arange(51) * 0.002                     # 0.1 s at the 2 ms output step
    # real time at 25 fps: 0, 40, 80 ms are rows 0, 20, 40
    np.testing.assert_array_equal(select_rows(t, None, 25.0), [0, 20, 40])
    # N frames spread over the run, first and last included
    np.testing.assert_array_equal(select_rows(t, 3), [0, 25, 50])
    assert len(select_rows(t, 200)) == 200       # more frames than rows repeat rows


def test_camera_azimuth_known_headings():
    # heading +x (y axis = +y): 40 deg left of straight behind, matplotlib's
    # azimuth of the viewer is 180 - 40
    y = np.array([[0.0, 1.0, 0.0]] * 3)
    np.testing.assert_allclose(camera_azimuth(y, 0.04, smoothing=0.0), 140.0)
    # heading +y (y axis = -x): turned by +90 deg
    np.testing.assert_allclose(camera_azimuth(-np.array([[1.0, 0.0, 0.0]]), 0.04, smoothing=0.0), 230.0)
    # upside down at a loop's top the lateral axis is unchanged: no flip; a
    # vertical lateral axis (90 deg bank) keeps the last azimuth
    y = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.05, 0.9987]])
    np.testing.assert_allclose(camera_azimuth(y, 0.04, smoothing=0.0), 140.0)


def test_frames_have_the_size_and_show_the_train(saved, run):  # noqa: F811
    scene = prepare_scene(saved, frames=3, size=SIZE, run=run)
    assert len(scene.rows) == 3
    imgs = [scene.draw(i) for i in range(3)]
    for img in imgs:
        assert img.shape == (SIZE[1], SIZE[0], 3) and img.dtype == np.uint8
    # the camera follows car 1: its CM is the centre of the view box in
    # every frame (the train moves about 1 m over the run)
    p, R = scene.poses.body("car1")
    com = p + np.einsum("fij,j->fi", R, np.asarray(run.train.car.com, float))
    np.testing.assert_allclose(scene.target, com, atol=1e-12)
    lim = np.array([scene.ax.get_xlim(), scene.ax.get_ylim(), scene.ax.get_zlim()]).mean(axis=1)
    np.testing.assert_allclose(lim, com[-1], atol=1e-9)
    # the middle of the scene is drawn (the train, not the white background)
    # and the pictures change as the train runs (label, ties, poses)
    w_scene = SIZE[0] - scene.bar_width
    middle = imgs[0][SIZE[1] // 4:3 * SIZE[1] // 4, w_scene // 4:3 * w_scene // 4]
    assert (middle.min(axis=2) < 230).mean() > 0.05
    assert np.any(imgs[0] != imgs[2])
    # wheel colours are their normal forces on the colour bar's scale
    np.testing.assert_allclose(scene.forces[0], scene.result.wheel_normal_force[scene.rows[0]],
                               rtol=1e-12)
    assert scene.force_scale >= scene.forces.max()


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_video_decodes_with_its_frames(saved, run, tmp_path, suffix):  # noqa: F811
    out = render_animation(saved, tmp_path / f"ride{suffix}", frames=4, size=SIZE, fps=10, run=run)
    assert out.is_file()
    if suffix == ".gif":
        frames = iio3.imread(out, index=None)
        assert frames.shape[:3] == (4, SIZE[1], SIZE[0])
    else:
        with iio2.get_reader(out) as reader:
            frames = [f for f in reader]
            fps = reader.get_meta_data()["fps"]
        assert len(frames) == 4 and frames[0].shape == (SIZE[1], SIZE[0], 3)
        assert fps == pytest.approx(10.0)


def test_cli_writes_a_gif(saved, tmp_path, capsys):  # noqa: F811
    out = tmp_path / "clip.gif"
    assert cli(["animate", str(saved), "--out", str(out), "--frames", "2", "--size", "320x180",
                "--follow", "car3"]) == 0
    assert iio3.imread(out, index=None).shape[0] == 2
    assert "2 frames 320x180" in capsys.readouterr().out


@pytest.mark.parametrize("kwargs, where", [
    (dict(frames=0), "frames"),
    (dict(frames=2.5), "frames"),
    (dict(follow="car4"), "follow"),
    (dict(fps=0.0), "fps"),
    (dict(size=(321, 180)), "size"),
])
def test_bad_options_name_the_option(saved, run, tmp_path, kwargs, where):  # noqa: F811
    with pytest.raises(InputError) as err:
        render_animation(saved, tmp_path / "x.gif", run=run, **kwargs)
    assert err.value.where == where


def test_unknown_format_and_missing_files(saved, tmp_path):  # noqa: F811
    with pytest.raises(InputError, match="mp4") as err:
        render_animation(saved, tmp_path / "x.avi")
    assert err.value.where == "out"
    files = ("metadata.json", "arrays.npz", "solution.txt")
    for missing in files:
        d = tmp_path / missing.split(".")[0]
        d.mkdir()
        for name in files:
            if name != missing:
                shutil.copy(saved / name, d / name)
        with pytest.raises(InputError, match=missing.replace(".", r"\.")):
            render_animation(d, tmp_path / "x.gif", frames=1)


def test_cli_names_the_option(saved, tmp_path, capsys):  # noqa: F811
    assert cli(["animate", str(saved), "--out", str(tmp_path / "x.gif"), "--frames", "0"]) == 2
    assert "--frames" in capsys.readouterr().err

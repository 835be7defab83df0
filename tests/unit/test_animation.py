"""The animation: frame count, the drawn load where the recorded load is, the attitude."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.tolerances import LOAD_PIXEL_ATOL_PX, ROTATION_ATOL
from tests.viz_runs import DURATION, short_runs


def test_body_to_world_matches_the_thrust_direction_of_the_model():
    from slungload.model.dynamics import thrust_world
    from slungload.plots.animation import body_to_world

    rng = np.random.default_rng(3)
    for phi, theta, psi in rng.uniform(-1.2, 1.2, (20, 3)):
        R = body_to_world(phi, theta, psi)
        np.testing.assert_allclose(R[:, 2], thrust_world(1.0, phi, theta, psi),
                                   atol=ROTATION_ATOL)  # fmt: skip
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=ROTATION_ATOL)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=ROTATION_ATOL)
    # yaw alone turns body x towards world y
    np.testing.assert_allclose(body_to_world(0, 0, math.pi / 2) @ [1, 0, 0], [0, 1, 0],
                               atol=ROTATION_ATOL)  # fmt: skip


def test_frame_times_by_hand():
    from slungload.plots.animation import frame_times

    # 3 s at 10 fps and 2x speed: a frame every 0.2 s, 0.0 ... 3.0 -> 16 frames
    t = frame_times(3.0, fps=10, speed=2)
    assert t.size == 16 and t[-1] == pytest.approx(3.0)
    assert frame_times(3.0, fps=25, speed=1).size == 76
    with pytest.raises(ValueError, match="> 0"):
        frame_times(3.0, fps=0, speed=1)


def _animation(**kw):
    from slungload.plots.animation import Animation

    res = short_runs()
    runs = {"PID": res["pid"], "fuzzy PID": res["fuzzy-pid"]}
    p = res["pid"].scenario.plant.params()
    return Animation(runs, dict.fromkeys(runs, p.L), dict.fromkeys(runs, p.l), **kw)


def test_drawn_load_follows_the_recorded_load():
    """The centroid of the load-coloured pixels sits where matplotlib projects the record."""
    from matplotlib.colors import to_rgb

    from slungload.plots.animation import LOAD_COLOUR

    anim = _animation(fps=5, speed=1, trail=1e-3)
    target = np.array(to_rgb(LOAD_COLOUR)) * 255
    seen = []
    for k in (0, len(anim) // 2, len(anim) - 1):
        img = anim.render(k).astype(float)
        col, row = anim.load_pixel(k, panel=0)
        half = img.shape[1] // 2  # panel 0 is the left half
        mask = np.all(np.abs(img[:, :half] - target) < 12, axis=2)
        assert mask.sum() > 20, f"frame {k}: load marker not found"
        rows, cols = np.nonzero(mask)
        assert cols.mean() == pytest.approx(col, abs=LOAD_PIXEL_ATOL_PX)
        assert rows.mean() == pytest.approx(row, abs=LOAD_PIXEL_ATOL_PX)
        seen.append((col, row))
    # the camera follows the UAV, so the load stays near the panel's middle, but moves
    assert len({(round(c), round(r)) for c, r in seen}) > 1


def test_gif_has_one_frame_per_frame_time(tmp_path):
    from PIL import Image

    from slungload.plots.animation import frame_times, write_animation

    anim = _animation(fps=4, speed=2, dpi=40)
    n = frame_times(DURATION, fps=4, speed=2).size
    done = []
    path = write_animation(anim, tmp_path / "a.gif", progress=done.append)
    with Image.open(path) as im:
        assert im.n_frames == n == len(anim)
        assert im.info["duration"] == 250
    assert done == list(range(1, n + 1))
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]  # no temporary left behind


def test_mp4_frame_count_by_ffmpeg(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="pip install imageio-ffmpeg")
    from slungload.plots.animation import write_animation

    anim = _animation(fps=5, speed=3, dpi=40)
    path = write_animation(anim, tmp_path / "a.mp4")
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert frames == len(anim) == 6
    assert seconds == pytest.approx(len(anim) / 5, abs=1 / 5)

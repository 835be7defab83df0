"""The animation: frame count, the drawn load where the recorded load is, the attitude."""

from __future__ import annotations

import functools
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


def test_slack_cable_has_the_cable_length_by_the_arc_length_of_a_parabola():
    """Closed form: a parabola of chord c and sag h is sqrt(c²+16h²)/2 + c²/(8h) asinh(4h/c)."""
    from slungload.plots.animation import slack_cable
    from tests.tolerances import SLACK_CABLE_LENGTH_RTOL

    a = np.array([0.0, 0.0, 1.0])
    for b, length in ((np.array([0.2, 0.0, 1.0]), 0.3), (np.array([0.05, 0.1, 0.8]), 0.5)):
        pts = slack_cable(a, b, length, samples=2001)
        np.testing.assert_allclose(pts[0], a, atol=1e-15)
        np.testing.assert_allclose(pts[-1], b, atol=1e-15)
        c = float(np.linalg.norm(b - a))
        mid = pts[1000] - 0.5 * (a + b)
        h = float(np.linalg.norm(mid))
        closed = math.sqrt(c**2 + 16 * h**2) / 2 + c**2 / (8 * h) * math.asinh(4 * h / c)
        assert closed == pytest.approx(length, rel=SLACK_CABLE_LENGTH_RTOL)
        assert mid[2] < 0  # it sags downwards
    # a chord as long as the cable: the straight segment
    b = np.array([0.0, 0.3, 1.0])
    pts = slack_cable(a, b, 0.3)
    np.testing.assert_allclose(pts, a + np.linspace(0, 1, pts.shape[0])[:, None] * (b - a))


def test_event_frame_times_slow_down_inside_the_windows():
    from slungload.plots.animation import event_frame_times, event_windows

    # a slack interval 1.0-1.2 s closed by a snap at 1.2 s, margin 0.5: window 0.5-1.7 s
    events = np.array([[1.0, -1, 0, 0], [1.2, 1, 0.1, 0.3]])
    w = event_windows(events, 0.0, 3.0)
    np.testing.assert_allclose(w, [[0.5, 1.7]])
    t = event_frame_times(0.0, 3.0, fps=10, speed=1.0, windows=w, event_speed=0.1)
    steps = np.diff(t)
    inside = (t[:-1] >= 0.5) & (t[:-1] < 1.7 - 1e-9)
    np.testing.assert_allclose(steps[inside], 0.01, rtol=1e-9)  # 0.1 / 10 fps
    assert np.all(steps[~inside] <= 0.1 + 1e-12)
    assert t.size == 5 + 120 + 13 + 1  # 0-0.5 by 0.1, 0.5-1.7 by 0.01, 1.7-3.0 by 0.1, end


@functools.cache
def _slack_catch():
    from slungload.experiment import simulate
    from slungload.sim.scenario import load_scenario

    s = load_scenario(
        "slack-catch", overrides={"duration": 0.5, "simulation": {"engine": "python"}}
    )
    return s, simulate(s)


@pytest.mark.slow
def test_a_slack_cable_is_drawn_slack_and_the_snaps_marked():
    """slack-catch: frames where the record says slack show a curved cable, not a segment."""
    from matplotlib.colors import to_rgb

    from slungload.plots.animation import SLACK_CABLE_COLOUR, Animation
    from tests.tolerances import SLACK_CABLE_SAG_SHARE

    scenario, result = _slack_catch()
    p = scenario.plant.params()
    anim = Animation({"pid": result}, {"pid": p.L}, {"pid": p.l}, fps=10, speed=1,
                     event_speed=0.1, dpi=80)  # fmt: skip
    slack = [k for k in range(len(anim)) if anim.is_slack(k)]
    assert len(slack) >= 10  # slowed down: the ~0.23 s slack interval spans many frames
    target = np.array(to_rgb(SLACK_CABLE_COLOUR)) * 255

    def sag(k):  # the drawn curve's midpoint off the chord, m
        pts = anim.cable_points(k)
        return float(np.linalg.norm(pts[pts.shape[0] // 2] - 0.5 * (pts[0] + pts[-1])))

    k = max(slack, key=sag)
    img = anim.render(k).astype(float)
    u, v = np.array(anim.uav_pixel(k)), np.array(anim.load_pixel(k))
    pts = anim.cable_points(k)
    mid = np.array(anim.pixel(pts[pts.shape[0] // 2]))

    def off_segment(q):
        d = v - u
        s = np.clip(((q - u) @ d) / (d @ d), 0, 1)
        return np.linalg.norm(q - (u + s[..., None] * d), axis=-1)

    sag_px = float(off_segment(mid[None])[0])
    assert sag_px > 5.0, "the test frame's cable should sag visibly"
    box = anim.panels[0]["ax"].bbox  # the 3-D view only (the legend holds the colour too)
    height = anim.fig.bbox.height
    view = np.zeros(img.shape[:2], bool)
    view[int(height - box.y1) : int(height - box.y0), int(box.x0) : int(box.x1)] = True
    mask = np.all(np.abs(img - target) < 30, axis=2) & view
    rows, cols = np.nonzero(mask)
    assert rows.size > 20, "no slack-coloured cable in a slack frame"
    seen = off_segment(np.stack([cols, rows], axis=1).astype(float))
    assert seen.max() >= SLACK_CABLE_SAG_SHARE * sag_px
    # after the last snap the cable is taut: no slack colour, a straight segment
    taut = [k for k in range(len(anim)) if anim.times[k] > result.events[-1, 0] + 0.05]
    img = anim.render(taut[0]).astype(float)
    assert not np.any(np.all(np.abs(img - target) < 30, axis=2) & view)
    # a snap is written in the panel for SNAP_MARK_S after it
    snap_t = result.events[result.events[:, 1] > 0, 0][0]
    k = next(k for k in range(len(anim)) if anim.times[k] >= snap_t)
    anim.render(k)
    assert anim.panels[0]["state"].get_text().startswith("snap ")

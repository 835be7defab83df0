"""Animations of runs: the UAV at its attitude, the cable, the load, the path, side by side.

:class:`Animation` draws one 3-D panel per run (a comparison side by side): the
UAV body with its four arms and rotors turned by its recorded attitude, the cable
from the UAV to the recorded load position, the reference path, a trail of the
load, and the time and swing angles; under each panel a timeline with the cable's
slack intervals shaded, its snaps as lines and the frame's time. The camera
follows each UAV, from the side that shows the larger swing (``view="auto"``).

A slack cable is drawn slack: when the load is closer to the UAV than the cable
length ``l``, the cable is a parabola of arc length ``l`` between them, sagging
in the vertical plane through both (:func:`slack_cable`), in
:data:`SLACK_CABLE_COLOUR`, with "cable slack" written in the panel; a snap is
marked at the load for :data:`SNAP_MARK_S` after it, with its impulse.

Frames are taken every ``speed / fps`` seconds of simulated time, and every
``event_speed / fps`` seconds within :data:`EVENT_MARGIN_S` of a cable event
(slowed down where the events happen, :func:`event_frame_times`), between
``start`` and ``end``; :func:`write_animation` writes MP4 (H.264 through the
ffmpeg binary of the ``imageio-ffmpeg`` package) or GIF (Pillow). Needs the
``animation`` extra for MP4.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.plots.events import SLACK_COLOUR, slack_spans
from slungload.plots.flight import new_figure
from slungload.plots.style import controller_colour, controller_label

ANIMATION_FORMATS = ("mp4", "gif")
LOAD_COLOUR = "#d0006f"
"""The load's marker colour (used by nothing else in a frame, so tests can find it)."""

CABLE_COLOUR = "#333333"
"""The taut cable's colour."""

SLACK_CABLE_COLOUR = "#00a6a6"
"""The slack cable's colour (used by nothing else in a frame, so tests can find it)."""

SNAP_MARK_S = 0.3
"""Simulated seconds a snap stays marked at the load after it happened."""

EVENT_MARGIN_S = 0.5
"""Frames are slowed down from this long before a slack interval to this long after it, s."""

VIEWS: dict[str, tuple[float, float] | None] = {
    "auto": None,
    "oblique": (25.0, -60.0),
    "x-z": (8.0, -90.0),
    "y-z": (8.0, 0.0),
    "top": (90.0, -90.0),
}
"""Camera (elevation, azimuth) in degrees of each ``view``: ``x-z`` looks along y at the
x-z plane (swing beta), ``y-z`` along x at the y-z plane (swing alpha); ``auto`` takes
the one of the two in which the run swings more."""


def slack_cable(a: NDArray, b: NDArray, length: float, samples: int = 41) -> NDArray[np.float64]:
    """Points of a cable of arc length ``length`` hanging slack from ``a`` to ``b``, (samples, 3).

    A parabola ``a + s (b - a) + 4 h s (1 - s) d`` (``s`` in [0, 1]) whose sag ``h``
    gives the polyline the arc length ``length`` (bisection; the arc length grows
    with ``h``); ``d`` is the downward unit vector perpendicular to the chord (for a
    vertical chord, horizontal along x). A chord at least ``length`` long gives the
    straight segment.

    Parameters
    ----------
    a, b : ndarray, shape (3,)
        The ends (UAV, load), m.
    length : float
        Cable length, m.
    samples : int
        Points along the cable.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    s = np.linspace(0.0, 1.0, samples)[:, None]
    chord = b - a
    c = float(np.linalg.norm(chord))
    line = a + s * chord
    if c >= length or length <= 0:
        return line
    down = np.array([0.0, 0.0, -1.0])
    if c > 1e-9:
        u = chord / c
        down = down - np.dot(down, u) * u
        if np.linalg.norm(down) < 1e-6:  # vertical chord: sag sideways
            down = np.array([1.0, 0.0, 0.0])
        down /= np.linalg.norm(down)
    bump = 4.0 * s * (1.0 - s) * down

    def arc(h: float) -> float:
        return float(np.sum(np.linalg.norm(np.diff(line + h * bump, axis=0), axis=1)))

    lo, hi = 0.0, length  # arc(length) >= 2 * length > length
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if arc(mid) < length:
            lo = mid
        else:
            hi = mid
    return line + 0.5 * (lo + hi) * bump


def event_windows(
    events: Any, t_start: float, t_end: float, margin: float = EVENT_MARGIN_S
) -> NDArray[np.float64]:
    """Time windows around the cable events of a run, shape (n, 2), s (merged, sorted).

    Each slack interval (:func:`slungload.plots.events.slack_spans`) and each snap,
    widened by ``margin`` on both sides.
    """
    ev = np.asarray(events if events is not None else np.zeros((0, 4)), dtype=float)
    if ev.size == 0:
        return np.zeros((0, 2))
    spans = [(a - margin, b + margin) for a, b in slack_spans(ev, t_start, t_end)]
    spans += [(t - margin, t + margin) for t in ev[ev[:, 1] > 0, 0]]
    spans.sort()
    merged: list[list[float]] = []
    for a, b in spans:
        if merged and a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return np.array(merged, dtype=float).reshape(-1, 2)


def event_frame_times(
    t_start: float,
    t_end: float,
    fps: float,
    speed: float,
    windows: NDArray | None = None,
    event_speed: float | None = None,
) -> NDArray:
    """Frame times (s): every ``speed / fps`` s, every ``event_speed / fps`` s inside ``windows``.

    Parameters
    ----------
    t_start, t_end : float
        The span shown, s.
    fps, speed : float
        See :func:`frame_times`.
    windows : ndarray, shape (n, 2), optional
        Where to slow down (:func:`event_windows`).
    event_speed : float, optional
        Simulated seconds per second of video inside the windows; None: ``speed``.
    """
    if windows is None or len(windows) == 0 or event_speed is None or event_speed == speed:
        return frame_times(t_end, fps, speed, t_start)
    if not event_speed > 0:
        raise ValueError(f"event_speed must be > 0, got {event_speed!r}")
    fast, slow = speed / fps, event_speed / fps
    times = []
    t = t_start
    while t <= t_end + 1e-9:
        times.append(t)
        inside = bool(np.any((windows[:, 0] <= t) & (t < windows[:, 1])))
        step = slow if inside else fast
        if not inside:  # do not step over the start of the next window
            ahead = windows[windows[:, 0] > t, 0]
            if ahead.size and ahead.min() < t + step:
                step = max(float(ahead.min()) - t, 1e-9)
        t += step
    return np.array(times)


def body_to_world(phi: float, theta: float, psi: float) -> NDArray[np.float64]:
    """Rotation matrix from the body to the inertial frame, Z-Y-X Euler angles (rad).

    ``R = Rz(psi) Ry(theta) Rx(phi)``; its third column is the thrust direction of
    :func:`slungload.model.dynamics.thrust_world` (``docs/conventions.md``).
    """
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    )


def frame_times(t_end: float, fps: float, speed: float, t_start: float = 0.0) -> NDArray:
    """Simulated times (s) of the frames: every ``speed / fps`` s from ``t_start`` to ``t_end``.

    Parameters
    ----------
    t_end, t_start : float
        Span of the record, s.
    fps : float
        Frames per second of the video, 1/s.
    speed : float
        Simulated seconds per second of video (2 plays twice as fast as real time).
    """
    if not (fps > 0 and speed > 0):
        raise ValueError(f"fps and speed must be > 0, got fps={fps!r}, speed={speed!r}")
    step = speed / fps
    n = math.floor((t_end - t_start) / step + 1e-9) + 1
    return t_start + step * np.arange(n)


@dataclass(frozen=True)
class Airframe:
    """Drawn geometry of a quadrotor in the '+' layout, m: arms along body x and y."""

    arm_length: float
    rotor_radius: float

    def arms(self) -> NDArray[np.float64]:
        """Arm tips in the body frame, shape (4, 3): +x, +y, -x, -y."""
        L = self.arm_length
        return np.array([[L, 0, 0], [0, L, 0], [-L, 0, 0], [0, -L, 0]], dtype=float)

    def rotor(self, centre: NDArray, samples: int = 24) -> NDArray[np.float64]:
        """A rotor disc outline around ``centre`` in the body x-y plane, shape (samples, 3)."""
        a = np.linspace(0.0, 2 * math.pi, samples)
        ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1) * self.rotor_radius
        return centre + ring


class Animation:
    """The panels of an animation and the drawing of each frame.

    Parameters
    ----------
    runs : mapping
        ``{name: run}``; a run has ``.t`` (s) and the signals ``x, y, z, phi, theta,
        psi, alpha, beta, x_load, y_load, z_load, x_ref, y_ref, z_ref``, and may have
        ``events`` (cable event rows, ``Result.events``). The name gives the panel's
        label and colour (:mod:`slungload.plots.style`).
    arm_lengths : mapping
        ``{name: arm length L}`` (m) of each run's UAV.
    cable_lengths : mapping
        ``{name: cable length l}`` (m): the camera's window, and the length of a
        slack cable's curve.
    fps, speed : float
        See :func:`frame_times`.
    trail : float
        Seconds of the load's past path drawn behind it.
    size : (float, float)
        Size of one panel, inches; ``dpi`` sets the pixels.
    start, end : float, optional
        The time window shown, s (default: the whole record).
    event_speed : float, optional
        Simulated seconds per second of video near cable events
        (:func:`event_frame_times`); None: ``speed`` throughout.
    view : str
        A key of :data:`VIEWS`.
    """

    def __init__(
        self,
        runs: Mapping[str, Any],
        arm_lengths: Mapping[str, float],
        cable_lengths: Mapping[str, float],
        fps: float = 25.0,
        speed: float = 1.0,
        trail: float = 4.0,
        size: tuple[float, float] = (4.8, 5.4),
        dpi: float = 100.0,
        start: float | None = None,
        end: float | None = None,
        event_speed: float | None = None,
        view: str = "auto",
    ) -> None:
        if not runs:
            raise ValueError("nothing to animate: no runs")
        if view not in VIEWS:
            raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        self.runs = dict(runs)
        t_end = min(float(r.t[-1]) for r in self.runs.values())
        t0 = max(float(r.t[0]) for r in self.runs.values())
        lo = t0 if start is None else max(t0, float(start))
        hi = t_end if end is None else min(t_end, float(end))
        if not hi > lo:
            raise ValueError(
                f"the time window {lo:g}-{hi:g} s holds no frame (the records span "
                f"{t0:g}-{t_end:g} s)"
            )
        self.window = (lo, hi)
        windows = [event_windows(getattr(r, "events", None), t0, t_end)
                   for r in self.runs.values()]  # fmt: skip
        merged = np.concatenate(windows) if windows else np.zeros((0, 2))
        self.event_windows = merged[np.argsort(merged[:, 0])] if merged.size else merged
        self.times = event_frame_times(lo, hi, fps, speed, self.event_windows, event_speed)
        self.fps, self.trail, self.dpi = fps, trail, dpi
        n = len(self.runs)
        self.fig = new_figure(figsize=(size[0] * n, size[1]), dpi=dpi, layout=None)
        self.panels: list[dict[str, Any]] = []
        for i, (name, r) in enumerate(self.runs.items()):
            self.panels.append(self._panel(i, n, name, r, arm_lengths[name],
                                           cable_lengths[name], view))  # fmt: skip

    def _panel(
        self, i: int, n: int, name: str, r: Any, arm: float, cable: float, view: str
    ) -> dict:
        w = 1.0 / n
        ax = self.fig.add_axes((i * w, 0.2, w, 0.72), projection="3d")
        colour = controller_colour(name)
        ax.plot(r["x_ref"], r["y_ref"], r["z_ref"], color="black", lw=0.8, alpha=0.6,
                label="reference path")  # fmt: skip
        frame = Airframe(arm, 0.35 * arm)
        arms = [ax.plot([], [], [], color=colour, lw=2.5)[0] for _ in range(2)]
        rotors = [ax.plot([], [], [], color="0.25", lw=1.0)[0] for _ in range(4)]
        (cable_line,) = ax.plot([], [], [], color=CABLE_COLOUR, lw=1.2, label="cable")
        (slack_line,) = ax.plot([], [], [], color=SLACK_CABLE_COLOUR, lw=1.6,
                                label="cable, slack")  # fmt: skip
        (trail,) = ax.plot([], [], [], color=LOAD_COLOUR, lw=0.8, alpha=0.5, label="load trail")
        (load,) = ax.plot([], [], [], "o", color=LOAD_COLOUR, ms=7, label="load")
        (snap,) = ax.plot([], [], [], "*", color=SLACK_COLOUR, ms=16, mec="black", mew=0.5,
                          label="snap")  # fmt: skip
        (ref,) = ax.plot([], [], [], "x", color="black", ms=6, label="reference now")
        half = max(0.4, 1.1 * (cable + arm))  # the load (within l) and the rotors in view
        ax.set_box_aspect((1, 1, 1))
        alpha = np.abs(np.asarray(r["alpha"], dtype=float))
        beta = np.abs(np.asarray(r["beta"], dtype=float))
        side = "y-z" if np.nanmax(alpha) >= np.nanmax(beta) else "x-z"
        camera = VIEWS[view] or VIEWS[side]
        assert camera is not None
        ax.view_init(elev=camera[0], azim=camera[1])
        if camera == VIEWS["y-z"]:  # the axis along the line of sight: its ticks pile up
            ax.xaxis.set_ticklabels([])
        elif camera == VIEWS["x-z"]:
            ax.yaxis.set_ticklabels([])
        ax.set_xlabel("x (m)", labelpad=-4)
        ax.set_ylabel("y (m)", labelpad=-4)
        ax.set_zlabel("z (m)", labelpad=-4)
        ax.tick_params(labelsize=7, pad=-2)
        ax.set_title(controller_label(name), fontsize="medium", color=colour)
        text = ax.text2D(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8,
                         family="monospace")  # fmt: skip
        state = ax.text2D(0.98, 0.97, "", transform=ax.transAxes, va="top", ha="right",
                          fontsize=9, color=SLACK_COLOUR, weight="bold")  # fmt: skip
        if i == 0:
            self.fig.legend(loc="lower center", ncol=4, fontsize=7, frameon=False,
                            bbox_to_anchor=(0.5, 0.0))  # fmt: skip
        # the timeline: slack shaded, snaps dashed, the frame's time as a cursor
        tl = self.fig.add_axes((i * w + 0.1 * w, 0.115, 0.8 * w, 0.035))
        t = np.asarray(r.t, dtype=float)
        events = np.asarray(getattr(r, "events", np.zeros((0, 4))), dtype=float)
        spans = slack_spans(events, float(t[0]), float(t[-1])) if events.size else np.zeros((0, 2))
        for a, b in spans:
            tl.axvspan(a, b, color=SLACK_COLOUR, alpha=0.35, lw=0)
        snaps = events[events[:, 1] > 0] if events.size else np.zeros((0, 4))
        for ts in snaps[:, 0]:
            tl.axvline(ts, color=SLACK_COLOUR, lw=0.8, ls="--")
        tl.set_xlim(*self.window)
        tl.set_yticks([])
        tl.tick_params(labelsize=6, pad=1, length=2)
        tl.set_xlabel("t (s); slack shaded, snaps dashed", fontsize=6, labelpad=1)
        cursor = tl.axvline(self.window[0], color="black", lw=1.2)
        cols = {k: np.asarray(r[k], dtype=float) for k in (
            "x", "y", "z", "phi", "theta", "psi", "alpha", "beta", "x_load", "y_load",
            "z_load", "x_ref", "y_ref", "z_ref")}  # fmt: skip
        return {"ax": ax, "run": r, "cols": cols, "frame": frame, "arms": arms,
                "rotors": rotors, "cable": cable_line, "slack": slack_line, "trail": trail,
                "load": load, "snap": snap, "snaps": snaps, "spans": spans, "text": text,
                "state": state, "half": half, "ref": ref, "length": cable,
                "cursor": cursor}  # fmt: skip

    def __len__(self) -> int:
        """Number of frames."""
        return int(self.times.size)

    @staticmethod
    def _index(t: NDArray, time: float) -> int:
        """The last sample at or before ``time``."""
        return int(np.clip(np.searchsorted(t, time + 1e-12, side="right") - 1, 0, t.size - 1))

    def cable_points(self, k: int, panel: int = 0) -> NDArray[np.float64]:
        """The drawn cable of frame ``k`` in panel ``panel``, points (n, 3), m (UAV first)."""
        p = self.panels[panel]
        c, t = p["cols"], np.asarray(p["run"].t)
        j = self._index(t, float(self.times[k]))
        centre = np.array([c["x"][j], c["y"][j], c["z"][j]])
        load = np.array([c["x_load"][j], c["y_load"][j], c["z_load"][j]])
        return slack_cable(centre, load, p["length"])

    def is_slack(self, k: int, panel: int = 0) -> bool:
        """Whether the record says the cable is slack at frame ``k`` (inside a slack interval)."""
        p = self.panels[panel]
        time = float(self.times[k])
        return bool(np.any((p["spans"][:, 0] <= time) & (time < p["spans"][:, 1])))

    def draw(self, k: int) -> None:
        """Move every artist to frame ``k``."""
        time = float(self.times[k])
        for n, p in enumerate(self.panels):
            c, t = p["cols"], np.asarray(p["run"].t)
            j = self._index(t, time)
            centre = np.array([c["x"][j], c["y"][j], c["z"][j]])
            R = body_to_world(c["phi"][j], c["theta"][j], c["psi"][j])
            tips = centre + p["frame"].arms() @ R.T
            for a, (u, v) in zip(p["arms"], ((0, 2), (1, 3)), strict=True):
                seg = np.stack([tips[u], tips[v]])
                a.set_data_3d(seg[:, 0], seg[:, 1], seg[:, 2])
            for rotor, tip in zip(p["rotors"], p["frame"].arms(), strict=True):
                ring = centre + p["frame"].rotor(tip) @ R.T
                rotor.set_data_3d(ring[:, 0], ring[:, 1], ring[:, 2])
            load = np.array([c["x_load"][j], c["y_load"][j], c["z_load"][j]])
            pts = self.cable_points(k, n)
            slack = float(np.linalg.norm(load - centre)) < p["length"] * (1 - 1e-3)
            shown, hidden = (p["slack"], p["cable"]) if slack else (p["cable"], p["slack"])
            shown.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
            hidden.set_data_3d([], [], [])
            i0 = self._index(t, time - self.trail)
            p["trail"].set_data_3d(c["x_load"][i0 : j + 1], c["y_load"][i0 : j + 1],
                                   c["z_load"][i0 : j + 1])  # fmt: skip
            p["load"].set_data_3d([load[0]], [load[1]], [load[2]])
            ts = p["snaps"][:, 0]
            recent = p["snaps"][(ts <= time) & (ts > time - SNAP_MARK_S)]
            if recent.shape[0]:
                p["snap"].set_data_3d([load[0]], [load[1]], [load[2]])
                p["state"].set_text(f"snap {recent[-1, 2]:.3g} N s")
            else:
                p["snap"].set_data_3d([], [], [])
                p["state"].set_text("cable slack" if self.is_slack(k, n) else "")
            p["ref"].set_data_3d([c["x_ref"][j]], [c["y_ref"][j]], [c["z_ref"][j]])
            p["cursor"].set_xdata([time, time])
            h, ax = p["half"], p["ax"]
            ax.set_xlim(centre[0] - h, centre[0] + h)
            ax.set_ylim(centre[1] - h, centre[1] + h)
            ax.set_zlim(centre[2] - h, centre[2] + h)
            p["text"].set_text(
                f"t = {time:6.2f} s\nα = {math.degrees(c['alpha'][j]):+6.2f}°\n"
                f"β = {math.degrees(c['beta'][j]):+6.2f}°"
            )

    def render(self, k: int) -> NDArray[np.uint8]:
        """Frame ``k`` as an RGB image, shape (height, width, 3)."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.draw(k)
        canvas = self.fig.canvas
        if not isinstance(canvas, FigureCanvasAgg):
            canvas = FigureCanvasAgg(self.fig)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def pixel(self, point: Any, panel: int = 0) -> tuple[float, float]:
        """Where the 3-D ``point`` (m) lands in the image of the last frame, (column, row).

        Uses matplotlib's own 3-D projection of the panel (call after :meth:`render`).
        """
        from mpl_toolkits.mplot3d import proj3d

        ax = self.panels[panel]["ax"]
        xs, ys, _ = proj3d.proj_transform(point[0], point[1], point[2], ax.get_proj())
        col, row_up = ax.transData.transform((xs, ys))
        height = self.fig.bbox.height
        return float(col), float(height - row_up)

    def load_pixel(self, k: int, panel: int = 0) -> tuple[float, float]:
        """Where the recorded load position of frame ``k`` lands in the image, (column, row)."""
        p = self.panels[panel]
        c, t = p["cols"], np.asarray(p["run"].t)
        j = self._index(t, float(self.times[k]))
        return self.pixel((c["x_load"][j], c["y_load"][j], c["z_load"][j]), panel)

    def uav_pixel(self, k: int, panel: int = 0) -> tuple[float, float]:
        """Where the recorded UAV position of frame ``k`` lands in the image, (column, row)."""
        p = self.panels[panel]
        c, t = p["cols"], np.asarray(p["run"].t)
        j = self._index(t, float(self.times[k]))
        return self.pixel((c["x"][j], c["y"][j], c["z"][j]), panel)


def write_animation(
    animation: Animation,
    path: str | Path,
    fmt: str | None = None,
    progress: Callable[[int], None] | None = None,
) -> Path:
    """Render every frame into ``path`` (MP4 or GIF), atomically.

    Parameters
    ----------
    animation : Animation
    path : str or Path
        Output file; its suffix gives the format unless ``fmt`` is given.
    fmt : {"mp4", "gif"}, optional
    progress : callable, optional
        Called with the number of frames done after each frame.
    """
    import os
    import tempfile

    path = Path(path)
    fmt = (fmt or path.suffix.lstrip(".")).lower()
    if fmt not in ANIMATION_FORMATS:
        raise ValueError(f"animation format must be one of {', '.join(ANIMATION_FORMATS)}")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".{fmt}", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        if fmt == "mp4":
            _write_mp4(animation, tmp, progress)
        else:
            _write_gif(animation, tmp, progress)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _even(frame: NDArray) -> NDArray:
    """Crop to even width and height (H.264 with yuv420p needs them)."""
    h, w = frame.shape[0] - frame.shape[0] % 2, frame.shape[1] - frame.shape[1] % 2
    return np.ascontiguousarray(frame[:h, :w])


def _write_mp4(animation: Animation, path: Path, progress: Callable[[int], None] | None) -> None:
    import imageio_ffmpeg

    first = _even(animation.render(0))
    writer = imageio_ffmpeg.write_frames(
        str(path),
        (first.shape[1], first.shape[0]),
        fps=animation.fps,
        codec="libx264",
        pix_fmt_out="yuv420p",
        macro_block_size=1,
        output_params=["-movflags", "+faststart"],
        ffmpeg_log_level="error",
    )
    writer.send(None)
    try:
        writer.send(first)
        if progress:
            progress(1)
        for k in range(1, len(animation)):
            writer.send(_even(animation.render(k)))
            if progress:
                progress(k + 1)
    finally:
        writer.close()


def _write_gif(animation: Animation, path: Path, progress: Callable[[int], None] | None) -> None:
    from PIL import Image

    frames = []
    for k in range(len(animation)):
        img = Image.fromarray(animation.render(k))
        frames.append(
            img.quantize(colors=128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        )
        if progress:
            progress(k + 1)
    frames[0].save(path, format="GIF", save_all=True, append_images=frames[1:],
                   duration=round(1000 / animation.fps), loop=0, disposal=1)  # fmt: skip

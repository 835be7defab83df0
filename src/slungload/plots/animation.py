"""Animations of runs: the UAV at its attitude, the cable, the load, the path, side by side.

:class:`Animation` draws one 3-D panel per run (a comparison side by side): the
UAV body with its four arms and rotors turned by its recorded attitude, the cable
from the UAV to the recorded load position, the reference path, a trail of the
load, and the time and swing angles. The camera follows each UAV. Frames are
taken every ``speed / fps`` seconds of simulated time; :func:`write_animation`
writes MP4 (H.264 through the ffmpeg binary of the ``imageio-ffmpeg`` package) or
GIF (Pillow). Needs the ``animation`` extra for MP4.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.plots.flight import new_figure, run_colour

ANIMATION_FORMATS = ("mp4", "gif")
LOAD_COLOUR = "#d0006f"
"""The load's marker colour (used by nothing else in a frame, so tests can find it)."""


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
        ``{label: run}``; a run has ``.t`` (s) and the signals ``x, y, z, phi, theta,
        psi, alpha, beta, x_load, y_load, z_load, x_ref, y_ref, z_ref``.
    arm_lengths : mapping
        ``{label: arm length L}`` (m) of each run's UAV.
    cable_lengths : mapping
        ``{label: cable length l}`` (m), to size the camera's window.
    fps, speed : float
        See :func:`frame_times`.
    trail : float
        Seconds of the load's past path drawn behind it.
    size : (float, float)
        Size of one panel, inches; ``dpi`` sets the pixels.
    """

    def __init__(
        self,
        runs: Mapping[str, Any],
        arm_lengths: Mapping[str, float],
        cable_lengths: Mapping[str, float],
        fps: float = 25.0,
        speed: float = 1.0,
        trail: float = 4.0,
        size: tuple[float, float] = (4.8, 4.8),
        dpi: float = 100.0,
    ) -> None:
        if not runs:
            raise ValueError("nothing to animate: no runs")
        self.runs = dict(runs)
        t_end = min(float(r.t[-1]) for r in self.runs.values())
        t0 = max(float(r.t[0]) for r in self.runs.values())
        self.times = frame_times(t_end, fps, speed, t0)
        self.fps, self.trail, self.dpi = fps, trail, dpi
        n = len(self.runs)
        self.fig = new_figure(figsize=(size[0] * n, size[1]), dpi=dpi, layout=None)
        self.fig.subplots_adjust(left=0.0, right=1.0, bottom=0.06, top=0.92, wspace=0.0)
        self.panels: list[dict[str, Any]] = []
        for i, (label, r) in enumerate(self.runs.items()):
            self.panels.append(self._panel(i, n, label, r, arm_lengths[label],
                                           cable_lengths[label]))  # fmt: skip

    def _panel(self, i: int, n: int, label: str, r: Any, arm: float, cable: float) -> dict:
        ax = self.fig.add_subplot(1, n, i + 1, projection="3d")
        colour = run_colour(i)
        ax.plot(r["x_ref"], r["y_ref"], r["z_ref"], color="black", lw=0.8, alpha=0.6,
                label="reference path")  # fmt: skip
        frame = Airframe(arm, 0.35 * arm)
        arms = [ax.plot([], [], [], color=colour, lw=2.5)[0] for _ in range(2)]
        rotors = [ax.plot([], [], [], color="0.25", lw=1.0)[0] for _ in range(4)]
        (cable_line,) = ax.plot([], [], [], color="0.2", lw=1.0, label="cable")
        (trail,) = ax.plot([], [], [], color=LOAD_COLOUR, lw=0.8, alpha=0.5, label="load trail")
        (load,) = ax.plot([], [], [], "o", color=LOAD_COLOUR, ms=7, label="load")
        (ref,) = ax.plot([], [], [], "x", color="black", ms=6, label="reference now")
        half = max(0.5, 1.5 * (cable + arm))
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x (m)", labelpad=-4)
        ax.set_ylabel("y (m)", labelpad=-4)
        ax.set_zlabel("z (m)", labelpad=-4)
        ax.tick_params(labelsize=7, pad=-2)
        ax.set_title(label, fontsize="medium", color=colour)
        text = ax.text2D(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8,
                         family="monospace")  # fmt: skip
        if i == 0:
            self.fig.legend(loc="lower center", ncol=5, fontsize=7, frameon=False)
        cols = {k: np.asarray(r[k], dtype=float) for k in (
            "x", "y", "z", "phi", "theta", "psi", "alpha", "beta", "x_load", "y_load",
            "z_load", "x_ref", "y_ref", "z_ref")}  # fmt: skip
        return {"ax": ax, "run": r, "cols": cols, "frame": frame, "arms": arms,
                "rotors": rotors, "cable": cable_line, "trail": trail, "load": load,
                "text": text, "half": half, "ref": ref}  # fmt: skip

    def __len__(self) -> int:
        """Number of frames."""
        return int(self.times.size)

    @staticmethod
    def _index(t: NDArray, time: float) -> int:
        """The last sample at or before ``time``."""
        return int(np.clip(np.searchsorted(t, time + 1e-12, side="right") - 1, 0, t.size - 1))

    def draw(self, k: int) -> None:
        """Move every artist to frame ``k``."""
        time = float(self.times[k])
        for p in self.panels:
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
            p["cable"].set_data_3d([centre[0], load[0]], [centre[1], load[1]],
                                   [centre[2], load[2]])  # fmt: skip
            i0 = self._index(t, time - self.trail)
            p["trail"].set_data_3d(c["x_load"][i0 : j + 1], c["y_load"][i0 : j + 1],
                                   c["z_load"][i0 : j + 1])  # fmt: skip
            p["load"].set_data_3d([load[0]], [load[1]], [load[2]])
            p["ref"].set_data_3d([c["x_ref"][j]], [c["y_ref"][j]], [c["z_ref"][j]])
            h, ax = p["half"], p["ax"]
            ax.set_xlim(centre[0] - h, centre[0] + h)
            ax.set_ylim(centre[1] - h, centre[1] + h)
            ax.set_zlim(centre[2] - 1.5 * h, centre[2] + 0.5 * h)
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

    def load_pixel(self, k: int, panel: int = 0) -> tuple[float, float]:
        """Where the recorded load position of frame ``k`` lands in the image, (column, row).

        Uses matplotlib's own 3-D projection of the panel (call after :meth:`render`).
        """
        from mpl_toolkits.mplot3d import proj3d

        p = self.panels[panel]
        c, t = p["cols"], np.asarray(p["run"].t)
        j = self._index(t, float(self.times[k]))
        ax = p["ax"]
        xs, ys, _ = proj3d.proj_transform(c["x_load"][j], c["y_load"][j], c["z_load"][j],
                                          ax.get_proj())  # fmt: skip
        col, row_up = ax.transData.transform((xs, ys))
        height = self.fig.bbox.height
        return float(col), float(height - row_up)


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

"""Frames of an episode: side and top view of the UAV, the cable, the load and the reference.

Each frame shows the reference path from the episode's start to now (dashed grey)
and the next :data:`LOOK_AHEAD_S` of it (dotted), the reference point now (x), the
UAV's path so far (blue), the UAV (square), the cable and the load (red). The UAV's
path holds every state handed to :meth:`Renderer.record` and every state drawn, so
a frame drawn only at the end of an episode shows the whole flight when each step's
state was recorded.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.model.dynamics import cable_direction_kernel
from slungload.sim.trajectories import Trajectory

LOOK_AHEAD_S = 2.0
"""Seconds of the reference ahead of the current time drawn in each frame."""

REFERENCE_SAMPLES = 200
"""Points of the reference path drawn from the start to now (and as many ahead, at most)."""


class Renderer:
    """Draws the current state with matplotlib (Agg for ``"rgb_array"``).

    Parameters
    ----------
    mode : {"rgb_array", "human"}
        Return an RGB array, or draw into a window.
    trajectory : Trajectory
        The reference, drawn from the episode's start to :data:`LOOK_AHEAD_S` ahead.
    """

    def __init__(self, mode: str, trajectory: Trajectory) -> None:
        if mode == "rgb_array":
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.fig = Figure(figsize=(6.4, 3.2), dpi=80)
            FigureCanvasAgg(self.fig)
        else:
            import matplotlib.pyplot as plt

            plt.ion()
            self.fig = plt.figure(figsize=(6.4, 3.2), dpi=80)
        self.mode = mode
        self.trajectory = trajectory
        self.path: list[NDArray[np.float64]] = []
        self.times: list[float] = []

    def clear(self) -> None:
        """Forget the path of the last episode."""
        self.path.clear()
        self.times.clear()

    def record(self, t: float, x: NDArray[np.float64]) -> None:
        """Add the UAV position of state ``x`` (16) at time ``t`` (s) to the path drawn."""
        if self.times and t <= self.times[-1]:
            return  # drawn already (a render right after a step)
        self.path.append(np.array(x[:3], dtype=float))
        self.times.append(float(t))

    def reference_path(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Reference positions (m), shape (n, 3): from 0 to ``t``, and ``LOOK_AHEAD_S`` beyond."""
        past = np.linspace(0.0, t, REFERENCE_SAMPLES) if t > 0 else np.zeros(1)
        ahead = np.linspace(t, t + LOOK_AHEAD_S, REFERENCE_SAMPLES // 4)
        pos = self.trajectory.reference
        return (np.array([pos(s).position for s in past]),
                np.array([pos(s).position for s in ahead]))  # fmt: skip

    def draw(self, t: float, x: NDArray[np.float64], cable_length: float) -> Any:
        """Draw time ``t`` (s), state ``x`` (16) and a cable of ``cable_length`` (m)."""
        self.record(t, x)
        nx, ny, nz = cable_direction_kernel(x[6], x[7])
        load = x[:3] + cable_length * np.array([nx, ny, nz])
        path = np.array(self.path)
        ref, ahead = self.reference_path(t)
        now = np.asarray(self.trajectory.reference(t).position, dtype=float)
        self.fig.clear()
        for j, (a, b, label) in enumerate(((0, 2, ("x (m)", "z (m)")), (0, 1, ("x (m)", "y (m)")))):
            ax = self.fig.add_subplot(1, 2, j + 1)
            ax.plot(ref[:, a], ref[:, b], "--", color="0.55", lw=1, label="reference")
            ax.plot(ahead[:, a], ahead[:, b], ":", color="0.55", lw=1)
            ax.plot(now[a], now[b], "x", color="black", ms=6, label="reference now")
            ax.plot(path[:, a], path[:, b], color="C0", lw=1, label="UAV path")
            ax.plot([x[a], load[a]], [x[b], load[b]], color="k", lw=1)
            ax.plot(x[a], x[b], "s", color="C0")
            ax.plot(load[a], load[b], "o", color="C3", label="load")
            ax.set_xlabel(label[0])
            ax.set_ylabel(label[1])
            ax.set_aspect("equal", adjustable="datalim")
            if j == 1:
                ax.legend(loc="best", fontsize=6)
        self.fig.suptitle(f"t = {t:.2f} s", fontsize=9)
        self.fig.tight_layout()
        if self.mode == "human":
            import matplotlib.pyplot as plt

            self.fig.canvas.draw_idle()
            plt.pause(0.001)
            return None
        self.fig.canvas.draw()
        rgba = np.asarray(self.fig.canvas.buffer_rgba())  # type: ignore[attr-defined]  # Agg
        return np.ascontiguousarray(rgba[..., :3])

    def close(self) -> None:
        """Close the window (human mode)."""
        if self.mode == "human":
            import matplotlib.pyplot as plt

            plt.close(self.fig)

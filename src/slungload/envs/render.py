"""Frames of an episode: side and top view of the UAV, the cable, the load and the reference."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.model.dynamics import cable_direction_kernel
from slungload.sim.trajectories import Trajectory


class Renderer:
    """Draws the current state with matplotlib (Agg for ``"rgb_array"``).

    Parameters
    ----------
    mode : {"rgb_array", "human"}
        Return an RGB array, or draw into a window.
    trajectory : Trajectory
        The reference, drawn as a path over the episode so far.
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

    def draw(self, t: float, x: NDArray[np.float64], cable_length: float) -> Any:
        """Draw time ``t`` (s), state ``x`` (16) and a cable of ``cable_length`` (m)."""
        self.path.append(np.array(x[:3]))
        self.times.append(t)
        nx, ny, nz = cable_direction_kernel(x[6], x[7])
        load = x[:3] + cable_length * np.array([nx, ny, nz])
        path = np.array(self.path)
        every = max(1, len(self.times) // 200)
        ref = np.array([self.trajectory.reference(s).position for s in self.times[::every]])
        self.fig.clear()
        for j, (a, b, label) in enumerate(((0, 2, ("x (m)", "z (m)")), (0, 1, ("x (m)", "y (m)")))):
            ax = self.fig.add_subplot(1, 2, j + 1)
            ax.plot(ref[:, a], ref[:, b], "--", color="0.6", lw=1, label="reference")
            ax.plot(path[:, a], path[:, b], color="C0", lw=1, label="UAV")
            ax.plot([x[a], load[a]], [x[b], load[b]], color="k", lw=1)
            ax.plot(x[a], x[b], "s", color="C0")
            ax.plot(load[a], load[b], "o", color="C3", label="load")
            ax.set_xlabel(label[0])
            ax.set_ylabel(label[1])
            ax.set_aspect("equal", adjustable="datalim")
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

"""Figures of closed-loop runs: the paper's Figs. 4-6, fuzzy gains and tracking errors.

Each function takes runs as a mapping ``{label: result}``, where a result is
anything with ``.t`` (s) and ``result[name]`` giving a recorded signal (see
:data:`slungload.sim.simulator.SIGNAL_NAMES`). Angles are plotted in degrees.
Colours follow the paper: desired black, PID blue, fuzzy PID red (in Fig. 4:
UAV blue, load red).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

CONTROLLER_COLOURS = (
    "tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange",
    "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray",
)  # fmt: skip
CHANNELS = ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")


def _figure(**kwargs: Any) -> Any:
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def trajectory_3d(runs: Mapping[str, Any]) -> Any:
    """The paper's Fig. 4: desired path (black), UAV (blue) and load (red), one panel per run."""
    fig = _figure(figsize=(5.5 * len(runs), 5.0), layout="constrained")
    for i, (label, r) in enumerate(runs.items()):
        ax = fig.add_subplot(1, len(runs), i + 1, projection="3d")
        ax.plot(r["x_ref"], r["y_ref"], r["z_ref"], color="black", lw=1.2, label="desired")
        ax.plot(r["x"], r["y"], r["z"], color="tab:blue", lw=1.0, label="UAV")
        ax.plot(r["x_load"], r["y_load"], r["z_load"], color="tab:red", lw=0.8, label="load")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        ax.set_title(f"Spatial trajectory: {label}")
        ax.legend(loc="upper left")
    return fig


def position_responses(runs: Mapping[str, Any]) -> Any:
    """The paper's Fig. 5: x, y, z against time; desired black, one colour per run."""
    fig = _figure(figsize=(8.0, 8.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    first = next(iter(runs.values()))
    for ax, name in zip(axes, ("x", "y", "z"), strict=True):
        ax.plot(first.t, first[f"{name}_ref"], color="black", lw=1.2, label="desired")
        for (label, r), c in zip(runs.items(), CONTROLLER_COLOURS, strict=False):
            ax.plot(r.t, r[name], color=c, lw=1.0, label=label)
        ax.set_ylabel(f"{name} (m)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("UAV position response")
    return fig


def swing_responses(runs: Mapping[str, Any]) -> Any:
    """The paper's Fig. 6: swing angles alpha and beta (deg) against time, one colour per run."""
    fig = _figure(figsize=(8.0, 6.0), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, name in zip(axes, ("alpha", "beta"), strict=True):
        for (label, r), c in zip(runs.items(), CONTROLLER_COLOURS, strict=False):
            ax.plot(r.t, np.degrees(r[name]), color=c, lw=1.0, label=label)
        ax.set_ylabel(f"{name} (deg)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Load swing angles")
    return fig


def tracking_errors(runs: Mapping[str, Any]) -> Any:
    """Tracking errors ``reference - position`` (m) per axis, one colour per run."""
    fig = _figure(figsize=(8.0, 7.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for ax, name in zip(axes, ("x", "y", "z"), strict=True):
        for (label, r), c in zip(runs.items(), CONTROLLER_COLOURS, strict=False):
            ax.plot(r.t, r[f"{name}_ref"] - r[name], color=c, lw=1.0, label=label)
        ax.set_ylabel(f"e_{name} (m)")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Tracking errors (symmetric log scale)")
    return fig


def fuzzy_gains(result: Any, base_gains: Mapping[str, tuple[float, float, float]]) -> Any:
    """Gains ``K / K0`` of each channel over time (the fuzzy tuner's corrections).

    Parameters
    ----------
    result
        A run with the ``kp_<channel>``, ``ki_<channel>``, ``kd_<channel>`` signals.
    base_gains : mapping
        ``{channel: (kp0, ki0, kd0)}``; channels whose base gain is 0 are skipped.
    """
    fig = _figure(figsize=(8.0, 8.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for j, (ax, k) in enumerate(zip(axes, ("kp", "ki", "kd"), strict=True)):
        for c in CHANNELS:
            k0 = base_gains.get(c, (0.0, 0.0, 0.0))[j]
            if k0 > 0:
                ax.plot(result.t, result[f"{k}_{c}"] / k0, lw=0.9, label=c)
        ax.set_ylabel(f"{k.upper()[0]}{k[1]} / {k.upper()[0]}{k[1]}0")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", ncol=4, fontsize="small")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Fuzzy-corrected gains relative to the base gains")
    return fig


def save_figure(fig: Any, path: Any, dpi: int = 120) -> None:
    """Save ``fig`` as PNG to ``path`` atomically (temporary file, then rename)."""
    import io

    from slungload._io import write_bytes_atomic

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    write_bytes_atomic(path, buf.getvalue())

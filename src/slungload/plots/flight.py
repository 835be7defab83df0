"""Figures of closed-loop runs: the paper's Figs. 4-6, fuzzy gains and tracking errors.

Each function takes runs as a mapping ``{label: run}``, where a run is anything
with ``.t`` (s) and ``run[name]`` giving a recorded signal (see
:data:`slungload.sim.simulator.SIGNAL_NAMES`). Angles are plotted in degrees.
Colours follow the paper: desired black, PID blue, fuzzy PID red (in Fig. 4:
UAV blue, load red).

Multi-panel figures take ``fig=None`` (a ``Figure`` or ``SubFigure`` to draw
into) and return the figure. A figure made here (``fig=None``) gets a fixed
layout, margins and gaps in inches (:func:`fixed_layout`), not matplotlib's
constrained layout: these layouts are known in advance, and constrained layout
measured every text of the figure, then drew it twice, which was two thirds of
the time a figure took to save.
Figs. 5 and 6 add a panel that zooms on the start-up transient (0-3 s by
default), where the controllers differ most.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from slungload.plots import events

CONTROLLER_COLOURS = (
    "tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange",
    "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray",
)  # fmt: skip
CHANNELS = ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")
CHANNEL_LABELS = {
    "x": "x",
    "y": "y",
    "z": "z",
    "phi": "roll φ",
    "theta": "pitch θ",
    "psi": "yaw ψ",
    "alpha": "swing α",
    "beta": "swing β",
}
"""Legend names of the control channels (physical meaning plus the paper's symbol)."""

POSITION_LABELS = {
    "x": "x position (m)",
    "y": "y position (m)",
    "z": "altitude z (m)",
}
SWING_LABELS = {
    "alpha": "swing α, y-z plane (deg)",
    "beta": "swing β, towards x (deg)",
}
TRANSIENT = (0.0, 3.0)
"""Default start-up window (s) shown zoomed in Figs. 5 and 6."""

FORMATS = ("png", "pdf", "svg")
"""File formats :func:`save_figure` writes (pdf and svg are vector)."""


def load_matplotlib() -> None:
    """Import what drawing a figure needs (matplotlib, its Agg backend, 3-D axes).

    The figures import it on first use; a command can call this ahead, in another
    thread while its simulations run, so that drawing does not wait for it.
    """
    import matplotlib.backends.backend_agg
    import matplotlib.figure
    import matplotlib.ticker  # noqa: F401
    import mpl_toolkits.mplot3d  # noqa: F401


def new_figure(**kwargs: Any) -> Any:
    """A ``matplotlib.figure.Figure`` not attached to pyplot (nothing to close)."""
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    return Figure(**kwargs)


def _target(fig: Any, figsize: tuple[float, float]) -> tuple[Any, bool]:
    """``(fig, made)``: the figure given, or a new one without layout engine (made=True)."""
    if fig is None:
        return new_figure(figsize=figsize, layout=None), True
    return fig, False


def fixed_layout(
    fig: Any,
    left: float,
    right: float,
    bottom: float,
    top: float,
    wspace: float = 0.0,
    hspace: float = 0.0,
) -> None:
    """Place the subplot grid of ``fig`` with margins and gaps given in inches.

    Parameters
    ----------
    fig : Figure
        A figure whose axes share one grid (``fig.subplots`` or ``add_subplot``).
    left, right, bottom, top : float
        Margins between the figure edge and the grid of axes, inches.
    wspace, hspace : float
        Gaps between columns and between rows of axes, inches.

    Notes
    -----
    matplotlib takes the gaps as fractions of the mean axes width (height);
    with ``n`` columns in a figure ``W`` wide, an axes is
    ``(W - left - right - (n - 1) wspace) / n`` wide.
    """
    w, h = fig.get_size_inches()
    grid = fig.axes[0].get_subplotspec().get_gridspec()
    nrows, ncols = grid.get_geometry()
    ax_w = (w - left - right - (ncols - 1) * wspace) / ncols
    ax_h = (h - top - bottom - (nrows - 1) * hspace) / nrows
    fig.subplots_adjust(
        left=left / w,
        right=1.0 - right / w,
        bottom=bottom / h,
        top=1.0 - top / h,
        wspace=wspace / ax_w,
        hspace=hspace / ax_h,
    )


def _suptitle(fig: Any, title: str, made: bool) -> None:
    """The figure title, 0.12 in below the top edge of a figure made here."""
    if made:
        h = fig.get_size_inches()[1]
        fig.suptitle(title, y=1.0 - 0.12 / h, va="top")
    else:
        fig.suptitle(title)


def _root(fig: Any) -> Any:
    """The top-level ``Figure`` of a figure or subfigure."""
    return getattr(fig, "figure", None) or fig


def run_colour(i: int) -> str:
    """The colour of the ``i``-th run of a figure (matplotlib name, ``"tab:"`` prefixed)."""
    return CONTROLLER_COLOURS[i % len(CONTROLLER_COLOURS)]


def run_colours(runs: Mapping[str, Any]) -> list[str]:
    """:func:`run_colour` of each run of ``runs``, in order."""
    return [run_colour(i) for i in range(len(runs))]


def trajectory_3d(runs: Mapping[str, Any], fig: Any = None, title: bool = True) -> Any:
    """The paper's Fig. 4: desired path (black, dashed, on top), UAV (blue), load (red), per run.

    Parameters
    ----------
    runs : mapping
        ``{label: run}`` with the ``x, y, z`` (m), ``x_ref...`` and ``x_load...`` signals.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.
    title : bool
        Put the run's label above each panel.
    """
    from matplotlib.ticker import MaxNLocator

    fig, made = _target(fig, (5.2 * len(runs), 5.0))
    for i, (label, r) in enumerate(runs.items()):
        ax = fig.add_subplot(1, len(runs), i + 1, projection="3d")
        ax.plot(r["x"], r["y"], r["z"], color="tab:blue", lw=1.0, label="UAV")
        ax.plot(r["x_load"], r["y_load"], r["z_load"], color="tab:red", lw=0.7, label="load")
        # dashed and on top: where the UAV tracks it, both stay visible
        ax.plot(r["x_ref"], r["y_ref"], r["z_ref"], color="black", lw=1.0, ls=(0, (4, 3)),
                label="desired (UAV)")  # fmt: skip
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize=8, pad=1)
        ax.set_xlabel("x (m)", labelpad=8)
        ax.set_ylabel("y (m)", labelpad=8)
        ax.set_zlabel("altitude z (m)", labelpad=8)
        ax.set_box_aspect(None, zoom=0.85)
        if title:
            ax.set_title(label)
        if i == 0:
            ax.legend(loc="upper left", fontsize="small")
    if made:
        fixed_layout(fig, 0.1, 0.25, 0.1, 0.35 if title else 0.1, wspace=0.3)
    return fig


def _time_panels(
    fig: Any,
    names: tuple[str, ...],
    transient: tuple[float, float] | None,
) -> tuple[list[Any], list[Any]]:
    """Rows of (full run, zoomed start-up) axes; the zoom column is empty without transient."""
    if transient is None:
        axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)
        return [a[0] for a in axes], []
    axes = fig.subplots(
        len(names), 2, sharex="col", squeeze=False, gridspec_kw={"width_ratios": (3.0, 1.2)}
    )
    return [a[0] for a in axes], [a[1] for a in axes]


def _zoom_limits(ax: Any, lines: list[tuple[np.ndarray, np.ndarray]], window: tuple) -> None:
    """Fit the y range of ``ax`` to the samples of ``lines`` inside the time ``window``."""
    lo, hi = np.inf, -np.inf
    for t, y in lines:
        sel = (t >= window[0]) & (t <= window[1]) & np.isfinite(y)
        if np.any(sel):
            lo, hi = min(lo, float(np.min(y[sel]))), max(hi, float(np.max(y[sel])))
    if np.isfinite(lo):
        pad = 0.06 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(*window)


def _response_figure(
    runs: Mapping[str, Any],
    series: Mapping[str, tuple[str, Any]],
    reference: bool,
    fig: Any,
    figsize: tuple[float, float],
    transient: tuple[float, float] | None,
    title: str | None,
) -> Any:
    fig, made = _target(fig, figsize)
    names = tuple(series)
    full, zoom = _time_panels(fig, names, transient)
    colours = run_colours(runs)
    first = next(iter(runs.values()))
    for row, name in enumerate(names):
        ylabel, convert = series[name]
        drawn: list[tuple[np.ndarray, np.ndarray]] = []
        targets = [full[row], *([zoom[row]] if zoom else [])]
        for ax in targets:
            if reference:
                ax.plot(first.t, convert(first[f"{name}_ref"]), color="black", lw=1.3,
                        label="desired")  # fmt: skip
            for (label, r), c in zip(runs.items(), colours, strict=True):
                ax.plot(r.t, convert(r[name]), color=c, lw=1.0, label=label)
            ax.grid(True, alpha=0.3)
        if zoom and transient is not None:
            if reference:
                drawn.append((first.t, convert(first[f"{name}_ref"])))
            drawn += [(r.t, convert(r[name])) for r in runs.values()]
            _zoom_limits(zoom[row], drawn, transient)
            full[row].axvspan(*transient, color="0.85", alpha=0.5, lw=0, zorder=0)
        full[row].set_ylabel(ylabel)
    events.mark_runs([*full, *zoom], runs, colours)  # slack shaded, snaps (plots/events.py)
    full[0].legend(loc="best", fontsize="small")
    full[-1].set_xlabel("time t (s)")
    if zoom and transient is not None:
        zoom[0].set_title(f"start-up, {transient[0]:g}-{transient[1]:g} s", fontsize="medium")
        zoom[-1].set_xlabel("time t (s)")
    if title:
        _suptitle(fig, title, made)
    if made:
        top = (0.4 if title else 0.1) + (0.25 if zoom else 0.0)
        fixed_layout(fig, 0.85, 0.15, 0.55, top, wspace=0.6, hspace=0.2)
    return fig


def _identity(v: np.ndarray) -> np.ndarray:
    return v


def position_responses(
    runs: Mapping[str, Any],
    fig: Any = None,
    transient: tuple[float, float] | None = TRANSIENT,
    title: str | None = "UAV position response",
) -> Any:
    """The paper's Fig. 5: x, y, z (m) against time; desired black, one colour per run.

    Parameters
    ----------
    runs : mapping
        ``{label: run}``.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.
    transient : (float, float) or None
        Time window (s) of the zoomed start-up column; None for no zoom.
    title : str or None
        Figure title; None for none (a caption in the paper instead).
    """
    series = {n: (POSITION_LABELS[n], _identity) for n in ("x", "y", "z")}
    return _response_figure(runs, series, True, fig, (9.0, 7.5), transient, title)


def swing_responses(
    runs: Mapping[str, Any],
    fig: Any = None,
    transient: tuple[float, float] | None = TRANSIENT,
    title: str | None = "Load swing angles",
) -> Any:
    """The paper's Fig. 6: swing angles alpha and beta (deg) against time, one colour per run.

    Parameters are those of :func:`position_responses`.
    """
    series = {n: (SWING_LABELS[n], np.degrees) for n in ("alpha", "beta")}
    return _response_figure(runs, series, False, fig, (9.0, 5.5), transient, title)


def tracking_errors(
    runs: Mapping[str, Any], fig: Any = None, title: str | None = "Tracking errors"
) -> Any:
    """Tracking errors ``reference - position`` (m) per axis, symmetric log scale, per run."""
    fig, made = _target(fig, (8.0, 7.0))
    axes = fig.subplots(3, 1, sharex=True)
    for ax, name in zip(axes, ("x", "y", "z"), strict=True):
        for (label, r), c in zip(runs.items(), run_colours(runs), strict=True):
            ax.plot(r.t, r[f"{name}_ref"] - r[name], color=c, lw=0.9, label=label)
        ax.set_ylabel(f"error {name}_ref - {name} (m)")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.grid(True, alpha=0.3)
    events.mark_runs(axes, runs, run_colours(runs))  # slack shaded, snaps (plots/events.py)
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time t (s)")
    if title:
        _suptitle(fig, f"{title} (symmetric log scale, linear within ±1 mm)", made)
    if made:
        fixed_layout(fig, 1.0, 0.15, 0.55, 0.5 if title else 0.15, hspace=0.2)
    return fig


GAIN_STYLES = {
    "x": ("tab:blue", "-"),
    "y": ("tab:orange", "-"),
    "z": ("tab:green", "-"),
    "phi": ("tab:red", "--"),
    "theta": ("tab:purple", "--"),
    "psi": ("tab:brown", ":"),
    "alpha": ("tab:pink", "-."),
    "beta": ("tab:gray", "-."),
}
"""Colour and dash per channel in :func:`fuzzy_gains` (told apart without colour too)."""
GAIN_GROUPS = ("position and swing channels", "attitude channels")


def fuzzy_gains(
    run: Any,
    base_gains: Mapping[str, tuple[float, float, float]],
    fig: Any = None,
    title: str | None = "Fuzzy-corrected gains relative to the base gains",
) -> Any:
    """Gains ``K / K0`` of each channel over time (the fuzzy tuner's corrections).

    Parameters
    ----------
    run
        A run with the ``kp_<channel>``, ``ki_<channel>``, ``kd_<channel>`` signals.
    base_gains : mapping
        ``{channel: (kp0, ki0, kd0)}``; channels whose base gain is 0 are skipped.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.
    title : str or None
        Figure title.

    Notes
    -----
    The attitude gains chatter from one sample to the next (the yaw gain by about
    +-0.6 % at the sampling rate); drawn sample by sample such a trace paints a
    solid band over the others. Each trace is therefore drawn as its mean over
    short windows (line) and its min-max range within each window (shaded, see
    :func:`envelope`), the attitude channels in their own column, each with its
    own dash, the busiest lowest.
    """
    fig, made = _target(fig, (10.0, 7.5))
    axes = fig.subplots(3, 2, sharex=True, squeeze=False)
    groups = (("x", "y", "z", "alpha", "beta"), ("phi", "theta", "psi"))
    for col, (group, heading) in enumerate(zip(groups, GAIN_GROUPS, strict=True)):
        for j, k in enumerate(("kp", "ki", "kd")):
            ax = axes[j][col]
            traces = []
            for c in group:
                k0 = base_gains.get(c, (0.0, 0.0, 0.0))[j]
                if k0 > 0:
                    ratio = run[f"{k}_{c}"] / k0
                    traces.append((float(np.sum(np.abs(np.diff(ratio)))), c, ratio))
            # the busiest trace lowest, so it cannot hide the calmer ones
            rank = {c: i for i, (_, c, _) in enumerate(sorted(traces, key=lambda v: -v[0]))}
            for _, c, ratio in traces:
                colour, dash = GAIN_STYLES[c]
                tm, lo, hi, mean = envelope(run.t, ratio)
                z = 2 + rank[c] / 10
                ax.fill_between(tm, lo, hi, color=colour, alpha=0.25, lw=0, zorder=z)
                ax.plot(tm, mean, color=colour, ls=dash, lw=0.9, label=CHANNEL_LABELS[c],
                        zorder=z)  # fmt: skip
            sym = f"{k[0].upper()}{k[1]}"
            ax.set_ylabel(f"{sym} / {sym}0 (-)")
            ax.grid(True, alpha=0.3)
            if traces:
                ax.legend(loc="upper right", fontsize="x-small", ncol=len(traces))
            else:
                ax.text(0.5, 0.5, f"no channel with {sym}0 > 0", transform=ax.transAxes,
                        ha="center", va="center", color="0.4")  # fmt: skip
        axes[0][col].set_title(heading, fontsize="medium")
        axes[-1][col].set_xlabel("time t (s)")
    events.mark_runs(axes, {"run": run})  # slack shaded, snaps (plots/events.py)
    if title:
        _suptitle(fig, title, made)
    if made:
        fixed_layout(fig, 0.85, 0.15, 0.55, 0.75 if title else 0.4, wspace=0.95, hspace=0.3)
    return fig


def envelope(
    t: np.ndarray, y: np.ndarray, windows: int = 600
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Window-wise time, minimum, maximum and mean of ``y(t)`` over ``windows`` equal slices.

    Shorter signals are returned as they are (min = max = mean = y).

    Returns
    -------
    t_mid, lo, hi, mean : ndarray, shape (min(windows, N),)
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.size <= windows:
        return t, y, y, y
    starts = np.linspace(0, t.size, windows + 1).astype(int)[:-1]
    ends = np.append(starts[1:], t.size)
    return (
        0.5 * (t[starts] + t[ends - 1]),
        np.minimum.reduceat(y, starts),
        np.maximum.reduceat(y, starts),
        np.add.reduceat(y, starts) / (ends - starts),
    )


def figure_bytes(fig: Any, fmt: str = "png", dpi: float = 150.0) -> bytes:
    """Render ``fig`` as ``fmt`` (png, pdf or svg); ``dpi`` sets the resolution of PNG.

    PDF and SVG are vector (text kept as text in SVG, fonts embedded as Type 42 in
    PDF); ``dpi`` then only applies to rasterised parts such as 3-D surfaces.
    """
    import io

    if fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    import matplotlib

    buf = io.BytesIO()
    rc: dict[str, Any] = {"svg.fonttype": "none", "pdf.fonttype": 42, "svg.hashsalt": "slungload"}
    with matplotlib.rc_context(rc):  # type: ignore[arg-type]
        _root(fig).savefig(buf, format=fmt, dpi=dpi, metadata=_metadata(fmt))
    return buf.getvalue()


def _metadata(fmt: str) -> dict[str, Any]:
    # no creation date: the same run gives the same file, bit for bit
    if fmt == "pdf":
        return {"CreationDate": None}
    if fmt == "svg":
        return {"Date": None}
    if fmt == "png":
        return {"Software": None}
    return {}


DEFAULT_DPI = 150.0
"""Resolution of saved figures unless told otherwise, dots per inch."""

_OUTPUT: contextvars.ContextVar[tuple[str | None, float | None]] = contextvars.ContextVar(
    "slungload_figure_output", default=(None, None)
)


@contextlib.contextmanager
def figure_output(fmt: str | None = None, dpi: float | None = None) -> Iterator[None]:
    """Within this block, :func:`save_figure` writes ``fmt`` files at ``dpi``.

    The commands use it so that every figure a study writes (``fig5_position.png``
    ...) comes out as ``fig5_position.pdf`` with ``--format pdf``, without each
    writer taking format arguments.

    Parameters
    ----------
    fmt : {"png", "pdf", "svg"}, optional
        File format (the suffix of each saved file is replaced); None keeps the suffix.
    dpi : float, optional
        Resolution, dots per inch; None keeps :data:`DEFAULT_DPI`.
    """
    if fmt is not None and fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if dpi is not None and not dpi > 0:
        raise ValueError(f"dpi must be > 0, got {dpi!r}")
    token = _OUTPUT.set((fmt, dpi))
    try:
        yield
    finally:
        _OUTPUT.reset(token)


def save_figure(fig: Any, path: Any, dpi: float | None = None, fmt: str | None = None) -> Path:
    """Save ``fig`` to ``path`` atomically (temporary file, then rename); return the path.

    Parameters
    ----------
    fig : Figure
    path : str or Path
        Target file; its suffix gives the format unless ``fmt`` (or an enclosing
        :func:`figure_output`) sets one, which then replaces the suffix.
    dpi : float, optional
        Resolution, dots per inch (PNG; rasterised parts of PDF/SVG); default from
        :func:`figure_output`, else :data:`DEFAULT_DPI`.
    fmt : {"png", "pdf", "svg"}, optional
        File format.
    """
    from slungload._io import write_bytes_atomic

    ctx_fmt, ctx_dpi = _OUTPUT.get()
    path = Path(path)
    fmt = fmt or ctx_fmt or path.suffix.lstrip(".").lower() or "png"
    path = path.with_suffix(f".{fmt}")
    write_bytes_atomic(path, figure_bytes(fig, fmt, dpi or ctx_dpi or DEFAULT_DPI))
    return path

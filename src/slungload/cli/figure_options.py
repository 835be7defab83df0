"""``--format`` and ``--dpi`` for every command that writes figures, and ``run``'s figures."""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from slungload.cli.common import positive_float
from slungload.conventions import CHANNELS


def add_figure_options(p: argparse.ArgumentParser) -> None:
    """Add ``--format {png,pdf,svg}`` and ``--dpi N``."""
    from slungload.plots.flight import DEFAULT_DPI, FORMATS

    p.add_argument("--format", dest="figure_format", choices=FORMATS, default=None,
                   help="file format of the figures: png (default), or pdf/svg (vector, "
                   "for papers)")  # fmt: skip
    p.add_argument("--dpi", type=positive_float, default=None,
                   help=f"resolution of the figures, dots per inch (default: {DEFAULT_DPI:g}; "
                   "PNG, and rasterised 3-D surfaces in PDF/SVG)")  # fmt: skip


@contextlib.contextmanager
def figures_as_asked(args: argparse.Namespace) -> Iterator[None]:
    """Every figure saved inside the block uses the command's ``--format`` and ``--dpi``."""
    from slungload.plots.flight import figure_output

    with figure_output(getattr(args, "figure_format", None), getattr(args, "dpi", None)):
        yield


def run_figures(result: Any) -> dict[str, Any]:
    """The figures of one run: Figs. 4-6, tracking errors and (fuzzy PID) the gains."""
    from slungload.plots import flight

    drawn = result.decimated(100.0)
    runs = {"run": drawn}
    figs = {
        "fig4_trajectory_3d.png": flight.trajectory_3d(runs, title=False),
        "fig5_position.png": flight.position_responses(runs),
        "fig6_swing.png": flight.swing_responses(runs),
        "tracking_errors.png": flight.tracking_errors(runs),
    }
    sc = result.scenario.controller
    if any(sc.channel_kind(c) == "fuzzy-pid" for c in CHANNELS):
        base = {c: (getattr(sc, c).kp, getattr(sc, c).ki, getattr(sc, c).kd)
                for c in CHANNELS}  # fmt: skip
        figs["fuzzy_gains.png"] = flight.fuzzy_gains(drawn, base)
    return figs


def write_run_figures(result: Any, folder: str | Path) -> list[Path]:
    """Save :func:`run_figures` into ``folder`` (each file atomic); return the paths."""
    from slungload.plots.flight import save_figure

    return [save_figure(fig, Path(folder) / name) for name, fig in run_figures(result).items()]

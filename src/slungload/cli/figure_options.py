"""``--format``, ``--dpi``, ``--width``, ``--no-title`` for every command that writes figures.

Also ``run``'s figures.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from slungload.cli.common import positive_float
from slungload.conventions import CHANNELS


def add_figure_options(p: argparse.ArgumentParser) -> None:
    """Add ``--format {png,pdf,svg}``, ``--dpi N``, ``--width W`` and ``--no-title``."""
    from slungload.plots.flight import DEFAULT_DPI, FORMATS
    from slungload.plots.style import COLUMN_WIDTHS, JOURNAL_FONT_PT, MIN_FONT_PT

    p.add_argument("--format", dest="figure_format", choices=FORMATS, default=None,
                   help="file format of the figures: png (default), or pdf/svg (vector, "
                   "for papers)")  # fmt: skip
    p.add_argument("--dpi", type=positive_float, default=None,
                   help=f"resolution of the figures, dots per inch (default: {DEFAULT_DPI:g}; "
                   "PNG, and rasterised 3-D surfaces in PDF/SVG)")  # fmt: skip
    p.add_argument("--width", dest="figure_width", default=None, type=figure_width,
                   metavar="one-column|two-column|INCHES",
                   help=f"figures for a journal: one-column ({COLUMN_WIDTHS['one-column']:g} in), "
                   f"two-column ({COLUMN_WIDTHS['two-column']:g} in) or a width in inches, "
                   f"text {JOURNAL_FONT_PT:g} pt (nothing below {MIN_FONT_PT:g} pt) when placed "
                   "at 100 %% (default: screen size, 9-10 in wide)")  # fmt: skip
    p.add_argument("--no-title", dest="figure_titles", action="store_false",
                   help="no figure titles (the paper's caption says it)")  # fmt: skip


def figure_width(text: str) -> float:
    """Argparse type of ``--width``: a preset or inches (refused before any run, exit 2)."""
    from slungload.errors import ConfigError
    from slungload.plots.style import parse_width

    try:
        width = parse_width(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--width: ")) from None
    assert width is not None
    return width


@contextlib.contextmanager
def figures_as_asked(args: argparse.Namespace) -> Iterator[None]:
    """Every figure drawn and saved inside the block follows the figure options.

    ``--format`` and ``--dpi`` (:func:`slungload.plots.flight.figure_output`),
    ``--width`` and ``--no-title`` (:func:`slungload.plots.style.figure_style`).
    """
    from slungload.plots.flight import figure_output
    from slungload.plots.style import figure_style

    width = getattr(args, "figure_width", None)
    titles = getattr(args, "figure_titles", True)
    with (
        figure_output(getattr(args, "figure_format", None), getattr(args, "dpi", None)),
        figure_style(width, titles),
    ):
        yield


def run_figures(result: Any) -> dict[str, Any]:
    """The figures of one run: Figs. 4-6, tracking errors and (fuzzy PID) the gains."""
    from slungload.plots import flight

    drawn = result.decimated(100.0)
    sc = result.scenario.controller
    shaper = result.scenario.shaper.kind
    name = str(sc.kind) if shaper == "none" else f"{shaper}+{sc.kind}"
    runs = {name: drawn}  # its colour and label in every figure (plots.style)
    figs = {
        "fig4_trajectory.png": flight.trajectory_views(runs),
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

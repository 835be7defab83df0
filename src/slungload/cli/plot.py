"""``slungload plot sweep FILE.parquet``: a figure of a sweep's metric over its parameters.

One swept parameter: the metric against it, a dot per run. Two parameters on a grid:
a heat map of the metric (mean over the runs of a cell, e.g. several seeds). Otherwise
one scatter panel per parameter. Failed runs are drawn as crosses (scatter) or left
out of the mean (heat map).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.errors import ConfigError

DEFAULT_METRIC = "swing.beta.peak"


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``plot`` command (with its ``sweep`` subcommand) to ``sub``."""
    p = sub.add_parser("plot", help="figures of saved results (plot sweep FILE.parquet)")
    psub = p.add_subparsers(dest="plot_command", metavar="WHAT")
    psub.required = True
    s = psub.add_parser(
        "sweep",
        help="a sweep's metric against its swept parameters (scatter or heat map)",
        description="Draw one metric of a sweep's Parquet file against the swept "
        "parameters: a scatter for one parameter (or several, one panel each), a heat "
        "map for two parameters on a grid.",
    )
    s.add_argument("results", metavar="FILE.parquet", help="written by slungload sweep")
    s.add_argument("--metric", default=DEFAULT_METRIC,
                   help=f"metric column, e.g. position.x.rmse, swing.alpha.peak, effort.U1 "
                   f"(default: {DEFAULT_METRIC}; angles drawn in degrees)")  # fmt: skip
    s.add_argument("--out", default=None,
                   help="figure file (default: FILE_METRIC.FORMAT beside FILE)")  # fmt: skip
    add_figure_options(s)
    s.set_defaults(handler=_cmd_plot_sweep)


def _parameters(path: Path, table: Any) -> tuple[list[str], str]:
    """The swept fields (from the file's spec) and the sweep mode."""
    from slungload.studies.sweep import sweep_metadata

    spec = json.loads(sweep_metadata(path).get("slungload.sweep.spec", "{}") or "{}")
    fields = [p["field"] for p in spec.get("parameter", []) if p.get("field") in table.column_names]
    return fields, str(spec.get("mode", "grid"))


def parameter_label(field: str) -> str:
    """The axis label of a swept scenario field: its meaning and unit from the schema.

    ``"plant.m"`` -> ``"load mass m (kg)"``, ``"disturbance.wind_force_uav.0"`` ->
    ``"constant force on the UAV, x (N)"`` (an index names the component of a
    vector whose meaning lists them, ``[x, y, z]``); a field the schema does not
    know is returned as it is.
    """
    import re

    from pydantic import BaseModel

    from slungload.sim.scenario.messages import submodel_of, union_variants
    from slungload.sim.scenario.schema import Scenario, unit_of

    model: type[BaseModel] | None = Scenario
    info = None
    parts = field.split(".")
    index: int | None = None
    for k, part in enumerate(parts):
        if model is None:
            if part.isdigit() and k == len(parts) - 1 and info is not None:
                index = int(part)
                break
            return field
        info = model.model_fields.get(part)
        if info is None:
            return field
        variants = union_variants(info)
        if variants and k + 1 < len(parts):
            nxt = parts[k + 1]
            model = next((m for m in variants.values() if nxt in m.model_fields), None)
        else:
            model = submodel_of(info.annotation)
    if info is None or model is not None:
        return field
    # the schema's pointers to the docs are for the reader of a file, not of an axis
    meaning = re.sub(r"\s*\([^)]*docs/[^)]*\)", "", info.description or parts[-1]).strip()
    unit = unit_of(info)
    if index is not None:
        names = re.search(r"\[([^\]]+)\]", meaning)
        comps = [c.strip() for c in names.group(1).split(",")] if names else []
        meaning = re.sub(r"\s*\[[^\]]+\]", "", meaning)
        comp = comps[index] if index < len(comps) else f"[{index}]"
        meaning = f"{meaning}, {comp}"
    return f"{meaning} ({unit})" if unit else meaning


def sweep_figure(path: str | Path, metric: str = DEFAULT_METRIC) -> Any:
    """The figure of ``metric`` over the swept parameters of the sweep file ``path``."""
    from slungload.metrics import metric_unit, to_display
    from slungload.plots import studies, style
    from slungload.plots.flight import new_figure
    from slungload.studies.sweep import read_results

    path = Path(path)
    table = read_results(path)
    if metric not in table.column_names:
        raise ConfigError(f"{path}: no metric column {metric!r} (see --help for the names)")
    unit = metric_unit(metric)
    shown_unit = to_display(0.0, unit)[1]  # the tables' unit: degrees for angles
    y = np.asarray(table.column(metric).to_numpy(zero_copy_only=False), dtype=float)
    if shown_unit != unit:
        y = np.degrees(y)
    failed = np.array([s != "completed" for s in table.column("status").to_pylist()])
    fields, mode = _parameters(path, table)
    if not fields:
        raise ConfigError(f"{path}: the file names no swept parameter (not a sweep's results?)")
    zlabel = f"{metric} ({shown_unit})"
    n = len(table)
    title = f"{path.stem}: {n} runs" + (f", {int(failed.sum())} failed" if failed.any() else "")
    cols = {f: np.asarray(table.column(f).to_numpy(zero_copy_only=False), dtype=float)
            for f in fields}  # fmt: skip
    if len(fields) == 2 and mode == "grid":
        xs, ys = np.unique(cols[fields[0]]), np.unique(cols[fields[1]])
        grid = np.full((ys.size, xs.size), np.nan)
        ok = ~failed & np.isfinite(y)
        for i, yv in enumerate(ys):
            for j, xv in enumerate(xs):
                sel = ok & (cols[fields[0]] == xv) & (cols[fields[1]] == yv)
                if sel.any():
                    grid[i, j] = float(np.mean(y[sel]))
        return studies.sweep_heatmap(grid, list(xs), list(ys), parameter_label(fields[0]),
                                     parameter_label(fields[1]), f"mean {zlabel}",
                                     title=title)  # fmt: skip
    k = len(fields)
    ncol = min(k, 2)
    nrow = math.ceil(k / ncol)
    s = style.current()
    if s.width is not None and s.width < 5.0:
        ncol, nrow = 1, k  # one column: panels one under the other
    fig = new_figure(figsize=s.size((5.5 * ncol, 3.8 * nrow), lambda w: 0.68 * w / ncol * nrow))
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False)).ravel()
    for ax, f in zip(axes, fields, strict=False):
        studies.sweep_scatter(cols[f], y, parameter_label(f), zlabel, failed=failed, ax=ax)
    for ax in axes[k:]:
        ax.set_visible(False)
    if s.titles:
        fig.suptitle(title)
    return fig


def _cmd_plot_sweep(args: argparse.Namespace) -> int:
    from slungload.plots.flight import FORMATS, save_figure

    src = Path(args.results)
    if not src.is_file():
        raise ConfigError(f"{src}: no such file (write one with slungload sweep SPEC.toml)")
    fmt = args.figure_format
    if args.out is not None:
        out = Path(args.out)
        suffix = out.suffix.lower().lstrip(".")
        if suffix not in FORMATS or (fmt and suffix != fmt):
            want = f".{fmt}" if fmt else " or ".join(f".{f}" for f in FORMATS)
            raise ConfigError(f"{out}: the figure file must end in {want}")
    else:
        out = src.with_name(f"{src.stem}_{args.metric.replace('.', '_')}.{fmt or 'png'}")
    if not out.parent.is_dir():
        raise ConfigError(f"{out}: folder {out.parent} does not exist")
    with figures_as_asked(args):
        fig = sweep_figure(src, args.metric)
        written = save_figure(fig, out, dpi=args.dpi)
    print(f"wrote {written}")
    return 0

"""The interactive report: one self-contained HTML file of plotly figures (opens offline).

:func:`report_html` draws what it is given (runs as ``{label: run}`` with ``.t`` and
``run[name]``, tables as rows, arrays for surfaces and maps) into one HTML page
with plotly.js embedded once, so the file needs no network. Time series of one
kind share their time axis inside a figure, so zooming one panel zooms all of
them (linked zoom). Needs the ``report`` extra (plotly).

The figures are plotly figure dicts built here, not ``plotly.graph_objects``
(whose property checks took longer than the rest of the report; the tests hold
every figure to them), and written as plotly.py writes them. What keeps the
file small: traces are float32 base64 typed arrays (``{"dtype": "f4", "bdata":
...}``, read by plotly.js >= 2.28) at most :data:`REPORT_RATE_HZ`; and a page
whose figures are only lines and 3-D plots (scatter, scatter3d, surface: a
``compare`` or ``run`` folder) embeds plotly's official ``gl3d`` partial bundle
(1.75 MB, MIT, from npm ``plotly.js-gl3d-dist-min``, shipped in
``slungload/plots/js``) instead of the full one (4.8 MB), when it is the version
of plotly.js that plotly.py brings.
"""

from __future__ import annotations

import base64
import functools
import html
import importlib.util
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from slungload.conventions import CHANNELS
from slungload.metrics import cell_text
from slungload.plots.events import plotly_shapes
from slungload.plots.flight import (
    CHANNEL_LABELS,
    POSITION_LABELS,
    SWING_LABELS,
    envelope,
)
from slungload.plots.style import controller_colour_css, controller_dash, controller_label

REPORT_RATE_HZ = 25.0
"""Highest sample rate of a trace in the report, Hz: a 60 s record is 1,501 points,
more than the ~1,200 pixels a time axis spans on a screen; the time series of a
results folder (100 Hz) are drawn at every 4th sample. Zoomed in, a swing period
(about 2 s) is still drawn with some 50 points."""

GL3D_TYPES = frozenset({"scatter", "scatter3d", "surface"})
"""Trace types the embedded partial bundle (``plotly.js-gl3d-dist-min``) draws
that the report uses (it also has cone, isosurface, mesh3d, streamtube, volume)."""

_JS_DIR = Path(__file__).with_name("js")
GL3D_BUNDLE = "plotly-gl3d.min.js"
"""File name of the partial bundle in ``slungload/plots/js`` (its licence beside it)."""


@dataclass(frozen=True)
class Surface:
    """One control surface: ``z[i, j]`` is the output at ``(x[i], y[j])``."""

    name: str
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    x_label: str
    y_label: str


@dataclass(frozen=True)
class ShareMap:
    """A heat map of shares in [0, 1], rows = metrics, columns = grid levels."""

    title: str
    values: np.ndarray
    rows: Sequence[str]
    columns: Sequence[str]


@dataclass(frozen=True)
class ReportContent:
    """What a report shows; every part but ``title`` is optional.

    Attributes
    ----------
    title : str
    runs : mapping
        ``{label: run}``: trajectories and time series.
    metrics : list of (str, dict)
        Rows ``(figure name, {column: value})`` of the metrics table.
    gains : mapping
        ``{label: (run, {channel: (kp0, ki0, kd0)})}`` of runs with fuzzy gains.
    surfaces : list of Surface
    maps : list of ShareMap
    tables : mapping
        ``{heading: rows}`` shown as plain tables (the arena table, ...).
    notes : list of str
        Paragraphs shown under the title.
    trajectory_runs : mapping
        The runs drawn in 3-D (default: ``runs``).
    """

    title: str
    runs: Mapping[str, Any] = field(default_factory=dict)
    metrics: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    gains: Mapping[str, tuple[Any, Mapping[str, tuple[float, float, float]]]] = field(
        default_factory=dict
    )
    surfaces: list[Surface] = field(default_factory=list)
    maps: list[ShareMap] = field(default_factory=list)
    tables: Mapping[str, list[dict[str, Any]]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    trajectory_runs: Mapping[str, Any] = field(default_factory=dict)


def _stride(t: np.ndarray) -> int:
    """Keep every k-th sample of a record sampled at times ``t`` (s) for <= REPORT_RATE_HZ."""
    if t.size < 2:
        return 1
    dt = float(t[-1] - t[0]) / (t.size - 1)
    return max(1, math.ceil(1.0 / (REPORT_RATE_HZ * dt) - 1e-6)) if dt > 0 else 1


def _f4(v: Any) -> np.ndarray:
    """``v`` as float32: a trace's data, written by plotly as a base64 ``f4`` typed array."""
    return np.ascontiguousarray(v, dtype=np.float32)


def _plotly_dir() -> Path:
    """The installed plotly package's folder (its bundle and templates), without importing it."""
    spec = importlib.util.find_spec("plotly")
    if spec is None or not spec.submodule_search_locations:
        raise ImportError("plotly is not installed")
    return Path(next(iter(spec.submodule_search_locations)))


@functools.cache
def _template() -> dict[str, Any]:
    """plotly.py's default figure template ("plotly"), as plotly.py puts it in every figure."""
    path = _plotly_dir() / "package_data" / "templates" / "plotly.json"
    return json.loads(path.read_text(encoding="utf-8"))


def _figure(data: list[dict[str, Any]], layout: dict[str, Any]) -> dict[str, Any]:
    """A plotly figure as a dict (``plotly.graph_objects.Figure(fig)`` makes it an object).

    Built as plain data, not through ``plotly.graph_objects``: the objects check
    every property as it is set, which took longer than the rest of the report.
    The tests hold every figure to plotly.py's own validation.
    """
    return {"data": data, "layout": {"template": _template(), **layout}}


def _colorscale(name: str) -> list[list[Any]]:
    """plotly.py's named colour scale as the explicit list it writes (plotly.js has no ``_r``)."""
    from _plotly_utils.colors import get_colorscale  # plotly's colour tables, no figure code

    return get_colorscale(name)


def _stacked(rows: int, spacing: float) -> dict[str, Any]:
    """Layout of ``rows`` panels in one column on one shared time axis (as ``make_subplots``).

    Row 1 at the top; every x axis follows the bottom one (``matches``), only the
    bottom one shows its tick labels.
    """
    h = (1.0 - spacing * (rows - 1)) / rows
    layout: dict[str, Any] = {}
    for k in range(1, rows + 1):
        sfx = "" if k == 1 else str(k)
        top = 1.0 - (k - 1) * (h + spacing)
        x: dict[str, Any] = {"anchor": f"y{sfx}", "domain": [0.0, 1.0]}
        if k < rows:
            x |= {"matches": f"x{rows}", "showticklabels": False}
        layout[f"xaxis{sfx}"] = x
        layout[f"yaxis{sfx}"] = {"anchor": f"x{sfx}", "domain": [max(top - h, 0.0), top]}
    return layout


def _axes(row: int) -> dict[str, str]:
    sfx = "" if row == 1 else str(row)
    return {"xaxis": f"x{sfx}", "yaxis": f"y{sfx}"}


def trajectory_figure(runs: Mapping[str, Any]) -> dict[str, Any]:
    """3-D paths of the UAV (solid) and the load (dotted) per run, and the desired path."""
    first = next(iter(runs.values()))
    s = _stride(first.t)
    data = [
        {
            "type": "scatter3d",
            "x": _f4(first["x_ref"][::s]),
            "y": _f4(first["y_ref"][::s]),
            "z": _f4(first["z_ref"][::s]),
            "mode": "lines",
            "name": "desired",
            "line": {"color": "black", "width": 4},
        }
    ]
    for label, r in runs.items():
        c = controller_colour_css(label)
        s = _stride(r.t)
        for part, suffix, width, dash in (("UAV", "", 3, None), ("load", "_load", 2, "dot")):
            line: dict[str, Any] = {"color": c, "width": width}
            if dash:
                line["dash"] = dash
            data.append(
                {
                    "type": "scatter3d",
                    "x": _f4(r[f"x{suffix}"][::s]),
                    "y": _f4(r[f"y{suffix}"][::s]),
                    "z": _f4(r[f"z{suffix}"][::s]),
                    "mode": "lines",
                    "name": f"{controller_label(label)}: {part}",
                    "line": line,
                }
            )
    return _figure(
        data,
        {
            "height": 600,
            "scene": {
                "xaxis": {"title": {"text": "x (m)"}},
                "yaxis": {"title": {"text": "y (m)"}},
                "zaxis": {"title": {"text": "altitude z (m)"}},
            },
            "margin": {"l": 0, "r": 0, "t": 30, "b": 0},
            "title": {"text": "Spatial trajectory (drag to rotate)"},
        },
    )


def timeseries_figure(runs: Mapping[str, Any]) -> dict[str, Any]:
    """Position (m) and swing angles (deg) against time; one shared (linked) time axis."""
    rows = [
        ("x", POSITION_LABELS["x"], 1.0),
        ("y", POSITION_LABELS["y"], 1.0),
        ("z", POSITION_LABELS["z"], 1.0),
        ("alpha", SWING_LABELS["alpha"], 180 / math.pi),
        ("beta", SWING_LABELS["beta"], 180 / math.pi),
    ]
    layout = _stacked(len(rows), 0.025)
    data: list[dict[str, Any]] = []
    first = next(iter(runs.values()))
    for k, (name, label, scale) in enumerate(rows, start=1):
        if f"{name}_ref" in first.labels:
            s = _stride(first.t)
            data.append(
                {
                    "type": "scatter",
                    "x": _f4(first.t[::s]),
                    "y": _f4(first[f"{name}_ref"][::s] * scale),
                    "name": "desired",
                    "legendgroup": "desired",
                    "showlegend": k == 1,
                    "line": {"color": "black", "width": 1.5},
                    **_axes(k),
                }
            )
        for run_label, r in runs.items():
            c = controller_colour_css(run_label)
            s = _stride(r.t)
            line = {"color": c, "width": 1.2}
            if controller_dash(run_label) != "-":
                line["dash"] = "dash"
            data.append(
                {
                    "type": "scatter",
                    "x": _f4(r.t[::s]),
                    "y": _f4(r[name][::s] * scale),
                    "name": controller_label(run_label),
                    "legendgroup": run_label,
                    "showlegend": k == 1,
                    "line": line,
                    **_axes(k),
                }
            )
        layout[f"yaxis{'' if k == 1 else k}"]["title"] = {"text": label}
    layout[f"xaxis{len(rows)}"]["title"] = {"text": "time t (s)"}
    # slack intervals shaded, snaps dashed, on the shared time axis (the bottom panel's)
    colours = [controller_colour_css(k) for k in runs]
    shapes = [{**sh, "xref": f"x{len(rows)}"} for sh in plotly_shapes(runs, colours)]
    if shapes:
        layout["shapes"] = shapes
    layout |= {
        "meta": TIME_META,
        "height": 230 * len(rows),
        "title": {"text": "Time series (zoom one panel: all follow)"},
        "hovermode": "x unified",
        "margin": {"t": 40},
    }
    return _figure(data, layout)


def gains_figure(
    run: Any,
    base_gains: Mapping[str, tuple[float, float, float]],
    title: str = "Fuzzy-corrected gains relative to the base gains",
) -> dict[str, Any]:
    """``K / K0`` of every channel over time, Kp, Ki, Kd panels on a linked time axis.

    Each trace is the mean over short windows (:func:`slungload.plots.flight.envelope`),
    as many windows as the report's rate gives samples.
    """
    layout = _stacked(3, 0.04)
    data: list[dict[str, Any]] = []
    windows = math.ceil(run.t.size / _stride(run.t))
    for j, k in enumerate(("kp", "ki", "kd")):
        for c in CHANNELS:
            k0 = base_gains.get(c, (0.0, 0.0, 0.0))[j]
            if k0 > 0:
                # window means: a gain chattering at the sampling rate would paint a band
                t, _, _, mean = envelope(run.t, run[f"{k}_{c}"] / k0, windows)
                data.append(
                    {
                        "type": "scatter",
                        "x": _f4(t),
                        "y": _f4(mean),
                        "name": CHANNEL_LABELS[c],
                        "legendgroup": c,
                        "showlegend": j == 0,
                        "line": {"width": 1},
                        **_axes(j + 1),
                    }
                )
        sym = f"{k[0].upper()}{k[1]}"
        layout[f"yaxis{'' if j == 0 else j + 1}"]["title"] = {"text": f"{sym} / {sym}0 (-)"}
    layout["xaxis3"]["title"] = {"text": "time t (s)"}
    layout |= {"meta": TIME_META, "height": 650, "title": {"text": title}, "margin": {"t": 40}}
    return _figure(data, layout)


def surface_figure(surfaces: Sequence[Surface]) -> dict[str, Any]:
    """The tuner's control surfaces, one 3-D panel per output (side by side)."""
    n = len(surfaces)
    gap = 0.2 / n  # between panels, as make_subplots
    w = (1.0 - gap * (n - 1)) / n
    data: list[dict[str, Any]] = []
    layout: dict[str, Any] = {}
    annotations = []
    for i, sf in enumerate(surfaces, start=1):
        key = "scene" if i == 1 else f"scene{i}"
        x0 = (i - 1) * (w + gap)
        data.append(
            {
                "type": "surface",
                "x": _f4(sf.x),
                "y": _f4(sf.y),
                "z": _f4(np.asarray(sf.z).T),
                "colorscale": _colorscale("Viridis"),
                "showscale": False,
                "name": sf.name,
                "scene": key,
            }
        )
        layout[key] = {
            "domain": {"x": [x0, min(x0 + w, 1.0)], "y": [0.0, 1.0]},
            "xaxis": {"title": {"text": sf.x_label}},
            "yaxis": {"title": {"text": sf.y_label}},
            "zaxis": {"title": {"text": sf.name}},
        }
        annotations.append(
            {
                "font": {"size": 16},
                "showarrow": False,
                "text": sf.name,
                "x": x0 + w / 2,
                "xanchor": "center",
                "xref": "paper",
                "y": 1.0,
                "yanchor": "bottom",
                "yref": "paper",
            }
        )
    layout |= {
        "annotations": annotations,
        "height": 480,
        "title": {"text": "Fuzzy tuner: control surfaces"},
        "margin": {"l": 0, "r": 0, "t": 60, "b": 0},
    }
    return _figure(data, layout)


def share_map_figure(m: ShareMap) -> dict[str, Any]:
    """A share heat map (red: fuzzy PID wins more often, blue: PID)."""
    v = np.asarray(m.values, dtype=float)
    text = [["" if not np.isfinite(c) else f"{c:.0%}" for c in row] for row in v]
    z = [[float(c) if np.isfinite(c) else None for c in row] for row in v]
    trace = {
        "type": "heatmap",
        "z": z,
        "x": list(m.columns),
        "y": list(m.rows),
        "zmin": 0,
        "zmax": 1,
        "colorscale": _colorscale("RdBu_r"),
        "text": text,
        "texttemplate": "%{text}",
        "colorbar": {"title": {"text": "share fuzzy PID wins"}},
    }
    layout = {
        "height": 160 + 26 * len(m.rows),
        "title": {"text": m.title},
        "yaxis": {"autorange": "reversed"},
        "margin": {"t": 40},
    }
    return _figure([trace], layout)


def _json_default(obj: Any) -> Any:
    """Arrays as plotly's typed-array spec (little-endian, base64), numpy scalars as numbers."""
    if isinstance(obj, np.ndarray):
        code = {"f": f"f{obj.dtype.itemsize}"}.get(obj.dtype.kind)
        if code not in ("f4", "f8"):
            return obj.tolist()
        a = np.ascontiguousarray(obj, dtype=obj.dtype.newbyteorder("<"))
        spec: dict[str, Any] = {"dtype": code, "bdata": base64.b64encode(a.tobytes()).decode()}
        if a.ndim > 1:
            spec["shape"] = ", ".join(str(d) for d in a.shape)
        return spec
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def figure_json(fig: Mapping[str, Any]) -> str:
    """``fig`` as the JSON plotly.js reads; safe to put inside ``<script>``."""
    text = json.dumps(fig, default=_json_default, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _figure_div(fig: Mapping[str, Any], div_id: str, config: Mapping[str, Any]) -> str:
    """One figure's ``div`` and the script that draws it (what ``plotly.io.to_html`` writes)."""
    height = fig["layout"].get("height")
    style = f"height:{height}px; width:100%;" if height else "height:100%; width:100%;"
    data = figure_json(fig["data"])
    layout = figure_json(fig["layout"])
    return (
        f'<div style="{style}"><div id="{div_id}" class="plotly-graph-div" '
        'style="height:100%; width:100%;"></div><script>'
        f'if (document.getElementById("{div_id}")) {{Plotly.newPlot("{div_id}", {data}, '
        f"{layout}, {json.dumps(config)})}};</script></div>"
    )


def _fmt(v: Any) -> str:
    return html.escape(cell_text(v))


def _number(v: Any) -> float | None:
    """``v`` as a float (JSON's "inf" and "nan" too), None for anything else."""
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, str):
        if v not in ("inf", "-inf", "nan"):
            return None
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def compared_columns(columns: Sequence[str]) -> list[str]:
    """The columns of a metrics table that compete: ours, not the paper's (``"... (paper)"``)."""
    return [c for c in columns if not c.endswith("(paper)") and c != "figure"]


def best_columns(values: Mapping[str, Any], compared: Sequence[str]) -> list[str]:
    """The columns of ``compared`` holding the best value of one metrics row.

    Every figure of the tables is better lower (times, errors, swing, overshoot,
    effort, compute time), in magnitude: the best is the smallest ``|value|``
    (``inf``, "never settled", is worst; NaN is no value). Ties are all best; a
    row with fewer than two values, or where all are equal, has none.
    """
    nums = {c: _number(values.get(c)) for c in compared}
    finite = {c: abs(v) for c, v in nums.items() if v is not None and math.isfinite(v)}
    given = [v for v in nums.values() if v is not None and not math.isnan(v)]
    if len(given) < 2 or not finite:
        return []
    low = min(finite.values())
    best = [c for c, v in finite.items() if v <= low * (1 + 1e-12) + 1e-15]
    return [] if len(best) == len(given) else best


def answer(metrics: Sequence[tuple[str, Mapping[str, Any]]]) -> list[tuple[str, list[str]]]:
    """Which controller is best at what: ``[(column, [figures it is best at])]``, most first.

    From :func:`best_columns` of every row; a column best at nothing is left out.
    """
    cols: list[str] = []
    for _, vals in metrics:
        cols += [c for c in vals if c not in cols]
    compared = compared_columns(cols)
    wins: dict[str, list[str]] = {c: [] for c in compared}
    for name, vals in metrics:
        for c in best_columns(vals, compared):
            wins[c].append(name)
    ranked = sorted(compared, key=lambda c: (-len(wins[c]), compared.index(c)))
    return [(c, wins[c]) for c in ranked if wins[c]]


def _answer_html(metrics: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """The answer at the top of the page: each controller and the figures it is best at."""
    found = answer(metrics)
    if not found:
        return ""
    total = len(metrics)
    items = "".join(
        f'<li><b class="answer-controller">{html.escape(c.removesuffix(" (ours)"))}</b>: '
        f"best at {len(names)} of {total} figures ({html.escape(', '.join(names))})</li>"
        for c, names in found
    )
    return (
        '<section id="answer"><h2>Which controller is best at what</h2>'
        f"<ul>{items}</ul><p>Lowest value of each figure (lower is better for every "
        'figure in the table; marked <span class="best">like this</span> in the metrics '
        "table below).</p></section>"
    )


def _table(rows: Sequence[Mapping[str, Any]], mark_best: bool = False) -> str:
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    compared = compared_columns(cols) if mark_best else []
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)

    def cell(r: Mapping[str, Any], c: str, best: list[str]) -> str:
        if c in best:
            return f'<td class="best" title="best of the row">{_fmt(r.get(c))}</td>'
        return f"<td>{_fmt(r.get(c))}</td>"

    body = "".join(
        "<tr>" + "".join(cell(r, c, best_columns(r, compared)) for c in cols) + "</tr>"
        for r in rows
    )
    table = f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    return f'<div class="table">{table}</div>'


_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1300px; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
td:first-child, th:first-child { text-align: left; }
th { background: #f3f3f3; } .paper { color: #666; } .figure { margin: 1em 0; }
nav a { margin-right: 1em; } .table { overflow-x: auto; }
.best { font-weight: bold; background: #d9f2d9; }
#answer ul { margin: 0.3em 0; } #answer h2 { margin-top: 0.8em; }
"""


TIME_META = "slungload-time"
"""``layout.meta`` of the figures whose x axis is time: zooming one zooms them all."""

_LINK_TIME_JS = (
    "function linkTime(){var gds=Array.from(document.querySelectorAll("
    "'.slungload-figure .js-plotly-plot')).filter(function(d){return d.layout&&"
    "d.layout.meta==='" + TIME_META + "';});var busy=false;"
    "gds.forEach(function(gd){gd.on('plotly_relayout',function(ev){if(busy)return;"
    "var upd=null;for(var k in ev){"
    "if(/^xaxis[0-9]*[.]range\\[0\\]$/.test(k)){upd={'xaxis.range':[ev[k],"
    "ev[k.replace('[0]','[1]')]]};break;}"
    "if(/^xaxis[0-9]*[.]range$/.test(k)){upd={'xaxis.range':ev[k]};break;}"
    "if(/^xaxis[0-9]*[.]autorange$/.test(k)){upd={'xaxis.autorange':true};break;}}"
    "if(!upd)return;busy=true;Promise.all(gds.filter(function(o){return o!==gd;})"
    ".map(function(o){return Plotly.relayout(o,upd);})).then(function(){busy=false;},"
    "function(){busy=false;});});});document.body.dataset.linked=gds.length;}"
)


def _js_version(js: str) -> str | None:
    """The version in the ``plotly.js vX.Y.Z`` banner at the top of a bundle."""
    m = re.search(r"plotly\.js[^\n]*? v(\d+\.\d+\.\d+)", js[:500])
    return m.group(1) if m else None


def plotly_bundle(trace_types: set[str]) -> tuple[str, str]:
    """``(name, JavaScript)`` of the plotly.js bundle to embed for figures of ``trace_types``.

    The partial ``gl3d`` bundle when every type is in :data:`GL3D_TYPES` and the
    bundle is the plotly.js version plotly.py brings (its figures are written for
    that version); else plotly.py's full bundle. The name is ``"gl3d"`` or ``"full"``.
    """
    full = (_plotly_dir() / "package_data" / "plotly.min.js").read_text(encoding="utf-8")
    path = _JS_DIR / GL3D_BUNDLE
    if trace_types <= GL3D_TYPES and path.is_file():
        small = path.read_text(encoding="utf-8")
        if _js_version(small) == _js_version(full):
            return "gl3d", small
    return "full", full


def _rate_note(content: ReportContent) -> list[str]:
    """The sentence saying at what rate the time series are drawn (none without runs)."""
    runs = [r for r in content.runs.values() if r.t.size > 1]
    if not runs:
        return []
    r = runs[0]
    dt = float(r.t[-1] - r.t[0]) / (r.t.size - 1)
    k = _stride(r.t)
    of = f"every {k}th sample of the {1 / dt:.4g} Hz records" if k > 1 else "every sample"
    return [
        f"Time series are drawn at {1 / (k * dt):.4g} Hz ({of}): finer than a screen shows "
        "over the whole run, and smooth when zoomed to a swing period."
    ]


def report_html(content: ReportContent) -> str:
    """The report as one HTML document with plotly.js embedded (no network needed).

    Every plot is a ``div.slungload-figure`` holding one plotly graph; the page sets
    ``document.body.dataset.figures`` to their number and ``dataset.rendered`` to
    how many have drawn, so a browser test can wait for them. The bundle embedded
    is the smallest that draws the figures (:func:`plotly_bundle`); the ``<html>``
    element names it in ``data-plotly-bundle``.
    """
    sections: list[tuple[str, str, list[Any]]] = []  # (id, heading, figures or html)
    if content.runs:
        traj = trajectory_figure(content.trajectory_runs or content.runs)
        sections.append(("trajectory", "3-D trajectory", [traj]))
        sections.append(("timeseries", "Time series", [timeseries_figure(content.runs)]))
    if content.metrics:
        cols: list[str] = []
        for _, vals in content.metrics:
            cols += [c for c in vals if c not in cols]
        rows = [
            {"figure": name, **{c: vals.get(c) for c in cols}} for name, vals in content.metrics
        ]
        sections.append(("metrics", "Metrics", [_table(rows, mark_best=True)]))
    if content.gains:
        figs = []
        for label, (run, base) in content.gains.items():
            title = f"{label}: fuzzy-corrected gains relative to the base gains"
            figs.append(gains_figure(run, base, title))
        sections.append(("gains", "Gains over time", figs))
    if content.surfaces:
        sections.append(("surfaces", "Fuzzy control surfaces", [surface_figure(content.surfaces)]))
    if content.maps:
        sections.append(
            ("maps", "Where fuzzy PID wins", [share_map_figure(m) for m in content.maps])
        )
    for heading, rows in content.tables.items():
        sid = "table-" + "".join(ch if ch.isalnum() else "-" for ch in heading.lower())
        sections.append((sid, heading, [_table(rows)]))

    parts: list[str] = []
    n_fig = 0
    types = {t["type"] for _, _, items in sections for f in items if not isinstance(f, str)
             for t in f["data"]}  # fmt: skip
    bundle, plotly_js = plotly_bundle(types)
    config = {"displaylogo": False, "responsive": True}
    for sid, heading, items in sections:
        parts.append(f'<section id="{sid}"><h2>{html.escape(heading)}</h2>')
        for item in items:
            if isinstance(item, str):
                parts.append(item)
                continue
            n_fig += 1
            div = _figure_div(item, f"fig-{n_fig}", config)
            parts.append(f'<div class="figure slungload-figure">{div}</div>')
        parts.append("</section>")
    nav = " ".join(f'<a href="#{sid}">{html.escape(h)}</a>' for sid, h, _ in sections)
    notes = "".join(f"<p>{html.escape(n)}</p>" for n in [*content.notes, *_rate_note(content)])
    watcher = (
        "<script>(function(){var n="
        + str(n_fig)
        + ";document.body.dataset.figures=n;"
        + _LINK_TIME_JS
        + "function count(){var k=0;document.querySelectorAll('.slungload-figure .js-plotly-plot')"
        ".forEach(function(d){if(d._fullLayout&&d.data&&d.data.length)k++;});"
        "if(k>=n){linkTime();}document.body.dataset.rendered=k;"
        "if(k<n)setTimeout(count,100);}count();})();</script>"
    )
    title = html.escape(content.title)
    return (
        f'<!DOCTYPE html>\n<html lang="en" data-plotly-bundle="{bundle}"><head>'
        f'<meta charset="utf-8"><title>{title}</title><style>{_CSS}</style>'
        f'<script type="text/javascript">{plotly_js}</script></head>'
        f"<body><h1>{title}</h1>{_answer_html(content.metrics)}{notes}<nav>{nav}</nav>"
        f"{''.join(parts)}{watcher}</body></html>\n"
    )

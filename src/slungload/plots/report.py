"""The interactive report: one self-contained HTML file of plotly figures (opens offline).

:func:`report_html` draws what it is given (runs as ``{label: run}`` with ``.t`` and
``run[name]``, tables as rows, arrays for surfaces and maps) into one HTML page
with plotly.js embedded once, so the file needs no network. Time series of one
kind share their time axis inside a figure, so zooming one panel zooms all of
them (linked zoom). Needs the ``report`` extra (plotly).

What keeps the file small: traces are float32 (plotly.py >= 6 writes numpy arrays
as base64 typed arrays, ``{"dtype": "f4", "bdata": ...}``) at most
:data:`REPORT_RATE_HZ`; and a page whose figures are only lines and 3-D plots
(scatter, scatter3d, surface: a ``compare`` or ``run`` folder) embeds plotly's
official ``gl3d`` partial bundle (1.75 MB, MIT, from npm
``plotly.js-gl3d-dist-min``, shipped in ``slungload/plots/js``) instead of the
full one (4.8 MB), when it is the version of plotly.js that plotly.py brings.
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from slungload.plots.flight import (
    CHANNEL_LABELS,
    CHANNELS,
    CONTROLLER_COLOURS,
    POSITION_LABELS,
    SWING_LABELS,
    envelope,
)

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


def _go() -> Any:
    import plotly.graph_objects as go

    return go


def trajectory_figure(runs: Mapping[str, Any]) -> Any:
    """3-D paths of the UAV (solid) and the load (dotted) per run, and the desired path."""
    go = _go()
    fig = go.Figure()
    first = next(iter(runs.values()))
    s = _stride(first.t)
    fig.add_trace(
        go.Scatter3d(
            x=_f4(first["x_ref"][::s]),
            y=_f4(first["y_ref"][::s]),
            z=_f4(first["z_ref"][::s]),
            mode="lines",
            name="desired",
            line={"color": "black", "width": 4},
        )
    )
    for i, (label, r) in enumerate(runs.items()):
        c = CONTROLLER_COLOURS[i % len(CONTROLLER_COLOURS)].removeprefix("tab:")
        s = _stride(r.t)
        fig.add_trace(
            go.Scatter3d(
                x=_f4(r["x"][::s]),
                y=_f4(r["y"][::s]),
                z=_f4(r["z"][::s]),
                mode="lines",
                name=f"{label}: UAV",
                line={"color": c, "width": 3},
            )
        )
        fig.add_trace(
            go.Scatter3d(
                x=_f4(r["x_load"][::s]),
                y=_f4(r["y_load"][::s]),
                z=_f4(r["z_load"][::s]),
                mode="lines",
                name=f"{label}: load",
                line={"color": c, "width": 2, "dash": "dot"},
            )
        )
    fig.update_layout(
        height=600,
        scene={"xaxis_title": "x (m)", "yaxis_title": "y (m)", "zaxis_title": "altitude z (m)"},
        margin={"l": 0, "r": 0, "t": 30, "b": 0},
        title="Spatial trajectory (drag to rotate)",
    )
    return fig


def timeseries_figure(runs: Mapping[str, Any]) -> Any:
    """Position (m) and swing angles (deg) against time; one shared (linked) time axis."""
    go = _go()
    from plotly.subplots import make_subplots

    rows = [
        ("x", POSITION_LABELS["x"], 1.0),
        ("y", POSITION_LABELS["y"], 1.0),
        ("z", POSITION_LABELS["z"], 1.0),
        ("alpha", SWING_LABELS["alpha"], 180 / math.pi),
        ("beta", SWING_LABELS["beta"], 180 / math.pi),
    ]
    fig = make_subplots(rows=len(rows), cols=1, shared_xaxes=True, vertical_spacing=0.025)
    first = next(iter(runs.values()))
    for k, (name, label, scale) in enumerate(rows, start=1):
        if f"{name}_ref" in first.labels:
            s = _stride(first.t)
            fig.add_trace(
                go.Scatter(
                    x=_f4(first.t[::s]),
                    y=_f4(first[f"{name}_ref"][::s] * scale),
                    name="desired",
                    legendgroup="desired",
                    showlegend=k == 1,
                    line={"color": "black", "width": 1.5},
                ),
                row=k,
                col=1,
            )
        for i, (run_label, r) in enumerate(runs.items()):
            c = CONTROLLER_COLOURS[i % len(CONTROLLER_COLOURS)].removeprefix("tab:")
            s = _stride(r.t)
            fig.add_trace(
                go.Scatter(
                    x=_f4(r.t[::s]),
                    y=_f4(r[name][::s] * scale),
                    name=run_label,
                    legendgroup=run_label,
                    showlegend=k == 1,
                    line={"color": c, "width": 1.2},
                ),
                row=k,
                col=1,
            )
        fig.update_yaxes(title_text=label, row=k, col=1)
    fig.update_xaxes(title_text="time t (s)", row=len(rows), col=1)
    fig.update_layout(
        meta=TIME_META,
        height=230 * len(rows),
        title="Time series (zoom one panel: all follow)",
        hovermode="x unified",
        margin={"t": 40},
    )
    return fig


def gains_figure(run: Any, base_gains: Mapping[str, tuple[float, float, float]]) -> Any:
    """``K / K0`` of every channel over time, Kp, Ki, Kd panels on a linked time axis.

    Each trace is the mean over short windows (:func:`slungload.plots.flight.envelope`).
    """
    go = _go()
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, vertical_spacing=0.04)
    for j, k in enumerate(("kp", "ki", "kd")):
        for c in CHANNELS:
            k0 = base_gains.get(c, (0.0, 0.0, 0.0))[j]
            if k0 > 0:
                # window means: a gain chattering at the sampling rate would paint a band
                windows = math.ceil(run.t.size / _stride(run.t))
                t, _, _, mean = envelope(run.t, run[f"{k}_{c}"] / k0, windows)
                fig.add_trace(
                    go.Scatter(
                        x=_f4(t),
                        y=_f4(mean),
                        name=CHANNEL_LABELS[c],
                        legendgroup=c,
                        showlegend=j == 0,
                        line={"width": 1},
                    ),
                    row=j + 1,
                    col=1,
                )
        sym = f"{k[0].upper()}{k[1]}"
        fig.update_yaxes(title_text=f"{sym} / {sym}0 (-)", row=j + 1, col=1)
    fig.update_xaxes(title_text="time t (s)", row=3, col=1)
    fig.update_layout(
        meta=TIME_META,
        height=650,
        title="Fuzzy-corrected gains relative to the base gains",
        margin={"t": 40},
    )
    return fig


def surface_figure(surfaces: Sequence[Surface]) -> Any:
    """The tuner's control surfaces, one 3-D panel per output."""
    go = _go()
    from plotly.subplots import make_subplots

    n = len(surfaces)
    fig = make_subplots(
        rows=1,
        cols=n,
        specs=[[{"type": "surface"}] * n],
        subplot_titles=[sf.name for sf in surfaces],
    )
    for i, sf in enumerate(surfaces, start=1):
        fig.add_trace(
            go.Surface(
                x=_f4(sf.x),
                y=_f4(sf.y),
                z=_f4(np.asarray(sf.z).T),
                colorscale="Viridis",
                showscale=False,
                name=sf.name,
            ),
            row=1,
            col=i,
        )
        key = "scene" if i == 1 else f"scene{i}"
        fig.update_layout(
            {key: {"xaxis_title": sf.x_label, "yaxis_title": sf.y_label, "zaxis_title": sf.name}}
        )
    fig.update_layout(
        height=480, title="Fuzzy tuner: control surfaces", margin={"l": 0, "r": 0, "t": 60, "b": 0}
    )
    return fig


def share_map_figure(m: ShareMap) -> Any:
    """A share heat map (red: fuzzy PID wins more often, blue: PID)."""
    go = _go()
    v = np.asarray(m.values, dtype=float)
    text = [["" if not np.isfinite(c) else f"{c:.0%}" for c in row] for row in v]
    z = [[c if np.isfinite(c) else None for c in row] for row in v]
    fig = go.Figure(
        go.Heatmap(
            z=z,
            x=list(m.columns),
            y=list(m.rows),
            zmin=0,
            zmax=1,
            colorscale="RdBu_r",
            text=text,
            texttemplate="%{text}",
            colorbar={"title": "share fuzzy PID wins"},
        )
    )
    fig.update_layout(
        height=160 + 26 * len(m.rows),
        title=m.title,
        yaxis={"autorange": "reversed"},
        margin={"t": 40},
    )
    return fig


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, str) and v in ("inf", "-inf", "nan"):  # JSON's spelling of them
        v = float(v)
    if isinstance(v, float | int | np.floating):
        v = float(v)
        if math.isnan(v):
            return "-"
        if math.isinf(v):
            return "never" if v > 0 else "-inf"
        return f"{v:.0f}" if abs(v) >= 100 else f"{v:.3g}"
    return html.escape(str(v))


def _table(rows: Sequence[Mapping[str, Any]], first: str | None = None) -> str:
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join(
        "<tr>" + "".join(f"<td>{_fmt(r.get(c))}</td>" for c in cols) + "</tr>" for r in rows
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
    from plotly.offline import get_plotlyjs

    full = get_plotlyjs()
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
    import plotly.io as pio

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
        sections.append(("metrics", "Metrics", [_table(rows)]))
    if content.gains:
        figs = []
        for label, (run, base) in content.gains.items():
            f = gains_figure(run, base)
            f.update_layout(title=f"{label}: fuzzy-corrected gains relative to the base gains")
            figs.append(f)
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
    types = {t.type for _, _, items in sections for f in items if not isinstance(f, str)
             for t in f.data}  # fmt: skip
    bundle, plotly_js = plotly_bundle(types)
    config = {"displaylogo": False, "responsive": True}
    for sid, heading, items in sections:
        parts.append(f'<section id="{sid}"><h2>{html.escape(heading)}</h2>')
        for item in items:
            if isinstance(item, str):
                parts.append(item)
                continue
            n_fig += 1
            div = pio.to_html(
                item,
                full_html=False,
                include_plotlyjs=False,
                config=config,
                div_id=f"fig-{n_fig}",
                validate=False,
            )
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
        f"<body><h1>{title}</h1>{notes}<nav>{nav}</nav>{''.join(parts)}{watcher}</body></html>\n"
    )

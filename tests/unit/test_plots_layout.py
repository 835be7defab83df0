"""Figures as a reader sees them: no overlapping text, zoomed start-up, vector output.

Text extents come from matplotlib's renderer (``get_window_extent``), the oracle
for what ends up on the page. Every figure of ``compare``, the arena and the
studies is also drawn at the one-column preset (3.5 in): no text below 7 pt once
the figure is placed at the column's width, none overlapping another.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tests.tolerances import MIN_TEXT_PT_ATOL, TEXT_OVERLAP_PX
from tests.viz_runs import base_gains, short_runs

pytest.importorskip("matplotlib")


def _runs():
    res = short_runs()
    return {"pid": res["pid"], "fuzzy-pid": res["fuzzy-pid"]}


ARENA = ("pid", "fuzzy-pid", "lqr", "adrc", "geometric", "mpc", "zvd+pid")


def _arena_runs():
    """The arena's seven names (the two short runs, repeated): its legends and labels."""
    res = short_runs()
    return {n: res["pid"] if i % 2 == 0 else res["fuzzy-pid"] for i, n in enumerate(ARENA)}


def _texts(fig):
    """Every drawn, non-empty text of ``fig`` with its rendered box (display pixels).

    Tick labels count only for the ticks the axis draws (inside its view limits).
    """
    from matplotlib.axes import Axes
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.text import Text

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    tick_texts, drawn = set(), []
    for ax in fig.findobj(Axes):
        if not ax.get_visible():
            continue
        for axis in ax._axis_map.values():
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                tick_texts.update((id(tick.label1), id(tick.label2)))
            if not axis.get_visible():
                continue
            for tick in axis._update_ticks():
                if tick.get_visible():
                    drawn += [lab for lab in (tick.label1, tick.label2) if lab.get_visible()]
    drawn += [t for t in fig.findobj(Text) if id(t) not in tick_texts and t.get_visible()]
    out = []
    for t in drawn:
        if not t.get_text().strip() or (t.axes is not None and not t.axes.get_visible()):
            continue
        bb = t.get_window_extent(renderer)
        if bb.width > 0 and bb.height > 0:
            out.append((t, bb))
    return out


def overlaps(fig, atol: float = TEXT_OVERLAP_PX) -> list[str]:
    """Pairs of texts whose boxes intersect by more than ``atol`` px in x and in y."""
    found = []
    texts = _texts(fig)
    for (a, ba), (b, bb) in itertools.combinations(texts, 2):
        dx = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
        dy = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
        if dx > atol and dy > atol:
            found.append(f"{a.get_text()!r} and {b.get_text()!r} ({dx:.1f} x {dy:.1f} px)")
    return found


def _figure(name):
    from slungload.fuzzy import paper_tuner
    from slungload.plots import flight, fuzzy, studies
    from slungload.plots import fronts as plot_fronts

    runs = _runs()
    fz = short_runs()["fuzzy-pid"]
    rng = np.random.default_rng(0)
    x = rng.uniform(0.05, 0.5, 40)
    cols = ["whole grid", "output scale ×0.5", "tuner as defined (e = ref - y)",
            "tuner mirrored (e -> -e)", "base gains K0 ×2"]  # fmt: skip
    rows = ["cost", "x RMSE (m)", "alpha swing error (deg)", "beta response time (s)"]
    ablation = {**runs, **{f"{k}, no swing loop": r for k, r in runs.items()}}
    arena = _arena_runs()
    costs = {k: rng.uniform(0.5, 30.0, 12) for k in ARENA}
    track = {k: np.sort(rng.uniform(1.0, 150.0, 8)) for k in ARENA}  # spans two decades: log
    fronts2 = {k: np.column_stack([t, 0.5 / (1 + t)]) for k, t in track.items()}
    fronts3 = {k: np.column_stack([f, rng.uniform(1, 8, len(f))]) for k, f in fronts2.items()}
    labels = ["tracking: position ITAE (m s²)", "swing peak max |α|, |β| (rad)",
              "effort: RMS thrust deviation (N)"]  # fmt: skip
    build = {
        "fig4": lambda: flight.trajectory_views(runs),
        "ablation": lambda: flight.swing_responses(ablation),
        "arena_position": lambda: flight.position_responses(arena),
        "arena_swing": lambda: flight.swing_responses(arena),
        "arena_tracking": lambda: flight.tracking_errors(arena),
        "arena_fig4": lambda: flight.trajectory_views(arena),
        "tuning": lambda: studies.tuning_history({k: rng.uniform(1, 9, 30) for k in ARENA[:2]}),
        "costs": lambda: studies.cost_strip(costs, {"lqr": 2}, title="Cost per controller"),
        "fig5": lambda: flight.position_responses(runs),
        "fig6": lambda: flight.swing_responses(runs),
        "tracking": lambda: flight.tracking_errors(runs),
        "gains": lambda: flight.fuzzy_gains(fz, base_gains(fz)),
        "sets": lambda: fuzzy.plot_sets(paper_tuner()),
        "surfaces": lambda: fuzzy.plot_surfaces(paper_tuner(), points=15),
        "shares": lambda: studies.share_heatmap(rng.random((4, 5)), rows, cols, "shares"),
        "sweep_scatter": lambda: studies.sweep_scatter(
            x, x**2, "load mass m (kg)", "cost J (m s²)", failed=x > 0.45
        ),
        "fronts": lambda: plot_fronts.fronts(fronts2, labels[:2], [200.0, 0.5]),
        "fronts3": lambda: plot_fronts.fronts(fronts3, labels, [200.0, 0.5, 9.0]),
        "sweep_heatmap": lambda: studies.sweep_heatmap(
            rng.random((3, 4)),
            [0.1, 0.2, 0.3, 0.4],
            [0.3, 0.5, 1.0],
            "load mass m (kg)",
            "cable length l (m)",
            "cost J",
        ),
    }
    return build[name]()


FIGURES = ("fig4", "fig5", "fig6", "tracking", "gains", "ablation", "arena_position",
           "arena_swing", "arena_tracking", "arena_fig4", "sets", "surfaces", "shares",
           "tuning", "costs", "sweep_scatter", "sweep_heatmap", "fronts", "fronts3")  # fmt: skip
"""Every figure of compare (Figs. 4-6, tracking, gains, ablation), the arena (its seven
controllers), the studies (share maps, tuning, robustness costs, sweeps, trade-off fronts)
and the fuzzy commands."""


@pytest.mark.parametrize("name", FIGURES)
def test_no_text_overlaps(name):
    bad = overlaps(_figure(name))
    assert not bad, f"{name}: overlapping labels: {bad}"


def test_overlap_check_catches_an_overlap():
    """The checker itself: two labels drawn on top of each other are reported."""
    from slungload.plots.flight import new_figure

    fig = new_figure(figsize=(3, 2))
    ax = fig.add_subplot()
    ax.text(0.5, 0.5, "first label", transform=ax.transAxes)
    ax.text(0.52, 0.5, "second label", transform=ax.transAxes)
    assert any("first label" in o for o in overlaps(fig))


def test_start_up_zoom_panels_show_the_transient():
    from slungload.plots import flight

    runs = _runs()
    for fig, names in ((flight.position_responses(runs), ("x", "y", "z")),
                       (flight.swing_responses(runs), ("alpha", "beta"))):  # fmt: skip
        axes = fig.axes
        assert len(axes) == 2 * (len(names) + 1)  # and the difference row
        zoom = axes[1::2][: len(names)]
        for ax, name in zip(zoom, names, strict=True):
            assert ax.get_xlim() == pytest.approx(flight.TRANSIENT)
            lo, hi = ax.get_ylim()
            for r in runs.values():
                sel = r.t <= flight.TRANSIENT[1]
                v = r[name][sel] if name in "xyz" else np.degrees(r[name][sel])
                assert lo <= v.min() and v.max() <= hi, name


def test_ax_and_fig_arguments_draw_into_what_is_given():
    from matplotlib.figure import Figure

    from slungload.fuzzy import paper_tuner
    from slungload.plots import flight, fuzzy, studies

    runs = _runs()
    fz = short_runs()["fuzzy-pid"]
    parent = Figure(layout="constrained")
    subs = parent.subfigures(1, 2)
    assert flight.position_responses(runs, fig=subs[0]) is subs[0]
    assert flight.fuzzy_gains(fz, base_gains(fz), fig=subs[1]) is subs[1]
    assert len(parent.axes) == 8 + 6  # x, y, z, difference (two columns); 3 x 2 gains grid
    fig = Figure()
    ax = fig.add_subplot()
    assert studies.share_heatmap(np.eye(2), ["a", "b"], ["c", "d"], None, ax=ax) is fig
    fig2 = Figure()
    ax2 = fig2.add_subplot()
    assert fuzzy.plot_variable(paper_tuner().inputs[0], ax=ax2) is fig2


def test_vector_formats_are_vector_and_reproducible():
    from slungload.plots import flight

    fig = flight.swing_responses(_runs())
    pdf = flight.figure_bytes(fig, "pdf")
    svg = flight.figure_bytes(fig, "svg")
    png = flight.figure_bytes(fig, "png", dpi=200)
    assert pdf.startswith(b"%PDF") and b"/Subtype /Image" not in pdf
    assert b"<svg" in svg and b"<image" not in svg and b"swing" in svg  # text kept as text
    assert png.startswith(b"\x89PNG")
    import io

    from PIL import Image

    w, h = Image.open(io.BytesIO(png)).size
    assert w == round(9.0 * 200) and abs(h - fig.get_size_inches()[1] * 200) <= 1
    again = flight.swing_responses(_runs())  # the same runs give the same file, bit for bit
    assert flight.figure_bytes(again, "pdf") == pdf
    assert flight.figure_bytes(again, "svg") == svg
    with pytest.raises(ValueError, match="png, pdf, svg"):
        flight.figure_bytes(fig, "jpg")


def test_sets_labels_stay_inside_their_axes():
    """sets.png clipped the outermost term names (NB, PB): every label must be inside."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from slungload.fuzzy import paper_tuner
    from slungload.plots import fuzzy

    fig = fuzzy.plot_sets(paper_tuner())
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    for ax in fig.axes:
        box = ax.get_window_extent(renderer)
        for t in ax.texts:
            bb = t.get_window_extent(renderer)
            assert box.x0 - 0.5 <= bb.x0 and bb.x1 <= box.x1 + 0.5, t.get_text()
            assert bb.y1 <= box.y1 + 0.5, t.get_text()


def test_envelope_by_hand():
    from slungload.plots.flight import envelope

    t = np.arange(10.0)
    y = np.array([0, 4, 1, 3, 2, 9, 5, 8, 6, 7], dtype=float)
    tm, lo, hi, mean = envelope(t, y, windows=2)
    np.testing.assert_array_equal(tm, [2.0, 7.0])
    np.testing.assert_array_equal(lo, [0.0, 5.0])
    np.testing.assert_array_equal(hi, [4.0, 9.0])
    np.testing.assert_array_equal(mean, [2.0, 7.0])
    same = envelope(t, y, windows=20)  # shorter than the windows: returned as it is
    assert all(np.array_equal(v, w) for v, w in zip(same, (t, y, y, y), strict=True))


# --------------------------------------------------------------------------- #
# Fixed layouts (no layout engine): geometry by hand, every text on the page
# --------------------------------------------------------------------------- #

FLIGHT = ("fig4", "fig5", "fig6", "tracking", "gains", "ablation", "arena_position",
          "arena_swing", "arena_tracking", "arena_fig4")  # fmt: skip


def misplaced(fig, atol: float = TEXT_OVERLAP_PX) -> list[str]:
    """Texts drawn past the figure's edge, or into another axes' plotting area.

    A tick or axis label belongs to its own axes; titles and legends of one axes
    may not enter another. 3-D axes (whose box is their whole panel) are only
    held to the figure's edge, and their tick labels not at all: mplot3d places
    them itself, and leaves the ticks it does not draw where they were.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    page = fig.bbox
    flat = [ax for ax in fig.axes if ax.name != "3d" and ax.get_visible()]
    ticks_3d = {
        id(lab)
        for ax in fig.axes
        if ax.name == "3d"
        for axis in ax._axis_map.values()
        for tick in axis.get_major_ticks()
        for lab in (tick.label1, tick.label2)
    }
    found = []
    for t, bb in _texts(fig):
        if id(t) in ticks_3d:
            continue
        name = repr(t.get_text())
        if (bb.x0 < page.x0 - atol or bb.x1 > page.x1 + atol
                or bb.y0 < page.y0 - atol or bb.y1 > page.y1 + atol):  # fmt: skip
            found.append(f"{name} outside the figure ({bb.x0:.0f}..{bb.x1:.0f} px)")
        for ax in flat:
            if ax is t.axes:
                continue
            box = ax.get_window_extent(renderer)
            dx = min(box.x1, bb.x1) - max(box.x0, bb.x0)
            dy = min(box.y1, bb.y1) - max(box.y0, bb.y0)
            if dx > atol and dy > atol:
                found.append(f"{name} inside another axes ({dx:.1f} x {dy:.1f} px)")
    return found


@pytest.mark.parametrize("name", FLIGHT)
def test_flight_figures_have_a_fixed_layout_and_every_text_on_the_page(name):
    fig = _figure(name)
    assert fig.get_layout_engine() is None  # no constrained layout pass when saved
    bad = misplaced(fig)
    assert not bad, f"{name}: {bad}"


def test_misplaced_check_catches_a_label_off_the_page():
    """The checker itself: margins too narrow for the y labels put them off the figure."""
    from slungload.plots import flight

    fig = flight.position_responses(_runs())
    flight.fixed_layout(fig, 0.1, 0.1, 0.1, 0.1, wspace=0.05, hspace=0.05)
    bad = misplaced(fig)
    assert any("outside the figure" in b for b in bad)
    assert any("inside another axes" in b for b in bad)  # zoom column's ticks on the left


def test_fixed_layout_places_the_grid_in_inches():
    """Axes edges where margins and gaps in inches put them, computed by hand."""
    from slungload.plots.flight import fixed_layout, new_figure

    fig = new_figure(figsize=(10.0, 6.0), layout=None)
    axes = fig.subplots(2, 3)
    fixed_layout(fig, left=1.0, right=0.5, bottom=0.75, top=0.25, wspace=0.6, hspace=0.4)
    # width per axes: (10 - 1 - 0.5 - 2 * 0.6) / 3 = 2.4333 in; height: (6 - 1 - 0.4) / 2 = 2.3
    w, h = 7.3 / 3, 2.3
    for row in range(2):
        for col in range(3):
            box = axes[row][col].get_position()  # figure fractions
            x0 = 1.0 + col * (w + 0.6)
            y0 = 0.75 + (1 - row) * (h + 0.4)
            assert box.x0 * 10 == pytest.approx(x0, abs=1e-12)
            assert box.width * 10 == pytest.approx(w, abs=1e-12)
            assert box.y0 * 6 == pytest.approx(y0, abs=1e-12)
            assert box.height * 6 == pytest.approx(h, abs=1e-12)


def test_fixed_layouts_without_title_or_zoom_keep_every_text_on_the_page():
    """The margins follow the title and the zoom column: dropping them leaves no text off."""
    from slungload.plots import flight

    runs = _runs()
    fz = short_runs()["fuzzy-pid"]
    for name, fig in {
        "fig5, no title, no zoom": flight.position_responses(runs, title=None, transient=None),
        "fig6, no title": flight.swing_responses(runs, title=None),
        "tracking, no title": flight.tracking_errors(runs, title=None),
        "gains, no title": flight.fuzzy_gains(fz, base_gains(fz), title=None),
    }.items():
        bad = misplaced(fig) + overlaps(fig)
        assert not bad, f"{name}: {bad}"


# --------------------------------------------------------------------------- #
# Journal sizes: the one-column preset
# --------------------------------------------------------------------------- #


def small_texts(fig, column_in: float, min_pt: float, atol: float = MIN_TEXT_PT_ATOL) -> list[str]:
    """Drawn texts smaller than ``min_pt`` once ``fig`` is placed ``column_in`` inches wide.

    A text's size on the page is its font size times the placement scale
    (column width / figure width); only texts the renderer draws (a box of
    non-zero extent, :func:`_texts`) count.
    """
    scale = column_in / fig.get_size_inches()[0]
    found = []
    for t, bb in _texts(fig):
        pt = t.get_fontsize() * scale
        if pt < min_pt - atol:
            found.append(f"{t.get_text()!r}: {pt:.2f} pt ({bb.height:.0f} px high)")
    return found


@pytest.mark.parametrize("name", FIGURES)
def test_one_column_figures_have_journal_sized_text_and_no_overlaps(name):
    from slungload.plots.style import COLUMN_WIDTHS, MIN_FONT_PT, figure_style

    with figure_style("one-column", titles=False):
        fig = _figure(name)
    column = COLUMN_WIDTHS["one-column"]
    assert fig.get_size_inches()[0] == pytest.approx(column)  # placed at 100 %
    bad = small_texts(fig, column, MIN_FONT_PT)
    assert not bad, f"{name}: text below {MIN_FONT_PT} pt: {bad}"
    bad = overlaps(fig)
    assert not bad, f"{name}: overlapping labels: {bad}"
    if name in FLIGHT:
        bad = misplaced(fig)
        assert not bad, f"{name}: {bad}"


@pytest.mark.parametrize("name", ("fig5", "gains", "arena_swing", "shares"))
def test_two_column_figures_with_titles(name):
    from slungload.plots.style import COLUMN_WIDTHS, MIN_FONT_PT, figure_style

    with figure_style("two-column"):
        fig = _figure(name)
    column = COLUMN_WIDTHS["two-column"]
    assert fig.get_size_inches()[0] == pytest.approx(column)
    assert not small_texts(fig, column, MIN_FONT_PT)
    assert not overlaps(fig)
    if name in FLIGHT:
        assert fig.texts, "the figure title is drawn"  # suptitle
        assert not misplaced(fig)


def test_small_text_check_catches_text_shrunk_by_placement():
    """The checker itself: 10 pt text in a 9 in figure placed at 3.5 in is 3.9 pt."""
    from slungload.plots.flight import new_figure

    fig = new_figure(figsize=(9.0, 3.0))
    ax = fig.add_subplot()
    ax.set_xlabel("time t (s)", fontsize=10)
    bad = small_texts(fig, 3.5, 7.0)
    assert any("time t (s)" in b and "3.89 pt" in b for b in bad)
    assert not [b for b in small_texts(fig, 9.0, 7.0) if "time t" in b]


def test_no_title_drops_every_title():
    from slungload.plots import flight
    from slungload.plots.style import figure_style

    runs = _runs()
    with figure_style(None, titles=False):
        figs = [flight.position_responses(runs), flight.tracking_errors(runs),
                flight.trajectory_views(runs)]  # fmt: skip
    for fig in figs:
        assert fig._suptitle is None or not fig._suptitle.get_text()


def test_one_colour_and_label_per_controller_in_every_figure():
    """PID is blue and "PID" in Figs. 4-6 and the tracking errors, whatever it is called."""
    from matplotlib.colors import to_hex

    from slungload.plots import flight
    from slungload.plots.style import controller_colour, controller_label

    runs = _runs()
    for fig in (flight.trajectory_views(runs), flight.position_responses(runs),
                flight.swing_responses(runs), flight.tracking_errors(runs)):  # fmt: skip
        lines = [ln for ax in fig.axes for ln in ax.get_lines()]
        for kind, label, colour in (("pid", "PID", "#1f77b4"), ("fuzzy-pid", "fuzzy PID",
                                                                "#d62728")):  # fmt: skip
            mine = [ln for ln in lines if ln.get_label() == label]
            assert mine, label
            assert {to_hex(ln.get_color()) for ln in mine} == {colour}
            assert to_hex(controller_colour(kind)) == colour
    # the kind, its label and a variant name the same controller
    assert controller_label("lqr") == controller_label("LQI") == "LQI"
    assert controller_colour("LQI") == controller_colour("lqr")
    assert controller_label("zvd+pid") == controller_label("ZVD + PID") == "ZVD + PID"
    assert controller_label("fuzzy-pid, no swing loop") == "fuzzy PID, no swing loop"
    assert controller_colour("pid, no swing loop") == controller_colour("pid")
    arena = {controller_colour(n) for n in ARENA}
    assert len(arena) == len(ARENA)  # seven controllers, seven colours


def test_difference_panel_holds_the_second_run_minus_the_first():
    from slungload.plots import flight

    runs = _runs()
    fig = flight.position_responses(runs)
    diff_ax = fig.axes[2 * 3]  # rows x, y, z, then the difference; full column first
    a, b = runs["pid"], runs["fuzzy-pid"]
    lines = {ln.get_label(): ln for ln in diff_ax.get_lines()}
    for name in ("x", "y", "z"):
        np.testing.assert_allclose(lines[name].get_ydata(), b[name] - a[name], rtol=0, atol=0)
    assert diff_ax.get_ylabel().startswith("difference")
    assert len(flight.position_responses({"pid": a}).axes) == 2 * 3  # one run: none


def test_zoom_panels_have_y_labels():
    from slungload.plots import flight

    fig = flight.swing_responses(_runs())
    zoom = fig.axes[1::2]
    assert [ax.get_ylabel() for ax in zoom] == ["α (deg)", "β (deg)", "Δ (deg)"]


def test_fuzzy_gains_draws_only_panels_with_data():
    from slungload.plots import flight

    fz = short_runs()["fuzzy-pid"]
    base = base_gains(fz)
    panels = flight.gain_panels(base)
    expected = sum(any(base[c][j] > 0 for c in group) for group in flight.GAIN_GROUP_CHANNELS
                   for j in range(3))  # fmt: skip
    fig = flight.fuzzy_gains(fz, base)
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert len(shown) == len(panels) == expected
    assert all(ax.get_lines() for ax in shown)  # every panel drawn has data
    assert not any("no channel" in t.get_text() for ax in fig.axes for t in ax.texts)


def test_fig4_shows_the_top_view_the_start_up_and_the_load_relative_to_the_uav():
    from slungload.plots import flight

    runs = _runs()
    fig = flight.trajectory_views(runs)
    top, start, rel = fig.axes[:3]
    r = runs["pid"]
    line = next(ln for ln in rel.get_lines() if len(ln.get_xdata()) == r.t.size)
    np.testing.assert_allclose(line.get_xdata(), 100 * (r["x_load"] - r["x"]))
    np.testing.assert_allclose(line.get_ydata(), 100 * (r["y_load"] - r["y"]))
    sel = r.t <= flight.TRANSIENT[1]
    pid = next(ln for ln in start.get_lines() if ln.get_label() == "PID")
    np.testing.assert_allclose(pid.get_xdata(), r["x"][sel])
    for ax in (top, start, rel):
        assert ax.get_aspect() == 1.0  # equal scales: a circle looks round


def test_a_figure_passed_in_keeps_the_tick_size_of_its_other_axes():
    from matplotlib.figure import Figure

    from slungload.plots import studies
    from slungload.plots.style import figure_style

    fig = Figure()
    mine, theirs = fig.subplots(1, 2)
    theirs.tick_params(labelsize=13)
    with figure_style("two-column"):
        studies.sweep_scatter(np.arange(3.0), np.arange(3.0), "a (m)", "b (s)", ax=mine)
    assert theirs.xaxis.get_major_ticks()[0].label1.get_fontsize() == 13
    assert mine.xaxis.get_major_ticks()[0].label1.get_fontsize() == 7.0

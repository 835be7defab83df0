"""One look for every figure: each controller's label and colour, journal sizes, titles.

Controllers
    :func:`controller_label` and :func:`controller_colour` are the only places a
    figure, the report or the animation gets a controller's name or colour from,
    so PID is blue and "PID" in every figure, table and frame. They take the name
    a study gives a run: a controller kind (``"pid"``, ``"lqr"``, ``"zvd+pid"``),
    its display label (``"LQI"``), or either followed by ``", "`` and a variant
    (``"pid, no swing loop"``: PID's colour, drawn dashed, :func:`controller_dash`).

Journal sizes
    ``with figure_style(width="one-column", titles=False): ...`` makes every figure
    drawn inside the block as wide as a journal column and its text the journal's
    size *after placement* (the figure is placed at 100 %): body text
    :data:`JOURNAL_FONT_PT`, nothing below :data:`MIN_FONT_PT`. The widths are
    IEEE's (Elsevier's are within 0.1 in): one column 3.5 in, two columns 7.16 in
    (:data:`COLUMN_WIDTHS`), or any width in inches. Outside such a block a figure
    keeps its screen size (9-10 in wide, 10 pt text).
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, TypeVar

from slungload.control import registry
from slungload.errors import ConfigError

# --------------------------------------------------------------------------- #
# Controllers
# --------------------------------------------------------------------------- #

CONTROLLER_LABELS: dict[str, str] = {name: k.label for name, k in registry.KINDS.items()}
"""Display label of each controller kind (the registry's, :mod:`slungload.control.registry`)."""

CONTROLLER_COLOURS: dict[str, str] = {name: k.colour for name, k in registry.KINDS.items()}
"""Colour of each controller kind (matplotlib names; the registry's)."""

SHAPERS = registry.SHAPER_PREFIXES
"""Input shapers a controller may be behind (``zvd+pid``)."""

OTHER_COLOURS = (
    "tab:pink", "tab:olive", "tab:cyan", "tab:gray", "gold", "teal", "navy", "darkred",
    "darkkhaki", "slateblue", "sienna", "deepskyblue", "orchid", "yellowgreen", "indigo",
    "coral", "darkslategray", "peru",
)  # fmt: skip
"""Colours of shaped controllers (one per shaper and kind) and of names not known here."""

_BY_LABEL = {v.lower(): k for k, v in CONTROLLER_LABELS.items()}


def _kind(name: str) -> tuple[str, str]:
    """``(kind, variant)`` of a run name: ``"LQI, no swing loop"`` -> ``("lqr", "no swing loop")``.

    The kind is returned as given when it is not one known here.
    """
    base, _, variant = str(name).partition(", ")
    base = base.strip()
    low = base.lower()
    if low in CONTROLLER_LABELS:
        return low, variant
    if low in _BY_LABEL:
        return _BY_LABEL[low], variant
    shaper, plus, rest = low.replace(" ", "").partition("+")
    if plus and shaper in SHAPERS:
        inner, _ = _kind(rest)
        if inner in CONTROLLER_LABELS:
            return f"{shaper}+{inner}", variant
    return base, variant


def controller_label(name: str) -> str:
    """The display label of the run named ``name`` (a kind, a label, or either + variant).

    ``"pid"`` -> ``"PID"``, ``"zvd+pid"`` -> ``"ZVD + PID"``, ``"fuzzy-pid, no swing
    loop"`` -> ``"fuzzy PID, no swing loop"``; a name not known here is returned as it is.
    """
    kind, variant = _kind(name)
    if kind in CONTROLLER_LABELS:
        label = CONTROLLER_LABELS[kind]
    elif "+" in kind and kind.partition("+")[0] in SHAPERS:
        label = registry.label(kind)
    else:
        label = registry.label(kind)  # a class of the user's: its name
    return f"{label}, {variant}" if variant else label


def controller_colour(name: str) -> str:
    """The colour (matplotlib name) of the run named ``name``, the same in every figure.

    Kinds have fixed colours (:data:`CONTROLLER_COLOURS`); each shaped kind its own
    from :data:`OTHER_COLOURS`; any other name a colour of :data:`OTHER_COLOURS`
    chosen by a checksum of the name (the same on every call and machine).
    """
    kind, _ = _kind(name)
    if kind in CONTROLLER_COLOURS:
        return CONTROLLER_COLOURS[kind]
    shaper, plus, inner = kind.partition("+")
    if plus and shaper in SHAPERS and inner in CONTROLLER_COLOURS:
        i = SHAPERS.index(shaper) * len(CONTROLLER_COLOURS) + list(CONTROLLER_COLOURS).index(inner)
        return OTHER_COLOURS[i % len(OTHER_COLOURS)]
    return OTHER_COLOURS[zlib.crc32(kind.encode()) % len(OTHER_COLOURS)]


TAB_HEX = {
    "tab:blue": "#1f77b4", "tab:orange": "#ff7f0e", "tab:green": "#2ca02c",
    "tab:red": "#d62728", "tab:purple": "#9467bd", "tab:brown": "#8c564b",
    "tab:pink": "#e377c2", "tab:gray": "#7f7f7f", "tab:olive": "#bcbd22", "tab:cyan": "#17becf",
}  # fmt: skip
"""matplotlib's ``tab:`` colours in hex (the report's plotly and the browser know no ``tab:``)."""


def controller_colour_css(name: str) -> str:
    """:func:`controller_colour` as a CSS colour (hex for matplotlib's ``tab:`` names)."""
    c = controller_colour(name)
    return TAB_HEX.get(c, c)


def controller_dash(name: str) -> str:
    """Line style of the run named ``name``: dashed for a variant (``"pid, no swing loop"``)."""
    return "--" if _kind(name)[1] else "-"


# --------------------------------------------------------------------------- #
# Journal sizes
# --------------------------------------------------------------------------- #

COLUMN_WIDTHS: dict[str, float] = {"one-column": 3.5, "two-column": 7.16}
"""Figure widths of the presets, inches (IEEE Transactions: 3.5 in and 7.16 in)."""

JOURNAL_FONT_PT = 8.0
"""Body text of a figure at a journal width (axis labels, titles), pt."""

MIN_FONT_PT = 7.0
"""The smallest text of a figure at a journal width (ticks, legends, notes), pt."""

SCREEN_FONT_PT = 10.0
"""Body text of a figure at its screen size (matplotlib's default), pt."""

MIN_WIDTH_IN, MAX_WIDTH_IN = 2.0, 20.0
"""The widths a figure may be asked for, inches."""


@dataclass(frozen=True)
class FigureStyle:
    """How the figures drawn now look.

    Attributes
    ----------
    width : float or None
        Figure width, inches; None: each figure's own screen size.
    titles : bool
        Draw figure titles (False: captions in the paper instead).
    """

    width: float | None = None
    titles: bool = True

    def __post_init__(self) -> None:
        if self.width is not None and not MIN_WIDTH_IN <= self.width <= MAX_WIDTH_IN:
            raise ValueError(
                f"figure width must be {MIN_WIDTH_IN:g}-{MAX_WIDTH_IN:g} in, got {self.width!r}"
            )

    @property
    def journal(self) -> bool:
        """Whether the figures are sized for a journal (a width was asked for)."""
        return self.width is not None

    def font(self, kind: str = "normal") -> float:
        """Font size, pt: ``"normal"`` (labels, titles), ``"small"`` (ticks, legends) or ``"tiny"``.

        At a journal width ``small`` and ``tiny`` are :data:`MIN_FONT_PT`; at screen
        size they are matplotlib's ``small`` (8.3 pt) and 7 pt.
        """
        if kind not in ("normal", "small", "tiny"):
            raise ValueError(f"font kind must be normal, small or tiny, got {kind!r}")
        if self.journal:
            return JOURNAL_FONT_PT if kind == "normal" else MIN_FONT_PT
        return {"normal": SCREEN_FONT_PT, "small": SCREEN_FONT_PT / 1.2, "tiny": 7.0}[kind]

    def em(self) -> float:
        """Body text relative to the screen size's (margins in inches scale with it)."""
        return self.font("normal") / SCREEN_FONT_PT

    def size(self, screen: tuple[float, float], height: Callable[[float], float]) -> tuple:
        """Figure size, inches: ``screen`` at screen size, else ``(width, height(width))``."""
        if self.width is None:
            return screen
        return (self.width, float(height(self.width)))

    def rc(self) -> dict[str, Any]:
        """Matplotlib rc settings of this style (text sizes)."""
        normal, small = self.font("normal"), self.font("small")
        return {
            "font.size": normal,
            "axes.labelsize": normal,
            "axes.titlesize": normal,
            "figure.titlesize": normal + (1.0 if self.journal else 2.0),
            "xtick.labelsize": small,
            "ytick.labelsize": small,
            "legend.fontsize": small,
            "legend.title_fontsize": small,
        }


_STYLE: contextvars.ContextVar[FigureStyle | None] = contextvars.ContextVar(
    "slungload_figure_style", default=None
)
_SCREEN = FigureStyle()


def current() -> FigureStyle:
    """The :class:`FigureStyle` in force (:func:`figure_style`; screen size outside one)."""
    return _STYLE.get() or _SCREEN


def parse_width(text: str | float | None) -> float | None:
    """``"one-column"``, ``"two-column"`` or a width in inches (``"5.5"``) as inches.

    Raises
    ------
    ConfigError
        Naming what is allowed.
    """
    if text is None:
        return None
    if isinstance(text, str) and text in COLUMN_WIDTHS:
        return COLUMN_WIDTHS[text]
    allowed = (
        f"one-column ({COLUMN_WIDTHS['one-column']:g} in), two-column "
        f"({COLUMN_WIDTHS['two-column']:g} in) or a width in inches, "
        f"{MIN_WIDTH_IN:g}-{MAX_WIDTH_IN:g}"
    )
    try:
        width = float(text)
    except ValueError:
        raise ConfigError(f"--width: got {text!r}; allowed: {allowed}") from None
    if not MIN_WIDTH_IN <= width <= MAX_WIDTH_IN:
        raise ConfigError(f"--width: got {text!r}; allowed: {allowed}")
    return width


@contextlib.contextmanager
def figure_style(width: str | float | None = None, titles: bool = True) -> Iterator[FigureStyle]:
    """Within this block, figures are ``width`` wide (a preset or inches) with or without titles.

    Parameters
    ----------
    width : {"one-column", "two-column"} or float, optional
        The journal width (:data:`COLUMN_WIDTHS`) or a width in inches; None keeps
        each figure's screen size.
    titles : bool
        False drops every figure's title (the caption says it in a paper).
    """
    style = FigureStyle(parse_width(width), titles)
    token = _STYLE.set(style)
    try:
        yield style
    finally:
        _STYLE.reset(token)


F = TypeVar("F", bound=Callable[..., Any])


def styled(function: F) -> F:
    """Draw the figure of ``function`` in the current style's text sizes.

    The rc settings hold while the figure is built; tick labels, which matplotlib
    makes when the figure is drawn, get their size fixed on the axes the function
    made or was given (``ax=``), so the figure looks the same wherever it is
    saved; other axes of a figure passed in keep theirs.
    """

    @functools.wraps(function)
    def draw(*args: Any, **kwargs: Any) -> Any:
        import matplotlib
        from matplotlib.axes import Axes

        s = current()
        values = (*args, *kwargs.values())
        given = [v for v in values if isinstance(v, Axes)]
        figures = [v.figure if isinstance(v, Axes) else v for v in values]
        before = {id(a) for f in figures if isinstance(getattr(f, "axes", None), list)
                  for a in f.axes}  # fmt: skip
        with matplotlib.rc_context(s.rc()):  # type: ignore[arg-type]  # keys are rc names
            fig = function(*args, **kwargs)
        for ax in getattr(fig, "axes", []):
            if id(ax) not in before or ax in given:
                ax.tick_params(labelsize=s.font("small"))
        return fig

    return draw  # type: ignore[return-value]

"""The controller kinds: the one place each is named.

Every consumer (the scenario schema, the builder, the arena, tuning, robustness, the
env, the command line's help, the docs table and the contract tests) reads
:data:`KINDS`. A kind is a class of ``slungload.control``, configured by a scenario
table, with a display name, a docs page, a tuning space (the parameters ``slungload
tune`` searches) and, for most, a compiled step (``docs/controllers.md``).

A user's class is a kind too, named ``"package.module:Name"`` wherever a kind is
(:func:`is_class_path`); the scenario then says ``[controller] kind = "python"`` and
``class = "package.module:Name"``. Importing it runs its code, so a scenario file
that names one is flown only when the user allows it (:mod:`slungload.control.trust`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from slungload.conventions import OUTER_CHANNELS, SWING_CHANNELS
from slungload.errors import ConfigError

__all__ = [
    "KINDS",
    "PYTHON_KIND",
    "SHAPER_PREFIXES",
    "ControllerKind",
    "Parameter",
    "is_class_path",
    "kind",
    "label",
]


@dataclass(frozen=True)
class Parameter:
    """One searched parameter of a tuning space: a multiplier on some scenario values.

    A channel parameter multiplies ``field`` of each controller channel in
    ``channels``; a table parameter (``table`` set) multiplies ``table.field`` (of a
    vector field, the ``components`` given); ``table = "options"`` multiplies the
    entry ``field`` of ``[controller.options]`` (a user's class). ``positive``: the
    starting value must be > 0 (a value searched in log space cannot leave 0).
    """

    name: str
    channels: tuple[str, ...] = ()
    field: str = ""
    positive: bool = True
    table: str | None = None
    components: tuple[int, ...] = ()

    def targets(self) -> tuple[tuple[str, str, int | None], ...]:
        """``(table or channel, field, component)`` of every value this parameter multiplies."""
        if self.table is None:
            return tuple((c, self.field, None) for c in self.channels)
        if self.components:
            return tuple((self.table, self.field, i) for i in self.components)
        return ((self.table, self.field, None),)


def table_parameters(table: str, *fields: str) -> tuple[Parameter, ...]:
    """One parameter ``table.field`` per field of the scenario table ``table``."""
    return tuple(Parameter(f"{table}.{f}", field=f, table=table) for f in fields)


_PID = (
    Parameter("xy.kp", ("x", "y"), "kp"),
    Parameter("xy.ki", ("x", "y"), "ki"),
    Parameter("xy.kd", ("x", "y"), "kd"),
    Parameter("z.kp", ("z",), "kp"),
    Parameter("z.ki", ("z",), "ki"),
    Parameter("z.kd", ("z",), "kd"),
    Parameter("swing.kp", SWING_CHANNELS, "kp"),
    Parameter("swing.kd", SWING_CHANNELS, "kd"),
)
_FUZZY = (
    Parameter("ke", OUTER_CHANNELS, "ke"),
    Parameter("kec", OUTER_CHANNELS, "kec"),
    Parameter("scale_kp", OUTER_CHANNELS, "scale_kp", positive=False),
    Parameter("scale_ki", OUTER_CHANNELS, "scale_ki", positive=False),
    Parameter("scale_kd", OUTER_CHANNELS, "scale_kd", positive=False),
)


@dataclass(frozen=True)
class ControllerKind:
    """A controller kind of the registry.

    Attributes
    ----------
    name : str
        ``[controller] kind`` in a scenario, and the name on the command line.
    label : str
        Display name in tables, figures and reports.
    class_path : str
        ``"package.module:Name"`` of its class (built by ``from_scenario``).
    table : str or None
        The scenario table that configures it (``[lqr]``); None: the channel tables.
    page : str
        Its docs page.
    tuning : tuple of Parameter
        What ``slungload tune`` searches.
    compiled : bool
        Whether it flies in the compiled loop (``compiled()``); else the Python loop.
    extra : str or None
        The optional extra it needs (``pip install 'slungload[EXTRA]'``).
    requires : tuple of str
        Modules of that extra, checked before any work.
    cascade : bool
        One of the eight-channel cascade's kinds (``pid``, ``fuzzy-pid``): set on
        every channel, a channel may override it.
    colour : str
        Its colour in every figure, the report and the animation (a matplotlib name).
    """

    name: str
    label: str
    class_path: str
    table: str | None
    page: str
    tuning: tuple[Parameter, ...]
    compiled: bool = True
    extra: str | None = None
    requires: tuple[str, ...] = field(default_factory=tuple)
    cascade: bool = False
    colour: str = "tab:gray"


KINDS: dict[str, ControllerKind] = {
    k.name: k
    for k in (
        ControllerKind(
            "pid", "PID", "slungload.control.cascade:CascadeController", None,
            "docs/controllers.md", _PID, cascade=True, colour="tab:blue",
        ),
        ControllerKind(
            "fuzzy-pid", "fuzzy PID", "slungload.control.cascade:CascadeController", None,
            "docs/fuzzy.md", _PID + _FUZZY, cascade=True, colour="tab:red",
        ),
        ControllerKind(
            "lqr", "LQI", "slungload.control.lqr:LQIController", "lqr",
            "docs/controllers/lqr.md",
            table_parameters(
                "lqr", "position", "velocity", "swing", "swing_rate", "integral", "thrust",
                "moment",
            ), colour="tab:green",
        ),
        ControllerKind(
            "adrc", "ADRC", "slungload.control.adrc:ADRCController", "adrc",
            "docs/controllers/adrc.md",
            (
                *table_parameters(
                    "adrc", "position_wc", "position_wo", "height_wc", "height_wo", "b0"
                ),
                Parameter("swing.kp", SWING_CHANNELS, "kp"),  # the swing PD it keeps
                Parameter("swing.kd", SWING_CHANNELS, "kd"),
            ), colour="tab:purple",
        ),
        ControllerKind(
            "geometric", "geometric", "slungload.control.geometric:GeometricController",
            "geometric", "docs/controllers/geometric.md",
            (
                Parameter("geometric.kx.xy", field="kx", table="geometric", components=(0, 1)),
                Parameter("geometric.kx.z", field="kx", table="geometric", components=(2,)),
                Parameter("geometric.kv.xy", field="kv", table="geometric", components=(0, 1)),
                Parameter("geometric.kv.z", field="kv", table="geometric", components=(2,)),
                *table_parameters("geometric", "cable_frequency", "cable_damping"),
                Parameter("geometric.ki.xy", field="ki", table="geometric", components=(0, 1)),
                Parameter("geometric.ki.z", field="ki", table="geometric", components=(2,)),
            ), colour="tab:orange",
        ),
        ControllerKind(
            "mpc", "MPC", "slungload.control.mpc:MPCController", "mpc",
            "docs/controllers/mpc.md",
            (
                *table_parameters("mpc", "position", "velocity", "swing", "swing_rate", "force"),
                Parameter("mpc.ki.z", field="ki", table="mpc", components=(2,)),
            ),
            compiled=False, extra="arena", requires=("osqp",), colour="tab:brown",
        ),
    )
}  # fmt: skip
"""Every built-in controller kind, by name, in the order tables list them."""

PYTHON_KIND = "python"
"""``[controller] kind`` of a user's class (named by ``class``)."""

SHAPER_PREFIXES: tuple[str, ...] = ("zv", "zvd", "ei")
"""Input shapers a kind may be flown behind: ``SHAPER+NAME`` (``zvd+pid``)."""

SHAPER_PARAMETERS: tuple[Parameter, ...] = table_parameters("shaper", "frequency")
"""What ``tune`` adds for ``SHAPER+NAME``: the shaper's frequency."""

SHAPER_LABELS: dict[str, str] = {"zv": "ZV", "zvd": "ZVD", "ei": "EI"}

_CLASS_PATH = re.compile(r"^[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*$")


def is_class_path(name: str) -> bool:
    """Whether ``name`` names a user's class, ``"package.module:Name"``."""
    return bool(_CLASS_PATH.match(name))


def kind(name: str) -> ControllerKind:
    """The built-in kind ``name``, or ConfigError naming what is allowed."""
    try:
        return KINDS[name]
    except KeyError:
        raise ConfigError(
            f"unknown controller kind {name!r}; allowed: {', '.join(KINDS)}, or a class of "
            'yours as "package.module:Name"'
        ) from None


def label(name: str) -> str:
    """The display name of an arena name: a kind, ``SHAPER+NAME`` or a user's class.

    ``"lqr"`` -> ``"LQI"``, ``"zvd+pid"`` -> ``"ZVD + PID"``,
    ``"my_pkg.mod:MyController"`` -> ``"MyController"``.
    """
    shaper, plus, base = name.rpartition("+")
    if plus and shaper in SHAPER_LABELS:
        return f"{SHAPER_LABELS[shaper]} + {label(base)}"
    if name in KINDS:
        return KINDS[name].label
    if is_class_path(name):
        return name.rpartition(":")[2].rpartition(".")[2]
    return name

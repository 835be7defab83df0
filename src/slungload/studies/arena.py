"""The anti-swing arena: every named controller on the same scenario, one table.

Names: every kind of the registry (:data:`slungload.control.registry.KINDS`: the
scenario's cascade as ``pid`` and ``fuzzy-pid``, and the baselines of
``docs/controllers/``), a class of the user's as ``package.module:Name``, and any of
them behind an input shaper, ``zv+NAME``, ``zvd+NAME``, ``ei+NAME`` (the scenario's
``[shaper]`` table with that kind: by default at the nominal plant's hover swing
frequency, damping 0). ``all`` is every kind plus ``zvd+pid``. Each name is a scenario
(:func:`arena_scenario`: ``[controller] kind`` and ``[shaper] kind``) whose controller
is built as any scenario's is.

Every controller flies the same plant, trajectory, disturbances, sensor noise and
checks, in the compiled loop where it has a compiled step (else through the Python
loop). The compute time per step is the controller's ``update`` alone, timed after
the run on the run's own measurements and references (wall clock, machine-dependent,
after a warm-up call), so it is comparable across kinds. The table has the paper's
figures plus RMSE, ITAE, swing peak and RMS, control effort and the compute time per
step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload._extras import require_scenario_extras
from slungload._io import atomic_folder, write_text_atomic
from slungload.control.interface import ReferencePoint
from slungload.control.registry import KINDS, PYTHON_KIND, SHAPER_PREFIXES, is_class_path, label
from slungload.control.trust import allow_python_controllers
from slungload.conventions import N_STATES, SWING_CHANNELS
from slungload.errors import ConfigError
from slungload.experiment import Result, json_text, simulate, write_run_files
from slungload.sim.build import scenario_controller
from slungload.sim.scenario import Scenario
from slungload.studies.common import fmt, headline
from slungload.studies.compare import PAPER_FIGURES

__all__ = [
    "ARENA_CONTROLLERS",
    "Arena",
    "arena_controller",
    "arena_name",
    "arena_names",
    "arena_scenario",
    "arena_table",
    "fly_arena",
    "run_arena",
    "write_arena",
]

ARENA_CONTROLLERS: tuple[str, ...] = tuple(KINDS)
"""The arena's base controllers; each may be prefixed with a shaper (``zvd+pid``)."""

ALL: tuple[str, ...] = (*ARENA_CONTROLLERS, "zvd+pid")
"""What ``all`` means."""


def arena_names(text: str) -> tuple[str, ...]:
    """Parse ``"pid,lqr,zvd+pid,my_pkg.mod:Mine"`` or ``"all"`` into names, refusing unknown ones.

    A user's class named here is allowed to be imported (it was asked for by name,
    :mod:`slungload.control.trust`).

    Raises
    ------
    ConfigError
        Naming the bad entry and what is allowed.
    """
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ConfigError("--controllers: give at least one name, or all")
    out: list[str] = []
    for n in names:
        if n == "all":
            out.extend(ALL)
            continue
        check_arena_name(n)
        base = n.rpartition("+")[2]
        if is_class_path(base):
            allow_python_controllers([base])
        out.append(n)
    return tuple(dict.fromkeys(out))  # in order, without repeats


def check_arena_name(name: str) -> None:
    """Raise ConfigError unless ``name`` is a kind, a class path or ``SHAPER+`` either."""
    shaper, _, base = name.rpartition("+")
    known = base in ARENA_CONTROLLERS or is_class_path(base)
    if not known or (shaper and shaper not in SHAPER_PREFIXES) or name.count("+") > 1:
        raise ConfigError(
            f"--controllers: unknown controller {name!r}; allowed: "
            f"{', '.join(ARENA_CONTROLLERS)}, all, a class of yours as package.module:Name, "
            f"or SHAPER+NAME with SHAPER one of {', '.join(SHAPER_PREFIXES)} (e.g. zvd+pid)"
        )


def arena_scenario(scenario: Scenario, name: str) -> Scenario:
    """``scenario`` flown by the arena's ``name`` (see :func:`arena_names`).

    ``NAME`` becomes ``[controller] kind = NAME`` (:meth:`Scenario.with_controller`)
    and ``[shaper] kind = "none"``, ``SHAPER+NAME`` the same with ``[shaper] kind =
    SHAPER`` (at the shaper table's frequency, by default the nominal plant's hover
    swing frequency); a class ``package.module:Name`` becomes ``kind = "python"`` with
    that ``class`` (its ``[controller.options]`` kept where the scenario already flies
    it). The result reproduces the run on its own (``slungload run``).
    """
    check_arena_name(name)
    shaper, _, base = name.rpartition("+")
    if is_class_path(base):
        ctrl = scenario.controller
        options = ctrl.options if ctrl.class_path == base else None
        out = scenario.model_copy(
            update={
                "controller": ctrl.model_copy(
                    update={"kind": PYTHON_KIND, "class_path": base, "options": options}
                )
            }
        )
    else:
        out = scenario.with_controller(base)
    kind = shaper or "none"  # the name says it all: "pid" is the unshaped cascade
    if out.shaper.kind != kind:
        out = out.model_copy(update={"shaper": out.shaper.model_copy(update={"kind": kind})})
    return out


def arena_controller(scenario: Scenario, name: str) -> Any:
    """The controller object ``name`` (see :func:`arena_names`) for ``scenario``.

    Built as any scenario's controller is (:func:`slungload.sim.build.scenario_controller`
    of :func:`arena_scenario`): one way to build a controller.
    """
    return scenario_controller(arena_scenario(scenario, name))


@dataclass(frozen=True)
class Arena:
    """The arena's runs and timings.

    Attributes
    ----------
    results : dict of str to Result
        One run per name, same scenario.
    step_times : dict of str to ndarray
        Compute time of each ``update`` call, s (wall clock; machine-dependent).
    """

    results: dict[str, Result]
    step_times: dict[str, NDArray[np.float64]]

    def table(self) -> str:
        """The plain-text table of :func:`arena_table`."""
        return arena_table(self)


def run_arena(
    scenario: Any,
    names: Sequence[str],
    progress: Callable[[str], None] | None = None,
) -> Arena:
    """Fly ``scenario`` with every controller in ``names`` (:func:`fly_arena`)."""
    return fly_arena({name: arena_scenario(scenario, name) for name in names}, progress)


def fly_arena(
    scenarios: Mapping[str, Scenario], progress: Callable[[str], None] | None = None
) -> Arena:
    """Fly each ``{name: scenario}`` with its own controller, then time its steps."""
    say = progress or (lambda _msg: None)
    for run_scenario in scenarios.values():  # a missing extra fails before the first run
        require_scenario_extras(run_scenario)
    results: dict[str, Result] = {}
    times: dict[str, NDArray[np.float64]] = {}
    for name, run_scenario in scenarios.items():
        say(f"running {label(name)} ...")
        results[name] = simulate(run_scenario)
        times[name] = step_times(scenario_controller(run_scenario), results[name])
    return Arena(results, times)


STEP_TIMING_CALLS = 2000
"""``update`` calls timed per controller (the first reported apart)."""


def step_times(
    controller: Any, result: Result, calls: int = STEP_TIMING_CALLS
) -> NDArray[np.float64]:
    """Wall-clock time of each ``update`` call of ``controller`` on ``result``'s own periods, s.

    The controller is reset and called on the run's recorded states and references of
    its first ``calls`` periods, then reset again. The first call compiles or warms what
    it needs: :func:`arena_headline` reports it apart. A compiled kind's ``update`` calls
    its compiled step: the time includes the one Python call around it.
    """
    names = result.labels
    data = result.data
    state = data[:, :N_STATES]
    ref_cols = [names.index(c) for c in ("x_ref", "y_ref", "z_ref", "xd_ref", "yd_ref", "zd_ref")]
    yaw_col = names.index("psi_ref")
    period = float(result.t[1] - result.t[0]) if result.t.size > 1 else 0.0
    n = min(calls, data.shape[0])
    controller.reset()
    out = np.empty(n)
    for k in range(n):
        r = data[k, ref_cols]
        ref = ReferencePoint(
            (r[0], r[1], r[2]), (r[3], r[4], r[5]), (0.0, 0.0, 0.0), data[k, yaw_col], 0.0, 0.0
        )
        y = np.ascontiguousarray(state[k])
        if not np.all(np.isfinite(y)):
            out = out[:k]
            break
        start = time.perf_counter()
        controller.update(k * period, y, ref)
        out[k] = time.perf_counter() - start
    controller.reset()
    return out


def arena_name(scenario: Scenario) -> str:
    """The arena's name of what ``scenario`` flies: ``lqr``, ``zvd+pid`` ...

    The inverse of :func:`arena_scenario`; a ``kind = "python"`` scenario raises
    ConfigError.
    """
    kind = scenario.controller.kind
    if kind == PYTHON_KIND and scenario.controller.class_path:
        kind = scenario.controller.class_path
    elif kind not in ARENA_CONTROLLERS:
        raise ConfigError(
            f"{scenario.name}: controller.kind {kind!r} is not an arena controller; allowed: "
            f"{', '.join(ARENA_CONTROLLERS)}"
        )
    shaper = scenario.shaper.kind
    return kind if shaper == "none" else f"{shaper}+{kind}"


def arena_headline(result: Result, step_times: NDArray[np.float64]) -> dict[str, float]:
    """The comparison's figures plus swing RMS and the compute time per step (us)."""
    out = headline(result)
    sm = result.metrics.get("swing", {})
    for a in SWING_CHANNELS:
        if a in sm:
            out[f"{a} swing RMS (deg)"] = math.degrees(sm[a]["rms"])
    if step_times.size:
        # the first call compiles or fills caches (10-14 ms for fuzzy PID, geometric):
        # reported apart, not as the controller's cost per step
        us = step_times * 1e6
        steady = us[1:] if us.size > 1 else us
        out["compute per step, median (us)"] = float(np.median(steady))
        out["compute per step, p99 (us)"] = float(np.percentile(steady, 99))
        out["compute, first call (us)"] = float(us[0])
    return out


def _columns(arena: Arena) -> list[tuple[str, Callable[[str], float | None]]]:
    heads = {k: arena_headline(r, arena.step_times[k]) for k, r in arena.results.items()}
    cols: list[tuple[str, Callable[[str], float | None]]] = []
    for k in arena.results:
        cols.append((label(k), partial(_figure, heads[k])))
        if k in PAPER_FIGURES:
            cols.append((f"{label(k)} (paper)", partial(_figure, PAPER_FIGURES[k])))
    return cols


def _figure(figures: Mapping[str, float], name: str) -> float | None:
    return figures.get(name)


def _figure_names(arena: Arena) -> list[str]:
    names: dict[str, None] = {}
    for k, r in arena.results.items():
        names.update(dict.fromkeys(arena_headline(r, arena.step_times[k])))
    return list(names)


def arena_table(arena: Arena) -> str:
    """One row per figure, one column per controller (and the paper's for PID, fuzzy PID)."""
    cols = _columns(arena)
    names = _figure_names(arena)
    w0 = max(len(n) for n in names)
    widths = [max(len(h), 8) for h, _ in cols]
    lines = ["  ".join([" " * w0, *(h.rjust(w) for (h, _), w in zip(cols, widths, strict=True))])]
    for n in names:
        cells = [fmt(f(n)).rjust(w) for (_, f), w in zip(cols, widths, strict=True)]
        lines.append("  ".join([n.ljust(w0), *cells]))
    status = [
        f"{label(k)}: {r.status.value}" + (f" ({r.reason})" if r.reason else "")
        for k, r in arena.results.items()
    ]
    return "\n".join([*lines, "", "status: " + "; ".join(status)])


def arena_markdown(arena: Arena) -> str:
    """The table in Markdown."""
    cols = _columns(arena)
    rows = [
        "| figure | " + " | ".join(h for h, _ in cols) + " |",
        "|" + "---|" * (len(cols) + 1),
    ]
    for n in _figure_names(arena):
        rows.append("| " + " | ".join([n, *(fmt(f(n)) for _, f in cols)]) + " |")
    return "\n".join(rows)


def write_arena(arena: Arena, folder: str | Path, overwrite: bool = False) -> Path:
    """Write the table, metrics, time series and overlaid figures of an arena to ``folder``."""
    from slungload.plots import flight

    folder = Path(folder)
    runs = dict(arena.results)  # by name: plots.style labels and colours them
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        for k, r in arena.results.items():
            write_run_files(r, tmp, tag=arena_tag(k))
        figs: Mapping[str, Any] = {
            "position.png": flight.position_responses(runs),
            "swing.png": flight.swing_responses(runs),
            "tracking_errors.png": flight.tracking_errors(runs),
        }
        for name, fig in figs.items():
            flight.save_figure(fig, tmp / name)
        summary = {
            "ours": {k: arena_headline(r, arena.step_times[k]) for k, r in arena.results.items()},
            "paper": PAPER_FIGURES,
            "status": {
                k: {"status": r.status.value, "reason": r.reason} for k, r in arena.results.items()
            },
            "note": "compute times are wall clock on the machine that ran the arena",
        }
        write_text_atomic(tmp / "arena.json", json_text(summary))
        write_text_atomic(tmp / "arena.md", arena_markdown(arena) + "\n")
    return folder


def arena_tag(name: str) -> str:
    """The file-name tag of an arena name: ``zvd+pid`` -> ``zvd_pid``, a class -> its name."""
    base = name.rpartition("+")[2]
    if is_class_path(base):
        name = name.replace(base, label(base))
    return name.replace("-", "_").replace("+", "_").replace(".", "_").replace(":", "_")

"""``slungload run SCENARIO``: simulate one scenario, save its results and figures."""

from __future__ import annotations

import argparse
import math
from typing import Any

from slungload.cli.animate import add_animate_flag, check_animate, maybe_animate
from slungload.cli.common import (
    add_save_options,
    cable_line,
    check_out,
    positive_float,
    save_options,
    say,
)
from slungload.cli.figure_options import add_figure_options, figures_as_asked, write_run_figures
from slungload.conventions import SWING_CHANNELS


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``run`` command to ``sub``."""
    p = sub.add_parser(
        "run",
        help="simulate one scenario and save its results",
        description="Simulate one scenario and write its results folder: the exact scenario "
        "(scenario.toml, which reruns bit for bit), metrics, time series, metadata and "
        "figures (3-D trajectory, position, swing angles, tracking errors; fuzzy gains for "
        "a fuzzy PID). Prints the position and swing figures. See docs/scenario.md.",
    )
    p.add_argument("scenario", help='a scenario TOML file, or "paper" (built in)')
    p.add_argument(
        "--controller", choices=("pid", "fuzzy-pid"), help="put this controller on every channel"
    )
    p.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        help="simulated time, s (default: the scenario's)",
    )
    p.add_argument("--out", default="results/run", help="output folder (default: results/run)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    add_save_options(p)
    p.add_argument("--no-figures", dest="figures", action="store_false",
                   help="write no figures (Figs. 4-6, tracking errors, fuzzy gains)")  # fmt: skip
    add_figure_options(p)
    add_animate_flag(p)
    p.set_defaults(handler=_cmd_run)


def _cmd_run(args: argparse.Namespace) -> int:
    from slungload._io import atomic_folder
    from slungload.experiment import SimulationInterrupted, simulate, write_run_files
    from slungload.sim.scenario import load_scenario

    overrides = {"duration": args.duration} if args.duration is not None else None
    scenario = load_scenario(args.scenario, controller=args.controller, overrides=overrides)
    check_out(args.out, args.overwrite)
    save_options(args, scenario)  # a bad --rate is refused before the run
    check_animate(args)
    say(f"running {args.scenario} ({scenario.duration:g} s simulated) ...")
    try:
        result = simulate(scenario)
    except SimulationInterrupted as exc:
        with atomic_folder(args.out, overwrite=args.overwrite) as tmp:
            write_run_files(exc.result, tmp, **save_options(args))
        end = float(exc.result.t[-1]) if exc.result.t.size else 0.0
        say(
            f"slungload run: interrupted at t = {end:.3f} s of {scenario.duration:g} s; the "
            f"record so far is in {args.out} (status: interrupted)"
        )
        return 130
    with atomic_folder(args.out, overwrite=args.overwrite) as tmp:
        write_run_files(result, tmp, **save_options(args))
        if args.figures and result.t.size > 1:
            with figures_as_asked(args):
                write_run_figures(result, tmp)
    for line in summary_lines(result.metrics):
        print(line)
    cable = cable_line(result)
    if cable:
        print(cable + " (every event in metadata.json)")
    elif result.slack_intervals:
        (a, b), n = result.slack_intervals[0], len(result.slack_intervals)
        more = f" (and {n - 1} more interval(s), in metadata.json)" if n > 1 else ""
        say(
            f"warning: the cable went slack (tension <= 0) from t = {a:.3f} s to {b:.3f} s{more}; "
            'the model assumes a taut cable (simulation.on_slack = "stop" ends the run there; '
            '[cable] model = "hybrid" lets it go slack)'
        )
    print(f"status: {result.status.value}{': ' + result.reason if result.reason else ''}")
    print(f"results written to {args.out}")
    maybe_animate(args, args.out)
    return 0 if result.ok else 1


def summary_lines(metrics: dict[str, Any]) -> list[str]:
    """The run's figures: settling, RMSE, overshoot per axis; swing peak and steady, deg."""
    lines = []
    for ax, v in metrics.get("position", {}).items():
        lines.append(
            f"{ax}: settling time {v['settling_time']:.3f} s, RMSE {v['rmse']:.4f} m, "
            f"overshoot {v['overshoot']:.4f} m"
        )
    swing = metrics.get("swing", {})
    for name in SWING_CHANNELS:
        if name in swing:
            v = swing[name]
            lines.append(
                f"{name}: peak swing {math.degrees(v['peak']):.3f} deg, steady swing "
                f"{math.degrees(v['steady']):.3f} deg (steady peak "
                f"{math.degrees(v['steady_peak']):.3f} deg)"
            )
    return lines

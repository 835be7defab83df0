"""``slungload run SCENARIO``: simulate one scenario and save its results."""

from __future__ import annotations

import argparse

from slungload.cli.common import check_out, say


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``run`` command to ``sub``."""
    p = sub.add_parser("run", help="simulate one scenario and save its results")
    p.add_argument("scenario", help='a scenario TOML file, or "paper" (built in)')
    p.add_argument(
        "--controller", choices=("pid", "fuzzy-pid"), help="put this controller on every channel"
    )
    p.add_argument("--out", default="results/run", help="output folder (default: results/run)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.set_defaults(handler=_cmd_run)


def _cmd_run(args: argparse.Namespace) -> int:
    from slungload.experiment import simulate
    from slungload.sim.scenario import load_scenario

    scenario = load_scenario(args.scenario, controller=args.controller)
    check_out(args.out, args.overwrite)
    say(f"running {args.scenario} ({scenario.duration:g} s simulated) ...")
    result = simulate(scenario)
    result.save(args.out, overwrite=args.overwrite)
    pm = result.metrics.get("position", {})
    for ax, v in pm.items():
        print(
            f"{ax}: settling time {v['settling_time']:.3f} s, RMSE {v['rmse']:.4f} m, "
            f"overshoot {v['overshoot']:.4f} m"
        )
    if result.slack_intervals:
        (a, b), n = result.slack_intervals[0], len(result.slack_intervals)
        more = f" (and {n - 1} more interval(s), in metadata.json)" if n > 1 else ""
        say(
            f"warning: the cable went slack (tension <= 0) from t = {a:.3f} s to {b:.3f} s{more}; "
            'the model assumes a taut cable (simulation.on_slack = "stop" ends the run there)'
        )
    print(f"status: {result.status.value}{': ' + result.reason if result.reason else ''}")
    print(f"results written to {args.out}")
    return 0 if result.ok else 1

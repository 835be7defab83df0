"""The ``slungload`` command line. ``main(argv) -> int``; exit status 2 on bad input."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from slungload import __version__
from slungload.errors import SlungloadError

Handler = Callable[[argparse.Namespace], int]


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="slungload",
        description="Quadrotor with a cable-suspended load: simulate, control, compare.",
    )
    parser.add_argument("--version", action="version", version=f"slungload {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    _register_run(sub)
    _register_compare(sub)
    from slungload import cli_fuzzy

    cli_fuzzy.register(sub)
    from slungload import cli_studies

    cli_studies.register(sub)
    return parser


def _say(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _register_run(sub: argparse._SubParsersAction) -> None:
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
    _check_out(args.out, args.overwrite)
    _say(f"running {args.scenario} ({scenario.duration:g} s simulated) ...")
    result = simulate(scenario)
    result.save(args.out, overwrite=args.overwrite)
    pm = result.metrics.get("position", {})
    for ax, v in pm.items():
        print(
            f"{ax}: settling time {v['settling_time']:.3f} s, RMSE {v['rmse']:.4f} m, "
            f"overshoot {v['overshoot']:.4f} m"
        )
    if result.slack_intervals:
        _say(f"warning: the cable went slack in {len(result.slack_intervals)} interval(s)")
    print(f"status: {result.status.value}{': ' + result.reason if result.reason else ''}")
    print(f"results written to {args.out}")
    return 0 if result.ok else 1


def _check_out(out: str, overwrite: bool) -> None:
    from pathlib import Path

    path = Path(out)
    if path.exists() and not overwrite:
        raise SlungloadError(f"{out}: output folder exists; pass --overwrite to replace it")
    if path.exists() and not path.is_dir():
        raise SlungloadError(f"{out}: output path exists and is not a folder")


def _register_compare(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare", help="the paper's experiment: PID against fuzzy PID, figures and table"
    )
    p.add_argument(
        "scenario", nargs="?", default="paper", help='scenario TOML file or "paper" (default)'
    )
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.add_argument(
        "--no-ablation", action="store_true", help="skip the runs without the swing loop"
    )
    p.set_defaults(handler=_cmd_compare)


def _cmd_compare(args: argparse.Namespace) -> int:
    from slungload.compare import run_comparison, write_comparison
    from slungload.sim.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    _check_out(args.out, args.overwrite)
    comparison = run_comparison(scenario, ablation=not args.no_ablation, progress=_say)
    write_comparison(comparison, args.out, overwrite=args.overwrite)
    print(comparison.table())
    if comparison.ablation:
        print()
        print(comparison.ablation_table())
    for k, r in comparison.results.items():
        if not r.ok:
            _say(f"warning: {k} run ended early: {r.reason}")
    print(f"\nfigures, metrics and time series written to {args.out}/")
    return 0 if all(r.ok for r in comparison.results.values()) else 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return int(exc.code or 0)
    handler: Handler = args.handler
    try:
        return handler(args)
    except SlungloadError as exc:
        if args.debug:
            raise
        print(f"slungload {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"slungload {args.command}: interrupted", file=sys.stderr)
        return 130


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())

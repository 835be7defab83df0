"""The ``slungload`` command line. ``main(argv) -> int``; exit status 2 on bad input."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from slungload import __version__
from slungload._cli_common import check_out, report_comparison, say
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
    from slungload import cli_sweep

    cli_sweep.register(sub)
    from slungload import cli_studies

    cli_studies.register(sub)
    return parser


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
    import numpy as np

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
    events = result.events
    if events.shape[0]:
        snaps = events[events[:, 1] > 0]
        n_slack = int(np.sum(events[:, 1] < 0))
        biggest = snaps[np.argmax(snaps[:, 2])] if snaps.shape[0] else None
        print(
            f"cable: went slack {n_slack} time(s), snapped taut {snaps.shape[0]} time(s)"
            + (
                f", largest impulse {biggest[2]:.4g} N s at t = {biggest[0]:.4f} s"
                if biggest is not None
                else ""
            )
            + " (every event in metadata.json)"
        )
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
    return 0 if result.ok else 1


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
    from slungload import cli_studies

    cli_studies.add_compare_arguments(p)
    p.set_defaults(handler=_cmd_compare)


def _cmd_compare(args: argparse.Namespace) -> int:
    from slungload import cli_studies
    from slungload.compare import run_comparison, write_comparison
    from slungload.sim.scenario import load_scenario

    rc = cli_studies.handle_compare_extras(args)
    if rc is not None:
        return rc
    scenario = load_scenario(args.scenario)
    check_out(args.out, args.overwrite)
    comparison = run_comparison(scenario, ablation=not args.no_ablation, progress=say)
    write_comparison(comparison, args.out, overwrite=args.overwrite)
    return report_comparison(comparison, args.out)


EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
"""Exit statuses: done; a run ended early (diverged, slack cable); bad input or an
unwritable output; a bug in slungload; interrupted (Ctrl-C). See docs/errors.md."""


def _split_debug(argv: Sequence[str]) -> tuple[list[str], bool]:
    """Take ``--debug`` out of ``argv`` wherever it is (before a ``--``)."""
    args, debug = list(argv), False
    end = args.index("--") if "--" in args else len(args)
    if "--debug" in args[:end]:
        debug = True
        args = [a for a in args[:end] if a != "--debug"] + args[end:]
    return args, debug


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status.

    Bad input (a :class:`~slungload.errors.SlungloadError`) prints one or two lines
    on stderr and returns 2, without a traceback; ``--debug`` (anywhere on the line)
    re-raises it instead. See :data:`EXIT_OK` and the statuses beside it.
    """
    argv, debug = _split_debug(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    debug = debug or bool(getattr(args, "debug", False))
    handler: Handler = args.handler
    command = " ".join(str(v) for v in (args.command, getattr(args, "fuzzy_command", None)) if v)
    prefix = f"slungload {command}"
    try:
        return handler(args)
    except SlungloadError as exc:
        if debug:
            raise
        say(f"{prefix}: error: {exc}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        if debug:
            raise
        say(f"{prefix}: interrupted; results written so far are complete, none half-written")
        return EXIT_INTERRUPTED
    except OSError as exc:  # an output the library writes directly (figures, ...)
        if debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        say(f"{prefix}: error: {where}{exc.strerror or exc}")
        return EXIT_BAD_INPUT
    except MemoryError:
        if debug:
            raise
        say(f"{prefix}: error: out of memory (shorten the run or lengthen its sampling period)")
        return EXIT_RUN_FAILED
    except Exception as exc:
        if debug:
            raise
        say(
            f"{prefix}: internal error: {type(exc).__name__}: {exc}\n"
            "this is a bug in slungload; rerun with --debug for the traceback and report it"
        )
        return EXIT_INTERNAL


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())

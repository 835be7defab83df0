"""The ``slungload`` command line. ``main(argv) -> int``; exit status 2 on bad input.

One module per command, each with ``register(subparsers)``; :data:`COMMANDS` lists them
in the order ``slungload --help`` shows them, so a new command is one module plus one entry.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from slungload import __version__
from slungload.cli import (
    animate,
    calibrate,
    compare,
    fuzzy,
    plot,
    report,
    robustness,
    sweep,
    transfer,
    tune,
)
from slungload.cli import run as run_command
from slungload.cli.common import say
from slungload.errors import SlungloadError

Handler = Callable[[argparse.Namespace], int]

COMMANDS = (
    run_command, compare, fuzzy, sweep, tune, robustness, calibrate, report, animate, plot,
    transfer,
)  # fmt: skip
"""The command modules, each with ``register(subparsers)``, in ``--help`` order."""


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="slungload",
        description="Quadrotor with a cable-suspended load: simulate, control, compare.",
    )
    parser.add_argument("--version", action="version", version=f"slungload {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback on errors")
    parser.add_argument(
        ALLOW_PYTHON,
        action="store_true",
        help="let scenario files name a controller class of yours to import and run "
        '([controller] kind = "python"); without it such a file is refused '
        "(docs/controllers.md, 'What a scenario file can do')",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for command in COMMANDS:
        command.register(sub)
    _remember_parsers(parser)
    return parser


def _remember_parsers(parser: argparse.ArgumentParser) -> None:
    """Give each (sub)command parser a ``command_parser`` default: itself, for its usage errors."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                child.set_defaults(command_parser=child)
                _remember_parsers(child)


API_WORDS = {"overwrite=True": "--overwrite", "resume=True": "--resume"}
"""Library messages name keyword arguments; on the command line they are these options."""


def _cli_words(message: str) -> str:
    """``message`` with the Python API's keyword arguments worded as command-line options."""
    for api, option in API_WORDS.items():
        message = message.replace(f"pass {api}", f"pass {option}").replace(api, option)
    return message


EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
"""Exit statuses: done; a run ended early (diverged, slack cable); bad input or an
unwritable output; a bug in slungload; interrupted (Ctrl-C). See docs/errors.md."""


ALLOW_PYTHON = "--allow-python-controller"


def _split_flag(argv: Sequence[str], flag: str) -> tuple[list[str], bool]:
    """Take ``flag`` out of ``argv`` wherever it is (before a ``--``); whether it was there."""
    args, found = list(argv), False
    end = args.index("--") if "--" in args else len(args)
    if flag in args[:end]:
        found = True
        args = [a for a in args[:end] if a != flag] + args[end:]
    return args, found


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status.

    Bad input (a :class:`~slungload.errors.SlungloadError`) prints one or two lines
    on stderr and returns 2, without a traceback; ``--debug`` (anywhere on the line)
    re-raises it instead. See :data:`EXIT_OK` and the statuses beside it.
    """
    argv, debug = _split_flag(sys.argv[1:] if argv is None else argv, "--debug")
    argv, allow_python = _split_flag(argv, ALLOW_PYTHON)
    if allow_python:
        from slungload.control.trust import allow_python_controllers

        allow_python_controllers()
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:  # reported with the usage of the command they were given to
            target = getattr(args, "command_parser", parser)
            target.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    debug = debug or bool(getattr(args, "debug", False))
    handler: Handler = args.handler
    sub_command = getattr(args, "fuzzy_command", None) or getattr(args, "plot_command", None)
    command = " ".join(str(v) for v in (args.command, sub_command) if v)
    prefix = f"slungload {command}"
    try:
        return handler(args)
    except SlungloadError as exc:
        if debug:
            raise
        say(f"{prefix}: error: {_cli_words(str(exc))}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:
        if debug:
            raise
        from slungload.studies.journal import StudyInterrupted

        if isinstance(exc, StudyInterrupted):  # a study that keeps its finished work
            say(f"{prefix}: {exc}")
        else:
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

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
    parser.add_argument(
        "--debug", action="store_true", help="show the Python traceback on errors"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    from slungload import cli_fuzzy

    cli_fuzzy.register(sub)
    return parser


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

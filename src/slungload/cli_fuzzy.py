"""``slungload fuzzy ...`` subcommands (export, surface, sets). Owned by the fuzzy work."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``fuzzy`` command and its subcommands to ``sub``."""
    p = sub.add_parser("fuzzy", help="the fuzzy gain tuner: export .fis, plot surfaces and sets")
    p.set_defaults(handler=lambda args: (p.print_help(), 0)[1])

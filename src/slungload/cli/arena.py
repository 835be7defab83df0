"""``slungload compare --controllers NAMES``: the anti-swing arena on one scenario.

``add_arena_arguments(parser)`` adds the flag to ``compare`` (``cli/compare.py``),
``handle_arena(args)`` runs it (None when the flag was not given).
"""

from __future__ import annotations

import argparse

from slungload.cli.common import check_out, kind_names, say, show_tracebacks
from slungload.cli.figure_options import figures_as_asked
from slungload.cli.report import report_inside
from slungload.control.registry import SHAPER_PREFIXES


def add_arena_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--controllers`` to ``compare``."""
    parser.add_argument(
        "--controllers",
        metavar="NAMES",
        help="the arena: fly the scenario with each named controller (comma-separated: "
        f"{kind_names()}, a class of yours as package.module:Name, SHAPER+NAME with SHAPER "
        f"{', '.join(SHAPER_PREFIXES)}, or all) and write one table with the paper's "
        "figures, RMSE, ITAE, swing peak and RMS, effort and compute time per step "
        "(docs/controllers/arena.md)",
    )


def handle_arena(args: argparse.Namespace) -> int | None:
    """Run ``compare --controllers``; None when the flag was not given."""
    names_text = getattr(args, "controllers", None)
    if names_text is None:
        return None
    from slungload.sim.scenario import load_scenario
    from slungload.studies.arena import arena_names, run_arena, write_arena

    names = arena_names(names_text)
    duration = getattr(args, "duration", None)
    scenario = load_scenario(
        args.scenario,
        overrides={"duration": duration} if duration is not None else None,
        settings=getattr(args, "settings", ()),
    )
    check_out(args.out, args.overwrite)
    arena = run_arena(scenario, names, progress=say)
    with figures_as_asked(args), report_inside(getattr(args, "report", True)):
        write_arena(arena, args.out, overwrite=args.overwrite)
    print(arena.table())
    show_tracebacks(args, arena.results)
    say(f"wrote {args.out}")
    failed = [k for k, r in arena.results.items() if r.status.value != "completed"]
    return 1 if failed else 0

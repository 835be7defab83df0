"""``slungload transfer``: tune on the paper's plant, fly on a realistic one (docs/studies.md)."""

from __future__ import annotations

import argparse
from pathlib import Path

from slungload.cli.common import (
    add_set_option,
    add_study_options,
    nonneg_int,
    positive_int,
    scenario_help,
    study_work,
)
from slungload.cli.resume import add_resume_option, check_study_out, journal_for, study_settings


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``transfer`` command to ``sub``."""
    p = sub.add_parser(
        "transfer",
        help="tune on the paper's plant, fly defaults and tuned on a realistic plant",
        description="Tune each controller on SOURCE (slungload tune's optimiser, budget and "
        "cost), then fly its default and tuned gains on SOURCE and on TARGET (the same "
        "scenario with TARGET's plant tables). Writes transfer.md/csv/json (cost, RMSE, "
        "swing peaks and RMS, effort, cable events, status per run), claims.csv (every "
        "'A beats B' of SOURCE checked on TARGET) and the flown scenarios.",
    )
    p.add_argument("--source", default="paper", help="scenario tuned on: "
                   + scenario_help("paper"))  # fmt: skip
    p.add_argument("--target", default="realistic",
                   help='scenario whose plant the gains fly on (default: "realistic")')  # fmt: skip
    p.add_argument("--controllers", default="pid,fuzzy-pid",
                   help="comma-separated controller kinds (default: pid,fuzzy-pid)")  # fmt: skip
    p.add_argument("--budget", type=positive_int, default=60,
                   help="tuning simulations per controller (default: 60)")  # fmt: skip
    p.add_argument("--seed", type=nonneg_int, default=0, help="tuning seed (default: 0)")
    p.add_argument("--tuned", metavar="DIR", default=None,
                   help="take tuned_<kind>.toml from DIR (slungload tune --out) instead of "
                   "tuning")  # fmt: skip
    add_set_option(p, "both SOURCE and TARGET")
    add_study_options(p, "results/transfer")
    add_resume_option(p)
    p.set_defaults(handler=_cmd_transfer)


def _cmd_transfer(args: argparse.Namespace) -> int:
    from slungload.errors import SlungloadError
    from slungload.sim.scenario import load_scenario
    from slungload.studies.arena import arena_names
    from slungload.studies.transfer import run_transfer, write_transfer
    from slungload.studies.tuning import tuned_filename

    kinds = list(arena_names(args.controllers))
    tuned = {}
    if args.tuned is not None:
        for kind in kinds:
            path = Path(args.tuned) / tuned_filename(kind)
            if not path.exists():
                raise SlungloadError(f"{path}: missing (write it with slungload tune --out)")
            tuned[kind] = load_scenario(path)
    source = load_scenario(args.source, settings=args.settings)
    target = load_scenario(args.target, settings=args.settings)
    check_study_out(args)
    settings = study_settings(args, source, target, *tuned.values())
    to_tune = sum(k not in tuned for k in kinds)
    with journal_for(args, "transfer", settings, args.budget * to_tune + 4 * len(kinds)) as j:
        study = run_transfer(kinds, source, target, budget=args.budget, seed=args.seed,
                             tuned=tuned, work=study_work(args, j),
                             duration=args.duration)  # fmt: skip
        write_transfer(study, args.out, overwrite=True)
    print(study.table())
    print()
    n = study.survival()
    print(f"claims of {study.source} on {study.target}: {n['yes']} survive, {n['no']} do not, "
          f"{n['not flown']} not flown (claims.csv)")  # fmt: skip
    print(f"written to {args.out}/")
    return 0 if all(r["status"] == "completed" for r in study.rows) else 1

"""``slungload tune --objectives``: every controller's trade-off front (``compare --tuned``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from slungload.cli.common import say


def tune_fronts(args: argparse.Namespace, kinds: tuple[str, ...]) -> int:
    """Find the front of every controller of ``kinds``, write them and their comparison."""
    from slungload._extras import require_extra, require_scenario_extras
    from slungload.cli.figure_options import figures_as_asked
    from slungload.cli.resume import check_study_out, journal_for, study_settings
    from slungload.errors import ConfigError
    from slungload.sim.scenario import load_scenario
    from slungload.studies.arena import arena_scenario
    from slungload.studies.fronts import parse_objectives, tune_front, write_fronts
    from slungload.studies.tuning import de_schedule

    objectives = parse_objectives(args.objectives)
    if args.swing_weight is not None:
        raise ConfigError(
            "--swing-weight weighs the swing in the one cost of tune; with --objectives "
            "tracking and swing are separate objectives: leave --swing-weight out"
        )
    require_extra("fronts", "tune --objectives")
    scenario = load_scenario(args.scenario, settings=args.settings)
    for kind in kinds:  # a missing extra fails before the first controller is tuned
        require_scenario_extras(arena_scenario(scenario, kind))
    check_study_out(args)
    pop, gens = de_schedule(args.budget, args.population)
    results = {}
    settings = study_settings(args, scenario)
    with journal_for(args, "tune", settings, args.budget * len(kinds)) as journal:
        for kind in kinds:
            kept = len(journal.done(kind))
            again = f" ({kept} kept from the journal)" if kept else ""
            say(f"front of {kind}: {args.budget} simulations = population {pop} x {gens + 1}"
                f"{again} ...")  # fmt: skip
            results[kind] = tune_front(
                scenario,
                kind,
                objectives,
                args.budget,
                args.seed,
                args.workers,
                duration=args.duration,
                span=args.span,
                population=args.population,
                progress=say,
                scheduler=args.scheduler,
                journal=journal,
            )
        with figures_as_asked(args):
            folder = write_fronts(results, args.out, overwrite=True)
    show_fronts(folder)
    say(f"fronts written to {args.out}/ (fronts.csv, fronts.png; "
        f"again: slungload compare --tuned {args.out})")  # fmt: skip
    return 0


def show_fronts(folder: Path) -> bool:
    """Print the hypervolume and attainment tables of the fronts in ``folder``, if it has any.

    Returns
    -------
    bool
        False when ``folder`` holds no ``fronts.json`` (nothing printed).
    """
    from slungload.studies.fronts import comparison_text, read_fronts

    comparison = read_fronts(folder)
    if comparison is None:
        return False
    print(f"trade-off fronts in {folder} ({', '.join(comparison['objectives'])})")
    print(comparison_text(comparison))
    return True

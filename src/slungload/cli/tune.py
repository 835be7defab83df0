"""``slungload tune SCENARIO``: tune every arena controller alike (see docs/studies.md)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from slungload.cli.common import (
    add_set_option,
    add_study_options,
    kind_names,
    nonneg_int,
    positive_int,
    say,
    scenario_help,
    study_work,
)
from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.cli.resume import add_resume_option, check_study_out, journal_for, study_settings
from slungload.control.registry import KINDS

BOTH = tuple(name for name, kind in KINDS.items() if kind.cascade)
"""What ``--controller both`` (the default) tunes: the paper's two controllers."""


def controller_names(text: str) -> tuple[str, ...]:
    """``--controller``: ``both``, ``all`` or comma-separated arena names (``lqr,zvd+pid``)."""
    from slungload.errors import ConfigError
    from slungload.studies.arena import arena_names

    names: list[str] = []
    for part in (t.strip() for t in text.split(",")):
        if part == "both":
            names.extend(BOTH)
            continue
        try:
            names.extend(arena_names(part))
        except ConfigError as exc:
            raise ConfigError(
                str(exc).replace("--controllers", "--controller").replace(", all,", ", both, all,")
            ) from None
    return tuple(dict.fromkeys(names))


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``tune`` command to ``sub``."""
    p = sub.add_parser(
        "tune",
        help="tune PID, fuzzy PID and the arena's baselines with the same optimiser, budget "
        "and cost",
        description="Tune each named controller's parameters (PID gains; the fuzzy PID's K0, "
        "ke, kec and output scales; the LQR weights, ADRC bandwidths, geometric gains, MPC "
        "weights, a shaper's frequency: docs/studies.md) by seeded differential evolution "
        "with the same budget of simulations and the same cost (ITAE of the position error "
        "plus weighted swing ITAE). Writes tuned_NAME.toml (full scenario files) and "
        "tuning.json. Ctrl-C keeps every finished simulation in OUT/journal.jsonl; "
        "--resume finishes the tuning to the same files.",
    )
    p.add_argument("scenario", nargs="?", default="paper", help=scenario_help("paper"))
    p.add_argument("--controller", metavar="NAMES", default="both",
                   help=f"what to tune: comma-separated arena names ({kind_names()}, a class "
                   "of yours as package.module:Name with tuning_options, SHAPER+NAME), both "
                   "(pid and fuzzy-pid, the default) or all (the arena's all)")  # fmt: skip
    p.add_argument("--budget", type=positive_int, default=200,
                   help="simulations per controller, exactly (default: 200)")  # fmt: skip
    p.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default: 0)")
    p.add_argument("--population", type=positive_int, default=None,
                   help="population, divides the budget (default: near sqrt(budget))")  # fmt: skip
    p.add_argument("--swing-weight", type=float, default=None,
                   help="weight of the swing ITAE in the cost, m/rad (default: 1; not with "
                   "--objectives)")  # fmt: skip
    p.add_argument("--objectives", metavar="NAMES", default=None,
                   help="find each controller's Pareto front of these objectives instead of "
                   "minimising one cost: two or three of tracking, swing-peak, effort "
                   "(docs/metrics.md), e.g. tracking,swing-peak; writes fronts.json, "
                   "fronts.csv (hypervolumes), fronts_dominated.csv, front_NAME.csv and "
                   "fronts.png (needs the fronts extra)")  # fmt: skip
    p.add_argument("--reference", metavar="VALUES", default=None,
                   help="with --objectives: the hypervolume's reference point, one value per "
                   "objective in its unit (default: the fronts' worst values plus 10%% of "
                   "their range)")  # fmt: skip
    p.add_argument("--span", type=float, default=4.0,
                   help="each gain multiplier lies in [1/span, span] (default: 4)")  # fmt: skip
    p.add_argument("--scheduler", metavar="URL", default=None,
                   help="evaluate each generation on a Dask cluster (tcp://HOST:PORT)")  # fmt: skip
    add_set_option(p)
    add_study_options(p, "results/tune")
    add_resume_option(p)
    add_figure_options(p)
    p.set_defaults(handler=_cmd_tune)


def tune_each(
    args: argparse.Namespace,
    kinds: tuple[str, ...],
    what: str,
    tune_one: Callable[[Any, str, Any], Any],
    write: Callable[[dict[str, Any]], Any],
) -> dict[str, Any]:
    """Tune every kind of ``kinds`` alike, journaled in ``args.out``, then ``write`` the results.

    ``tune_one(scenario, kind, work)`` tunes one controller (``tune`` or the
    fronts' ``tune_front``); ``what`` names it in the progress lines. Missing extras
    and an ``--out`` that cannot take the study fail before the first simulation.
    """
    from slungload._extras import require_scenario_extras
    from slungload.sim.scenario import load_scenario
    from slungload.studies.arena import arena_scenario
    from slungload.studies.tuning import de_schedule

    scenario = load_scenario(args.scenario, settings=args.settings)
    for kind in kinds:  # a missing extra fails before the first controller is tuned
        require_scenario_extras(arena_scenario(scenario, kind))
    check_study_out(args)
    pop, gens = de_schedule(args.budget, args.population)
    results = {}
    settings = study_settings(args, scenario)
    with journal_for(args, "tune", settings, args.budget * len(kinds)) as journal:
        work = study_work(args, journal)
        for kind in kinds:
            kept = len(journal.done(kind))
            again = f" ({kept} kept from the journal)" if kept else ""
            say(f"{what} {kind}: {args.budget} simulations = population {pop} x {gens + 1}"
                f"{again} ...")  # fmt: skip
            results[kind] = tune_one(scenario, kind, work)
        with figures_as_asked(args):
            write(results)
    return results


def _cmd_tune(args: argparse.Namespace) -> int:
    from slungload.studies.tuning import tune, write_tuning

    kinds = controller_names(args.controller)
    if args.objectives is None and args.reference is not None:
        from slungload.errors import ConfigError

        raise ConfigError("--reference only applies with --objectives (the fronts' hypervolume)")
    if args.objectives is not None:
        return tune_fronts(args, kinds)

    def tune_one(scenario: Any, kind: str, work: Any) -> Any:
        return tune(
            scenario,
            kind,
            args.budget,
            args.seed,
            work=work,
            duration=args.duration,
            swing_weight=1.0 if args.swing_weight is None else args.swing_weight,
            span=args.span,
            population=args.population,
        )

    results = tune_each(args, kinds, "tuning", tune_one,
                        lambda res: write_tuning(res, args.out, overwrite=True))  # fmt: skip
    for kind, res in results.items():
        print(
            f"{kind}: cost {res.start_cost:.6g} -> {res.cost:.6g} "
            f"({res.n_simulations} simulations of {res.duration:g} s)"
        )
        for name, mult in res.multipliers.items():
            print(f"  {name:18s} x {mult:.4g}")
    print(
        f"tuned scenarios written to {args.out}/ "
        f"(compare them: slungload compare --tuned {args.out})"
    )
    return 0


def tune_fronts(args: argparse.Namespace, kinds: tuple[str, ...]) -> int:
    """Find the front of every controller of ``kinds``, write them and their comparison."""
    from slungload._extras import require_extra
    from slungload.cli.fronts import show_fronts
    from slungload.errors import ConfigError
    from slungload.studies.fronts import check_reference, parse_objectives, tune_front, write_fronts

    objectives = parse_objectives(args.objectives)
    reference = None if args.reference is None else check_reference(args.reference, objectives)
    if args.swing_weight is not None:
        raise ConfigError(
            "--swing-weight weighs the swing in the one cost of tune; with --objectives "
            "tracking and swing are separate objectives: leave --swing-weight out"
        )
    require_extra("fronts", "tune --objectives")

    def tune_one(scenario: Any, kind: str, work: Any) -> Any:
        return tune_front(
            scenario,
            kind,
            objectives,
            args.budget,
            args.seed,
            work=work,
            duration=args.duration,
            span=args.span,
            population=args.population,
        )

    tune_each(args, kinds, "front of", tune_one,
              lambda res: write_fronts(res, args.out, True, reference))  # fmt: skip
    show_fronts(Path(args.out))
    say(f"fronts written to {args.out}/ (fronts.csv, fronts.png; "
        f"again: slungload compare --tuned {args.out})")  # fmt: skip
    return 0

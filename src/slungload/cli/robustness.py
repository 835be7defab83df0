"""``slungload robustness SCENARIO``: any set of controllers over load, cable and wind."""

from __future__ import annotations

import argparse

from slungload.cli.common import (
    add_scheduler_option,
    add_set_option,
    add_study_options,
    kind_names,
    say,
    scenario_help,
    study_work,
    tuned_with_settings,
)
from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.cli.report import add_report_flag, report_inside
from slungload.cli.resume import add_resume_option, check_study_out, journal_for, study_settings


def _float_list(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers (e.g. 0.1,0.2), got {text!r}"
        ) from None


GRID_NAMES = ("full", "small")
"""The choices of ``--grid`` (:data:`slungload.studies.robustness.GRIDS`; a test checks)."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``robustness`` command to ``sub``."""
    r = sub.add_parser(
        "robustness",
        help="controllers, unchanged, over load mass, cable length and wind",
        description="Fly controllers (default PID and fuzzy PID) with the scenario's settings "
        "over load masses, cable lengths, constant wind forces on the UAV (along +x) and gusts; "
        "write per controller the median, worst case and failures of the cost and key figures, "
        "the share of conditions in which each has the lowest cost and, with both PID and "
        "fuzzy PID, the share of conditions where fuzzy PID wins.",
    )
    r.add_argument("scenario", nargs="?", default="paper", help=scenario_help("paper"))
    r.add_argument("--controllers", metavar="NAMES", default="pid,fuzzy-pid",
                   help="comma-separated controllers, as for compare --controllers "
                   f"({kind_names()}, package.module:Name, SHAPER+NAME, or all); each must "
                   "be a kind the scenario can fly (default: pid,fuzzy-pid)")  # fmt: skip
    r.add_argument("--tuned", metavar="DIR", default=None,
                   help="fly each controller's tuned scenario DIR/tuned_NAME.toml (as written "
                   "by slungload tune) instead of SCENARIO")  # fmt: skip
    r.add_argument("--grid", choices=tuple(GRID_NAMES), default="full",
                   help="full: 5 masses x 5 cables x 3 winds = 75 conditions (default); small: "
                   "3 x 3 x 3 = 27 (masses 0.05,0.2,0.5 kg, cables 0.2,0.5,1 m, winds 0,1,2 N); "
                   "--masses, --cables, --winds, --gusts replace a level list")  # fmt: skip
    r.add_argument("--masses", type=_float_list, default=None,
                   help="load masses, kg (default: the --grid's)")  # fmt: skip
    r.add_argument("--cables", type=_float_list, default=None,
                   help="cable lengths, m (default: the --grid's)")  # fmt: skip
    r.add_argument("--winds", type=_float_list, default=None,
                   help="constant wind force on the UAV along +x, N (default: 0,1,2)")  # fmt: skip
    r.add_argument("--gusts", type=_float_list, default=None,
                   help="gust force std on the UAV per axis, N (default: 0)")  # fmt: skip
    r.add_argument("--margin", type=float, default=0.0,
                   help="relative margin a win needs (default: 0, strictly lower)")  # fmt: skip
    r.add_argument("--controller-knows-load", action="store_true",
                   help="let the controller's nominal model take each load mass")  # fmt: skip
    r.add_argument("--integral-limits", choices=("sized", "scenario"), default="sized",
                   help="position integral limits of the cascade controllers (PID, fuzzy PID): "
                   "sized for the grid's loads and winds (default) or the scenario's as they "
                   "are; other controllers keep their own")  # fmt: skip
    add_set_option(r, "the scenario (with --tuned: of every tuned scenario)")
    add_study_options(r, "results/robustness")
    add_resume_option(r)
    add_scheduler_option(r)
    add_figure_options(r)
    add_report_flag(r)
    r.set_defaults(handler=_cmd_robustness)


def _cmd_robustness(args: argparse.Namespace) -> int:
    from slungload.errors import SlungloadError
    from slungload.sim.scenario import load_scenario
    from slungload.studies.arena import arena_names
    from slungload.studies.robustness import (
        GRIDS,
        RobustnessGrid,
        controller_scenario,
        load_tuned,
        run_robustness,
        write_robustness,
    )

    names = arena_names(args.controllers)
    scenario = load_scenario(args.scenario, settings=args.settings)
    scenarios, sources = None, None
    if args.tuned is not None:
        if args.scenario != "paper":
            raise SlungloadError(
                f"give either a scenario ({args.scenario!r}) or --tuned DIR, not both: "
                "the tuned scenarios are in DIR"
            )
        tuned = load_tuned(args.tuned, names)
        scenarios = tuned_with_settings({c: s for c, (s, _) in tuned.items()}, args.settings)
        sources = {c: str(path) for c, (_, path) in tuned.items()}
    check_study_out(args)
    d = GRIDS[args.grid]
    grid = RobustnessGrid(
        masses=args.masses or d.masses,
        cables=args.cables or d.cables,
        winds=args.winds or d.winds,
        gusts=args.gusts or d.gusts,
    )
    for c in names:  # refused before the first line of progress
        controller_scenario((scenarios or {}).get(c, scenario), c)
    n, k = len(grid.conditions()), len(names)
    say(f"robustness: {n} conditions x {k} controller{'s' * (k > 1)} = {n * k} runs ...")
    settings = study_settings(args, scenario, *(scenarios or {}).values())
    with journal_for(args, "robustness", settings, n * k) as journal:
        study = run_robustness(
            scenario,
            grid,
            work=study_work(args, journal),
            duration=args.duration,
            controller_knows_load=args.controller_knows_load,
            margin=args.margin,
            controllers=names,
            limits=args.integral_limits,
            scenarios=scenarios,
            sources=sources,
        )
        with figures_as_asked(args), report_inside(getattr(args, "report", True)):
            write_robustness(study, args.out, overwrite=True)
    print(study.headline())
    print()
    print(study.stats_markdown())
    print()
    print(study.ranking_markdown())
    if study.shares:
        print()
        print(study.table())
    failed = sum(r["status"] != "completed" for r in study.rows)
    if failed:
        say(f"warning: {failed} of {len(study.rows)} runs did not complete")
    print(f"\ntables written to {args.out}/")
    return 0

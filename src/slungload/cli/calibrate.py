"""``slungload calibrate SCENARIO``: search the paper's open choices for its table.

See docs/calibration.md.
"""

from __future__ import annotations

import argparse

from slungload.cli.common import (
    add_set_option,
    add_study_options,
    nonneg_int,
    positive_float,
    positive_int,
    say,
    scenario_help,
    study_work,
)
from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.cli.resume import add_resume_option, check_study_out, journal_for, study_settings

CONTROLLER_CHOICES = ("pid", "fuzzy-pid", "both")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``calibrate`` command to ``sub``."""
    p = sub.add_parser(
        "calibrate",
        help="search gains, initial state and metric definitions for the paper's table",
        description="Search, within documented bounds, the base gains (and for fuzzy PID "
        "the quantisation factors and output scales), the initial state and the metric "
        "definitions that bring our figures closest to the paper's (RMS of the log-ratios), "
        "separately for PID and fuzzy PID with the same optimiser and budget. Writes the "
        "calibrated scenarios, calibration.md (paper / calibrated / residual per figure, the "
        "paper's ordering at the calibrated choices), calibration.csv, calibration.json "
        "(with the convergence history) and calibration.png.",
    )
    p.add_argument("scenario", nargs="?", default="paper", help=scenario_help("paper"))
    p.add_argument("--controller", choices=CONTROLLER_CHOICES, default="both",
                   help="which controller to calibrate (default: both)")  # fmt: skip
    p.add_argument("--budget", type=positive_int, default=1000,
                   help="simulations per controller, exactly (default: 1000)")  # fmt: skip
    p.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default: 0)")
    p.add_argument("--population", type=positive_int, default=None,
                   help="population, divides the budget (default: near sqrt(budget))")  # fmt: skip
    p.add_argument("--bounds", metavar="FILE", default=None,
                   help="TOML file of search bounds (default: docs/calibration.md)")  # fmt: skip
    p.add_argument("--swing-peak-max", metavar="DEG", type=positive_float, default=None,
                   help="bound on the largest |alpha| or |beta| over the flight, deg: a "
                   "run above it is infeasible and penalised (default: no bound)")  # fmt: skip
    p.add_argument("--swing-reading", choices=("rms", "peak", "either"), default=None,
                   help="read the paper's swing errors as the RMS over the run, the peak, "
                   "or whichever fits (default: the bounds file's, else either)")  # fmt: skip
    p.add_argument("--fuzzy-inference", choices=("exact", "table"), default=None,
                   help="fuzzy inference of every run (default: the scenario's; "
                   "table is about 6x faster)")  # fmt: skip
    p.add_argument("--scheduler", metavar="URL", default=None,
                   help="evaluate each generation on a Dask cluster (tcp://HOST:PORT)")  # fmt: skip
    add_set_option(p)
    add_study_options(p, "results/calibrate")
    add_resume_option(p)
    add_figure_options(p)
    p.set_defaults(handler=_cmd_calibrate)


def _cmd_calibrate(args: argparse.Namespace) -> int:
    import math

    from slungload.sim.scenario import load_scenario
    from slungload.studies.calibration import (
        CalibrationBounds,
        load_bounds,
        run_calibration,
        write_calibration,
    )
    from slungload.studies.tuning import de_schedule

    overrides: dict = {}
    if args.fuzzy_inference is not None:
        overrides["simulation"] = {"fuzzy_inference": args.fuzzy_inference}
    if args.duration is not None:
        overrides["duration"] = args.duration
    scenario = load_scenario(args.scenario, overrides=overrides or None, settings=args.settings)
    bounds = load_bounds(args.bounds) if args.bounds is not None else CalibrationBounds()
    peak_max = None if args.swing_peak_max is None else math.radians(args.swing_peak_max)
    bounds = bounds.but(swing_reading=args.swing_reading, swing_peak_max=peak_max)
    check_study_out(args)
    pop, gens = de_schedule(args.budget, args.population)
    kinds = ("pid", "fuzzy-pid") if args.controller == "both" else (args.controller,)
    say(
        f"calibrate: {args.budget} simulations per controller = population {pop} x "
        f"{gens + 1}, seed {args.seed}"
    )
    settings = study_settings(args, scenario)
    if args.bounds is not None:  # the bounds file's content, not only its name
        settings["bounds"] = repr(bounds)
    with journal_for(args, "calibrate", settings, args.budget * len(kinds)) as journal:
        cal = run_calibration(
            scenario,
            kinds,
            args.budget,
            args.seed,
            work=study_work(args, journal),
            bounds=bounds,
            population=args.population,
        )
        with figures_as_asked(args):
            write_calibration(cal, args.out, overwrite=True)
    print(cal.summary_markdown())
    print()
    print(cal.table_markdown())
    order = cal.ordering_markdown()
    if order:
        print("\nThe paper's ordering (fuzzy PID lower on every figure):\n")
        print(order)
    print(f"\ncalibrated scenarios and tables written to {args.out}/")
    return 0

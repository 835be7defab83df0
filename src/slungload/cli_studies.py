"""``slungload tune``, ``slungload robustness`` and the ``compare --tuned/--sensitivity`` extras.

``register(sub)`` adds the two commands; ``add_compare_arguments(parser)`` and
``handle_compare_extras(args)`` extend ``slungload compare`` (wired in by ``cli.py``).
See ``docs/studies.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from slungload._cli_common import (
    check_out,
    nonneg_int,
    positive_float,
    positive_int,
    report_comparison,
    say,
)
from slungload.errors import SlungloadError

CONTROLLER_CHOICES = ("pid", "fuzzy-pid", "both")


def _float_list(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers (e.g. 0.1,0.2), got {text!r}"
        ) from None


def _add_common(p: argparse.ArgumentParser, default_out: str | None) -> None:
    if default_out is not None:
        p.add_argument("--out", default=default_out, help=f"output folder (default: {default_out})")
        p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="worker processes (default: the number of CPUs); results do not depend on it",
    )
    p.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        help="simulated time of each run, s (default: the scenario's; shorter is faster)",
    )


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``tune`` and ``robustness`` commands to ``sub``."""
    p = sub.add_parser(
        "tune",
        help="tune PID and fuzzy PID with the same optimiser, budget and cost",
        description="Tune the PID gains, and separately the fuzzy PID's K0, ke, kec and "
        "output scales, by seeded differential evolution with the same budget of "
        "simulations and the same cost (ITAE of the position error plus weighted swing "
        "ITAE). Writes tuned_pid.toml, tuned_fuzzy_pid.toml and tuning.json.",
    )
    p.add_argument(
        "scenario", nargs="?", default="paper", help='scenario TOML file or "paper" (default)'
    )
    p.add_argument("--controller", choices=CONTROLLER_CHOICES, default="both",
                   help="which controller to tune (default: both)")  # fmt: skip
    p.add_argument("--budget", type=positive_int, default=200,
                   help="simulations per controller, exactly (default: 200)")  # fmt: skip
    p.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default: 0)")
    p.add_argument("--population", type=positive_int, default=None,
                   help="population, divides the budget (default: near sqrt(budget))")  # fmt: skip
    p.add_argument("--swing-weight", type=float, default=1.0,
                   help="weight of the swing ITAE in the cost, m/rad (default: 1)")  # fmt: skip
    p.add_argument("--span", type=float, default=4.0,
                   help="each gain multiplier lies in [1/span, span] (default: 4)")  # fmt: skip
    p.add_argument("--scheduler", metavar="URL", default=None,
                   help="evaluate each generation on a Dask cluster (tcp://HOST:PORT)")  # fmt: skip
    _add_common(p, "results/tune")
    p.set_defaults(handler=_cmd_tune)

    r = sub.add_parser(
        "robustness",
        help="both controllers, unchanged, over load mass, cable length and wind",
        description="Fly PID and fuzzy PID with the scenario's gains over load masses, cable "
        "lengths, constant wind forces on the UAV (along +x) and gusts; write a table of the "
        "metrics and the share of conditions where fuzzy PID wins.",
    )
    r.add_argument(
        "scenario", nargs="?", default="paper", help='scenario TOML file or "paper" (default)'
    )
    r.add_argument("--masses", type=_float_list, default=None,
                   help="load masses, kg (default: 0.05,0.1,0.2,0.35,0.5)")  # fmt: skip
    r.add_argument("--cables", type=_float_list, default=None,
                   help="cable lengths, m (default: 0.2,0.3,0.5,0.75,1.0)")  # fmt: skip
    r.add_argument("--winds", type=_float_list, default=None,
                   help="constant wind force on the UAV along +x, N (default: 0,1,2)")  # fmt: skip
    r.add_argument("--gusts", type=_float_list, default=None,
                   help="gust force std on the UAV per axis, N (default: 0)")  # fmt: skip
    r.add_argument("--margin", type=float, default=0.0,
                   help="relative margin a win needs (default: 0, strictly lower)")  # fmt: skip
    r.add_argument("--controller-knows-load", action="store_true",
                   help="let the controller's nominal model take each load mass")  # fmt: skip
    _add_common(r, "results/robustness")
    r.set_defaults(handler=_cmd_robustness)


def _cmd_tune(args: argparse.Namespace) -> int:
    from slungload.sim.scenario import load_scenario
    from slungload.studies.tuning import de_schedule, tune, write_tuning

    scenario = load_scenario(args.scenario)
    check_out(args.out, args.overwrite)
    pop, gens = de_schedule(args.budget, args.population)
    kinds = ("pid", "fuzzy-pid") if args.controller == "both" else (args.controller,)
    results = {}
    for kind in kinds:
        say(f"tuning {kind}: {args.budget} simulations = population {pop} x {gens + 1} ...")
        results[kind] = tune(
            scenario,
            kind,
            args.budget,
            args.seed,
            args.workers,
            duration=args.duration,
            swing_weight=args.swing_weight,
            span=args.span,
            population=args.population,
            progress=say,
            scheduler=args.scheduler,
        )
    write_tuning(results, args.out, overwrite=args.overwrite)
    for kind, res in results.items():
        print(
            f"{kind}: cost {res.start_cost:.6g} -> {res.cost:.6g} "
            f"({res.n_simulations} simulations of {res.duration:g} s)"
        )
        for name, mult in res.multipliers.items():
            print(f"  {name:10s} x {mult:.4g}")
    print(
        f"tuned scenarios written to {args.out}/ "
        f"(compare them: slungload compare --tuned {args.out})"
    )
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    from slungload.sim.scenario import load_scenario
    from slungload.studies.robustness import RobustnessGrid, run_robustness, write_robustness

    scenario = load_scenario(args.scenario)
    check_out(args.out, args.overwrite)
    d = RobustnessGrid()
    grid = RobustnessGrid(
        masses=args.masses or d.masses,
        cables=args.cables or d.cables,
        winds=args.winds or d.winds,
        gusts=args.gusts or d.gusts,
    )
    n = len(grid.conditions())
    say(f"robustness: {n} conditions x 2 controllers = {2 * n} runs ...")
    study = run_robustness(
        scenario,
        grid,
        workers=args.workers,
        duration=args.duration,
        controller_knows_load=args.controller_knows_load,
        margin=args.margin,
        progress=say,
    )
    write_robustness(study, args.out, overwrite=args.overwrite)
    print(study.table())
    failed = sum(r["status"] != "completed" for r in study.rows)
    if failed:
        say(f"warning: {failed} of {len(study.rows)} runs did not complete")
    print(f"\ntables written to {args.out}/")
    return 0


def add_compare_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--tuned DIR``, ``--sensitivity``, ``--workers`` and ``--duration`` to ``compare``."""
    g = parser.add_mutually_exclusive_group()
    g.add_argument(
        "--tuned",
        metavar="DIR",
        help="compare tuned against tuned: DIR/tuned_pid.toml and DIR/tuned_fuzzy_pid.toml "
        "(written by slungload tune)",
    )
    g.add_argument(
        "--sensitivity",
        action="store_true",
        help="repeat the comparison over a grid of fuzzy-tuner settings and report, per "
        "metric, the share where fuzzy PID beats PID (with a heat map)",
    )
    parser.add_argument(
        "--margin",
        type=float,
        default=0.0,
        help="with --sensitivity: a win needs a figure lower by more than this fraction "
        "(default: 0, strictly lower)",
    )
    _add_common(parser, None)


def handle_compare_extras(args: argparse.Namespace) -> int | None:
    """Run ``compare --tuned`` or ``compare --sensitivity``; None when neither was given."""
    if getattr(args, "tuned", None):
        return _compare_tuned(args)
    if getattr(args, "sensitivity", False):
        return _compare_sensitivity(args)
    given = [f"--{k}" for k in ("workers", "duration", "margin") if getattr(args, k, None)]
    if given:
        raise SlungloadError(f"{' and '.join(given)} only apply with --tuned or --sensitivity")
    return None


def _compare_tuned(args: argparse.Namespace) -> int:
    from slungload.compare import compare_scenarios, write_comparison
    from slungload.sim.scenario import load_scenario
    from slungload.studies.common import revalidated
    from slungload.studies.tuning import tuned_filename

    if args.scenario != "paper":
        raise SlungloadError(
            f"give either a scenario ({args.scenario!r}) or --tuned DIR, not both: "
            "the tuned scenarios are in DIR"
        )
    folder = Path(args.tuned)
    if not folder.is_dir():
        raise SlungloadError(f"{folder}: no such folder (write one with slungload tune --out)")
    scenarios = {}
    for kind in ("pid", "fuzzy-pid"):
        path = folder / tuned_filename(kind)
        if not path.exists():
            raise SlungloadError(
                f"{path}: missing; --tuned needs both tuned_pid.toml and tuned_fuzzy_pid.toml "
                "(slungload tune --controller both)"
            )
        s = load_scenario(path, controller=kind)
        if args.duration is not None:
            s = revalidated(s, {"duration": args.duration}, "compare --duration")
        scenarios[kind] = s
    check_out(args.out, args.overwrite)
    comparison = compare_scenarios(scenarios, ablation=not args.no_ablation, progress=say)
    write_comparison(comparison, args.out, overwrite=args.overwrite)
    return report_comparison(
        comparison, args.out, header="tuned against tuned (same optimiser, budget and cost)"
    )


def _compare_sensitivity(args: argparse.Namespace) -> int:
    from slungload.sim.scenario import load_scenario
    from slungload.studies.sensitivity import SensitivityGrid, run_sensitivity, write_sensitivity

    scenario = load_scenario(args.scenario)
    check_out(args.out, args.overwrite)
    grid = SensitivityGrid()
    n = len(grid.points())
    say(f"sensitivity: {n} fuzzy PID settings against {len(grid.base_gain)} PID runs ...")
    study = run_sensitivity(
        scenario,
        grid,
        workers=args.workers,
        duration=args.duration,
        margin=args.margin,
        progress=say,
    )
    write_sensitivity(study, args.out, overwrite=args.overwrite, scenario=scenario)
    print("share of the grid where fuzzy PID beats PID, per metric")
    print(study.table())
    print(f"\ntables and heat map written to {args.out}/")
    return 0

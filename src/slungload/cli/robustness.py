"""``slungload robustness SCENARIO``: both controllers over load, cable and wind."""

from __future__ import annotations

import argparse

from slungload.cli.common import add_scheduler_option, add_study_options, check_out, say
from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.cli.report import add_report_flag, maybe_write_report


def _float_list(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers (e.g. 0.1,0.2), got {text!r}"
        ) from None


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``robustness`` command to ``sub``."""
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
    r.add_argument("--integral-limits", choices=("sized", "scenario"), default="sized",
                   help="position integral limits: sized for the grid's loads and winds "
                   "(default) or the scenario's as they are")  # fmt: skip
    add_study_options(r, "results/robustness")
    add_scheduler_option(r)
    add_figure_options(r)
    add_report_flag(r)
    r.set_defaults(handler=_cmd_robustness)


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
        limits=args.integral_limits,
        scheduler=args.scheduler,
    )
    with figures_as_asked(args):
        write_robustness(study, args.out, overwrite=args.overwrite)
    print(study.headline())
    print()
    print(study.table())
    failed = sum(r["status"] != "completed" for r in study.rows)
    if failed:
        say(f"warning: {failed} of {len(study.rows)} runs did not complete")
    print(f"\ntables written to {args.out}/")
    maybe_write_report(args.out, getattr(args, "report", True))
    return 0

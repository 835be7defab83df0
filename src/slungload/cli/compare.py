"""``slungload compare``: PID against fuzzy PID, and its ``--tuned``/``--sensitivity`` forms.

``add_compare_arguments(parser)`` and ``handle_compare_extras(args)`` hold the two
study forms (see ``docs/studies.md``); ``register(sub)`` adds the command.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path
from typing import Any

from slungload.cli.animate import add_animate_flag, check_animate, maybe_animate
from slungload.cli.arena import add_arena_arguments, handle_arena
from slungload.cli.common import (
    add_save_options,
    add_scheduler_option,
    add_set_option,
    add_study_options,
    check_out,
    duration_override,
    report_comparison,
    save_options,
    say,
    scenario_help,
    study_work,
    tuned_with_settings,
)
from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.cli.report import add_report_flag, report_inside
from slungload.cli.resume import add_resume_option, check_study_out, journal_for, study_settings
from slungload.errors import SlungloadError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``compare`` command to ``sub``."""
    p = sub.add_parser(
        "compare",
        help="the paper's experiment: PID against fuzzy PID, figures and table",
        description="Fly a scenario (default: the paper's experiment) with PID and with fuzzy "
        "PID on every channel, and again without the swing loop (the ablation), and write "
        "the figures, the comparison table, metrics and time series. --tuned DIR compares "
        "the scenarios slungload tune wrote; --sensitivity repeats the comparison over a "
        "grid of fuzzy-tuner settings. See docs/studies.md.",
    )
    p.add_argument("scenario", nargs="?", default="paper", help=scenario_help("paper"))
    add_set_option(p, "the scenario (with --tuned: of every tuned scenario)")
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.add_argument(
        "--no-ablation", action="store_true", help="skip the runs without the swing loop"
    )
    add_compare_arguments(p)
    add_save_options(p)
    add_arena_arguments(p)
    add_figure_options(p)
    add_report_flag(p)
    add_animate_flag(p)
    p.set_defaults(handler=_cmd_compare)


def _cmd_compare(args: argparse.Namespace) -> int:
    from slungload.sim.scenario import load_scenario
    from slungload.studies.compare import run_comparison, write_comparison

    rc = handle_compare_extras(args) if getattr(args, "tuned", None) else handle_arena(args)
    if rc is None:
        rc = handle_compare_extras(args)
    if rc is not None:
        return rc
    scenario = load_scenario(args.scenario, overrides=duration_override(args),
                             settings=args.settings)  # fmt: skip
    check_out(args.out, args.overwrite)
    save_options(args, scenario)  # a bad --rate is refused before the runs
    check_animate(args)
    save = save_options(args)
    # the figures of the main runs are drawn while the ablation runs fly (another thread)
    with tempfile.TemporaryDirectory() as drawn, figures_as_asked(args):
        comparison = run_comparison(
            scenario, not args.no_ablation, say, Path(drawn), save["rate_hz"]
        )
        with report_inside(getattr(args, "report", True)):
            write_comparison(comparison, args.out, overwrite=args.overwrite,
                             figures=Path(drawn), **save)  # fmt: skip
    rc = report_comparison(comparison, args.out)
    maybe_animate(args, args.out)
    return rc


def add_compare_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--tuned DIR``, ``--sensitivity``, ``--workers`` and ``--duration`` to ``compare``."""
    g = parser.add_mutually_exclusive_group()
    g.add_argument(
        "--tuned",
        metavar="DIR",
        help="compare tuned against tuned: every DIR/tuned_NAME.toml written by slungload "
        "tune (or those --controllers names), in one arena table; a DIR with only "
        "tuned_pid.toml and tuned_fuzzy_pid.toml gives the paper's comparison as before",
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
    parser.add_argument(
        "--reference",
        metavar="VALUES",
        default=None,
        help="with --tuned DIR of tune --objectives: the hypervolumes against this point, "
        "one value per objective in its unit (e.g. 21.5,0.13)",
    )
    add_study_options(parser, None, workers_with="--tuned or --sensitivity")
    add_scheduler_option(parser, "--tuned or --sensitivity")
    add_resume_option(parser)


def handle_compare_extras(args: argparse.Namespace) -> int | None:
    """Run ``compare --tuned`` or ``compare --sensitivity``; None when neither was given."""
    if getattr(args, "resume", False) and not getattr(args, "sensitivity", False):
        raise SlungloadError("--resume only applies with --sensitivity (the study that keeps runs)")
    if getattr(args, "reference", None) is not None and not getattr(args, "tuned", None):
        raise SlungloadError("--reference only applies with --tuned DIR of tune --objectives")
    if getattr(args, "tuned", None):
        return _compare_tuned(args)
    if getattr(args, "sensitivity", False):
        return _compare_sensitivity(args)
    given = [f"--{k}" for k in ("workers", "margin", "scheduler") if getattr(args, k, None)]
    if given:
        raise SlungloadError(f"{' and '.join(given)} only apply with --tuned or --sensitivity")
    return None


def tuned_scenarios(folder: Path, names: tuple[str, ...] | None = None) -> dict[str, Any]:
    """``{arena name: scenario}`` of the tuned files in ``folder`` (``names``: those only).

    Each ``tuned_*.toml`` is a full scenario; its name is what it flies
    (:func:`slungload.studies.arena.arena_name`), and must match its file name.
    """
    from slungload.sim.scenario import load_scenario
    from slungload.studies.arena import arena_name
    from slungload.studies.tuning import tuned_filename

    if names is not None:
        paths = [folder / tuned_filename(n) for n in names]
        missing = [p for p in paths if not p.exists()]
        if missing:
            have = ", ".join(sorted(p.name for p in folder.glob("tuned_*.toml"))) or "none"
            raise SlungloadError(
                f"{missing[0]}: missing; --tuned with --controllers needs a tuned file per "
                f"name (slungload tune --controller NAMES); found: {have}"
            )
    else:
        paths = sorted(folder.glob("tuned_*.toml"))
        if not paths:
            raise SlungloadError(
                f"{folder}: no tuned files (tuned_pid.toml, tuned_lqr.toml, ...: "
                f"write them with slungload tune --out {folder})"
            )
    from slungload.results_folder import inside

    out: dict[str, Any] = {}
    for path in paths:
        s = load_scenario(inside(folder, path.name))  # a symlink out of the folder: refused
        name = arena_name(s)
        if tuned_filename(name) != path.name:
            raise SlungloadError(
                f"{path}: flies {name!r} (controller.kind, shaper.kind), but its name says "
                f"otherwise; expected {tuned_filename(name)}"
            )
        out[name] = s
    if names is None:  # the arena's order: its controllers, then the shaped ones
        from slungload.studies.arena import ARENA_CONTROLLERS

        def order(name: str) -> tuple[bool, int, str]:
            shaper, _, base = name.rpartition("+")
            return bool(shaper), ARENA_CONTROLLERS.index(base), shaper

        out = {k: out[k] for k in sorted(out, key=order)}
    return out


def _compare_tuned(args: argparse.Namespace) -> int:
    from slungload.studies.compare import compare_scenarios, write_comparison

    if args.scenario != "paper":
        raise SlungloadError(
            f"give either a scenario ({args.scenario!r}) or --tuned DIR, not both: "
            "the tuned scenarios are in DIR"
        )
    folder = Path(args.tuned)
    if not folder.is_dir():
        raise SlungloadError(f"{folder}: no such folder (write one with slungload tune --out)")
    from slungload.cli.fronts import show_fronts

    if show_fronts(folder, getattr(args, "reference", None)):  # tune --objectives: no flight
        return 0
    if getattr(args, "reference", None) is not None:
        raise SlungloadError(
            f"{folder}: holds no fronts (fronts.json of tune --objectives); --reference "
            "only applies to one"
        )
    names = None
    if getattr(args, "controllers", None):
        from slungload.studies.arena import arena_names

        names = arena_names(args.controllers)
    found = tuned_scenarios(folder, names)
    found = tuned_with_settings(found, getattr(args, "settings", []), duration_override(args))
    if names is not None or set(found) != {"pid", "fuzzy-pid"}:
        return _tuned_arena(args, found)
    # the paper's comparison of the two tuned cascades, as before the arena had tuned files
    scenarios = {k: found[k] for k in ("pid", "fuzzy-pid")}
    check_out(args.out, args.overwrite)
    check_animate(args)
    comparison = compare_scenarios(scenarios, ablation=not args.no_ablation, progress=say)
    with figures_as_asked(args), report_inside(getattr(args, "report", True)):
        write_comparison(comparison, args.out, overwrite=args.overwrite, **save_options(args))
    maybe_animate(args, args.out)
    return report_comparison(
        comparison, args.out, header="tuned against tuned (same optimiser, budget and cost)"
    )


def _tuned_arena(args: argparse.Namespace, scenarios: dict[str, Any]) -> int:
    """The arena's table of the tuned scenarios (each flown by its own controller)."""
    from slungload.studies.arena import fly_arena, write_arena

    check_out(args.out, args.overwrite)
    arena = fly_arena(scenarios, progress=say)
    with figures_as_asked(args), report_inside(getattr(args, "report", True)):
        write_arena(arena, args.out, overwrite=args.overwrite)
    print("tuned against tuned (same optimiser, budget and cost)")
    print(arena.table())
    say(f"wrote {args.out}")
    failed = [k for k, r in arena.results.items() if r.status.value != "completed"]
    return 1 if failed else 0


def _compare_sensitivity(args: argparse.Namespace) -> int:
    from slungload.sim.scenario import load_scenario
    from slungload.studies.sensitivity import SensitivityGrid, run_sensitivity, write_sensitivity

    scenario = load_scenario(args.scenario, settings=getattr(args, "settings", []))
    check_study_out(args)
    grid = SensitivityGrid()
    n = len(grid.points())
    say(f"sensitivity: {n} fuzzy PID settings against {len(grid.base_gain)} PID runs ...")
    settings = study_settings(args, scenario)
    with journal_for(args, "sensitivity", settings, n + len(grid.base_gain)) as journal:
        study = run_sensitivity(
            scenario,
            grid,
            work=study_work(args, journal),
            duration=args.duration,
            margin=args.margin,
        )
        with figures_as_asked(args), report_inside(getattr(args, "report", True)):
            write_sensitivity(study, args.out, overwrite=True, scenario=scenario)
    print("share of the grid where fuzzy PID beats PID, per metric")
    print(study.table())
    print(f"\ntables and heat map written to {args.out}/")
    return 0

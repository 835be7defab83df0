"""``slungload sweep SPEC.toml``: batch Monte Carlo into one Parquet file (see docs/sweeps.md)."""

from __future__ import annotations

import argparse
from pathlib import Path

from slungload.cli.common import add_set_option, positive_int, say, study_work
from slungload.cli.figure_options import add_figure_options, figures_as_asked
from slungload.cli.plot import DEFAULT_METRIC, sweep_figure


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` command to ``sub``."""
    p = sub.add_parser(
        "sweep",
        help="a grid or random sample of runs, one Parquet row of metrics per run",
        description="Run every run of a sweep spec (a grid or a random sample over scenario "
        "fields) in parallel and write one row per run (parameters, status, metrics) to a "
        "Parquet file, as runs finish. Ctrl-C stops and keeps the finished runs. Results do "
        "not depend on --workers, --chunk-size or --scheduler.",
    )
    p.add_argument("spec", help="sweep spec TOML file (see docs/sweeps.md)")
    p.add_argument(
        "--out", default=None, help="Parquet file to write (default: results/<spec name>.parquet)"
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="local worker processes (default: the number of CPUs; 1 runs in this process)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="URL",
        help="run on a Dask cluster, e.g. tcp://10.0.0.5:8786 (needs slungload[cluster])",
    )
    p.add_argument(
        "--chunk-size", type=positive_int, default=None, help="runs per task (default: automatic)"
    )
    p.add_argument("--overwrite", action="store_true", help="replace an existing output file")
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the runs of an existing (interrupted) output file and run only the rest",
    )
    add_set_option(p, "the base scenario of every run (after the spec's [overrides])")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--dry-run", action="store_true", help="check the spec, print the run count and stop"
    )
    p.add_argument("--plot", nargs="?", const=DEFAULT_METRIC, default=None, metavar="METRIC",
                   help="also draw METRIC (default: swing.beta.peak) against the swept "
                   "parameters into OUT_METRIC.png (as slungload plot sweep)")  # fmt: skip
    add_figure_options(p)
    p.set_defaults(handler=_cmd_sweep)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from slungload.studies.sweep import SweepInterrupted, SweepPlan, load_spec, run_sweep

    spec = load_spec(args.spec)
    if args.settings:
        from slungload.sim.scenario import deep_merge, settings_overrides

        change = settings_overrides(args.settings)
        spec = spec.model_copy(update={"overrides": deep_merge(spec.overrides, change)})
    out = Path(args.out) if args.out else Path("results") / f"{Path(args.spec).stem}.parquet"
    plan = SweepPlan.from_spec(spec)  # every field checked before anything is printed or run
    if args.plot:
        from slungload.metrics import metric_unit

        metric_unit(args.plot)  # an unknown metric fails now, not after the sweep
    if args.dry_run:
        fields = ", ".join(p.field for p in spec.parameter) or "(none)"
        print(f"{plan.n_runs} runs ({spec.mode}) over {fields}; first run: {plan.values(0)[0]}")
        return 0
    where = f"on {args.scheduler}" if args.scheduler else "locally"
    if not args.quiet:
        say(f"sweep {args.spec}: {spec.n_runs} runs {where} -> {out}")
    try:
        summary = run_sweep(
            spec,
            out,
            work=study_work(args, progress=None),
            overwrite=args.overwrite,
            bar=not args.quiet,
            chunk_size=args.chunk_size,
            resume=args.resume,
        )
    except SweepInterrupted as exc:
        s = exc.summary
        say(f"slungload sweep: interrupted; {s.written} of {s.runs} runs kept in {s.out}")
        return 130
    ok = summary.written - summary.failed
    if summary.kept:
        print(f"kept {summary.kept} runs from the earlier file")
    ran = summary.written - summary.kept
    print(
        f"{ran} runs in {summary.wall_time:.1f} s ({summary.runs_per_second:.2f} runs/s); "
        f"in the file: {ok} completed, {summary.failed} failed or stopped early"
    )
    if summary.traces_dir is not None:
        print(f"traces written to {summary.traces_dir}/")
    print(f"results written to {summary.out}")
    if args.plot:
        from slungload.plots.flight import save_figure

        name = f"{Path(summary.out).stem}_{args.plot.replace('.', '_')}.png"
        with figures_as_asked(args):
            fig = sweep_figure(summary.out, args.plot)
            print(f"figure written to {save_figure(fig, Path(summary.out).with_name(name))}")
    return 0

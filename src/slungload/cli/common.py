"""Pieces shared by the command-line modules: argparse types, stderr messages, reports."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def scenario_help(default: str | None = None) -> str:
    """The help of a scenario argument: a file or a built-in name (listed where defined)."""
    from slungload.data import BUILTIN_SCENARIOS

    names = ", ".join(BUILTIN_SCENARIOS)
    return f"a scenario TOML file, or a built-in one: {names}" + (
        f" (default: {default})" if default else ""
    )


def say(msg: str) -> None:
    """Progress and warnings go to stderr, so stdout holds only the results."""
    print(msg, file=sys.stderr, flush=True)


def check_out(out: str, overwrite: bool) -> None:
    """Fail before a long run if ``out`` could not be written at its end (OutputError)."""
    from slungload._io import check_output_folder

    check_output_folder(out, overwrite)


def cable_line(result: Any) -> str:
    """The cable line of a run's summary: slack intervals, slack time, hardest snap ("" if none)."""
    from slungload.plots.events import event_summary, summary_line

    t = result.t
    t0, t1 = (float(t[0]), float(t[-1])) if t.size else (0.0, None)
    return summary_line(event_summary(result.events, t0, t1))


def show_tracebacks(args: argparse.Namespace, results: Any) -> None:
    """With ``--debug``: each run's controller traceback (``controller_error``) on stderr.

    ``results`` is one Result or a mapping of label to Result.
    """
    runs = results.items() if hasattr(results, "items") else [("", results)]
    raised = [(label, r.metadata.get("controller_traceback", "")) for label, r in runs]
    raised = [(label, text) for label, text in raised if text]
    if raised and not getattr(args, "debug", False):
        say("(rerun with --debug to see the controller's traceback)")
        return
    for label, text in raised:
        say(f"{label + ': ' if label else ''}the controller raised:\n{text.rstrip()}")


def report_comparison(comparison: Any, out: str, header: str | None = None) -> int:
    """Print a comparison's tables and warnings; exit status 0 if every run completed."""
    if header:
        print(header)
    note = comparison.paper_note() if hasattr(comparison, "paper_note") else ""
    if note:
        print(f"({note})")
    print(comparison.table())
    if comparison.ablation:
        print()
        print(comparison.ablation_table())
    for k, r in comparison.results.items():
        if cable_line(r):
            print(f"{k}: {cable_line(r)}")
        if not r.ok:
            say(f"warning: {k} run ended early: {r.reason}")
    print(f"\nfigures, metrics and time series written to {out}/")
    return 0 if all(r.ok for r in comparison.results.values()) else 1


def _setting(text: str) -> str:
    """Argparse type of ``--set``: ``TABLE.KEY=VALUE`` (its value is checked on load)."""
    from slungload.errors import ConfigError
    from slungload.sim.scenario import parse_setting

    try:
        parse_setting(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix(f"--set {text!r}: ")) from None
    return text


def add_set_option(p: argparse.ArgumentParser, what: str = "the scenario") -> None:
    """Add ``--set TABLE.KEY=VALUE`` (repeatable) to a command that reads a scenario."""
    p.add_argument("--set", dest="settings", action="append", default=[],
                   metavar="TABLE.KEY=VALUE", type=_setting,
                   help=f"change one key of {what}, typed and checked as in the file, "
                   "e.g. --set plant.load_mass=0.5 (repeatable; the saved scenario holds "
                   "it; docs/scenario.md)")  # fmt: skip


def _whole_at_least(text: str, low: int) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if v < low:
        raise argparse.ArgumentTypeError(f"must be >= {low}, got {v}")
    return v


def positive_int(text: str) -> int:
    """Argparse type: a whole number >= 1."""
    return _whole_at_least(text, 1)


def nonneg_int(text: str) -> int:
    """Argparse type: a whole number >= 0."""
    return _whole_at_least(text, 0)


def positive_float(text: str) -> float:
    """Argparse type: a finite number > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (v > 0 and v != float("inf")):
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {text!r}")
    return v


def duration_override(args: argparse.Namespace) -> dict[str, Any] | None:
    """``{"duration": --duration}``, or None when it was not given."""
    duration = getattr(args, "duration", None)
    return {"duration": duration} if duration is not None else None


def tuned_with_settings(
    scenarios: dict[str, Any], settings: list[str], overrides: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Tuned ``scenarios`` with ``overrides`` and the ``--set`` ``settings``, each checked again."""
    if not settings and not overrides:
        return scenarios
    from slungload.sim.scenario import deep_merge, settings_overrides
    from slungload.studies.common import revalidated

    change = deep_merge(overrides or {}, settings_overrides(settings))
    if "base" in change:
        from slungload.errors import ConfigError

        raise ConfigError("--set base: 'base' cannot be set (a tuned scenario builds on nothing)")
    words = " ".join(f"--set {t}" for t in settings) or "--duration"
    return {k: revalidated(s, change, f"{k} with {words}") for k, s in scenarios.items()}


def add_study_options(
    p: argparse.ArgumentParser, default_out: str | None, workers_with: str | None = None
) -> None:
    """Add ``--workers`` and ``--duration`` (and ``--out``/``--overwrite`` if ``default_out``).

    ``workers_with`` names the options ``--workers`` needs (said in its help).
    """
    if default_out is not None:
        p.add_argument("--out", default=default_out, help=f"output folder (default: {default_out})")
        p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="worker processes (default: the number of CPUs); results do not depend on it"
        + (f"; only with {workers_with}" if workers_with else ""),
    )
    p.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        help="simulated time of each run, s (default: the scenario's; shorter is faster)",
    )


def study_work(args: argparse.Namespace, journal: Any = None, progress: Any = say) -> Any:
    """The :class:`~slungload.studies.work.Work` of a study command, built once.

    From the options every study shares (``--workers``, ``--scheduler`` where the
    command has it), with progress lines on stderr and the command's ``journal``.
    """
    from slungload.studies.work import Work

    return Work(
        workers=getattr(args, "workers", None),
        scheduler=getattr(args, "scheduler", None),
        progress=progress,
        journal=journal,
    )


def add_save_options(p: argparse.ArgumentParser) -> None:
    """Add ``--rate HZ``, ``--full-rate``, ``--no-timeseries`` and ``--csv-rate HZ``."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--rate", type=positive_float, default=100.0, metavar="HZ",
                   help="save the time series at this rate, Hz (default: 100; metrics always "
                   "use every sample)")  # fmt: skip
    g.add_argument("--full-rate", action="store_true",
                   help="save every sample (float64, bit for bit, 10x larger)")  # fmt: skip
    g.add_argument("--no-timeseries", action="store_true",
                   help="save no time series (scenario, metrics, metadata, figures)")  # fmt: skip
    p.add_argument("--csv-rate", type=positive_float, default=10.0, metavar="HZ",
                   help="rate of the CSV copy of the time series, Hz (default: 10)")  # fmt: skip


def save_options(args: argparse.Namespace, scenario: Any = None) -> dict[str, Any]:
    """The keyword arguments of ``Result.save`` / ``write_comparison`` from ``add_save_options``.

    With ``scenario``, the rates are checked against its record rate first (before a run).
    """
    if scenario is not None:
        from slungload.experiment import decimation

        decimation(scenario, None if getattr(args, "full_rate", False) else args.rate)
        decimation(scenario, args.csv_rate)
    return {
        "rate_hz": None if getattr(args, "full_rate", False) else getattr(args, "rate", 100.0),
        "timeseries": not getattr(args, "no_timeseries", False),
        "csv_rate_hz": getattr(args, "csv_rate", 10.0),
    }


def add_scheduler_option(p: argparse.ArgumentParser, only_with: str | None = None) -> None:
    """Add ``--scheduler URL``: run the study's simulations on a Dask cluster.

    ``only_with`` names the options it needs (said in its help).
    """
    p.add_argument("--scheduler", metavar="URL", default=None,
                   help="run the simulations on a Dask cluster (tcp://HOST:PORT); "
                   "--workers is then ignored"
                   + (f"; only with {only_with}" if only_with else ""))  # fmt: skip


def kind_names() -> str:
    """The registry's controller kinds, comma-separated, for help texts."""
    from slungload.control.registry import KINDS

    return ", ".join(KINDS)

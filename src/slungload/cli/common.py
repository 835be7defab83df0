"""Pieces shared by the command-line modules: argparse types, stderr messages, reports."""

from __future__ import annotations

import argparse
import sys
from typing import Any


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


def add_study_options(p: argparse.ArgumentParser, default_out: str | None) -> None:
    """Add ``--workers`` and ``--duration`` (and ``--out``/``--overwrite`` if ``default_out``)."""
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


def add_scheduler_option(p: argparse.ArgumentParser) -> None:
    """Add ``--scheduler URL``: run the study's simulations on a Dask cluster."""
    p.add_argument("--scheduler", metavar="URL", default=None,
                   help="run the simulations on a Dask cluster (tcp://HOST:PORT); "
                   "--workers is then ignored")  # fmt: skip


def kind_names() -> str:
    """The registry's controller kinds, comma-separated, for help texts."""
    from slungload.control.registry import KINDS

    return ", ".join(KINDS)

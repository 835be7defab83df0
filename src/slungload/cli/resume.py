"""``--resume`` of the long studies: their journal, opened from the command line's options.

``tune``, ``calibrate``, ``robustness``, ``transfer`` and ``compare --sensitivity``
keep every finished evaluation in ``OUT/journal.jsonl`` as they go
(:mod:`slungload.studies.journal`); Ctrl-C leaves that folder marked interrupted,
and the same command with ``--resume`` finishes it to the same files as an
uninterrupted run.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

NOT_SETTINGS = frozenset({
    "out", "overwrite", "resume", "workers", "scheduler", "handler", "command_parser",
    "debug", "quiet", "report", "show", "animate",
})  # fmt: skip
"""Options that do not change a study's results (where it runs, where it writes, what it shows)."""


def add_resume_option(p: argparse.ArgumentParser) -> None:
    """Add ``--resume``: finish an interrupted study in ``--out`` from its journal."""
    p.add_argument("--resume", action="store_true",
                   help="finish the interrupted study in --out: keep its finished runs "
                   "(OUT/journal.jsonl) and run only the rest; the files are those of an "
                   "uninterrupted run (same options needed)")  # fmt: skip


def study_settings(args: argparse.Namespace, *scenarios: Any) -> dict[str, Any]:
    """What decides a study's results: its options and the SHA-256 of its scenarios' text.

    A resume with other settings is refused, naming the ones that differ.
    """
    from slungload.sim.scenario import scenario_to_toml

    settings = {
        k: v if isinstance(v, str | int | float | bool | type(None)) else str(v)
        for k, v in sorted(vars(args).items())
        if k not in NOT_SETTINGS
    }
    texts = [scenario_to_toml(s) for s in scenarios if s is not None]
    settings["scenarios (sha256)"] = hashlib.sha256(json.dumps(texts).encode()).hexdigest()
    return settings


@contextmanager
def journal_for(
    args: argparse.Namespace, study: str, settings: dict[str, Any], total: int = 0
) -> Iterator[Any]:
    """The study's journal in ``args.out`` (``--overwrite``, ``--resume`` as given)."""
    from slungload.studies.journal import study_journal

    with study_journal(args.out, study, settings, overwrite=args.overwrite,
                       resume=getattr(args, "resume", False)) as journal:  # fmt: skip
        journal.total = total
        yield journal


def check_study_out(args: argparse.Namespace) -> None:
    """Fail before a long study if ``--out`` cannot take it (see ``check_study_folder``)."""
    from slungload.studies.journal import check_study_folder

    check_study_folder(args.out, args.overwrite, getattr(args, "resume", False))

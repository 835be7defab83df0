"""Studies that survive Ctrl-C: a journal of finished evaluations in the output folder.

Every long study (``tune``, ``calibrate``, ``robustness``, ``transfer``,
``compare --sensitivity``) evaluates numbered items: the runs of a grid, or the
points an optimiser proposes, in the order it proposes them. A :class:`Journal`
keeps each finished evaluation as one line of ``FOLDER/journal.jsonl`` the moment
it finishes, so that Ctrl-C (or a killed process) loses only the evaluations
still running:

* the first line is the header: ``{"journal": "slungload", "study": NAME,
  "settings": {...}}``, the settings that decide the results (the scenario's text,
  budget, seed, grid ...), so that a resume of other settings is refused;
* every other line is one record ``{"part": P, "i": I, "v": VALUE}``: item ``I`` of
  part ``P`` (a controller's optimisation, the runs of a grid) with its JSON value
  (a summary row; an optimiser's ``{"x": [...], "f": cost}``). Each line is written
  with one ``write`` on a file opened for appending and flushed to disk, so a
  record is either whole or absent; a torn last line (power cut) is ignored.

A study uses the value *as read back from JSON* whether it computed it now or read
it from the journal (:meth:`Journal.record` returns it so), hence a resumed study
and an uninterrupted one see the same numbers, bit for bit (JSON writes floats in
full, ``repr``, precision). Parts are evaluated with :func:`run_indexed`, which
yields the journaled items first and runs only the others.

An optimiser resumes by replay (:func:`slungload.studies.tuning.evolve`): the same
seeded optimiser is run again from the start; each point it proposes whose index is
in the journal is checked against the journaled point (equal, bit for bit, or the
resume is refused) and gets the journaled cost instead of a simulation, so it
proposes the same next points as the interrupted run did.

The folder's life: :func:`study_journal` opens it (a new folder holding only the
journal, or an interrupted one to resume); at the end the study writes its files
with :func:`slungload._io.atomic_folder` over it (``overwrite=True``), which
replaces the journal by the complete results. On Ctrl-C it writes ``state.json``
(``{"state": "interrupted", ...}``) beside the journal and raises
:class:`StudyInterrupted`, which the command line reports with exit status 130.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from slungload.errors import ConfigError, OutputError

__all__ = [
    "JOURNAL_FILE",
    "STATE_FILE",
    "Journal",
    "StudyInterrupted",
    "check_study_folder",
    "normalised",
    "run_indexed",
    "study_journal",
]

JOURNAL_FILE = "journal.jsonl"
"""The journal's name inside the output folder."""

STATE_FILE = "state.json"
"""Written beside the journal when the study stops early: ``{"state": "interrupted", ...}``."""


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a study; what was kept and how to resume are in the message.

    Attributes
    ----------
    study : str
        The study (``"tune"``, ``"sweep"`` ...).
    kept, total : int
        Finished evaluations kept, and how many the whole study has (0: unknown).
    where : Path
        The file or folder holding them.
    """

    def __init__(self, study: str, kept: int, total: int, where: Path, unit: str = "evaluations"):
        of = f" of {total}" if total else ""
        super().__init__(
            f"interrupted; {kept}{of} {unit} kept in {where}; run the same command with "
            "--resume to finish it (the same results as an uninterrupted run)"
        )
        self.study, self.kept, self.total, self.where = study, kept, total, Path(where)


def _plain(obj: Any) -> Any:
    """JSON for what ``json`` does not know: numpy scalars and arrays, tuples."""
    tolist = getattr(obj, "tolist", None)
    if tolist is not None:
        return tolist()
    raise TypeError(f"not JSON: {type(obj).__name__}")


def _dumps(obj: Any) -> str:
    return json.dumps(obj, default=_plain, allow_nan=True, separators=(",", ":"))


def normalised(value: Any) -> Any:
    """``value`` as the journal gives it back: through JSON (floats exact, tuples as lists)."""
    return json.loads(_dumps(value))


def _settings_diff(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    return sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))


class Journal:
    """The finished evaluations of one study, appended to ``folder/journal.jsonl``.

    Open one with :func:`study_journal` (or the constructor on a folder that
    :func:`check_study_folder` accepted).

    Parameters
    ----------
    folder : Path
        The study's output folder (created if missing).
    study : str
        The study's name, recorded in the header.
    settings : mapping
        What decides the results (JSON-ready); a resume must give the same.
    resume : bool
        Keep the records of an existing journal in ``folder`` (with the same study
        and settings) instead of starting a new one.
    """

    def __init__(
        self, folder: str | Path, study: str, settings: Mapping[str, Any], resume: bool = False
    ) -> None:
        self.folder = Path(folder)
        self.path = self.folder / JOURNAL_FILE
        self.study = study
        self.settings = normalised(dict(settings))
        self.total = 0
        self._records: dict[str, dict[int, Any]] = {}
        self.kept = 0
        """Records read from the journal when it was opened (a resume)."""
        if resume and self.path.exists():
            self._read()
            self.kept = self.count
        else:
            try:
                self.folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise OutputError(
                    f"{self.folder}: cannot create output folder: {exc.strerror or exc}"
                ) from None
            header = {"journal": "slungload", "study": study, "settings": self.settings}
            self._write_new(_dumps(header) + "\n")
        with contextlib.suppress(FileNotFoundError):
            (self.folder / STATE_FILE).unlink()  # running again: no longer interrupted
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def _write_new(self, header: str) -> None:
        from slungload._io import write_text_atomic

        write_text_atomic(self.path, header)

    def _read(self) -> None:
        text = self.path.read_bytes().decode("utf-8", errors="replace")
        lines = text.split("\n")
        if lines and lines[-1] != "":  # a torn last line: that evaluation was not finished
            lines = lines[:-1]
            with open(self.path, "r+b") as fh:  # drop it, so the next record starts a line
                fh.truncate(len("\n".join(lines).encode()) + (1 if lines else 0))
        try:
            header = json.loads(lines[0])
        except (IndexError, ValueError):
            raise ConfigError(f"{self.path}: not a slungload journal; cannot resume") from None
        if not isinstance(header, dict) or header.get("journal") != "slungload":
            raise ConfigError(f"{self.path}: not a slungload journal; cannot resume")
        if header.get("study") != self.study:
            raise ConfigError(
                f"{self.path}: the journal of a {header.get('study')} study, not {self.study}; "
                "cannot resume"
            )
        old = header.get("settings") or {}
        if old != self.settings:
            diff = _settings_diff(old, self.settings)
            raise ConfigError(
                f"{self.path}: written with other settings (differs in: {', '.join(diff)}); "
                "cannot resume (run with the same settings, or pass overwrite=True to start "
                "again)"
            )
        for n, line in enumerate(lines[1:], start=2):
            if not line:
                continue
            try:
                rec = json.loads(line)
                self._records.setdefault(str(rec["part"]), {})[int(rec["i"])] = rec["v"]
            except (ValueError, KeyError, TypeError):
                raise ConfigError(
                    f"{self.path}:{n}: not a journal record; cannot resume (pass "
                    "overwrite=True to start again)"
                ) from None

    @property
    def count(self) -> int:
        """Records held (kept and new)."""
        return sum(len(r) for r in self._records.values())

    def done(self, part: str) -> dict[int, Any]:
        """``{index: value}`` of the finished items of ``part`` (a copy)."""
        return dict(self._records.get(part, {}))

    def record(self, part: str, index: int, value: Any) -> Any:
        """Append item ``index`` of ``part`` with ``value``; return it as read back (JSON).

        A value already journaled for that item is kept (a task run twice, e.g. a
        lost Dask worker's, gives the same value) and returned.
        """
        held = self._records.setdefault(part, {})
        if index in held:
            return held[index]
        value = normalised(value)
        line = _dumps({"part": part, "i": int(index), "v": value}) + "\n"
        data = line.encode("utf-8")
        try:
            written = os.write(self._fd, data)  # one write on an O_APPEND file: whole or absent
            if written != len(data):  # pragma: no cover - a full disk
                raise OSError(28, "short write (disk full?)")
            os.fsync(self._fd)
        except OSError as exc:
            raise OutputError(f"{self.path}: cannot write: {exc.strerror or exc}") from None
        held[index] = value
        return value

    def close(self) -> None:
        """Close the journal file (its records stay)."""
        if self._fd >= 0:
            with contextlib.suppress(OSError):
                os.close(self._fd)
            self._fd = -1

    def mark_interrupted(self) -> None:
        """Write ``state.json``: this folder holds an interrupted study, not its results."""
        from slungload._io import write_text_atomic

        state = {
            "state": "interrupted",
            "study": self.study,
            "evaluations kept": self.count,
            "evaluations in all": self.total or None,
            "journal": JOURNAL_FILE,
            "resume": "run the same command with --resume",
        }
        with contextlib.suppress(OutputError):
            write_text_atomic(self.folder / STATE_FILE, json.dumps(state, indent=2) + "\n")


def check_study_folder(folder: str | Path, overwrite: bool = False, resume: bool = False) -> None:
    """Fail before a long study if ``folder`` cannot take it (OutputError, ConfigError).

    A folder holding an interrupted study (its journal) needs ``resume`` (continue
    it) or ``overwrite`` (start again); a folder of finished results needs
    ``overwrite``; ``resume`` with no folder starts a new study.
    """
    from slungload._io import check_output_folder

    folder = Path(folder)
    if resume and overwrite:
        raise ConfigError("give either resume (keep the finished work) or overwrite, not both")
    interrupted = (folder / JOURNAL_FILE).is_file()
    if folder.is_dir() and not interrupted and resume:
        raise ConfigError(
            f"{folder}: holds finished results, no interrupted study to resume; pass "
            "overwrite=True to run it again"
        )
    if interrupted and not (resume or overwrite):
        raise OutputError(
            f"{folder}: holds an interrupted study ({JOURNAL_FILE}); pass resume=True to "
            "finish it or overwrite=True to start again"
        )
    check_output_folder(folder, overwrite=True if interrupted else overwrite)


@contextlib.contextmanager
def study_journal(
    folder: str | Path,
    study: str,
    settings: Mapping[str, Any],
    *,
    overwrite: bool = False,
    resume: bool = False,
) -> Iterator[Journal]:
    """Open the journal of a study in its output folder; on Ctrl-C keep it and say so.

    Use it around the study *and* the writing of its results (with
    ``overwrite=True``: the folder is the study's own)::

        with study_journal(out, "tune", settings, resume=resume) as journal:
            results = tune(..., work=Work(journal=journal))
            write_tuning(results, out, overwrite=True)

    Raises
    ------
    StudyInterrupted
        Ctrl-C: ``folder`` holds the journal of every finished evaluation and
        ``state.json`` marks it interrupted.
    """
    folder = Path(folder)
    check_study_folder(folder, overwrite, resume)
    if overwrite and folder.exists() and not resume:
        shutil.rmtree(folder)  # --overwrite: this study replaces the folder from its start
    journal = Journal(folder, study, settings, resume=resume)
    try:
        yield journal
    except BaseException as exc:
        journal.close()
        if journal.count == 0:  # nothing finished: nothing to keep, no folder left behind
            shutil.rmtree(folder, ignore_errors=True)
        else:
            journal.mark_interrupted()
        if isinstance(exc, KeyboardInterrupt) and not isinstance(exc, StudyInterrupted):
            raise StudyInterrupted(study, journal.count, journal.total, journal.path) from None
        raise
    finally:
        journal.close()


def _indexed(i: int, fn: Callable[[Any], Any], item: Any) -> tuple[int, Any]:
    return i, fn(item)


def run_indexed(
    fn: Callable[[Any], Any],
    items: Sequence[Any],
    *,
    journal: Journal | None = None,
    part: str = "",
    start: int = 0,
    workers: int = 1,
    scheduler: str | None = None,
    pool: Any = None,
) -> Iterator[tuple[int, Any]]:
    """``(i, fn(items[i - start]))`` for every item: the journaled ones first, then as they finish.

    Parameters
    ----------
    fn : callable
        ``fn(item) -> value``, JSON-ready (numbers, text, lists, dicts); top-level
        and picklable unless run in this process.
    items : sequence
        The inputs; item ``k`` has index ``start + k`` in the journal's ``part``.
    journal : Journal, optional
        Where finished values are kept (and read from when resuming); None keeps
        nothing (the values are still given back through JSON, as a journal would).
    part, start :
        The journal's part and the index of the first item.
    workers, scheduler, pool :
        Where the evaluations run (:func:`slungload.cluster.iter_unordered`).

    Yields
    ------
    (int, object)
        The index and the value as read back from JSON (:func:`normalised`).
    """
    from slungload.cluster import iter_unordered

    done = journal.done(part) if journal is not None else {}
    todo = []
    for k, item in enumerate(items):
        i = start + k
        if i in done:
            yield i, done[i]
        else:
            todo.append((i, fn, item))
    if not todo:
        return
    results = iter_unordered(
        _indexed,
        todo,
        workers=max(1, min(workers, len(todo))),
        scheduler=scheduler,
        pool=pool,
    )
    with contextlib.closing(results):  # type: ignore[type-var]
        for i, value in results:
            if journal is not None:
                yield i, journal.record(part, i, value)
            else:
                yield i, normalised(value)

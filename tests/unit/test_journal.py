"""The study journal: records kept whole, read back exactly, refused when they are not ours."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slungload.errors import ConfigError, OutputError
from slungload.studies.journal import (
    JOURNAL_FILE,
    STATE_FILE,
    Journal,
    StudyInterrupted,
    check_study_folder,
    run_indexed,
    study_journal,
)


def _square(x: float) -> float:
    return x * x


class Counting:
    """``fn`` that counts its calls (in this process)."""

    def __init__(self) -> None:
        self.calls: list[float] = []

    def __call__(self, x: float) -> float:
        self.calls.append(x)
        return x * x


def test_values_come_back_exactly_as_json_writes_them(tmp_path):
    j = Journal(tmp_path / "s", "t", {"seed": 1})
    third, big = 1.0 / 3.0, math.inf
    row = {"a": np.float64(third), "b": (1, 2), "c": math.nan, "d": big, "e": np.arange(2)}
    back = j.record("p", 0, row)
    assert back["a"] == third and type(back["a"]) is float
    assert back["b"] == [1, 2] and math.isnan(back["c"]) and back["d"] == math.inf
    assert back["e"] == [0, 1]
    j.close()
    again = Journal(tmp_path / "s", "t", {"seed": 1}, resume=True)
    kept = again.done("p")[0]
    assert kept["a"] == third and kept["b"] == [1, 2] and math.isnan(kept["c"])
    assert again.kept == 1


def test_a_second_record_of_an_item_keeps_the_first(tmp_path):
    j = Journal(tmp_path / "s", "t", {})
    assert j.record("p", 3, 1.5) == 1.5
    assert j.record("p", 3, 2.5) == 1.5  # a task run twice (a lost worker's) changes nothing
    assert len((tmp_path / "s" / JOURNAL_FILE).read_text().splitlines()) == 2


def test_a_torn_last_line_is_dropped_and_the_next_record_starts_a_line(tmp_path):
    j = Journal(tmp_path / "s", "t", {})
    j.record("p", 0, 1.0)
    j.close()
    path = tmp_path / "s" / JOURNAL_FILE
    with path.open("a") as fh:
        fh.write('{"part": "p", "i": 1, "v": 2.')  # the power went off mid-write
    again = Journal(tmp_path / "s", "t", {}, resume=True)
    assert again.done("p") == {0: 1.0}
    again.record("p", 1, 4.0)
    again.close()
    assert Journal(tmp_path / "s", "t", {}, resume=True).done("p") == {0: 1.0, 1: 4.0}


def test_other_settings_another_study_or_a_damaged_line_are_refused(tmp_path):
    Journal(tmp_path / "s", "tune", {"seed": 0, "budget": 10}).close()
    with pytest.raises(ConfigError, match=r"differs in: budget, seed"):
        Journal(tmp_path / "s", "tune", {"seed": 1, "budget": 20}, resume=True)
    with pytest.raises(ConfigError, match="journal of a tune study, not robustness"):
        Journal(tmp_path / "s", "robustness", {"seed": 0, "budget": 10}, resume=True)
    with (tmp_path / "s" / JOURNAL_FILE).open("a") as fh:
        fh.write("not json\n")
    with pytest.raises(ConfigError, match=r"journal.jsonl:2: not a journal record"):
        Journal(tmp_path / "s", "tune", {"seed": 0, "budget": 10}, resume=True)
    (tmp_path / "s" / JOURNAL_FILE).write_text("[1, 2]\n")
    with pytest.raises(ConfigError, match="not a slungload journal"):
        Journal(tmp_path / "s", "tune", {}, resume=True)


def test_the_folder_checks_before_a_study(tmp_path):
    done = tmp_path / "done"
    done.mkdir()
    with pytest.raises(OutputError, match="exists"):
        check_study_folder(done)
    with pytest.raises(ConfigError, match="holds finished results, no interrupted study"):
        check_study_folder(done, resume=True)
    with pytest.raises(ConfigError, match="either resume"):
        check_study_folder(done, overwrite=True, resume=True)
    Journal(tmp_path / "half", "t", {}).close()
    with pytest.raises(OutputError, match=r"holds an interrupted study.*resume=True"):
        check_study_folder(tmp_path / "half")
    check_study_folder(tmp_path / "half", resume=True)
    check_study_folder(tmp_path / "new", resume=True)  # nothing to resume: a new study


def test_run_indexed_runs_only_what_the_journal_lacks(tmp_path):
    j = Journal(tmp_path / "s", "t", {})
    j.record("p", 11, 99.0)  # item 1 (index 11): kept from an interrupted run
    fn = Counting()
    out = dict(run_indexed(fn, [1.0, 2.0, 3.0], journal=j, part="p", start=10))
    assert out == {10: 1.0, 11: 99.0, 12: 9.0} and fn.calls == [1.0, 3.0]
    assert j.done("p") == out


def test_run_indexed_on_worker_processes_gives_the_serial_values(tmp_path):
    items = [0.5 * k for k in range(7)]
    serial = dict(run_indexed(_square, items))
    j = Journal(tmp_path / "s", "t", {})
    parallel = dict(run_indexed(_square, items, journal=j, part="p", workers=2))
    assert parallel == serial == {k: x * x for k, x in enumerate(items)}


def test_ctrl_c_keeps_the_records_and_marks_the_folder(tmp_path):
    out = tmp_path / "s"
    with pytest.raises(StudyInterrupted, match=r"2 of 5 evaluations kept in .*--resume") as exc:
        with study_journal(out, "t", {"seed": 0}) as j:
            j.total = 5
            j.record("p", 0, 1.0)
            j.record("p", 1, 2.0)
            raise KeyboardInterrupt
    assert exc.value.kept == 2 and exc.value.total == 5
    state = json.loads((out / STATE_FILE).read_text())
    assert state["state"] == "interrupted" and state["evaluations kept"] == 2
    with study_journal(out, "t", {"seed": 0}, resume=True) as j:
        assert j.done("p") == {0: 1.0, 1: 2.0}
        assert not (out / STATE_FILE).exists()  # running again: no longer interrupted


def test_ctrl_c_before_anything_finished_leaves_no_folder(tmp_path):
    with pytest.raises(StudyInterrupted, match="0 evaluations kept"):
        with study_journal(tmp_path / "s", "t", {}):
            raise KeyboardInterrupt
    assert not (tmp_path / "s").exists()

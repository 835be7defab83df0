"""Work: the one bundle of how a study's runs are done, checked when made."""

from __future__ import annotations

import pytest

from slungload.errors import ConfigError
from slungload.experiment import simulate
from slungload.studies.work import Work


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_workers_must_be_a_whole_number_of_at_least_one(workers):
    with pytest.raises(ConfigError, match=f"workers must be a whole number >= 1, got {workers!r}"):
        Work(workers=workers)


def test_defaults_and_copies():
    assert Work().run() is simulate
    assert Work(runner=len).run() is len
    assert Work(workers=3).n_workers == 3
    lines = []
    work = Work(progress=lines.append)
    work.say("one")
    Work().say("nobody hears this")
    assert lines == ["one"]
    copy = work.but(workers=2)
    assert copy.workers == 2 and copy.progress == work.progress and work.workers is None

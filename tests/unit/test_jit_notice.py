"""The numba cache: stale folders pruned, ``slungload cache``, and the compile notice."""

import os
import sys
import time

import numba

from slungload import _jit, _notices
from slungload.cli import main

OLD = 2 * _jit.PRUNE_AFTER_S


def _folder(root, key, age=0.0, size=10):
    path = root / f"numba-{key:016x}"
    (path / "sub").mkdir(parents=True)
    (path / "sub" / "f.nbc").write_bytes(b"x" * size)
    then = time.time() - age
    for p in (path / "sub" / "f.nbc", path / "sub", path):
        os.utime(p, (then, then))
    return path


def test_prune_removes_only_stale_folders_of_other_versions(tmp_path):
    keep = _folder(tmp_path, 1, age=OLD)
    stale = _folder(tmp_path, 2, age=OLD)
    recent = _folder(tmp_path, 3, age=60.0)  # another installation, in use a minute ago
    other = tmp_path / "numba-notahash"
    other.mkdir()
    os.utime(other, (time.time() - OLD,) * 2)
    removed = _jit.prune(keep=keep, root=tmp_path)
    assert removed == [stale]
    assert keep.is_dir() and recent.is_dir() and other.is_dir() and not stale.exists()
    assert not list(tmp_path.glob(".trash-*"))


def test_a_new_source_version_prunes_on_first_use(tmp_path, monkeypatch):
    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)
    stale = _folder(tmp_path, 2, age=OLD)
    new = tmp_path / f"numba-{5:016x}"
    _jit._use(new)
    assert not stale.exists()
    assert numba.config.CACHE_DIR == str(new)
    # an existing folder is marked as used instead, so it survives other versions' pruning
    old = _folder(tmp_path, 7, age=OLD)
    _jit._use(old)
    assert old.is_dir() and _jit.prune(keep=new, root=tmp_path) == []


def test_cache_info_and_clear_on_the_command_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SLUNGLOAD_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    _folder(tmp_path, 2, size=2_000_000)
    current = _jit.current_folder()
    (current / "sub").mkdir(parents=True)
    (current / "sub" / "f.nbc").write_bytes(b"y" * 1_000_000)
    (tmp_path / "table-abc.npz").write_bytes(b"z" * 500_000)
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    assert f"cache: {tmp_path}" in out
    assert f"{current.name}  1.0 MB  (this source version)" in out
    assert f"numba-{2:016x}  2.0 MB" in out
    assert "1 fuzzy table(s)  0.5 MB" in out and "total 3.5 MB in 2 compiled folder(s)" in out
    assert main(["cache", "clear"]) == 0
    out = capsys.readouterr().out
    assert "3 item(s), 3.5 MB freed" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == []


MODULE = """
from numba import njit

@njit(cache=True)
def plus_one(x):
    return x + 1
"""


def test_the_notice_says_compiling_once_and_not_on_a_cache_load(tmp_path, monkeypatch):
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "notice_mod.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    lines = []
    monkeypatch.setattr(_notices, "compile_notice", lines.append)
    monkeypatch.setattr(_jit._NOTICE, "said", False)
    import notice_mod

    monkeypatch.setattr(_jit, "SLOW_COMPILE_S", 0.0)  # report every compile's end
    assert notice_mod.plus_one(1) == 2 and notice_mod.plus_one(2) == 3
    assert len(lines) == 2
    assert lines[0].startswith("compiling the simulation's kernels (once per version")
    assert str(tmp_path / "cache") in lines[0]
    assert lines[1].startswith("  compiled notice_mod.plus_one (")
    # a second function compiles without a second announcement
    (tmp_path / "notice_two.py").write_text(MODULE)
    import notice_two

    assert notice_two.plus_one(1) == 2
    assert len(lines) == 3 and lines[2].startswith("  compiled notice_two.plus_one (")

    # a new process would load it: a fresh dispatcher of the same source hits the cache
    monkeypatch.delitem(sys.modules, "notice_mod")
    monkeypatch.setattr(_jit._NOTICE, "said", False)
    lines.clear()
    import notice_mod as again

    assert again.plus_one(1) == 2
    assert sum(again.plus_one.stats.cache_hits.values()) == 1  # numba's own count
    assert lines == []


def test_library_calls_say_nothing_unless_asked(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "quiet_mod.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(_notices, "compile_notice", None)
    monkeypatch.setattr(_jit._NOTICE, "said", False)
    import quiet_mod

    assert quiet_mod.plus_one(1) == 2
    assert capsys.readouterr() == ("", "")
    assert not _jit._NOTICE.said


def test_the_command_line_asks_for_the_notice_while_it_runs(monkeypatch, tmp_path):
    import slungload.cli.cache as cache_command
    from slungload.cli.common import say

    monkeypatch.setenv("SLUNGLOAD_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(_notices, "compile_notice", None)
    seen = []
    monkeypatch.setattr(
        cache_command, "_cmd_info", lambda args: seen.append(_notices.compile_notice) or 0
    )
    assert main(["cache", "info"]) == 0
    assert seen == [say]
    assert _notices.compile_notice is None  # restored for the library calls that follow

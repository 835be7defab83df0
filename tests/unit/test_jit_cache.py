"""The numba cache folder follows the package's source, so an edit never runs stale code."""

import os

from slungload._jit import source_key


def test_source_key_changes_with_any_module(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.py").write_text("y = 2\n")
    first = source_key(tmp_path)
    assert source_key(tmp_path) == first  # deterministic
    (tmp_path / "sub" / "b.py").write_text("y = 3\n")  # same size, new content
    st = (tmp_path / "sub" / "b.py").stat()
    os.utime(tmp_path / "sub" / "b.py", ns=(st.st_atime_ns, st.st_mtime_ns + 1))
    second = source_key(tmp_path)
    assert second != first
    (tmp_path / "c.py").write_text("")
    assert source_key(tmp_path) not in (first, second)

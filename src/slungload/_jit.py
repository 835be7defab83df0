"""numba's ``njit``, with its on-disk cache kept per version of this package's source.

numba checks a cached function against its own source file only, not against the
files of the functions it calls or inlines: after an edit of ``model/dynamics.py``
the cached loop of ``sim/loop.py`` would still run the old plant. So the cache lives
in a folder named by a hash of every module's size and modification time, and any
edit starts a fresh one (``$SLUNGLOAD_CACHE_DIR/numba-<hash>``, by default under
``~/.cache/slungload``). A ``NUMBA_CACHE_DIR`` set by the user is left alone.

The folders of other source versions are removed (:func:`prune`) when a new version
first compiles, once they have gone unused for :data:`PRUNE_AFTER_S` (a process of
another installation may still be loading from one); ``slungload cache clear``
removes them all. A compile (a cache miss, not a load) is announced once per process
through :data:`slungload._notices.compile_notice`, which the command line sets.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import time
from pathlib import Path
from typing import Any

import numba
from numba.core import event

from slungload import _notices

__all__ = [
    "COUNTED_OPTIONS", "KERNEL_OPTIONS", "PRUNE_AFTER_S", "cache_dir", "cache_folders",
    "cache_tables", "clear", "current_folder", "folder_size", "kernel", "njit", "prune",
    "source_key",
]  # fmt: skip

njit = numba.njit

KERNEL_OPTIONS: Any = {"cache": True, "nogil": True, "_nrt": False}
"""numba's options for the loop and the controllers' steps: cached, without the GIL, and
without numba's reference counting.

numba counts a reference for every array taken out of a tuple and releases it after;
for a bundle of a controller or the plant, those counts cost some twenty times the
arithmetic of a PID step (``benchmarks/bench_closed_loop.py``). A kernel allocates
nothing, and every array it is given outlives its call, so there is nothing to count:
without the runtime, numba refuses at compile time a kernel that would allocate."""


COUNTED_OPTIONS: Any = {"cache": True, "_nrt": True}
"""numba's options for a function that allocates and that a kernel may call: with the runtime,
said explicitly. A function numba compiles for a caller without the runtime inherits the
caller's choice unless it makes its own, and an allocation needs the runtime."""


def kernel(function: Any) -> Any:
    """``njit`` with :data:`KERNEL_OPTIONS`: a step of the loop, compiled without counts."""
    return numba.njit(**KERNEL_OPTIONS)(function)


PRUNE_AFTER_S = 3600.0
"""A folder of another source version is removed once unused for this long, s."""
_FOLDER = re.compile(r"numba-[0-9a-f]{16}")
_USED = "last-used"  # touched on each import that uses the folder: its age is the folder's


def cache_dir() -> Path:
    """Slungload's cache: ``$SLUNGLOAD_CACHE_DIR`` or ``~/.cache/slungload``."""
    env = os.environ.get("SLUNGLOAD_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "slungload"


def source_key(root: Path | None = None) -> str:
    """A hash of the path, size and modification time of every module under ``root``.

    ``root`` defaults to this package's folder.
    """
    root = Path(__file__).parent if root is None else root
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        h.update(f"{path.relative_to(root)}:{st.st_size}:{st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:16]


def current_folder() -> Path:
    """The numba cache folder of this source version (absent until the first compile)."""
    return cache_dir() / f"numba-{source_key()}"


def cache_folders(root: Path | None = None) -> list[Path]:
    """The ``numba-<hash>`` folders under ``root`` (default :func:`cache_dir`), sorted."""
    root = cache_dir() if root is None else root
    if not root.is_dir():
        return []
    return sorted(p for p in root.iterdir() if p.is_dir() and _FOLDER.fullmatch(p.name))


def folder_size(path: Path) -> int:
    """Bytes of the files under ``path`` (files that vanish meanwhile count 0)."""
    total = 0
    for f in path.rglob("*"):
        try:
            total += f.stat().st_size if f.is_file() else 0
        except OSError:
            pass
    return total


def _last_used(path: Path) -> float:
    """When ``path`` was last used, s since the epoch: its marker's time, or its last compile.

    A compile adds files to the folder of its source file (numba's layout), so the
    newest of the folder, its sub-folders and the marker bounds the last use from below.
    """
    times = []
    try:
        for p in (path, path / _USED, *path.iterdir()):
            try:
                times.append(p.stat().st_mtime)
            except OSError:
                continue
    except OSError:
        return time.time()  # unreadable: treat as in use
    return max(times, default=time.time())


def _remove(path: Path) -> bool:
    """Rename ``path`` aside (atomic: no process sees half a folder), then delete it."""
    trash = path.with_name(f".trash-{path.name}-{os.getpid()}")
    try:
        path.rename(trash)
    except OSError:  # gone already (another process pruned it), or refused
        return False
    shutil.rmtree(trash, ignore_errors=True)
    return True


def prune(
    keep: Path | None = None, older_than: float = PRUNE_AFTER_S, root: Path | None = None
) -> list[Path]:
    """Remove the cache folders other than ``keep`` unused for ``older_than`` s; return them.

    Parameters
    ----------
    keep : Path, optional
        The folder to keep (default: this source version's, :func:`current_folder`).
    older_than : float
        A folder used less than this long ago stays, s.
    root : Path, optional
        Where the folders are (default :func:`cache_dir`).
    """
    keep = current_folder() if keep is None else keep
    now = time.time()
    removed = []
    for path in cache_folders(root):
        if path != keep and now - _last_used(path) >= older_than and _remove(path):
            removed.append(path)
    return removed


def cache_tables(root: Path | None = None) -> list[Path]:
    """The fuzzy tables cached under ``root`` (``table-<key>.npz``, slungload.fuzzy.table)."""
    root = cache_dir() if root is None else root
    return sorted(p for p in root.glob("table-*.npz") if p.is_file()) if root.is_dir() else []


def clear(root: Path | None = None) -> list[tuple[Path, int]]:
    """Remove every cache folder (this version's too) and table; return each with its bytes."""
    removed = []
    for path in cache_folders(root):
        size = folder_size(path)
        if _remove(path):
            removed.append((path, size))
    for path in cache_tables(root):
        size = path.stat().st_size
        try:
            path.unlink()
        except OSError:
            continue
        removed.append((path, size))
    return removed


def _use(folder: Path) -> None:
    """Point numba at ``folder``; a new source version prunes the stale folders first."""
    setattr(numba.config, "CACHE_DIR", str(folder))  # noqa: B010
    try:
        if folder.is_dir():
            (folder / _USED).touch()
        else:
            prune(keep=folder, root=folder.parent)
    except OSError:  # a read-only cache is numba's to report, not ours
        pass


SLOW_COMPILE_S = 2.0
"""A compile (with what it calls) at least this long is reported when it ends, s."""


class _CompileNotice(event.Listener):
    """Says once per process that numba compiles, then each compile that took long."""

    def __init__(self) -> None:
        self.said = False
        self.depth = 0
        self.start = 0.0

    def on_start(self, ev: Any) -> None:
        self.depth += 1
        say = _notices.compile_notice
        if say is None or self.depth > 1:
            return
        self.start = time.perf_counter()
        if not self.said:
            self.said = True
            where = numba.config.CACHE_DIR  # type: ignore[attr-defined]
            say(
                "compiling the simulation's kernels (once per version of slungload's "
                f"source, then cached in {where}); this can take minutes ..."
            )

    def on_end(self, ev: Any) -> None:
        self.depth -= 1
        say = _notices.compile_notice
        if say is None or self.depth > 0 or not self.start:
            return
        took, self.start = time.perf_counter() - self.start, 0.0
        if took >= SLOW_COMPILE_S:
            fn = ev.data["dispatcher"].py_func
            say(f"  compiled {fn.__module__}.{fn.__qualname__} ({took:.0f} s)")


_NOTICE = _CompileNotice()
event.register("numba:compile", _NOTICE)

if not os.environ.get("NUMBA_CACHE_DIR"):
    _use(current_folder())

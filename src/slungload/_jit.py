"""numba's ``njit``, with its on-disk cache kept per version of this package's source.

numba checks a cached function against its own source file only, not against the
files of the functions it calls or inlines: after an edit of ``model/dynamics.py``
the cached loop of ``sim/loop.py`` would still run the old plant. So the cache lives
in a folder named by a hash of every module's size and modification time, and any
edit starts a fresh one (``$SLUNGLOAD_CACHE_DIR/numba-<hash>``, by default under
``~/.cache/slungload``). A ``NUMBA_CACHE_DIR`` set by the user is left alone.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

__all__ = ["cache_dir", "njit", "source_key"]

njit = numba.njit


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


if not os.environ.get("NUMBA_CACHE_DIR"):
    setattr(numba.config, "CACHE_DIR", str(cache_dir() / f"numba-{source_key()}"))  # noqa: B010

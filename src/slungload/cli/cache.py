"""``slungload cache info`` and ``slungload cache clear``: numba's compiled code on disk."""

from __future__ import annotations

import argparse
import os


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``cache`` command to ``sub``."""
    p = sub.add_parser(
        "cache",
        help="where the compiled code is cached, its size; clear it",
        description="The compiled simulation kernels (numba) are cached on disk, one folder "
        "per version of slungload's source (any edit starts a new one; folders of other "
        "versions unused for an hour go when a new version first compiles), with the "
        "fuzzy tables. The folder is $SLUNGLOAD_CACHE_DIR, else $XDG_CACHE_HOME/slungload, "
        "else ~/.cache/slungload. See docs/cache.md.",
    )
    actions = p.add_subparsers(dest="cache_command", metavar="ACTION")
    actions.required = True
    info = actions.add_parser("info", help="where the cache lives and what it holds")
    info.set_defaults(handler=_cmd_info)
    clear = actions.add_parser(
        "clear", help="remove every cached folder and table (the next run compiles again)"
    )
    clear.set_defaults(handler=_cmd_clear)


def _mb(n: int) -> str:
    return f"{n / 1e6:.1f} MB"


def _cmd_info(args: argparse.Namespace) -> int:
    from slungload import _jit

    root, current = _jit.cache_dir(), _jit.current_folder()
    print(f"cache: {root}")
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        print(f"numba's cache: {user} (NUMBA_CACHE_DIR, yours: slungload neither uses nor clears "
              "its folders under the cache above)")  # fmt: skip
    total = 0
    folders = _jit.cache_folders(root)
    for path in folders:
        size = _jit.folder_size(path)
        total += size
        mark = "  (this source version)" if path == current and not user else ""
        print(f"  {path.name}  {_mb(size)}{mark}")
    tables = _jit.cache_tables(root)
    size = sum(p.stat().st_size for p in tables)
    total += size
    if tables:
        print(f"  {len(tables)} fuzzy table(s)  {_mb(size)}")
    if not folders and not tables:
        print("  (empty)")
    if not user and current not in folders:
        print(f"this source version ({current.name}) has no compiled code: its first run compiles")
    print(f"total {_mb(total)} in {len(folders)} compiled folder(s)")
    return 0


def _cmd_clear(args: argparse.Namespace) -> int:
    from slungload import _jit

    removed = _jit.clear()
    for path, size in removed:
        print(f"removed {path} ({_mb(size)})")
    freed = sum(size for _, size in removed)
    print(f"cleared {_jit.cache_dir()}: {len(removed)} item(s), {_mb(freed)} freed")
    if os.environ.get("NUMBA_CACHE_DIR"):
        print(f"NUMBA_CACHE_DIR ({os.environ['NUMBA_CACHE_DIR']}) is yours and was left alone")
    return 0

"""Atomic file and folder writes: an interrupted write leaves the old file or the new one.

Files are written to a temporary sibling (``.NAME.*.tmp``), flushed to disk and
renamed over the target; folders are built in a temporary sibling and renamed
into place. A failure (or Ctrl-C) removes the temporary and leaves the target as
it was. Files and folders get the usual permissions (``0o666`` / ``0o777`` less
the umask), not the private ones of :mod:`tempfile`.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from slungload.errors import OutputError


def _umask() -> int:
    # os.umask can only be read by setting it; done once, at first use
    global _UMASK
    if _UMASK is None:
        _UMASK = os.umask(0o022)
        os.umask(_UMASK)
    return _UMASK


_UMASK: int | None = None


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, then rename."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, then rename.

    Raises
    ------
    OutputError
        The folder cannot be written (missing, read-only, disk full); ``path`` is unchanged.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{path}: is a folder, cannot write a file there")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write here: {_why(exc)}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OutputError(f"{path}: cannot write: {_why(exc)}") from None
        raise


def check_output_folder(folder: str | Path, overwrite: bool = False) -> None:
    """Fail early, before a long run, if ``folder`` could not be written at the end.

    Raises
    ------
    OutputError
        ``folder`` exists (without ``overwrite``) or is a file, a parent is a file,
        or the nearest existing parent is not writable.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: output path exists and is not a folder")
    if folder.exists() and not overwrite:
        raise OutputError(f"{folder}: output folder exists; pass overwrite=True to replace it")
    parent = folder.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{folder}: cannot create output folder: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{folder}: cannot create output folder: {parent} is not writable")
    try:  # the only sure test (read-only file systems, root, ACLs): make a folder there
        os.rmdir(tempfile.mkdtemp(prefix=".slungload-check.", dir=parent))
    except OSError as exc:
        raise OutputError(
            f"{folder}: cannot create output folder in {parent}: {_why(exc)}"
        ) from None


@contextlib.contextmanager
def atomic_folder(folder: str | Path, overwrite: bool = False) -> Iterator[Path]:
    """Build a results folder in a temporary sibling and move it into place at the end.

    An existing ``folder`` is replaced only with ``overwrite=True``; on any error
    the temporary folder is removed and ``folder`` is left as it was.

    Raises
    ------
    OutputError
        If ``folder`` exists (without ``overwrite``), is a file, or its parent cannot be written.
    """
    folder = Path(folder)
    check_output_folder(folder, overwrite)
    parent = folder.absolute().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".tmp", dir=parent))
        os.chmod(tmp, 0o777 & ~_umask())
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create output folder: {_why(exc)}") from None
    try:
        yield tmp
        _move_into_place(tmp, folder, parent, overwrite)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _move_into_place(tmp: Path, folder: Path, parent: Path, overwrite: bool) -> None:
    """Rename ``tmp`` to ``folder``; an existing ``folder`` (overwrite) is set aside first."""
    try:
        if not folder.exists():
            os.replace(tmp, folder)
            return
        if not overwrite:  # created by someone else while we ran
            raise OutputError(f"{folder}: output folder appeared during the run; nothing replaced")
        old = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".old", dir=parent))
        os.replace(folder, old / folder.name)
        try:
            os.replace(tmp, folder)
        except BaseException:
            os.replace(old / folder.name, folder)  # put the old results back
            raise
        shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot move the results into place: {_why(exc)}") from None

"""Atomic file and folder writes: an interrupted write leaves the old file or the new one.

Files are written to a temporary sibling (``.NAME.*.tmp``), flushed to disk and
renamed over the target; folders are built in a temporary sibling and renamed
into place. A failure (or Ctrl-C) removes the temporary and leaves the target as
it was. Files and folders get the usual permissions (``0o666`` / ``0o777`` less
the umask), not the private ones of :mod:`tempfile`.

Replacing a folder (``overwrite=True``) exchanges the two atomically where Linux
can (``renameat2``); ``SLUNGLOAD_NO_RENAME_EXCHANGE=1`` takes the portable path (set
the old folder aside, rename the new one in, :func:`recover_folder` on the next
start), and ``SLUNGLOAD_TEST_PAUSE=exchange`` or ``set-aside`` stops the process at
that point for the tests that kill it there.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextvars import ContextVar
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
    recover_folder(folder)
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
    steps, token = _FINISHERS.get(), _FINISHERS.set(())  # the outermost folder only
    try:
        try:
            yield tmp
        finally:
            _FINISHERS.reset(token)
        for step in steps:
            step(tmp, folder)
        _move_into_place(tmp, folder, parent, overwrite)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


_FINISHERS: ContextVar[tuple[Callable[[Path, Path], None], ...]] = ContextVar(
    "slungload_folder_finishers", default=()
)


@contextlib.contextmanager
def finishing(step: Callable[[Path, Path], None]) -> Iterator[None]:
    """Run ``step(tmp, folder)`` in the next results folder built, before it moves into place.

    What a command adds to a study's folder (the HTML report) is then part of the
    folder's one atomic move: an interruption leaves no folder or a whole one.
    """
    token = _FINISHERS.set((*_FINISHERS.get(), step))
    try:
        yield
    finally:
        _FINISHERS.reset(token)


def _move_into_place(tmp: Path, folder: Path, parent: Path, overwrite: bool) -> None:
    """Rename ``tmp`` to ``folder``; an existing ``folder`` (overwrite) is exchanged with it.

    Where the system can (Linux ``renameat2(RENAME_EXCHANGE)``), the two folders trade
    places in one step: at every moment ``folder`` is the old results or the new ones.
    Elsewhere the old folder is set aside (``.NAME.*.old/NAME``) before the new one is
    renamed in; a process killed between the two leaves the old one aside, and
    :func:`recover_folder`, run before the next write or read of ``folder``, puts it back.
    """
    try:
        if not folder.exists():
            os.replace(tmp, folder)
            return
        if not overwrite:  # created by someone else while we ran
            raise OutputError(f"{folder}: output folder appeared during the run; nothing replaced")
        _pause_for_tests("exchange")
        if os.environ.get("SLUNGLOAD_NO_RENAME_EXCHANGE") != "1" and _exchange(tmp, folder):
            shutil.rmtree(tmp, ignore_errors=True)  # tmp now holds the old results
            return
        old = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".old", dir=parent))
        os.replace(folder, old / folder.name)
        _pause_for_tests("set-aside")
        try:
            os.replace(tmp, folder)
        except BaseException:
            os.replace(old / folder.name, folder)  # put the old results back
            raise
        shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot move the results into place: {_why(exc)}") from None


_AT_FDCWD, _RENAME_EXCHANGE = -100, 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap the folders ``a`` and ``b`` atomically; False where the system cannot."""
    import ctypes
    import errno
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2  # glibc 2.28 and later
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
    renameat2.argtypes += [ctypes.c_uint]
    renameat2.restype = ctypes.c_int
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False  # a file system or kernel without the exchange: set aside instead
    raise OSError(code, os.strerror(code), str(b))


def recover_folder(folder: str | Path) -> bool:
    """Put back a results folder a killed ``--overwrite`` left set aside; True if it did.

    Only where ``folder`` is missing and one ``.NAME.*.old/NAME`` beside it holds the
    results it replaced (see :func:`_move_into_place`).
    """
    folder = Path(folder)
    parent = folder.absolute().parent
    if folder.exists() or folder.is_symlink() or not parent.is_dir():
        return False
    aside = sorted(parent.glob(f".{glob.escape(folder.name)}.*.old"))
    for old in aside:
        kept = old / folder.name
        if kept.is_dir() and not kept.is_symlink():
            try:
                os.replace(kept, folder)
            except OSError:
                return False
            shutil.rmtree(old, ignore_errors=True)
            return True
    return False


def _pause_for_tests(point: str) -> None:
    """Stop here for good when ``SLUNGLOAD_TEST_PAUSE`` names ``point`` (tests kill us here).

    Prints ``paused at POINT`` on stderr first, so a test knows where the process is.
    """
    if os.environ.get("SLUNGLOAD_TEST_PAUSE") != point:
        return
    import signal
    import sys

    sys.stderr.write(f"paused at {point}\n")
    sys.stderr.flush()
    while True:
        signal.pause()

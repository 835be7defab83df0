"""Where batches of work run: in this process, on local worker processes, or on Dask.

Two entry points, shared by the sweep (:mod:`slungload.studies.sweep`), the tuner and the
robustness and sensitivity studies (through :func:`slungload.studies.common.run_summaries`):

* :func:`iter_unordered` streams ``fn(*args)`` over tasks, yielding each result as
  soon as its task finishes (completion order), with a bounded number of tasks in
  flight so that memory does not grow with the number of tasks;
* :func:`map_chunks` applies ``fn`` to every item of a list, in chunks of items per
  task, and returns the results in the order of the items (e.g. the cost of every
  member of an optimiser's population).

Backends: ``workers=1`` runs in this process (no pickling, easiest to debug);
``workers=N`` uses a :class:`~concurrent.futures.ProcessPoolExecutor` of N
processes (default ``os.cpu_count()``), whose workers ignore Ctrl-C so that only
this process handles it; ``scheduler="tcp://HOST:PORT"`` submits the tasks to a
Dask distributed cluster (``pip install 'slungload[cluster]'``). On the cluster
every task has its own key; a task whose worker is lost is re-run by Dask on
another worker, so tasks must be idempotent (pure functions of their arguments).
Start workers with one thread each (``dask worker HOST:PORT --nthreads 1
--nworkers N``): the compiled loop runs without the GIL (``nogil``), but a run's build,
metrics and any controller flown through the Python loop hold it, so threads of one
worker would mostly wait on each other.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import threading
import time
import uuid
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor, wait
from typing import Any, TypeVar

from slungload.errors import ConfigError, ServiceLost

__all__ = ["check_workers", "default_workers", "iter_unordered", "local_pool", "map_chunks"]

T = TypeVar("T")
R = TypeVar("R")


def default_workers() -> int:
    """The default number of local worker processes: ``os.cpu_count()`` (at least 1)."""
    return max(1, os.cpu_count() or 1)


def check_workers(workers: int | None) -> int:
    """``workers`` validated (None -> :func:`default_workers`)."""
    if workers is None:
        return default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be a whole number >= 1, got {workers!r}")
    return workers


def _worker_init(parent: int) -> None:
    """Worker initializer: Ctrl-C is for the parent; the worker ends when the parent does.

    A parent killed outright (SIGKILL, the out-of-memory killer) cannot stop its pool,
    and a worker blocked on its task queue would wait forever. On Linux the kernel
    kills the worker with its parent (``prctl(PR_SET_PDEATHSIG, SIGKILL)``); elsewhere,
    and as a second guard, a watchdog thread ends it once it is no longer the parent's.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    if os.getppid() != parent:  # the parent died before the guard was set
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent ends (no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


WATCHDOG_PERIOD = 1.0
"""Seconds between a worker's checks that its parent is alive (where the kernel does not)."""


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(WATCHDOG_PERIOD)
        if os.getppid() != parent:  # re-parented: the parent is gone
            os._exit(1)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers without waiting for running tasks."""
    pool.shutdown(wait=False, cancel_futures=True)
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()


@contextlib.contextmanager
def local_pool(workers: int) -> Iterator[ProcessPoolExecutor | None]:
    """``workers`` local processes that ignore Ctrl-C, kept for many batches (None if 1).

    On leaving normally the pool is shut down after its tasks; on an exception
    (Ctrl-C included) the tasks not started are cancelled and the workers ended at
    once, so that no worker prints a traceback and nothing waits for a running task.
    """
    if workers <= 1:
        yield None
        return
    pool = ProcessPoolExecutor(
        max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),)
    )
    try:
        yield pool
    except BaseException:
        _stop_pool(pool)
        raise
    pool.shutdown(wait=True)


def _iter_pool(
    pool: ProcessPoolExecutor, fn: Callable[..., R], tasks: Iterator[tuple[Any, ...]], window: int
) -> Iterator[R]:
    """Stream ``fn(*args)`` on ``pool`` with at most ``window`` tasks in flight."""
    pending: set[Future[R]] = set()
    try:
        for args in tasks:
            pending.add(pool.submit(fn, *args))
            if len(pending) >= window:
                break
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                result = fut.result()
                del fut
                for args in tasks:  # refill: one new task per finished one
                    pending.add(pool.submit(fn, *args))
                    break
                yield result
    finally:
        for fut in pending:  # the consumer stopped early: what has not started is dropped
            fut.cancel()


def _iter_local(
    fn: Callable[..., R], tasks: Iterator[tuple[Any, ...]], workers: int, window: int
) -> Iterator[R]:
    if workers == 1:
        for args in tasks:
            yield fn(*args)
        return
    with local_pool(workers) as pool:
        assert pool is not None
        finished = False
        try:
            yield from _iter_pool(pool, fn, tasks, window)
            finished = True
        finally:
            if not finished:  # Ctrl-C, an exception, or the consumer stopped early
                _stop_pool(pool)


def _iter_dask(
    fn: Callable[..., R], tasks: Iterator[tuple[Any, ...]], scheduler: str, window: int | None
) -> Iterator[R]:
    from slungload._extras import require_extra

    require_extra("cluster", "--scheduler (a Dask cluster)")
    from distributed import Client, as_completed

    quiet = [logging.getLogger(n) for n in ("distributed.client", "distributed.comm")]
    levels = [q.level for q in quiet]
    for q in quiet:  # its reconnect tracebacks: the lost scheduler is our message
        q.setLevel(logging.CRITICAL)
    try:
        yield from _run_on_dask(fn, tasks, scheduler, window, Client, as_completed)
    finally:
        for q, level in zip(quiet, levels, strict=True):
            q.setLevel(level)


def _run_on_dask(
    fn: Callable[..., R],
    tasks: Iterator[tuple[Any, ...]],
    scheduler: str,
    window: int | None,
    Client: Any,
    as_completed: Any,
) -> Iterator[R]:
    try:
        client = Client(scheduler, set_as_default=False)
    except OSError as exc:
        raise ConfigError(f"cannot connect to the Dask scheduler at {scheduler}: {exc}") from None
    token = uuid.uuid4().hex[:12]
    name = getattr(fn, "__name__", "task")
    count = 0
    futures: set[Any] = set()
    try:
        if window is None:
            threads = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
            window = max(4, 2 * threads)

        def submit(args: tuple[Any, ...]) -> Any:
            nonlocal count
            fut = client.submit(fn, *args, key=f"slungload-{name}-{token}-{count}")
            count += 1
            futures.add(fut)
            return fut

        first = []
        for args in tasks:
            first.append(submit(args))
            if count >= window:
                break
        if not first:
            return
        ac = as_completed(first, loop=client.loop)
        del first
        for fut in ac:
            try:
                result = fut.result()  # a lost worker's task is re-run by the scheduler
            except (CancelledError, OSError, TimeoutError) as exc:  # the scheduler is gone
                first_line = (str(exc).splitlines() or [""])[0]
                lost = f"{type(exc).__name__}{': ' if first_line else ''}{first_line}"
                raise ServiceLost(f"lost the Dask scheduler at {scheduler} ({lost})") from None
            futures.discard(fut)
            fut.release()
            del fut
            for args in tasks:
                ac.add(submit(args))
                break
            yield result
    finally:
        if futures:
            with contextlib.suppress(Exception):
                client.cancel(list(futures))
        with contextlib.suppress(Exception):
            client.close()


def iter_unordered(
    fn: Callable[..., R],
    tasks: Iterable[tuple[Any, ...]],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    window: int | None = None,
    pool: ProcessPoolExecutor | None = None,
) -> Iterator[R]:
    """Run ``fn(*args)`` for every ``args`` of ``tasks``; yield results as they finish.

    Parameters
    ----------
    fn : callable
        A top-level (picklable) function unless ``workers == 1``; pure, so that a
        task re-run after a lost worker gives the same result.
    tasks : iterable of tuple
        Argument tuples, consumed lazily (at most ``window`` tasks are in flight).
    workers : int, optional
        Local processes (default ``os.cpu_count()``; 1 runs in this process).
        Ignored when ``scheduler`` is given.
    scheduler : str, optional
        Address of a Dask scheduler, ``"tcp://HOST:PORT"``.
    window : int, optional
        Tasks in flight at once (default twice the workers or Dask threads, at least 4
        on Dask).
    pool : ProcessPoolExecutor, optional
        A pool of :func:`local_pool` to run on (kept open by the caller between
        batches, e.g. the generations of an optimiser); ``workers`` is then ignored.

    Yields
    ------
    object
        ``fn(*args)`` in completion order (not the order of ``tasks``).

    Notes
    -----
    Stopping the iteration early (Ctrl-C, an exception, or ``close()``) cancels the
    unfinished tasks and ends the local worker processes.
    """
    it = iter(tasks)
    if scheduler is not None:
        return _iter_dask(fn, it, scheduler, window)
    if pool is not None:
        size = getattr(pool, "_max_workers", None) or default_workers()
        return _iter_pool(pool, fn, it, window if window is not None else 2 * size)
    n = check_workers(workers)
    return _iter_local(fn, it, n, window if window is not None else 2 * n)


def _apply_chunk(fn: Callable[[T], R], start: int, items: Sequence[T]) -> tuple[int, list[R]]:
    return start, [fn(item) for item in items]


def map_chunks(
    fn: Callable[[T], R],
    items: Sequence[T],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
) -> list[R]:
    """``[fn(item) for item in items]``, evaluated in parallel in chunks of items per task.

    Parameters
    ----------
    fn : callable
        ``fn(item) -> result``; top-level and picklable (with its items and results)
        unless ``workers == 1``.
    items : sequence
        The inputs, e.g. an optimiser's population.
    scheduler : str, optional
        Dask scheduler address ``"tcp://HOST:PORT"``; local processes when None.
    workers : int, optional
        Local processes (default ``os.cpu_count()``).
    chunk_size : int, optional
        Items per task (default: about four tasks per local worker, 16 tasks on Dask).

    Returns
    -------
    list
        The results in the order of ``items``; they do not depend on the backend,
        the number of workers or the chunk size when ``fn`` is deterministic.

    Examples
    --------
    >>> map_chunks(abs, [-1, 2, -3], workers=1)
    [1, 2, 3]
    """
    items = list(items)
    if not items:
        return []
    n_workers = 4 if scheduler is not None else check_workers(workers)  # cluster size unknown
    if chunk_size is None:
        chunk_size = max(1, -(-len(items) // (4 * n_workers)))
    elif isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise ConfigError(f"chunk_size must be a whole number >= 1, got {chunk_size!r}")
    tasks = (
        (fn, start, items[start : start + chunk_size]) for start in range(0, len(items), chunk_size)
    )
    out: list[Any] = [None] * len(items)
    for start, results in iter_unordered(_apply_chunk, tasks, workers=workers, scheduler=scheduler):
        out[start : start + len(results)] = results
    return out

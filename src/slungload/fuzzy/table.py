"""Query tables: a two-input tuner's surfaces precomputed on a grid, interpolated at run time.

The classic fuzzy-control query table. :func:`build_table` evaluates the engine
exactly on a uniform ``n x n`` grid over its input universes; :func:`table_lookup`
(numba, callable from compiled loops) interpolates bilinearly, with inputs
clipped to the universes as in exact evaluation. :func:`cached_table` keeps
tables on disk, keyed by a hash of the engine's full description and the
resolution, so a table is built once per machine.

Accuracy. The surfaces are continuous but have kinks (min/max inference), so the
interpolation error falls like the grid step ``h``. With the default 1201 points
(``h = 0.005`` on the paper tuner's [-3, 3], nodes on every set's corners) the worst
deviation from exact inference measured at 200,000 random points is below 1e-3 of
each output's range (``docs/fuzzy.md``; ``tests/unit/test_fuzzy_table.py``).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slungload._jit import cache_dir, njit
from slungload.errors import InputError
from slungload.fuzzy.engine import FuzzyEngine

DEFAULT_TABLE_RESOLUTION = 1201
"""Grid points per input of a query table (h = 0.005 on the paper tuner's universe)."""

TABLE_FORMAT_VERSION = 2


@dataclass(frozen=True)
class QueryTable:
    """A two-input engine's outputs on a uniform grid.

    Attributes
    ----------
    lo, hi : ndarray, shape (2,)
        Universe bounds of the two inputs.
    values : ndarray, shape (n, n, n_outputs)
        ``values[i, j, o]`` = output ``o`` at ``(lo[0] + i h0, lo[1] + j h1)``: the
        outputs of a node side by side, so that a lookup reads two short runs of
        memory (one per row of its cell) rather than two per output.
    output_names : tuple of str
        Output order.
    """

    lo: np.ndarray
    hi: np.ndarray
    values: np.ndarray
    output_names: tuple[str, ...]

    @property
    def resolution(self) -> int:
        """Grid points per input."""
        return int(self.values.shape[0])

    @property
    def step(self) -> np.ndarray:
        """Grid step per input, shape (2,)."""
        return (self.hi - self.lo) / (self.resolution - 1)

    def lookup(self, e: np.ndarray | float, ec: np.ndarray | float) -> np.ndarray:
        """Interpolated outputs at ``(e, ec)``; shape ``(n_outputs,) + broadcast shape``."""
        ee, cc = np.broadcast_arrays(np.asarray(e, dtype=float), np.asarray(ec, dtype=float))
        out = np.empty((self.values.shape[2], ee.size))
        buf = np.empty(self.values.shape[2])
        h = self.step
        for k, (a, b) in enumerate(zip(ee.ravel(), cc.ravel(), strict=True)):
            table_lookup(self.values, self.lo[0], self.lo[1], h[0], h[1], a, b, buf)
            out[:, k] = buf
        return out.reshape((self.values.shape[2], *ee.shape))


def build_table(engine: FuzzyEngine, resolution: int = DEFAULT_TABLE_RESOLUTION) -> QueryTable:
    """Evaluate ``engine`` (two inputs) exactly on a ``resolution``-point grid per input."""
    if len(engine.inputs) != 2:
        raise InputError(f"a query table needs a two-input engine, got {engine.input_names}")
    if resolution < 2:
        raise InputError(f"table resolution must be >= 2, got {resolution}")
    (lo0, hi0), (lo1, hi1) = engine.input_universes
    g0 = np.linspace(lo0, hi0, resolution)
    g1 = np.linspace(lo1, hi1, resolution)
    E, C = np.meshgrid(g0, g1, indexing="ij")
    names = engine.input_names
    res = engine.evaluate({names[0]: E, names[1]: C})
    values = np.ascontiguousarray(np.stack([res[o] for o in engine.output_names], axis=-1))
    return QueryTable(
        np.array([lo0, lo1]), np.array([hi0, hi1]), values, tuple(engine.output_names)
    )


def engine_key(engine: FuzzyEngine, resolution: int) -> str:
    """A hash of everything that determines the engine's outputs, and the resolution."""
    from slungload.fuzzy.tuner import engine_to_dict

    text = json.dumps(
        {"engine": engine_to_dict(engine), "resolution": resolution, "v": TABLE_FORMAT_VERSION},
        sort_keys=True,
        default=repr,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


TABLE_CACHE_COUNT = 8
"""Most query tables kept in the disk cache (the least recently used are removed)."""
TABLE_CACHE_BYTES = 400_000_000
"""Most bytes of query tables kept in the disk cache (a 1201-point table is 34.6 MB)."""


def cached_table(
    engine: FuzzyEngine,
    resolution: int = DEFAULT_TABLE_RESOLUTION,
    directory: str | Path | None = None,
) -> QueryTable:
    """The engine's query table from the disk cache, building and storing it if absent.

    The cache (``$SLUNGLOAD_CACHE_DIR``, default ``~/.cache/slungload``) keeps at most
    :data:`TABLE_CACHE_COUNT` tables and :data:`TABLE_CACHE_BYTES` bytes: each use marks
    a table as recent, and the least recently used ones beyond either bound are removed.
    A cache that cannot be read or written is ignored (the table is built in memory).
    """
    folder = Path(directory) if directory is not None else cache_dir()
    path = folder / f"table-{engine_key(engine, resolution)}.npz"
    try:
        with np.load(path, allow_pickle=False) as z:
            found = QueryTable(z["lo"], z["hi"], z["values"], tuple(str(s) for s in z["names"]))
        _mark_used(path)
        return found
    except (OSError, KeyError, ValueError):
        pass
    table = build_table(engine, resolution)
    try:
        import io

        from slungload._io import write_bytes_atomic

        folder.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        np.savez(buf, lo=table.lo, hi=table.hi, values=table.values,
                 names=np.array(table.output_names))  # fmt: skip
        write_bytes_atomic(path, buf.getvalue())
        _mark_used(path)
        _prune(folder, keep=path)
    except (OSError, ValueError):
        pass
    return table


def _cached(folder: Path) -> list[tuple[int, int, Path]]:
    """``(last use ns, bytes, path)`` of the cached tables, the most recently used first."""
    out = []
    for p in folder.glob("table-*.npz"):
        try:
            st = p.stat()
        except OSError:
            continue
        out.append((st.st_mtime_ns, st.st_size, p))
    return sorted(out, reverse=True)


def _mark_used(path: Path) -> None:
    """Make ``path`` the most recently used table (its modification time, strictly last)."""
    import os
    import time

    newest = max((t for t, _, _ in _cached(path.parent)), default=0)
    stamp = max(time.time_ns(), newest + 1)
    os.utime(path, ns=(stamp, stamp))


def _prune(folder: Path, keep: Path) -> None:
    """Remove the least recently used tables beyond the count and size bounds."""
    total = 0
    for k, (_, size, p) in enumerate(_cached(folder)):
        total += size
        if p != keep and (k >= TABLE_CACHE_COUNT or total > TABLE_CACHE_BYTES):
            try:
                p.unlink()
            except OSError:
                continue
            total -= size


@njit(cache=True, inline="always")
def table_lookup(values, lo0, lo1, h0, h1, e, ec, out):
    """Bilinear interpolation of every output at ``(e, ec)``, writing ``out`` (n_outputs,).

    Inputs outside the universe are clipped to it, as in exact evaluation. Inlined
    where it is called: a call would count references to both arrays.
    """
    n = values.shape[0]
    u = (e - lo0) / h0
    v = (ec - lo1) / h1
    u = min(max(u, 0.0), n - 1.0)
    v = min(max(v, 0.0), n - 1.0)
    i = min(int(u), n - 2)
    j = min(int(v), n - 2)
    fu = u - i
    fv = v - j
    w00 = (1.0 - fu) * (1.0 - fv)
    w10 = fu * (1.0 - fv)
    w01 = (1.0 - fu) * fv
    w11 = fu * fv
    for o in range(values.shape[2]):
        out[o] = (
            w00 * values[i, j, o]
            + w10 * values[i + 1, j, o]
            + w01 * values[i, j + 1, o]
            + w11 * values[i + 1, j + 1, o]
        )


def table_deviation(
    engine: FuzzyEngine, table: QueryTable, n_points: int = 200_000, seed: int = 0
) -> dict[str, float]:
    """Worst |table - exact| / output range per output, at seeded random points."""
    rng = np.random.default_rng(seed)
    lo, hi = table.lo, table.hi
    e = rng.uniform(lo[0], hi[0], n_points)
    ec = rng.uniform(lo[1], hi[1], n_points)
    names = engine.input_names
    exact = engine.evaluate({names[0]: e, names[1]: ec})
    approx = _lookup_batch(table.values, lo[0], lo[1], table.step[0], table.step[1], e, ec)
    out = {}
    for o, (name, (u_lo, u_hi)) in enumerate(
        zip(engine.output_names, engine.output_universes, strict=True)
    ):
        out[name] = float(np.max(np.abs(approx[o] - exact[name])) / (u_hi - u_lo))
    return out


@njit(cache=True)
def _lookup_batch(values, lo0, lo1, h0, h1, e, ec):
    out = np.empty((values.shape[2], e.size))
    buf = np.empty(values.shape[2])
    for k in range(e.size):
        table_lookup(values, lo0, lo1, h0, h1, e[k], ec[k], buf)
        out[:, k] = buf
    return out

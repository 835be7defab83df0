"""One loader for a fuzzy gain tuner named by reference: ``"paper"``, a .toml or a .fis file."""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

from slungload.errors import ConfigError
from slungload.fuzzy.engine import FuzzyEngine
from slungload.fuzzy.fis import read_fis
from slungload.fuzzy.tuner import load_engine, paper_tuner

PAPER = "paper"
"""The reference of the built-in tuner (``slungload/data/paper_tuner.toml``)."""


def load_tuner(ref: str | Path = PAPER) -> FuzzyEngine:
    """The fuzzy tuner ``ref`` names: ``"paper"`` (built in), a .toml or a MATLAB .fis file.

    Used by scenarios (``controller.tuner``), the simulator and ``slungload fuzzy
    --tuner``. Engines are immutable, so each file is parsed once per content (cached
    by path and SHA-256: a file edited while the process runs is read again).

    Parameters
    ----------
    ref : str or Path
        ``"paper"`` or a path; a ``.toml`` file in the format of ``paper_tuner.toml``
        (see :func:`~slungload.fuzzy.load_engine`) or a ``.fis`` file
        (:func:`~slungload.fuzzy.read_fis`).

    Returns
    -------
    FuzzyEngine

    Raises
    ------
    ConfigError
        A suffix other than .toml or .fis, no such file, or an unreadable or
        malformed tuner (the reader's message, with file and line; a
        :class:`~slungload.errors.FisError` for .fis files).
    """
    ref = str(ref)
    digest = ""
    if ref != PAPER:
        try:
            digest = hashlib.sha256(Path(ref).read_bytes()).hexdigest()
        except OSError:
            digest = ""  # _load says what is wrong with the file
    return _load(ref, digest)


@lru_cache(maxsize=8)
def _load(ref: str, digest: str) -> FuzzyEngine:
    if ref == PAPER:
        return paper_tuner()
    path = Path(ref)
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".fis"):
        raise ConfigError(f'{ref}: a tuner must be a .toml or .fis file (or "paper", built in)')
    if not path.exists():
        raise ConfigError(f'no such file {ref!r} (or use "paper")')
    return read_fis(path) if suffix == ".fis" else load_engine(path)

"""Exceptions that carry a message meant for the user.

Every error that bad input can cause is a :class:`SlungloadError`, a subclass of
``ValueError``; the command line turns it into one or two lines on stderr and
exit status 2. The message names the file, the field (or line) and what is
allowed.
"""

from __future__ import annotations


class SlungloadError(ValueError):
    """Base class of the errors caused by bad input; the message is for the user."""


class ConfigError(SlungloadError):
    """A scenario, sweep or tuner file (or dict) has a bad field."""


class InputError(SlungloadError):
    """A library function was given a bad argument (wrong shape or count, NaN, unknown name)."""


class FisError(SlungloadError):
    """A MATLAB ``.fis`` file is malformed or uses what the engine does not support."""


class OutputError(SlungloadError):
    """Results cannot be written where asked (folder exists, not writable, disk full)."""


class MissingExtra(SlungloadError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it.

    Both a :class:`SlungloadError` (the command line exits 2) and an ``ImportError``
    (what ``import slungload.envs`` without Gymnasium is expected to raise).
    """


class ServiceLost(SlungloadError):
    """A service the work ran on went away (the Dask scheduler); what finished is kept."""


SHOWN_LENGTH = 80
"""Most characters of an offending value echoed in a message (:func:`shown`)."""


def shown(value: object, limit: int = SHOWN_LENGTH) -> str:
    """``repr(value)`` for a message, cut to ``limit`` characters with the length said.

    A message echoes what it refuses; a 200,000-element list must not become a
    megabyte of stderr, so the middle is left out: ``[0.0, 0.0, ... (1,400,002
    characters)``.
    """
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[: max(limit - 30, 10)]}... ({len(text):,} characters)"

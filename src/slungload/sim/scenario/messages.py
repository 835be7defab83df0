"""Validation errors worded for the user: ``source: field 'a.b': what is allowed``.

One formatter for every file validated by a pydantic model: scenarios
(:mod:`~slungload.sim.scenario.schema`) and sweep specs
(:mod:`slungload.studies.sweep.spec`). The unknown-key message lists the allowed keys
with their meanings and units, read from the model's field descriptions.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping, Sequence
from typing import Any, get_args

from pydantic import BaseModel, ValidationError

from slungload.errors import shown
from slungload.sim.scenario.schema import unit_of

Loc = list[Any]


def union_variants(info: Any) -> dict[str, type[BaseModel]] | None:
    """``{tag: model}`` of a discriminated-union field, else None."""
    if not info.discriminator:
        return None
    out = {}
    for model in get_args(info.annotation):
        if isinstance(model, type) and issubclass(model, BaseModel):
            out[str(model.model_fields[info.discriminator].default)] = model
    return out


def submodel_of(annotation: Any) -> type[BaseModel] | None:
    """The model class of a field's annotation (``Model``, ``Model | None``, ``list[Model]``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = submodel_of(arg)
        if found is not None:
            return found
    return None


def model_at(root: type[BaseModel], path: Sequence[Any]) -> type[BaseModel] | None:
    """The model class of the table at ``path`` (a pydantic error location), if any.

    List indices are stepped over; a discriminated union (``trajectory``) takes the
    variant its tag names, which pydantic puts in the location after the field.
    """
    model: type[BaseModel] | None = root
    i = 0
    while i < len(path):
        if model is None:
            return None
        key = path[i]
        if isinstance(key, int):
            i += 1
            continue
        info = model.model_fields.get(str(key))
        if info is None:
            return None
        variants = union_variants(info)
        if variants is not None:
            model = variants.get(str(path[i + 1])) if i + 1 < len(path) else None
            i += 2
            continue
        model = submodel_of(info.annotation)
        i += 1
    return model


def describe_keys(model: type[BaseModel]) -> list[str]:
    """``key (meaning, unit)`` for each key a file may give in a table of ``model``."""
    out = []
    for name, info in model.model_fields.items():
        if info.exclude:
            continue
        unit = unit_of(info)
        meaning = ", ".join(p for p in (info.description, unit) if p and p != "1")
        out.append(f"{name} ({meaning})" if meaning else name)
    return out


def unknown_key_message(root: type[BaseModel], loc: Loc, docs: str) -> str:
    """The message for an unknown key at ``loc``: a close match and every allowed key."""
    model = model_at(root, loc[:-1])
    if model is None:
        return f"unknown key (see {docs} for the allowed keys)"
    keys = [k for k, info in model.model_fields.items() if not info.exclude]
    degs = [f"{k}_deg" for k in getattr(model, "angle_fields", ())]
    word = str(loc[-1])
    close = [k for k in keys if k.startswith(word)][:1] if len(word) >= 3 else []
    close = close or difflib.get_close_matches(word, keys + degs, n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    allowed = "; ".join(describe_keys(model))
    if degs:
        allowed += " (angles also as NAME_deg, in degrees)"
    return f"unknown key; {hint}allowed: {allowed}"


def join_loc(parts: Sequence[Any], brackets: bool = False) -> str:
    """``a.b.0`` (or ``a[0].b`` with ``brackets``) of a location."""
    out = ""
    for p in parts:
        if brackets and isinstance(p, int):
            out += f"[{p}]"
        else:
            out += f".{p}" if out else str(p)
    return out


def describe_error(
    err: Mapping[str, Any],
    root: type[BaseModel],
    docs: str,
    brackets: bool = False,
    annotate: Callable[[Loc], str] | None = None,
) -> tuple[str, str]:
    """``(field, message)`` of one pydantic error, worded for the user."""
    raw = [p for p in err["loc"] if not str(p).startswith("function-")]
    typ, msg = err["type"], err["msg"]
    got = err.get("input")
    show_got = True
    if typ == "extra_forbidden":
        msg = unknown_key_message(root, raw, docs)
        show_got = False
    elif typ == "literal_error":
        msg = msg.replace("Input should be", "allowed:")
    elif typ == "union_tag_invalid":
        info = _union_info(root, raw)
        kinds = ", ".join(union_variants(info) or {}) if info is not None else ""
        msg, raw, show_got = (
            f"unknown kind {err.get('ctx', {}).get('tag')!r}; allowed: {kinds}",
            [*raw, "kind"],
            False,
        )
    elif typ in ("model_type", "model_attributes_type", "dict_type"):
        msg = "must be a table (e.g. [section] or {key = value, ...})"
    elif typ == "missing" and raw and isinstance(raw[-1], int):
        raw, msg = raw[:-1], f"too few values (a fixed-length list; see {docs})"
        show_got = False
    elif typ == "missing":
        msg, show_got = "missing: this key is required", False
    elif typ in ("too_long", "too_short"):
        ctx = err.get("ctx", {})
        bound = ctx.get("max_length") if typ == "too_long" else ctx.get("min_length")
        word = "at most" if typ == "too_long" else "at least"
        msg = f"must have {word} {bound} value(s), got {ctx.get('actual_length')}"
        show_got = False
    elif typ in ("value_error", "assertion_error"):
        msg = msg.removeprefix("Value error, ").removeprefix("Assertion failed, ")
        show_got = False
        if msg.startswith("@"):  # "@field.path: text": the validator names the field
            sub, _, msg = msg[1:].partition(": ")
            raw = [*raw, *sub.split(".")]
    msg = msg.replace("Input should be", "must be")
    raw = _drop_tags(root, raw)
    loc = join_loc(raw, brackets)
    if annotate is not None:
        loc += annotate(raw)
    if show_got and isinstance(got, Mapping):
        msg += " (got a table)"
    elif show_got and isinstance(got, list | tuple):
        msg += " (got a list)"
    elif show_got and got is not None:
        msg += f" (got {shown(got)})"
    return loc, msg


def _union_info(root: type[BaseModel], raw: Loc) -> Any:
    """The FieldInfo of the discriminated union at the end of ``raw``, if it is one."""
    if not raw:
        return None
    model = model_at(root, raw[:-1])
    return model.model_fields.get(str(raw[-1])) if model is not None else None


def _drop_tags(root: type[BaseModel], raw: Loc) -> Loc:
    """``raw`` without the tags pydantic puts after a discriminated union's field name."""
    out: Loc = []
    model: type[BaseModel] | None = root
    i = 0
    while i < len(raw):
        key = raw[i]
        out.append(key)
        info = model.model_fields.get(str(key)) if model is not None else None
        variants = union_variants(info) if info is not None else None
        if variants is not None and i + 1 < len(raw) and str(raw[i + 1]) in variants:
            model = variants[str(raw[i + 1])]
            i += 2
            continue
        if isinstance(key, int):
            i += 1
            continue
        model = submodel_of(info.annotation) if info is not None else None
        i += 1
    return out


def format_validation_error(
    exc: ValidationError,
    source: str,
    root: type[BaseModel],
    docs: str = "docs/scenario.md",
    brackets: bool = False,
    annotate: Callable[[Loc], str] | None = None,
) -> str:
    """At most two lines: ``source: field 'a.b': what is allowed``, then a count of the rest.

    Parameters
    ----------
    exc : ValidationError
        What pydantic raised validating a file against ``root``.
    source : str
        The file's name (or another label) that starts every line.
    root : pydantic model class
        The model of the whole file: finds the table of an unknown key.
    docs : str
        The page that lists the allowed keys.
    brackets : bool
        Write list indices as ``parameter[0]`` rather than ``points.0``.
    annotate : callable, optional
        ``annotate(loc) -> str`` appended to a field's name (e.g. a sweep
        parameter's ``field``).
    """
    described = [describe_error(e, root, docs, brackets, annotate) for e in exc.errors()]
    lines = []
    for loc, msg in described[:1]:
        where = f"field '{loc}'" if loc else "top level"
        lines.append(f"{source}: {where}: {msg}")
    rest = described[1:]
    if len(rest) == 1:
        loc, msg = rest[0]
        lines.append(f"{source}: {f'field {loc!r}' if loc else 'top level'}: {msg}")
    elif rest:
        fields = ", ".join(repr(loc) for loc, _ in rest[:5]) + (", ..." if len(rest) > 5 else "")
        lines.append(f"... and {len(rest)} more problems, in {fields}")
    return "\n".join(lines)

"""Reading and writing scenario files: TOML in (validated), commented TOML out."""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

from pydantic import BaseModel, ValidationError

from slungload.conventions import INNER_CHANNELS, POSITION_CHANNELS
from slungload.data import BUILTIN_SCENARIOS
from slungload.errors import ConfigError
from slungload.sim.scenario.messages import format_validation_error, model_at
from slungload.sim.scenario.schema import CHANNELS, Scenario, unit_of
from slungload.sim.scenario.tuner import check_tuner

NO_BASE = "none"
"""``base = "none"``: the file builds on nothing; what it leaves out is the schema's default."""
DEFAULT_BASE = "paper"
"""What a scenario without ``base`` builds on: the paper's experiment, tuned cascade included."""


def builtin_data(name: str) -> dict[str, Any]:
    """The data of built-in scenario ``name``, its own ``base`` resolved (no ``base`` key)."""
    text = resources.files("slungload.data").joinpath(f"{name}.toml").read_text()
    return resolve_base(tomllib.loads(text), f"built-in scenario '{name}'")


def resolve_base(
    data: Mapping[str, Any], source: str = "<dict>", name: str = "custom"
) -> dict[str, Any]:
    """``data`` merged over the scenario its ``base`` key names, without the ``base`` key.

    ``base`` is a built-in name (:data:`BUILTIN_SCENARIOS`, default :data:`DEFAULT_BASE`)
    or ``"none"`` (:data:`NO_BASE`): the file then holds all it means, the rest being
    the schema's defaults (whose gains are zero). The base's ``name`` and
    ``description`` are not inherited: without its own, the scenario is called ``name``
    and described as built on its base.

    Raises
    ------
    ConfigError
        ``base`` is not one of those names.
    """
    base = data.get("base", DEFAULT_BASE)
    rest = {k: v for k, v in data.items() if k != "base"}
    if base == NO_BASE:
        return rest
    if not isinstance(base, str) or base not in BUILTIN_SCENARIOS:
        allowed = ", ".join(f'"{n}"' for n in (*BUILTIN_SCENARIOS, NO_BASE))
        raise ConfigError(
            f"{source}: field 'base': the scenario this one builds on; allowed: {allowed} "
            f'(default "{DEFAULT_BASE}"), got {base!r}'
        )
    parent = builtin_data(base)
    parent["name"] = name
    parent["description"] = f'built on the "{base}" scenario'
    return deep_merge(parent, rest)


def scenario_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base_dir: str | None = None
) -> Scenario:
    """Validate ``data`` into a :class:`Scenario`; raise ConfigError naming ``source`` and field.

    ``data`` builds on the scenario its ``base`` key names (default ``"paper"``; see
    :func:`resolve_base`): ``{"plant": {"load_mass": 0.5}}`` is the paper's experiment
    with that load. A complete scenario (``Scenario.to_dict()``) reads back unchanged.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{source}: a scenario must be a table of keys, got {type(data).__name__}"
        )
    return _validated(resolve_base(data, source), source, base_dir)


def _validated(data: Mapping[str, Any], source: str, base_dir: str | None) -> Scenario:
    """Validate resolved ``data`` (no ``base`` key) into a :class:`Scenario`."""
    if "base_dir" in data:
        raise ConfigError(
            f"{source}: field 'base_dir': unknown key (set by the loader, not a file)"
        )
    try:
        return Scenario.model_validate({**data, "base_dir": base_dir})
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, source, Scenario)) from None


SETTING_FORM = "TABLE.KEY=VALUE, e.g. plant.load_mass=0.5"


def parse_setting(text: str) -> dict[str, Any]:
    """One ``TABLE.KEY=VALUE`` (the command line's ``--set``) as a nested override.

    ``VALUE`` is a TOML value (``0.5``, ``true``, ``"hover"``, ``[0, 0, 1]``); a bare
    word that is not one (``hover``) is the string. The value is checked when the
    scenario is validated, like the same key in a file.

    Raises
    ------
    ConfigError
        ``text`` is not of that form (no ``=``, an empty key or an empty part).
    """
    key, eq, raw = text.partition("=")
    parts = key.strip().split(".")
    if not eq or not raw.strip() or not all(p.strip() for p in parts):
        raise ConfigError(f"--set {text!r}: expected {SETTING_FORM}")
    try:
        value: Any = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    nested: dict[str, Any] = {parts[-1].strip(): value}
    for part in reversed(parts[:-1]):
        nested = {part.strip(): nested}
    return nested


def settings_overrides(settings: Sequence[str]) -> dict[str, Any]:
    """Several ``TABLE.KEY=VALUE`` merged into one nested override, later ones winning."""
    out: dict[str, Any] = {}
    for text in settings:
        out = deep_merge(out, parse_setting(text))
    return out


def load_scenario(
    path_or_name: str | Path = "paper",
    controller: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    settings: Sequence[str] = (),
) -> Scenario:
    """Load a scenario from a TOML file, or a built-in one by name.

    Parameters
    ----------
    path_or_name : str or Path
        A built-in name (:data:`BUILTIN_SCENARIOS`) or a path to a TOML file. The
        file builds on the scenario its ``base`` key names (default ``"paper"``).
    controller : {"pid", "fuzzy-pid"}, optional
        Put this controller kind on every channel.
    overrides : mapping, optional
        Nested dict merged into the file's data before validation, e.g.
        ``{"plant": {"load_mass": 0.5}}``.
    settings : sequence of str, optional
        ``"TABLE.KEY=VALUE"`` strings (the command line's ``--set``, :func:`parse_setting`)
        merged last; an error they cause names them.

    Raises
    ------
    ConfigError
        Missing or unreadable file, malformed TOML, or a field that fails validation.
    """
    name = str(path_or_name)
    if name in BUILTIN_SCENARIOS and not Path(name).exists():
        text = resources.files("slungload.data").joinpath(f"{name}.toml").read_text()
        source, folder = f"built-in scenario '{name}'", None
    else:
        path = Path(name)
        source, folder = str(path), str(path.resolve().parent)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ConfigError(
                f"{path}: no such scenario file (built-in names: {', '.join(BUILTIN_SCENARIOS)})"
            ) from None
        except OSError as exc:
            why = exc.strerror or str(exc)
            raise ConfigError(f"{path}: cannot read scenario file: {why}") from None
        except UnicodeDecodeError as exc:
            raise ConfigError(
                f"{path}: cannot read scenario file: not UTF-8 text "
                f"(byte 0x{exc.object[exc.start]:02x} at offset {exc.start})"
            ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: malformed TOML: {exc}") from None
    if not isinstance(data, Mapping):  # pragma: no cover  (tomllib returns a dict)
        raise ConfigError(f"{source}: a scenario must be a table of keys")
    data = resolve_base(data, source, name if folder is None else Path(name).stem)
    for extra in (overrides or {}), settings_overrides(settings):
        if "base" in extra:
            raise ConfigError(
                f"{source}: field 'base' cannot be overridden (it says what the file builds "
                "on; edit the file)"
            )
    if overrides:
        data = deep_merge(data, overrides)
    if settings:
        _validated(data, source, folder)  # the file's own errors name the file alone
        data = deep_merge(data, settings_overrides(settings))
        source = f"{source} with " + " ".join(f"--set {t}" for t in settings)
    scenario = _validated(data, source, folder)
    if controller is not None:
        scenario = scenario.with_controller(controller, source)
    if folder is not None:  # a scenario saved in a results folder: its copied inputs unchanged
        from slungload.sim.scenario.inputs import check_copied_inputs

        check_copied_inputs(Path(name), scenario)
    check_tuner(scenario, source)
    return scenario


_VARIANT_TABLES = ("trajectory",)


def deep_merge(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """Recursively merge ``update`` into a copy of ``base``.

    A ``trajectory`` table whose ``kind`` changes is replaced, not merged: the fields
    of one kind of trajectory mean nothing to another. (Other tables with a ``kind``,
    such as ``controller``, are merged: there ``kind`` is one setting among many.)
    An angle given in one unit replaces the same angle in the other: ``tilt_max_deg``
    in ``update`` drops ``tilt_max`` of ``base``, and ``tilt_max`` drops ``tilt_max_deg``.
    """
    out = dict(base)
    for k, v in update.items():
        other = k.removesuffix("_deg") if k.endswith("_deg") else f"{k}_deg"
        if other in base and other not in update and not isinstance(v, Mapping):
            del out[other]
        old = out.get(k)
        if (
            k in _VARIANT_TABLES
            and isinstance(v, Mapping)
            and isinstance(old, Mapping)
            and "kind" in v
            and v["kind"] != old.get("kind")
        ):
            out[k] = dict(v)
        elif isinstance(v, Mapping) and isinstance(old, Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = v
    return out


HEADER = (
    "# A slungload scenario (docs/scenario.md). Units SI, angles in radians (any angle\n"
    "# key may instead be written NAME_deg, in degrees). Load it with slungload run FILE.\n"
)


def scenario_to_toml(scenario: Scenario, *, tuner: str | None = None) -> str:
    """The scenario as TOML that :func:`load_scenario` reads back to an equal scenario.

    Every key carries a comment with its meaning and unit (from the schema).
    ``tuner`` replaces the ``controller.tuner`` written (a results folder writes the
    path of its own copy, relative to the file: :mod:`slungload.sim.scenario.inputs`).
    """
    # every key is written, so the file builds on nothing: it rereads to this scenario
    # whatever the built-in scenarios become
    data: dict[str, Any] = {"base": NO_BASE, **scenario.to_dict()}
    if tuner is not None:
        data["controller"]["tuner"] = tuner
    elif scenario.controller.tuner != "paper":
        # relative paths are relative to the scenario's folder: write the resolved
        # path, so the copy in a results folder finds the same tuner file
        data["controller"]["tuner"] = str(Path(scenario.tuner_path()).absolute())
    lines = [HEADER.rstrip("\n")]
    _write_table(lines, data, [], Scenario)
    return "\n".join(lines) + "\n"


def _write_table(
    lines: list[str], table: Mapping[str, Any], path: list[str], model: type[BaseModel] | None
) -> None:
    """Append ``table`` (values first, then its sub-tables) with a comment on each key."""
    values = {k: v for k, v in table.items() if not isinstance(v, Mapping)}
    tables = {k: v for k, v in table.items() if isinstance(v, Mapping)}
    if path and values:
        lines.append("")
        lines.append(f"[{'.'.join(path)}]" + _comment(_parent_info(path)))
    for key, value in values.items():
        info = _field_info(model, key)
        note = _comment(info, channel_units(path))
        angles = getattr(model, "angle_fields", ())
        if note and isinstance(value, float) and value != 0 and key in angles:
            unit = unit_of(info).replace("rad", "deg")
            note += f" (= {math.degrees(value):.6g} {unit})"
        lines.append(f"{key} = {_inline(value)}{note}")
    for key, sub in tables.items():
        sub_path = [*path, key]
        sub_model = model_at(Scenario, _tagged(sub_path, sub))
        if not _has_values(sub):
            lines.append("")
            lines.append(f"[{'.'.join(sub_path)}]" + _comment(_parent_info(sub_path)))
        _write_table(lines, sub, sub_path, sub_model)


class _BaseKey:
    """The ``base`` key's meaning, for the comment of written files (not a schema field)."""

    description = 'the scenario this builds on: a built-in name, or "none" (all keys given)'
    json_schema_extra: ClassVar[dict[str, str]] = {}


def _field_info(model: type[BaseModel] | None, key: str) -> Any:
    """The field ``key`` of ``model``, by name or by its alias in files (``class``)."""
    if model is Scenario and key == "base":
        return _BaseKey
    if model is None:
        return None
    fields = model.model_fields
    return fields.get(key) or next((f for f in fields.values() if f.alias == key), None)


def _inline(value: Any) -> str:
    """``value`` as an inline TOML value (arrays on one line; floats exact)."""
    import tomli_w

    if isinstance(value, list | tuple):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return tomli_w.dumps({"v": value}).removeprefix("v = ").rstrip("\n")


def _tagged(path: list[str], table: Mapping[str, Any]) -> list[Any]:
    """``path`` as a pydantic location: a discriminated table is followed by its tag."""
    return [*path, table["kind"]] if path == ["trajectory"] and "kind" in table else path


def _has_values(table: Mapping[str, Any]) -> bool:
    return any(not isinstance(v, Mapping) for v in table.values())


def _parent_info(path: list[str]) -> Any:
    model = model_at(Scenario, path[:-1])
    return model.model_fields.get(path[-1]) if model is not None else None


def channel_units(path: list[str]) -> dict[str, str]:
    """``{"out": ..., "err": ...}`` of the controller channel at ``path`` ({} elsewhere)."""
    if len(path) == 2 and path[0] == "controller" and path[1] in CHANNELS:
        out = "(rad/s^2)" if path[1] in INNER_CHANNELS else "(m/s^2)"
        err = "m" if path[1] in POSITION_CHANNELS else "rad"
        return {"out": out, "err": err}
    return {}


def _comment(info: Any, units: Mapping[str, str] | None = None) -> str:
    """``  # meaning, unit`` of a field (empty if the field is unknown)."""
    if info is None or not info.description:
        return ""
    unit = unit_of(info)
    if units and unit:
        unit = re.sub(r"\b(out|err)\b", lambda m: units[m.group(1)], unit)
    return f"  # {info.description}" + (f", {unit}" if unit and unit != "1" else "")


def saved_scenario_toml(scenario: Any, folder: str | Path) -> tuple[str, dict[str, Any]]:
    """``scenario`` as the TOML a results folder saves: reading the copies of its inputs.

    Copies the files it reads into ``folder/inputs/``
    (:func:`~slungload.sim.scenario.inputs.copy_inputs`) and returns the scenario's text
    pointing at them, with the records for metadata.
    """
    from slungload.sim.scenario.inputs import copy_inputs

    references, records = copy_inputs(scenario, folder)
    return scenario_to_toml(scenario, tuner=references.get("controller.tuner")), records

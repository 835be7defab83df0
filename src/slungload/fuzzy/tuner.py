"""Fuzzy systems described in TOML, and the paper's gain tuner (Che et al.).

The shipped file ``slungload/data/paper_tuner.toml`` is the reference for the
format (it is commented). In short:

``[system]``
    ``name``, ``and_method``, ``or_method``, ``implication``, ``aggregation``,
    ``defuzzification``, ``resolution``, ``centroid_rule`` (all optional,
    defaults as :class:`~slungload.fuzzy.engine.FuzzyEngine`).
``[term_sets.NAME]``
    ``universe = [min, max]`` and ``terms = [{name, mf, params}, ...]``: a set
    family, mapped affinely onto the universe of every variable that uses it.
``[[inputs]]``, ``[[outputs]]``
    ``name``, ``universe``, and ``terms``: either the name of a term set or an
    explicit list ``[{name, mf, params}, ...]`` on the variable's own universe.
``[[rule_tables]]``
    ``output``, ``rows`` (an input), ``columns`` (another input), ``table``: one
    string per row set, one word per column set (``-``: no rule).
``[[rules]]``
    Optional free-form rules: ``if = {e = "NB", ec = "not PS"}``,
    ``then = {dKp = "PB"}``, ``weight`` (default 1), ``connective`` (``and``).
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from slungload.errors import ConfigError, shown
from slungload.fuzzy.engine import FuzzyEngine
from slungload.fuzzy.membership import MembershipFunction, make_mf
from slungload.fuzzy.rules import Rule
from slungload.fuzzy.variables import Term, Variable

__all__ = ["engine_from_dict", "engine_to_dict", "load_engine", "paper_tuner", "save_engine"]

_SYSTEM_KEYS = (
    "name",
    "and_method",
    "or_method",
    "implication",
    "aggregation",
    "defuzzification",
    "resolution",
    "centroid_rule",
    "activation_threshold",
)


def _err(source: str, field: str, msg: str) -> ConfigError:
    return ConfigError(f"{source}: {field}: {msg}")


def _universe(source: str, field: str, value: Any) -> tuple[float, float]:
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        raise _err(source, field, f"must be [min, max] (two numbers), got {shown(value)}")
    lo, hi = float(value[0]), float(value[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and math.isfinite(hi - lo)):
        raise _err(source, field, f"needs finite min, max and width, got {shown(value)}")
    if not lo < hi:
        raise _err(source, field, f"needs min < max, got {shown(value)}")
    return lo, hi


def _name(source: str, field: str, value: Any) -> str:
    if not isinstance(value, str):
        raise _err(source, field, f"must be a string, got {shown(value)}")
    return value


def _terms(source: str, field: str, items: Any) -> list[Term]:
    if not isinstance(items, list) or not items:
        raise _err(source, field, "must be a non-empty list of {name, mf, params}")
    out = []
    for k, item in enumerate(items):
        f = f"{field}[{k}]"
        if not isinstance(item, dict) or set(item) != {"name", "mf", "params"}:
            raise _err(source, f, f"must be {{name, mf, params}}, got {item!r}")
        _name(source, f"{f}.name", item["name"])
        _name(source, f"{f}.mf", item["mf"])
        mf = make_mf(item["mf"], item["params"], where=f"{source}: {f} (set {item['name']!r})")
        try:
            out.append(Term(item["name"], mf))
        except ConfigError as exc:
            raise _err(source, f, str(exc)) from None
    return out


def _variables(source: str, section: str, data: dict, sets: dict) -> list[Variable]:
    items = data.get(section)
    if not isinstance(items, list) or not items:
        raise _err(source, section, "needs at least one [[" + section + "]] table")
    out = []
    for k, item in enumerate(items):
        f = f"{section}[{k}]"
        if not isinstance(item, dict):
            raise _err(source, f, "must be a table")
        extra = set(item) - {"name", "universe", "terms"}
        if extra:
            raise _err(source, f, f"unknown keys {sorted(extra)}; allowed: name, universe, terms")
        name = item.get("name")
        universe = _universe(source, f"{f}.universe", item.get("universe"))
        spec = item.get("terms")
        if isinstance(spec, str):
            if spec not in sets:
                raise _err(
                    source,
                    f"{f}.terms",
                    f"unknown term set {spec!r}; defined: {', '.join(sets) or 'none'}",
                )
            src_u, src_terms = sets[spec]
            try:
                terms = [Term(t.name, t.mf.scaled(src_u, universe)) for t in src_terms]
            except (ConfigError, ArithmeticError) as exc:
                raise _err(
                    source, f"{f}.terms", f"term set {spec!r} scaled to {universe}: {exc}"
                ) from None
        else:
            terms = _terms(source, f"{f}.terms", spec)
        try:
            out.append(Variable(str(name), universe, tuple(terms)))
        except ConfigError as exc:
            raise _err(source, f, str(exc)) from None
    return out


def _index(source: str, field: str, var: Variable, word: Any) -> int:
    neg = False
    w = _name(source, field, word).strip()
    if w.startswith("not "):
        neg, w = True, w[4:].strip()
    if w not in var.term_names:
        raise _err(
            source,
            field,
            f"{var.name!r} has no set {word!r}; sets: {', '.join(var.term_names)}",
        )
    k = var.term_names.index(w) + 1
    return -k if neg else k


def engine_from_dict(data: dict[str, Any], source: str = "<dict>") -> FuzzyEngine:
    """Build a :class:`FuzzyEngine` from the parsed TOML structure described above.

    ``source`` names the file in error messages.
    """
    known = {
        "format",
        "version",
        "system",
        "term_sets",
        "inputs",
        "outputs",
        "rule_tables",
        "rules",
    }
    extra = set(data) - known
    if extra:
        raise _err(source, "top level", f"unknown keys {sorted(extra)}; allowed: {sorted(known)}")
    system = data.get("system", {})
    if not isinstance(system, dict):
        raise _err(source, "system", "must be a table")
    bad = set(system) - set(_SYSTEM_KEYS)
    if bad:
        raise _err(
            source, "system", f"unknown keys {sorted(bad)}; allowed: {', '.join(_SYSTEM_KEYS)}"
        )
    for key, kind in (("term_sets", dict), ("rule_tables", list), ("rules", list)):
        if key in data and not isinstance(data[key], kind):
            what = "a table" if kind is dict else "an array of tables"
            raise _err(source, key, f"must be {what}, got {type(data[key]).__name__}")
    sets: dict[str, tuple[tuple[float, float], list[Term]]] = {}
    for name, spec in data.get("term_sets", {}).items():
        f = f"term_sets.{name}"
        if not isinstance(spec, dict) or set(spec) != {"universe", "terms"}:
            raise _err(source, f, "must have exactly universe and terms")
        sets[name] = (
            _universe(source, f"{f}.universe", spec["universe"]),
            _terms(source, f"{f}.terms", spec["terms"]),
        )
    inputs = _variables(source, "inputs", data, sets)
    outputs = _variables(source, "outputs", data, sets)
    in_by_name = {v.name: (i, v) for i, v in enumerate(inputs)}
    out_by_name = {v.name: (o, v) for o, v in enumerate(outputs)}

    # rules: (antecedent, weight, connective) -> consequent list; cells that share an
    # antecedent across tables become one multi-output rule (as MATLAB writes them).
    merged: dict[tuple, list[int]] = {}
    order: list[tuple] = []

    def add(ante: tuple[int, ...], weight: float, conn: str, o: int, idx: int, field: str) -> None:
        key = (ante, weight, conn)
        if key not in merged:
            merged[key] = [0] * len(outputs)
            order.append(key)
        if merged[key][o] != 0:
            raise _err(
                source,
                field,
                f"a second rule for the same antecedent and output {outputs[o].name!r}",
            )
        merged[key][o] = idx

    for k, tab in enumerate(data.get("rule_tables", [])):
        f = f"rule_tables[{k}]"
        if not isinstance(tab, dict) or set(tab) != {"output", "rows", "columns", "table"}:
            raise _err(source, f, "must have exactly output, rows, columns, table")
        for key in ("output", "rows", "columns"):
            _name(source, f"{f}.{key}", tab[key])
        if tab["output"] not in out_by_name:
            raise _err(
                source,
                f"{f}.output",
                f"unknown output {tab['output']!r}; outputs: {', '.join(out_by_name)}",
            )
        o, ovar = out_by_name[tab["output"]]
        axes = []
        for key in ("rows", "columns"):
            if tab[key] not in in_by_name:
                raise _err(
                    source,
                    f"{f}.{key}",
                    f"unknown input {tab[key]!r}; inputs: {', '.join(in_by_name)}",
                )
            axes.append(in_by_name[tab[key]])
        (ri, rvar), (ci, cvar) = axes
        if ri == ci:
            raise _err(source, f, "rows and columns must be different inputs")
        table = tab["table"]
        if not isinstance(table, list) or len(table) != len(rvar.terms):
            raise _err(
                source, f"{f}.table", f"needs {len(rvar.terms)} rows (one per set of {rvar.name!r})"
            )
        for a, row in enumerate(table):
            cells = row.split() if isinstance(row, str) else None
            if cells is None or len(cells) != len(cvar.terms):
                raise _err(
                    source,
                    f"{f}.table[{a}]",
                    f"needs {len(cvar.terms)} words (one per set of {cvar.name!r}), got {row!r}",
                )
            for b, cell in enumerate(cells):
                if cell == "-":
                    continue
                ante = [0] * len(inputs)
                ante[ri], ante[ci] = a + 1, b + 1
                idx = _index(source, f"{f}.table[{a}] column {b + 1}", ovar, cell)
                add(tuple(ante), 1.0, "and", o, idx, f"{f}.table[{a}]")

    for k, item in enumerate(data.get("rules", [])):
        f = f"rules[{k}]"
        if (
            not isinstance(item, dict)
            or not {"if", "then"} <= set(item)
            or set(item) - {"if", "then", "weight", "connective"}
        ):
            raise _err(
                source,
                f,
                "needs if = {input = set}, then = {output = set}; optional weight, connective",
            )
        for key in ("if", "then"):
            if not isinstance(item[key], dict) or not item[key]:
                raise _err(source, f"{f}.{key}", "must be a non-empty table {variable = set}")
        weight = item.get("weight", 1.0)
        if isinstance(weight, bool) or not isinstance(weight, int | float):
            raise _err(source, f"{f}.weight", f"must be a number in [0, 1], got {weight!r}")
        conn = item.get("connective", "and")
        if conn not in ("and", "or"):
            raise _err(source, f"{f}.connective", f"must be 'and' or 'or', got {conn!r}")
        ante = [0] * len(inputs)
        for name, word in item["if"].items():
            if name not in in_by_name:
                raise _err(source, f"{f}.if", f"unknown input {name!r}")
            i, var = in_by_name[name]
            ante[i] = _index(source, f"{f}.if.{name}", var, word)
        for name, word in item["then"].items():
            if name not in out_by_name:
                raise _err(source, f"{f}.then", f"unknown output {name!r}")
            o, var = out_by_name[name]
            add(
                tuple(ante),
                float(weight),
                conn,
                o,
                _index(source, f"{f}.then.{name}", var, word),
                f,
            )
    if not order:
        raise _err(source, "rules", "no rules: give [[rule_tables]] or [[rules]]")
    try:
        rules = tuple(Rule(key[0], tuple(merged[key]), key[1], key[2]) for key in order)
        return FuzzyEngine(
            inputs=tuple(inputs),
            outputs=tuple(outputs),
            rules=rules,
            **{"name": "fuzzy", **system},
        )
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load_engine(path: str | Path) -> FuzzyEngine:
    """Load a fuzzy system from a TOML file (format of ``paper_tuner.toml``)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not a UTF-8 text file (byte {exc.start})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML: {exc}") from None
    return engine_from_dict(data, source=str(p))


def paper_tuner() -> FuzzyEngine:
    """Return the fuzzy gain tuner of Che et al., section 2.2.

    The shipped ``slungload/data/paper_tuner.toml``: inputs ``e``, ``ec`` on
    [-3, 3]; outputs ``dKp`` on [-3, 3], ``dKi`` on [-0.5, 0.5], ``dKd`` on
    [-5, 5]; seven sets each; 49 rules; min/max Mamdani; centroid on 1001 points.
    A user's tuner file: :func:`load_engine` (TOML) or
    :func:`~slungload.fuzzy.load_tuner` (any reference).

    Returns
    -------
    FuzzyEngine

    """
    ref = resources.files("slungload").joinpath("data", "paper_tuner.toml")
    return engine_from_dict(
        tomllib.loads(ref.read_text(encoding="utf-8")), source="paper_tuner.toml"
    )


def _mf_dict(name: str, mf: MembershipFunction) -> dict[str, Any]:
    return {"name": name, "mf": mf.matlab_name, "params": list(mf.params)}


def engine_to_dict(engine: FuzzyEngine) -> dict[str, Any]:
    """Return the TOML structure of ``engine`` (explicit sets and rules); see engine_from_dict."""

    def var(v: Variable) -> dict[str, Any]:
        return {
            "name": v.name,
            "universe": list(v.universe),
            "terms": [_mf_dict(t.name, t.mf) for t in v.terms],
        }

    def words(vars_: tuple[Variable, ...], idxs: tuple[int, ...]) -> dict[str, str]:
        out = {}
        for v, i in zip(vars_, idxs, strict=True):
            if i:
                out[v.name] = ("not " if i < 0 else "") + v.term_names[abs(i) - 1]
        return out

    return {
        "format": "slungload-fuzzy",
        "version": 1,
        "system": {k: getattr(engine, k) for k in _SYSTEM_KEYS},
        "inputs": [var(v) for v in engine.inputs],
        "outputs": [var(v) for v in engine.outputs],
        "rules": [
            {
                "if": words(engine.inputs, r.antecedent),
                "then": words(engine.outputs, r.consequent),
                "weight": r.weight,
                "connective": r.connective,
            }
            for r in engine.rules
        ],
    }


def save_engine(engine: FuzzyEngine, path: str | Path) -> None:
    """Write ``engine`` as TOML (explicit sets and rules); ``load_engine`` reads it back equal."""
    import tomli_w

    Path(path).write_text(tomli_w.dumps(engine_to_dict(engine)), encoding="utf-8")

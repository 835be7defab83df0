"""Read and write MATLAB Fuzzy Logic Toolbox ``.fis`` files (Mamdani systems).

Supported: ``[System]`` with ``Type='mamdani'``, the operators of
:mod:`slungload.fuzzy.norms` and the defuzzifiers centroid, bisector, mom,
som, lom; ``[InputN]`` / ``[OutputN]`` with the membership functions of
:mod:`slungload.fuzzy.membership`; ``[Rules]`` lines
``i1 i2 ..., o1 o2 ... (weight) : connection`` (0 = don't care, negative =
NOT, connection 1 = AND, 2 = OR). Lines starting with ``%`` or ``#`` are
comments. Anything else (Sugeno systems, custom functions, other membership
functions) raises :class:`slungload.errors.FisError` naming the file and line.

A ``.fis`` file does not store the output resolution or the centroid's
quadrature rule: :func:`read_fis` takes them as arguments (MATLAB itself uses
101 points and the plain sum by default; pass ``resolution=101,
centroid_rule="sum"`` to reproduce ``evalfis``'s defaults).

Numbers are written with Python's shortest round-trip representation, so
``read_fis(write_fis(engine))`` equals ``engine`` exactly.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

from slungload.errors import ConfigError, FisError, shown
from slungload.fuzzy import norms
from slungload.fuzzy.engine import FuzzyEngine
from slungload.fuzzy.membership import make_mf
from slungload.fuzzy.rules import Rule
from slungload.fuzzy.variables import Term, Variable

__all__ = ["fis_text", "read_fis", "write_fis"]

_SECTION = re.compile(r"^\[(System|Input(\d+)|Output(\d+)|Rules)\]$")
_KEYVAL = re.compile(r"^(\w+)\s*=\s*(.*)$")
_MF = re.compile(r"^'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]$")
_RULE = re.compile(r"^([^,(]*),([^(]*)\(([^)]*)\)\s*:\s*(\S+)$")
_IGNORED_SYSTEM_KEYS = {"Version", "DisableStructuralChecks"}

MAX_VARIABLES = 64
"""Largest ``NumInputs`` or ``NumOutputs`` read (checked before anything is built)."""
MAX_SETS = 100
"""Largest ``NumMFs`` of a variable read."""
MAX_RULES = 10_000
"""Largest ``NumRules`` (and number of rule lines) read."""


def _num(token: str) -> float:
    return float(token)


def _int(token: str, what: str) -> int:
    v = float(token)
    if not math.isfinite(v) or v != int(v):
        raise ValueError(f"{what} must be an integer, got {shown(token)}")
    return int(v)


def _count(token: str, what: str, most: int) -> int:
    """A count such as ``NumMFs``: a whole number in ``0..most``, checked before any use."""
    n = _int(token, what)
    if not 0 <= n <= most:
        raise ValueError(f"{what} must be between 0 and {most}, got {shown(token)}")
    return n


def _string(value: str) -> str:
    if len(value) >= 2 and value[0] == value[-1] == "'":
        return value[1:-1]
    raise ValueError(f"expected a quoted string '...', got {shown(value)}")


def _vector(value: str) -> list[float]:
    v = value.strip()
    if not (v.startswith("[") and v.endswith("]")):
        raise ValueError(f"expected a vector [a b ...], got {shown(value)}")
    return [_num(t) for t in v[1:-1].replace(",", " ").split()]


def read_fis(
    path: str | Path,
    *,
    resolution: int = 1001,
    centroid_rule: str = "trapezoid",
    activation_threshold: float = 0.0,
) -> FuzzyEngine:
    """Read a Mamdani ``.fis`` file.

    Parameters
    ----------
    path : str or Path
        The file.
    resolution : int
        Output discretisation of the engine (not stored in ``.fis``).
    centroid_rule : {"trapezoid", "sum", "midpoint"}
        Quadrature of the centroid (not stored in ``.fis``).
    activation_threshold : float
        Rules firing below this do not fire (not stored in ``.fis``).

    Raises
    ------
    FisError
        Malformed or unsupported content; the message names the file and line.

    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise FisError(f"{p}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise FisError(f"{p}: not a text file") from None
    options = {
        "resolution": resolution,
        "centroid_rule": centroid_rule,
        "activation_threshold": activation_threshold,
    }
    return _parse(text, str(p), options)


def _parse(text: str, src: str, options: dict[str, Any]) -> FuzzyEngine:
    system: dict[str, tuple[int, str]] = {}
    variables: dict[tuple[str, int], dict] = {}
    rule_lines: list[tuple[int, str]] = []
    section: str | None = None
    current: dict | None = None
    seen_sections: dict[str, tuple[int]] = {}

    def fail(lineno: int, msg: str) -> FisError:
        return FisError(f"{src}:{lineno}: {msg}")

    def once(seen: dict, key: Any, lineno: int, where: str, label: str) -> None:
        # MATLAB takes the last of two equal keys; a file that says two things is refused
        if key in seen:
            raise fail(lineno, f"{where}: {label} appears twice (first at line {seen[key][0]})")

    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line[0] in "%#":
            continue
        m = _SECTION.match(line)
        if m:
            name = m.group(1)
            if name in ("System", "Rules"):
                once(seen_sections, name, lineno, f"[{name}]", "the section")
                seen_sections[name] = (lineno,)
                section, current = name, None
            else:
                kind = "input" if m.group(2) else "output"
                idx = int(m.group(2) or m.group(3))
                if (kind, idx) in variables:
                    raise fail(lineno, f"section [{name}] appears twice")
                current = {"line": lineno, "mfs": {}, "keys": {}, "head": name}
                variables[(kind, idx)] = current
                section = kind
            continue
        if line.startswith("["):
            raise fail(
                lineno, f"unknown section {line}; allowed: [System], [InputN], [OutputN], [Rules]"
            )
        if section is None:
            raise fail(lineno, "content before the [System] section")
        if section == "Rules":
            rule_lines.append((lineno, line))
            continue
        m = _KEYVAL.match(line)
        if not m:
            raise fail(lineno, f"expected key=value, got {shown(line)}")
        key, value = m.group(1), m.group(2).strip()
        if section == "System":
            once(system, key, lineno, "[System]", f"key {key!r}")
            system[key] = (lineno, value)
            continue
        assert current is not None
        head = f"[{current['head']}]"
        mfm = re.fullmatch(r"MF(\d+)", key)
        if mfm:
            mm = _MF.match(value)
            if not mm:
                raise fail(lineno, f"expected MFk='name':'type',[params], got {shown(line)}")
            k = int(mfm.group(1))
            once(current["mfs"], k, lineno, head, f"key {key!r}")
            current["mfs"][k] = (lineno, mm.group(1), mm.group(2), mm.group(3))
        elif key in ("Name", "Range", "NumMFs"):
            once(current["keys"], key, lineno, head, f"key {key!r}")
            current["keys"][key] = (lineno, value)
        else:
            raise fail(
                lineno,
                f"unknown key {key!r} in a variable section; allowed: Name, Range, NumMFs, MFk",
            )

    # ---- [System]
    def sys_get(key: str, default: str | None = None) -> tuple[int, str]:
        if key not in system:
            if default is None:
                raise FisError(f"{src}: [System] lacks {key}")
            return (0, default)
        return system[key]

    allowed_sys = {
        "Name",
        "Type",
        "NumInputs",
        "NumOutputs",
        "NumRules",
        "AndMethod",
        "OrMethod",
        "ImpMethod",
        "AggMethod",
        "DefuzzMethod",
    } | _IGNORED_SYSTEM_KEYS
    for key, (lineno, _) in system.items():
        if key not in allowed_sys:
            raise fail(lineno, f"unknown [System] key {key!r}")
    try:
        ln, v = sys_get("Type")
        typ = _string(v)
        if typ.lower() != "mamdani":
            raise fail(ln, f"Type={typ!r} is not supported; only 'mamdani'")
        ln, v = sys_get("Name", "'fis'")
        name = _string(v)
        methods: dict[str, Any] = {}
        for key, field, table in (
            ("AndMethod", "and_method", norms.AND_METHODS),
            ("OrMethod", "or_method", norms.OR_METHODS),
            ("ImpMethod", "implication", norms.IMPLICATION),
            ("AggMethod", "aggregation", norms.AGGREGATION),
            ("DefuzzMethod", "defuzzification", norms.DEFUZZIFIERS),
        ):
            ln, v = sys_get(key)
            s = _string(v)
            if s not in table:
                raise fail(ln, f"{key}={s!r} is not supported; allowed: {', '.join(table)}")
            methods[field] = s
        counts = {}
        for key, most in (
            ("NumInputs", MAX_VARIABLES),
            ("NumOutputs", MAX_VARIABLES),
            ("NumRules", MAX_RULES),
        ):
            ln, v = sys_get(key)
            counts[key] = _count(v, key, most)
    except ValueError as exc:
        if isinstance(exc, FisError):
            raise
        raise fail(ln, str(exc)) from None

    # ---- variables
    def build(kind: str, n: int) -> list[Variable]:
        out = []
        for i in range(1, n + 1):
            if (kind, i) not in variables:
                raise FisError(
                    f"{src}: Num{kind.title()}s={n} but there is no [{kind.title()}{i}] section"
                )
            sec = variables[(kind, i)]
            head = f"[{kind.title()}{i}]"
            keys = sec["keys"]
            for k in ("Name", "Range", "NumMFs"):
                if k not in keys:
                    raise fail(sec["line"], f"{head} lacks {k}")
            ln = keys["Name"][0]
            try:
                vname = _string(keys["Name"][1])
                ln = keys["Range"][0]
                rng = _vector(keys["Range"][1])
                if len(rng) != 2:
                    raise ValueError(f"Range must be [min max], got {keys['Range'][1]}")
                ln = keys["NumMFs"][0]
                nmf = _count(keys["NumMFs"][1], "NumMFs", MAX_SETS)
            except ValueError as exc:
                raise fail(ln, str(exc)) from None
            if sorted(sec["mfs"]) != list(range(1, nmf + 1)):
                raise fail(ln, f"{head} NumMFs={nmf} but defines MF{sorted(sec['mfs'])}")
            terms = []
            for j in range(1, nmf + 1):
                mln, tname, ttype, tpar = sec["mfs"][j]
                try:
                    params = [_num(t) for t in tpar.replace(",", " ").split()]
                    mf = make_mf(ttype, params, where=f"{head} set {tname!r}")
                    terms.append(Term(tname, mf))
                except (ValueError, ConfigError) as exc:
                    raise fail(mln, str(exc)) from None
            try:
                out.append(Variable(vname, (rng[0], rng[1]), tuple(terms)))
            except ConfigError as exc:
                raise fail(sec["line"], f"{head}: {exc}") from None
        extra = sorted(i for (k, i) in variables if k == kind and i > n)
        if extra:
            raise fail(
                variables[(kind, extra[0])]["line"],
                f"[{kind.title()}{extra[0]}] but Num{kind.title()}s={n}",
            )
        return out

    inputs = build("input", counts["NumInputs"])
    outputs = build("output", counts["NumOutputs"])

    # ---- rules
    if len(rule_lines) > MAX_RULES:
        raise fail(rule_lines[MAX_RULES][0], f"more than {MAX_RULES} rules")
    rules = []
    for lineno, line in rule_lines:
        m = _RULE.match(line)
        if not m:
            raise fail(lineno, f"expected 'i1 i2 ..., o1 o2 ... (weight) : 1|2', got {shown(line)}")
        try:
            ante = [_int(t, "a set index") for t in m.group(1).split()]
            cons = [_int(t, "a set index") for t in m.group(2).split()]
            weight = _num(m.group(3))
            conn = _int(m.group(4), "the connection")
        except ValueError as exc:
            raise fail(lineno, str(exc)) from None
        if len(ante) != len(inputs) or len(cons) != len(outputs):
            raise fail(
                lineno,
                f"needs {len(inputs)} input and {len(outputs)} output indices, "
                f"got {len(ante)} and {len(cons)}",
            )
        if conn not in (1, 2):
            raise fail(lineno, f"connection must be 1 (AND) or 2 (OR), got {conn}")
        for var, idx in zip((*inputs, *outputs), (*ante, *cons), strict=True):
            if abs(idx) > len(var.terms):
                raise fail(
                    lineno, f"index {idx} out of range for {var.name!r} (1..{len(var.terms)})"
                )
        try:
            rules.append(Rule(tuple(ante), tuple(cons), weight, "and" if conn == 1 else "or"))
        except ConfigError as exc:
            raise fail(lineno, str(exc)) from None
    if len(rules) != counts["NumRules"]:
        raise fail(
            system["NumRules"][0],
            f"NumRules={counts['NumRules']} but [Rules] has {len(rules)} rules",
        )
    try:
        return FuzzyEngine(
            name=name,
            inputs=tuple(inputs),
            outputs=tuple(outputs),
            rules=tuple(rules),
            **options,
            **methods,
        )
    except ConfigError as exc:
        raise FisError(f"{src}: {exc}") from None


def _fmt(v: float) -> str:
    s = repr(float(v))
    return s[:-2] if s.endswith(".0") else s


def _quoted(s: str, what: str) -> str:
    if "'" in s or "\n" in s:
        raise FisError(f"cannot write {what} {s!r} to .fis: it contains a quote or a newline")
    return f"'{s}'"


def fis_text(engine: FuzzyEngine) -> str:
    """Return the ``.fis`` text of ``engine`` (see :func:`write_fis`)."""
    lines = [
        "[System]",
        f"Name={_quoted(engine.name, 'the name')}",
        "Type='mamdani'",
        "Version=2.0",
        f"NumInputs={len(engine.inputs)}",
        f"NumOutputs={len(engine.outputs)}",
        f"NumRules={len(engine.rules)}",
        f"AndMethod='{engine.and_method}'",
        f"OrMethod='{engine.or_method}'",
        f"ImpMethod='{engine.implication}'",
        f"AggMethod='{engine.aggregation}'",
        f"DefuzzMethod='{engine.defuzzification}'",
    ]
    for kind, variables in (("Input", engine.inputs), ("Output", engine.outputs)):
        for i, var in enumerate(variables, start=1):
            lines += [
                "",
                f"[{kind}{i}]",
                f"Name={_quoted(var.name, 'variable name')}",
                f"Range=[{_fmt(var.universe[0])} {_fmt(var.universe[1])}]",
                f"NumMFs={len(var.terms)}",
            ]
            for k, t in enumerate(var.terms, start=1):
                params = " ".join(_fmt(v) for v in t.mf.params)
                lines.append(f"MF{k}={_quoted(t.name, 'set name')}:'{t.mf.matlab_name}',[{params}]")
    lines += ["", "[Rules]"]
    for r in engine.rules:
        ante = " ".join(str(i) for i in r.antecedent)
        cons = " ".join(str(i) for i in r.consequent)
        lines.append(f"{ante}, {cons} ({_fmt(r.weight)}) : {1 if r.connective == 'and' else 2}")
    return "\n".join(lines) + "\n"


def write_fis(engine: FuzzyEngine, path: str | Path) -> None:
    """Write ``engine`` as a MATLAB ``.fis`` file (resolution and centroid rule are not stored)."""
    Path(path).write_text(fis_text(engine), encoding="utf-8")

"""The Mamdani fuzzy inference engine: immutable, vectorised, with a compiled twin."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload.errors import ConfigError, InputError, shown
from slungload.fuzzy import norms
from slungload.fuzzy.compiled import PackedEngine, evaluate_batch, pack_tables
from slungload.fuzzy.defuzzify import defuzzify, quadrature_weights
from slungload.fuzzy.rules import Rule
from slungload.fuzzy.variables import Variable, output_grid

__all__ = ["FuzzyEngine"]

_CHUNK = 2048  # points per numpy block: bounds memory at (chunk, resolution) arrays
MAX_RESOLUTION = 100_001  # output grid points; the packed engine holds ~28 rows of each


def _check_choice(field: str, value: str, allowed: Sequence[str]) -> None:
    if value not in allowed:
        raise ConfigError(f"{field} must be one of {', '.join(allowed)}; got {shown(value)}")


@dataclass(frozen=True)
class FuzzyEngine:
    """A Mamdani fuzzy inference system.

    Parameters
    ----------
    name : str
        A label (MATLAB's ``Name``).
    inputs, outputs : tuple of Variable
        Input and output linguistic variables, in order.
    rules : tuple of Rule
        The rule base; each rule has one antecedent entry per input and one
        consequent entry per output.
    and_method : {"min", "prod"}
    or_method : {"max", "probor"}
    implication : {"min", "prod"}
    aggregation : {"max", "sum", "probor"}
    defuzzification : {"centroid", "bisector", "mom", "som", "lom"}
    resolution : int
        Number of points of each output universe's discretisation (default 1001;
        3 to ``MAX_RESOLUTION`` = 100001).
    activation_threshold : float
        Rules whose firing strength is below this value do not fire (default 0:
        every rule with a positive strength fires). fuzzylite uses 1e-6 (its
        ``macheps``); set it to reproduce fuzzylite exactly.
    centroid_rule : {"trapezoid", "sum", "midpoint", "exact"}
        How the centroid integrals are discretised: ``"trapezoid"`` (default;
        ``resolution`` points including both ends, ends weighted 1/2),
        ``"sum"`` (same points, plain sum: MATLAB and simpful),
        ``"midpoint"`` (``resolution`` cell centres: fuzzylite) or ``"exact"``
        (the integrals of the piecewise-linear aggregated set in closed form;
        needs triangular/trapezoidal output sets, max or sum aggregation and
        centroid defuzzification, and runs in the compiled backend only). The
        other defuzzifiers use the grid of ``"trapezoid"``.

    Notes
    -----
    Crisp inputs are clipped to their universe before fuzzification. An
    output for which no rule fires (or whose aggregated set is zero on the
    whole grid) takes the middle of its universe, as in MATLAB.

    The firing strength of a rule is ``weight * AND/OR(clauses)``; a clause
    "x is not A" has degree ``1 - mu_A(x)``. The aggregated output set is
    ``AGG_r IMP(w_r, mu_{A_r}(z))`` over the rules ``r`` that name the output.

    """

    name: str
    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    rules: tuple[Rule, ...]
    and_method: str = "min"
    or_method: str = "max"
    implication: str = "min"
    aggregation: str = "max"
    defuzzification: str = "centroid"
    resolution: int = 1001
    centroid_rule: str = "trapezoid"
    activation_threshold: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or "\n" in self.name:
            raise ConfigError(f"the engine name must be a one-line string, got {self.name!r}")
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "rules", tuple(self.rules))
        _check_choice("and_method", self.and_method, tuple(norms.AND_METHODS))
        _check_choice("or_method", self.or_method, tuple(norms.OR_METHODS))
        _check_choice("implication", self.implication, tuple(norms.IMPLICATION))
        _check_choice("aggregation", self.aggregation, tuple(norms.AGGREGATION))
        _check_choice("defuzzification", self.defuzzification, norms.DEFUZZIFIERS)
        _check_choice("centroid_rule", self.centroid_rule, norms.CENTROID_RULES)
        if isinstance(self.resolution, bool) or not isinstance(self.resolution, int | np.integer):
            raise ConfigError(f"resolution must be an integer, got {self.resolution!r}")
        if not 3 <= self.resolution <= MAX_RESOLUTION:
            raise ConfigError(
                f"resolution must be from 3 to {MAX_RESOLUTION} points, got {self.resolution}"
            )
        object.__setattr__(self, "resolution", int(self.resolution))
        thr = self.activation_threshold
        if isinstance(thr, bool) or not isinstance(thr, int | float) or not 0.0 <= thr < 1.0:
            raise ConfigError(f"activation_threshold must be in [0, 1), got {thr!r}")
        object.__setattr__(self, "activation_threshold", float(thr))
        if not self.inputs or not self.outputs:
            raise ConfigError("a fuzzy engine needs at least one input and one output")
        names = [v.name for v in (*self.inputs, *self.outputs)]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ConfigError(f"duplicate variable names {sorted(dup)}")
        if not self.rules:
            raise ConfigError("a fuzzy engine needs at least one rule")
        if self.centroid_rule == "exact":
            kinds = {t.mf.matlab_name for v in self.outputs for t in v.terms}
            if not kinds <= {"trimf", "trapmf"} or self.aggregation == "probor":
                raise ConfigError(
                    "centroid_rule 'exact' needs triangular or trapezoidal output sets and max "
                    f"or sum aggregation; got sets {sorted(kinds)}, aggregation "
                    f"{self.aggregation!r}"
                )
            if self.defuzzification != "centroid":
                raise ConfigError("centroid_rule 'exact' applies to centroid defuzzification")
        for k, rule in enumerate(self.rules, start=1):
            self._check_rule(k, rule)

    def _check_rule(self, k: int, rule: Rule) -> None:
        if len(rule.antecedent) != len(self.inputs) or len(rule.consequent) != len(self.outputs):
            raise ConfigError(
                f"rule {k}: needs {len(self.inputs)} antecedent and {len(self.outputs)} "
                f"consequent entries, got {len(rule.antecedent)} and {len(rule.consequent)}"
            )
        for var, idx in zip(
            (*self.inputs, *self.outputs), (*rule.antecedent, *rule.consequent), strict=True
        ):
            if abs(idx) > len(var.terms):
                raise ConfigError(
                    f"rule {k}: set index {idx} of {var.name!r} is out of range "
                    f"(1..{len(var.terms)}, 0 = none, negative = not)"
                )

    # ------------------------------------------------------------------ names
    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the inputs, in order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the outputs, in order."""
        return tuple(v.name for v in self.outputs)

    @property
    def input_universes(self) -> tuple[tuple[float, float], ...]:
        """``(min, max)`` of each input."""
        return tuple(v.universe for v in self.inputs)

    @property
    def output_universes(self) -> tuple[tuple[float, float], ...]:
        """``(min, max)`` of each output."""
        return tuple(v.universe for v in self.outputs)

    def variable(self, name: str) -> Variable:
        """Return the input or output variable called ``name``."""
        for v in (*self.inputs, *self.outputs):
            if v.name == name:
                return v
        raise KeyError(
            f"no variable {name!r}; variables: {', '.join(self.input_names)}, "
            f"{', '.join(self.output_names)}"
        )

    # ---------------------------------------------------------- discretisation
    @cached_property
    def output_grids(self) -> tuple[NDArray[np.float64], ...]:
        """The discretisation points of each output universe, shape ``(resolution,)``."""
        return tuple(
            output_grid(v.universe, self.resolution, self.centroid_rule) for v in self.outputs
        )

    @cached_property
    def _quadrature(self) -> NDArray[np.float64]:
        return quadrature_weights(self.resolution, self.centroid_rule)

    @cached_property
    def _sampled_outputs(self) -> tuple[NDArray[np.float64], ...]:
        """Each output's sets sampled on its grid: shape ``(n_terms, resolution)``."""
        return tuple(
            np.stack([t.mf(z) for t in v.terms])
            for v, z in zip(self.outputs, self.output_grids, strict=True)
        )

    # -------------------------------------------------------------- evaluation
    def _as_matrix(self, inputs: Mapping[str, ArrayLike] | Sequence[ArrayLike] | ArrayLike):
        if isinstance(inputs, Mapping):
            unknown = set(inputs) - set(self.input_names)
            missing = [n for n in self.input_names if n not in inputs]
            if unknown or missing:
                raise InputError(
                    f"inputs must be exactly {list(self.input_names)}; "
                    f"missing {missing}, unknown {sorted(unknown)}"
                )
            values = [inputs[n] for n in self.input_names]
        else:
            values = list(inputs)  # type: ignore[arg-type]
            if len(values) != len(self.inputs):
                raise InputError(
                    f"expected {len(self.inputs)} inputs {list(self.input_names)}, "
                    f"got {len(values)}"
                )
        arrays = np.broadcast_arrays(*[np.asarray(v, dtype=np.float64) for v in values])
        shape = arrays[0].shape
        x = (
            np.stack([a.ravel() for a in arrays], axis=1)
            if arrays[0].size
            else np.empty((0, len(values)))
        )
        if not np.all(np.isfinite(x)):
            bad = [
                n
                for n, a in zip(self.input_names, arrays, strict=True)
                if not np.all(np.isfinite(a))
            ]
            raise InputError(f"inputs {bad} contain NaN or infinite values")
        return np.ascontiguousarray(x), shape

    def evaluate(
        self,
        inputs: Mapping[str, ArrayLike] | Sequence[ArrayLike],
        *,
        backend: str = "compiled",
    ) -> dict[str, NDArray[np.float64]]:
        """Evaluate the system at one or many points.

        Parameters
        ----------
        inputs : mapping or sequence
            Either ``{name: value}`` with every input name, or a sequence of values
            in :attr:`input_names` order. Each value is a scalar or an array;
            they are broadcast together (equal shapes in the usual case).
        backend : {"compiled", "numpy"}
            ``"compiled"`` (default) runs the numba kernel over the points;
            ``"numpy"`` is an independent pure-numpy implementation, vectorised
            over the points, used as a cross-check (not for ``centroid_rule="exact"``).
            Both compute the full inference at every point (no lookup table, no
            interpolation).

        Returns
        -------
        dict of str to ndarray
            One array per output, shape of the broadcast inputs (0-d for scalars).

        Raises
        ------
        InputError
            Wrong input names or count, or non-finite values.

        """
        x, shape = self._as_matrix(inputs)
        if backend == "compiled":
            y = np.empty((x.shape[0], len(self.outputs)))
            evaluate_batch(self.compiled(), x, y)
        elif backend == "numpy":
            if self.centroid_rule == "exact":
                raise InputError("centroid_rule 'exact' runs in the compiled backend only")
            y = np.empty((x.shape[0], len(self.outputs)))
            for start in range(0, x.shape[0], _CHUNK):
                y[start : start + _CHUNK] = self._evaluate_numpy(x[start : start + _CHUNK])
        else:
            raise InputError(f"backend must be 'compiled' or 'numpy', got {backend!r}")
        return {
            name: np.ascontiguousarray(y[:, k]).reshape(shape)
            for k, name in enumerate(self.output_names)
        }

    def firing_strengths(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the firing strength of every rule at points ``x`` (N, n_inputs): (N, n_rules)."""
        mus = [var.fuzzify(x[:, i]) for i, var in enumerate(self.inputs)]
        and_op = norms.AND_METHODS[self.and_method]
        or_op = norms.OR_METHODS[self.or_method]
        w = np.empty((x.shape[0], len(self.rules)))
        for r, rule in enumerate(self.rules):
            op = and_op if rule.connective == "and" else or_op
            acc = None
            for i, idx in enumerate(rule.antecedent):
                if idx == 0:
                    continue
                deg = mus[i][:, abs(idx) - 1]
                if idx < 0:
                    deg = 1.0 - deg
                acc = deg if acc is None else op(acc, deg)
            # a rule with no input term fires fully (it is refused when built, see Rule)
            w[:, r] = rule.weight * (1.0 if acc is None else acc)
        if self.activation_threshold > 0.0:
            w[w < self.activation_threshold] = 0.0
        return w

    def aggregated(self, x: NDArray[np.float64], output: int) -> NDArray[np.float64]:
        """Return the aggregated set of output ``output`` on its grid at points ``x``: (N, R)."""
        w = self.firing_strengths(x)
        return self._aggregate(w, output)

    def _aggregate(self, w: NDArray[np.float64], o: int) -> NDArray[np.float64]:
        m = self._sampled_outputs[o]
        imp = norms.IMPLICATION[self.implication]
        agg = norms.AGGREGATION[self.aggregation]
        acc = np.zeros((w.shape[0], self.resolution))
        if self.aggregation == "max":
            # max_r IMP(w_r, mu) = IMP(max_r w_r, mu) for a monotone IMP: one pass per set.
            groups: dict[int, list[int]] = {}
            for r, rule in enumerate(self.rules):
                if rule.consequent[o] != 0:
                    groups.setdefault(rule.consequent[o], []).append(r)
            for idx, rs in groups.items():
                mk = m[idx - 1] if idx > 0 else 1.0 - m[-idx - 1]
                wk = w[:, rs].max(axis=1)
                np.maximum(acc, imp(wk[:, None], mk[None, :]), out=acc)
        else:  # rule by rule, in order (the compiled kernel sums in the same order)
            for r, rule in enumerate(self.rules):
                idx = rule.consequent[o]
                if idx != 0:
                    mk = m[idx - 1] if idx > 0 else 1.0 - m[-idx - 1]
                    acc = agg(acc, imp(w[:, r][:, None], mk[None, :]))
        return acc

    def _evaluate_numpy(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        w = self.firing_strengths(x)
        out = np.empty((x.shape[0], len(self.outputs)))
        for o, var in enumerate(self.outputs):
            acc = self._aggregate(w, o)
            default = 0.5 * (var.universe[0] + var.universe[1])
            out[:, o] = defuzzify(
                self.defuzzification, self.output_grids[o], acc, self._quadrature, default
            )
        return out

    # ---------------------------------------------------------------- compiled
    def compiled(self) -> PackedEngine:
        """Return the engine packed into arrays for :func:`slungload.fuzzy.evaluate_packed`.

        The result is cached on the engine and shared by everything that uses it, so
        its arrays are read-only.
        See :mod:`slungload.fuzzy.compiled` for how a numba loop calls it.
        """
        return self._packed

    @cached_property
    def _packed(self) -> PackedEngine:
        packed = _pack(self)
        for array in packed:
            array.flags.writeable = False
        return packed

    # --------------------------------------------------------------- utilities
    def replace(self, **changes: Any) -> FuzzyEngine:
        """Return a copy with some fields changed (e.g. ``resolution=101``)."""
        from dataclasses import replace

        return replace(self, **changes)


def _pack(engine: FuzzyEngine) -> PackedEngine:
    """Pack ``engine`` into arrays for the compiled evaluator (layout: ``pack_tables``)."""
    n_in, n_out, R = len(engine.inputs), len(engine.outputs), engine.resolution
    in_start = np.zeros(n_in + 1, dtype=np.int64)
    codes, pars = [], []
    for i, var in enumerate(engine.inputs):
        in_start[i + 1] = in_start[i] + len(var.terms)
        for t in var.terms:
            codes.append(t.mf.code)
            p = list(t.mf.params) + [0.0] * (4 - len(t.mf.params))
            pars.append(p)
    n_rules = len(engine.rules)
    ante = np.full((n_rules, n_in), -1, dtype=np.int64)
    ante_not = np.zeros((n_rules, n_in), dtype=np.int64)
    cons = np.full((n_rules, n_out), -1, dtype=np.int64)
    max_terms = max(len(v.terms) for v in engine.outputs)
    for r, rule in enumerate(engine.rules):
        for i, idx in enumerate(rule.antecedent):
            if idx != 0:
                ante[r, i] = in_start[i] + abs(idx) - 1
                ante_not[r, i] = int(idx < 0)
        for o, idx in enumerate(rule.consequent):
            if idx != 0:
                cons[r, o] = abs(idx) - 1 + (max_terms if idx < 0 else 0)
    out_code = np.full((n_out, max_terms), -1, dtype=np.int64)
    out_par = np.zeros((n_out, max_terms, 4))
    for o, var in enumerate(engine.outputs):
        for k, t in enumerate(var.terms):
            out_code[o, k] = t.mf.code
            out_par[o, k, : len(t.mf.params)] = t.mf.params
    out_mf = np.zeros((n_out, 2 * max_terms, R))
    slot_lo = np.zeros((n_out, 2 * max_terms), dtype=np.int64)
    slot_hi = np.zeros((n_out, 2 * max_terms), dtype=np.int64)
    for o, sampled in enumerate(engine._sampled_outputs):
        for k in range(sampled.shape[0]):
            for s, row in ((k, sampled[k]), (max_terms + k, 1.0 - sampled[k])):
                out_mf[o, s] = row
                nz = np.flatnonzero(row)
                if nz.size:
                    slot_lo[o, s], slot_hi[o, s] = nz[0], nz[-1] + 1
    counts = {
        "N_IN": n_in,
        "N_OUT": n_out,
        "RES": R,
        "AND": norms.method_code("and", engine.and_method),
        "OR": norms.method_code("or", engine.or_method),
        "IMP": norms.method_code("implication", engine.implication),
        "AGG": norms.method_code("aggregation", engine.aggregation),
        "DEFUZZ": norms.method_code("defuzzification", engine.defuzzification),
        "EXACT": int(engine.centroid_rule == "exact"),
        "N_RULES": n_rules,
        "N_SLOTS": 2 * max_terms,
        "MAX_TERMS": max_terms,
    }
    ints = {
        "IN_START": in_start,
        "MF_CODE": np.array(codes, dtype=np.int64),
        "ANTE": ante,
        "ANTE_NOT": ante_not,
        "RULE_OR": np.array([int(r.connective == "or") for r in engine.rules]),
        "CONS": cons,
        "SLOT_LO": slot_lo,
        "SLOT_HI": slot_hi,
        "SLOT_ORDER": np.argsort(slot_lo - slot_hi, axis=1, kind="stable"),
        "OUT_CODE": out_code,
    }
    reals = {
        "IN_LO": np.array([v.universe[0] for v in engine.inputs]),
        "IN_HI": np.array([v.universe[1] for v in engine.inputs]),
        "MF_PAR": np.array(pars, dtype=np.float64).reshape(-1, 4),
        "WEIGHT": np.array([r.weight for r in engine.rules]),
        "THRESHOLD": np.array([engine.activation_threshold]),
        "DEFAULT": np.array([0.5 * (v.universe[0] + v.universe[1]) for v in engine.outputs]),
        "QUAD": engine._quadrature,
        "OUT_PAR": out_par,
    }
    return pack_tables(counts, ints, reals, out_mf, np.stack(engine.output_grids))

"""Compiled (numba) evaluation of a :class:`~slungload.fuzzy.engine.FuzzyEngine`.

:meth:`FuzzyEngine.compiled` packs an engine into a :class:`PackedEngine`, a
named tuple of read-only numpy arrays (numba passes it to ``@njit`` code as one
argument). :func:`evaluate_packed` evaluates one point of a two-input engine
(such as the gain tuner) and writes the outputs into a caller-owned array, so a
compiled closed loop calls it with no Python in the way::

    import numpy as np
    from numba import njit
    from slungload.fuzzy import evaluate_packed, paper_tuner

    packed = paper_tuner().compiled()      # once, in Python

    @njit(cache=True)
    def loop(packed, es, ecs):
        out = np.empty(3)                  # dKp, dKi, dKd (engine.output_names order)
        total = 0.0
        for k in range(es.size):
            evaluate_packed(packed, es[k], ecs[k], out)
            total += out[0]
        return total

    loop(packed, np.zeros(10), np.zeros(10))

Inputs are clipped to their universes, exactly as in ``engine.evaluate``; the
numbers are those of ``engine.evaluate`` (same grid, same sums) up to
floating-point reassociation of the centroid sums (about 1e-15 relative).
:func:`evaluate_packed_n` takes an input vector instead, for any number of
inputs. Both allocate only small scratch arrays; :func:`evaluate_batch` is the
loop over many points used by ``engine.evaluate``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from slungload._jit import njit
from slungload.fuzzy import membership as M

__all__ = [
    "EngineScratch",
    "PackedEngine",
    "engine_scratch",
    "evaluate_batch",
    "evaluate_packed",
    "evaluate_packed_n",
    "evaluate_packed_with",
]


class PackedEngine(NamedTuple):
    """A fuzzy engine as flat arrays (read-only by convention).

    ``meta`` = [n_inputs, n_outputs, resolution, and, or, implication,
    aggregation, defuzzification] as integer codes (see ``norms.method_code``).
    Input sets: ``mf_code`` (T,), ``mf_par`` (T, 4), input ``i`` owns sets
    ``in_start[i]:in_start[i+1]``. Rules: ``ante`` (n_rules, n_inputs) global
    set index or -1, ``ante_not`` (0/1), ``rule_or`` (0/1), ``weight``;
    ``cons`` (n_rules, n_outputs) slot index or -1. Output slot ``s`` of output
    ``o`` is a set (or its complement) sampled on the grid: ``out_mf[o, s]``,
    nonzero only on ``slot_lo[o, s]:slot_hi[o, s]``. ``out_z`` (n_outputs, R) are
    the grids, ``quad`` (R,) the quadrature weights, ``default`` the value when
    nothing fires, ``threshold`` (1,) the activation threshold. ``meta[8]`` is 1 for
    the exact centroid, which evaluates the output sets from ``out_code`` and
    ``out_par`` (n_outputs, n_sets[, 4]) instead of the samples.
    """

    meta: np.ndarray
    in_lo: np.ndarray
    in_hi: np.ndarray
    in_start: np.ndarray
    mf_code: np.ndarray
    mf_par: np.ndarray
    ante: np.ndarray
    ante_not: np.ndarray
    rule_or: np.ndarray
    weight: np.ndarray
    cons: np.ndarray
    n_slots: np.ndarray
    out_mf: np.ndarray
    slot_lo: np.ndarray
    slot_hi: np.ndarray
    out_z: np.ndarray
    quad: np.ndarray
    default: np.ndarray
    threshold: np.ndarray
    out_code: np.ndarray
    out_par: np.ndarray


@njit(cache=True)
def _spline_rise(x: float, a: float, b: float) -> float:
    if x <= a:
        return 0.0
    if x >= b:
        return 1.0
    w = b - a
    if x <= 0.5 * (a + b):
        t = (x - a) / w
        return 2.0 * (t * t)
    t = (x - b) / w
    return 1.0 - 2.0 * (t * t)


@njit(cache=True)
def _mf(code: int, p: np.ndarray, x: float) -> float:
    if code == M.CODE_TRIMF:
        a, b, c = p[0], p[1], p[2]
        if x == b:
            return 1.0
        if x <= a or x >= c:
            return 0.0
        if x < b:
            return (x - a) / (b - a)
        return (c - x) / (c - b)
    if code == M.CODE_TRAPMF:
        a, b, c, d = p[0], p[1], p[2], p[3]
        if b <= x <= c:
            return 1.0
        if x <= a or x >= d:
            return 0.0
        if x < b:
            return (x - a) / (b - a)
        return (d - x) / (d - c)
    if code == M.CODE_GAUSSMF:
        dx = x - p[1]
        return math.exp(-(dx * dx) / (2.0 * (p[0] * p[0])))
    if code == M.CODE_GAUSS2MF:
        y = 1.0
        if x <= p[1]:
            dx = x - p[1]
            y = math.exp(-(dx * dx) / (2.0 * (p[0] * p[0])))
        if x >= p[3]:
            dx = x - p[3]
            y *= math.exp(-(dx * dx) / (2.0 * (p[2] * p[2])))
        return y
    if code == M.CODE_GBELLMF:
        return 1.0 / (1.0 + abs((x - p[2]) / p[0]) ** (2.0 * p[1]))
    if code == M.CODE_SIGMF:
        z = -p[0] * (x - p[1])
        if z > 700.0:
            return 0.0
        return 1.0 / (1.0 + math.exp(z))
    if code == M.CODE_ZMF:
        return 1.0 - _spline_rise(x, p[0], p[1])
    return _spline_rise(x, p[0], p[1])  # CODE_SMF


@njit(cache=True, fastmath={"reassoc"})
def _centroid(z: np.ndarray, q: np.ndarray, acc: np.ndarray, default: float) -> float:
    num = 0.0
    den = 0.0
    for j in range(acc.size):
        qa = q[j] * acc[j]
        num += qa * z[j]
        den += qa
    if den > 0.0:
        return num / den
    return default


@njit(cache=True)
def _max_min(acc: np.ndarray, row: np.ndarray, wk: float, lo: int, hi: int) -> None:
    """Set ``acc = max(acc, min(wk, row))`` on lo:hi.

    The loop runs over views from index 0 so that numba can drop its negative-index
    wraparound and LLVM vectorises it (about 3x faster than indexing from ``lo``).
    """
    a = acc[lo:hi]
    r = row[lo:hi]
    for j in range(r.size):
        v = r[j] if r[j] < wk else wk
        a[j] = v if v > a[j] else a[j]


@njit(cache=True)
def _max_prod(acc: np.ndarray, row: np.ndarray, wk: float, lo: int, hi: int) -> None:
    """Set ``acc = max(acc, wk * row)`` on lo:hi."""
    a = acc[lo:hi]
    r = row[lo:hi]
    for j in range(r.size):
        v = wk * r[j]
        a[j] = v if v > a[j] else a[j]


@njit(cache=True)
def _agg_rule(
    acc: np.ndarray, row: np.ndarray, wk: float, lo: int, hi: int, imp_c: int, agg_c: int
) -> None:
    """Set ``acc = AGG(acc, IMP(wk, row))`` on lo:hi; AGG sum (agg_c 1) or probor (2)."""
    a = acc[lo:hi]
    r = row[lo:hi]
    for j in range(r.size):
        v = min(wk, r[j]) if imp_c == 0 else wk * r[j]
        if agg_c == 1:
            a[j] = a[j] + v
        else:
            a[j] = a[j] + v - a[j] * v


@njit(cache=True)
def _defuzz(method: int, z: np.ndarray, q: np.ndarray, acc: np.ndarray, default: float) -> float:
    if method == 0:
        return _centroid(z, q, acc, default)
    n = acc.size
    if method == 1:  # bisector
        total = 0.0
        for j in range(n):
            total += q[j] * acc[j]
        if not total > 0.0:
            return default
        c = 0.0
        for j in range(n):
            c += q[j] * acc[j]
            if c >= 0.5 * total:
                return z[j]
        return z[n - 1]
    m = 0.0
    for j in range(n):
        if acc[j] > m:
            m = acc[j]
    if not m > 0.0:
        return default
    if method == 2:  # mom
        s = 0.0
        cnt = 0
        for j in range(n):
            if acc[j] == m:
                s += z[j]
                cnt += 1
        return s / cnt
    if method == 3:  # som
        for j in range(n):
            if acc[j] == m:
                return z[j]
    for j in range(n - 1, -1, -1):  # lom
        if acc[j] == m:
            return z[j]
    return default


@njit(cache=True)
def _slot_value(p, o, s, wk, imp_c, z) -> float:
    """IMP(wk, f_s(z)) for output set slot ``s`` (a complement if s >= n_sets)."""
    nt = p.out_code.shape[1]
    k = s % nt
    f = _mf(p.out_code[o, k], p.out_par[o, k], z)
    if s >= nt:
        f = 1.0 - f
    if imp_c == 0:
        return f if f < wk else wk
    return wk * f


@njit(cache=True)
def _sort(a, n):
    for i in range(1, n):
        v = a[i]
        j = i - 1
        while j >= 0 and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@njit(cache=True)
def _add_kinks(p, o, s, level, lo, hi, kinks, n) -> int:
    """Append set ``s``'s corners and where it crosses ``level`` (clip points) in (lo, hi)."""
    nt = p.out_code.shape[1]
    k = s % nt
    par = p.out_par[o, k]
    npar = 3 if p.out_code[o, k] == M.CODE_TRIMF else 4
    t = level if s < nt else 1.0 - level
    a, b = par[0], par[1]
    c, d = par[npar - 2], par[npar - 1]
    for z in (a, b, c, d, a + t * (b - a), d - t * (d - c)):
        if lo < z < hi:
            kinks[n] = z
            n += 1
    return n


@njit(cache=True)
def _exact_centroid(p, o, w, slotw, kinks, cross, default) -> float:
    """Centroid of the aggregated set in closed form (triangular/trapezoidal sets).

    Between consecutive kinks (set corners and clip points) every implied set
    is linear; its end values come from two interior points (linear
    extrapolation, exact up to round-off). With max aggregation the upper
    envelope of these lines is split further where two of them cross; on each
    final piece the aggregated set is linear and its area and moment integrate
    exactly (trapezoid area, centroid of a trapezoid).
    """
    lo, hi = p.out_z[o, 0], p.out_z[o, p.out_z.shape[1] - 1]
    imp_c, agg_c = p.meta[5], p.meta[6]
    n_rules = p.weight.size
    nk = 0
    kinks[nk] = lo
    kinks[nk + 1] = hi
    nk = 2
    n_lines = 0
    if agg_c == 0:
        for s in range(p.n_slots[o]):
            if slotw[s] > 0.0:
                nk = _add_kinks(p, o, s, slotw[s], lo, hi, kinks, nk)
                n_lines += 1
    else:
        for r in range(n_rules):
            s = p.cons[r, o]
            if s >= 0 and w[r] > 0.0:
                nk = _add_kinks(p, o, s, w[r], lo, hi, kinks, nk)
                n_lines += 1
    _sort(kinks, nk)
    area = 0.0
    moment = 0.0
    for i in range(nk - 1):
        u, v = kinks[i], kinks[i + 1]
        h = v - u
        if not h > 0.0:
            continue
        m1, m2 = u + h / 3.0, v - h / 3.0
        if agg_c == 1:  # sum: the aggregated set is linear on [u, v]
            f1 = 0.0
            f2 = 0.0
            for r in range(n_rules):
                s = p.cons[r, o]
                if s >= 0 and w[r] > 0.0:
                    f1 += _slot_value(p, o, s, w[r], imp_c, m1)
                    f2 += _slot_value(p, o, s, w[r], imp_c, m2)
            fu, fv = 2.0 * f1 - f2, 2.0 * f2 - f1
            area += 0.5 * h * (fu + fv)
            moment += h * (u * (2.0 * fu + fv) + v * (fu + 2.0 * fv)) / 6.0
            continue
        # max: lines (value at u, value at v) of the fired sets, kept in `cross`'s tail
        nl = 0
        base = cross.size - 2 * p.n_slots[o]
        for s in range(p.n_slots[o]):
            if slotw[s] > 0.0:
                f1 = _slot_value(p, o, s, slotw[s], imp_c, m1)
                f2 = _slot_value(p, o, s, slotw[s], imp_c, m2)
                cross[base + 2 * nl] = 2.0 * f1 - f2
                cross[base + 2 * nl + 1] = 2.0 * f2 - f1
                nl += 1
        # crossing points of pairs of lines inside (u, v)
        nc = 0
        cross[nc] = u
        nc += 1
        for a in range(nl):
            for b in range(a + 1, nl):
                du = cross[base + 2 * a] - cross[base + 2 * b]
                dv = cross[base + 2 * a + 1] - cross[base + 2 * b + 1]
                if (du < 0.0 < dv) or (dv < 0.0 < du):
                    z = u + h * du / (du - dv)
                    if u < z < v and nc < base:
                        cross[nc] = z
                        nc += 1
        cross[nc] = v
        nc += 1
        _sort(cross, nc)
        prev_z = u
        prev_f = 0.0
        for a in range(nl):
            prev_f = max(prev_f, cross[base + 2 * a])
        for c in range(1, nc):
            z = cross[c]
            t = (z - u) / h
            f = 0.0
            for a in range(nl):
                fa, fb = cross[base + 2 * a], cross[base + 2 * a + 1]
                f = max(f, fa + (fb - fa) * t)
            hz = z - prev_z
            if hz > 0.0:
                area += 0.5 * hz * (prev_f + f)
                moment += hz * (prev_z * (2.0 * prev_f + f) + z * (prev_f + 2.0 * f)) / 6.0
            prev_z, prev_f = z, f
    if area > 0.0:
        return min(max(moment / area, lo), hi)
    return default


@njit(cache=True)
def _kernel(p, x, out, mu, w, slotw, acc, kinks, cross):
    n_in = p.meta[0]
    n_out = p.meta[1]
    and_c, or_c, imp_c, agg_c, dfz = p.meta[3], p.meta[4], p.meta[5], p.meta[6], p.meta[7]
    # fuzzify (inputs clipped to their universes)
    for i in range(n_in):
        xi = min(max(x[i], p.in_lo[i]), p.in_hi[i])
        for t in range(p.in_start[i], p.in_start[i + 1]):
            mu[t] = _mf(p.mf_code[t], p.mf_par[t], xi)
    # firing strengths
    n_rules = p.weight.size
    for r in range(n_rules):
        use_or = p.rule_or[r] == 1
        first = True
        v = 0.0
        for i in range(n_in):
            t = p.ante[r, i]
            if t < 0:
                continue
            d = mu[t]
            if p.ante_not[r, i] == 1:
                d = 1.0 - d
            if first:
                v = d
                first = False
            elif use_or:
                v = max(v, d) if or_c == 0 else v + d - v * d
            else:
                v = min(v, d) if and_c == 0 else v * d
        v = p.weight[r] * v
        w[r] = v if v >= p.threshold[0] else 0.0
    # aggregation and defuzzification, per output
    for o in range(n_out):
        mf = p.out_mf[o]
        acc[:] = 0.0
        fired = False
        if agg_c == 0:
            for s in range(p.n_slots[o]):
                slotw[s] = 0.0
            for r in range(n_rules):
                s = p.cons[r, o]
                if s >= 0 and w[r] > slotw[s]:
                    slotw[s] = w[r]
            for s in range(p.n_slots[o]):
                wk = slotw[s]
                if wk > 0.0:
                    fired = True
                    if imp_c == 0:
                        _max_min(acc, mf[s], wk, p.slot_lo[o, s], p.slot_hi[o, s])
                    else:
                        _max_prod(acc, mf[s], wk, p.slot_lo[o, s], p.slot_hi[o, s])
        else:
            for r in range(n_rules):
                s = p.cons[r, o]
                wk = w[r]
                if s < 0 or not wk > 0.0:
                    continue
                fired = True
                _agg_rule(acc, mf[s], wk, p.slot_lo[o, s], p.slot_hi[o, s], imp_c, agg_c)
        if fired and p.meta[8] == 1:
            out[o] = _exact_centroid(p, o, w, slotw, kinks, cross, p.default[o])
        elif fired:
            out[o] = _defuzz(dfz, p.out_z[o], p.quad, acc, p.default[o])
        else:
            out[o] = p.default[o]


@njit(cache=True)
def _scratch(p):
    mu = np.empty(p.mf_code.size)
    w = np.empty(p.weight.size)
    slotw = np.empty(p.out_mf.shape[1])
    acc = np.empty(p.meta[2])
    n = 1 if p.meta[8] == 0 else 2 + 10 * max(p.out_mf.shape[1], p.weight.size)
    kinks = np.empty(n)
    # crossing points (up to S*(S-1)/2 + 2) then 2*S line values, S = number of slots
    n_s = p.out_mf.shape[1]
    cross = np.empty(1 if p.meta[8] == 0 else n_s * n_s + 2 + 2 * n_s)
    return mu, w, slotw, acc, kinks, cross


@njit(cache=True)
def evaluate_packed_n(p, x, out):
    """Evaluate packed engine ``p`` at inputs ``x`` (n_inputs,), writing ``out`` (n_outputs,)."""
    mu, w, slotw, acc, kinks, cross = _scratch(p)
    _kernel(p, x, out, mu, w, slotw, acc, kinks, cross)


class EngineScratch(NamedTuple):
    """Working arrays of one evaluation (:func:`evaluate_packed_with`), reused across calls."""

    x: np.ndarray
    mu: np.ndarray
    w: np.ndarray
    slotw: np.ndarray
    acc: np.ndarray
    kinks: np.ndarray
    cross: np.ndarray


def engine_scratch(p: PackedEngine) -> EngineScratch:
    """Working arrays for evaluations of ``p`` at its inputs (every one is overwritten)."""
    return EngineScratch(np.empty(int(p.meta[0])), *_scratch(p))


@njit(cache=True)
def evaluate_packed(p, e, ec, out):
    """Evaluate a two-input packed engine at ``(e, ec)``, writing ``out`` (n_outputs,).

    Parameters
    ----------
    p : PackedEngine
        From ``engine.compiled()``; the engine must have exactly two inputs.
    e, ec : float
        The crisp inputs, in the engine's units (clipped to the universes).
    out : ndarray, shape (n_outputs,)
        Receives the outputs in ``engine.output_names`` order.

    """
    if p.meta[0] != 2:
        raise ValueError("evaluate_packed needs a two-input engine; use evaluate_packed_n")
    mu, w, slotw, acc, kinks, cross = _scratch(p)
    evaluate_packed_with(p, EngineScratch(np.empty(2), mu, w, slotw, acc, kinks, cross), e, ec, out)


@njit(cache=True, inline="always")
def evaluate_packed_with(p, s, e, ec, out):
    """:func:`evaluate_packed` with its working arrays ``s`` (:func:`engine_scratch`) given.

    The per-step form: no allocation. ``p`` must have two inputs (not checked here).
    """
    x = s.x
    x[0] = e
    x[1] = ec
    _kernel(p, x, out, s.mu, s.w, s.slotw, s.acc, s.kinks, s.cross)


@njit(cache=True)
def evaluate_batch(p, xs, ys):
    """Evaluate at every row of ``xs`` (N, n_inputs), writing rows of ``ys`` (N, n_outputs)."""
    mu, w, slotw, acc, kinks, cross = _scratch(p)
    for k in range(xs.shape[0]):
        _kernel(p, xs[k], ys[k], mu, w, slotw, acc, kinks, cross)

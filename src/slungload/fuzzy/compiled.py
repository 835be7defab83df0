"""Compiled (numba) evaluation of a :class:`~slungload.fuzzy.engine.FuzzyEngine`.

:meth:`FuzzyEngine.compiled` packs an engine into a :class:`PackedEngine`, a
named tuple of four read-only numpy arrays (numba passes it to ``@njit`` code as
one argument). :func:`evaluate_packed` evaluates one point of a two-input engine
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
inputs. Both allocate their working array; :func:`evaluate_packed_with` is the
per-step form that takes it (:func:`engine_scratch`), and :func:`evaluate_batch`
the loop over many points used by ``engine.evaluate``.

Why four flat arrays and not one per table: numba counts a reference for every
array that a call passes or that code takes out of a tuple, and every view it
makes, and those counts cost more than the inference itself. So the engine
travels as few arrays as possible, the kernel is one function (its parts inlined),
and it indexes the flat tables at offsets kept in the header of ``ints``; it
makes no views on the way.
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
    "pack_tables",
]

# The header of PackedEngine.ints: counts and method codes (norms.method_code), then
# the offsets of the tables in ints, in reals and in the working array.
(
    N_IN, N_OUT, RES, AND, OR, IMP, AGG, DEFUZZ, EXACT, N_RULES, N_SLOTS, MAX_TERMS,
    IN_START, MF_CODE, ANTE, ANTE_NOT, RULE_OR, CONS, SLOT_LO, SLOT_HI, SLOT_ORDER, OUT_CODE,
    IN_LO, IN_HI, MF_PAR, WEIGHT, THRESHOLD, DEFAULT, QUAD, OUT_PAR,
    S_MU, S_W, S_SLOTW, S_ACC, S_KINKS, S_CROSS, S_SIZE, HEADER,
) = range(38)  # fmt: skip


class PackedEngine(NamedTuple):
    """A fuzzy engine as four flat arrays (read-only by convention).

    ``ints`` (int64) starts with a header (the indices are this module's constants):
    ``N_IN``, ``N_OUT``, ``RES`` (grid points), the method codes ``AND``, ``OR``,
    ``IMP``, ``AGG``, ``DEFUZZ`` (``norms.method_code``), ``EXACT`` (1 for the exact
    centroid), ``N_RULES``, ``N_SLOTS``, ``MAX_TERMS``, then the offsets of the tables.
    Integer tables (in ``ints``): ``IN_START`` (n_in + 1; input ``i`` owns sets
    ``in_start[i]:in_start[i+1]``), ``MF_CODE`` (T), ``ANTE`` and ``ANTE_NOT``
    (n_rules x n_in, row-major: global set index or -1, 0/1), ``RULE_OR`` (n_rules),
    ``CONS`` (n_rules x n_out: slot index or -1), ``SLOT_LO``, ``SLOT_HI``
    (n_out x n_slots), ``SLOT_ORDER`` (n_out x n_slots: each output's slots, the widest
    range first), ``OUT_CODE`` (n_out x max_terms). Real tables (in ``reals``):
    ``IN_LO``, ``IN_HI`` (n_in), ``MF_PAR`` (T x 4), ``WEIGHT`` (n_rules),
    ``THRESHOLD`` (1), ``DEFAULT`` (n_out, the value when nothing fires), ``QUAD``
    (R, the quadrature weights), ``OUT_PAR`` (n_out x max_terms x 4). Output slot
    ``s`` of output ``o`` is a set (``s < max_terms``) or the complement of set
    ``s - max_terms``, sampled on the grid: ``out_mf[o, s]``, nonzero only on
    ``slot_lo:slot_hi``; ``out_z`` (n_outputs, R) are the grids. The exact centroid
    evaluates the output sets from ``OUT_CODE`` and ``OUT_PAR`` instead of the
    samples. ``S_*`` are the offsets of the working arrays in
    :attr:`EngineScratch.work`, ``S_SIZE`` its length.
    """

    ints: np.ndarray
    reals: np.ndarray
    out_mf: np.ndarray
    out_z: np.ndarray


class EngineScratch(NamedTuple):
    """The working array of one evaluation (:func:`evaluate_packed_with`), reused.

    ``work`` holds the inputs (first ``n_inputs`` entries), the set degrees, the
    firing strengths, the slot strengths, the aggregated set and the exact
    centroid's scratch, at the offsets ``S_*`` of the engine's header.
    """

    work: np.ndarray


def pack_tables(
    counts: dict[str, int], ints: dict[str, np.ndarray], reals: dict[str, np.ndarray],
    out_mf: np.ndarray, out_z: np.ndarray,
) -> PackedEngine:  # fmt: skip
    """Lay the engine's tables out flat (see :class:`PackedEngine`).

    ``counts`` maps the header names N_IN .. MAX_TERMS to their values; ``ints`` and
    ``reals`` map the table names to arrays (flattened row-major here).
    """
    g = globals()
    head = np.zeros(HEADER, dtype=np.int64)
    for name, value in counts.items():
        head[g[name]] = value
    parts, at = [head], HEADER
    for name, table in ints.items():
        head[g[name]] = at
        parts.append(np.asarray(table, dtype=np.int64).ravel())
        at += parts[-1].size
    rparts, at = [], 0
    for name, table in reals.items():
        head[g[name]] = at
        rparts.append(np.asarray(table, dtype=np.float64).ravel())
        at += rparts[-1].size
    # the working array, region after region: the inputs, the set degrees, the rule
    # strengths, the slot strengths, the aggregated set, the exact centroid's kinks and
    # its crossing points (S = slots: up to S*(S-1)/2 + 2, then 2*S line values). Each
    # offset is where a region starts, after the region of the size given with it.
    n_s, exact = counts["N_SLOTS"], counts["EXACT"] == 1
    sizes = {
        "S_MU": counts["N_IN"],
        "S_W": int(ints["MF_CODE"].size),
        "S_SLOTW": counts["N_RULES"],
        "S_ACC": n_s,
        "S_KINKS": counts["RES"],
        "S_CROSS": 2 + 10 * max(n_s, counts["N_RULES"]) if exact else 0,
        "S_SIZE": n_s * n_s + 2 + 2 * n_s if exact else 0,
    }
    at = 0
    for name, size in sizes.items():
        at += size
        head[g[name]] = at
    return PackedEngine(
        np.concatenate(parts), np.concatenate(rparts), np.ascontiguousarray(out_mf),
        np.ascontiguousarray(out_z),
    )  # fmt: skip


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
def _mf(code: int, a: float, b: float, c: float, d: float, x: float) -> float:
    """Degree at ``x`` of the set ``code`` with parameters ``a, b, c, d`` (MATLAB's order).

    A set with fewer than four parameters ignores the last ones. The parameters come
    as numbers, not as a row of the packed array: a row would be a view, and each
    view numba makes costs a reference count, more than the arithmetic here.
    """
    if code == M.CODE_TRIMF:
        if x == b:
            return 1.0
        if x <= a or x >= c:
            return 0.0
        if x < b:
            return (x - a) / (b - a)
        return (c - x) / (c - b)
    if code == M.CODE_TRAPMF:
        if b <= x <= c:
            return 1.0
        if x <= a or x >= d:
            return 0.0
        if x < b:
            return (x - a) / (b - a)
        return (d - x) / (d - c)
    if code == M.CODE_GAUSSMF:  # [sigma c]
        dx = x - b
        return math.exp(-(dx * dx) / (2.0 * (a * a)))
    if code == M.CODE_GAUSS2MF:  # [sig1 c1 sig2 c2]
        y = 1.0
        if x <= b:
            dx = x - b
            y = math.exp(-(dx * dx) / (2.0 * (a * a)))
        if x >= d:
            dx = x - d
            y *= math.exp(-(dx * dx) / (2.0 * (c * c)))
        return y
    if code == M.CODE_GBELLMF:  # [a b c]
        return 1.0 / (1.0 + abs((x - c) / a) ** (2.0 * b))
    if code == M.CODE_SIGMF:  # [a c]
        z = -a * (x - b)
        if z > 700.0:
            return 0.0
        return 1.0 / (1.0 + math.exp(z))
    if code == M.CODE_ZMF:
        return 1.0 - _spline_rise(x, a, b)
    return _spline_rise(x, a, b)  # CODE_SMF


# The loops over the output grid index with unsigned integers: numba then drops its
# negative-index wraparound, and LLVM vectorises them.


@njit(cache=True, fastmath={"reassoc"})
def _centroid(z, o, reals, q0, work, a0, n, default):  # type: ignore[no-untyped-def]
    """``sum(q z acc) / sum(q acc)`` on output ``o``'s grid ``z[o]``; ``default`` if empty.

    ``q`` is ``reals[q0:q0 + n]``, ``acc`` is ``work[a0:a0 + n]``. Not inlined: the
    reassociation that lets LLVM vectorise the sums belongs to this function.
    """
    uo, uq, ua = np.uint64(o), np.uint64(q0), np.uint64(a0)
    num = 0.0
    den = 0.0
    for j in range(np.uint64(n)):
        qa = reals[uq + j] * work[ua + j]
        num += qa * z[uo, j]
        den += qa
    if den > 0.0:
        return num / den
    return default


@njit(cache=True, inline="always")
def _fire(ints, reals, work):  # type: ignore[no-untyped-def]
    """Fuzzify the inputs ``work[:n_in]`` (clipped) and fire the rules, into ``work``."""
    n_in, n_rules, and_c, or_c = ints[N_IN], ints[N_RULES], ints[AND], ints[OR]
    start, code, par, mu = ints[IN_START], ints[MF_CODE], ints[MF_PAR], ints[S_MU]
    lo, hi = ints[IN_LO], ints[IN_HI]
    for i in range(n_in):
        xi = min(max(work[i], reals[lo + i]), reals[hi + i])
        for t in range(ints[start + i], ints[start + i + 1]):
            k = par + 4 * t
            d = _mf(ints[code + t], reals[k], reals[k + 1], reals[k + 2], reals[k + 3], xi)
            work[mu + t] = d
    ante, neg, rule_or, weight = ints[ANTE], ints[ANTE_NOT], ints[RULE_OR], ints[WEIGHT]
    threshold, w = reals[ints[THRESHOLD]], ints[S_W]
    for r in range(n_rules):
        use_or = ints[rule_or + r] == 1
        first = True
        v = 0.0
        for i in range(n_in):
            t = ints[ante + r * n_in + i]
            if t < 0:
                continue
            d = work[mu + t]
            if ints[neg + r * n_in + i] == 1:
                d = 1.0 - d
            if first:
                v = d
                first = False
            elif use_or:
                v = max(v, d) if or_c == 0 else v + d - v * d
            else:
                v = min(v, d) if and_c == 0 else v * d
        v = reals[weight + r] * v
        work[w + r] = v if v >= threshold else 0.0


@njit(cache=True, inline="always")
def _apply_sets(out_mf, work, ua, uo, s1, w1, s2, w2, lo, hi, imp_c, write):  # type: ignore[no-untyped-def]
    """``acc = max(acc, IMP(w1, f_s1), IMP(w2, f_s2))`` on ``lo:hi`` (``s2 < 0``: one set).

    ``write``: ``acc`` is empty, the result is stored without reading it (the
    samples are zero outside a set's range, so a whole-grid write also clears ``acc``).
    Two sets a pass halve the passes' loads and stores of ``acc``.
    """
    u1 = np.uint64(s1)
    u2 = np.uint64(s2 if s2 >= 0 else s1)
    v2w = w2 if s2 >= 0 else 0.0
    for j in range(lo, hi):
        m1 = out_mf[uo, u1, j]
        m2 = out_mf[uo, u2, j]
        if imp_c == 0:
            v1 = m1 if m1 < w1 else w1
            v2 = m2 if m2 < v2w else v2w
        else:
            v1 = w1 * m1
            v2 = v2w * m2
        v = v1 if v1 > v2 else v2
        if write:
            work[ua + j] = v
        else:
            a = work[ua + j]
            work[ua + j] = v if v > a else a


@njit(cache=True, inline="always")
def _aggregate_max(ints, out_mf, work, o):  # type: ignore[no-untyped-def]
    """Max aggregation of output ``o`` into the aggregated set; False if no rule fires.

    ``max_r IMP(w_r, f_r) = max_s IMP(W_s, f_s)`` with ``W_s`` the strongest rule of
    set slot ``s`` (IMP is monotone in ``w``), so each fired set is applied once, at
    the slot strength ``W_s`` (kept in the working array for the exact centroid). The
    sets go in ``SLOT_ORDER`` (widest range first), two overlapping ones a pass; max is
    exact, so neither the order nor the pairing changes a bit of the result.
    """
    n_rules, n_out, n_slots, imp_c = ints[N_RULES], ints[N_OUT], ints[N_SLOTS], ints[IMP]
    cons, w, sw, acc = ints[CONS], ints[S_W], ints[S_SLOTW], ints[S_ACC]
    for s in range(n_slots):
        work[sw + s] = 0.0
    for r in range(n_rules):
        s = ints[cons + r * n_out + o]
        if s >= 0 and work[w + r] > work[sw + s]:
            work[sw + s] = work[w + r]
    ua, uo = np.uint64(acc), np.uint64(o)
    row = o * n_slots
    slot_lo, slot_hi, order = ints[SLOT_LO] + row, ints[SLOT_HI] + row, ints[SLOT_ORDER] + row
    write = True  # until the first pass, which covers the whole grid
    pend = -1
    for k in range(n_slots + 1):
        s = ints[order + k] if k < n_slots else -1
        if s >= 0 and not work[sw + s] > 0.0:
            continue
        if pend < 0:
            pend = s
            continue
        lo1, hi1 = ints[slot_lo + pend], ints[slot_hi + pend]
        pair = s >= 0 and max(lo1, ints[slot_lo + s]) < min(hi1, ints[slot_hi + s])
        two = s if pair else -1
        lo = min(lo1, ints[slot_lo + s]) if pair else lo1
        hi = max(hi1, ints[slot_hi + s]) if pair else hi1
        if write:
            lo, hi = 0, ints[RES]
        w2 = work[sw + s] if pair else 0.0
        _apply_sets(out_mf, work, ua, uo, pend, work[sw + pend], two, w2, np.uint64(lo),
                    np.uint64(hi), imp_c, write)  # fmt: skip
        write = False
        pend = -1 if pair else s
    return not write


@njit(cache=True, inline="always")
def _aggregate_rules(ints, out_mf, work, o):  # type: ignore[no-untyped-def]
    """Sum (AGG code 1) or probor (2) aggregation of output ``o``; False if no rule fires.

    Rule by rule, in order: the sum's rounding depends on it.
    """
    n_rules, n_out, n_slots = ints[N_RULES], ints[N_OUT], ints[N_SLOTS]
    imp_c, agg_c, cons, w = ints[IMP], ints[AGG], ints[CONS], ints[S_W]
    ua = np.uint64(ints[S_ACC])
    for j in range(np.uint64(ints[RES])):
        work[ua + j] = 0.0
    uo = np.uint64(o)
    fired = False
    for r in range(n_rules):
        s = ints[cons + r * n_out + o]
        wk = work[w + r]
        if s < 0 or not wk > 0.0:
            continue
        fired = True
        us = np.uint64(s)
        lo = np.uint64(ints[ints[SLOT_LO] + o * n_slots + s])
        hi = np.uint64(ints[ints[SLOT_HI] + o * n_slots + s])
        for j in range(lo, hi):
            m = out_mf[uo, us, j]
            v = min(wk, m) if imp_c == 0 else wk * m
            a = work[ua + j]
            work[ua + j] = a + v if agg_c == 1 else a + v - a * v
    return fired


@njit(cache=True)
def _defuzz(method, z, o, q, acc, default):  # type: ignore[no-untyped-def]
    """Bisector (1), mom (2), som (3) or lom (4) of ``acc`` on output ``o``'s grid ``z[o]``."""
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
                return z[o, j]
        return z[o, n - 1]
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
                s += z[o, j]
                cnt += 1
        return s / cnt
    if method == 3:  # som
        for j in range(n):
            if acc[j] == m:
                return z[o, j]
    for j in range(n - 1, -1, -1):  # lom
        if acc[j] == m:
            return z[o, j]
    return default


@njit(cache=True)
def _slot_value(ints, reals, o, s, wk, imp_c, z) -> float:  # type: ignore[no-untyped-def]
    """IMP(wk, f_s(z)) for output set slot ``s`` (a complement if s >= max_terms)."""
    nt = ints[MAX_TERMS]
    k = s % nt
    i = o * nt + k
    par = ints[OUT_PAR] + 4 * i
    f = _mf(ints[ints[OUT_CODE] + i], reals[par], reals[par + 1], reals[par + 2], reals[par + 3], z)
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
def _add_kinks(ints, reals, o, s, level, lo, hi, kinks, n) -> int:  # type: ignore[no-untyped-def]
    """Append set ``s``'s corners and where it crosses ``level`` (clip points) in (lo, hi)."""
    nt = ints[MAX_TERMS]
    k = s % nt
    i = o * nt + k
    par = ints[OUT_PAR] + 4 * i
    npar = 3 if ints[ints[OUT_CODE] + i] == M.CODE_TRIMF else 4
    t = level if s < nt else 1.0 - level
    a, b = reals[par], reals[par + 1]
    c, d = reals[par + npar - 2], reals[par + npar - 1]
    for z in (a, b, c, d, a + t * (b - a), d - t * (d - c)):
        if lo < z < hi:
            kinks[n] = z
            n += 1
    return n


@njit(cache=True)
def _exact_centroid(ints, reals, out_z, o, work, default) -> float:  # type: ignore[no-untyped-def]
    """Centroid of the aggregated set in closed form (triangular/trapezoidal sets).

    Between consecutive kinks (set corners and clip points) every implied set
    is linear; its end values come from two interior points (linear
    extrapolation, exact up to round-off). With max aggregation the upper
    envelope of these lines is split further where two of them cross; on each
    final piece the aggregated set is linear and its area and moment integrate
    exactly (trapezoid area, centroid of a trapezoid).
    """
    lo, hi = out_z[o, 0], out_z[o, out_z.shape[1] - 1]
    imp_c, agg_c = ints[IMP], ints[AGG]
    n_rules, n_slots, n_out = ints[N_RULES], ints[N_SLOTS], ints[N_OUT]
    # views of the working array: this path is not the per-step one
    w = work[ints[S_W] : ints[S_W] + n_rules]
    slotw = work[ints[S_SLOTW] : ints[S_SLOTW] + n_slots]
    kinks = work[ints[S_KINKS] : ints[S_CROSS]]
    cross = work[ints[S_CROSS] : ints[S_SIZE]]
    nk = 0
    kinks[nk] = lo
    kinks[nk + 1] = hi
    nk = 2
    n_lines = 0
    if agg_c == 0:
        for s in range(n_slots):
            if slotw[s] > 0.0:
                nk = _add_kinks(ints, reals, o, s, slotw[s], lo, hi, kinks, nk)
                n_lines += 1
    else:
        for r in range(n_rules):
            s = ints[ints[CONS] + r * n_out + o]
            if s >= 0 and w[r] > 0.0:
                nk = _add_kinks(ints, reals, o, s, w[r], lo, hi, kinks, nk)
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
                s = ints[ints[CONS] + r * n_out + o]
                if s >= 0 and w[r] > 0.0:
                    f1 += _slot_value(ints, reals, o, s, w[r], imp_c, m1)
                    f2 += _slot_value(ints, reals, o, s, w[r], imp_c, m2)
            fu, fv = 2.0 * f1 - f2, 2.0 * f2 - f1
            area += 0.5 * h * (fu + fv)
            moment += h * (u * (2.0 * fu + fv) + v * (fu + 2.0 * fv)) / 6.0
            continue
        # max: lines (value at u, value at v) of the fired sets, kept in `cross`'s tail
        nl = 0
        base = cross.size - 2 * n_slots
        for s in range(n_slots):
            if slotw[s] > 0.0:
                f1 = _slot_value(ints, reals, o, s, slotw[s], imp_c, m1)
                f2 = _slot_value(ints, reals, o, s, slotw[s], imp_c, m2)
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


@njit(cache=True, inline="always")
def _kernel(p, work, out):  # type: ignore[no-untyped-def]
    """Evaluate ``p`` at the inputs ``work[:n_in]``, writing ``out`` (n_outputs,)."""
    ints, reals, out_mf, out_z = p.ints, p.reals, p.out_mf, p.out_z
    _fire(ints, reals, work)
    n_out, agg_c, dfz, res = ints[N_OUT], ints[AGG], ints[DEFUZZ], ints[RES]
    default, acc, q = ints[DEFAULT], ints[S_ACC], ints[QUAD]
    for o in range(n_out):
        if agg_c == 0:
            fired = _aggregate_max(ints, out_mf, work, o)
        else:
            fired = _aggregate_rules(ints, out_mf, work, o)
        if not fired:
            out[o] = reals[default + o]
        elif ints[EXACT] == 1:
            out[o] = _exact_centroid(ints, reals, out_z, o, work, reals[default + o])
        elif dfz == 0:
            out[o] = _centroid(out_z, o, reals, q, work, acc, res, reals[default + o])
        else:
            out[o] = _defuzz(dfz, out_z, o, reals[q : q + res], work[acc : acc + res],
                             reals[default + o])  # fmt: skip


def engine_scratch(p: PackedEngine) -> EngineScratch:
    """The working array for evaluations of ``p`` (every entry is overwritten)."""
    return EngineScratch(np.empty(int(p.ints[S_SIZE])))


@njit(cache=True)
def evaluate_packed_n(p, x, out):  # type: ignore[no-untyped-def]
    """Evaluate packed engine ``p`` at inputs ``x`` (n_inputs,), writing ``out`` (n_outputs,)."""
    work = np.empty(p.ints[S_SIZE])
    for i in range(p.ints[N_IN]):
        work[i] = x[i]
    _kernel(p, work, out)


@njit(cache=True)
def evaluate_packed(p, e, ec, out):  # type: ignore[no-untyped-def]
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
    if p.ints[N_IN] != 2:
        raise ValueError("evaluate_packed needs a two-input engine; use evaluate_packed_n")
    evaluate_packed_with(p, EngineScratch(np.empty(p.ints[S_SIZE])), e, ec, out)


@njit(cache=True, inline="always")
def evaluate_packed_with(p, s, e, ec, out):  # type: ignore[no-untyped-def]
    """:func:`evaluate_packed` with its working array ``s`` (:func:`engine_scratch`) given.

    The per-step form: no allocation. ``p`` must have two inputs (not checked here).
    """
    work = s.work
    work[0] = e
    work[1] = ec
    _kernel(p, work, out)


@njit(cache=True)
def evaluate_batch(p, xs, ys):  # type: ignore[no-untyped-def]
    """Evaluate at every row of ``xs`` (N, n_inputs), writing rows of ``ys`` (N, n_outputs)."""
    work = np.empty(p.ints[S_SIZE])
    y = np.empty(ys.shape[1])
    for k in range(xs.shape[0]):  # copies, not row views: a view costs a reference count
        for i in range(xs.shape[1]):
            work[i] = xs[k, i]
        _kernel(p, work, y)
        for o in range(y.size):
            ys[k, o] = y[o]

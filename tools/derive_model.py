"""Derive the translation and swing equations of the slung-load plant with sympy.

Two independent derivations of the same physics, used as oracles by
``tests/unit/test_model_symbolic.py`` and explained in ``docs/model.md``:

* :func:`derive`: Lagrange's equations in the generalised coordinates
  ``q = (x, y, z, alpha, beta)``, with ``T = M |r_dot|^2 / 2 + m |r_load_dot|^2 / 2``,
  ``V = g (M z + m z_load)`` and the generalised forces of a world-frame force ``F``
  on the UAV and ``f`` on the load (virtual work ``F . dr + f . dr_load``), solved
  for ``q_ddot``. The tension follows from the load's Newton equation,
  ``T = n . (f - m (a_load + g e_z))``.
* :func:`derive_cartesian`: both bodies in Cartesian coordinates with the cable as a
  holonomic constraint ``C = (|r_load - r|^2 - l^2) / 2 = 0`` and a Lagrange
  multiplier ``lambda``; the tension is ``T = -lambda l``. No swing angle appears.

:func:`paper_printed` gives the paper's section 1.2 system as reconstructed from the
extracted text (see ``docs/model.md`` for the reconstruction), so that
:func:`compare_with_paper` can find the terms where it differs.

Run ``python tools/derive_model.py`` to print the equations, check the explicit form
of ``docs/model.md`` and compare with the paper (about a minute: ``sympy.simplify``).
sympy is imported inside the functions, so importing this module is cheap.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

ACCELERATION_NAMES = ("xdd", "ydd", "zdd", "alphadd", "betadd")
ARGUMENT_NAMES = (
    "alpha", "beta", "alphad", "betad",
    "Fx", "Fy", "Fz", "fx", "fy", "fz",
    "M", "m", "l", "g",
)  # fmt: skip


@dataclass(frozen=True)
class Derivation:
    """Result of :func:`derive`.

    ``accelerations(*args) -> (xdd, ydd, zdd, alphadd, betadd)`` and
    ``tension(*args) -> T`` take the arguments in ``ARGUMENT_NAMES`` order and work
    on numpy arrays. ``equations`` maps each name in ``ACCELERATION_NAMES`` and
    ``"tension"`` to its sympy expression; ``symbols`` maps the argument names to
    their sympy symbols. ``cable_offset(alpha, beta, alphad, betad, alphadd, betadd,
    l) -> (p, v, a)`` gives the load's position, velocity and acceleration relative
    to the UAV (each a list of 3), by differentiating ``l n(alpha(t), beta(t))``.
    """

    accelerations: Callable[..., Any]
    tension: Callable[..., Any]
    cable_offset: Callable[..., Any]
    equations: dict[str, Any]
    symbols: dict[str, Any]


def _symbols() -> dict[str, Any]:
    import sympy as sp

    s = {n: sp.Symbol(n, real=True) for n in ARGUMENT_NAMES}
    for n in ("M", "m", "l"):
        s[n] = sp.Symbol(n, positive=True)
    s["g"] = sp.Symbol("g", nonnegative=True)
    return s


def cable_direction_sym(alpha: Any, beta: Any) -> Any:
    """Cable direction ``n`` (UAV to load) as a sympy column, from the model's convention."""
    import sympy as sp

    return sp.Matrix([sp.sin(beta), -sp.sin(alpha) * sp.cos(beta), -sp.cos(alpha) * sp.cos(beta)])


def derive(simplify: bool = True) -> Derivation:
    """Lagrange's equations in ``(x, y, z, alpha, beta)``, solved for the accelerations.

    Parameters
    ----------
    simplify : bool
        Simplify each solved acceleration with ``sympy.simplify`` (slower, about
        a few seconds, but gives readable equations).

    Returns
    -------
    Derivation
    """
    import sympy as sp

    s = _symbols()
    t = sp.Symbol("t", real=True)
    M, m, l, g = s["M"], s["m"], s["l"], s["g"]
    F = sp.Matrix([s["Fx"], s["Fy"], s["Fz"]])
    f = sp.Matrix([s["fx"], s["fy"], s["fz"]])

    q = [sp.Function(n, real=True)(t) for n in ("x", "y", "z", "alpha", "beta")]
    qd = [qi.diff(t) for qi in q]
    qdd = [qi.diff(t, 2) for qi in q]
    r = sp.Matrix(q[:3])
    r_load = r + l * cable_direction_sym(q[3], q[4])
    v, v_load = r.diff(t), r_load.diff(t)

    kinetic = M * v.dot(v) / 2 + m * v_load.dot(v_load) / 2
    potential = g * (M * r[2] + m * r_load[2])
    lagrangian = kinetic - potential

    # Generalised forces from the virtual work F . dr + f . dr_load.
    Q = [F.dot(r.diff(qi)) + f.dot(r_load.diff(qi)) for qi in q]
    eqs = [
        sp.diff(lagrangian.diff(qdi), t) - lagrangian.diff(qi) - Qi
        for qi, qdi, Qi in zip(q, qd, Q, strict=True)
    ]

    # The equations are linear in the accelerations: A(q) qdd = b(q, qd).
    acc = sp.symbols("xdd ydd zdd alphadd betadd", real=True)
    rates = sp.symbols("xd yd zd alphad betad", real=True)
    plain = {
        **dict(zip(qdd, acc, strict=True)),
        **dict(zip(qd, rates, strict=True)),
    }
    # Expanding cancels the UAV velocity terms of d/dt(dL/dqd) against dL/dq.
    eqs = [sp.expand(e.subs(plain)) for e in eqs]
    A, b = sp.linear_eq_to_matrix(eqs, acc)
    sol = A.LUsolve(b)

    coords = {q[3]: s["alpha"], q[4]: s["beta"]}
    rate_syms = {rates[3]: s["alphad"], rates[4]: s["betad"]}
    solved = [sp.expand_trig(e.subs(rate_syms).subs(coords)) for e in sol]
    if simplify:
        solved = [sp.simplify(e) for e in solved]
    # The UAV's position and velocity must not appear: the plant is translation invariant.
    for e in solved:
        if e.free_symbols & set(rates[:3]) or e.has(*q[:3]):
            raise AssertionError(f"UAV position or velocity left in {e}")
    equations = dict(zip(ACCELERATION_NAMES, solved, strict=True))

    # Tension from the load's Newton equation m a_load = f - m g e_z - T n.
    n = cable_direction_sym(s["alpha"], s["beta"])
    a_load = r_load.diff(t, 2).subs(plain).subs(rate_syms).subs(coords)
    a_load = a_load.subs(dict(zip(acc, solved, strict=True)))
    tension = n.dot(f - m * (a_load + sp.Matrix([0, 0, g])))
    tension = sp.simplify(tension) if simplify else tension
    equations["tension"] = tension

    args = [s[n] for n in ARGUMENT_NAMES]
    offset = r_load - r
    offset_terms = [offset, offset.diff(t), offset.diff(t, 2)]
    offset_terms = [list(o.subs(plain).subs(rate_syms).subs(coords)) for o in offset_terms]
    offset_args = [s["alpha"], s["beta"], s["alphad"], s["betad"], acc[3], acc[4], l]
    return Derivation(
        accelerations=sp.lambdify(args, solved, modules="numpy"),
        tension=sp.lambdify(args, tension, modules="numpy"),
        cable_offset=sp.lambdify(offset_args, offset_terms, modules="numpy"),
        equations=equations,
        symbols=s,
    )


@dataclass(frozen=True)
class CartesianDerivation:
    """Result of :func:`derive_cartesian`.

    ``solve(r, v, r_load, v_load, F, f, M, m, l, g) -> (a_uav, a_load, tension)``
    for one state (3-vectors as array-likes; accelerations in m/s^2, tension in N).
    ``equations`` holds the Euler-Lagrange equations with the multiplier.
    """

    solve: Callable[..., tuple[np.ndarray, np.ndarray, float]]
    equations: list[Any]


def derive_cartesian() -> CartesianDerivation:
    """Lagrange multiplier form: two free point masses joined by a rigid cable of length l.

    The Euler-Lagrange equations of ``L = T - V`` with the constraint
    ``C = (|r_load - r|^2 - l^2) / 2`` read ``M r_dd + M g e_z = F + lambda dC/dr`` and
    ``m r_load_dd + m g e_z = f + lambda dC/dr_load``; with ``C_dd = 0`` (index
    reduction) they form a 7 x 7 linear system for ``(r_dd, r_load_dd, lambda)``. The
    cable pulls the UAV towards the load with ``T n``, so ``T = -lambda l``.
    """
    import sympy as sp

    t = sp.Symbol("t", real=True)
    M, m, l, g = sp.symbols("M m l g", positive=True)
    lam = sp.Symbol("lambda", real=True)
    F = sp.Matrix(sp.symbols("Fx Fy Fz", real=True))
    f = sp.Matrix(sp.symbols("fx fy fz", real=True))
    r = sp.Matrix([sp.Function(n, real=True)(t) for n in ("x", "y", "z")])
    rl = sp.Matrix([sp.Function(n, real=True)(t) for n in ("x_l", "y_l", "z_l")])
    coords = list(r) + list(rl)
    forces = list(F) + list(f)
    d = rl - r
    constraint = (d.dot(d) - l**2) / 2
    lagrangian = (
        M * r.diff(t).dot(r.diff(t)) / 2
        + m * rl.diff(t).dot(rl.diff(t)) / 2
        - g * (M * r[2] + m * rl[2])
    )
    eqs = [
        sp.diff(lagrangian.diff(c.diff(t)), t) - lagrangian.diff(c) - Fi - lam * constraint.diff(c)
        for c, Fi in zip(coords, forces, strict=True)
    ]
    eqs.append(constraint.diff(t, 2))

    pos = sp.symbols("x y z x_l y_l z_l", real=True)
    vel = sp.symbols("xd yd zd x_ld y_ld z_ld", real=True)
    acc = sp.symbols("xdd ydd zdd x_ldd y_ldd z_ldd", real=True)
    plain: dict[Any, Any] = {}
    plain.update({c.diff(t, 2): a for c, a in zip(coords, acc, strict=True)})
    plain.update({c.diff(t): v for c, v in zip(coords, vel, strict=True)})
    plain.update(dict(zip(coords, pos, strict=True)))
    eqs = [e.subs(plain) for e in eqs]
    A, b = sp.linear_eq_to_matrix(eqs, [*acc, lam])
    args = [pos, vel, list(F), list(f), M, m, l, g]
    A_fn = sp.lambdify(args, A, modules="numpy")
    b_fn = sp.lambdify(args, b, modules="numpy")

    def solve(
        r_uav: Any,
        v_uav: Any,
        r_load: Any,
        v_load: Any,
        F_uav: Any,
        f_load: Any,
        M_: float,
        m_: float,
        l_: float,
        g_: float,
    ) -> tuple[np.ndarray, np.ndarray, float]:
        pos_ = [*np.asarray(r_uav, float), *np.asarray(r_load, float)]
        vel_ = [*np.asarray(v_uav, float), *np.asarray(v_load, float)]
        a = (pos_, vel_, list(np.asarray(F_uav, float)), list(np.asarray(f_load, float)))
        A_num = np.asarray(A_fn(*a, M_, m_, l_, g_), dtype=float)
        b_num = np.asarray(b_fn(*a, M_, m_, l_, g_), dtype=float).ravel()
        x = np.linalg.solve(A_num, b_num)
        return x[:3], x[3:6], float(-x[6] * l_)

    return CartesianDerivation(solve=solve, equations=eqs)


def explicit_form(symbols: dict[str, Any]) -> dict[str, Any]:
    """The explicit form written in ``docs/model.md`` (and implemented by the model).

    With ``G = F/M - f/m`` (the difference of the bodies' specific external forces;
    gravity cancels), ``n_a = dn/dalpha``, ``n_b = dn/dbeta``::

        alphadd = 2 tan(beta) alphad betad - (G . n_a) / (l cos^2 beta)
        betadd  = -sin(beta) cos(beta) alphad^2 - (G . n_b) / l
        T       = M m / (M + m) * (l (cos^2(beta) alphad^2 + betad^2) - G . n)
        (M + m) r_dd = F + f - (M + m) g e_z - m l n_dd
    """
    import sympy as sp

    s = symbols
    a, b, ad, bd = s["alpha"], s["beta"], s["alphad"], s["betad"]
    M, m, l, g = s["M"], s["m"], s["l"], s["g"]
    F = sp.Matrix([s["Fx"], s["Fy"], s["Fz"]])
    f = sp.Matrix([s["fx"], s["fy"], s["fz"]])
    G = F / M - f / m
    n = cable_direction_sym(a, b)
    n_a, n_b = n.diff(a), n.diff(b)
    add = 2 * sp.tan(b) * ad * bd - G.dot(n_a) / (l * sp.cos(b) ** 2)
    bdd = -sp.sin(b) * sp.cos(b) * ad**2 - G.dot(n_b) / l
    tension = M * m / (M + m) * (l * (sp.cos(b) ** 2 * ad**2 + bd**2) - G.dot(n))
    n_dd = (
        n_a * add
        + n_b * bdd
        + (n_a.diff(a) * ad**2 + 2 * n_a.diff(b) * ad * bd + n_b.diff(b) * bd**2)
    )
    r_dd = (F + f - m * l * n_dd) / (M + m) - sp.Matrix([0, 0, g])
    return {
        "xdd": r_dd[0],
        "ydd": r_dd[1],
        "zdd": r_dd[2],
        "alphadd": add,
        "betadd": bdd,
        "tension": tension,
    }


def paper_printed(symbols: dict[str, Any], add: Any, bdd: Any) -> dict[str, Any]:
    """The paper's printed translation/swing system, as reconstructed from the extracted text.

    ``U_x, U_y, U_z`` are the paper's thrust components, here ``Fx, Fy, Fz`` (no
    force on the load). The x, y, z equations of the paper contain the swing
    accelerations; ``add`` and ``bdd`` are substituted for them. The beta
    numerator's first line, displaced by the PDF extraction into the alpha
    equation, is put back into beta (see ``docs/model.md``).
    """
    import sympy as sp

    s = symbols
    a, b, ad, bd = s["alpha"], s["beta"], s["alphad"], s["betad"]
    M, m, l, g = s["M"], s["m"], s["l"], s["g"]
    Ux, Uy, Uz = s["Fx"], s["Fy"], s["Fz"]
    sa, ca, sb, cb = sp.sin(a), sp.cos(a), sp.sin(b), sp.cos(b)
    return {
        "xdd": (Ux - m * l * (bdd * cb - bd**2 * sb)) / (M + m),
        "ydd": (
            Uy
            - m
            * l
            * (
                bdd * sb * sa
                - add * cb * ca
                + bd**2 * cb * sa
                + ad**2 * cb * sa
                + 2 * ad * bd * sb * ca
            )
        )
        / (M + m),
        "zdd": (
            Uz
            - m
            * l
            * (
                bdd * sb * ca
                + add * cb * sa
                + bd**2 * cb * ca
                + ad**2 * cb * ca
                - 2 * ad * bd * sb * sa
            )
        )
        / (M + m)
        - g,
        "alphadd": (2 * M * l * sb * ad * bd - ca * Uy - sa * Uz) / (M * l * cb),
        "betadd": (-M * l * sb * cb * ad**2 - cb * Ux - sb * sa * Uy - sb * ca * Uz) / (M * l),
    }


def compare_with_paper(d: Derivation) -> dict[str, Any]:
    """Return ``paper - derived`` for each acceleration, simplified, with ``f = 0``.

    A zero means the paper's printed equation agrees with the derivation.
    """
    import sympy as sp

    s = d.symbols
    no_load_force = {s["fx"]: 0, s["fy"]: 0, s["fz"]: 0}
    derived = {k: d.equations[k].subs(no_load_force) for k in ACCELERATION_NAMES}
    paper = paper_printed(s, derived["alphadd"], derived["betadd"])
    # The paper's own swing accelerations in its x, y, z equations: also compare that way.
    paper_self = paper_printed(s, paper["alphadd"], paper["betadd"])
    out = {k: sp.simplify(paper[k] - derived[k]) for k in ACCELERATION_NAMES}
    out.update(
        {
            f"{k} (with the paper's own alphadd)": sp.simplify(paper_self[k] - derived[k])
            for k in ("xdd", "ydd", "zdd")
        }
    )
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the derived equations, the tension and the comparison with the paper."""
    import sympy as sp

    del argv
    d = derive()
    for name in (*ACCELERATION_NAMES, "tension"):
        print(f"{name} =")
        print(f"    {sp.sstr(d.equations[name])}")
        print()
    c = derive_cartesian()
    print("Cartesian form with a Lagrange multiplier (C = (|r_load - r|^2 - l^2)/2):")
    for e in c.equations:
        print(f"    0 = {sp.sstr(e)}")
    print()
    explicit = explicit_form(d.symbols)
    print("explicit form of docs/model.md minus derivation:")
    for name, expr in explicit.items():
        print(f"    {name}: {sp.sstr(sp.simplify(expr - d.equations[name]))}")
    print()
    print("paper (section 1.2, reconstructed) minus derivation, with no force on the load:")
    for name, diff in compare_with_paper(d).items():
        print(f"    {name}: {sp.sstr(diff)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""The numeric plant model against independent symbolic derivations (tools/derive_model.py).

Oracles: Lagrange's equations in (x, y, z, alpha, beta) solved by sympy; the
Cartesian two-body form with the cable as a constraint and a Lagrange multiplier;
scipy's rotation for the thrust direction; the paper's printed system.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from slungload.model import (
    Params,
    cable_tension,
    dynamics,
    dynamics_with_forces,
    load_position,
    load_velocity,
    thrust_world,
    translational_accelerations,
)
from tests.tolerances import MODEL_SYMBOLIC_ATOL, MODEL_SYMBOLIC_RTOL

pytest.importorskip("sympy")

REPO_ROOT = Path(__file__).resolve().parents[2]
N_SAMPLES = 300


def _load_tool(name: str) -> ModuleType:
    """Import ``tools/<name>.py`` (tools/ is not a package) under a private module name."""
    path = REPO_ROOT / "tools" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"_slungload_tools_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up while building
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def tool() -> ModuleType:
    return _load_tool("derive_model")


@pytest.fixture(scope="module")
def lagrange(tool):
    return tool.derive(simplify=False)


@pytest.fixture(scope="module")
def cartesian(tool):
    return tool.derive_cartesian()


def _random_case(rng: np.random.Generator) -> dict:
    """A random state, forces and parameter set, far enough from beta = +-90 deg."""
    return {
        "alpha": rng.uniform(-math.pi, math.pi),
        "beta": rng.uniform(-1.45, 1.45),  # |beta| < 83 deg
        "alphad": rng.uniform(-6.0, 6.0),
        "betad": rng.uniform(-6.0, 6.0),
        "F": rng.uniform(-40.0, 40.0, 3),
        "f": rng.uniform(-4.0, 4.0, 3),
        "params": Params(
            M=rng.uniform(0.3, 5.0),
            m=rng.uniform(0.02, 2.0),
            l=rng.uniform(0.1, 2.0),
            g=float(rng.choice([0.0, 9.81, rng.uniform(0.0, 20.0)])),
        ),
    }


def _lagrange_args(c: dict) -> tuple:
    p = c["params"]
    return (c["alpha"], c["beta"], c["alphad"], c["betad"], *c["F"], *c["f"], p.M, p.m, p.l, p.g)


def _state(c: dict, rng: np.random.Generator) -> np.ndarray:
    """Full 16-state with random position, attitude, velocity and body rates."""
    x = np.empty(16)
    x[0:3] = rng.uniform(-10.0, 10.0, 3)
    x[3:6] = rng.uniform(-1.2, 1.2, 3)
    x[6:8] = c["alpha"], c["beta"]
    x[8:11] = rng.uniform(-5.0, 5.0, 3)
    x[11:14] = rng.uniform(-3.0, 3.0, 3)
    x[14:16] = c["alphad"], c["betad"]
    return x


def test_translational_accelerations_equal_lagrange_equations(lagrange):
    rng = np.random.default_rng(20261212)
    for _ in range(N_SAMPLES):
        c = _random_case(rng)
        got = translational_accelerations(
            c["alpha"], c["beta"], c["alphad"], c["betad"], tuple(c["F"]), tuple(c["f"]),
            c["params"],
        )  # fmt: skip
        want = lagrange.accelerations(*_lagrange_args(c))
        want_tension = lagrange.tension(*_lagrange_args(c))
        np.testing.assert_allclose(
            got, [*want, want_tension], rtol=MODEL_SYMBOLIC_RTOL, atol=MODEL_SYMBOLIC_ATOL
        )


def test_thrust_world_is_body_z_axis_of_zyx_euler_rotation():
    rng = np.random.default_rng(1)
    for _ in range(N_SAMPLES):
        phi, theta, psi = rng.uniform(-math.pi, math.pi, 3)
        U1 = rng.uniform(0.0, 60.0)
        # intrinsic Z-Y-X: yaw psi, then pitch theta, then roll phi
        want = Rotation.from_euler("ZYX", [psi, theta, phi]).apply([0.0, 0.0, U1])
        np.testing.assert_allclose(
            thrust_world(U1, phi, theta, psi),
            want,
            rtol=MODEL_SYMBOLIC_RTOL,
            atol=MODEL_SYMBOLIC_ATOL,
        )


def test_dynamics_with_forces_equals_lagrange_equations_and_paper_attitude(lagrange):
    rng = np.random.default_rng(2)
    for _ in range(N_SAMPLES):
        c = _random_case(rng)
        p = c["params"]
        Ix, Iy, Iz = rng.uniform(0.01, 0.1, 3)
        p = Params(M=p.M, m=p.m, l=p.l, g=p.g, Ix=Ix, Iy=Iy, Iz=Iz, L=rng.uniform(0.1, 0.5))
        x = _state(c, rng)
        u = np.array([rng.uniform(0.0, 60.0), *rng.uniform(-2.0, 2.0, 3)])
        force_uav = rng.uniform(-5.0, 5.0, 3)
        thrust = Rotation.from_euler("ZYX", [x[5], x[4], x[3]]).apply([0.0, 0.0, u[0]])
        c_total = {**c, "F": thrust + force_uav, "params": p}

        dx = dynamics_with_forces(0.0, x, u, tuple(force_uav), tuple(c["f"]), p)

        np.testing.assert_array_equal(dx[:8], x[8:])
        xdd, ydd, zdd, add, bdd = lagrange.accelerations(*_lagrange_args(c_total))
        np.testing.assert_allclose(
            dx[[8, 9, 10, 14, 15]],
            [xdd, ydd, zdd, add, bdd],
            rtol=MODEL_SYMBOLIC_RTOL,
            atol=MODEL_SYMBOLIC_ATOL,
        )
        # The paper's simplified attitude equations, as the model states it uses them.
        phid, thetad, psid = x[11:14]
        attitude = [
            (p.L * u[1] + thetad * psid * (p.Iy - p.Iz)) / p.Ix,
            (p.L * u[2] + phid * psid * (p.Iz - p.Ix)) / p.Iy,
            (p.L * u[3] + phid * thetad * (p.Ix - p.Iy)) / p.Iz,
        ]
        np.testing.assert_allclose(
            dx[11:14], attitude, rtol=MODEL_SYMBOLIC_RTOL, atol=MODEL_SYMBOLIC_ATOL
        )
        # Without external forces, dynamics is dynamics_with_forces with zero forces.
        np.testing.assert_array_equal(
            dynamics(0.0, x, u, p), dynamics_with_forces(0.0, x, u, params=p)
        )


def test_load_kinematics_equal_differentiated_cable_offset(lagrange):
    rng = np.random.default_rng(3)
    for _ in range(N_SAMPLES):
        c = _random_case(rng)
        x = _state(c, rng)
        offset, offset_rate, _ = lagrange.cable_offset(
            c["alpha"], c["beta"], c["alphad"], c["betad"], 0.0, 0.0, c["params"].l
        )
        np.testing.assert_allclose(
            load_position(x, c["params"]),
            x[0:3] + np.asarray(offset, dtype=float),
            rtol=MODEL_SYMBOLIC_RTOL,
            atol=MODEL_SYMBOLIC_ATOL,
        )
        np.testing.assert_allclose(
            load_velocity(x, c["params"]),
            x[8:11] + np.asarray(offset_rate, dtype=float),
            rtol=MODEL_SYMBOLIC_RTOL,
            atol=MODEL_SYMBOLIC_ATOL,
        )


def test_accelerations_and_tension_equal_lagrange_multiplier_form(lagrange, cartesian):
    """UAV and load accelerations and the tension from the constrained two-body system."""
    rng = np.random.default_rng(4)
    for _ in range(N_SAMPLES):
        c = _random_case(rng)
        p = c["params"]
        x = _state(c, rng)
        u = np.array([rng.uniform(0.0, 60.0), 0.0, 0.0, 0.0])
        force_uav = rng.uniform(-5.0, 5.0, 3)
        thrust = Rotation.from_euler("ZYX", [x[5], x[4], x[3]]).apply([0.0, 0.0, u[0]])
        offset, offset_rate, _ = lagrange.cable_offset(
            c["alpha"], c["beta"], c["alphad"], c["betad"], 0.0, 0.0, p.l
        )
        r, v = x[0:3], x[8:11]
        a_uav, a_load, tension = cartesian.solve(
            r, v, r + np.asarray(offset, float), v + np.asarray(offset_rate, float),
            thrust + force_uav, c["f"], p.M, p.m, p.l, p.g,
        )  # fmt: skip

        dx = dynamics_with_forces(0.0, x, u, tuple(force_uav), tuple(c["f"]), p)
        # the load's acceleration implied by the model's swing accelerations
        _, _, offset_acc = lagrange.cable_offset(
            c["alpha"], c["beta"], c["alphad"], c["betad"], dx[14], dx[15], p.l
        )
        model_a_load = dx[8:11] + np.asarray(offset_acc, dtype=float)
        model_tension = cable_tension(x, u, p, tuple(force_uav), tuple(c["f"]))

        tol = {"rtol": MODEL_SYMBOLIC_RTOL, "atol": MODEL_SYMBOLIC_ATOL}
        np.testing.assert_allclose(dx[8:11], a_uav, **tol)
        np.testing.assert_allclose(model_a_load, a_load, **tol)
        np.testing.assert_allclose(model_tension, tension, **tol)
        # and the tension from the load's Newton equation, T = n . (f - m (a_load + g e_z))
        n = np.asarray(offset, dtype=float) / p.l
        newton = float(n @ (c["f"] - p.m * (model_a_load + np.array([0.0, 0.0, p.g]))))
        np.testing.assert_allclose(model_tension, newton, **tol)


def test_hover_tension_is_load_weight():
    p = Params()
    x = np.zeros(16)
    tension = cable_tension(x, [p.hover_thrust, 0.0, 0.0, 0.0], p)
    assert tension == pytest.approx(p.m * p.g, rel=MODEL_SYMBOLIC_RTOL, abs=MODEL_SYMBOLIC_ATOL)


def test_explicit_form_of_the_docs_equals_lagrange_equations(tool, lagrange):
    """The equations written in docs/model.md (tools/derive_model.explicit_form)."""
    import sympy as sp

    s = lagrange.symbols
    args = [s[n] for n in tool.ARGUMENT_NAMES]
    explicit = tool.explicit_form(s)
    names = [*tool.ACCELERATION_NAMES, "tension"]
    explicit_fn = sp.lambdify(args, [explicit[k] for k in names], modules="numpy")
    rng = np.random.default_rng(6)
    for _ in range(N_SAMPLES):
        c = _random_case(rng)
        want = [*lagrange.accelerations(*_lagrange_args(c)), lagrange.tension(*_lagrange_args(c))]
        np.testing.assert_allclose(
            explicit_fn(*_lagrange_args(c)),
            want,
            rtol=MODEL_SYMBOLIC_RTOL,
            atol=MODEL_SYMBOLIC_ATOL,
        )


def test_paper_printed_system_differs_only_in_sign_of_uy_in_alpha(tool, lagrange):
    """x, y, z, beta as printed (beta's first numerator line restored) equal the derivation;
    alpha as printed differs from it by exactly -2 cos(alpha) U_y / (M l cos(beta))."""
    import sympy as sp

    s = lagrange.symbols
    add_sym, bdd_sym = sp.symbols("alphadd betadd", real=True)
    printed = tool.paper_printed(s, add_sym, bdd_sym)
    args = [s[n] for n in tool.ARGUMENT_NAMES]
    printed_fn = {
        k: sp.lambdify([*args, add_sym, bdd_sym], e, modules="numpy") for k, e in printed.items()
    }
    rng = np.random.default_rng(5)
    tol = {"rtol": MODEL_SYMBOLIC_RTOL, "atol": MODEL_SYMBOLIC_ATOL}
    for _ in range(N_SAMPLES):
        c = {**_random_case(rng), "f": np.zeros(3)}  # the paper has no force on the load
        p = c["params"]
        derived = lagrange.accelerations(*_lagrange_args(c))
        at = (*_lagrange_args(c), derived[3], derived[4])
        for k, want in zip(tool.ACCELERATION_NAMES, derived, strict=True):
            got = printed_fn[k](*at)
            if k == "alphadd":
                want = want - 2.0 * math.cos(c["alpha"]) * c["F"][1] / (
                    p.M * p.l * math.cos(c["beta"])
                )
            np.testing.assert_allclose(got, want, err_msg=k, **tol)


def test_lateral_force_swings_alpha_positive():
    """Physics of the sign: a +y push on the UAV leaves the load behind at -y, i.e. alpha grows."""
    p = Params()
    x = np.zeros(16)
    dx = dynamics_with_forces(0.0, x, [p.hover_thrust, 0.0, 0.0, 0.0], (0.0, 1.0, 0.0), params=p)
    assert dx[9] > 0.0  # the UAV accelerates towards +y
    assert dx[14] > 0.0  # alpha accelerates positive: load at y_load - y = -l sin(alpha) < 0
    dx = dynamics_with_forces(0.0, x, [p.hover_thrust, 0.0, 0.0, 0.0], (1.0, 0.0, 0.0), params=p)
    assert dx[8] > 0.0
    assert dx[15] < 0.0  # beta decreases: load at x_load - x = l sin(beta) < 0

"""Hover equilibrium and linearisation of the plant with python-control, and Params validation.

Reference: at hover the load relative to the UAV is a pendulum of reduced mass
``M m / (M + m)`` in the effective gravity ``(M + m) g / M`` (the thrust
``(M + m) g`` accelerates the UAV alone), so both swing angles oscillate at
``sqrt((M + m) g / (M l))``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.model import DEFAULT_PARAMS, PARAM_NAMES, Params, as_params, dynamics
from tests.tolerances import LINEARIZATION_ATOL, LINEARIZATION_RTOL

control = pytest.importorskip("control")

PARAMETER_SETS = [
    pytest.param(Params(), id="table-1"),
    pytest.param(Params(M=0.5, m=1.5, l=1.2), id="heavy-load-long-cable"),
    pytest.param(Params(M=3.0, m=0.05, l=0.1, g=3.71), id="light-load-short-cable-mars"),
]
IALPHA, IBETA = 6, 7


def _plant(p: Params):
    return control.nlsys(
        updfcn=lambda t, x, u, params: dynamics(t, x, u, params),
        outfcn=None,
        states=16,
        inputs=4,
        outputs=16,
        params=p.to_dict(),
        name="slungload",
    )


@pytest.mark.parametrize("p", PARAMETER_SETS)
def test_hover_operating_point_is_total_weight(p):
    plant = _plant(p)
    # Outputs (= states) required to be zero, states and inputs free (a square system);
    # the translational and attitude accelerations must vanish (the other derivatives
    # are rates, zero at rest, whatever the input).
    op = control.find_operating_point(
        plant,
        np.zeros(16),
        [0.5 * p.hover_thrust, 0.1, -0.1, 0.1],
        np.zeros(16),
        deriv_indices=[10, 11, 12, 13],
    )
    np.testing.assert_allclose(
        op.inputs,
        [(p.M + p.m) * p.g, 0.0, 0.0, 0.0],
        rtol=LINEARIZATION_RTOL,
        atol=LINEARIZATION_ATOL,
    )
    np.testing.assert_allclose(dynamics(0.0, op.states, op.inputs, p), 0.0, atol=LINEARIZATION_ATOL)


@pytest.mark.parametrize("p", PARAMETER_SETS)
def test_linearisation_at_hover_has_swing_pairs_at_pendulum_frequency(p):
    omega = math.sqrt((p.M + p.m) * p.g / (p.M * p.l))
    lin = control.linearize(_plant(p), np.zeros(16), [(p.M + p.m) * p.g, 0.0, 0.0, 0.0])
    eigenvalues, eigenvectors = np.linalg.eig(lin.A)

    oscillatory = np.abs(eigenvalues.imag) > 0.5 * omega
    assert oscillatory.sum() == 4
    np.testing.assert_allclose(
        np.sort(eigenvalues[oscillatory].imag),
        [-omega, -omega, omega, omega],
        rtol=LINEARIZATION_RTOL,
        atol=LINEARIZATION_ATOL,
    )
    np.testing.assert_allclose(eigenvalues[oscillatory].real, 0.0, atol=LINEARIZATION_ATOL * omega)
    # The +j omega eigenspace is two-dimensional and spans both swing angles: one
    # pair is alpha's, the other beta's (their eigenvectors' swing rows are independent).
    positive = eigenvectors[:, oscillatory & (eigenvalues.imag > 0)]
    swing_rows = positive[[IALPHA, IBETA], :]
    singular_values = np.linalg.svd(swing_rows, compute_uv=False)
    assert singular_values.min() > 0.1 * singular_values.max()
    # Everything else is a rigid-body mode (position and attitude integrators) at zero.
    np.testing.assert_allclose(eigenvalues[~oscillatory], 0.0, atol=LINEARIZATION_ATOL * omega)


def test_linearisation_swing_alone_is_the_pendulum():
    """A pure alpha (or beta) deflection only couples to its own swing acceleration."""
    p = Params()
    omega2 = (p.M + p.m) * p.g / (p.M * p.l)
    A = control.linearize(_plant(p), np.zeros(16), [p.hover_thrust, 0.0, 0.0, 0.0]).A
    tol = {"rtol": LINEARIZATION_RTOL, "atol": LINEARIZATION_ATOL * omega2}
    np.testing.assert_allclose(A[14, IALPHA], -omega2, **tol)
    np.testing.assert_allclose(A[15, IBETA], -omega2, **tol)
    np.testing.assert_allclose(A[15, IALPHA], 0.0, **tol)
    np.testing.assert_allclose(A[14, IBETA], 0.0, **tol)
    # The UAV reacts to the swing: (M + m) y_dd = -m l n_y_dd, with alpha_dd = -omega^2 alpha.
    np.testing.assert_allclose(A[9, IALPHA], -p.m * p.l * omega2 / (p.M + p.m), **tol)
    np.testing.assert_allclose(A[8, IBETA], p.m * p.l * omega2 / (p.M + p.m), **tol)


# ---------------------------------------------------------------- Params validation


_BAD_VALUES = [0.0, -1.0, math.nan, math.inf, -math.inf, True, False, "1.0", None]
_BAD_CASES = [
    pytest.param(name, bad, id=f"{name}={bad!r}")
    for name in PARAM_NAMES
    for bad in _BAD_VALUES
    # g = 0 is allowed: the conservation checks switch gravity off
    if not (name == "g" and not isinstance(bad, bool) and bad == 0.0)
]


@pytest.mark.parametrize(("name", "bad"), _BAD_CASES)
def test_params_rejects_bad_value_naming_the_field(name, bad):
    with pytest.raises(ValueError, match=rf"Params\.{name}\b"):
        Params(**{name: bad})


def test_params_allows_zero_gravity_and_integers():
    assert Params(g=0.0).g == 0.0
    assert Params(M=2).M == 2


def test_params_defaults_are_table_1():
    assert Params().to_dict() == {
        "M": 1.8,
        "m": 0.2,
        "l": 0.3,
        "L": 0.2,
        "Ix": 0.03,
        "Iy": 0.03,
        "Iz": 0.04,
        "g": 9.81,
    }


def test_params_is_frozen():
    p = Params()
    with pytest.raises(AttributeError):
        p.M = 2.0  # type: ignore[misc]


def test_as_params_none_params_and_dict():
    assert as_params(None) == DEFAULT_PARAMS == Params()
    p = Params(M=2.5)
    assert as_params(p) is p
    q = as_params({"m": 0.5, "g": 0.0})
    assert q == Params(m=0.5, g=0.0)
    assert as_params({}) == Params()


def test_as_params_dict_with_unknown_key_names_it():
    with pytest.raises(ValueError, match="mass_load"):
        as_params({"mass_load": 0.2})


def test_as_params_dict_with_bad_value_names_the_field():
    with pytest.raises(ValueError, match=r"Params\.l\b"):
        as_params({"l": -0.3})


@pytest.mark.parametrize("bad", [[1.8, 0.2], (1.8,), 3.0, "Params"], ids=repr)
def test_as_params_rejects_other_types(bad):
    with pytest.raises(ValueError, match="params must be"):
        as_params(bad)

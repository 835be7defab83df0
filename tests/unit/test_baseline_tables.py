"""The baselines' scenario tables: ``[lqr]``, ``[adrc]``, ``[geometric]``, ``[mpc]``, ``[shaper]``.

Each controller's ``from_scenario`` reads its table; explicit options override it. The
gains a table's weights give are held against python-control (``lqr``, ``dlqr``), the
shaper's impulses against the hand-computed ZV shaper of the hover swing mode.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from slungload.control.adrc import ADRCController
from slungload.control.geometric import GeometricController
from slungload.control.lqr import LQIController, LQIWeights
from slungload.control.shaping import ShapedController, scenario_shaper
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario
from tests.tolerances import BASELINE_RICCATI_RTOL


def _paper(**overrides):
    return load_scenario("paper", overrides=overrides or None)


def test_default_tables_build_the_default_controllers():
    s = _paper()
    lqr = LQIController.from_scenario(s)
    assert lqr.weights == LQIWeights()
    assert lqr.integral_limit == LQIController.__dataclass_fields__["integral_limit"].default


def test_lqr_table_sets_the_weights_as_python_controls_lqr_says():
    base = LQIController.from_scenario(_paper())
    s = _paper(lqr={"thrust": 2.0 * LQIWeights().thrust, "swing": 50.0})
    ctrl = LQIController.from_scenario(s)
    d = ctrl.design
    assert d.R[0, 0] == 2.0 * LQIWeights().thrust and d.R[1, 1] == LQIWeights().moment
    assert d.Q[6, 6] == 50.0 and d.Q[7, 7] == 50.0
    K_ref, _, _ = control.lqr(d.A, d.B, d.Q, d.R)
    scale = np.abs(K_ref).max()
    np.testing.assert_allclose(d.K, K_ref, rtol=0, atol=BASELINE_RICCATI_RTOL * scale)
    # a dearer thrust gives a smaller thrust gain on the height error
    assert abs(d.K[0, 2]) < abs(base.design.K[0, 2])


def test_explicit_options_override_the_table():
    s = _paper(lqr={"thrust": 0.01, "swing": 50.0, "integral_limit": 3.0})
    ctrl = LQIController.from_scenario(s, weights={"swing": 7.0}, integral_limit=1.5)
    assert ctrl.weights.swing == 7.0 and ctrl.weights.thrust == 0.01  # only swing replaced
    assert ctrl.integral_limit == 1.5


def test_adrc_table_sets_the_bandwidths_and_b0():
    s = _paper(adrc={"tilt_wc": 25.0, "tilt_wo": 120.0, "height_wo": 12.0, "b0": 1.5})
    ctrl = ADRCController.from_scenario(s)
    phi, z, x = (ctrl.channels[c].config for c in ("phi", "z", "x"))
    assert (phi.wc, phi.wo, phi.b0) == (25.0, 120.0, 1.5)
    assert (z.wc, z.wo) == (1.7, 12.0)
    assert (x.wc, x.wo) == (1.6, 10.0)
    over = ADRCController.from_scenario(s, bandwidths={"yaw": (5.0, 30.0)})
    assert over.channels["psi"].config.wc == 5.0 and over.channels["phi"].config.wc == 25.0


def test_geometric_table_sets_the_gains():
    s = _paper(geometric={"kx": [1.0, 2.0, 3.0], "kq": 20.0, "feedforward": False})
    ctrl = GeometricController.from_scenario(s)
    assert ctrl.law_gains.kx == (1.0, 2.0, 3.0) and ctrl.law_gains.kq == 20.0
    assert ctrl.law_gains.kv == (6.0, 6.0, 6.0) and ctrl.feedforward is False


def test_mpc_table_sets_the_model_and_weights_as_python_controls_dlqr_says():
    pytest.importorskip("osqp")
    from slungload.control.mpc import MPCController

    s = _paper(mpc={"horizon": 7, "period": 0.02, "force": 0.2, "swing_max_deg": 5.0})
    ctrl = MPCController.from_scenario(s)
    assert ctrl.horizon == 7 and ctrl.mpc_period == 0.02
    assert ctrl.swing_max == pytest.approx(math.radians(5.0), rel=1e-15)
    assert ctrl.lag == 40.0 / 400.0  # kd / kp of controller.phi (paper: 400, 40)
    np.testing.assert_array_equal(np.diag(ctrl.R), [0.2] * 3)
    K_ref, _, _ = control.dlqr(ctrl.Ad, ctrl.Bd, ctrl.Q, ctrl.R)
    scale = np.abs(K_ref).max()
    np.testing.assert_allclose(ctrl.K, K_ref, rtol=0, atol=BASELINE_RICCATI_RTOL * scale)


def test_shaper_table_zv_at_the_nominal_swing_frequency():
    # hand-computed: w = sqrt((M + m) g / (M l)); ZV undamped: 1/2, 1/2 at 0, pi / w
    s = _paper(shaper={"kind": "zv"}, controller={"nominal": {"load_mass": 0.5}})
    w = math.sqrt((1.8 + 0.5) * 9.81 / (1.8 * 0.3))  # the nominal load, not the plant's 0.2
    shaper = scenario_shaper(s)
    assert shaper is not None and shaper.amplitudes == (0.5, 0.5)
    assert shaper.times[1] == pytest.approx(math.pi / w, rel=1e-12)
    shaped = ShapedController.from_scenario(s)
    assert shaped.shaper == shaper
    assert scenario_shaper(_paper()) is None
    given = scenario_shaper(_paper(shaper={"kind": "zvd", "frequency": 4.0}))
    assert given is not None and given.times[2] == pytest.approx(2.0 * math.pi / 4.0, rel=1e-12)


def test_a_sweep_sets_a_baseline_kind_and_sweeps_its_table():
    from slungload.studies.sweep import SweepPlan
    from slungload.studies.sweep.spec import spec_from_dict

    spec = spec_from_dict(
        {
            "base": "paper",
            "overrides": {"duration": 10.5, "controller": {"kind": "lqr"}},
            "parameter": [{"field": "lqr.swing", "values": [100.0, 400.0]}],
        },
        "s.toml",
    )
    plan = SweepPlan.from_spec(spec)
    runs = [plan.scenario(i) for i in range(plan.n_runs)]
    assert [s.controller.kind for s in runs] == ["lqr", "lqr"]
    assert [s.lqr.swing for s in runs] == [100.0, 400.0]
    assert LQIController.from_scenario(runs[1]).weights.swing == 400.0
    with pytest.raises(ConfigError, match=r"lqr\.swng"):
        SweepPlan.from_spec(
            spec_from_dict(
                {"base": "paper", "parameter": [{"field": "lqr.swng", "values": [1.0]}]}, "s.toml"
            )
        )

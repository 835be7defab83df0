"""Trade-off fronts: dominance, hypervolume and attainment by hand; objectives of known signals;
NSGA-II on an analytic problem whose Pareto front is known."""

from __future__ import annotations

import math
import random
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from slungload.cli import EXIT_BAD_INPUT, main
from slungload.errors import ConfigError
from slungload.studies import fronts as fr
from slungload.studies.work import Work

pytest.importorskip("pymoo")

ONE = Work(workers=1)  # evaluations in this process


def test_nondominated_by_hand():
    F = np.array([[1, 5], [2, 3], [3, 3], [4, 1], [2, 3], [5, 5]], dtype=float)
    # (3,3) is dominated by (2,3); (5,5) by all; the two equal (2,3) both stay
    assert fr.nondominated(F).tolist() == [True, True, False, True, True, False]
    assert fr.nondominated(np.zeros((0, 2))).tolist() == []


def test_dominated_share_by_hand():
    A = np.array([[1, 4], [2, 2], [4, 1]], dtype=float)
    B = np.array([[1.5, 1.5]])  # dominates (2,2) only
    assert fr.dominated_share(A, B) == pytest.approx(1 / 3)
    assert fr.dominated_share(B, A) == 0.0
    assert fr.dominated_share(A, A) == 0.0  # equal points do not dominate
    assert fr.dominated_share(A, np.zeros((0, 2))) == 0.0
    assert math.isnan(fr.dominated_share(np.zeros((0, 2)), A))


def test_hypervolume_two_objectives_by_hand():
    # staircase (1,3), (2,2), (3,1) against (4,4): 3*1 + 2*1 + 1*1 = 6
    F = np.array([[1, 3], [2, 2], [3, 1]], dtype=float)
    assert fr.hypervolume(F, [4, 4]) == pytest.approx(6.0, rel=1e-12)
    # a point beyond the reference in one objective adds nothing
    assert fr.hypervolume(np.vstack([F, [[0.5, 5]]]), [4, 4]) == pytest.approx(6.0, rel=1e-12)
    assert fr.hypervolume(np.zeros((0, 2)), [4, 4]) == 0.0


def test_hypervolume_three_objectives_union_of_boxes():
    # boxes [1,3]x[0,3]x[0,3]... against r = (3,3,3): points (1,1,2) and (2,2,1)
    # volumes 2*2*1 = 4 and 1*1*2 = 2, overlap [2,3]x[2,3]x[2,3] = 1: union 5
    F = np.array([[1, 1, 2], [2, 2, 1]], dtype=float)
    assert fr.hypervolume(F, [3, 3, 3]) == pytest.approx(5.0, rel=1e-12)


def test_reference_point_is_the_union_nadir_past_ten_percent():
    ideal, ref = fr.reference_point([np.array([[1.0, 10.0]]), np.array([[3.0, 2.0]])])
    assert ideal.tolist() == [1.0, 2.0]
    assert ref.tolist() == pytest.approx([3.0 + 0.2, 10.0 + 0.8])


def test_compare_fronts_rows_and_attainment():
    fronts = {"pid": [[1.0, 3.0], [3.0, 1.0]], "lqr": [[2.0, 2.0]]}
    c = fr.compare_fronts(fronts, ("tracking", "swing-peak"))
    assert c["reference"] == pytest.approx([3.2, 3.2])
    pid, lqr = c["rows"]
    # pid: 2.2*0.2 + 0.2*2.2 - 0.2*0.2 = 0.84; lqr: 1.2*1.2 = 1.44; box 2.2*2.2
    assert pid["hypervolume (m s² rad)"] == pytest.approx(0.84)
    assert lqr["hypervolume share"] == pytest.approx(1.44 / 4.84)
    assert pid["best tracking (m s²)"] == 1.0 and lqr["best swing-peak (rad)"] == 2.0
    assert c["dominated"] == {"pid": {"lqr": 0.0}, "lqr": {"pid": 0.0}}


@pytest.mark.parametrize(
    "text", ["tracking", "tracking,tracking", "tracking,swing", "tracking,swing-peak,effort,x"]
)
def test_parse_objectives_refuses_naming_the_allowed(text):
    with pytest.raises(ConfigError, match="tracking, swing-peak, effort"):
        fr.parse_objectives(text)


def test_objectives_of_known_signals():
    """e = 0.5 m on x only: ITAE = 0.5 T^2 / 2; swing peak 0.2 rad; thrust 1.5 N off hover."""
    T, n = 4.0, 4001
    t = np.linspace(0.0, T, n)
    params = SimpleNamespace(M=1.0, m=0.5, g=9.8)
    cols = {
        "x": np.full(n, 1.0), "x_ref": np.full(n, 1.5), "y": t, "y_ref": t,
        "z": np.zeros(n), "z_ref": np.zeros(n),
        "alpha": 0.2 * np.sin(2 * np.pi * t / T + 0.3), "beta": -0.1 * np.ones(n),
        "U1": np.full(n, 1.5 * 9.8 + 1.5),
    }  # fmt: skip

    class Run(SimpleNamespace):
        def __getitem__(self, key):
            return cols[key]

    scenario = SimpleNamespace(plant=SimpleNamespace(params=lambda: params), duration=T)
    run = Run(t=t, ok=True, scenario=scenario)
    got = fr.objective_values(run, ("tracking", "swing-peak", "effort"))
    assert got["cv"] == 0.0
    tracking, peak, effort = got["f"]
    assert tracking == pytest.approx(0.5 * T**2 / 2, rel=1e-12)
    assert peak == pytest.approx(0.2, rel=1e-6)
    assert effort == pytest.approx(1.5, rel=1e-12)
    failed = Run(**{**vars(run), "ok": False, "status": "failed", "t": t[: n // 4]})
    bad = fr.objective_values(failed, ("tracking", "swing-peak"))
    # flew a quarter of the run: 2 - 0.25 (the tuning cost's penalty, per FAILURE_PENALTY)
    assert bad["cv"] == pytest.approx(2.0 - (t[n // 4 - 1] / T))


def _bowl(x):
    """f1 = |x - a|^2, f2 = |x - b|^2, a = (0, 0), b = (1, 0): front sqrt(f1) + sqrt(f2) = 1."""
    return {"f": [x[0] ** 2 + x[1] ** 2, (x[0] - 1) ** 2 + x[1] ** 2], "cv": 0.0}


def test_nsga2_finds_the_analytic_front_deterministically():
    bounds = [(-1.0, 2.0), (-1.0, 1.0)]
    runs = []
    for global_seed in (1, 2):  # the global generators do not matter: only the seed given
        np.random.seed(global_seed)  # noqa: NPY002  # the legacy global state, on purpose
        random.seed(global_seed)
        runs.append(fr.front_search(_bowl, 2, bounds, [0.5, 0.5], 200, seed=3, work=ONE))
    X, F, _, pop, gens = runs[0]
    assert (pop, gens) == (10, 19) and X.shape == (200, 2) and F.shape == (200, 2)
    for a, b in zip(runs[0][:3], runs[1][:3], strict=True):
        assert np.array_equal(a, b)  # same seed, same evaluations, bit for bit
    assert X[0].tolist() == [0.5, 0.5]  # the starting point is the first member
    front = F[fr.nondominated(F)]
    # every front point lies on (or just off) the analytic front, and it spans it
    gap = np.sqrt(front[:, 0]) + np.sqrt(front[:, 1]) - 1.0
    assert gap.min() >= -1e-12 and np.median(gap) < 0.02
    assert front[:, 0].min() < 0.02 and front[:, 1].min() < 0.02
    other = fr.front_search(_bowl, 2, bounds, [0.5, 0.5], 200, seed=4, work=ONE)[0]
    assert not np.array_equal(other, X)


def test_tune_objectives_without_pymoo_names_the_extra(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "pymoo", None)
    argv = ["tune", "--objectives", "tracking,swing-peak", "--out", str(tmp_path / "o")]
    assert main(argv) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "tune --objectives needs pymoo" in err and "pip install 'slungload[fronts]'" in err
    assert not (tmp_path / "o").exists()


def test_tune_objectives_refuses_a_swing_weight(capsys, tmp_path):
    argv = ["tune", "--objectives", "tracking,swing-peak", "--swing-weight", "2",
            "--out", str(tmp_path / "o")]  # fmt: skip
    assert main(argv) == EXIT_BAD_INPUT
    assert "--swing-weight" in capsys.readouterr().err


def test_compare_tuned_of_a_broken_fronts_file_names_it(tmp_path, capsys):
    (tmp_path / fr.FRONTS_FILE).write_text('{"fronts": {}}')
    assert main(["compare", "--tuned", str(tmp_path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "fronts.json: not a fronts file of slungload tune --objectives" in err
    assert "Traceback" not in err


def test_compare_fronts_against_a_given_reference():
    fronts = {"pid": [[1.0, 3.0], [3.0, 1.0]], "lqr": [[2.0, 2.0]]}
    c = fr.compare_fronts(fronts, ("tracking", "swing-peak"), reference=(4.0, 4.0))
    pid, lqr = c["rows"]
    # pid: 3*1 + 1*3 - 1*1 = 5 of the box (4-1)*(4-1) = 9; lqr: 2*2 = 4
    assert c["reference"] == [4.0, 4.0]
    assert pid["hypervolume (m s² rad)"] == pytest.approx(5.0)
    assert pid["hypervolume share"] == pytest.approx(5 / 9)
    assert lqr["hypervolume (m s² rad)"] == pytest.approx(4.0)
    # a reference better than a front in one objective: that front adds nothing
    c = fr.compare_fronts(fronts, ("tracking", "swing-peak"), reference=(2.5, 4.0))
    assert c["rows"][1]["hypervolume (m s² rad)"] == pytest.approx(0.5 * 2.0)
    assert c["rows"][0]["hypervolume (m s² rad)"] == pytest.approx(1.5 * 1.0)


@pytest.mark.parametrize("text", ["1", "1,2,3", "1,nan", "a,b"])
def test_check_reference_wants_one_finite_value_per_objective(text):
    with pytest.raises(ConfigError, match=r"--reference: give one finite number per objective"):
        fr.check_reference(text, ("tracking", "swing-peak"))

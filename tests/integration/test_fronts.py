"""``tune --objectives``: interrupted at half and resumed, the same fronts bit for bit; its
folder read back by ``compare --tuned``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from slungload import experiment
from slungload.cli import main
from slungload.studies.fronts import FRONTS_FILE, nondominated
from tests.integration.test_resume import SHORT, interrupt_and_resume

pytest.importorskip("pymoo")

ARGV = ["tune", "--controller", "pid", "--objectives", "tracking,swing-peak",
        "--budget", "10", "--duration", SHORT]  # fmt: skip


def test_tune_objectives_interrupted_at_half_resumes_to_the_same_front(
    tmp_path, monkeypatch, capsys
):
    # 6 of 10: the initial population (5) and one run of the first generation
    interrupt_and_resume(tmp_path, monkeypatch, capsys, ARGV, 6)
    data = json.loads((tmp_path / "full" / FRONTS_FILE).read_text())["fronts"]["pid"]
    F = data["objective_values"]
    assert len(F) == 10 and data["front"]
    # the front written is the non-dominated set of the completed runs, by tracking
    ok = [i for i, cv in enumerate(data["constraint_violation"]) if cv == 0]
    mask = nondominated([F[i] for i in ok])
    expected = sorted((i for i, m in zip(ok, mask, strict=True) if m), key=lambda i: F[i])
    assert data["front"] == expected


@pytest.mark.slow
def test_compare_tuned_shows_the_fronts_of_a_fronts_folder(tmp_path, capsys):
    out = tmp_path / "f"
    argv = [*ARGV[:2], "pid,geometric", *ARGV[3:], "--workers", "1", "--out", str(out)]
    assert main(argv) == 0
    written = capsys.readouterr().out
    for name in ("fronts.csv", "fronts_dominated.csv", "front_pid.csv", "front_geometric.csv",
                 "fronts.png", FRONTS_FILE):  # fmt: skip
        assert (out / name).is_file(), name
    assert main(["compare", "--tuned", str(out)]) == 0
    shown = capsys.readouterr().out
    assert "hypervolume" in shown and "dominated by geometric" in shown
    assert shown.split("\n", 1)[1] == written.split("\n", 1)[1]  # the same tables as tune's
    assert main(["compare", "--tuned", str(out), "--reference", "1000,2"]) == 0
    assert "reference point: tracking 1000 m s², swing-peak 2 rad" in capsys.readouterr().out


class TunedHover:
    """A user's class with a tuning space: a constant thrust, ``thrust`` searched."""

    tuning_options = ("thrust",)

    def __init__(self, thrust=19.6, inner_period=0.01):
        self.thrust, self.inner_period = thrust, inner_period

    def reset(self):
        pass

    def update(self, t, measurement, reference):
        return (self.thrust, 0.0, 0.0, 0.0)


def test_a_users_class_gets_its_front_from_its_tuning_options(monkeypatch):
    from slungload.sim.scenario import load_scenario
    from slungload.studies.common import revalidated
    from slungload.studies.fronts import tune_front
    from slungload.studies.work import Work

    name = f"{__name__}:TunedHover"
    monkeypatch.setenv("SLUNGLOAD_ALLOW_PYTHON_CONTROLLERS", name)
    ctrl = {"kind": "python", "class_path": name, "options": {"thrust": 19.6}}
    scenario = revalidated(load_scenario("paper"), {"controller": ctrl}, "test")
    flown = []

    def runner(sc):
        flown.append(sc.controller.options["thrust"])
        return experiment.simulate(sc)

    work = Work(runner=runner, workers=1)
    res = tune_front(scenario, name, budget=10, seed=0, work=work, duration=float(SHORT))
    assert res.space.names == ("options.thrust",) and res.F.shape == (10, 2)
    # every run flew the scenario's thrust times the searched multiplier, the start first
    assert flown == pytest.approx(19.6 * 10.0 ** res.X[:, 0], rel=1e-12)
    assert res.X[0].tolist() == [0.0]
    assert len(res.front) >= 1 and np.all(res.CV[res.front] == 0)

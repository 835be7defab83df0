"""``slungload compare``: the paper's experiment end to end, on a shortened horizon."""

import json
import math

import pytest

from slungload.cli import main
from slungload.sim.scenario import load_scenario, scenario_to_toml
from slungload.studies.compare import PAPER_FIGURES, headline, run_comparison, write_comparison

PNG = b"\x89PNG\r\n\x1a\n"
FIGURES = ("fig4_trajectory.png", "fig5_position.png", "fig6_swing.png",
           "tracking_errors.png", "fuzzy_gains.png", "ablation_swing.png")  # fmt: skip


@pytest.fixture(scope="module")
def comparison():
    return run_comparison(load_scenario("paper", overrides={"duration": 6.0}))


def test_runs_are_pid_and_fuzzy_pid_on_every_channel(comparison):
    assert set(comparison.results) == set(comparison.ablation) == {"pid", "fuzzy-pid"}
    for kind, r in comparison.results.items():
        ctrl = r.scenario.controller
        assert {ctrl.channel_kind(c) for c in ("x", "y", "z", "phi", "theta", "psi",
                                                "alpha", "beta")} == {kind}  # fmt: skip
        assert r.ok
    # the fuzzy PID's base gains are the PID's gains (as in the paper)
    p, f = (comparison.results[k].scenario.controller for k in ("pid", "fuzzy-pid"))
    assert all((getattr(p, c).kp, getattr(p, c).ki, getattr(p, c).kd)
               == (getattr(f, c).kp, getattr(f, c).ki, getattr(f, c).kd)
               for c in ("x", "z", "phi", "alpha"))  # fmt: skip
    assert not comparison.ablation["pid"].scenario.controller.swing_enabled


def test_headline_figures_are_the_metrics(comparison):
    r = comparison.results["pid"]
    h = headline(r)
    assert h["x settling time (s)"] == r.metrics["position"]["x"]["settling_time"]
    assert h["beta swing error (deg)"] == pytest.approx(
        math.degrees(r.metrics["swing"]["beta"]["peak"]), rel=1e-15
    )
    # every figure the paper reports has a counterpart of ours
    assert set(PAPER_FIGURES["pid"]) <= set(h)


def test_the_swing_loop_lowers_the_swing_peaks(comparison):
    for kind in ("pid", "fuzzy-pid"):
        on = comparison.results[kind].metrics["swing"]
        off = comparison.ablation[kind].metrics["swing"]
        for a in ("alpha", "beta"):
            assert on[a]["peak"] < off[a]["peak"]


def test_written_folder(comparison, tmp_path):
    out = write_comparison(comparison, tmp_path / "res")
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == PNG, name
    summary = json.loads((out / "metrics.json").read_text())
    assert set(summary["ours"]) == {"pid", "fuzzy-pid"}
    # a 6 s run is not the paper's experiment: its figures are not put beside ours
    assert "paper" not in summary and "duration" in summary["paper_not_shown"]
    assert set(PAPER_FIGURES["pid"]) <= set(summary["ours"]["pid"])
    for tag in ("pid", "fuzzy_pid", "pid_no_swing", "fuzzy_pid_no_swing"):
        assert (out / f"scenario_{tag}.toml").exists()
        assert (out / f"timeseries_{tag}.parquet").exists()
        assert (out / f"timeseries_{tag}_10hz.csv").exists()
    assert "| x settling time (s) |" in (out / "comparison.md").read_text()


def test_cli_compare_writes_and_refuses_to_overwrite(tmp_path, capsys):
    scenario = tmp_path / "short.toml"
    scenario.write_text(scenario_to_toml(load_scenario("paper", overrides={"duration": 2.0})))
    out = tmp_path / "out"
    assert main(["compare", str(scenario), "--out", str(out), "--no-ablation"]) == 0
    printed = capsys.readouterr().out
    assert "fuzzy PID (ours)" in printed and "PID (paper)" not in printed
    assert "not the paper's experiment (it differs in duration)" in printed
    assert (out / "fig5_position.png").exists()
    before = sorted(p.name for p in out.iterdir())
    assert main(["compare", str(scenario), "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == before


def test_drawing_while_the_ablation_flies_writes_the_same_folder(comparison, tmp_path):
    """The command draws the main runs' figures while the ablation runs fly in another
    thread (the compiled loop runs without the GIL): the runs and every written file
    are those of the plain serial path, byte for byte."""
    import numpy as np

    drawn = tmp_path / "drawn"
    drawn.mkdir()
    overlapped = run_comparison(
        load_scenario("paper", overrides={"duration": 6.0}), draw_into=drawn
    )
    assert sorted(p.name for p in drawn.iterdir()) == sorted(FIGURES[:-1])  # not the ablation's
    for part in ("results", "ablation"):
        for kind, r in getattr(comparison, part).items():
            assert np.array_equal(r.data, getattr(overlapped, part)[kind].data), (part, kind)
    plain = write_comparison(comparison, tmp_path / "plain")
    both = write_comparison(overlapped, tmp_path / "both", figures=drawn)
    names = sorted(p.name for p in plain.iterdir())
    assert names == sorted(p.name for p in both.iterdir())
    for name in names:
        assert (plain / name).read_bytes() == (both / name).read_bytes(), name

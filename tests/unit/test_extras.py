"""A missing optional dependency is named, with its extra, before any simulation runs.

The module is hidden by ``sys.modules[name] = None`` (an import of it then raises
ImportError), so the tests run whether or not the extra is installed.
"""

import importlib
import sys

import pytest

from slungload._extras import EXTRA_MODULES, require_extra
from slungload.cli import EXIT_BAD_INPUT, main
from slungload.errors import MissingExtra, SlungloadError
from slungload.studies.work import Work


def _hide(monkeypatch, module):
    monkeypatch.setitem(sys.modules, module, None)


@pytest.mark.parametrize("extra", sorted(EXTRA_MODULES))
def test_require_extra_names_feature_module_and_install_line(monkeypatch, extra):
    _hide(monkeypatch, EXTRA_MODULES[extra])
    with pytest.raises(MissingExtra) as info:
        require_extra(extra, "the feature F")
    msg = str(info.value)
    assert msg.startswith("the feature F needs ") and EXTRA_MODULES[extra] in msg
    assert f"pip install 'slungload[{extra}]'" in msg
    # the command line's bad-input error, and an ImportError for import statements
    assert isinstance(info.value, SlungloadError) and isinstance(info.value, ImportError)


def test_require_extra_returns_the_module_when_present():
    pytest.importorskip("plotly")
    assert require_extra("report", "x") is sys.modules["plotly"]


def test_import_envs_without_gymnasium_names_the_rl_extra(monkeypatch):
    _hide(monkeypatch, "gymnasium")
    for name in [
        m for m in sys.modules if m == "slungload.envs" or m.startswith("slungload.envs.")
    ]:
        monkeypatch.delitem(sys.modules, name)
    with pytest.raises(ImportError, match=r"pip install 'slungload\[rl\]'"):
        importlib.import_module("slungload.envs")


def _no_flight(monkeypatch):
    """Make any simulation of the arena fail the test: the check must come first."""
    import slungload.studies.arena as arena

    def flown(*args, **kwargs):
        raise AssertionError("a simulation ran before the missing extra was reported")

    monkeypatch.setattr(arena, "simulate", flown)
    monkeypatch.setattr(arena, "scenario_controller", flown)


def test_compare_all_without_osqp_fails_before_the_first_flight(tmp_path, monkeypatch, capsys):
    _hide(monkeypatch, "osqp")
    _no_flight(monkeypatch)
    out = tmp_path / "arena"
    code = main(["compare", "--controllers", "all", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT, err
    assert "pip install 'slungload[arena]'" in err and '"mpc"' in err and "osqp" in err
    assert "Traceback" not in err and not out.exists()


def test_robustness_with_mpc_without_osqp_fails_before_any_run(monkeypatch):
    from slungload.sim.scenario import load_scenario
    from slungload.studies.robustness import run_robustness

    _hide(monkeypatch, "osqp")

    def runner(*args, **kwargs):
        raise AssertionError("a run started")

    with pytest.raises(MissingExtra, match=r"slungload\[arena\]"):
        run_robustness(load_scenario("paper"), controllers=["pid", "mpc"], work=Work(runner=runner))


def test_tune_with_mpc_without_osqp_fails_before_tuning_pid(monkeypatch, tmp_path, capsys):
    import slungload.studies.tuning as tuning

    _hide(monkeypatch, "osqp")

    def no_tuning(*args, **kwargs):
        raise AssertionError("tuning started")

    monkeypatch.setattr(tuning, "tune", no_tuning)
    code = main(["tune", "--controller", "pid,mpc", "--out", str(tmp_path / "t")])
    assert code == EXIT_BAD_INPUT
    assert "slungload[arena]" in capsys.readouterr().err


def test_scheduler_without_dask_fails_before_the_command_runs(monkeypatch, tmp_path, capsys):
    _hide(monkeypatch, "distributed")
    code = main(["compare", "--sensitivity", "--scheduler", "tcp://127.0.0.1:1",
                 "--out", str(tmp_path / "s")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "pip install 'slungload[cluster]'" in err


def test_report_without_plotly_names_the_report_extra(monkeypatch, tmp_path, capsys):
    _hide(monkeypatch, "plotly")
    assert main(["report", str(tmp_path)]) == EXIT_BAD_INPUT
    assert "pip install 'slungload[report]'" in capsys.readouterr().err


def test_mp4_without_imageio_ffmpeg_names_the_animation_extra(monkeypatch, tmp_path, capsys):
    _hide(monkeypatch, "imageio_ffmpeg")
    code = main(["run", "paper", "--animate", "mp4", "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert "pip install 'slungload[animation]'" in err and "--format gif" in err
    assert not (tmp_path / "r").exists()

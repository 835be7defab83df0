"""A user controller that raises: the run keeps its traceback, ``--debug`` shows it."""

import textwrap

import pytest

import slungload
from slungload.cli import main
from slungload.sim.simulator import ExitStatus

MODULE = textwrap.dedent(
    """
    def check(t):
        if t >= 0.5:
            raise RuntimeError("the user's bug")


    class Boom:
        inner_period = 0.01

        def reset(self):
            pass

        def update(self, t, measurement, reference):
            check(t)
            return (2.0 * 9.81, 0.0, 0.0, 0.0)
    """
)
RAISE_LINE = 4  # line of `raise RuntimeError` in MODULE (after its leading newline)


@pytest.fixture
def boom(tmp_path, monkeypatch):
    (tmp_path / "boom_ctrl.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(__import__("sys").modules, "boom_ctrl", raising=False)
    monkeypatch.setenv("SLUNGLOAD_ALLOW_PYTHON_CONTROLLERS", "boom_ctrl:Boom")  # our own code
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'duration = 1.0\n[controller]\nkind = "python"\nclass = "boom_ctrl:Boom"\n'
        '[trajectory]\nkind = "hover"\nposition = [0.0, 0.0, 3.0]\n[initial]\nz = 3.0\n'
    )
    return tmp_path, scenario


def test_the_result_keeps_the_traceback_to_the_users_line(boom):
    _folder, scenario = boom
    result = slungload.simulate(scenario)
    assert result.status is ExitStatus.CONTROLLER_ERROR
    assert result.reason == "Boom.update raised RuntimeError: the user's bug at t = 0.500 s"
    text = result.metadata["controller_traceback"]
    assert text.startswith("Traceback (most recent call last):")
    assert f'boom_ctrl.py", line {RAISE_LINE}, in check' in text
    assert "in update" in text and text.rstrip().endswith("RuntimeError: the user's bug")
    assert "UpdateTrace" not in text and "traced" not in text  # our wrapper is not shown
    # the controller object is left as it was (no wrapper left on it)
    from slungload.sim.build import scenario_controller

    ctrl = scenario_controller(result.scenario)
    assert "update" not in vars(ctrl)


def test_debug_prints_it_and_plain_runs_point_to_debug(boom, capsys):
    folder, scenario = boom
    out = folder / "r"
    assert main(["run", str(scenario), "--out", str(out), "--no-figures"]) == 1
    err = capsys.readouterr().err
    assert "boom_ctrl.py" not in err and "rerun with --debug" in err
    assert main(["--debug", "run", str(scenario), "--out", str(folder / "r2"),
                 "--no-figures"]) == 1  # fmt: skip
    err = capsys.readouterr().err
    assert "the controller raised:" in err
    assert f'boom_ctrl.py", line {RAISE_LINE}, in check' in err
    meta = (folder / "r2" / "metadata.json").read_text()
    assert "controller_traceback" in meta


def test_a_controller_without_an_instance_dict_runs_unwrapped(monkeypatch):
    from slungload.sim.run import UpdateTrace

    class Slotted:
        __slots__ = ()

        def update(self, t, y, ref):
            raise ValueError("x")

    obj = Slotted()
    with UpdateTrace(obj) as trace, pytest.raises(ValueError):
        obj.update(0.0, None, None)
    assert trace.text == ""

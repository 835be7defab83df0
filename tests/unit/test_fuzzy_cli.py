"""``slungload fuzzy ...`` and the fuzzy figures."""

import pytest

from slungload.cli import main
from slungload.fuzzy import paper_tuner, read_fis
from slungload.plots.fuzzy import plot_sets, plot_surfaces
from tests.unit.test_fuzzy_engine import dimmer

PNG = b"\x89PNG\r\n\x1a\n"


def test_export_writes_the_paper_tuner(tmp_path, capsys):
    p = tmp_path / "paper.fis"
    assert main(["fuzzy", "export", str(p)]) == 0
    assert read_fis(p) == paper_tuner()
    assert "49 rules" in capsys.readouterr().out


def test_export_toml_and_reexport_from_it(tmp_path):
    t = tmp_path / "t.toml"
    f = tmp_path / "t.fis"
    assert main(["fuzzy", "export", str(t)]) == 0
    assert main(["fuzzy", "export", str(f), "--tuner", str(t)]) == 0
    assert read_fis(f) == paper_tuner()


@pytest.mark.parametrize("cmd", ["surface", "sets"])
def test_figures_are_written(tmp_path, cmd):
    p = tmp_path / f"{cmd}.png"
    args = ["fuzzy", cmd, str(p)] + (["--points", "9"] if cmd == "surface" else [])
    assert main(args) == 0
    assert p.read_bytes()[:8] == PNG and p.stat().st_size > 10_000


def test_eval_prints_the_engine_values(capsys):
    assert main(["fuzzy", "eval", "0.5", "--", "-1.25"]) == 0
    out = dict(line.split(" = ") for line in capsys.readouterr().out.strip().splitlines())
    ref = paper_tuner().evaluate({"e": 0.5, "ec": -1.25})
    for name in ("dKp", "dKi", "dKd"):
        assert float(out[name]) == pytest.approx(float(ref[name]), rel=1e-11, abs=1e-12)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["fuzzy", "export", "{tmp}/x.txt"], "export writes .fis (MATLAB) or .toml"),
        (["fuzzy", "export", "{tmp}/nodir/x.fis"], "does not exist"),
        (["fuzzy", "sets", "{tmp}/x.png", "--tuner", "{tmp}/bad.fis"], "bad.fis:2: Type='sugeno'"),
        (["fuzzy", "sets", "{tmp}/x.png", "--tuner", "{tmp}/t.yaml"], "must be a .toml or .fis"),
        (["fuzzy", "surface", "{tmp}/x.png", "--points", "1"], "--points must be at least 3"),
        (["fuzzy", "eval", "1"], "eval needs 2 values"),
    ],
)
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, args, fragment):
    (tmp_path / "bad.fis").write_text("[System]\nType='sugeno'\n")
    code = main([a.replace("{tmp}", str(tmp_path)) for a in args])
    err = capsys.readouterr().err
    assert code == 2
    assert fragment in err and "Traceback" not in err


def test_plot_functions_return_figures():
    from matplotlib.figure import Figure

    fig = plot_sets(paper_tuner())
    assert isinstance(fig, Figure) and len(fig.axes) == 5
    assert [len(ax.lines) for ax in fig.axes] == [7] * 5
    fig = plot_surfaces(paper_tuner(), points=7)
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    with pytest.raises(ValueError, match="needs 2 inputs"):
        plot_surfaces(dimmer())

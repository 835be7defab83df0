"""The figure, report, animation and sweep-plot commands: outputs, formats, errors (exit 2)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from slungload.cli import main
from slungload.studies.sweep import run_sweep, spec_from_dict
from slungload.studies.work import Work

WIND = "disturbance.wind_force_uav.0"  # swept fields whose names stay as they are


def _swing_runner(scenario):
    """No simulation: the beta peak (rad) is a known function of the wind and initial swing."""
    m, ell = scenario.disturbance.wind_force_uav[0], scenario.initial.alpha
    status = "diverged" if m > 0.45 else "completed"
    return SimpleNamespace(
        status=status,
        reason="" if status == "completed" else "went away",
        t=np.array([0.0, scenario.duration]),
        metrics={"swing": {"beta": {"peak": 0.01 * m + ell}}},
    )


def _sweep(tmp_path, parameter, mode="grid", **kw):
    spec = spec_from_dict({"base": "paper", "mode": mode, "parameter": parameter, **kw}, "s.toml")
    out = tmp_path / "s.parquet"
    run_sweep(spec, out, work=Work(workers=1, runner=_swing_runner))
    return out


def test_plot_sweep_heat_map_holds_the_cell_means_in_degrees(tmp_path):
    from slungload.cli.plot import sweep_figure

    out = _sweep(tmp_path, [{"field": WIND, "values": [0.1, 0.2, 0.5]},
                            {"field": "initial.alpha", "values": [0.3, 0.6]}])  # fmt: skip
    fig = sweep_figure(out, "swing.beta.peak")
    image = fig.axes[0].images[0].get_array()
    expected = np.degrees([[0.01 * m + ell for m in (0.1, 0.2, 0.5)] for ell in (0.3, 0.6)])
    expected[:, 2] = np.nan  # m = 0.5 diverged: left out of the mean
    np.testing.assert_allclose(np.ma.filled(image, np.nan), expected, rtol=1e-12)
    assert "deg" in fig.axes[-1].get_ylabel()  # the colour bar says the unit
    assert main(["plot", "sweep", str(out), "--format", "svg"]) == 0
    assert (tmp_path / "s_swing_beta_peak.svg").read_bytes().startswith(b"<?xml")


def test_plot_sweep_scatter_draws_every_run(tmp_path):
    from slungload.cli.plot import sweep_figure

    out = _sweep(tmp_path, [{"field": WIND, "low": 0.1, "high": 0.5}, {"field": "initial.alpha",
                 "values": [0.3]}], mode="random", samples=12)  # fmt: skip
    fig = sweep_figure(out, "swing.beta.peak")
    ax = fig.axes[0]
    ok, bad = ax.lines[0], ax.lines[1]
    assert len(ok.get_xdata()) + len(bad.get_xdata()) == 12
    np.testing.assert_allclose(ok.get_ydata(), np.degrees(0.01 * ok.get_xdata() + 0.3),
                               rtol=1e-12)  # fmt: skip
    assert np.all(bad.get_xdata() > 0.45)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plot", "sweep", "{tmp}/none.parquet"], "no such file"),
        (["plot", "sweep", "{tmp}/s.parquet", "--metric", "swing.beta.pek"], "no metric column"),
        (["plot", "sweep", "{tmp}/s.parquet", "--out", "{tmp}/x.jpg"], "must end in .png"),
        (["plot", "sweep", "{tmp}/s.parquet", "--out", "{tmp}/x.png", "--format", "pdf"],
         "must end in .pdf"),
        (["report", "{tmp}/nowhere"], "no such folder"),
        (["animate", "{tmp}/nowhere"], "no such folder"),
        (["animate", "{tmp}", "--out", "{tmp}/a.avi"], "must end in .mp4 or .gif"),
        (["fuzzy", "sets", "{tmp}/x.jpg"], "must end in .png or .pdf or .svg"),
        (["fuzzy", "sets", "{tmp}/x.png", "--format", "svg"], "must end in .svg"),
        (["fuzzy", "sets", "{tmp}/x.png", "--width", "1"], "allowed: one-column (3.5 in)"),
        (["plot", "sweep", "{tmp}/s.parquet", "--width", "wide"], "two-column (7.16 in)"),
        (["animate", "{tmp}", "--view", "under"], "invalid choice: 'under'"),
        (["animate", "{tmp}", "--start", "-1"], "must be finite and >= 0"),
    ],
)  # fmt: skip
def test_bad_input_exits_2_naming_what_is_wrong(tmp_path, capsys, argv, message):
    _sweep(tmp_path, [{"field": WIND, "values": [0.1, 0.2]}])
    argv = [a.format(tmp=tmp_path) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_fuzzy_figures_in_vector_formats(tmp_path):
    assert main(["fuzzy", "sets", str(tmp_path / "sets.pdf")]) == 0
    assert main(["fuzzy", "surface", str(tmp_path / "s.svg"), "--points", "7"]) == 0
    assert main(["fuzzy", "sets", str(tmp_path / "sets.png"), "--dpi", "50"]) == 0
    assert (tmp_path / "sets.pdf").read_bytes().startswith(b"%PDF")
    assert b"<svg" in (tmp_path / "s.svg").read_bytes()
    from PIL import Image

    with Image.open(tmp_path / "sets.png") as im:
        assert im.size == (round(3 * 4.4 * 50), round(2 * 2.9 * 50))


def test_animate_without_imageio_ffmpeg_names_the_extra(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_ffmpeg(name, *args, **kwargs):
        if name.startswith("imageio_ffmpeg"):
            raise ImportError("no imageio_ffmpeg")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ffmpeg)
    assert main(["animate", str(tmp_path)]) == 2
    assert "slungload[animation]" in capsys.readouterr().err


@pytest.mark.slow
def test_run_writes_vector_figures_and_its_animation(tmp_path):
    from PIL import Image

    from slungload.plots.animation import frame_times
    from slungload.sim.scenario import load_scenario, scenario_to_toml

    scenario = tmp_path / "short.toml"
    s = load_scenario("paper", "fuzzy-pid", {"duration": 2.0, "simulation": {"engine": "python"}})
    scenario.write_text(scenario_to_toml(s))
    out = tmp_path / "run"
    argv = ["run", str(scenario), "--out", str(out), "--format", "svg", "--animate", "gif"]
    assert main(argv) == 0
    svgs = sorted(out.glob("*.svg"))  # trajectory, position, swing, tracking errors, gains
    assert len(svgs) == 5 and not list(out.glob("*.png")), [p.name for p in out.iterdir()]
    assert all(p.read_bytes().startswith(b"<?xml") for p in svgs)
    assert (out / "fuzzy_gains.svg").exists()
    with Image.open(out / "animation.gif") as im:
        assert im.n_frames == frame_times(2.0, fps=25, speed=2).size == 26
    pytest.importorskip("plotly")
    assert main(["report", str(out)]) == 0  # a single run's report
    html = (out / "report.html").read_text(encoding="utf-8")
    assert html.count('class="figure slungload-figure"') == 4  # 3-D, time series, gains, surfaces
    assert "fuzzy PID" in html and "position.x.rmse (m)" in html


def test_sweep_plot_writes_the_figure(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        'base = "paper"\ncontroller = "pid"\n[overrides]\nduration = 1.0\n'
        '[overrides.simulation]\nengine = "python"\n'
        f'[[parameter]]\nfield = "{WIND}"\nvalues = [0.0, 0.5]\n'
    )
    out = tmp_path / "s.parquet"
    argv = ["sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet", "--plot",
            "position.x.rmse", "--format", "pdf"]  # fmt: skip
    assert main(argv) == 0
    assert (tmp_path / "s_position_x_rmse.pdf").read_bytes().startswith(b"%PDF")
    assert main([*argv[:-4], "--overwrite", "--plot", "position.x.rmsee"]) == 2


def test_report_shows_an_arena_table_beside_the_paper(tmp_path):
    import json

    from slungload.cli.report import report_content

    arena = {"ours": {"pid": {"x RMSE (m)": 0.12, "beta swing error (deg)": 7.5},
                      "lqr": {"x RMSE (m)": 0.1, "beta swing error (deg)": 5.0}},
             "paper": {"pid": {"beta swing error (deg)": 5.7}}}  # fmt: skip
    (tmp_path / "arena.json").write_text(json.dumps(arena))
    content = report_content(tmp_path)
    assert "Arena" not in content.tables  # the arena's table is the metrics table, once
    assert content.metrics == [
        ("x RMSE (m)", {"PID (ours)": 0.12, "PID (paper)": None, "LQI (ours)": 0.1}),
        ("beta swing error (deg)", {"PID (ours)": 7.5, "PID (paper)": 5.7, "LQI (ours)": 5.0}),
    ]  # the names of the printed table (LQI, not lqr)


def test_plot_sweep_names_its_axes_from_the_schema_and_says_what_it_wrote(tmp_path, capsys):
    from slungload.cli.plot import parameter_label, sweep_figure

    out = _sweep(tmp_path, [{"field": WIND, "values": [0.1, 0.2, 0.5]},
                            {"field": "initial.alpha", "values": [0.3, 0.6]}])  # fmt: skip
    ax = sweep_figure(out, "swing.beta.peak").axes[0]
    # the schema: wind_force_uav "constant force on the UAV [x, y, z]" in N, index 0 is x
    assert ax.get_xlabel() == "constant force on the UAV, x (N)"
    assert ax.get_ylabel() == "swing angle alpha (rad)"
    assert parameter_label("plant.load_mass") == "load mass m (kg)"
    assert parameter_label("no.such.field") == "no.such.field"
    assert main(["plot", "sweep", str(out), "--width", "one-column", "--no-title"]) == 0
    written = tmp_path / "s_swing_beta_peak.png"
    assert capsys.readouterr().out.strip() == f"wrote {written}"
    from PIL import Image

    with Image.open(written) as im:
        assert im.size[0] == round(3.5 * 150)


def test_animate_refuses_a_window_outside_the_record(tmp_path, capsys):
    from slungload.studies.compare import Comparison, write_comparison
    from tests.viz_runs import short_runs

    folder = tmp_path / "cmp"
    write_comparison(Comparison(dict(short_runs()), {}), folder)
    argv = ["animate", str(folder), "--format", "gif", "--start", "2", "--end", "1"]
    assert main(argv) == 2
    assert "--end must be after --start" in capsys.readouterr().err
    assert main(["animate", str(folder), "--format", "gif", "--start", "50"]) == 2
    assert "holds no frame" in capsys.readouterr().err
    assert not list(folder.glob("animation*"))

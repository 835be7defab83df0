"""Our engine against two independent engines: scikit-fuzzy and fuzzylite's C++ CLI.

scikit-fuzzy is built here from the same system (sets, rules, grid); fuzzylite reads
the ``.fis`` file that we export, which also checks the export.
"""

import os
import shutil
import subprocess

import numpy as np
import pytest
import skfuzzy as skf
from skfuzzy import control as ctrl

from slungload.fuzzy import paper_tuner, write_fis
from tests.tolerances import (
    FUZZYLITE_DEFAULT_RANGE_FRACTION,
    FUZZYLITE_EXACT_ATOL,
    SKFUZZY_CENTROID_RANGE_FRACTION,
    SKFUZZY_CONVERGENCE_MIN_RATIO,
)

# skfuzzy 0.5 calls np.maximum(a, b, out) positionally, deprecated in numpy 2.4: not ours.
pytestmark = pytest.mark.filterwarnings("ignore:Passing more than 2 positional:DeprecationWarning")

FUZZYLITE = (
    "/usr/bin/fuzzylite" if os.path.exists("/usr/bin/fuzzylite") else shutil.which("fuzzylite")
)


def _points(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-3.0, 3.0, (n, 2))


# ------------------------------------------------------------------ scikit-fuzzy
def _sk_mf(mf, x):
    p = mf.params
    if mf.matlab_name == "trimf":
        return skf.trimf(x, list(p))
    if mf.matlab_name == "gaussmf":
        return skf.gaussmf(x, p[1], p[0])
    raise AssertionError(mf.matlab_name)


def skfuzzy_outputs(engine, x, input_points=6001):
    """scikit-fuzzy's ControlSystemSimulation of ``engine`` at points ``x`` (N, 2).

    Outputs are sampled on the same ``engine.resolution`` points as ours. skfuzzy
    interpolates input memberships linearly between the samples of its input
    universe; 6001 points (h = 1e-3) make that error ~h^2/8 * |mu''| ~ 3e-7 on the
    Gaussians and zero on the triangles (their corners lie on the grid).
    """
    ins = [ctrl.Antecedent(np.linspace(*v.universe, input_points), v.name) for v in engine.inputs]
    outs = [
        ctrl.Consequent(
            np.linspace(*v.universe, engine.resolution), v.name, defuzzify_method="centroid"
        )
        for v in engine.outputs
    ]
    for sv, v in zip(ins + outs, engine.inputs + engine.outputs, strict=True):
        for t in v.terms:
            sv[t.name] = _sk_mf(t.mf, sv.universe)
    rules = []
    for r in engine.rules:
        a, b = (ins[k][engine.inputs[k].term_names[r.antecedent[k] - 1]] for k in (0, 1))
        cons = tuple(
            o[v.term_names[c - 1]]
            for o, v, c in zip(outs, engine.outputs, r.consequent, strict=True)
        )
        rules.append(ctrl.Rule(a & b, cons))
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), flush_after_run=1)
    sim.input[engine.input_names[0]] = x[:, 0]
    sim.input[engine.input_names[1]] = x[:, 1]
    sim.compute()
    return {name: np.asarray(sim.output[name]) for name in engine.output_names}


def test_skfuzzy_agrees_at_random_points():
    tuner = paper_tuner()  # trapezoid centroid, like skfuzzy
    x = _points(300, seed=1)
    theirs = skfuzzy_outputs(tuner, x)
    ours = tuner.evaluate([x[:, 0], x[:, 1]])
    for v in tuner.outputs:
        width = v.universe[1] - v.universe[0]
        err = np.abs(ours[v.name] - theirs[v.name]).max()
        assert err <= SKFUZZY_CENTROID_RANGE_FRACTION * width, (v.name, err)


@pytest.mark.slow
def test_skfuzzy_difference_is_second_order():
    x = _points(60, seed=2)
    diffs = {}
    for res in (1001, 4001):
        tuner = paper_tuner().replace(resolution=res)
        theirs = skfuzzy_outputs(tuner, x)
        ours = tuner.evaluate([x[:, 0], x[:, 1]])
        diffs[res] = {k: np.abs(ours[k] - theirs[k]).max() for k in tuner.output_names}
    for k in diffs[1001]:
        assert diffs[1001][k] / diffs[4001][k] >= SKFUZZY_CONVERGENCE_MIN_RATIO, (k, diffs)


# ------------------------------------------------------------------ fuzzylite
needs_fuzzylite = pytest.mark.skipif(
    FUZZYLITE is None,
    reason="fuzzylite CLI not installed (Debian package 'fuzzylite'; CI installs it)",
)


def fuzzylite_outputs(tmp_path, engine, x, cells):
    """Export ``engine`` to .fis, let fuzzylite convert it to FLL (12 decimals) with
    ``Centroid cells`` instead of its FIS-import default 100, evaluate at ``x``."""
    fis = tmp_path / "engine.fis"
    write_fis(engine, fis)
    fll = tmp_path / "engine.fll"
    subprocess.run(
        [FUZZYLITE, "-i", str(fis), "-if", "fis", "-of", "fll", "-decimals", "12", "-o", str(fll)],
        check=True,
        capture_output=True,
        timeout=60,
    )
    text = fll.read_text()
    assert text.count("defuzzifier: Centroid 100") == len(engine.outputs)
    fll.write_text(text.replace("defuzzifier: Centroid 100", f"defuzzifier: Centroid {cells}"))
    fld = tmp_path / "inputs.fld"
    fld.write_text(
        " ".join(engine.input_names) + "\n" + "".join(f"{float(a)!r} {float(b)!r}\n" for a, b in x)
    )
    out = tmp_path / "outputs.fld"
    subprocess.run(
        [
            FUZZYLITE,
            "-i",
            str(fll),
            "-of",
            "fld",
            "-d",
            str(fld),
            "-o",
            str(out),
            "-decimals",
            "12",
            "-dheader",
            "true",
            "-dinputs",
            "true",
        ],
        check=True,
        capture_output=True,
        timeout=60,
    )
    lines = out.read_text().split("\n")
    assert lines[0].split() == [*engine.input_names, *engine.output_names]
    data = np.loadtxt(lines[1:])
    assert data.shape == (x.shape[0], 2 + len(engine.outputs))
    return {name: data[:, 2 + k] for k, name in enumerate(engine.output_names)}


@needs_fuzzylite
def test_fuzzylite_reproduces_us_exactly_with_its_conventions(tmp_path):
    # fuzzylite integrates the centroid by the midpoint rule over `cells` cells and
    # ignores rules activated below its macheps 1e-6; with the same conventions the
    # two engines do the same arithmetic.
    tuner = paper_tuner().replace(centroid_rule="midpoint", activation_threshold=1e-6)
    x = _points(300, seed=3)
    theirs = fuzzylite_outputs(tmp_path, tuner, x, cells=tuner.resolution)
    ours = tuner.evaluate([x[:, 0], x[:, 1]])
    for name in tuner.output_names:
        np.testing.assert_allclose(ours[name], theirs[name], rtol=0, atol=FUZZYLITE_EXACT_ATOL)


@needs_fuzzylite
def test_fuzzylite_agrees_with_our_defaults(tmp_path):
    tuner = paper_tuner()
    x = _points(300, seed=4)
    theirs = fuzzylite_outputs(tmp_path, tuner, x, cells=tuner.resolution - 1)
    ours = tuner.evaluate([x[:, 0], x[:, 1]])
    for v in tuner.outputs:
        width = v.universe[1] - v.universe[0]
        err = np.abs(ours[v.name] - theirs[v.name]).max()
        assert err <= FUZZYLITE_DEFAULT_RANGE_FRACTION * width, (v.name, err)

"""The paper's tuner against golden outputs written by fuzzylite (runs without the binary)."""

from pathlib import Path

import numpy as np

from slungload.fuzzy import paper_tuner
from tests.tolerances import FUZZYLITE_EXACT_ATOL

GOLDEN = Path(__file__).parent.parent / "data" / "fuzzy" / "paper_tuner_fuzzylite.tsv"


def test_matches_fuzzylite_golden_table():
    rows = [ln.split("\t") for ln in GOLDEN.read_text().splitlines() if not ln.startswith("#")]
    assert rows[0] == ["e", "ec", "dKp", "dKi", "dKd"]
    values = np.array(rows[1:], dtype=float)
    assert values.shape == (208, 5)
    assert np.any(np.abs(values[:, :2]) > 3.0)  # some inputs exercise the clipping
    tuner = paper_tuner().replace(centroid_rule="midpoint", activation_threshold=1e-6)
    ours = tuner.evaluate([values[:, 0], values[:, 1]])
    for k, name in enumerate(("dKp", "dKi", "dKd")):
        np.testing.assert_allclose(ours[name], values[:, 2 + k], rtol=0, atol=FUZZYLITE_EXACT_ATOL)

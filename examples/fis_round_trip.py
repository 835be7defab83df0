"""Export the paper's tuner as a MATLAB .fis file, read it back, and fly with it."""

import tempfile
from pathlib import Path

import numpy as np

import slungload
from slungload.fuzzy import paper_tuner, read_fis, write_fis

with tempfile.TemporaryDirectory() as folder:
    fis = Path(folder) / "paper.fis"
    write_fis(paper_tuner(), fis)
    tuner = read_fis(fis)
    e, ec = np.linspace(-3, 3, 5), np.zeros(5)
    print("dKp(e, 0) from the .fis file:", np.round(tuner.evaluate({"e": e, "ec": ec})["dKp"], 4))
    scenario = slungload.load_scenario(
        "paper",
        controller="fuzzy-pid",
        overrides={"duration": 5.0, "controller": {"tuner": str(fis)}},
    )
    result = slungload.simulate(scenario)
    print(f"5 s of the helix with the .fis tuner: {result.status.value}, "
          f"x RMSE {result.metrics['position']['x']['rmse']:.3f} m")  # fmt: skip

"""The readers' fuzzing at a size CI cannot afford: many more examples, a seed of your choice.

The test suite runs ``tests/unit/test_fuzz_readers.py`` with 100 derandomised examples
a test (a few seconds in all): scenario TOML, tuner TOML, ``.fis`` and sweep specs,
through the Python readers and through the command line (``sweep --dry-run``,
``fuzzy eval``), asserting that only our errors come out, that the command line exits
0 or 2 without a traceback and that a refusal names the file. This runs the same
tests with ``--examples`` examples each, drawn from ``--seed``:

    python tools/fuzz_readers.py                       # 5000 examples a test, seed 0
    python tools/fuzz_readers.py --examples 20000 --seed 7 -k fis

``--examples 500`` (6,800 examples in all) took 52 s on the 2-core test machine.
A failure prints the falsifying example (hypothesis shrinks it); add it to the
"found by fuzzing" cases of the test file once fixed. Extra arguments go to pytest
(``-k``, ``-x``, ``-n 4`` with xdist).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests" / "unit" / "test_fuzz_readers.py"


def main(argv: list[str] | None = None) -> int:
    """Run the fuzz tests with the examples and seed asked; return pytest's exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--examples", type=int, default=5000, help="examples a test")
    parser.add_argument("--seed", type=int, default=0, help="hypothesis seed")
    args, rest = parser.parse_known_args(argv)
    env = {
        **os.environ,
        "SLUNGLOAD_FUZZ_EXAMPLES": str(args.examples),
        "SLUNGLOAD_FUZZ_SEED": str(args.seed),
    }
    cmd = [sys.executable, "-m", "pytest", str(TESTS), "-q", f"--hypothesis-seed={args.seed}"]
    return subprocess.call([*cmd, *rest], env=env, cwd=ROOT)


if __name__ == "__main__":
    sys.exit(main())

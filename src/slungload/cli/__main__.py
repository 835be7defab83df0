"""``python -m slungload.cli ...``: the same as the ``slungload`` console script."""

from slungload.cli import run

run()

"""The trade-off fronts of a ``tune --objectives`` folder, as ``compare --tuned`` shows them."""

from __future__ import annotations

from pathlib import Path


def show_fronts(folder: Path, reference: str | None = None) -> bool:
    """Print the hypervolume and attainment tables of the fronts in ``folder``, if it has any.

    ``reference`` (``"21.5,0.13"``): the hypervolumes against that point instead of the
    file's.

    Returns
    -------
    bool
        False when ``folder`` holds no ``fronts.json`` (nothing printed).
    """
    from slungload.studies.fronts import comparison_text, read_fronts

    comparison = read_fronts(folder, reference)
    if comparison is None:
        return False
    print(f"trade-off fronts in {folder} ({', '.join(comparison['objectives'])})")
    print(comparison_text(comparison))
    return True

"""The trade-off fronts of a ``tune --objectives`` folder, as ``compare --tuned`` shows them."""

from __future__ import annotations

from pathlib import Path


def show_fronts(folder: Path) -> bool:
    """Print the hypervolume and attainment tables of the fronts in ``folder``, if it has any.

    Returns
    -------
    bool
        False when ``folder`` holds no ``fronts.json`` (nothing printed).
    """
    from slungload.studies.fronts import comparison_text, read_fronts

    comparison = read_fronts(folder)
    if comparison is None:
        return False
    print(f"trade-off fronts in {folder} ({', '.join(comparison['objectives'])})")
    print(comparison_text(comparison))
    return True

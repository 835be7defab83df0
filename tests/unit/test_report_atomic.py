"""The report a study writes is part of its folder's one atomic move.

Ctrl-C while ``report.html`` is drawn leaves no folder (not one without its report),
so the same command runs again without ``--overwrite``; the report drawn in the
temporary folder is byte for byte the one ``slungload report`` draws of the final one.
"""

from __future__ import annotations

import pytest

from slungload.cli.report import REPORT_NAME, report_inside, write_report
from slungload.studies.compare import Comparison, write_comparison
from tests.viz_runs import short_runs


@pytest.mark.slow  # three folders with their figures: about 10 s
def test_ctrl_c_while_the_report_is_drawn_leaves_no_folder_and_the_rerun_works(
    tmp_path, monkeypatch
):
    import slungload.plots.report as plots_report

    real = plots_report.report_html

    def interrupted(content):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots_report, "report_html", interrupted)
    out = tmp_path / "cmp"
    with pytest.raises(KeyboardInterrupt), report_inside(True):
        write_comparison(Comparison(dict(short_runs()), {}), out)
    assert list(tmp_path.iterdir()) == []  # no folder, no temporary

    monkeypatch.setattr(plots_report, "report_html", real)
    with report_inside(True):
        write_comparison(Comparison(dict(short_runs()), {}), out)  # no overwrite needed
    inside = (out / REPORT_NAME).read_bytes()
    after = write_report(out, tmp_path / "after.html").read_bytes()
    assert inside == after  # names the final folder, not the temporary it was built in
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []

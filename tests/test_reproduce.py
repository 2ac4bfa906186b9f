"""Issue 4: `slosh reproduce --quick` writes every figure of the paper's
comparison (Figs. 3-13) and a report with its metrics table."""

import json

import pytest

from slosh.cli import main

pytestmark = pytest.mark.slow
FIGURES = ["fig03", "fig04", "fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11", "fig12", "fig13"]


def test_reproduce_quick_writes_every_figure_and_the_report(tmp_path):
    assert main(["reproduce", "--quick", "--out", str(tmp_path)]) == 0
    for fig in FIGURES:
        pngs = list(tmp_path.glob(f"{fig}_*.png"))
        assert len(pngs) == 1 and pngs[0].stat().st_size > 10_000, fig
    report = (tmp_path / "report.md").read_text()
    data = json.loads((tmp_path / "report.json").read_text())
    assert sorted(data["files"]) == FIGURES
    for case in ("lr1", "lr2", "general2d", "insean"):
        assert f"| {case} |" in report
    assert "bifurcation, up branch" in report and "modulation period" in report
    print("MEASURED reproduce --quick wall [s]:", {k: round(v, 1) for k, v in data["wall_s"].items()})
    print(report)

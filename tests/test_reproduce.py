"""Issue 4: `slosh reproduce --quick` writes every figure of the paper's
comparison (Figs. 3-13) and a report with its metrics table."""

import json
import re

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
    # issue 15, item 5: the INSEAN SPH runs reach their end, with a bore table per forcing period
    bores = report.split("## INSEAN bores", 1)[1]
    for ratio in ("1.231", "1.319"):
        head = re.search(rf"omega/omega_r = {ratio}: T = ([0-9.]+) s, run to t = ([0-9.]+) s of ([0-9.]+) s", bores)
        assert head and "stopped" not in head.group(0), ratio
        assert float(head.group(2)) >= float(head.group(3)) - 0.01, ratio
        table = bores.split(head.group(0), 1)[1].split("omega/omega_r")[0]
        periods = [line for line in table.splitlines() if re.match(r"\| \d+ \|", line)]
        assert len(periods) == int(float(head.group(3)) / float(head.group(1)) + 1e-9) >= 5, ratio
    print("MEASURED reproduce --quick wall [s]:", {k: round(v, 1) for k, v in data["wall_s"].items()})
    print(report)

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


def test_full_takes_a_committed_sph_sweep_and_names_it(tmp_path, monkeypatch):
    """FULL takes the SPH RAO of a committed sweep folder (here one whose
    sweep ran in parts) instead of computing it: the rows are the folder's, and the figure's legend, caption
    and the report's "RAO data" row name its resolution and points. A scene
    without such a folder is computed (here the modal RAO only, tiny)."""
    from dataclasses import replace

    from studies import reproduce as rp
    from studies.rao import parse_range, sweep
    from scene import load_scene

    data = tmp_path / "data"
    scene = load_scene("lr1", ["output.plots=false", "sph.resolution=3", "modal.modes=8"])
    # a sweep run in parts and not merged yet: its part's rows count
    sweep(scene, parse_range("0.9:0.9:0.1"), "up", data / rp.COMMITTED["lr1"] / "part-up", 3, 2, "sph",
          scheduler="serial")
    found = rp.committed_sph("lr1", data)
    assert found is not None
    rows, label, source = found
    assert label == "SPH h/dx = 3" and len(rows) == 1 and rows[0]["omega_ratio"] == 0.9
    assert f"docs/data/{rp.COMMITTED['lr1']}: h/dx = 3, walls ghosts, 1 points (--periods 3)" in source
    assert rp.committed_sph("lr2", data) is None and rp.committed_sph("insean", data) is None
    # a sweep with particle shifting says so in the legend and the source
    settings_file = data / rp.COMMITTED["lr1"] / "part-up" / "sweep.json"
    ident = json.loads(settings_file.read_text())
    settings_file.write_text(json.dumps({**ident, "sph.shifting": True}))
    _, label_s, source_s = rp.committed_sph("lr1", data)
    assert label_s == "SPH h/dx = 3, shifting" and "h/dx = 3, walls ghosts, shifting, 1 points" in source_s
    settings_file.write_text(json.dumps(ident))

    settings = replace(rp.QUICK, name="full", modal_ratios={"lr1": (0.9, 1.0, 0.1)}, modal_periods=20, committed=True)
    metrics, times = [], {}
    monkeypatch.setattr(rp, "DATA", data)
    _, modal, (sph, label2, source2) = rp._rao("lr1", settings, tmp_path / "out", "serial", metrics, times)
    assert [(r["omega_ratio"], r["eta_100_max"]) for r in sph] == [(0.9, rows[0]["eta_100_max"])]
    assert label2 == label and source2 == source and ("lr1", "sph", "RAO data", source) in metrics
    assert len(modal) == 4 and not (tmp_path / "out" / "rao_lr1_sph").exists()


def test_full_figures_10_and_11_come_from_the_committed_insean_sweep(tmp_path):
    """`--figures 10,11` makes Figs. 10 and 11 alone: FULL reads the INSEAN SPH
    RAO from the clone's committed folder (no SPH point is computed here), and
    report.md names that folder; no other figure is made. The modal sweep is
    shortened (it leaves its range at every INSEAN frequency)."""
    from dataclasses import replace

    from studies import reproduce as rp

    settings = replace(rp.FULL, modes=8, modal_ratios={"insean": (1.0, 1.1, 0.1)}, modal_periods=10)
    res = rp.reproduce(settings, tmp_path, "serial", rp.parse_figures("10,11"))
    assert sorted(res["files"]) == ["fig10", "fig11"]
    assert sorted(p.name.split("_")[0] for p in tmp_path.glob("fig*.png")) == ["fig10", "fig11"]
    assert not (tmp_path / "rao_insean_sph").exists() and not (tmp_path / "rao_lr1_modal").exists()
    data = [m for m in res["metrics"] if m[2] == "RAO data"]
    assert len(data) == 1 and data[0][3].startswith(f"docs/data/{rp.COMMITTED['insean']}: h/dx = 6"), data
    report = (tmp_path / "report.md").read_text()
    assert data[0][3] in report and "INSEAN bores" not in report
    # the modal system leaves its range at every INSEAN frequency: nothing to compare the SPH against
    assert [m for m in res["metrics"] if m[1] == "modal" and "out of range" in m[2]] == \
        [("insean", "modal", "points not steady / out of range", "4 / 4 of 4")]
    assert not [m for m in res["metrics"] if m[1] == "sph vs modal"]

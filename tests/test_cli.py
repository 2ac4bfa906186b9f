"""The slosh CLI: contract of each command (the FMU runs are integration tests)."""

import csv
import json
import subprocess
import sys

import pytest

from slosh.cli import main


def test_scenes_and_show(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in ("lr1", "lr2", "general2d", "insean", "still"):
        assert name in out
    assert main(["show", "lr1", "--set", "motion.sway.omega_ratio=0.9"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["motion"]["sway"]["omega"] == pytest.approx(0.9 * d["omega_r"])


def test_bad_scene_exits_2_with_one_clear_line():
    p = subprocess.run([sys.executable, "-m", "slosh.cli", "show", "lr1", "--set", "fluid.depth=-1"],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert p.stderr.strip() == "slosh: error: fluid.depth: = -1 is out of range: allowed in (0, tank.height = 0.3) m"


@pytest.mark.integration
def test_run_writes_signals_comparison_and_plots(tmp_path):
    assert main(["run", "lr1", "--t-end", "3", "--out", str(tmp_path)]) == 0
    rows = list(csv.reader(open(tmp_path / "signals.csv")))
    assert rows[0][0] == "time" and "modal.eta_095" in rows[0] and "motion.sway_acc" in rows[0]
    assert len(rows) == 1 + 301
    rep = json.loads((tmp_path / "comparison.json").read_text())
    assert rep["completed"] and "modal" in rep["probes"]["eta_100"]
    for png in ("probes.png", "motion.png", "loads.png"):
        assert (tmp_path / png).stat().st_size > 1000


@pytest.mark.integration
def test_run_with_both_solvers_compares_them(tmp_path):
    assert main(["run", "lr1", "--solvers", "modal,sph", "--t-end", "0.5", "--set", "sph.resolution=4",
                 "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "comparison.json").read_text())
    probes = {p["probe"] for p in rep["pairs"] if p["a"] == "modal" and p["b"] == "sph"}
    assert probes == {"eta_095", "eta_099", "eta_100"}


def test_rao_contract(tmp_path):
    assert main(["rao", "lr1", "--solver", "modal", "--omega-ratio", "0.9:1.0:0.05", "--direction", "both",
                 "--periods", "10", "--window", "2", "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader(open(tmp_path / "rao.csv")))
    values = ["eta_095_max", "eta_099_max", "eta_100_max", "eta_100_min", "eta_095_mean", "eta_099_mean", "eta_100_mean"]
    assert list(rows[0]) == ["omega_ratio", "direction", *[c + s for c in values for s in ("", "_lo", "_hi")],
                             "valid", "periods", "periods_used", "steady", "shared"]
    assert sorted((r["direction"], float(r["omega_ratio"])) for r in rows) == [
        ("down", 0.9), ("down", 0.95), ("down", 1.0), ("up", 0.9), ("up", 0.95), ("up", 1.0)]
    for r in rows:
        assert float(r["eta_100_max"]) > 0 > float(r["eta_100_min"])
    assert (tmp_path / "rao.png").exists()


@pytest.mark.integration
def test_a_run_whose_solver_stopped_says_so_last_and_exits_1(tmp_path, capsys):
    """INSEAN's modal state leaves its range at 5.35 s: the run stops the solver there, its last line and its
    exit status say the same; a run that ends whole says so too."""
    assert main(["run", "insean", "--solvers", "modal", "--t-end", "8", "--set", "output.plots=false",
                 "--out", str(tmp_path / "a")]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("insean: STOPPED at t = 5.35 s")
    assert lines[-1] == "  exit status 1: not every solver ran to the end (modal stopped at t = 5.35 s)"
    assert main(["run", "lr1", "--t-end", "1", "--set", "output.plots=false", "--out", str(tmp_path / "b")]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == "  exit status 0: every solver ran to the end"

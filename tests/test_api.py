"""slosh's Python API (slosh.api, docs/api.md): the CLI's operations as
functions that return data; the same numbers as the CLI's files."""

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

import slosh
from cosim.compare import compare_run
from cosim.master import Flag, RunResult
from slosh.cli import main


def test_scene_overrides_in_both_spellings_and_errors_name_the_field():
    a = slosh.scene("lr1", **{"sph.resolution": 7, "motion.sway.omega_ratio": 1.02})
    b = slosh.scene("lr1", sph__resolution=7, motion__sway__omega_ratio=1.02)
    assert a == b and a.sph.resolution == 7 and a.motion.sway.omega == pytest.approx(1.02 * a.omega_r)
    with pytest.raises(slosh.SceneError) as exc:
        slosh.scene("lr1", sph__resolution=-1)
    assert exc.value.field == "sph.resolution" and "-1" in str(exc.value) and "[2, 400]" in str(exc.value)
    with pytest.raises(slosh.SceneError, match="run.solvers"):
        slosh.run(a, solvers=["modal", "modal"])  # refused before anything is built
    with pytest.raises(slosh.SceneError, match="run.t_end"):
        slosh.run(a, t_end=0.0)


@pytest.mark.integration
def test_run_returns_the_signals_of_slosh_run_and_writes_nothing_without_out(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sc = slosh.scene("lr1", **{"run.t_end": 1.0})
    r = slosh.run(sc, solvers=["modal"])
    assert list(tmp_path.iterdir()) == [] and r.files == {} and r.completed
    assert main(["run", "lr1", "--set", "run.t_end=1.0", "--solvers", "modal", "--out", str(tmp_path / "cli")]) == 0
    with open(tmp_path / "cli" / "signals.csv") as f:
        rows = list(csv.reader(f))
    assert list(r.signals.dtype.names) == rows[0]
    assert np.array_equal(np.array(rows[1:], dtype=float), np.column_stack([r.signals[n] for n in rows[0]]))
    assert r.comparison["probes"]["eta_100"]["modal"]["max"] == r.comparison["solvers"]["modal"]["probes"][
        "eta_100"]["max"]
    assert [p.name for p in r.plot(tmp_path / "plots")] == ["probes.png", "motion.png", "loads.png"]


def test_a_solver_flagged_early_keeps_its_own_summary_over_its_own_span():
    """compare_run: the pair is compared up to the first flag, each solver is
    summarised over its own valid part (the other solver's flag does not cut it)."""
    sc = slosh.scene("lr1", **{"run.t_end": 10.0, "run.solvers": ["modal", "sph"]})
    t = np.arange(0.0, 10.0 + 1e-9, 0.01)
    cols = ["time"] + [f"{s}.{p}" for s in ("modal", "sph") for p in ("eta_095", "eta_099", "eta_100")]
    grow = 0.01 * t / 10.0 * np.sin(sc.motion.sway.omega * t)  # the SPH's wave grows all run long
    res = RunResult(cols, rows=np.column_stack([t] + [0.5 * grow] * 3 + [grow] * 3).tolist(),
                    flags=[Flag("modal", 4.0, "steepness", "masked")])
    rep = compare_run(sc, res)
    assert rep["window_s"][1] < 4.0 and rep["solvers"]["modal"]["window_s"][1] < 4.0
    assert rep["solvers"]["sph"]["window_s"][1] == pytest.approx(10.0)
    assert rep["solvers"]["sph"]["probes"]["eta_100"]["max"] > 2.0 * rep["probes"]["eta_100"]["sph"]["max"]


@pytest.mark.integration
def test_rao_returns_the_rows_of_rao_csv(tmp_path):
    sc = slosh.scene("lr1")
    rows = slosh.rao(sc, "0.9:1.1:0.1", periods=40, out=tmp_path / "w")
    with open(tmp_path / "w" / "rao.csv") as f:
        table = list(csv.DictReader(f))
    assert len(rows) == len(table) == 3
    assert [float(r["omega_ratio"]) for r in table] == list(rows["omega_ratio"])
    assert np.allclose([float(r["eta_100_max"]) for r in table], rows["eta_100_max"], rtol=1e-9)
    again = slosh.rao(sc, [0.9, 1.0, 1.1], periods=40)  # no folder: the same values
    assert np.array_equal(again["eta_100_max"], rows["eta_100_max"])


@pytest.mark.integration
def test_the_python_api_example_runs(tmp_path):
    """examples/python_api/vary_frequency.py: both solvers (one frequency here), one plot."""
    sys.path.insert(0, str(Path(__file__).parent.parent / "examples" / "python_api"))
    try:
        import vary_frequency
        crest = vary_frequency.main(["--out", str(tmp_path), "--t-end", "2", "--ratios", "1.02"])
    finally:
        sys.path.pop(0)
    assert (tmp_path / "crest.png").stat().st_size > 0
    assert all(len(v) == 1 and all(np.isfinite(v)) for v in crest.values())


@pytest.mark.integration
def test_the_host_files_as_data(tmp_path):
    """slosh.osp and slosh.ssp return what they wrote (the CLI's osp and ssp call them)."""
    import zipfile

    sc = slosh.scene("lr1")
    res = slosh.osp(sc, tmp_path / "osp")
    assert res["structure"].read_text().startswith("<?xml") and set(res["fmus"]) == {"TankMotion", "ModalSloshing"}
    path = slosh.ssp(sc, tmp_path / "lr1.ssp")
    with zipfile.ZipFile(path) as z:
        assert "SystemStructure.ssd" in z.namelist()


def test_a_scene_name_works_where_a_scene_does():
    """slosh.run and slosh.rao take a built-in name (or a TOML path) as slosh.scene would (issue 47), and a bad
    solver's message lists 'none' too."""
    r = slosh.run("lr1", solvers=["modal"], t_end=0.2)
    assert r.scene.name == "lr1" and r.signals["modal.eta_100"].size == 21
    rows = slosh.rao("lr1", "0.9:0.9:0.1", periods=20)
    assert rows.size == 1
    with pytest.raises(ValueError, match="'none'"):
        slosh.rao("lr1", "0.9:0.9:0.1", solver="fem")

"""The benchmark code runs, on tiny cases (issue 5: no timed assertions; the
benchmarks write the figures, these tests only check that their pieces
compute what they say). Each case runs in about a second with the numba
cache filled by the rest of the suite."""

import importlib
import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).parent.parent / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCH))
    yield lambda name: importlib.import_module(name)
    sys.path.remove(str(BENCH))


def test_martin_moyce_case_and_its_error_measure(bench):
    cases = bench("common")
    te, ze = cases.mm_experiment()
    assert cases.mm_front_error(te, ze) == 0.0
    assert cases.mm_front_error(te, 1.1 * ze) == pytest.approx(0.1)
    T, Z, wall, nf, s = cases.mm_dam_break(6)  # 3 x 6 particles
    assert nf == 18 and T[-1] >= cases.MM_T_END and Z[-1] > Z[0] >= 0.5  # the front moved out from x = a
    assert cases.mm_sph_config(6, alpha=0.01).alpha == pytest.approx(0.01)


def test_sph_core_profile_accounts_for_the_step(bench):
    prof = bench("pysph_compare").profile_sph_core(6, 0.0, steps=2)
    shares = [k["share"] for k in prof["kernels"].values()]
    assert {"build_cells", "gather", "fluid_rhs", "renormalize", "update_ghosts"} <= set(prof["kernels"])
    assert prof["kernels"]["fluid_rhs"]["calls_per_step"] == 4  # RK4: four right-hand sides
    assert 0.0 < sum(shares) <= 1.0 and prof["python_and_numpy_share"] == pytest.approx(1.0 - sum(shares))


@pytest.mark.skipif(not (BENCH / ".venv-pysph" / "bin" / "python").exists(),
                    reason="PySPH's virtual environment is made by benchmarks/pysph_compare.py on first use")
def test_pysph_case_runs(bench, tmp_path, monkeypatch):
    """Given a relative output path, as `--out results/x.json` is (the case runs in that path's folder)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    r = bench("pysph_compare").run_pysph(BENCH / ".venv-pysph" / "bin" / "python", 10, 0.01, 1,
                                         Path("out") / "case.json")
    assert r["particles"] == 50 and r["front_error"] < 0.5


def test_modal_sums_benchmark_pieces(bench):
    ms = bench("modal_sums")
    assert ms.rhs_cost(8, "fft", 3) > 0.0
    rows = [{"modes": 64, "direct_s": 1.0, "fft_s": 2.0}, {"modes": 256, "direct_s": 2.0, "fft_s": 1.0}]
    assert ms.crossing(rows) == pytest.approx(128.0)  # log-log midpoint
    d = ms.run_difference(4)
    assert d["max_abs_diff_m"] < 1e-9 * d["max_abs_eta_m"]  # round-off only: the FFT sums are exact


def test_speed_accuracy_pieces(bench, tmp_path, fmus):
    sa = bench("speed_accuracy")
    t = np.linspace(0.0, 10.0, 1001)
    assert sa.rel_rms(t, 1.1 * np.sin(t), t, np.sin(t), 2 * np.pi) == pytest.approx(0.1, rel=1e-6)
    t, eta, wall = sa.modal_series(4, 0.05, 0.5)
    assert t.size == eta.size == 11 and np.isfinite(eta).all()
    t, eta, wall, nf = sa.sph_series(3, 0.05)
    assert nf > 0 and t[-1] == pytest.approx(0.05, abs=0.011)
    t, eta, wall = sa.cosim_series("modal", 0.05, 0.2, fmus)
    assert t.size == 5 and np.isfinite(eta).all()
    out = {"settings": [{"family": "a", "setting": "x", "error": 0.1, "wall_s": 1.0},
                        {"family": "a", "setting": "y", "error": 0.01, "wall_s": 10.0}]}
    sa.pareto(out, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000


def test_scaling_and_throughput_pieces(bench):
    sc = bench("sph_scaling")
    t, s = sc.step_time(3, 1, 1)
    assert t > 0.0 and sc.array_bytes(s) > 8 * 5 * s.nf
    r = bench("sph_throughput").throughput(3, 2.0, 1, steps=1)
    assert r["fluid_particles"] > 0
    assert r["particle_steps_per_s"] * r["wall_s"] == pytest.approx(r["fluid_particles"] * r["steps"], rel=1e-12)
    assert bench("modal_throughput").step_cost(4, repeats=3) > 0.0


def test_scene_cost_pieces(bench):
    sc = bench("scene_costs")
    order = []
    best = sc.interleaved({"a": lambda: order.append("a") or 2.0, "b": lambda: order.append("b") or 1.0}, 2)
    assert best == {"a": 2.0, "b": 1.0} and order == ["a", "b", "b", "a"]  # rotated
    assert sc.sph_steps(["motion.sway.omega_ratio=0.9"], 1, probes=True) > 0.0


@pytest.mark.skipif(shutil.which("gcc") is None, reason="the callgrind helper is built with gcc")
def test_instruction_count_child_runs_natively(bench, tmp_path, capsys):
    """Outside valgrind the client requests do nothing: the child runs as is."""
    ic = bench("instruction_costs")
    lib = ic.build_helper(tmp_path)
    ic.child("roll_present", 1, str(lib))
    info = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert info["sph_steps"] >= 1 and info["particles"] > 0


def test_fmu_real_time_case_steps_the_sph_fmu(bench, fmus):
    rt = bench("fmu_realtime")
    row = rt.case(Path(fmus["SPHSloshing"]).parent, 4, warm=0.02, span=0.03, step=0.01)
    assert row["particles"] > 0 and row["sph_steps"] > 0
    assert row["real_time_factor"] == pytest.approx(0.03 / row["wall_s"])


def test_validation_figures_reads_the_measured_blocks(bench):
    out = "..MEASURED still water a=1\n.\nMEASURED violent set\n| case | x |\n|---|---|\n| a | 1 |\n.\n3 passed"
    assert bench("validation_figures").measured_blocks(out) == [
        "MEASURED still water a=1", "MEASURED violent set\n| case | x |\n|---|---|\n| a | 1 |"]


def test_block_costs_counts_the_candidates_of_the_cell_blocks(bench):
    """block_costs.case: every candidate set holds the one before it (inside
    the support <= chord-cut <= widened <= pair runs), the support holds
    about pi (2 eps/dx)^2 = 50 lattice neighbours (fewer at the walls and the
    surface of a shallow layer), and the kernels' times are positive."""
    r = bench("block_costs").case(5, 1, repeats=1)
    per = r["candidates_per_particle"]
    assert per["inside"] <= per["chord_cut"] <= per["widened"] <= per["pair_runs"]
    assert 25.0 < per["inside"] <= 51.0
    assert all(ms > 0.0 for ms in r["ms_per_stage"].values())

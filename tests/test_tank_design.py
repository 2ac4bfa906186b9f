"""Sizing an anti-roll tank (studies/tank_design.py, docs/ship.md "Sizing a
tank"): the modal-tank ship at small wave moments is the two-degree-of-
freedom system of the linearized modal system; a grid that does not fit is
refused before any run; a map resumes and marks the cells that leave the
modal system's range."""

import math
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from scene import SceneError, load_scene
from studies.rao import sweep
from studies.tank_design import (alone_rao, den_hartog, design, equivalent_tank, linear_rao, sea_roll,
                                 two_dof_rao)
from motion.still_liquid import liquid_roll_stiffness

ROOT = Path(__file__).parent.parent


def _at(scene, amplitude):
    return replace(scene, ship=replace(scene.ship, wave_moment=replace(scene.ship.wave_moment, amplitude=amplitude)),
                   plots=False)


def test_the_small_amplitude_rao_is_the_two_degree_of_freedom_system(tmp_path):
    """antiroll at A = 0.01 N m (eta/h ~ 0.002): the steady roll of the ship with its modal tank (the
    sweep's exchange, RK4, 32 modes) over omega/sqrt(c/I) = 0.5 ... 1.5 against the ship and the first mode
    alone (two_dof_rao), within 2% at every point (issue 48's bar; measured 0.2%, the notch included)."""
    scene = _at(load_scene("antiroll"), 0.01)
    ratios = np.round(np.arange(0.5, 1.5001, 0.05), 10)
    rows = sweep(scene, ratios, "up", tmp_path, solver="modal", scheduler="serial")
    roll = np.array([r["roll_max"] for r in rows]) / 0.01
    omega = ratios * scene.ship.natural_frequency
    theory = two_dof_rao(scene, omega)
    err = np.abs(roll / theory - 1)
    print(f"MEASURED largest |modal / 2-DOF - 1| = {err.max():.2e}, every mode: "
          f"{np.max(np.abs(roll / linear_rao(scene, omega) - 1)):.2e}")
    assert all(r["steady"] for r in rows) and err.max() < 0.02
    assert roll[ratios == 1.0][0] < 0.01 * alone_rao(scene, omega)[ratios == 1.0][0]  # the notch is there


def test_the_equivalent_tank_of_the_antiroll_ship():
    """Every mode's static stiffness sums to the still liquid's c_l; the first mode carries most of it;
    Den Hartog's optimum of a vanishing absorber is the primary's own frequency, undamped."""
    scene = load_scene("antiroll")
    eq = equivalent_tank(scene)
    assert abs(eq.heeling / liquid_roll_stiffness(**scene.liquid) - 1) < 1e-12
    assert 0.18 < eq.mass_ratio < 0.2 and 1.1 < eq.tuning < 1.13  # 0.189 and 1.116: tuned above Den Hartog's
    assert abs(eq.omega_1 - 2.0425) < 1e-3  # the lr1 tank's omega_r
    assert den_hartog(0.0) == (1.0, 0.0)
    f, z = den_hartog(eq.mass_ratio)
    assert abs(f - 1 / (1 + eq.mass_ratio)) < 1e-15 and abs(z - math.sqrt(3 * eq.mass_ratio / (8 * (1 + eq.mass_ratio) ** 3))) < 1e-15


@pytest.mark.parametrize("grid, line", [
    (([0.35], [1.175]), "design.depths: = 0.35 is out of range: allowed in (0, tank.height = 0.3) m"),
    (([0.0], [1.175]), "design.depths: = 0 is out of range: allowed in (0, tank.height = 0.3) m"),
    (([0.06], [-1.0]), "design.lengths: = -1 is out of range: allowed in (0, inf) m"),
    (([0.06], [2.2]), "ship.roll_stiffness"),  # c_l = rho g D L^3/12 > c: the ship capsizes with its tank
])
def test_a_grid_that_does_not_fit_is_refused_before_any_run(grid, line, tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(SceneError) as err:
        design(load_scene("antiroll"), *grid, out_dir=tmp_path, scheduler="serial")
    assert line in str(err.value) and time.perf_counter() - t0 < 1.0
    assert not (tmp_path / "design.csv").exists()


def test_the_cli_names_the_field(tmp_path):
    r = subprocess.run([sys.executable, "-m", "slosh.cli", "design", "antiroll", "--depths", "0.35",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "design.depths: = 0.35 is out of range" in r.stderr


def test_a_map_resumes_and_marks_a_cell_out_of_range(tmp_path):
    """Two cells at 4 N m near resonance: the deep tank stays in range, the shallow one breaks (valid = 0,
    its reason kept); a rerun computes nothing."""
    scene = _at(load_scene("antiroll"), 4.0)
    rows = design(scene, [0.03, 0.09], [1.175], omega_ratio="0.9:1.1:0.1", out_dir=tmp_path, scheduler="serial")
    assert [int(r["valid"]) for r in rows] == [0, 1], rows
    assert "left its range" in rows[0]["reason"]
    assert (tmp_path / "map.png").stat().st_size > 0
    t0 = time.perf_counter()
    again = design(scene, [0.03, 0.09], [1.175], omega_ratio="0.9:1.1:0.1", out_dir=tmp_path, scheduler="serial")
    assert time.perf_counter() - t0 < 5.0 and [r["roll_rad"] for r in again] == [r["roll_rad"] for r in rows]
    with pytest.raises(ValueError, match="holds a design of other settings"):
        design(scene, [0.03], [1.175], omega_ratio="0.8:1.1:0.1", out_dir=tmp_path, scheduler="serial")


def test_a_sea_cell_averages_its_seeds():
    """antiroll_sea over 60 s: the significant roll 2 std(phi) of each seed, the seeds' mean and spread."""
    scene = load_scene("antiroll_sea", ["run.t_end=60"])
    rolls = [sea_roll(replace(scene, ship=replace(scene.ship, sea=replace(scene.ship.sea, seed=s))))
             for s in (1, 2)]
    assert all(why == "" and 0 < r < 0.01 for r, why in rolls) and rolls[0][0] != rolls[1][0]


def test_the_sizing_example_runs(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "tank_design" / "size_antiroll_tank.py"),
                        str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "best cell" in r.stdout and (tmp_path / "map.png").exists()

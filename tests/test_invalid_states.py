"""Issue 11, item 1: a solver whose state leaves its range is reported at
once, stopped (or masked) by run.on_invalid, and never compared or plotted
past its flag. The scene is the one a user met: a 20 m tank filled to 2 m,
rolled 5 deg at its first resonance, where the modal free surface grows
steeper than the model's slope limit and, left alone, diverges to 1e72 m."""

import csv
import json

import numpy as np
import pytest

from slosh.cli import main

pytestmark = pytest.mark.integration

BIG = """name = "big"
[tank]
length = 20.0
breadth = 1.0
height = 6.0
[fluid]
depth = 2.0
density = 1000.0
viscosity = 1e-6
[motion.roll]
amplitude = 0.0873
omega_ratio = 1.0
[motion.ramp]
duration = 10.0
[run]
t_end = 60.0
solvers = ["modal"]
"""


def _run(tmp_path, capsys, *extra):
    scene = tmp_path / "big.toml"
    scene.write_text(BIG)
    out = tmp_path / "out"
    code = main(["run", str(scene), "--out", str(out), *extra])
    rows = list(csv.reader(open(out / "signals.csv")))
    cols, data = rows[0], np.array(rows[1:], dtype=float)
    return code, capsys.readouterr(), cols, data, json.loads((out / "comparison.json").read_text())


def test_stop_is_the_default_and_keeps_the_valid_part(tmp_path, capsys):
    code, io, cols, a, rep = _run(tmp_path, capsys)
    flag = rep["flags"]["modal"]
    lines = [l for l in io.err.splitlines() if "invalid at t =" in l]
    assert len(lines) == 1 and lines[0].startswith(f"slosh: modal invalid at t = {flag['invalid_at_s']:.6g} s: ")
    assert "steepness limit" in lines[0] and flag["action"] == "stopped"
    assert code == 1  # stopped by a solver
    t, eta = a[:, 0], a[:, cols.index("modal.eta_100")]
    assert t[-1] == pytest.approx(flag["invalid_at_s"]) and t[-1] < 60.0
    assert np.all(np.isnan(eta[t >= flag["invalid_at_s"]])) and np.all(np.isfinite(eta[t < flag["invalid_at_s"]]))
    w0, w1 = rep["window_s"]
    assert w1 < flag["invalid_at_s"] and not rep["window_after_ramp"]  # the ramp ends at 10 s > 3/4 of 11.95 s
    stats = rep["probes"]["eta_100"]["modal"]
    assert abs(stats["max"]) < 2.0 and abs(stats["min"]) < 2.0  # below the depth: no 1e72 m in the report
    print(f"MEASURED modal flagged at t = {flag['invalid_at_s']} s ({flag['reason']}); window {w0:.4g}-{w1:.4g} s; "
          f"eta_100 in [{stats['min']:.3g}, {stats['max']:.3g}] m")


def test_mask_goes_on_and_writes_nan_after_the_flag(tmp_path, capsys):
    code, io, cols, a, rep = _run(tmp_path, capsys, "--set", "run.on_invalid=mask")
    t, valid = a[:, 0], a[:, cols.index("modal.valid")]
    t_flag = rep["flags"]["modal"]["invalid_at_s"]
    after = t >= t_flag
    assert after.sum() > 100, "the masked solver went on"
    assert np.all(np.isnan(a[after, cols.index("modal.eta_100")])) and np.all(np.isfinite(valid))
    w0, w1 = rep["window_s"]
    assert w1 < t_flag
    # later the modal state diverges and the FMU refuses the step: stopped then, and said so
    assert any("refused" in l and "stopped there" in l for l in io.err.splitlines())
    assert code == 1


def test_continue_writes_what_comes_but_compares_only_the_valid_part(tmp_path, capsys):
    code, io, cols, a, rep = _run(tmp_path, capsys, "--set", "run.on_invalid=continue", "--t-end", "20")
    t, eta = a[:, 0], a[:, cols.index("modal.eta_100")]
    t_flag = rep["flags"]["modal"]["invalid_at_s"]
    assert code == 0 and t[-1] == pytest.approx(20.0) and rep["flags"]["modal"]["action"] == "continued"
    assert np.all(np.isfinite(eta)) and rep["window_s"][1] < t_flag


def test_a_stopped_solver_leaves_the_other_running(tmp_path, capsys):
    """modal and SPH (h/dx = 2: 40 particles) side by side: modal is stopped at
    its flag, SPH runs to t_end; only the part before the flag is compared."""
    code, io, cols, a, rep = _run(tmp_path, capsys, "--solvers", "modal,sph", "--t-end", "14",
                                  "--set", "sph.resolution=2", "--set", "sph.settle=0")
    t = a[:, 0]
    t_flag = rep["flags"]["modal"]["invalid_at_s"]
    assert t[-1] == pytest.approx(14.0) and code == 1
    assert np.all(np.isfinite(a[:, cols.index("sph.eta_100")]))
    assert np.all(np.isnan(a[t >= t_flag, cols.index("modal.eta_100")]))
    assert rep["window_s"][1] < t_flag and {p["probe"] for p in rep["pairs"]} == {"eta_095", "eta_099", "eta_100"}

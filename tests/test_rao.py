"""Issue 4: frequency sweeps with continuation, steady-state detection,
restartable output and Dask scheduling (studies/rao.py)."""

import csv
import io
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cosim.progress import Progress
from fmus.archive import unpack
from studies import rao
from studies.rao import PointCheckpoint, SweepInterrupted, _Stopped, chains, compute_point, merge, parse_range, sweep
from scene import load_scene

pytestmark = pytest.mark.integration
RATIOS = "0.8:1.3:0.04"


def rows_of(path):
    return list(csv.DictReader(open(path)))


def branch(rows, d):
    return {round(float(r["omega_ratio"]), 6): float(r["eta_100_max"]) for r in rows if r["direction"] == d}


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    sweep(load_scene("lr1", ["output.plots=false"]), parse_range(RATIOS), "both", out, scheduler="serial")
    return out


def test_continuation_branches_differ_inside_the_band_and_agree_outside(serial):
    """lr1, modal: followed upwards the response stays on the large solution
    beyond the jump of the branch followed downwards (hysteresis): inside
    1.1 <= omega/omega_r <= 1.2 the up branch is above twice the down branch at
    two points at least. Away from resonance and bifurcation (below 0.95, above
    1.22) there is one steady state, reached from both sides to 2%: what the
    free mode-1 transient (decay time 2/beta_1 = 61 s) leaves after the 50-100
    periods that the steady-state test (5 periods within 0.5%) lets run."""
    rows = rows_of(serial / "rao.csv")
    up, down = branch(rows, "up"), branch(rows, "down")
    ratios = sorted(up)
    print("MEASURED up/down eta_100_max/h:", {r: (round(up[r] / 0.06, 3), round(down[r] / 0.06, 3)) for r in ratios})
    inside = [r for r in ratios if 1.1 <= r <= 1.2 and up[r] > 2 * down[r]]
    assert len(inside) >= 2, inside
    outside = [r for r in ratios if r < 0.95 or r > 1.22]
    worst = max(abs(up[r] / down[r] - 1) for r in outside)
    print(f"MEASURED branches differ by > 2x at {inside}; outside they agree to {worst:.2%}")
    assert len(outside) >= 6 and worst < 0.02


def test_steady_state_is_detected_or_reported():
    """A damped off-resonance point stops early (steady); the subharmonic
    beating of L&R configuration 2 at omega/omega_r = 0.99 never settles and
    runs to the limit with steady = 0. A benchmark's on_period callback sees
    every period's extremes."""
    calm = chains(load_scene("lr1"), [0.8], "none", "modal", 200, 5, 5e-3)[0][0]
    seen = []
    settled, _ = compute_point(calm, on_period=seen.append)
    assert settled["steady"] == 1 and settled["periods"] < 200
    # on_period sees every period's extremes; the row's crest (from the mean level) is the last period's
    assert len(seen) == settled["periods"]
    assert settled["eta_100_max"] + settled["eta_100_mean"] == pytest.approx(seen[-1][-1, 0], rel=1e-12)
    beat = chains(load_scene("lr2"), [0.99], "none", "modal", 120, 5, 5e-3)[0][0]
    row, _ = compute_point(beat)
    print(f"MEASURED steady detection: lr1 0.8 steady after {settled['periods']} periods; "
          f"lr2 0.99 steady = {row['steady']} after {row['periods']}")
    assert row["steady"] == 0 and row["periods"] == 120


def test_killed_sweep_restarts_to_the_same_csv(serial, tmp_path):
    args = [sys.executable, "-m", "slosh.cli", "rao", "lr1", "--omega-ratio", RATIOS, "--direction", "both",
            "--scheduler", "serial", "--set", "output.plots=false", "--out", str(tmp_path)]
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        if (tmp_path / "rao.csv").exists() and len((tmp_path / "rao.csv").read_text().splitlines()) > 8:
            break
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    kept = len((tmp_path / "rao.csv").read_text().splitlines()) - 1
    assert 0 < kept < 26, "the sweep must be killed mid-way"
    assert subprocess.run(args, capture_output=True).returncode == 0
    print(f"MEASURED killed after {kept} of 26 points; restarted")
    assert (tmp_path / "rao.csv").read_bytes() == (serial / "rao.csv").read_bytes()


def test_interrupted_dask_sweep_says_how_to_finish_it(serial, tmp_path):
    """SIGINT to the whole process group (as Ctrl-C sends it) mid-sweep on a
    Dask LocalCluster: exit 130 with one line on stderr (points done, the
    command that finishes the sweep) and nothing else (no traceback, no Dask
    warning); that command then finishes to the uninterrupted file."""
    pytest.importorskip("dask.distributed")
    args = ["rao", "lr1", "--omega-ratio", RATIOS, "--direction", "both", "--set", "output.plots=false",
            "--out", str(tmp_path)]
    p = subprocess.Popen([sys.executable, "-m", "slosh.cli", *args], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.time() + 180
    while time.time() < deadline and p.poll() is None:
        if (tmp_path / "rao.csv").exists() and len((tmp_path / "rao.csv").read_text().splitlines()) > 4:
            break
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGINT)
    out, err = p.communicate(timeout=120)
    kept = len((tmp_path / "rao.csv").read_text().splitlines()) - 1
    assert 0 < kept < 26, "the sweep must be interrupted mid-way"
    print(f"MEASURED interrupted after {kept} of 26 points: {err.strip()}")
    assert p.returncode == 130 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"slosh: interrupted: {kept} of 26 points done"), err
    again = err.split("finish the sweep with: ")[1].strip().split()
    assert again[0] == "slosh" and again[1:] == args
    assert subprocess.run([sys.executable, "-m", "slosh.cli", *again[1:]], capture_output=True).returncode == 0
    assert (tmp_path / "rao.csv").read_bytes() == (serial / "rao.csv").read_bytes()


def test_dask_and_serial_give_identical_numbers(serial, tmp_path):
    """The same sweep on a Dask LocalCluster (two worker processes, the two
    branches in parallel) writes the same rao.csv, byte for byte."""
    pytest.importorskip("dask.distributed")
    sweep(load_scene("lr1", ["output.plots=false"]), parse_range(RATIOS), "both", tmp_path, scheduler="local",
          workers=2)
    assert (tmp_path / "rao.csv").read_bytes() == (serial / "rao.csv").read_bytes()


def test_sph_sweep_continues_from_the_particle_state(tmp_path):
    """Two SPH points per branch (h/dx = 4, at most 3 periods): serial and Dask
    agree to the last bit; each chain keeps its particle state for the next point."""
    pytest.importorskip("dask.distributed")
    scene = load_scene("lr1", ["sph.resolution=4", "output.plots=false"])
    a = sweep(scene, np.array([1.0, 1.1]), "both", tmp_path / "a", 3, 1, "sph", scheduler="serial", start="previous")
    b = sweep(scene, np.array([1.0, 1.1]), "both", tmp_path / "b", 3, 1, "sph", scheduler="local", workers=2,
              start="previous")
    assert (tmp_path / "a" / "rao.csv").read_bytes() == (tmp_path / "b" / "rao.csv").read_bytes()
    assert len(a) == len(b) == 4 and all(r["valid"] for r in a)
    assert (tmp_path / "a" / "states" / "up_1.npz").exists()


def test_sph_point_started_under_the_modal_wave_is_near_its_steady_state_at_once(tmp_path):
    """--start modal (the SPH sweeps' default): at omega/omega_r = 1.02, near
    resonance, the modal system runs to steady (71 periods from rest, a
    second) and the SPH layer starts under its wave: in its 2nd period max
    eta(L) is 0.73 of the modal steady value (h/dx = 4; the SPH's own steady
    wave is smaller), where a start from rest, still in its ramp, has 0.066.
    Bounds: >= 0.5 and <= 0.3."""
    scene = load_scene("lr1", ["sph.resolution=4", "output.plots=false"])
    r = np.array([1.02])
    modal = sweep(scene, r, "up", tmp_path / "m", 300, 5, "modal", scheduler="serial")[0]
    warm = sweep(scene, r, "up", tmp_path / "w", 2, 1, "sph", scheduler="serial")[0]
    cold = sweep(scene, r, "none", tmp_path / "c", 2, 1, "sph", scheduler="serial")[0]
    assert modal["steady"] and warm["valid"] and cold["valid"]
    assert warm["eta_100_max"] >= 0.5 * modal["eta_100_max"]
    assert cold["eta_100_max"] <= 0.3 * modal["eta_100_max"]
    assert "y" in unpack((tmp_path / "w" / "states" / "up_1.02.npz").read_bytes())  # the chain's modal state


def test_a_stopped_sph_point_goes_on_from_its_last_whole_period(tmp_path):
    """An SPH point (lr1, h/dx = 4, 1.02 up, 4 periods) stopped after its 2nd
    period keeps a checkpoint of 2 periods; run again, it computes only the
    other 2 and ends with the uninterrupted point's row and state, bit for
    bit. In a sweep: stopped after 1 period, merged into another folder and
    rerun there, its row is the uninterrupted point's and the checkpoint is gone."""
    scene = load_scene("lr1", ["sph.resolution=4", "output.plots=false"])
    spec = chains(scene, np.array([1.02]), "up", "sph", 4, 1, 0.02, start="modal")[0][0]
    row, state = compute_point(spec)
    assert row.pop("wall_s") > 0.0  # (the point's wall time [s], for walls.csv)
    series = row.pop("series")  # (its values period by period, for series/)
    assert series.shape == (4, len(rao.VALUES)) and rao._stochastic_row(list(series), 1)[0][2][0] == row["eta_100_max"]
    ck = PointCheckpoint(tmp_path / "p.partial.npz")
    with pytest.raises(_Stopped):
        compute_point(spec, should_stop=lambda: ck.periods() >= 2, checkpoint=ck)
    assert ck.periods() == 2
    seen = []
    again, state_again = compute_point(spec, on_period=seen.append, checkpoint=ck)
    resumed_wall = again.pop("wall_s")
    assert np.array_equal(again.pop("series"), series)  # its periods before the stop are in it
    assert len(seen) == 2 and repr(again) == repr(row)  # (repr: NaN bounds before MIN_PERIODS)
    assert np.array_equal(state_again["S"], state["S"]) and np.array_equal(state_again["y"], state["y"])

    partial = PointCheckpoint(tmp_path / "b" / "states" / "up_1.02.partial.npz")
    with pytest.raises(SweepInterrupted):
        sweep(scene, np.array([1.02]), "up", tmp_path / "b", 4, 1, "sph", scheduler="serial",
              should_stop=lambda: partial.periods() >= 1)
    assert partial.periods() == 1
    merge(tmp_path / "c", [tmp_path / "b"])  # the checkpoint goes with the part into the merged folder
    rows = sweep(scene, np.array([1.02]), "up", tmp_path / "c", 4, 1, "sph", scheduler="serial")
    assert repr(rows) == repr([row]) and not (tmp_path / "c" / "states" / partial.path.name).exists()
    walls = rows_of(tmp_path / "c" / "walls.csv")  # its wall time, over both processes' periods
    assert [(w["direction"], w["omega_ratio"], w["periods"]) for w in walls] == [("up", "1.02", "4")]
    assert 0.0 < float(walls[0]["wall_s"]) and resumed_wall > 0.0
    kept = rows_of(tmp_path / "c" / "series" / "up_1.02.csv")  # the series of the row, period by period, exact
    assert [int(k["period"]) for k in kept] == [1, 2, 3, 4]
    assert np.array_equal([[float(k[n]) for n in rao.VALUES] for k in kept], series)


def test_the_branches_share_an_sph_point_where_their_modal_starts_agree(tmp_path, monkeypatch):
    """lr1, h/dx = 4, both branches, the modal start: at 0.8 the modal chains
    reach one state (0.0006% apart at x/L = 1), so the down point is the up
    point's run (shared = 1, the same values); at 1.1, inside the modal
    hysteresis band (crest 44.8 mm up, 5.6 mm down), each branch runs its
    own point, and the down crest stays below half the up one. Of twins, the
    one under way runs. The progress estimate counts the twin as work that
    needs no run: after the first period of 3 runs of 2 periods, 5 periods are
    left at the rate of that 1 period."""
    log = io.StringIO()
    monkeypatch.setattr(rao, "Progress", lambda total, **kw: Progress(total, stream=log, log_every=0.0, **kw))
    scene = load_scene("lr1", ["sph.resolution=4", "output.plots=false"])
    rows = sweep(scene, np.array([0.8, 1.1]), "both", tmp_path, 2, 1, "sph", scheduler="serial")
    first = next(line for line in log.getvalue().splitlines() if line.endswith(": period 1/2)"))
    wall, remaining = map(float, re.search(r"wall ([0-9.]+) s  remaining ~([0-9.]+) s", first).groups())
    assert abs(remaining - 5 * wall) < 0.35  # (8 - 3) / (3 - 2) periods; print rounding 0.05 s each
    by = {(r["direction"], round(r["omega_ratio"], 6)): r for r in rows}
    assert by["down", 0.8]["shared"] == 1 and by["up", 0.8]["shared"] == 0
    assert all(by["down", 0.8][k] == by["up", 0.8][k] for k in ("eta_100_max", "eta_100_min", "periods"))
    assert by["down", 1.1]["shared"] == 0 and by["up", 1.1]["shared"] == 0
    assert by["down", 1.1]["eta_100_max"] < 0.5 * by["up", 1.1]["eta_100_max"]
    # the twin that is under way (a checkpoint) is the one that runs: here the down point
    partial = PointCheckpoint(tmp_path / "d" / "states" / "down_0.8.partial.npz")
    with pytest.raises(SweepInterrupted):
        sweep(scene, np.array([0.8]), "down", tmp_path / "d", 2, 1, "sph", scheduler="serial",
              should_stop=lambda: partial.periods() >= 1)
    rows = sweep(scene, np.array([0.8]), "both", tmp_path / "d", 2, 1, "sph", scheduler="serial")
    assert [(r["direction"], r["shared"]) for r in rows] == [("up", 1), ("down", 0)]


def test_twins_are_points_of_one_start():
    """share_starts on given starts: two points that both start from rest (the
    modal system left its range on both chains) are one run; one from rest
    and one under a wave are not, nor are two waves 1% apart at tol 0.002."""
    from studies.rao import share_starts

    plan = chains(load_scene("lr1", ["output.plots=false"]), np.array([0.8, 1.0, 1.2]), "both", "sph", 2, 1, 0.02)
    y = np.linspace(1.0, 2.0, 8)
    starts = {("up", "0.8"): None, ("down", "0.8"): None, ("up", "1"): None, ("down", "1"): y,
              ("up", "1.2"): y, ("down", "1.2"): 1.01 * y}
    assert share_starts(plan, starts, 0.002) == {("up", "0.8"): ("down", "0.8")}
    assert share_starts(plan, starts, 0.02) == {("up", "0.8"): ("down", "0.8"), ("up", "1.2"): ("down", "1.2")}


def _sweep_report():
    """scripts/sweep_report.py as a module (scripts/ is not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("sweep_report", Path(__file__).parents[1] / "scripts" /
                                                  "sweep_report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_sweep_report_of_a_modal_folder_is_the_modal_system_itself(tmp_path):
    """scripts/sweep_report.py on a modal sweep folder (0.9:1.3:0.1, both
    branches): one table row per point, each 0.0% from the modal RAO it
    computes itself over the same range; the up branch's jump lies between
    two neighbouring frequencies, and a folder with a gap says so."""
    sweep_report = _sweep_report()
    scene = load_scene("lr1", ["output.plots=false"])
    sweep(scene, parse_range("0.9:1.3:0.1"), "both", tmp_path / "m", scheduler="serial")
    table, jumps, png = sweep_report.report(scene, tmp_path / "m", "0.9:1.3:0.1")
    rows = table.splitlines()[2:]
    assert len(rows) == 10 and png.exists()
    assert all(abs(float(c)) < 0.05 for r in rows for c in r.split("|")[-2].replace("%", "").split("/")), table
    assert jumps["up"][0] != "missing" and round(abs(jumps["up"][1] - jumps["up"][0]), 6) == 0.1
    sweep(scene, np.array([0.9, 1.0, 1.3]), "up", tmp_path / "gap", scheduler="serial")
    assert sweep_report.report(scene, tmp_path / "gap", "0.9:1.3:0.1")[1]["up"][0] == "missing"


def test_the_sweep_report_names_a_modal_point_out_of_its_range_and_reads_the_other_probes(tmp_path, capsys):
    """scripts/sweep_report.py --probe: at x/L = 0.95 the lr1 modal folder is
    again 0.0% from the modal RAO, in a table without the trough (rao.csv
    keeps it at x/L = 1 only) and a plot of its own; at INSEAN (A/h = 2.33)
    the modal system leaves its range after 2-3 periods, and each such point
    is "left its range" with no difference computed against it."""
    sweep_report = _sweep_report()
    scene = load_scene("lr1", ["output.plots=false"])
    sweep(scene, parse_range("0.9:1.1:0.1"), "up", tmp_path / "m", scheduler="serial")
    table, _, png = sweep_report.report(scene, tmp_path / "m", "0.9:1.1:0.1", probe=0.95)
    head, rows = table.splitlines()[0], table.splitlines()[2:]
    assert "x/L = 0.95" in head and "trough" not in head and png.name == "rao_vs_modal_x0.95.png" and png.exists()
    assert len(rows) == 3 and all(abs(float(r.split("|")[-2].strip().rstrip("%"))) < 0.05 for r in rows), table
    insean = load_scene("insean", ["output.plots=false"])
    sweep(insean, parse_range("0.9:1.3:0.4"), "up", tmp_path / "i", scheduler="serial")
    table, _, _ = sweep_report.report(insean, tmp_path / "i", "0.9:1.3:0.4", probe=0.99)
    rows = table.splitlines()[2:]
    assert len(rows) == 2 and all("left its range" in r and "%" not in r for r in rows), table
    with pytest.raises(SystemExit):  # a probe rao.csv has no crest for: refused before any work, naming them
        sweep_report.main(["lr1", str(tmp_path / "m"), "--omega-ratio", "0.9:1.1:0.1", "--probe", "0.5"])
    assert "--probe: 0.5 is not one of rao.csv's crests, x/L = 0.95, 0.99, 1" in capsys.readouterr().err


def test_a_points_series_reads_back_exactly_and_is_drawn(tmp_path):
    """series/<key>.csv (written with its point's row) reads back bit for bit
    (read_series); scripts/sweep_report.py gives the mean of the point's last
    periods beside its fitted limit, and draws each point that keeps a
    series, per period; a folder without series draws nothing."""
    series = np.random.default_rng(1).normal(size=(5, len(rao.VALUES))) * 1e-3
    row = {c: (0.02 if rao._real(c) else 0) for c in rao.COLUMNS}
    row.update({"omega_ratio": 1.02, "direction": "up", "periods": 5, "series": series})
    with rao.SweepFolder(tmp_path / "s", {"scene": "insean"}) as folder:
        folder.record(("up", "1.02"), row, None)
    got = rao.read_series(tmp_path / "s")
    assert list(got) == [("up", "1.02")] and np.array_equal(got[("up", "1.02")]["period"], [1, 2, 3, 4, 5])
    assert np.array_equal(np.column_stack([got[("up", "1.02")][n] for n in rao.VALUES]), series)
    sweep_report, scene = _sweep_report(), load_scene("insean", ["output.plots=false"])
    table = sweep_report.report(scene, tmp_path / "s", "1.02:1.02:0.04", probe=0.99)[0].splitlines()
    assert "mean of its last 10 periods [mm]" in table[0].split("|")[4]
    assert table[2].split("|")[3:5] == [" 20.000 (20.000 - 20.000) ", f" {1e3 * series[:, 1].mean():.3f} "], table
    png, keys = sweep_report.draw_series(scene, tmp_path / "s", 0.99)
    assert keys == [("up", "1.02")] and png.name == "series_x0.99.png" and png.stat().st_size > 10_000
    assert sweep_report.draw_series(scene, tmp_path / "empty", 0.99) is None


@pytest.mark.integration
def test_sweep_runs_where_numba_may_use_fewer_threads_than_there_are_cores(tmp_path):
    """A sweep in a shell with NUMBA_NUM_THREADS=1 (fewer than the cores):
    each worker asks numba for at most the threads it may use
    (studies.rao.worker_threads); asking for cores // workers made every point
    fail with numba's "The number of threads must be between 1 and 1"."""
    out = tmp_path / "sweep"
    args = [sys.executable, "-m", "slosh.cli", "rao", "lr1", "--omega-ratio", "0.9:0.92:0.02", "--direction", "up",
            "--periods", "6", "--window", "2", "--set", "output.plots=false", "--out", str(out)]
    run = subprocess.run(args, env={**os.environ, "NUMBA_NUM_THREADS": "1"}, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    with open(out / "rao.csv") as f:
        assert sorted(round(float(r["omega_ratio"]), 6) for r in csv.DictReader(f)) == [0.9, 0.92]

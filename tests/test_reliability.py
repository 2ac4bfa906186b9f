"""Issue 6: another FMI host (libcosim), FMU state, interrupted and resumed runs."""

import itertools
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cosim.master import ResumeError, cosimulate
from fmus.parameters import KINEMATICS, modal_values, motion_values, sph_values
from cosim.slave import Slave
from slosh.cli import main
from scene import load_scene

pytestmark = pytest.mark.integration
ROOT = Path(__file__).resolve().parents[1]
PROBES = ("eta_095", "eta_099", "eta_100")


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


@pytest.mark.parametrize("example, scene", [("lr1_osp", ("lr1", ["run.solvers=['modal', 'sph']"])),
                                            ("antiroll_osp", ("antiroll", []))])
def test_shipped_osp_example_is_what_slosh_osp_writes(example, scene):
    from cosim.osp import system_structure

    shipped = (ROOT / "examples" / example / "OspSystemStructure.xml").read_text()
    assert shipped == system_structure(load_scene(*scene))


def test_libcosim_runs_the_ship_tank_loop_like_the_master_in_jacobi_order(tmp_path):
    """antiroll (ShipRoll <-> ModalSloshing, 5 s, 500 steps) in libcosim from the
    OSP system structure against `slosh run --coupling jacobi`: the same roll
    to 1e-12 rad (the same arithmetic; time points in integer nanoseconds)."""
    pytest.importorskip("libcosimpy")
    args = ["antiroll", "--t-end", "5.0", "--set", "output.plots=false"]
    assert main(["osp", *args, "--out", str(tmp_path / "osp"), "--run"]) == 0
    assert main(["run", *args, "--coupling", "jacobi", "--out", str(tmp_path / "run")]) == 0
    hc, cosim = read_csv(tmp_path / "osp" / "libcosim_signals.csv")
    hm, master = read_csv(tmp_path / "run" / "signals.csv")
    a, b = cosim[:, hc.index("ship.roll")], master[:, hm.index("ship.roll")]
    print(f"MEASURED libcosim vs master (jacobi), ship roll: max|d| = {np.abs(a - b).max():.3g} rad "
          f"of {np.abs(b).max():.3g} rad")
    assert a.shape == b.shape == (501,) and np.abs(b).max() > 1e-4 and np.abs(a - b).max() < 1e-12


def test_libcosim_runs_the_three_fmus_like_the_master_in_jacobi_order(tmp_path):
    """lr1 (modal and SPH at h/dx = 5, 2 s, 200 steps) in libcosim from the OSP
    system structure against `slosh run --coupling jacobi`: same probe
    signals to 1e-9 m (issue 6; the arithmetic is the same, only the time
    points reach the motion FMU as integers of nanoseconds in libcosim)."""
    pytest.importorskip("libcosimpy")
    args = ["lr1", "--solvers", "modal,sph", "--t-end", "2.0", "--set", "sph.resolution=5",
            "--set", "sph.settle=0.1", "--set", "output.plots=false"]
    assert main(["osp", *args, "--out", str(tmp_path / "osp"), "--run"]) == 0
    assert main(["run", *args, "--coupling", "jacobi", "--out", str(tmp_path / "run")]) == 0
    hc, cosim = read_csv(tmp_path / "osp" / "libcosim_signals.csv")
    hm, master = read_csv(tmp_path / "run" / "signals.csv")
    assert cosim.shape[0] == master.shape[0] == 201
    worst = 0.0
    for solver in ("modal", "sph"):
        for p in PROBES:
            a, b = cosim[:, hc.index(f"{solver}.{p}")], master[:, hm.index(f"{solver}.{p}")]
            worst = max(worst, np.abs(a - b).max())
            assert np.abs(b).max() > 1e-4  # the signals move
    print(f"MEASURED libcosim vs master (jacobi) max|d eta| = {worst:.3g} m over 201 samples x 6 probes")
    assert worst < 1e-9
    # Gauss-Seidel differs from libcosim's order by O(dt^2) with linear inputs: the option still matters
    assert main(["run", *args, "--out", str(tmp_path / "gs")]) == 0
    hg, gs = read_csv(tmp_path / "gs" / "signals.csv")
    diff = np.abs(gs[:, hg.index("modal.eta_100")] - master[:, hm.index("modal.eta_100")]).max()
    print(f"MEASURED gauss-seidel vs jacobi max|d eta_100| = {diff:.3g} m")
    assert diff > 1e-9


_NAMES = itertools.count()


def _instances(fmus, scene):
    out = []
    for name, fmu, values in (("motion", "TankMotion", motion_values(scene)),
                              ("modal", "ModalSloshing", modal_values(scene)),
                              ("sph", "SPHSloshing", sph_values(scene, ""))):
        sl = Slave(fmus[fmu], f"{name}_{next(_NAMES)}")
        sl.initialize(0.0, 10.0, values)
        out.append(sl)
    return out


def _steps(slaves, k0, n, dt=0.02):
    motion, *solvers = slaves
    rows = []
    for k in range(k0, k0 + n):
        kin = dict(zip(KINEMATICS, motion.get(KINEMATICS)))
        for s in solvers:
            s.set(kin)
        for s in slaves:
            s.step(k * dt, dt)
        rows.append([v for s in slaves for v in s.get(s.outputs)])
    return np.array(rows)


def test_fmu_state_save_step_restore_step_is_identical(fmus):
    """All three FMUs: get state, 20 steps, set state, the same 20 steps give
    identical outputs; the serialized bytes restored into new instances too
    (the whole SPH particle arrays travel in the state)."""
    scene = load_scene("lr1", ["sph.resolution=5", "sph.settle=0.1", "motion.sway.omega_ratio=1.0"])
    slaves = _instances(fmus, scene)
    _steps(slaves, 0, 20)
    states = [s.get_state() for s in slaves]
    blobs = [s.save_state() for s in slaves]
    first = _steps(slaves, 20, 20)
    for s, st in zip(slaves, states):
        s.set_state(st)
        s.free_state(st)
    again = _steps(slaves, 20, 20)
    fresh = _instances(fmus, scene)
    for s, b in zip(fresh, blobs):
        s.load_state(b)
    restored = _steps(fresh, 20, 20)
    print(f"MEASURED state sizes {[len(b) for b in blobs]} bytes; "
          f"max|diff| in memory {np.abs(first - again).max()}, via bytes {np.abs(first - restored).max()}")
    assert np.ptp(first, axis=0).max() > 1e-4  # the outputs move over the 20 steps
    assert np.array_equal(first, again)
    assert np.array_equal(first, restored)
    for s in slaves + fresh:
        s.close()


def _slosh(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "slosh.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, **kw)


def _rows(path):
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


RUN = ["run", "lr1", "--solvers", "modal,sph", "--t-end", "3.0", "--set", "sph.resolution=5",
       "--set", "sph.settle=0.1", "--set", "run.checkpoint_interval=0.5", "--set", "output.plots=false"]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    p = _slosh(RUN + ["--out", str(out)])
    log = p.communicate(timeout=600)[0]
    assert p.returncode == 0, log
    assert not (out / "checkpoint.npz").exists()  # a completed run removes its checkpoint
    return (out / "signals.csv").read_bytes()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL])
def test_interrupted_run_resumes_to_the_same_result(tmp_path, sig, uninterrupted):
    """Kill `slosh run` mid-way (modal + SPH, 3 s): SIGTERM/SIGINT stop it after
    the current step with a checkpoint (exit 130); SIGKILL leaves the last
    periodic one (every 0.5 s). `--resume` then ends with a signals.csv
    identical, byte for byte, to the uninterrupted run's."""
    out = tmp_path / "run"
    p = _slosh(RUN + ["--out", str(out)])
    deadline = time.time() + 300
    while _rows(out / "signals.csv") < 120 and p.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    assert p.poll() is None, "the run ended before it could be interrupted"
    p.send_signal(sig)
    log = p.communicate(timeout=120)[0]
    kept = _rows(out / "signals.csv")
    if sig == signal.SIGKILL:
        assert p.returncode == -signal.SIGKILL
    else:
        assert p.returncode == 130, log
        said = [line for line in log.splitlines() if "INTERRUPTED" in line or "interrupted" in line]
        assert said[0].startswith("lr1: INTERRUPTED at t = ") and said[-1].endswith("--resume"), log
        assert sum(line.count("t = ") for line in said) == 1, said  # one time: the last row's
    assert (out / "checkpoint.npz").exists() and 50 <= kept < 301
    r = _slosh(RUN + ["--out", str(out), "--resume"])
    log = r.communicate(timeout=600)[0]
    assert r.returncode == 0, log
    assert "resumed at t" in log
    print(f"MEASURED {sig.name}: {kept} rows kept, resumed; identical: "
          f"{(out / 'signals.csv').read_bytes() == uninterrupted}")
    assert (out / "signals.csv").read_bytes() == uninterrupted


def test_resume_refuses_another_scene_or_a_missing_checkpoint(fmus, tmp_path):
    scene = load_scene("lr1", ["run.t_end=1.0", "run.checkpoint_interval=0.3"])
    stop_at = iter(range(10**6))
    r = cosimulate(scene, fmus, signals_csv=tmp_path / "signals.csv", should_stop=lambda: next(stop_at) > 40)
    assert not r.completed and "interrupted" in r.message
    other = load_scene("lr1", ["run.t_end=1.0", "run.checkpoint_interval=0.3", "modal.modes=16"])
    with pytest.raises(ResumeError, match="modal.modes"):
        cosimulate(other, fmus, signals_csv=tmp_path / "signals.csv", resume=True)
    with pytest.raises(ResumeError, match="no checkpoint.npz"):
        cosimulate(scene, fmus, signals_csv=tmp_path / "elsewhere" / "signals.csv", resume=True)
    done = cosimulate(scene, fmus, signals_csv=tmp_path / "signals.csv", resume=True)
    assert done.completed and done.resumed_at == pytest.approx(0.42) and len(done.rows) == 101

"""fmus/: build, validate and co-simulate the FMUs through fmpy (integration)."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from cosim.master import cosimulate
from modal_core import ModalSolver, solve_reference
from scene import load_scene
from scene.solvers import modal_config, sph_config

pytestmark = pytest.mark.integration


def test_both_fmus_validate(fmus):
    for name, path in fmus.items():
        problems = validate_fmu(str(path))
        print("MEASURED fmpy validate", name, problems)
        assert problems == [], (name, problems)


def test_default_parameters_reproduce_the_default_scene(fmus):
    """TankMotion and ModalSloshing left at their start values (no parameter
    set by the host), coupled in Jacobi order (a fixed-step host's) at the
    default experiment's step, give `slosh run lr1 --coupling jacobi` to the
    last bit; every Real variable with a unit carries it, and the default
    experiment is lr1's run."""
    from fmpy import read_model_description

    from fmus.parameters import KINEMATICS
    from cosim.slave import Slave

    md = read_model_description(str(fmus["ModalSloshing"]))
    units = {v.name: v.unit for v in md.modelVariables}
    assert (units["fluid_depth"], units["moment"], units["roll_acc"], units["fluid_viscosity"]) == \
        ("m", "N.m", "rad/s2", "m2/s") and {u.name for u in md.unitDefinitions} >= {"m", "N", "N.m", "rad/s2"}
    ex = md.defaultExperiment
    assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == (0.0, 60.0, 0.01)
    ref = cosimulate(load_scene("lr1", ["run.t_end=3.0", "run.coupling='jacobi'"]), fmus)
    mo, so = Slave(fmus["TankMotion"], "default_motion"), Slave(fmus["ModalSloshing"], "default_modal")
    mo.initialize(0.0, 3.0, {})
    so.initialize(0.0, 3.0, {})
    rows = []
    for k in range(301):
        if k == 0:
            so.set(dict(zip(KINEMATICS, mo.get(KINEMATICS))))
        rows.append(so.get(["eta_095", "eta_099", "eta_100", "moment"]))
        if k < 300:
            h = 3.0 - k * 0.01 if k == 299 else 0.01  # the master lands the last step on t_end
            so.set(dict(zip(KINEMATICS, mo.get(KINEMATICS))))  # Jacobi: the motion at t_k
            mo.step(k * 0.01, h)
            so.step(k * 0.01, h)
    mo.close()
    so.close()
    want = np.column_stack([ref.signal(f"modal.{v}") for v in ("eta_095", "eta_099", "eta_100", "moment")])
    assert np.abs(want).max() > 1e-3 and np.array_equal(np.array(rows), want)


def held_time(scene, k):
    """Time of the motion the solvers hold over step k (cosim/master.py coupling)."""
    return (k + 1 if scene.run.coupling == "gauss-seidel" else k) * scene.run.comm_step


def direct_modal(scene):
    """The modal solver driven from motion/ with the master's held inputs."""
    motion = scene.motion_config()
    from motion import Motion
    m = Motion(motion)
    s = ModalSolver(modal_config(scene))
    dt, n = scene.run.comm_step, int(round(scene.run.t_end / scene.run.comm_step))
    x = [p * scene.tank.length for p in (0.95, 0.99, 1.0)]
    out = [s.elevation(x)]
    for k in range(n):
        s.advance(k * dt, dt, m(held_time(scene, k)))
        out.append(s.elevation(x))
    return np.array(out)


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_fmus_equal_the_direct_solver_when_steps_coincide(fmus, coupling):
    """With the communication step equal to the solver step, the FMU route and the
    direct route do the same arithmetic: agreement to 1e-9 m (issue tolerance).
    Gauss-Seidel holds the motion at t_k+1 over [t_k, t_k+1], Jacobi at t_k."""
    scene = load_scene("general2d", ["run.t_end=6.0", "run.comm_step=0.01", "modal.dt=0.01", "modal.modes=16",
                                     f"run.coupling='{coupling}'", "run.inputs='hold'"])
    r = cosimulate(scene, fmus)
    assert r.completed, r.message
    fmu = np.column_stack([r.signal(f"modal.{p}") for p in ("eta_095", "eta_099", "eta_100")])
    ref = direct_modal(scene)
    err = np.abs(fmu - ref).max()
    print(f"MEASURED fmu vs direct ({coupling}) max|d eta| = {err:.3g} m over {len(ref)} samples")
    assert fmu.shape == ref.shape
    assert err < 1e-9


def test_jacobi_is_gauss_seidel_one_step_later(fmus):
    """lr1 (modal, dt = 0.01 s, 20 s), inputs held: the two couplings differ by
    up to ~6% of the wall peak, and that difference is exactly a one-step time
    shift: the motion starts at rest (ramp), so Jacobi's first step is a step
    at rest and jacobi(t + dt) = gauss-seidel(t) to round-off (1e-12 m
    allowed). With linear inputs (the default) the two differ by O(dt^2):
    at least 5 times less."""
    r = {}
    for inputs in ("hold", "linear"):
        for c in ("gauss-seidel", "jacobi"):
            r[inputs, c] = cosimulate(load_scene("lr1", ["run.t_end=20.0", f"run.coupling='{c}'",
                                                         f"run.inputs='{inputs}'"]), fmus).signal("modal.eta_100")
    gs, jac = r["hold", "gauss-seidel"], r["hold", "jacobi"]
    d = gs - jac
    shifted = np.abs(gs[:-1] - jac[1:]).max()
    linear = np.abs(r["linear", "gauss-seidel"] - r["linear", "jacobi"]).max()
    print(f"MEASURED gauss-seidel - jacobi at x/L = 1, held: max {np.abs(d).max():.3g} m "
          f"({np.abs(d).max() / np.abs(gs).max():.1%} of the peak {np.abs(gs).max():.3g} m), "
          f"RMS {np.sqrt(np.mean(d ** 2)):.3g} m; shifted by one step: {shifted:.3g} m; "
          f"linear: max {linear:.3g} m ({linear / np.abs(gs).max():.2%})")
    assert np.abs(d).max() > 1e-4 and shifted < 1e-12
    assert linear < np.abs(d).max() / 5


@pytest.mark.parametrize("inputs, coupling, order", [("hold", "gauss-seidel", 0.9), ("linear", "gauss-seidel", 1.8),
                                                      ("linear", "jacobi", 1.8)])
def test_communication_step_converges_at_its_order(fmus, inputs, coupling, order):
    """Inputs held over a communication step H (zero-order hold) make the error
    O(H); linear in time between (Gauss-Seidel) or through (Jacobi) the last two
    communication points, O(H^2). Against DOP853 with the exact forcing, over
    four halvings the observed order must be >= 0.9 and >= 1.8 (measured:
    1.07, 1.04, 1.02 held; 1.98, 1.99, 2.00 and 1.99, 2.00, 2.00 linear)."""
    base = ["run.t_end=4.0", "modal.dt=0.0025", "modal.modes=16", "motion.sway.omega_ratio=0.9"]
    scene = load_scene("lr1", base)
    from motion import Motion
    t_check = 4.0
    ref = solve_reference(modal_config(scene), Motion(scene.motion_config()), [0.0, t_check])[-1]
    solver = ModalSolver(modal_config(scene), ref)
    ref_eta = solver.elevation([0.95 * scene.tank.length])[0]
    errs = []
    steps = (0.08, 0.04, 0.02, 0.01)
    for H in steps:
        r = cosimulate(load_scene("lr1", base + [f"run.comm_step={H}", f"run.inputs='{inputs}'",
                                                 f"run.coupling='{coupling}'"]), fmus)
        errs.append(abs(r.signal("modal.eta_095")[-1] - ref_eta))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(f"MEASURED comm-step errors ({inputs}, {coupling})", dict(zip(steps, errs)), "orders", orders)
    assert np.all(orders > order)


def test_master_keeps_what_it_computed_when_a_step_is_refused(fmus, tmp_path):
    """A scene that makes the modal state diverge (told to go on past its
    validity flag): the FMU refuses the step, the run stops cleanly, says so,
    and the rows up to the refusal are on disk."""
    scene = load_scene("lr1", ["run.t_end=20.0", "run.comm_step=0.5", "modal.dt=0.5", "modal.modes=64",
                               "run.on_invalid='continue'"])  # RK4 unstable: w_N dt ~ 11 > 2.8
    csv = tmp_path / "signals.csv"
    said = []
    r = cosimulate(scene, fmus, signals_csv=csv, notify=said.append)
    assert not r.completed and r.stopped == ["modal"]
    assert any("refused" in line and "diverged" in line for line in said), said
    lines = csv.read_text().strip().splitlines()
    assert len(lines) - 1 == len(r.rows) >= 2


def test_sph_fmu_equals_sph_core_driven_directly(fmus, tmp_path):
    """SPHSloshing through the master against sph_core advanced by the same held
    kinematics: the same arithmetic, so agreement to 1e-12 m; the SPH step
    divides the communication step (ceil(comm/dt) equal sub-steps)."""
    from sph_core import SPHSolver
    from motion import Motion

    paths = fmus
    scene = load_scene("lr1", ["run.t_end=0.3", "run.comm_step=0.01", "run.solvers=['sph']", "run.inputs='hold'",
                               "sph.resolution=5", "sph.snapshot_interval=0.1"])
    r = cosimulate(scene, paths, snapshot_dir=tmp_path / "snaps")
    assert r.completed, r.message
    m = Motion(scene.motion_config())
    s = SPHSolver(sph_config(scene), [p * scene.tank.length for p in (0.95, 0.99, 1.0)])
    ref = [s.elevations()]
    for k in range(30):
        s.advance(k * 0.01, 0.01, m(held_time(scene, k)))
        ref.append(s.elevations())
    fmu = np.column_stack([r.signal(f"sph.{p}") for p in ("eta_095", "eta_099", "eta_100")])
    err = np.abs(fmu - np.array(ref)).max()
    print(f"MEASURED sph fmu vs direct max|d eta| = {err:.3g} m")
    assert err < 1e-12
    assert r.signal("sph.steps")[-1] == s.steps
    vtk = sorted((tmp_path / "snaps").glob("sph_*.vtk"))
    assert len(vtk) == 4 and "POINTS" in vtk[-1].read_text()[:200]


def test_a_modal_only_run_never_imports_sph_core(fmus):
    """Model only what the scene requires: a modal co-simulation in a fresh
    process builds no SPH FMU and never imports (or compiles) sph_core."""
    import subprocess
    import sys

    code = ("import sys; from cosim.master import cosimulate; from scene import load_scene; "
            f"r = cosimulate(load_scene('lr1', ['run.t_end=0.5']), {{k: r'{fmus['TankMotion']}' if k == 'TankMotion' "
            f"else r'{fmus['ModalSloshing']}' for k in ('TankMotion', 'ModalSloshing')}}); "
            "assert r.completed, r.message; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'sph_core'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_the_variable_table_in_the_docs_is_the_fmus(fmus):
    """docs/fmu-variables.md is what the FMUs declare (regenerate it with
    `python -m cosim.variables > docs/fmu-variables.md` after a change)."""
    from pathlib import Path

    from cosim.variables import table

    doc = Path(__file__).parent.parent / "docs" / "fmu-variables.md"
    assert table(fmus) == doc.read_text()


def test_a_host_of_its_own_couples_the_fmus_as_slosh_run_does(fmus, tmp_path):
    """examples/own_host/couple_with_fmpy.py (plain fmpy, Jacobi order, no
    parameter set) gives eta at the wall of `slosh run lr1 --solvers modal
    --coupling jacobi`, bit for bit."""
    import csv
    import sys
    from pathlib import Path

    from slosh.cli import main

    sys.path.insert(0, str(Path(__file__).parent.parent / "examples" / "own_host"))
    try:
        import couple_with_fmpy
        eta = couple_with_fmpy.main([str(Path(fmus["TankMotion"]).parent), "--t-end", "2"])
    finally:
        sys.path.pop(0)
    assert main(["run", "lr1", "--solvers", "modal", "--coupling", "jacobi", "--t-end", "2",
                 "--out", str(tmp_path / "run")]) == 0
    with open(tmp_path / "run" / "signals.csv") as f:
        rows = list(csv.DictReader(f))
    assert eta == [float(r["modal.eta_100"]) for r in rows[1:]] and max(eta) > 0.0


def test_shiproll_starts_as_the_antiroll_ship(fmus):
    """ShipRoll's start values are the built-in anti-roll ship's (I = 200 kg m^2 and its tuned stiffness,
    damping and wave), a ship that makes sense on its own, not a 1 kg m^2 placeholder (issue 47)."""
    from fmpy import read_model_description

    from fmus.parameters import ship_values

    starts = {v.name: v.start for v in read_model_description(str(fmus["ShipRoll"])).modelVariables}
    want = ship_values(load_scene("antiroll"))
    for name in ("roll_inertia", "roll_damping", "roll_stiffness", "liquid_inertia", "wave_amplitude", "wave_omega"):
        assert float(starts[name]) == pytest.approx(want[name], rel=1e-12), name
    assert float(starts["roll_inertia"]) == 200.0

"""Issue 6, item 3: what each kind of bad input gets (the README's table).
Scene fields out of range are in test_scene.py (SceneError naming the field
and its range; `slosh` exits 2 with that one line)."""

import itertools
import math

import pytest

from fmus.parameters import KINEMATICS, modal_values, motion_values, sph_values
from cosim.slave import FmuStepRefused, Slave
from slosh.cli import main
from scene import load_scene

pytestmark = pytest.mark.integration
_NAMES = itertools.count()
SCENE = ["sph.resolution=5", "sph.settle=0.1"]
VALUES = {"TankMotion": motion_values, "ModalSloshing": modal_values,
          "SPHSloshing": lambda s: sph_values(s, "")}


def instance(fmus, name, params):
    sl = Slave(fmus[name], f"{name}_{next(_NAMES)}")
    sl.initialize(0.0, 10.0, params)
    return sl


@pytest.mark.parametrize("fmu,param,value,allowed", [
    ("TankMotion", "sway_omega", -1.0, "(0, inf)"),
    ("TankMotion", "ramp_duration", -2.0, "[0, inf)"),
    ("ModalSloshing", "modes", 0, "[1, 512]"),
    ("ModalSloshing", "fluid_depth", 0.5, "tank.height"),
    ("SPHSloshing", "cfl", 5.0, "(0, 2]"),
    ("SPHSloshing", "resolution", 1.0, "[2, 400]"),
    ("SPHSloshing", "gravity_bound", 0.0, "> 0"),
    ("SPHSloshing", "walls", "dummy", "mirror"),
    ("SPHSloshing", "sensor_count", 9, "[0, 8]"),
    ("ModalSloshing", "sensor_count", -1, "[0, 8]"),
])
def test_out_of_range_parameter_set_by_a_host(fmus, fmu, param, value, allowed):
    """The FMU logs the parameter and its range at fmi2Error in
    exitInitializationMode and refuses every step (fmi2Discard, same message);
    the host process goes on, and a fresh valid instance runs."""
    scene = load_scene("lr1", SCENE)
    params = {**VALUES[fmu](scene), param: value}
    sl = instance(fmus, fmu, params)
    assert any(level == "ERROR" and param in m and allowed in m for level, m in sl.messages), sl.messages
    for _ in range(2):
        with pytest.raises(FmuStepRefused) as exc:
            sl.step(0.0, 0.01)
        assert "doStep" in str(exc.value) and param in str(exc.value) and allowed in str(exc.value)
    sl.close()
    ok = instance(fmus, fmu, VALUES[fmu](scene))
    ok.step(0.0, 0.01)
    ok.close()


@pytest.mark.parametrize("fmu", ["ModalSloshing", "SPHSloshing"])
def test_a_sensor_outside_the_tank_set_by_a_host_is_refused(fmus, fmu):
    """A sensor point set by a host gets the scene's check and message,
    named by the FMU parameter."""
    scene = load_scene("lr1", SCENE)
    sl = instance(fmus, fmu, {**VALUES[fmu](scene), "sensor_count": 1, "sensor_1_x": 2.0})
    assert any(level == "ERROR" and "sensor_1_x" in m and "[0, tank.length = 1.175] m" in m
               for level, m in sl.messages), sl.messages
    with pytest.raises(FmuStepRefused):
        sl.step(0.0, 0.01)
    sl.close()


def _driven(fmus, solver, steps=50):
    scene = load_scene("lr1", SCENE + ["motion.sway.omega_ratio=1.0"])
    mo = instance(fmus, "TankMotion", motion_values(scene))
    sl = instance(fmus, solver, VALUES[solver](scene))
    for k in range(steps):
        sl.set(dict(zip(KINEMATICS, mo.get(KINEMATICS))))
        sl.step(k * 0.01, 0.01)
        mo.step(k * 0.01, 0.01)
    return mo, sl, dict(zip(KINEMATICS, mo.get(KINEMATICS)))


@pytest.mark.parametrize("solver", ["ModalSloshing", "SPHSloshing"])
@pytest.mark.parametrize("bad,expect", [
    ({"sway_acc": math.nan}, ["non-finite", "sway_acc"]),
    ({"roll_rate": math.inf, "heave": -math.inf}, ["non-finite", "heave", "roll_rate"]),
    ({"heave_acc": -10.5}, ["effective gravity", "<= 0", "leave the tank bottom"]),
])
def test_bad_inputs_during_a_run_are_discarded_and_the_state_is_kept(fmus, solver, bad, expect):
    mo, sl, kin = _driven(fmus, solver)
    before = sl.get(sl.outputs)
    state = sl.save_state()
    sl.set({**kin, **bad})
    with pytest.raises(FmuStepRefused) as exc:
        sl.step(0.5, 0.01)
    assert all(e in str(exc.value) for e in expect), str(exc.value)
    assert sl.get(sl.outputs) == before
    assert sl.save_state() != b"" and _solver_state_equal(sl, state)
    sl.set(kin)
    sl.step(0.5, 0.01)  # goes on from the same state
    sl.close()
    mo.close()


def _solver_state_equal(sl, blob) -> bool:
    """Compare the solver part of two serialized states (the inputs differ by design)."""
    import numpy as np

    from fmus.archive import unpack
    from fmus.strict import model_state

    a, b = (unpack(model_state(x))["solver"] for x in (sl.save_state(), blob))
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_heave_beyond_free_fall_is_refused_before_the_run(tmp_path, capsys):
    code = main(["run", "lr1", "--set", "motion.heave.amplitude=0.05", "--set", "motion.heave.omega=15.0",
                 "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "motion.heave.amplitude" in err and "effective gravity" in err
    assert not (tmp_path / "fmus").exists()


@pytest.mark.parametrize("setting,field", [("sph.cfl=2.5", "sph.cfl"), ("sph.resolution=1", "sph.resolution"),
                                           ("sph.eps_over_dx=4", "sph.eps_over_dx")])
def test_unstable_sph_settings_are_refused_before_the_run(tmp_path, capsys, setting, field):
    assert main(["run", "lr1", "--solvers", "sph", "--set", setting, "--out", str(tmp_path)]) == 2
    assert field in capsys.readouterr().err
    assert not (tmp_path / "fmus").exists()


@pytest.mark.parametrize("depth,words", [(0.5875, "too deep"), (0.01175, "too shallow")])
def test_fillings_outside_the_boussinesq_range_are_warned(fmus, capsys, depth, words):
    scene = load_scene("lr1", [f"fluid.depth={depth}", "tank.height=1.0"])
    assert main(["show", "lr1", "--set", f"fluid.depth={depth}", "--set", "tank.height=1.0"]) == 0
    err = capsys.readouterr().err
    assert "slosh: warning:" in err and words in err
    sl = instance(fmus, "ModalSloshing", modal_values(scene))
    assert any(level == "WARNING" and words in m for level, m in sl.messages), sl.messages
    sl.step(0.0, 0.01)  # a warning, not a refusal
    sl.close()

"""FMI 3.0 variants of the FMUs (pythonfmu3; `slosh build-fmus --fmi 3`,
`slosh run --fmi 3`): fmpy validates them, the master runs them with the
same signals as the FMI 2.0 FMUs bit for bit (the same model code), their
free-surface profile array holds the probes' values at x/L = 0.95, 0.99, 1,
and their FMU state survives serialization."""

import csv

import numpy as np
import pytest

from fmus.parameters import PROFILE_X
from scene import load_scene

pytestmark = pytest.mark.integration


def test_fmpy_validates_the_fmi3_fmus_and_reads_the_profile_array(fmus3):
    from fmpy import read_model_description, simulate_fmu
    from fmpy.validation import validate_fmu

    for name, path in fmus3.items():
        assert validate_fmu(str(path)) == [], name
        md = read_model_description(str(path))
        assert md.fmiVersion == "3.0"
        units = {v.name: v.unit for v in md.modelVariables}
        assert units["roll"] == "rad" if name in ("TankMotion", "ShipRoll") else units["eta_095"] == "m"
        if name in ("ModalSloshing", "SPHSloshing"):
            profile, = [v for v in md.modelVariables if v.name == "eta_profile"]
            assert profile.causality == "output" and int(profile.dimensions[0].start) == len(PROFILE_X) == 101
    res = simulate_fmu(str(fmus3["TankMotion"]), stop_time=0.1, output_interval=0.01)
    assert len(res) == 11 and np.all(np.isfinite(res["sway"]))


def _signals(path):
    rows = list(csv.DictReader(open(path)))
    return rows


@pytest.mark.parametrize("overrides", [["run.t_end=2.0"],
                                       ["run.t_end=0.3", "sph.resolution=4", "run.solvers=['sph']"]])
def test_the_master_runs_fmi3_bitwise_as_fmi2(fmus, fmus3, tmp_path, overrides):
    from cosim.master import cosimulate

    scene = load_scene("lr1", overrides)
    cosimulate(scene, fmus, signals_csv=tmp_path / "fmi2.csv")
    cosimulate(scene, fmus3, signals_csv=tmp_path / "fmi3.csv")
    two, three = _signals(tmp_path / "fmi2.csv"), _signals(tmp_path / "fmi3.csv")
    assert len(two) == len(three) > 10
    s = scene.run.solvers[0]
    assert set(three[0]) - set(two[0]) == {f"{s}.eta_profile[{i}]" for i in range(len(PROFILE_X))}
    if s == "sph":  # each SPH FMU carries its own sph_core, compiled by numba or loaded from its cache (see
        # conftest): the last bits may differ, so each signal agrees to 1e-9 of its own largest value (a value
        # near zero, such as a load at rest, has no relative precision of its own)
        for k in two[0]:
            x, y = (np.array([float(r[k]) for r in rows]) for rows in (two, three))
            assert np.abs(x - y).max() <= 1e-9 * np.abs(x).max(), k
    for a, b in zip(two, three):
        if s == "modal":
            assert all(a[k] == b[k] for k in a), a["time"]
        for i, probe in ((95, "eta_095"), (99, "eta_099"), (100, "eta_100")):
            assert b[f"{s}.eta_profile[{i}]"] == b[f"{s}.{probe}"]
    last = np.array([float(three[-1][f"{s}.eta_profile[{i}]"]) for i in range(len(PROFILE_X))])
    assert np.all(np.isfinite(last)) and np.ptp(last) > 0  # a profile, not one value repeated


def test_the_fmi3_state_survives_serialization(fmus3):
    """Save after 50 steps, take 50 more; a new instance loaded with the saved
    bytes takes the same 50 steps to the same outputs, the profile included."""
    from cosim.master import instances
    from cosim.slave import open_slave

    scene = load_scene("lr1", ["run.t_end=1.0"])
    (_, _, motion_values), (_, _, modal_values) = instances(scene)
    kin = ("sway", "sway_vel", "sway_acc", "heave", "heave_vel", "heave_acc", "roll", "roll_rate", "roll_acc")

    def run(slave, motion, k0, k1):
        for k in range(k0, k1):
            motion.step(k * 0.01, 0.01)
            slave.set(dict(zip(kin, motion.get(kin))))
            slave.step(k * 0.01, 0.01)
        return slave.get(slave.outputs)

    motion, modal = open_slave(fmus3["TankMotion"], "m3"), open_slave(fmus3["ModalSloshing"], "s3")
    motion.initialize(0.0, 1.0, motion_values)
    modal.initialize(0.0, 1.0, modal_values)
    modal.set(dict(zip(kin, motion.get(kin))))
    run(modal, motion, 0, 50)
    saved, saved_motion = modal.save_state(), motion.save_state()
    first = run(modal, motion, 50, 100)
    motion2, modal2 = open_slave(fmus3["TankMotion"], "m3b"), open_slave(fmus3["ModalSloshing"], "s3b")
    motion2.initialize(0.0, 1.0, motion_values)
    modal2.initialize(0.0, 1.0, modal_values)
    motion2.load_state(saved_motion)
    modal2.load_state(saved)
    again = run(modal2, motion2, 50, 100)
    assert len(first) == len(modal.outputs) > 100 and again == first
    for sl in (motion, modal, motion2, modal2):
        sl.close()

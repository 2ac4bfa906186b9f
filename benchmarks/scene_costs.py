"""What a scene pays for features it does not use (issue 5, items 4 and 5).

In one run, interleaved repeats (the fastest of each), ratios against a baseline:
- SPH steps of a sway-only lr1 scene against the same scene with a zero roll
  declared, and with a roll present (1e-9 rad: the rotational terms run);
- SPH communication steps with the three probes read against none;
- the SPH FMU with VTK snapshots every 0.1 s against none;
- a modal-only `slosh run` in a fresh process: is sph_core imported at all;
- numba start-up of the first SPH step in a fresh process, with an empty
  cache (compiling) and with the cache filled, directly and inside the FMU.
Writes benchmarks/results/scene_costs.json. Not a test: figures only.
    python benchmarks/scene_costs.py [--quick]"""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import write_results
from scene import load_scene
from scene.solvers import sph_config

LR1 = ["sph.resolution=5", "sph.settle=0.0"]


def sph_steps(overrides, steps, probes=False):
    """Wall time of `steps` communication steps of 0.01 s (kinematics of the scene)."""
    from motion import Motion
    from sph_core import SPHSolver

    scene = load_scene("lr1", LR1 + overrides)
    s = SPHSolver(sph_config(scene), [0.95 * 1.175, 0.99 * 1.175, 1.175] if probes else ())
    m = Motion(scene.motion_config())
    s.advance(0.0, 0.01, m(0.0))  # warm
    t0 = time.perf_counter()
    for k in range(1, steps + 1):
        s.advance(k * 0.01, 0.01, m(k * 0.01))
        if probes:
            s.elevations()
    return time.perf_counter() - t0


def interleaved(variants: dict, repeats: int) -> dict:
    """Fastest wall time of each variant (the least disturbed by the rest of
    the machine), the variants run in turn `repeats` times, the order rotated."""
    times = {k: [] for k in variants}
    keys = list(variants)
    for r in range(repeats):
        for k in keys[r % len(keys):] + keys[:r % len(keys)]:
            times[k].append(variants[k]())
    return {k: min(v) for k, v in times.items()}


def fmu_snapshots(tmp, interval, t_end):
    from fmus.build import build_fmus
    from cosim.master import cosimulate

    paths = getattr(fmu_snapshots, "paths", None) or build_fmus(Path(tmp) / "fmus", ["TankMotion", "SPHSloshing"])
    fmu_snapshots.paths = paths
    scene = load_scene("lr1", LR1 + ["run.solvers=['sph']", f"run.t_end={t_end}", "run.checkpoint_interval=0",
                                     f"sph.snapshot_interval={interval}"])
    t0 = time.perf_counter()
    cosimulate(scene, paths, snapshot_dir=Path(tmp) / f"snap_{interval}")
    return time.perf_counter() - t0


def fresh_process(code: str, env=None) -> dict:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, **(env or {})}, timeout=900)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-2000:])
    return json.loads(out.stdout.strip().splitlines()[-1])


FIRST_STEP = """
import json, time
t0 = time.perf_counter()
from scene import load_scene
from scene.solvers import sph_config
from sph_core import SPHSolver
s = SPHSolver(sph_config(load_scene('lr1', ['sph.resolution=5', 'sph.settle=0.0'])), [1.175])
import numpy as np
s.advance(0.0, s.dt, np.zeros(9)); s.elevations(); s.loads()
print(json.dumps({"seconds": time.perf_counter() - t0}))
"""
FIRST_FMU_STEP = """
import json, sys, time
from fmus.parameters import sph_values
from cosim.slave import Slave
from scene import load_scene
t0 = time.perf_counter()
sl = Slave(sys.argv[1] if len(sys.argv) > 1 else %r, 'sph')
sl.initialize(0.0, 1.0, sph_values(load_scene('lr1', ['sph.resolution=5', 'sph.settle=0.0']), ''))
sl.step(0.0, 0.01); sl.get(sl.outputs); sl.close()
print(json.dumps({"seconds": time.perf_counter() - t0}))
"""
MODAL_ONLY = """
import json, sys, tempfile
from fmus.build import build_fmus
from cosim.master import cosimulate
from scene import load_scene
tmp = tempfile.mkdtemp()
paths = build_fmus(tmp, ['TankMotion', 'ModalSloshing'])
cosimulate(load_scene('lr1', ['run.t_end=1.0']), paths)
print(json.dumps({"sph_core_imported": any(m == 'sph_core' or m.startswith('sph_core.') for m in sys.modules)}))
"""


def main(quick=False):
    steps, repeats = (20, 2) if quick else (200, 8)
    out = {"steps": steps, "repeats": repeats}
    sway = ["motion.sway.omega_ratio=0.9"]
    t = interleaved({
        "sway_only": lambda: sph_steps(sway, steps),
        "zero_roll_declared": lambda: sph_steps(sway + ["motion.roll.amplitude=0.0", "motion.roll.omega=1.0"], steps),
        "roll_present": lambda: sph_steps(sway + ["motion.roll.amplitude=1e-9", "motion.roll.omega=1.0"], steps),
        "probes_read": lambda: sph_steps(sway, steps, probes=True),
    }, repeats)
    base = t["sway_only"]
    out["sph_seconds"] = t
    out["ratios_to_sway_only"] = {k: v / base for k, v in t.items()}
    with tempfile.TemporaryDirectory() as tmp:
        t_end = 0.5 if quick else 3.0
        snap = interleaved({"snapshots_off": lambda: fmu_snapshots(tmp, 0.0, t_end),
                            "snapshots_every_0.1s": lambda: fmu_snapshots(tmp, 0.1, t_end)}, repeats)
        out["fmu_snapshot_seconds"] = snap
        out["snapshot_ratio"] = snap["snapshots_every_0.1s"] / snap["snapshots_off"]
        out["modal_only_run"] = fresh_process(MODAL_ONLY)
        cold = {"NUMBA_CACHE_DIR": str(Path(tmp) / "empty_cache")}
        out["first_sph_step_seconds"] = {"cold_cache": fresh_process(FIRST_STEP, cold)["seconds"],
                                         "cached": fresh_process(FIRST_STEP)["seconds"]}
        fmu = str(fmu_snapshots.paths["SPHSloshing"])
        code = FIRST_FMU_STEP % fmu
        cold2 = {"NUMBA_CACHE_DIR": str(Path(tmp) / "empty_cache_fmu")}
        out["first_fmu_step_seconds"] = {"cold_cache": fresh_process(code, cold2)["seconds"],
                                         "cached": fresh_process(code)["seconds"]}
    for k, v in out.items():
        print(f"{k}: {v}")
    write_results("scene_costs", out, quick)
    return out


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)

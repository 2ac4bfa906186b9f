"""Co-simulation master: instantiates the FMUs a scene asks for and steps them
in lockstep on drift-free communication points t_k = t0 + k dt.

Order in each step (Gauss-Seidel on the motion -> solver coupling): the
TankMotion outputs at t_k are set into the solvers, every output is recorded
at t_k, then all FMUs step from t_k to t_{k+1}. A step refused by an FMU
(Discard, Error) ends the run cleanly: what was recorded so far is kept on
disk and the reason is returned."""

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fmus.parameters import KINEMATICS, modal_values, motion_values, sph_values
from fmus.progress import Progress
from fmus.slave import FmuStepRefused, Slave

# solver -> (FMU, parameter values from the scene and the snapshot folder)
SOLVER_FMUS = {"modal": ("ModalSloshing", lambda scene, snapshot_dir: modal_values(scene)),
               "sph": ("SPHSloshing", sph_values)}


@dataclass
class RunResult:
    columns: list
    rows: list = field(default_factory=list)
    completed: bool = True
    message: str = "completed"

    def array(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, len(self.columns))

    def signal(self, name: str) -> np.ndarray:
        return self.array()[:, self.columns.index(name)]

    @property
    def time(self) -> np.ndarray:
        return self.signal("time")


def check_solvers_available(solvers):
    missing = [s for s in solvers if s not in SOLVER_FMUS]
    if missing:
        raise ValueError(f"solver(s) {missing} not available in this version; available: {sorted(SOLVER_FMUS)}")


def cosimulate(scene, fmu_paths: dict, signals_csv=None, t_end=None, progress=None, flush_every=200,
               snapshot_dir="") -> RunResult:
    """Run the scene through the FMUs (fmu_paths: FMU name -> file); write every
    output to signals_csv as it goes (column `time`, then `<instance>.<variable>`)."""
    check_solvers_available(scene.run.solvers)
    t0, t_end = 0.0, scene.run.t_end if t_end is None else t_end
    dt = scene.run.comm_step
    n_steps = int(np.ceil(t_end / dt - 1e-9))
    slaves = [("motion", Slave(fmu_paths["TankMotion"], "motion"), motion_values(scene))]
    for s in scene.run.solvers:
        fmu_name, values = SOLVER_FMUS[s]
        slaves.append((s, Slave(fmu_paths[fmu_name], s), values(scene, snapshot_dir)))
    motion = slaves[0][1]
    solvers = [sl for _, sl, _ in slaves[1:]]
    columns = ["time"] + [f"{name}.{v}" for name, sl, _ in slaves for v in sl.outputs]
    result = RunResult(columns)
    out = open(signals_csv, "w", newline="") if signals_csv else None
    writer = csv.writer(out) if out else None
    if writer:
        writer.writerow(columns)
    progress = progress or Progress(t_end)
    try:
        for name, sl, params in slaves:
            sl.initialize(t0, t_end, params)
        for k in range(n_steps + 1):
            t = t0 + k * dt
            kin = motion.get(KINEMATICS)
            for sl in solvers:
                sl.set(dict(zip(KINEMATICS, kin)))
            row = [t] + [x for _, sl, _ in slaves for x in sl.get(sl.outputs)]
            result.rows.append(row)
            if writer:
                writer.writerow([repr(x) for x in row])
                if k % flush_every == 0:
                    out.flush()
            if k == n_steps:
                break
            h = min(dt, t_end - t) if k == n_steps - 1 else dt
            for _, sl, _ in slaves:
                sl.step(t, h)
            progress.update(t + h)
    except FmuStepRefused as exc:
        result.completed, result.message = False, str(exc)
    finally:
        progress.close()
        if out:
            out.close()
        for _, sl, _ in slaves:
            sl.close()
    return result

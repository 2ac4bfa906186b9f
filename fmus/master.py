"""Co-simulation master: instantiates the FMUs a scene asks for and steps them
on drift-free communication points t_k = t0 + k dt.

Coupling (run.coupling) of the one-way motion -> solver connection:
- "gauss-seidel" (default): TankMotion steps t_k -> t_k+1 first, and the
  solvers step t_k -> t_k+1 holding the motion outputs at t_k+1;
- "jacobi": every FMU steps t_k -> t_k+1 from the outputs at t_k (what
  libcosim's fixed-step algorithm does); the solvers hold the motion at t_k.
Both are first order in dt; they differ by the sign of the half-step shift.

Every output is recorded at each t_k and written to signals.csv as it goes.
Every run.checkpoint_interval seconds, and when asked to stop (SIGINT or
SIGTERM in the CLI), the serialized FMU states are written to checkpoint.npz
beside signals.csv (fmus.archive); `resume=True` continues from it to the same result as an
uninterrupted run. A step refused by an FMU (Discard, Error) ends the run
cleanly: what was recorded so far stays on disk and the reason is returned."""

import csv
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fmus.archive import pack, unpack, write_atomic
from fmus.parameters import KINEMATICS, modal_values, motion_values, sph_values
from fmus.progress import Progress
from fmus.slave import FmuStepRefused, Slave

# solver -> (FMU, parameter values from the scene and the snapshot folder)
SOLVER_FMUS = {"modal": ("ModalSloshing", lambda scene, snapshot_dir: modal_values(scene)),
               "sph": ("SPHSloshing", sph_values)}
CHECKPOINT = "checkpoint.npz"


@dataclass
class RunResult:
    columns: list
    rows: list = field(default_factory=list)
    completed: bool = True
    message: str = "completed"
    resumed_at: float = None  # time [s] the run was resumed from, if it was

    def array(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, len(self.columns))

    def signal(self, name: str) -> np.ndarray:
        return self.array()[:, self.columns.index(name)]

    @property
    def time(self) -> np.ndarray:
        return self.signal("time")


class ResumeError(ValueError):
    """No usable checkpoint to resume from."""


def check_solvers_available(solvers):
    missing = [s for s in solvers if s not in SOLVER_FMUS]
    if missing:
        raise ValueError(f"solver(s) {missing} not available in this version; available: {sorted(SOLVER_FMUS)}")


def _flatten(d: dict, prefix="") -> dict:
    out = {}
    for key, value in d.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[prefix + key] = value
    return out


def _scene_key(scene) -> str:
    return json.dumps(scene.to_dict(), sort_keys=True, default=str)


def write_checkpoint(path: Path, scene, k: int, slaves) -> None:
    """FMU states at t_k (rows 0..k-1 written), written atomically (fmus.archive)."""
    blobs = {name: np.frombuffer(sl.save_state(), dtype=np.uint8) for name, sl, _ in slaves}
    write_atomic(path, pack({"k": k, "scene": _scene_key(scene), "fmu": blobs}))


def read_checkpoint(path: Path, scene):
    """(k, {instance: state bytes}) of a checkpoint written for this scene."""
    if not path.is_file():
        raise ResumeError(f"no {path.name} in {path.parent} to resume from (a completed run removes it)")
    meta = unpack(path.read_bytes())
    blobs = {name: b.tobytes() for name, b in meta["fmu"].items()}
    if meta["scene"] != _scene_key(scene):
        old, new = _flatten(json.loads(meta["scene"])), _flatten(json.loads(_scene_key(scene)))
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        raise ResumeError(f"the checkpoint in {path.parent} was written for another scene; "
                          f"it differs in {', '.join(diff)}")
    return meta["k"], blobs


def _reopen_signals(path: Path, columns, k: int):
    """Keep the header and the first k rows of signals.csv; return them and the file open for appending."""
    with open(path, newline="") as f:
        lines = list(csv.reader(f))
    if not lines or lines[0] != columns or len(lines) - 1 < k:
        raise ResumeError(f"{path} does not hold the {k} rows the checkpoint expects")
    rows = [[float(x) for x in line] for line in lines[1:k + 1]]
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:  # atomic: a kill here leaves the old file whole
        w = csv.writer(f)
        w.writerow(columns)
        w.writerows(lines[1:k + 1])
    os.replace(tmp, path)
    return rows, open(path, "a", newline="")


def cosimulate(scene, fmu_paths: dict, signals_csv=None, t_end=None, progress=None, flush_every=200,
               snapshot_dir="", resume=False, should_stop=None) -> RunResult:
    """Run the scene through the FMUs (fmu_paths: FMU name -> file); write every
    output to signals_csv as it goes (column `time`, then `<instance>.<variable>`).
    Checkpoints (and resume) need signals_csv: checkpoint.npz lies beside it.
    should_stop() is polled after every communication step."""
    check_solvers_available(scene.run.solvers)
    t0, t_end = 0.0, scene.run.t_end if t_end is None else t_end
    dt, coupling, interval = scene.run.comm_step, scene.run.coupling, scene.run.checkpoint_interval
    n_steps = int(np.ceil(t_end / dt - 1e-9))
    ckpt = Path(signals_csv).with_name(CHECKPOINT) if signals_csv else None
    if resume and ckpt is None:
        raise ResumeError("resuming needs the folder of the interrupted run (signals_csv)")
    k_start, blobs = read_checkpoint(ckpt, scene) if resume else (0, None)
    slaves = [("motion", Slave(fmu_paths["TankMotion"], "motion"), motion_values(scene))]
    for s in scene.run.solvers:
        fmu_name, values = SOLVER_FMUS[s]
        slaves.append((s, Slave(fmu_paths[fmu_name], s), values(scene, snapshot_dir)))
    motion = slaves[0][1]
    solvers = [sl for _, sl, _ in slaves[1:]]
    columns = ["time"] + [f"{name}.{v}" for name, sl, _ in slaves for v in sl.outputs]
    result = RunResult(columns)
    out = None
    progress = progress or Progress(t_end)
    try:
        for name, sl, params in slaves:
            sl.initialize(t0, t_end, params)
        if resume:
            for name, sl, _ in slaves:
                sl.load_state(blobs[name])
            result.rows, out = _reopen_signals(Path(signals_csv), columns, k_start)
            result.resumed_at = t0 + k_start * dt
        elif signals_csv:
            out = open(signals_csv, "w", newline="")
            csv.writer(out).writerow(columns)
        writer = csv.writer(out) if out else None
        next_ckpt = (np.floor((t0 + k_start * dt) / interval + 1e-9) + 1) * interval if interval > 0 else np.inf

        def feed_solvers():
            kin = dict(zip(KINEMATICS, motion.get(KINEMATICS)))
            for sl in solvers:
                sl.set(kin)

        for k in range(k_start, n_steps + 1):
            t = t0 + k * dt
            stop = k > k_start and should_stop is not None and should_stop()
            if ckpt is not None and k > k_start and (stop or t >= next_ckpt - 1e-9 * dt):
                out.flush()
                write_checkpoint(ckpt, scene, k, slaves)
                while next_ckpt <= t + 1e-9 * dt:
                    next_ckpt += interval
            if stop:
                result.completed = False
                result.message = f"interrupted at t = {t:.6g} s; continue with --resume"
                break
            if coupling == "jacobi" or k == 0:
                feed_solvers()
            row = [t] + [x for _, sl, _ in slaves for x in sl.get(sl.outputs)]
            result.rows.append(row)
            if writer:
                writer.writerow([repr(x) for x in row])
                if k % flush_every == 0:
                    out.flush()
            if k == n_steps:
                break
            h = min(dt, t_end - t) if k == n_steps - 1 else dt
            motion.step(t, h)
            if coupling == "gauss-seidel":
                feed_solvers()
            for sl in solvers:
                sl.step(t, h)
            progress.update(t + h)
        if result.completed and ckpt is not None and ckpt.exists():
            ckpt.unlink()
    except FmuStepRefused as exc:
        result.completed, result.message = False, str(exc)
    finally:
        progress.close()
        if out:
            out.close()
        for _, sl, _ in slaves:
            sl.close()
    return result

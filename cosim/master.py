"""Co-simulation master: instantiates the FMUs a scene asks for and steps them
on drift-free communication points t_k = t0 + k dt.

Connections (`connections`): the nine kinematics from TankMotion to each
solver; with [ship], roll, roll_rate and roll_acc from ShipRoll instead, and
the solver's moment back to ShipRoll's tank_moment (two-way). Coupling
(run.coupling), the FMUs stepping in the order of `instances` (TankMotion,
ShipRoll, solvers):
- "gauss-seidel" (default): each FMU steps t_k -> t_k+1 with its inputs read
  just before, so the solvers hold the kinematics at t_k+1 and the ship the
  tank's moment at t_k;
- "jacobi": every FMU steps t_k -> t_k+1 from the outputs at t_k (what
  libcosim's fixed-step algorithm does).
With inputs held (run.inputs = "hold") both are first order in dt and
differ by the sign of the half-step shift; with "linear" (default) each FMU
makes its inputs linear in time over the step (fmus.adapter.input_values:
the solvers interpolate under Gauss-Seidel, extrapolate under Jacobi;
ShipRoll extrapolates), second order.

The liquid's inertia and the exchange (ship.coupling, issue 12 item 3): a
moment held over a step lags the roll acceleration that caused it, and the
liquid's inertial reaction -I_eff roll_acc then amplifies by -I_eff/I per
step, unstable once the liquid's inertia exceeds the ship's (a third of it
when extrapolated: the added-mass instability of partitioned coupling,
measured in docs/ship.md). With
"split" (default) ShipRoll carries the frozen liquid's inertia I_l
(motion.still_liquid) and takes the solver's ship_moment = moment + I_l
roll_acc: what crosses the step is (I_l - I_eff) roll_acc, and
0 <= I_eff <= I_l (Kelvin: a potential flow has less kinetic energy than the
rigid motion with the same walls) bounds the factor (I_l - I_eff)/(I + I_l)
below 1 for every I > 0. "whole" sends the whole moment to a ship without I_l.

Every output is recorded at each t_k and written to signals.csv as it goes.
Every run.checkpoint_interval seconds, and when asked to stop (SIGINT or
SIGTERM in the CLI), the serialized FMU states are written to checkpoint.npz
beside signals.csv (fmus.archive); `resume=True` continues from it to the same result as an
uninterrupted run.

Invalid states (run.on_invalid). When a solver's `valid` output goes false, or
the solver refuses a step, the master says so at once (one line: solver,
time, the FMU's reason) and records a Flag; then, by run.on_invalid:
- "stop" (default): that solver is not stepped again and its outputs are
  written as NaN from the flag on (`valid` = 0); the run goes on while
  another solver is running, and ends when none is;
- "mask": the solver goes on, its outputs are written as NaN from the flag on
  (`valid` keeps reporting);
- "continue": the solver goes on and its outputs are written as they come.
A solver that refuses a step is stopped whatever the setting, and a
refusal by TankMotion ends the run; what was recorded stays on disk."""

import csv
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fmus.archive import flatten, pack, unpack, write_atomic
from fmus.parameters import (KINEMATICS, SENSOR_OUTPUTS, SENSOR_PEAKS, modal_values, motion_values, sensor_columns,
                             ship_values, sph_values)
from cosim.progress import Progress
from cosim.ship_loop import sound_speed
from cosim.slave import FmuStepRefused, open_slave

# solver -> (FMU, parameter values from the scene and the snapshot folder)
SOLVER_FMUS = {"modal": ("ModalSloshing", lambda scene, snapshot_dir: modal_values(scene)),
               "sph": ("SPHSloshing", lambda scene, snapshot_dir: sph_values(scene, snapshot_dir,
                                                                             sound_speed(scene)[0]))}
CHECKPOINT = "checkpoint.npz"
ROLL = ("roll", "roll_rate", "roll_acc")
SHIP_RECORDED = ROLL + ("tank_moment",)  # what signals.csv keeps of ShipRoll


def instances(scene, snapshot_dir="") -> list:
    """(instance name, FMU name, parameter values) of every FMU a scene runs,
    in the order they step: TankMotion ("motion": unless a ship computes the
    roll and nothing is prescribed), ShipRoll ("ship", with [ship]), then the
    solvers."""
    check_solvers_available(scene.run.solvers)
    m = scene.motion
    units = []
    if scene.ship is None or m.sway is not None or m.heave is not None:
        units.append(("motion", "TankMotion", motion_values(scene)))
    if scene.ship is not None:
        units.append(("ship", "ShipRoll", ship_values(scene)))
    return units + [(s, SOLVER_FMUS[s][0], SOLVER_FMUS[s][1](scene, snapshot_dir)) for s in scene.run.solvers]


def jacobi(scene):
    """The scene as a fixed-step host (libcosim, ecos) runs it: Jacobi order,
    so that run.inputs = "linear" makes the solvers extrapolate."""
    from dataclasses import replace

    return replace(scene, run=replace(scene.run, coupling="jacobi"))


def connections(scene) -> list:
    """(from instance, output, to instance, input) of the scene's co-simulation:
    the nine kinematics to every solver (roll, roll_rate, roll_acc from the
    ship when there is one, the rest from TankMotion when it runs), and the
    solver's ship_moment (ship.coupling "split") or moment ("whole") to the
    ship's tank_moment."""
    names = {name for name, _, _ in instances(scene)}
    out = []
    for solver in scene.run.solvers:
        for var in KINEMATICS:
            src = "ship" if scene.ship is not None and var in ROLL else "motion"
            if src in names:
                out.append((src, var, solver, var))
        if scene.ship is not None:
            out.append((solver, "ship_moment" if scene.ship.coupling == "split" else "moment", "ship", "tank_moment"))
    return out


@dataclass
class Flag:
    """A solver left its range (or refused a step) at `time` [s]; `action`:
    "stopped", "masked" or "continued"."""
    solver: str
    time: float
    reason: str
    action: str

    def line(self) -> str:
        what = {"stopped": "stopped there", "masked": "its outputs are NaN from here on",
                "continued": "continuing (run.on_invalid = 'continue')"}[self.action]
        return f"{self.solver} invalid at t = {self.time:.6g} s: {self.reason}; {what}"


ACTIONS = {"stop": "stopped", "mask": "masked", "continue": "continued"}


@dataclass
class RunResult:
    columns: list
    rows: list = field(default_factory=list)
    completed: bool = True
    message: str = "completed"
    resumed_at: float = None  # time [s] the run was resumed from, if it was
    flags: list = field(default_factory=list)  # Flag per solver that went invalid, in order
    output_error: str = None                   # why writing signals.csv or checkpoint.npz failed, if it did

    def flag(self, solver: str):
        return next((f for f in self.flags if f.solver == solver), None)

    @property
    def stopped(self) -> list:
        """Solvers that did not run to the end (stopped by a flag or a refused step)."""
        return [f.solver for f in self.flags if f.action == "stopped"]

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


def _scene_key(scene) -> str:
    return json.dumps(scene.to_dict(), sort_keys=True, default=str)


def write_checkpoint(path: Path, scene, k: int, slaves, flags=()) -> None:
    """FMU states at t_k (rows 0..k-1 written) and the flags so far, written atomically (fmus.archive)."""
    blobs = {name: np.frombuffer(sl.save_state(), dtype=np.uint8) for name, sl, _ in slaves}
    write_atomic(path, pack({"k": k, "scene": _scene_key(scene), "fmu": blobs,
                             "flags": [vars(f) for f in flags]}))


def read_checkpoint(path: Path, scene):
    """(k, {instance: state bytes}, [Flag]) of a checkpoint written for this scene."""
    if not path.is_file():
        raise ResumeError(f"no {path.name} in {path.parent} to resume from (a completed run removes it)")
    meta = unpack(path.read_bytes())
    blobs = {name: b.tobytes() for name, b in meta["fmu"].items()}
    if meta["scene"] != _scene_key(scene):
        old, new = flatten(json.loads(meta["scene"])), flatten(json.loads(_scene_key(scene)))
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        raise ResumeError(f"the checkpoint in {path.parent} was written for another scene; "
                          f"it differs in {', '.join(diff)}")
    return meta["k"], blobs, [Flag(**f) for f in meta.get("flags", [])]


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
               snapshot_dir="", resume=False, should_stop=None, notify=None) -> RunResult:
    """Run the scene through the FMUs (fmu_paths: FMU name -> file); write every
    output to signals_csv as it goes (column `time`, then `<instance>.<variable>`).
    Checkpoints (and resume) need signals_csv: checkpoint.npz lies beside it.
    should_stop() is polled after every communication step; notify(line) gets
    each flag's line at once (default: printed on stderr)."""
    check_solvers_available(scene.run.solvers)
    t0, t_end = 0.0, scene.run.t_end if t_end is None else t_end
    dt, coupling, interval = scene.run.comm_step, scene.run.coupling, scene.run.checkpoint_interval
    n_steps = int(np.ceil(t_end / dt - 1e-9))
    ckpt = Path(signals_csv).with_name(CHECKPOINT) if signals_csv else None
    if resume and ckpt is None:
        raise ResumeError("resuming needs the folder of the interrupted run (signals_csv)")
    k_start, blobs, flags = read_checkpoint(ckpt, scene) if resume else (0, None, [])
    slaves = [(name, open_slave(fmu_paths[fmu], name), values) for name, fmu, values in instances(scene, snapshot_dir)]
    by_name = {name: sl for name, sl, _ in slaves}
    solvers = {name: by_name[name] for name in scene.run.solvers}
    labels = sensor_columns(scene)  # p_k -> p_<name> for the sensors in use; the other slots are not recorded
    recorded = {name: (SHIP_RECORDED if name == "ship" else
                       [v for v in sl.outputs if v in labels or v not in SENSOR_OUTPUTS + SENSOR_PEAKS])
                for name, sl, _ in slaves}
    columns = ["time"] + [f"{name}.{labels.get(v, v)}" for name, sl, _ in slaves for v in recorded[name]]
    links = {}  # instance -> [(source instance, output, input)]
    for src, var, dst, inp in connections(scene):
        links.setdefault(dst, []).append((src, var, inp))
    result = RunResult(columns, flags=flags)
    out = None
    progress = progress or Progress(t_end)
    guard = Validity(result, solvers, ACTIONS[scene.run.on_invalid], notify or progress.note, recorded)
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

        def inputs_of(name) -> dict:
            """The current outputs of name's sources, by input name."""
            return {inp: by_name[src].get([var])[0] for src, var, inp in links.get(name, ())}

        def feed(names):
            values = {name: inputs_of(name) for name in names}  # all read first: Jacobi
            for name in names:
                if values[name]:
                    by_name[name].set(values[name])

        def stepped() -> list:
            """Instances stepped this communication step, in order (stopped solvers left out)."""
            running = guard.running()
            return [name for name, _, _ in slaves if name not in solvers or name in running]

        for k in range(k_start, n_steps + 1):
            t = t0 + k * dt
            stop = k > k_start and should_stop is not None and should_stop()
            if ckpt is not None and k > k_start and (stop or t >= next_ckpt - 1e-9 * dt):
                out.flush()
                write_checkpoint(ckpt, scene, k, slaves, result.flags)
                while next_ckpt <= t + 1e-9 * dt:
                    next_ckpt += interval
            if stop:
                result.completed = False
                result.message = "interrupted; continue with --resume"  # the time: that of the last row
                break
            feed(stepped())  # Jacobi's inputs; under Gauss-Seidel the ship's (the solvers' are set again below)
            row = [t]
            for name, sl, _ in slaves:
                row += guard.outputs(name, t) if name in solvers else sl.get(list(recorded[name]))
            result.rows.append(row)
            if writer:
                writer.writerow([repr(x) for x in row])
                if k % flush_every == 0:
                    out.flush()
            if k == n_steps:
                break
            if scene.run.solvers and not guard.running():
                result.completed = False
                result.message = f"every solver stopped ({'; '.join(f.line() for f in result.flags)})"
                break
            h = min(dt, t_end - t) if k == n_steps - 1 else dt
            for name in stepped():
                if coupling == "gauss-seidel":
                    feed([name])
                if name in solvers:
                    guard.step(name, t, h)
                else:
                    by_name[name].step(t, h)
            progress.update(t + h)
        if result.completed and ckpt is not None and ckpt.exists():
            ckpt.unlink()
    except FmuStepRefused as exc:
        result.completed, result.message = False, str(exc)
    except OSError as exc:  # a full disk, a vanished folder: stop, keep what reached the disk
        result.completed = False
        t_last = result.time[-1] if result.rows else t0
        result.output_error = (f"writing {exc.filename or signals_csv} failed at t = {t_last:.6g} s: "
                               f"{exc.strerror or exc}; what reached the disk before is kept")
        result.message = result.output_error
    finally:
        progress.close()
        if out:
            try:
                out.close()
            except OSError:
                pass  # the same failure again: reported above
        for _, sl, _ in slaves:
            sl.close()
    return result


class Validity:
    """The solvers' `valid` flags during a run: raises a Flag the first time a
    solver's `valid` is false or it refuses a step, and applies the action."""

    def __init__(self, result: RunResult, solvers: dict, action: str, notify, recorded: dict):
        self.result, self.solvers, self.action, self.notify = result, solvers, action, notify
        self.recorded = recorded  # name -> the outputs of its row

    def running(self) -> dict:
        """name -> Slave of the solvers still stepped."""
        stopped = set(self.result.stopped)
        return {name: sl for name, sl in self.solvers.items() if name not in stopped}

    def _raise(self, name, t, reason, action):
        flag = Flag(name, float(t), reason, action)
        self.result.flags.append(flag)
        self.notify(flag.line())

    def _reason(self, name) -> str:
        msgs = [m for level, m in self.solvers[name].messages if level in ("WARNING", "ERROR")]
        return re.sub(r"^at t = \S+ s,? ", "", msgs[-1].split("\n")[0]) if msgs else "valid = 0 (no reason logged)"

    def outputs(self, name, t) -> list:
        """The solver's recorded outputs at t as they go to the row: NaN (valid = 0) once stopped or masked."""
        names = self.recorded[name]
        flag = self.result.flag(name)
        if flag is not None and flag.action == "stopped":
            return [0.0 if v == "valid" else np.nan for v in names]
        values = self.solvers[name].get(names)
        if flag is None and not values[names.index("valid")]:
            self._raise(name, t, self._reason(name), self.action)
            return self.outputs(name, t)
        if flag is not None and flag.action == "masked":
            return [x if v == "valid" else np.nan for v, x in zip(names, values)]
        return values

    def step(self, name, t, h) -> None:
        """Step a running solver; a refused step stops it (flagged at t + h, where it could not reach)."""
        try:
            self.solvers[name].step(t, h)
        except FmuStepRefused:
            reason = f"step from t = {t:.6g} s refused: {self._reason(name)}"
            flag = self.result.flag(name)
            if flag is None:
                self._raise(name, t + h, reason, "stopped")
            else:
                flag.action = "stopped"
                self.notify(f"{name}: {reason}; stopped there")

"""Response amplitude operators: frequency sweeps of the sway with the modal
system or the delta-SPH solver, on Dask or in this process.

Branches: 'up' / 'down' run one chain in which every frequency starts from
the final state of the previous one (continuation: both branches of the
bifurcation appear); 'both' runs the two chains in parallel; 'none' starts
every point from rest, all points in parallel. The SPH's default start,
'modal' (start_of), continues the modal system along the chains instead (a
second a point, in this process) and lays each SPH point under the modal
steady wave of its branch: the SPH points then all run in parallel.

Steady state (studies/steady.py, docs/steady.md): a point runs whole forcing
periods until its test ends it, or until `max_periods` (steady = 0 in
rao.csv). A deterministic point (modal system, ship) ends when the distance
of its last period to the periodic state is bounded below `tol` of each
signal's amplitude; its values are the last period's, their bounds that
distance. An SPH point ends when the 95% interval of each crest's fitted
limit (a constant plus a decaying transient, AR(1) noise) is narrower than
+- `tol` of the crest (the trough's than `tol` of the wave height) and no
drift is left; its values are those limits and intervals. Crests and
troughs are measured from the period's mean level at their probe; the mean
levels are columns of their own. A point whose state leaves the
solver's range (modal validity flag, SPH failure) ends at that period with
valid = 0; the chain goes on from that state unless it is not finite.

Nothing lost: each finished point is appended to rao.csv at once (its final
state to states/ first, for the next point of its chain); a rerun with the
same folder skips the finished points and continues each chain from its
last state. An SPH point in progress keeps a checkpoint of its last whole
period (PointCheckpoint), so that a rerun goes on from that period; a
finished one leaves its per-period values in series/<key>.csv, the series
its value and interval were analysed from. At the
end rao.csv is rewritten in a fixed order, so an interrupted and resumed
sweep ends with the same file as an uninterrupted one. With both branches
and the modal start, a frequency whose two modal starts agree is one SPH
run (share_starts)."""

import csv
import json
import os
import shutil
import socket
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fmus.archive import flatten, pack, unpack, write_atomic
from studies import steady as steady_test
from cosim.progress import Progress
from scene.solvers import modal_config, modal_exit, sph_config

VALUES = ("eta_095_max", "eta_099_max", "eta_100_max", "eta_100_min",  # [m] crests at the probes and the trough
          "eta_095_mean", "eta_099_mean", "eta_100_mean")            # at x/L = 1 from the period's mean level there,
# and that mean level above the still level (docs/steady.md: the SPH's mean level drifts); each with _lo and _hi
SHIP_VALUES = ("roll_max",)  # a scene with [ship]: steady roll amplitude [rad], (max - min)/2


def _bounded(names) -> tuple:
    return tuple(c for n in names for c in (n, n + "_lo", n + "_hi"))


COLUMNS = ("omega_ratio", "direction") + _bounded(VALUES) + ("valid", "periods", "periods_used", "steady", "shared")
# shared: 1 where a point is its twin's run on the other branch (both start under one modal wave, share_starts)
WALL_COLUMNS = ("direction", "omega_ratio", "periods", "wall_s", "host", "finished")  # walls.csv: a point's wall
# time [s] over the processes that ran it, the machine, and when it ended (UTC); a twin that did not run has none
OPTIONAL = {"shared": 0}  # columns that files written before them lack, with their value there
SHIP_COLUMNS = COLUMNS + _bounded(SHIP_VALUES)
PROBES = (0.95, 0.99, 1.0)  # x/L of the crests in VALUES
SOLVERS = ("modal", "sph")
STARTS = ("previous", "rest", "modal")  # where a point starts: see start_of
MODAL_START_PERIODS = 1000  # most periods of a modal start's own run to steady, whatever --periods (seconds)
PERIODIC_TOL = 5e-3  # default --tol of the modal and ship sweeps: 0.5% of the amplitude from the periodic state
SPH_TOL = 0.02       # default --tol of an SPH sweep: the 95% half-width, 2% of the crest (docs/steady.md)


def crest_column(probe: float) -> str:
    """rao.csv's column of the steady crest at x/L = probe, one of PROBES."""
    for x in PROBES:
        if abs(probe - x) < 1e-9:
            return f"eta_{round(100 * x):03d}_max"
    raise ValueError(f"probe: {probe:g} is not one of rao.csv's crests, x/L = {', '.join(f'{x:g}' for x in PROBES)}")


def parse_range(text: str):
    """START:STOP:STEP (STOP included when on the grid) -> array of ratios."""
    allowed = "START:STOP:STEP with 0 < START <= STOP, STEP > 0, finite"
    try:
        start, stop, step = (float(x) for x in text.split(":"))
    except ValueError:
        raise ValueError(f"--omega-ratio: = {text!r} is not {allowed}") from None
    if not (np.isfinite([start, stop, step]).all() and start > 0 and stop >= start and step > 0):
        raise ValueError(f"--omega-ratio: = {text!r} is out of range: allowed {allowed}")
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    if n > 10000:
        raise ValueError(f"--omega-ratio: = {text!r} gives {n} frequencies: allowed at most 10000")
    return start + step * np.arange(n)


def default_tol(solver: str) -> float:
    """--tol where it is not given: PERIODIC_TOL for the deterministic
    solvers, SPH_TOL for the SPH (docs/steady.md measures both)."""
    return SPH_TOL if solver == "sph" else PERIODIC_TOL


def check_settings(n_periods: int, window: int, tol: float, workers=None) -> None:
    """The sweep's settings, each checked under its CLI option's name, in the
    order they depend on each other (ValueError: one line)."""
    for option, value, ok, allowed in (
            ("--periods", n_periods, n_periods >= 2, ">= 2"),
            ("--window", window, 1 <= window < n_periods, f"in [1, --periods = {n_periods})"),
            ("--tol", tol, 0 < tol < 1, "in (0, 1)"),
            ("--workers", workers, workers is None or workers >= 1, ">= 1")):
        if not ok:
            raise ValueError(f"{option}: = {value!r} is out of range: allowed {allowed}")


@dataclass(frozen=True)
class PointSpec:
    """One frequency of a sweep, everything a worker needs (picklable)."""
    scene: object
    solver: str
    ratio: float
    direction: str
    max_periods: int
    window: int
    tol: float
    sph_config: object = None  # one SPH configuration (c0) for the whole sweep
    threads: int = 0           # numba threads in the worker; 0: leave as is
    start: str = "previous"    # "previous" (the chain's last state), "rest" or "modal" (see start_of)

    @property
    def key(self):
        return (self.direction, f"{self.ratio:.6g}")


@dataclass(frozen=True)
class PointCheckpoint:
    """An SPH point in progress: the values of its periods so far, its
    stepper's checkpoint (SPHPeriods, ShipPeriods: particles, time, ramp) and
    the chain's modal state, rewritten atomically after every period to
    states/<key>.partial.npz and removed when the point's row is written. A
    point stopped or killed goes on from its last whole period, and its
    later periods repeat bit for bit (SPHSolver.state)."""
    path: Path

    def load(self):
        return unpack(self.path.read_bytes()) if self.path.exists() else None

    def periods(self) -> int:
        record = self.load()
        return 0 if record is None else len(record["obs"])

    def save(self, record: dict) -> None:
        write_atomic(self.path, pack(record))

    def clear(self) -> None:
        self.path.unlink(missing_ok=True)


class _Stopped(Exception):
    """should_stop() said so: abandon the point or the sweep."""


class SweepInterrupted(Exception):
    """A sweep stopped on request; the finished points are in rao.csv."""

    def __init__(self, done: int, total: int, out_dir):
        super().__init__(f"{done} of {total} points done in {Path(out_dir) / 'rao.csv'}")
        self.done, self.total, self.out_dir = done, total, out_dir


def _observations(ext, trace, n_probes: int, ship: bool):
    """One period's values in VALUES (+ SHIP_VALUES) order [m, rad]: the
    crests at the probes and the trough at x/L = 1, each from the period's
    mean level at its probe, then those mean levels; the roll amplitude
    (NaN for eta where the ship is alone)."""
    if n_probes:
        mean = trace[:3].mean(axis=1)
        eta = [ext[0, 0] - mean[0], ext[1, 0] - mean[1], ext[2, 0] - mean[2], ext[2, 1] - mean[2], *mean]
    else:
        eta = [np.nan] * len(VALUES)
    return eta + ([0.5 * (ext[-1, 0] - ext[-1, 1])] if ship else [])


def _periodic_row(obs, traces, window: int):
    """Values of the last period, each within +- the bounded distance to the
    periodic state (studies.steady.periodic_distance, in units of its signal's
    amplitude; a crest from the mean level moves by twice the signal)."""
    dist = steady_test.periodic_distance(traces, window)
    last = traces[-1]
    amp = 0.5 * (last.max(axis=1) - last.min(axis=1))
    scale = [2 * amp[0], 2 * amp[1], 2 * amp[2], 2 * amp[2], amp[0], amp[1], amp[2]] if last.shape[0] > 1 else \
        [np.nan] * len(VALUES)
    scale += [amp[-1]] if len(obs[-1]) > len(VALUES) else []
    return [(v, v - dist * a, v + dist * a) for v, a in zip(obs[-1], scale)], 1


def _stochastic_row(obs, window: int):
    """Each value as its fitted limit (studies.steady.fitted_limit), or, before
    MIN_PERIODS, the mean of the last `window` periods with NaN bounds."""
    x = np.asarray(obs, dtype=float)
    out = []
    for j in range(x.shape[1]):
        if x.shape[0] >= steady_test.MIN_PERIODS and np.isfinite(x[:, j]).all():
            e = steady_test.fitted_limit(x[:, j])
            out.append((e.value, e.lo, e.hi))
        else:
            out.append((float(np.mean(x[-window:, j])), np.nan, np.nan))
    return out, x.shape[0] if x.shape[0] >= steady_test.MIN_PERIODS else min(window, x.shape[0])


def _stochastic_ended(obs, tol: float, ship: bool) -> bool:
    """The SPH point's test on the crests at the probes (scale: the crest),
    the trough and the mean level at x/L = 1 (scale: the wave height there:
    a mean level that still drifts keeps the point running, docs/steady.md)
    and, with [ship], the roll amplitude; scales from the last 10 periods."""
    x = np.asarray(obs, dtype=float)
    recent = np.abs(x[-10:].mean(axis=0))
    height = recent[2] + recent[3]
    cols, scales = ([0, 1, 2, 3, 6], [recent[0], recent[1], recent[2], height, height]) \
        if np.isfinite(x[:, 0]).all() else ([], [])
    if ship:
        cols, scales = cols + [len(VALUES)], scales + [recent[len(VALUES)]]
    return steady_test.stochastic_steady([x[:, j] for j in cols], scales, tol)[0]


def compute_point(spec: PointSpec, previous=None, should_stop=None, on_period=None, checkpoint=None):
    """Run one frequency; previous: (row, state) of the chain's previous point,
    or None to start from rest. Returns (row, final state or None if the run
    left its range fatally, so that the next point starts from rest). With
    spec.start = "modal" the state is the modal system's (modal_steady), the
    chain's continuation, and the SPH point starts under its wave.
    should_stop() is polled after every period: when true, the point is
    abandoned (_Stopped). on_period(extremes) sees each period's (max, min) of
    eta at the probes [m] (benchmarks follow a transient with it). With a
    PointCheckpoint, an SPH point goes on from the one it holds and keeps it
    up to date after every period (previous is then not needed).

    The point ends by the periodic test (modal system, ship alone or with
    the modal tank) or the stochastic one (an SPH tank), studies/steady.py, or
    at spec.max_periods (steady = 0)."""
    scene = spec.scene
    omega = spec.ratio * (scene.omega_r if scene.ship is None else scene.ship.natural_frequency)
    x = [p * scene.tank.length for p in PROBES]
    began = time.perf_counter()
    stochastic = spec.solver == "sph"
    resume = checkpoint.load() if checkpoint is not None and stochastic else None
    ran = 0.0 if resume is None else float(resume.get("wall", 0.0))  # [s] of this point's earlier processes
    state0 = None if previous is None or spec.direction == "none" or spec.start == "rest" else previous[1]
    wave = modal_y = None
    if resume is not None:  # the point's own record: its stepper and the chain's modal state
        state0, modal_y = None, resume.get("y")
    elif spec.start == "modal":  # the chain carries the modal state; the SPH starts under its wave
        modal_y = modal_steady(spec, omega, x, state0, should_stop)
        state0 = None
        if modal_y is not None:
            n = modal_y.size // 2
            wave = (modal_y[:n], modal_y[n:])
    if spec.threads:
        import numba

        numba.set_num_threads(spec.threads)
    ship = scene.ship is not None
    if ship:
        from cosim.ship_loop import ShipPeriods

        stepper, fatal = ShipPeriods(scene, omega, x, state0, resume and resume["stepper"]), 1
    elif spec.solver == "modal":
        from modal_core.observe import NOT_FINITE
        from modal_core.sweep import ModalPeriods

        stepper, fatal = ModalPeriods(modal_config(scene), scene.motion_config(), omega, x, state0), NOT_FINITE
    else:
        from sph_core.sweep import SPHPeriods

        stepper, fatal = SPHPeriods(spec.sph_config, scene.motion_config(), omega, x, state0, wave=wave,
                                    resume=resume and resume["stepper"]), 1
    n_probes = stepper.trace.shape[0] - ship
    obs, traces, worst, is_steady = [], [], 0, False
    if resume is not None:
        obs, worst = [list(o) for o in resume["obs"]], int(resume["worst"])
    for _ in range(len(obs), spec.max_periods):
        if should_stop is not None and should_stop():
            raise _Stopped()
        ext, code = stepper.period()
        worst = max(worst, code)
        if code == fatal:
            break
        obs.append(_observations(ext, stepper.trace, n_probes, ship))
        traces = (traces + [stepper.trace.copy()])[-(2 * spec.window + 1):]
        if on_period is not None:
            on_period(ext)
        if code != 0:  # left the solver's range: the point ends here (valid = 0)
            break
        if stochastic:
            is_steady = _stochastic_ended(obs, spec.tol, ship)
        else:
            is_steady = steady_test.periodic_distance(traces, spec.window) <= spec.tol
        if is_steady:
            break
        if checkpoint is not None and stochastic:
            checkpoint.save({"obs": np.array(obs, dtype=float), "worst": worst, "stepper": stepper.checkpoint(),
                             "wall": ran + time.perf_counter() - began, **({} if modal_y is None else {"y": modal_y})})
    names = VALUES + (SHIP_VALUES if ship else ())
    if not obs:
        values, used = [(np.nan, np.nan, np.nan)] * len(names), 0
    elif stochastic:
        values, used = _stochastic_row(obs, spec.window)
    else:
        values, used = _periodic_row(obs, traces, spec.window)
    row = {"omega_ratio": float(spec.ratio), "direction": spec.direction}
    for name, (v, lo, hi) in zip(names, values):
        row.update({name: float(v), name + "_lo": float(lo), name + "_hi": float(hi)})
    row.update({"valid": int(worst == 0), "periods": len(obs), "periods_used": int(used), "steady": int(is_steady),
                "shared": 0, "wall_s": ran + time.perf_counter() - began})  # wall_s goes to walls.csv, not rao.csv
    if stochastic:  # (to series/, not rao.csv) the per-period values the row was analysed from
        row["series"] = np.array(obs, dtype=float).reshape(len(obs), len(names))
    if spec.start == "modal":  # the chain goes on from the modal state; the SPH state rides along
        return row, (None if modal_y is None else {**stepper.state(), "y": modal_y})
    return row, (None if worst == fatal else stepper.state())


def modal_steady(spec: PointSpec, omega: float, x, state0=None, should_stop=None):
    """The modal system at omega, from state0 (its chain's previous point) or
    from rest, run in whole periods to the sweep's steady criterion (at most
    MODAL_START_PERIODS): its state y = [H, U] at the forcing phase of t = 0,
    or None (with a line on stderr) if it left its range first."""
    import sys

    from modal_core.observe import VALID
    from modal_core.sweep import ModalPeriods

    stepper = ModalPeriods(modal_config(spec.scene), spec.scene.motion_config(), omega, x, state0)
    traces = []
    for k in range(MODAL_START_PERIODS):
        if should_stop is not None and should_stop():
            raise _Stopped()
        ext, code = stepper.period()
        if code != VALID:
            print(f"slosh: omega/omega_r = {spec.ratio:g}: the modal system left its range after "
                  f"{k + 1} period(s); the SPH point starts from rest", file=sys.stderr)
            return None
        traces = (traces + [stepper.trace.copy()])[-(2 * spec.window + 1):]
        if steady_test.periodic_distance(traces, spec.window) <= PERIODIC_TOL:  # whatever the SPH's --tol
            break
    return stepper.state()["y"]


def _real(k) -> bool:
    return k.startswith("eta") or k == "roll_max"


def _format(row) -> dict:
    return {k: (f"{v:.6g}" if k == "omega_ratio" else repr(float(v)) if _real(k) else v)
            for k, v in row.items()}


def _parse(raw, columns) -> dict:
    row = {k: raw[k] if k in raw or k not in OPTIONAL else OPTIONAL[k] for k in columns}
    for k in columns:
        if _real(k) or k == "omega_ratio":
            row[k] = float(row[k])
        elif k != "direction":
            row[k] = int(row[k])
    return row


def _append(path: Path, columns, row: dict) -> None:
    """One csv line, flushed to disk (the header first in a new file)."""
    new = not path.exists() or path.stat().st_size == 0
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        if new:
            w.writeheader()
        w.writerow(row)
        f.flush()
        os.fsync(f.fileno())


def _csv_rows(path: Path) -> list:
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _finished_rows(path: Path, columns) -> dict:
    """key (direction, ratio) -> row of a rao.csv; a torn last line is dropped."""
    rows = {}
    for raw in _csv_rows(path):
        try:
            row = _parse(raw, columns)
        except (KeyError, TypeError, ValueError):
            continue
        rows[(row["direction"], f"{row['omega_ratio']:.6g}")] = row
    return rows


def read_sweep(folder) -> tuple:
    """(settings, rows) of a sweep folder, read without taking its lock (a
    sweep may be writing it): sweep.json's scene and settings, and the
    finished points of rao.csv in file order. ({}, []) where it holds none."""
    folder = Path(folder)
    ident = json.loads((folder / "sweep.json").read_text()) if (folder / "sweep.json").exists() else {}
    columns = SHIP_COLUMNS if any(k.startswith("ship.") for k in ident) else COLUMNS
    return ident, list(_finished_rows(folder / "rao.csv", columns).values())


def read_series(folder) -> dict:
    """key (direction, ratio) -> {column: per-period values} of the SPH points
    of a sweep folder that keep their series (series/<key>.csv, written by
    SweepFolder.write_series), read without taking its lock."""
    out = {}
    for path in sorted(Path(folder).glob("series/*.csv")):
        direction, ratio = path.stem.split("_", 1)
        rows = _csv_rows(path)
        out[(direction, ratio)] = {k: np.array([float(r[k]) for r in rows]) for k in (rows[0] if rows else {})}
    return out


class SweepMismatch(ValueError):
    """The folder holds a sweep of another scene or with other settings."""


class SweepLocked(ValueError):
    """Another process is writing the sweep folder."""


def lock_folder(folder: Path) -> int:
    """An exclusive lock on folder/rao.lock for this process (flock: released
    when the process ends, however it ends), with the holder written in it.
    Returns the descriptor to keep open; SweepLocked names the holder. The
    holder removes the file when it is done (unlock_folder): a lock taken on a
    file that was removed meanwhile is taken again on the new one."""
    import fcntl
    import sys

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "rao.lock"
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = (os.pread(fd, 1000, 0).decode(errors="replace").strip().splitlines() or ["another process"])[0]
            os.close(fd)
            raise SweepLocked(f"--out: {folder} is being written by {holder}; wait for it to end, or run this part "
                              f"into another --out and join the folders with slosh rao-merge") from None
        try:
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                break
        except FileNotFoundError:
            pass
        os.close(fd)  # the holder before removed the file between our open and our lock
    os.ftruncate(fd, 0)
    os.pwrite(fd, (f"pid {os.getpid()} on {socket.gethostname()} since "
                   f"{time.strftime('%Y-%m-%d %H:%M:%S')} ({' '.join(sys.argv[:1] + sys.argv[1:8])})\n").encode(), 0)
    return fd


class SweepFolder:
    """rao.csv, states/ and sweep.json (the scene and settings the points were
    computed with) of one sweep: finished points survive a kill, and are
    never mixed with points of another scene or other settings. The folder
    is locked while this object is open (close(), or a with block): a second
    writer is refused with a line that names the first."""

    def __init__(self, out_dir, identity: dict, force=False, columns=COLUMNS):
        self.dir, self.columns = Path(out_dir), columns
        self.csv, self.states, self.ident = self.dir / "rao.csv", self.dir / "states", self.dir / "sweep.json"
        self.walls = self.dir / "walls.csv"
        self._lock = lock_folder(self.dir)
        try:
            self._open(identity, force)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        if self._lock is not None:
            (self.dir / "rao.lock").unlink(missing_ok=True)  # while still held: no lock file left behind
            os.close(self._lock)  # releases the flock
            self._lock = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _open(self, identity: dict, force: bool) -> None:
        old = json.loads(self.ident.read_text()) if self.ident.exists() else None
        if old is not None and old != identity or old is None and self.csv.exists():
            if not force:
                diff = "an unknown sweep (no sweep.json)" if old is None else "another sweep; it differs in " + \
                    ", ".join(sorted(k for k in set(old) | set(identity) if old.get(k) != identity.get(k)))
                raise SweepMismatch(f"--out: {self.dir} holds {diff}; use another --out, or --force to start over")
            self.csv.unlink(missing_ok=True)
            shutil.rmtree(self.states, ignore_errors=True)
            shutil.rmtree(self.dir / "series", ignore_errors=True)
        self.states.mkdir(parents=True, exist_ok=True)
        self.ident.write_text(json.dumps(identity, indent=1, sort_keys=True))

    def finished(self) -> dict:
        """key -> row of the points already in rao.csv (a torn last line is dropped)."""
        return _finished_rows(self.csv, self.columns)

    def _state_path(self, key) -> Path:
        return self.states / f"{key[0]}_{key[1]}.npz"

    def checkpoint(self, key) -> PointCheckpoint:
        return PointCheckpoint(self.states / f"{key[0]}_{key[1]}.partial.npz")

    def load_state(self, key):
        p = self._state_path(key)
        return unpack(p.read_bytes()) if p.exists() else None

    def record(self, key, row, state) -> None:
        """State first (atomic), then the row, flushed: a row implies its state.
        A row with wall_s (compute_point's) adds its line to walls.csv."""
        if state is not None:
            write_atomic(self._state_path(key), pack(state))
        _append(self.csv, self.columns, _format({k: row[k] for k in self.columns}))
        if "wall_s" in row:
            _append(self.walls, WALL_COLUMNS, {"direction": key[0], "omega_ratio": key[1], "periods": row["periods"],
                                               "wall_s": f"{row['wall_s']:.1f}", "host": socket.gethostname(),
                                               "finished": time.strftime("%Y-%m-%d %H:%M", time.gmtime())})
        if "series" in row:
            self.write_series(key, row["series"])
        self.checkpoint(key).clear()

    def series_path(self, key) -> Path:
        return self.dir / "series" / f"{key[0]}_{key[1]}.csv"

    def write_series(self, key, series) -> None:
        """series/<key>.csv: one line per period, VALUES (+ SHIP_VALUES) [m, rad], exact floats."""
        names = VALUES + (SHIP_VALUES if self.columns == SHIP_COLUMNS else ())
        lines = ["period," + ",".join(names)] + [f"{i + 1}," + ",".join(repr(float(v)) for v in o)
                                                  for i, o in enumerate(series)]
        self.series_path(key).parent.mkdir(exist_ok=True)
        write_atomic(self.series_path(key), ("\n".join(lines) + "\n").encode())

    def rewrite(self, rows) -> None:
        tmp = self.csv.with_suffix(".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=self.columns)
            w.writeheader()
            for r in rows:
                w.writerow(_format(r))
        os.replace(tmp, self.csv)


def ship_sweep_scene(scene, solver: str):
    """A scene with [ship] as its sweep runs it: the wave-moment frequency is
    swept (ratios to the ship's sqrt(c/I)) with --solver as the tank ('none':
    the ship alone). Prescribed sway or heave would force at a second,
    unswept frequency: refused."""
    if solver not in SOLVERS + ("none",):
        raise ValueError(f"--solver must be one of {list(SOLVERS) + ['none']} with [ship], got {solver!r}")
    if scene.motion.sway is not None or scene.motion.heave is not None:
        raise ValueError("slosh rao on a scene with [ship] sweeps the wave moment; remove the prescribed "
                         "[motion.sway] / [motion.heave] (they would force at their own frequency)")
    from scene.parse import check_ship

    solvers = () if solver == "none" else (solver,)
    check_ship(scene.ship, scene.motion, solvers, scene.tank, scene.fluid, scene.run.inputs, scene.run.comm_step)
    return replace(scene, run=replace(scene.run, solvers=solvers))


def _sph_config(scene, ratios):
    """SPH configuration at the highest frequency (its c0 bounds every point's
    gravity), with the violent sound speed if the modal system leaves its
    range at any of the frequencies (scene.solvers.sph_sound_speed)."""
    if scene.ship is not None:
        return None  # ShipPeriods builds it from the scene (its c0 from the coupled modal run)

    def at(r):
        return replace(scene, motion=replace(scene.motion, sway=replace(
            scene.motion.sway, omega=float(r) * scene.omega_r, omega_ratio=None)))

    return sph_config(at(max(ratios)), lambda: next(filter(None, (modal_exit(at(r)) for r in ratios)), None))


def start_of(solver: str, direction: str, start=None, ship=False) -> str:
    """Where each point starts: "previous" (the chain's last state: continuation,
    both branches of the bifurcation), "rest" (the scene's ramp from rest) or
    "modal" (SPH only: a layer laid under the modal system's steady wave at
    the same frequency, the modal system itself continued along the chain).
    Default: "rest" for direction none, else "modal" for the SPH tank (its
    points are independent, like rest's, and follow both modal branches;
    the periods each start needs: benchmarks/sph_start.py, docs/benchmarks.md)
    and "previous" otherwise."""
    if start is None:
        return "rest" if direction == "none" else "modal" if solver == "sph" and not ship else "previous"
    if start not in STARTS:
        raise ValueError(f"--start: = {start!r} is out of range: allowed one of {', '.join(STARTS)}")
    if start == "modal" and (solver != "sph" or ship):
        raise ValueError("--start: = 'modal' is out of range: allowed with --solver sph, for a tank without [ship]")
    if start == "previous" and direction == "none":
        raise ValueError("--start: = 'previous' is out of range: allowed with --direction up, down or both")
    return start


def worker_threads(cores: int, n_workers: int) -> int:
    """numba threads per worker: the cores shared among the workers, at most
    the threads numba may use in this process (NUMBA_NUM_THREADS, which a
    user may have set below the core count; numba refuses more)."""
    from numba import config

    return max(1, min(cores // n_workers, config.NUMBA_NUM_THREADS))


def chains(scene, ratios, direction, solver, max_periods, window, tol, threads=0, start=None):
    """The sweep as chains of PointSpecs: each chain runs in order."""
    sph_cfg = _sph_config(scene, ratios) if solver == "sph" else None
    start = start_of(solver, direction, start, scene.ship is not None)

    def spec(r, d):
        return PointSpec(scene, solver, float(r), d, max_periods, window, tol, sph_cfg, threads, start)

    if direction == "none":
        return [[spec(r, "none")] for r in ratios]
    dirs = ["up", "down"] if direction == "both" else [direction]
    return [[spec(r, d) for r in (ratios[::-1] if d == "down" else ratios)] for d in dirs]


def sweep(scene, ratios, direction="up", out_dir=".", n_periods=300, window=5, solver="modal", tol=None,
          scheduler="local", workers=None, should_stop=None, force=False, start=None) -> list:
    """Run (or finish) the sweep into out_dir; scheduler: 'serial' (this
    process), 'local' (a Dask LocalCluster) or the address of a Dask scheduler.
    should_stop() is polled as the sweep goes: when true, the points in
    progress are abandoned, the workers shut down and SweepInterrupted is
    raised (a rerun finishes the sweep). A folder that holds a sweep of
    another scene or other settings is refused (SweepMismatch) unless force,
    which starts over."""
    scene = ship_sweep_scene(scene, solver) if scene.ship is not None else scene
    if solver not in SOLVERS and scene.ship is None:
        raise ValueError(f"--solver must be one of {list(SOLVERS)} (or 'none', the ship alone, for a scene with "
                         f"[ship]), got {solver!r}")
    if scene.ship is None and (scene.motion.sway is None or scene.motion.table is not None):
        raise ValueError("slosh rao sweeps the sway frequency: the scene needs [motion.sway] (or [ship])")
    if scene.ship is not None and scene.ship.sea is not None:
        raise ValueError(f"slosh rao sweeps a harmonic wave moment: the scene's [ship.wave_moment] is a "
                         f"{scene.ship.sea.kind}; give it amplitude and omega_ratio (slosh run takes the sea)")
    tol = default_tol(solver) if tol is None else tol
    check_settings(n_periods, window, tol, workers)
    start = start_of(solver, direction, start, scene.ship is not None)
    swept = ("name", "plots", "motion.sway.omega", "motion.sway.omega_ratio",  # fields that do not change a point
             "ship.wave_moment.omega", "ship.wave_moment.omega_ratio",
             "sensors", "impact_threshold_pa", "impact_separation")  # sensors read the flow, never drive it
    identity = {**{k: v for k, v in flatten(scene.to_dict()).items() if k not in swept and not k.startswith("run.")},
                "--solver": solver, "--periods": n_periods, "--window": window, "--tol": tol,
                **({} if start == ("rest" if direction == "none" else "previous") else {"--start": start})}
    # (--start enters the identity only where it differs from the starts of before it existed)
    with SweepFolder(out_dir, json.loads(json.dumps(identity, default=str)), force,
                     SHIP_COLUMNS if scene.ship is not None else COLUMNS) as folder:
        rows = _sweep_into(folder, scene, ratios, direction, solver, n_periods, window, tol, scheduler, workers,
                           should_stop, start, out_dir)
    if scene.plots:
        from cosim.plots import plot_rao

        alone = None
        if scene.ship is not None and solver != "none":  # the ship alone beside it: seconds, in alone/
            alone = sweep(replace(scene, plots=False), ratios, direction, Path(out_dir) / "alone", n_periods,
                          window, "none", None if solver == "sph" else tol, "serial", should_stop=should_stop,
                          force=force)
        plot_rao(scene, rows, Path(out_dir) / "rao.png", solver, alone)
    return rows


def _sweep_into(folder, scene, ratios, direction, solver, n_periods, window, tol, scheduler, workers,
                should_stop, start, out_dir) -> list:
    """The points of the sweep not yet in the (locked) folder, then its rows in plan order."""
    done = folder.finished()
    cores = os.cpu_count() or 1
    independent = direction == "none" or start == "modal"  # points that need no other point's SPH state
    n_chains = len(ratios) * (2 if direction == "both" else 1) if independent else 2 if direction == "both" else 1
    n_workers = max(1, min(workers or cores, n_chains, cores))
    threads = 0 if scheduler == "serial" else worker_threads(cores, n_workers)
    plan = chains(scene, ratios, direction, solver, n_periods, window, tol, threads, start)
    total = sum(len(c) for c in plan)
    twins = {}  # the key of a point that runs -> its twin's on the other branch, the same run (share_starts)
    under = {}  # key -> periods run of a point under way (its checkpoint, or the serial loop's count)

    def work():
        """Periods run or no longer needed, each point counted at n_periods: a finished one (or a twin
        whose run is known) whole, one under way at its periods so far. The estimate is therefore of a
        sweep whose points all run to n_periods, an upper bound where some end early."""
        settled = len(done) + sum(1 for c in twins.values() if c not in done)
        return n_periods * settled + sum(p for k, p in under.items() if k not in done)

    under.update({s.key: folder.checkpoint(s.key).periods() for c in plan for s in c if s.key not in done})
    progress = Progress(total, label="points", unit="", work_total=n_periods * total)  # first update: below

    def record(key, row, state):
        folder.record(key, row, state)
        done[key] = {k: v for k, v in row.items() if k not in ("wall_s", "series")}
        progress.update(len(done), work=work())

    def finish(spec, result):
        record(spec.key, result[0], result[1] if spec.direction != "none" else None)
        if spec.key in twins:
            record(twins[spec.key], {**done[spec.key], "direction": twins[spec.key][0], "shared": 1}, result[1])

    stop = should_stop or (lambda: False)
    try:
        if start == "modal":
            todo, starts = modal_start_points(plan, done, stop)
            for up, down in share_starts(plan, starts, 0.1 * tol).items():
                if up not in done or down not in done:  # the one finished or under way runs, else the up one
                    down_first = folder.checkpoint(down).path.exists() and not folder.checkpoint(up).path.exists()
                    run, copy = (down, up) if down in done or down_first and up not in done else (up, down)
                    twins[run] = copy
            todo = [(c, p) for c, p in todo if c[0].key not in twins.values()]
            if twins:
                progress.note(f"{len(twins)} point(s) are their twins' runs on the other branch (their modal starts "
                              f"agree to --tol/10): {', '.join(' '.join(k) for k in twins.values())}")
            for run in [k for k in twins if k in done]:  # the twin finished before it was known
                copy = twins.pop(run)
                record(copy, {**done[run], "direction": copy[0], "shared": 1}, folder.load_state(run))
        else:
            todo = resume_points(plan, done, folder)
        progress.update(len(done), work=work())  # the estimate's start: after the twins, which need no run, are known
        todo.sort(key=lambda item: not folder.checkpoint(item[0][0].key).path.exists())  # those under way first
        if scheduler == "serial":
            for chain, previous in todo:
                for spec in chain:
                    def period_done(_, key=spec.key, name=f"{spec.direction} {spec.ratio:.6g}"):
                        under[key] += 1
                        progress.update(len(done), detail=f"{name}: period {under[key]}/{n_periods}", work=work())

                    previous = compute_point(spec, previous, stop, on_period=period_done,
                                             checkpoint=folder.checkpoint(spec.key))
                    finish(spec, previous)
        else:
            def under_way(keys):  # the periods of the points in progress, from their checkpoints
                under.update({k: folder.checkpoint(k).periods() for k in keys})
                progress.update(len(done), work=work(), detail=", ".join(
                    f"{k[0]} {k[1]}: period {under[k]}/{n_periods}" for k in keys if under[k] > 0))

            _run_dask(todo, finish, scheduler, n_workers, stop, folder.checkpoint, under_way)
    except _Stopped:
        raise SweepInterrupted(len(done), total, out_dir) from None
    finally:
        progress.close()
    rows = [done[s.key] for chain in plan for s in chain]
    folder.rewrite(rows)
    return rows


def merge(out_dir, sources) -> list:
    """Join sweep folders of one sweep (the same sweep.json: the same scene and
    settings, any frequency range or branch) into out_dir, which may hold
    points of it already: every point with its state (and the checkpoint of
    a point under way in a part that no folder has finished), rows in sweep order
    (up ascending, down descending, none ascending). A point that two folders
    hold with different values is refused (ValueError naming it), and so is a
    folder of another sweep (SweepMismatch). `slosh rao` run again into
    out_dir then computes only what is missing."""
    sources = [Path(s) for s in sources]
    idents = {}
    for src in sources:
        if not (src / "sweep.json").exists():
            raise SweepMismatch(f"slosh rao-merge: {src} holds no sweep (no sweep.json)")
        idents[src] = json.loads((src / "sweep.json").read_text())
    first = idents[sources[0]]
    for src, ident in idents.items():
        if ident != first:
            keys = ", ".join(sorted(k for k in set(ident) | set(first) if ident.get(k) != first.get(k)))
            raise SweepMismatch(f"slosh rao-merge: {src} holds another sweep than {sources[0]}; it differs in {keys}")
    columns = SHIP_COLUMNS if any(k.startswith("ship.") for k in first) else COLUMNS
    with SweepFolder(out_dir, first, False, columns) as out:
        rows, origin = out.finished(), {}
        for key in rows:
            origin[key] = out.dir
        for src in sources:
            if src.resolve() == out.dir.resolve():
                continue
            part = SweepFolder(src, first, False, columns)
            try:
                for key, row in part.finished().items():
                    if key in rows and _format(rows[key]) != _format(row):
                        raise ValueError(f"slosh rao-merge: point {key[0]} {key[1]} is in {origin[key]} and {src} "
                                         f"with different values; remove it from one of them")
                    if key not in rows:
                        state = part.load_state(key)
                        if state is not None:
                            write_atomic(out._state_path(key), pack(state))
                        if part.series_path(key).exists():
                            write_atomic(out.series_path(key), part.series_path(key).read_bytes())
                        rows[key], origin[key] = row, src
            finally:
                part.close()
            have = {(w["direction"], w["omega_ratio"]) for w in _csv_rows(out.walls)}
            for w in _csv_rows(src / "walls.csv"):  # the wall times of its points, once each
                if (w["direction"], w["omega_ratio"]) not in have:
                    _append(out.walls, WALL_COLUMNS, w)
            for ck in sorted(src.glob("states/*.partial.npz")):  # a point under way there goes on here
                if not (out.states / ck.name).exists():
                    write_atomic(out.states / ck.name, ck.read_bytes())
        for key in rows:  # (unless some folder finished it)
            out.checkpoint(key).clear()
        order = {"up": 1.0, "none": 1.0, "down": -1.0}
        merged = sorted(rows.values(), key=lambda r: (r["direction"], order[r["direction"]] * r["omega_ratio"]))
        out.rewrite(merged)
    return merged


def resume_points(plan, done, folder) -> list:
    """(chain remainder, previous (row, state) or None) for each chain not yet
    finished: it goes on from the state of its last finished point."""
    todo = []
    for chain in plan:
        i = 0
        while i < len(chain) and chain[i].key in done:
            i += 1
        previous = None
        if 0 < i < len(chain) and chain[0].direction != "none":
            state = folder.load_state(chain[i - 1].key)
            previous = None if state is None else (done[chain[i - 1].key], state)
        if i < len(chain):
            todo.append((chain[i:], previous))
    return todo


def modal_start_points(plan, done, should_stop=None) -> tuple:
    """With --start modal an SPH point needs only the modal state of its chain's
    previous point: the modal chains are run here first (about a second a
    point, modal_steady), and every unfinished SPH point becomes a chain of
    its own, all of them free to run at once. compute_point reruns that one
    modal step from the same state (the same numbers). Returns (todo, key ->
    the modal state its SPH point starts under, None: from rest)."""
    todo, starts = [], {}
    for chain in plan:
        y = None
        for spec in chain:
            if spec.key not in done:
                todo.append(([spec], None if y is None else (None, {"y": y})))
            omega = spec.ratio * spec.scene.omega_r
            x = [p * spec.scene.tank.length for p in PROBES]
            y = starts[spec.key] = modal_steady(spec, omega, x, None if y is None else {"y": y}, should_stop)
    return todo, starts


def share_starts(plan, starts, tol: float) -> dict:
    """up key -> down key of the frequencies where the two branches' SPH
    points start under the same modal wave, |y_up - y_down| <= tol |y_up|
    (2-norm of the modal state (H, U)), or where both start from rest (the
    modal system left its range on both chains): outside the modal system's
    hysteresis band the chains reach one periodic state, and the SPH point,
    deterministic from its start, is one run recorded on both branches
    (shared = 1 on the row of the twin that did not run). The sweep takes
    tol = --tol / 10, a difference of start the SPH's 95% interval cannot see."""
    twins = {}
    for down in [s.key for c in plan for s in c if s.direction == "down"]:
        up = ("up", down[1])
        if up not in starts or down not in starts:
            continue
        a, b = starts[up], starts[down]  # None: the modal system left its range, the point starts from rest
        if a is None or b is None:
            same = a is None and b is None
        else:
            same = np.linalg.norm(a - b) <= tol * np.linalg.norm(a)
        if same:
            twins[up] = down
    return twins


def _run_dask(todo, finish, scheduler, n_workers, should_stop, checkpoint_of, under_way=None):
    """Each chain as Dask futures, each depending on the previous point's.
    The local cluster's worker processes ignore SIGINT (a Ctrl-C reaches the
    whole process group; this process decides, through should_stop); on a
    stop the futures are cancelled and the cluster is closed with Dask's
    logging silenced, then _Stopped is raised. under_way(keys) is called
    every 10 s with the keys of the points not finished yet."""
    import logging

    from dask.distributed import wait

    from studies.cluster import dask_client

    stopped = False
    with dask_client(scheduler, n_workers) as client:
        futures = {}
        for chain, previous in todo:
            prev = previous
            for spec in chain:
                fut = client.submit(compute_point, spec, prev, checkpoint=checkpoint_of(spec.key), pure=False)
                futures[fut] = spec
                prev = fut if spec.direction != "none" else None
        pending, told = set(futures), time.monotonic()
        while pending and not stopped:
            if under_way is not None and time.monotonic() - told > 10.0:
                under_way([futures[f].key for f in pending])
                told = time.monotonic()
            try:
                done, pending = wait(pending, timeout=0.2, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done = ()
            for fut in done:
                finish(futures[fut], fut.result())
            stopped = bool(pending) and should_stop()
        if stopped:
            for name in ("distributed", "tornado", "asyncio"):
                logging.getLogger(name).setLevel(logging.CRITICAL + 1)
            client.cancel(list(pending))
    if stopped:
        raise _Stopped()

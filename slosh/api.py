"""slosh's Python API: the operations of the command line as functions that
return data (docs/api.md).

    import slosh
    sc = slosh.scene("lr1", **{"motion.sway.omega_ratio": 1.02, "sph.resolution": 6})
    r = slosh.run(sc, solvers=["modal", "sph"], t_end=10.0)
    r.signals["modal.eta_100"], r.comparison["pairs"], r.plot("out/lr1")

Bad input raises `SceneError` (a scene field: `.field` names it, the message
gives the value and the allowed range) or `ValueError` (an argument), before
anything long starts. Nothing is written unless an `out` folder is given."""

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scene import SceneError, load_scene

__all__ = ["SceneError", "scene", "run", "Run", "rao", "rao_merge", "design", "build_fmus", "osp", "ssp",
           "reproduce", "stability"]


def scene(name_or_path, **overrides):
    """The validated scene (scene.Scene) of a built-in name or a TOML file.

    Parameters
    ----------
    name_or_path : str or Path
        a built-in scene (`slosh scenes` lists them) or a scene file.
    **overrides
        fields as the CLI's ``--set`` keys, with their values:
        ``scene("lr1", **{"sph.resolution": 10})``, or with ``__`` for the dot:
        ``scene("lr1", sph__resolution=10)``. Values in SI units.

    Raises
    ------
    SceneError
        a field missing, unknown or out of range (its `field` attribute names it).
    """
    sets = [f"{key.replace('__', '.')}={_toml(value)}" for key, value in overrides.items()]
    return load_scene(str(name_or_path), sets)


def _toml(value) -> str:
    """A Python value as a TOML value (what --set parses): tables inline."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return json.dumps(value)  # numbers, strings, true/false: JSON's spelling is TOML's


@dataclass
class Run:
    """The result of `run`.

    Attributes
    ----------
    scene : scene.Scene
        the scene that ran.
    signals : numpy structured array
        one record per communication step: ``time`` [s] and every output as
        ``"<instance>.<variable>"`` (``modal.eta_100`` [m], ``sph.force_x`` [N],
        ``motion.sway`` [m], ...), as ``fmpy.simulate_fmu`` returns its results.
    comparison : dict
        the probe statistics of each solver over its own valid span
        (``comparison["solvers"]``), those of both over their common span
        (``"probes"``) and the pair's amplitude ratio, phase and RMS
        difference (``"pairs"``); with a ship, the roll statistics (``"ship"``).
        The same dict as comparison.json (docs/running.md).
    files : dict
        what was written (empty without `out`).
    result : cosim.master.RunResult
        the master's record of the run (rows, flags, where it was resumed).
    """
    scene: object
    signals: np.ndarray
    comparison: dict
    files: dict
    result: object

    @property
    def flags(self) -> list:
        """Each solver that left its range (cosim.master.Flag: ``.solver``, ``.time`` [s], ``.reason``, ``.action``)."""
        return list(self.result.flags)

    @property
    def completed(self) -> bool:
        """The run reached its end time."""
        return self.result.completed

    @property
    def message(self) -> str:
        return self.result.message

    def plot(self, out_dir) -> list:
        """Draw probes.png, motion.png and loads.png (with sensors also
        pressures.png and impacts.png) into out_dir; returns their paths."""
        from cosim.plots import plot_run

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        return plot_run(self.scene, self.result, out, self.comparison)


def _records(columns, values) -> np.ndarray:
    """A structured array of `values` (rows) with one float field per column."""
    arr = np.asarray(values, dtype=float).reshape(-1, len(columns))
    rec = np.zeros(arr.shape[0], dtype=[(c, float) for c in columns])
    for i, c in enumerate(columns):
        rec[c] = arr[:, i]
    return rec


def _as_scene(value):
    """A Scene as given, or the scene of a built-in name or TOML path (what `scene` returns)."""
    return scene(value) if isinstance(value, (str, Path)) else value


def run(scene, solvers=None, t_end=None, out=None, resume=False, should_stop=None) -> Run:
    """Co-simulate a scene through its FMUs (what ``slosh run`` does).

    Parameters
    ----------
    scene : scene.Scene, or str
        from `scene`, or a built-in name or a TOML path (then `scene(it)`).
    solvers : list of str, optional
        ``["modal"]``, ``["sph"]``, ``["modal", "sph"]`` (or ``[]``: a ship
        alone); default the scene's ``run.solvers``.
    t_end : float, optional
        end time [s]; default the scene's ``run.t_end``.
    out : str or Path, optional
        a folder for the FMUs, signals.csv, comparison.json, the checkpoint and
        the plots (``scene.plots``); None: nothing is written or kept.
    resume : bool
        go on from the checkpoint of an interrupted run in `out`.
    should_stop : callable, optional
        asked after each communication step; True stops the run there (with a
        checkpoint in `out`), as SIGINT does for the CLI.
    """
    from cosim.pipeline import run_scene
    from scene.parse import with_run

    scene = with_run(_as_scene(scene), solvers, t_end)
    if resume and out is None:
        raise ValueError("resume: needs the out folder of the interrupted run")
    res = run_scene(scene, out, resume=resume, should_stop=should_stop)
    r = res["result"]
    return Run(scene, _records(r.columns, r.rows), res["report"], res["files"], r)


def rao(scene, omega_ratio, direction="up", solver="modal", periods=300, window=5, tol=None, start=None,
        out=None, scheduler="serial", workers=None, force=False, should_stop=None) -> np.ndarray:
    """A frequency sweep (what ``slosh rao`` does): one record per point.

    Parameters
    ----------
    omega_ratio : str or sequence of float
        ``"0.8:1.3:0.02"`` (start:stop:step) or the ratios themselves: sway
        frequency / omega_r (with [ship]: wave-moment frequency / sqrt(c/I)).
    direction : "up", "down", "both" or "none"
    solver : "modal", "sph" or "none" (a ship alone)
    periods, window, tol, start
        as the CLI's ``--periods``, ``--window``, ``--tol`` (default by solver,
        docs/steady.md) and ``--start``.
    out : str or Path, optional
        the sweep folder (rao.csv, sweep.json, states; a rerun finishes it);
        None: a temporary folder, removed.
    scheduler : "serial", "local" (a Dask LocalCluster) or a Dask scheduler address
    workers : int, optional
        Dask workers of the local cluster.
    force : bool
        start over in an `out` folder that holds a sweep of another scene or settings.
    should_stop : callable, optional
        True stops the sweep after the points under way (studies.rao.SweepInterrupted).

    Returns
    -------
    numpy structured array with the fields of rao.csv (docs/steady.md): the
    values [m, rad] with their bounds ``_lo``/``_hi``, ``steady``, ``periods``, ...
    """
    from studies.rao import check_settings, default_tol, parse_range, start_of, sweep

    scene = _as_scene(scene)
    tol = default_tol(solver) if tol is None else tol
    check_settings(periods, window, tol, workers)
    ratios = parse_range(omega_ratio) if isinstance(omega_ratio, str) else np.asarray(omega_ratio, dtype=float)
    start_of(solver, direction, start, scene.ship is not None)
    with tempfile.TemporaryDirectory(prefix="slosh_rao_") as tmp:
        rows = sweep(scene, ratios, direction, out if out is not None else tmp, periods, window, solver, tol,
                     scheduler, workers, should_stop=should_stop, force=force, start=start)
    return _rows(rows)


def design(scene, depths=None, lengths=None, breadths=None, omega_ratio="0.5:1.5:0.025", seeds=(1, 2, 3), out=None,
           scheduler="serial", workers=None, force=False) -> list:
    """Size a ship's anti-roll tank (what ``slosh design`` does; studies.tank_design, docs/ship.md).

    Parameters
    ----------
    scene : scene.Scene, or str
        a scene with [ship] and the modal tank; a harmonic [ship.wave_moment] maps the largest steady roll
        over the band `omega_ratio`, a JONSWAP one the mean significant roll over `seeds`.
    depths, lengths, breadths : sequences of float [m], optional
        the grid (default: the scene's h x 0.5 ... 1.5, L x 0.8 ... 1.2, its breadth); each cell's tank is
        centred on the roll axis.
    out : str or Path, optional
        the map's folder (design.csv, map.png, cells/; a rerun finishes it); None: a temporary folder, removed.
    scheduler, workers, force
        as for `rao`.

    Returns
    -------
    list of dict, one a cell, with the fields of design.csv (studies.tank_design.COLUMNS): the roll [rad]
    and the ship alone's, the reduction, the cell's mass ratio and tuning against Den Hartog's, ``valid``.
    """
    from studies.tank_design import default_grid, design as run

    scene = _as_scene(scene)
    grid = default_grid(scene)
    with tempfile.TemporaryDirectory(prefix="slosh_design_") as tmp:
        return run(scene, grid[0] if depths is None else depths, grid[1] if lengths is None else lengths,
                   breadths, omega_ratio, seeds, out if out is not None else tmp, scheduler, workers, force)


def rao_merge(out, parts) -> np.ndarray:
    """Join the folders `parts` of one sweep, split by branch or frequency range,
    into the sweep folder `out` (what ``slosh rao-merge`` does); the rows as `rao` returns them."""
    from studies.rao import merge

    return _rows(merge(out, [str(p) for p in parts]))


def _rows(rows) -> np.ndarray:
    """Sweep rows (dicts) as a numpy structured array (direction as text)."""
    if not rows:
        return np.zeros(0)
    names = list(rows[0])
    dtype = [(n, "U4" if n == "direction" else float) for n in names]
    return np.array([tuple(r[n] for n in names) for r in rows], dtype=dtype)


def osp(scene, out, run=False) -> dict:
    """The FMUs and OspSystemStructure.xml of a scene for an OSP host (what ``slosh osp`` does);
    with run, libcosim (libcosimpy) runs it. Returns {"structure": path, "fmus": {name: path}} and,
    with run, "signals": {"time": [s], "<instance>.<variable>": samples}."""
    from cosim.master import instances
    from cosim.osp import system_structure
    from fmus.build import build_fmus as build
    from fmus.build import fmu_kind
    from fmus.parameters import PROBE_OUTPUTS

    scene = _as_scene(scene)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fmus = build(out / "fmus", sorted({fmu for _, fmu, _ in instances(scene)}),
                 kind=fmu_kind(scene.run.fmu_kind, "libcosim"))
    xml = out / "OspSystemStructure.xml"
    xml.write_text(system_structure(scene))
    res = {"structure": xml, "fmus": fmus}
    if run:
        from cosim.libcosim_host import run_osp

        steps = int(round(scene.run.t_end / scene.run.comm_step))
        res["signals"] = run_osp(xml, steps, {**{s: list(PROBE_OUTPUTS) for s in scene.run.solvers},
                                              **({"ship": ["roll", "tank_moment"]} if scene.ship else {})})
    return res


def ssp(scene, path) -> Path:
    """An SSP 1.0 archive of a scene with its FMUs inside, for C++ hosts such as
    the ecos command line (what ``slosh ssp`` does); returns its path."""
    from cosim.master import instances
    from cosim.ssp import write_ssp
    from fmus.build import build_fmus as build
    from fmus.build import fmu_kind

    scene = _as_scene(scene)
    with tempfile.TemporaryDirectory(prefix="slosh_ssp_") as tmp:
        return write_ssp(scene, Path(path), build(tmp, [fmu for _, fmu, _ in instances(scene)],
                                                  kind=fmu_kind(scene.run.fmu_kind, "ecos")))


def reproduce(full=False, out="out/reproduce", scheduler="local", figures=None) -> dict:
    """The paper's figures 3-13 and report.md (what ``slosh reproduce`` does),
    QUICK or FULL (docs/reproduce.md); returns {"files": [...], ...} as studies.reproduce.reproduce.
    figures: some of the numbers 3-13, as a list or "3,10,11" (default all); ValueError otherwise."""
    from studies.reproduce import FULL, QUICK, parse_figures
    from studies.reproduce import reproduce as make

    wanted = parse_figures(figures)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return make(FULL if full else QUICK, out, scheduler, wanted)


def build_fmus(out, names=None, fmi=2, kind="python") -> dict:
    """Build the FMUs into `out` (what ``slosh build-fmus`` does); {name: path}.
    names: some of TankMotion, ModalSloshing, SPHSloshing, ShipRoll (default all); fmi: 2 or 3;
    kind: "python" (pythonfmu), or "native" (TankMotion, ModalSloshing, ShipRoll in C with their sources and
    the binaries of every platform zig cc builds here, and SPHSloshing whose C layer runs the SPH in a child
    Python; fmus.native)."""
    from fmus.build import MODELS
    from fmus.build import build_fmus as build

    return build(out, tuple(MODELS) if names is None else tuple(names), fmi=fmi, kind=kind, targets=None)


def stability(cases="quick", on_outcome=None) -> list:
    """Run the stability matrix (what ``slosh stability`` does): a list of
    studies.stability.Outcome (``.verdict`` PASS/FAIL/..., ``.periods``,
    ``.wall`` [s], ...). cases: "quick", "long", "violent", or a list of
    studies.stability.Case; on_outcome(case, outcome, done, total) is called
    after each case."""
    from studies.stability import LONG, QUICK, run_case, violent

    named = {"quick": lambda: QUICK, "long": lambda: LONG + violent(), "violent": violent}
    if isinstance(cases, str):
        if cases not in named:
            raise ValueError(f"cases: = {cases!r} is not one of {sorted(named)} (or a list of Case)")
        cases = named[cases]()
    outcomes = []
    for case in cases:
        outcomes.append(run_case(case))
        if on_outcome is not None:
            on_outcome(case, outcomes[-1], len(outcomes), len(cases))
    return outcomes

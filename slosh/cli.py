"""The `slosh` command line: parses, checks every argument and the output
folder, then calls library functions. Heavy imports (numba, fmpy,
matplotlib) are made lazily inside each command.

Exit status: 0 completed; 1 stopped by a solver (an invalid state with
run.on_invalid = "stop", a refused step) or a FAIL in the stability matrix;
2 bad input (a scene field, a command-line argument, an unusable output
folder, a full disk); 130 interrupted (SIGINT, SIGTERM)."""

import argparse
import json
import math
import re
import shlex
import sys
import time
from pathlib import Path

from slosh import outdir


class UsageError(ValueError):
    """A command-line argument out of range; the message names the option."""


def _allowed(option, value, ok: bool, allowed: str):
    if not ok:
        raise UsageError(f"{option}: = {value!r} is out of range: allowed {allowed}")


def note(line: str) -> None:
    print(f"slosh: {line}", file=sys.stderr, flush=True)


def _scene(args):
    """The scene of the command line (name or file, --set and option overrides);
    each option is checked under its own name; prints the modal system's
    range warnings when the scene uses it, and the SPH sound speed and its
    reason when it runs the SPH tank."""
    from scene import SOLVERS, load_scene
    from scene.solvers import modal_warnings

    overrides = list(getattr(args, "set", None) or [])
    if getattr(args, "solvers", None):
        names = [] if args.solvers == "none" else args.solvers.split(",")  # none: a ship alone
        for n in names:
            _allowed("--solvers", n, n in SOLVERS,
                     f"a comma-separated list of {', '.join(SOLVERS)} (or none, with [ship])")
        _allowed("--solvers", args.solvers, len(set(names)) == len(names), "distinct names")
        overrides.append("run.solvers=" + json.dumps(names))
    if getattr(args, "coupling", None):
        overrides.append("run.coupling=" + json.dumps(args.coupling))
    if getattr(args, "fmi", None):
        overrides.append(f"run.fmi={args.fmi}")
    if getattr(args, "kind", None):
        overrides.append("run.fmu_kind=" + json.dumps(args.kind))
    t_end = getattr(args, "t_end", None)
    if t_end is not None:
        comm = load_scene(args.scene, overrides).run.comm_step
        _allowed("--t-end", t_end, math.isfinite(t_end) and t_end >= comm,
                 f">= run.comm_step = {comm:g} s (finite)")
        overrides.append(f"run.t_end={t_end!r}")
    scene = load_scene(args.scene, overrides)
    if "modal" in scene.run.solvers or getattr(args, "solver", None) == "modal":
        for w in modal_warnings(scene):
            print(f"slosh: warning: {w}", file=sys.stderr)
    if "sph" in scene.run.solvers and getattr(args, "solver", None) is None:
        from cosim.ship_loop import sound_speed

        note("SPH sound speed c0 = %.4g m/s, %s" % sound_speed(scene))
    return scene


def _out(args, writes=(), default=None, interrupted=None):
    """The checked --out folder (default: `default`); says what it overwrites."""
    out = Path(args.out) if args.out is not None else default
    if getattr(args, "resume", False) and not (out / interrupted).exists():
        raise UsageError(f"--resume: no {interrupted} in {out} to resume from (a completed run removes it)")
    replaced = outdir.prepare(out, writes, interrupted=interrupted, resume=getattr(args, "resume", False),
                              force=getattr(args, "force", False))
    if replaced and not getattr(args, "resume", False):
        note(f"overwriting {', '.join(replaced)} in {out} (a previous run)")
    return out


def cmd_scenes(args):
    from scene import BUILTIN, read_raw

    for name in BUILTIN:
        raw, _ = read_raw(name)
        print(f"{name:10s} {raw.get('description', '')}")


def cmd_show(args):
    scene = _scene(args)
    d = scene.to_dict()
    d["omega_r"] = scene.omega_r
    print(json.dumps(d, indent=2))


def cmd_build(args):
    from fmus.build import MODELS
    from slosh.api import build_fmus

    NATIVE_KIND = {"SPHSloshing": "native C, the SPH in a child Python"}

    out = _out(args, [f"{n}.fmu" for n in MODELS], Path("fmus_out"))
    kinds = ("python", "native") if args.kind == "both" else (args.kind,)
    for kind in kinds:
        folder = out / kind if len(kinds) > 1 else out
        for name, path in build_fmus(folder, fmi=args.fmi or 2, kind=kind).items():
            what = "pythonfmu" if kind == "python" else NATIVE_KIND.get(name, "native C")
            print(f"{name}: {path} ({what})")


class StopRequest:
    """SIGINT/SIGTERM handler for long runs: records the signal so that the master
    stops after the current communication step and checkpoints (no exception
    is raised inside an FMU callback)."""

    def __init__(self):
        self.signal = None

    def __call__(self, signum, frame):
        self.signal = signum

    def __enter__(self):
        import signal

        self._old = {s: signal.signal(s, self) for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc):
        import signal

        for s, handler in self._old.items():
            signal.signal(s, handler)

    def requested(self) -> bool:
        return self.signal is not None


RUN_FILES = ("signals.csv", "comparison.json", "probes.png", "motion.png", "loads.png", "fmus", "snapshots")


def cmd_run(args):
    from cosim.master import CHECKPOINT
    from slosh.api import run

    scene = _scene(args)
    out = _out(args, RUN_FILES, outdir.default(scene.name), interrupted=CHECKPOINT)
    t0 = time.perf_counter()
    with StopRequest() as stop:
        res = run(scene, out=out, resume=args.resume, should_stop=stop.requested)
    r = res.result
    status = exit_status(r, stop.requested())
    resumed = "" if r.resumed_at is None else f" (resumed at t = {r.resumed_at:.6g} s)"
    state = "INTERRUPTED" if status == 130 else "completed" if r.completed else "STOPPED"
    print(f"{scene.name}: {state} at t = {r.time[-1]:.6g} s in {time.perf_counter() - t0:.1f} s wall{resumed}")
    if not r.completed and status != 130:
        print(f"  reason: {r.message}")
    for f in r.flags:
        print(f"  {f.solver}: invalid from t = {f.time:.6g} s ({f.action}); compared up to "
              f"t = {res.comparison['window_s'][1]:.6g} s")
    for key, path in res.files.items():
        for p in (path if isinstance(path, list) else [path]):
            print(f"  {key}: {p}")
    print(f"  exit status {status}: {exit_meaning(r, status, args)}")
    return status


def exit_meaning(result, status: int, args) -> str:
    """The last line of a run: what its exit status says."""
    if status == 130:
        again = [a for a in args.argv if a != "--resume"] + ["--resume"]
        return f"interrupted; continue with: slosh {shlex.join(again)}"
    if status == 0:
        return "every solver ran to the end"
    stopped = [f"{f.solver} stopped at t = {f.time:.6g} s" for f in result.flags if f.action == "stopped"]
    return f"not every solver ran to the end ({'; '.join(stopped) or result.message})"


def exit_status(result, interrupted: bool) -> int:
    """0 completed with every solver to the end; 1 stopped by a solver (a
    flag with run.on_invalid = 'stop', a refused step); 130 interrupted
    (2, bad input, comes from main)."""
    if interrupted:
        return 130
    return 0 if result.completed and not result.stopped else 1


def cmd_rao(args):
    from slosh.api import rao
    from studies.rao import SweepInterrupted, check_settings, default_tol, parse_range, start_of

    tol = default_tol(args.solver) if args.tol is None else args.tol
    check_settings(args.periods, args.window, tol, args.workers)  # sweep() checks them again, as a library
    _check_scheduler(args.scheduler)
    ratios = parse_range(args.omega_ratio)
    scene = _scene(args)
    start_of(args.solver, args.direction, args.start, scene.ship is not None)
    out = _out(args, (), outdir.default(scene.name, "-rao"))
    t0 = time.perf_counter()
    try:
        with StopRequest() as stop:
            rows = rao(scene, ratios, args.direction, args.solver, args.periods, args.window, tol, args.start, out,
                       args.scheduler, args.workers, force=args.force, should_stop=stop.requested)
    except SweepInterrupted as exc:
        again = [a for a in args.argv if a != "--force"]
        if args.out is None:
            again += ["--out", str(out)]
        note(f"interrupted: {exc}; finish the sweep with: slosh {shlex.join(again)}")
        return 130
    print(f"{len(rows)} points ({len(ratios)} frequencies, direction {args.direction}, {args.solver}, "
          f"at most {args.periods} periods each) in {time.perf_counter() - t0:.1f} s; "
          f"wrote {out / 'rao.csv'}")
    unsteady = [r for r in rows if not r["steady"]]
    if unsteady:
        print(f"  {len(unsteady)} point(s) reached --periods without a steady state (steady = 0 in rao.csv)")
    bad = [r for r in rows if not r["valid"]]
    if bad:
        print(f"  {len(bad)} point(s) left the solver's range (valid = 0 in rao.csv)")


def _values(text: str, option: str) -> list:
    """START:STOP:STEP (STOP included on the grid) or a,b,c -> floats [m], for the options of design."""
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not (step > 0 and stop >= start and (stop - start) / step <= 1000):
                raise ValueError
            return [round(start + step * k, 10) for k in range(int(math.floor((stop - start) / step + 1e-9)) + 1)]
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise UsageError(f"{option}: = {text!r} is not START:STOP:STEP (STEP > 0, at most 1001 values) nor "
                         f"a,b,c in m") from None


def cmd_design(args):
    from slosh.api import design
    from studies.tank_design import best, default_grid, den_hartog, equivalent_tank

    _check_scheduler(args.scheduler)
    scene = _scene(args)
    grid = default_grid(scene)
    depths = grid[0] if args.depths is None else _values(args.depths, "--depths")
    lengths = grid[1] if args.lengths is None else _values(args.lengths, "--lengths")
    breadths = None if args.breadths is None else _values(args.breadths, "--breadths")
    seeds = [int(s) for s in args.seeds.split(",")]
    out = _out(args, (), outdir.default(scene.name, "-design"))
    t0 = time.perf_counter()
    rows = design(scene, depths, lengths, breadths, args.omega_ratio, seeds, out, args.scheduler, args.workers,
                  args.force)
    print(f"{len(rows)} cells in {time.perf_counter() - t0:.1f} s; wrote {out / 'design.csv'} and "
          f"{out / 'map.png'}")
    if scene.ship is not None and scene.run.solvers:
        eq = equivalent_tank(scene)
        f, z = den_hartog(eq.mass_ratio)
        print(f"  the scene's tank: mass ratio {eq.mass_ratio:.3g}, tuning {eq.tuning:.3g} (Den Hartog {f:.3g}), "
              f"damping ratio {eq.zeta_1:.3g} (Den Hartog {z:.3g})")
    b = best(rows)
    if b is None:
        print("  no cell stayed in the modal system's range")
    else:
        print(f"  best: h = {b['depth_m']:g} m, L = {b['length_m']:g} m, D = {b['breadth_m']:g} m: roll "
              f"{b['roll_rad']:.4g} rad against {b['roll_alone_rad']:.4g} alone ({100 * b['reduction']:.1f}% "
              f"less), tuning {b['tuning']:.3g} (Den Hartog {b['den_hartog_tuning']:.3g})")
    bad = [r for r in rows if int(r["valid"]) != 1]
    if bad:
        print(f"  {len(bad)} cell(s) left the modal system's range (valid = 0, crossed on the map)")


def cmd_rao_merge(args):
    from slosh.api import rao_merge

    rows = rao_merge(args.out, args.folders)
    print(f"{len(rows)} points in {Path(args.out) / 'rao.csv'} (from {', '.join(args.folders)}); "
          f"slosh rao with the sweep's command and --out {args.out} computes what is missing")


def _check_scheduler(value):
    _allowed("--scheduler", value, value in ("local", "serial") or bool(re.fullmatch(r"(\w+://)?[\w.-]+:\d+", value)),
             "'local', 'serial' or a Dask scheduler address such as tcp://host:8786")


def cmd_osp(args):
    """FMUs and OspSystemStructure.xml of a scene for an OSP host; --run runs it in libcosim."""
    import csv

    from slosh.api import osp

    scene = _scene(args)
    out = _out(args, ("fmus", "OspSystemStructure.xml", "libcosim_signals.csv"), outdir.default(scene.name, "-osp"))
    t0 = time.perf_counter()
    res = osp(scene, out, run=args.run)
    print(f"wrote {res['structure']} and {out / 'fmus'}")
    if args.run:
        steps = int(round(scene.run.t_end / scene.run.comm_step))
        with open(out / "libcosim_signals.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(list(res["signals"]))
            w.writerows(zip(*[[repr(float(x)) for x in v] for v in res["signals"].values()]))
        print(f"libcosim: {steps} steps in {time.perf_counter() - t0:.1f} s; wrote {out / 'libcosim_signals.csv'}")


def cmd_ssp(args):
    """An SSP 1.0 archive of a scene (its FMUs inside) for C++ hosts such as the ecos command line."""
    import shlex

    from slosh.api import ssp

    scene = _scene(args)
    name = f"{scene.name}.ssp"
    out = _out(args, (name,), outdir.default(scene.name, "-ssp"))
    from cosim.host_env import HostEnvError, ecos_binary, ecos_library_path
    from fmus.build import fmu_kind

    path = ssp(scene, out / name)
    args = (f"simulate --path {shlex.quote(str(path))} --parameterSet {shlex.quote(scene.name)} "
            f"--stopTime {scene.run.t_end:g} --stepSize {scene.run.comm_step:g}")
    print(f"wrote {path}; run it in ecos with:")
    if fmu_kind(scene.run.fmu_kind, "ecos") == "native":
        try:  # native FMUs: no Python in the host (the SPH runs in a child Python), only ecos's own libtbb
            ecos, lib = shlex.quote(str(ecos_binary())), ecos_library_path()
        except HostEnvError:
            ecos, lib = "ecos", ""
        print(f"  {'LD_LIBRARY_PATH=' + shlex.quote(lib) + ' ' if lib else ''}{ecos} {args}")
    else:  # pythonfmu FMUs: the host loads Python
        print(f"  slosh host-env ecos {args}")


def cmd_host_env(args):
    """Print the environment a C/C++ host needs to load the FMUs, or run a command under it."""
    import os
    import shlex
    import subprocess

    from cosim.host_env import HostEnvError, ecos_binary, host_environment

    try:
        env = host_environment()
        command = list(args.command)
        if command and command[0] == "ecos":
            command[0] = str(ecos_binary())
    except HostEnvError as exc:
        raise UsageError(f"host-env: {exc}") from None
    if not command:
        for key, value in env.items():
            print(f"export {key}={shlex.quote(value)}")
        return 0
    return subprocess.run(command, env={**os.environ, **env}).returncode


def cmd_reproduce(args):
    """The paper's figures 3-13 and report.md (QUICK by default, FULL with --full)."""
    from slosh.api import reproduce
    from studies.reproduce import parse_figures

    _check_scheduler(args.scheduler)
    figures = parse_figures(args.figures)
    out = _out(args, ("report.md",), Path("out/reproduce"))
    t0 = time.perf_counter()
    res = reproduce(args.full, out, args.scheduler, figures)
    print(f"wrote {len(res['files'])} figures and {out / 'report.md'} in "
          f"{time.perf_counter() - t0:.0f} s")


def cmd_stability(args):
    """Run the stability matrix (QUICK, or LONG with --long); write stability.md and .json."""
    from slosh.api import stability
    from studies.stability import as_json, markdown

    out = _out(args, ("stability.md", "stability.json"), Path("out/stability"))
    done = []

    def report(case, o, k, total):
        done.append(o)
        print(f"[{k}/{total}] {case.solver:5s} {case.name}: {o.verdict} "
              f"({o.periods:.3g} periods, {o.wall:.1f} s)", flush=True)
        (out / "stability.md").write_text(markdown(done))  # as it goes
        (out / "stability.json").write_text(json.dumps(as_json(done), indent=2))

    outcomes = stability("violent" if args.violent else "long" if args.long else "quick", on_outcome=report)
    print(markdown(outcomes))
    return 0 if all(o.verdict != "FAIL" for o in outcomes) else 1


DEMO_OVERRIDES = ["run.t_end=20.0", "sph.resolution=8"]


def cmd_demo(args):
    """lr1 near resonance through all three FMUs: modal and SPH compared at the probes."""
    args.scene, args.set, args.solvers, args.t_end = "lr1", DEMO_OVERRIDES, "modal,sph", None
    args.resume, args.force, args.coupling, args.fmi = False, False, None, None
    args.out = args.out or "out/demo"
    code = cmd_run(args)
    print(f"demo plots are in {Path(args.out).resolve()}")
    return code


def build_parser():
    from scene.model import FMU_KINDS

    p = _Parser(prog="slosh", description="Sloshing in ship tanks: scenes, FMUs, co-simulation")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("scenes", help="list the built-in scenes").set_defaults(fn=cmd_scenes)

    def scene_args(q):
        q.add_argument("scene", help="built-in scene name or path to a TOML file")
        q.add_argument("--set", action="append", metavar="KEY.PATH=VALUE", help="override a scene field")

    def cosim_args(q, out):  # what the co-simulating commands (run, osp, ssp) share
        scene_args(q)
        q.add_argument("--solvers", help="comma-separated, e.g. modal,sph; none: the ship alone (a scene with [ship])")
        q.add_argument("--t-end", type=float)
        q.add_argument("--out", help=f"folder (default: {out})")
        q.add_argument("--kind", choices=FMU_KINDS,
                       help="the FMUs: python (pythonfmu) or native (C; the SPH in a child Python); default: the "
                            "scene's run.fmu_kind, auto: python for run, native for osp and ssp")

    q = sub.add_parser("show", help="print the resolved scene")
    scene_args(q)
    q.set_defaults(fn=cmd_show)
    q = sub.add_parser("build-fmus", help="write the FMUs")
    q.add_argument("--out", help="folder (default: fmus_out)")
    q.add_argument("--fmi", type=int, choices=(2, 3), help="FMI version: 2 (default, pythonfmu) or 3 (pythonfmu3)")
    q.add_argument("--kind", choices=("python", "native", "both"), default="python",
                   help="python (pythonfmu, the default), native (in C with their sources, binaries for every "
                        "platform zig cc builds; SPHSloshing runs its SPH in a child Python), or both (into "
                        "DIR/python and DIR/native)")
    q.set_defaults(fn=cmd_build)
    q = sub.add_parser("run", help="co-simulate a scene through the FMUs")
    cosim_args(q, "out/<scene name>")
    q.add_argument("--force", action="store_true", help="start over in a folder that holds an interrupted run")
    q.add_argument("--coupling", choices=("gauss-seidel", "jacobi"),
                   help="order of the motion -> solver exchange (default: the scene's run.coupling)")
    q.add_argument("--fmi", type=int, choices=(2, 3),
                   help="FMI version of the FMUs: 2 or 3, with the free-surface profile (default: run.fmi)")
    q.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from the checkpoint in --out")
    q.set_defaults(fn=cmd_run)
    q = sub.add_parser("osp", help="FMUs and OspSystemStructure.xml for libcosim / OSP hosts")
    cosim_args(q, "out/<scene name>-osp")
    q.add_argument("--run", action="store_true", help="also run it in libcosim (needs libcosimpy)")
    q.set_defaults(fn=cmd_osp)
    q = sub.add_parser("ssp", help="an SSP 1.0 archive of a scene for C++ hosts (ecos)")
    cosim_args(q, "out/<scene name>-ssp")
    q.set_defaults(fn=cmd_ssp)
    q = sub.add_parser("host-env", help="environment for C/C++ hosts: print it, or run a command under it")
    q.add_argument("command", nargs=argparse.REMAINDER,
                   help="a command to run under it; 'ecos' is the ecos command line of ecospy")
    q.set_defaults(fn=cmd_host_env)
    q = sub.add_parser("rao", help="frequency sweep (response amplitude operator)")
    scene_args(q)
    q.add_argument("--solver", default="modal", choices=("modal", "sph", "none"),
                   help="the tank's solver; 'none' (a scene with [ship] only): the ship alone")
    q.add_argument("--omega-ratio", required=True, metavar="START:STOP:STEP",
                   help="sway frequency / omega_r; with [ship]: wave-moment frequency / sqrt(c/I)")
    q.add_argument("--direction", default="up", choices=("up", "down", "both", "none"))
    q.add_argument("--start", choices=("previous", "rest", "modal"),
                   help="where each point starts: the chain's previous state, rest (with the ramp), or (SPH) "
                        "under the modal system's steady wave at that frequency; default: rest for --direction "
                        "none, else modal for SPH, previous for the modal system")
    q.add_argument("--periods", type=int, default=300, help="most forcing periods per frequency")
    q.add_argument("--window", type=int, default=5,
                   help="periods over which the periodic test measures the contraction (and an unfinished SPH point is averaged)")
    q.add_argument("--tol", type=float,
                   help="steady: modal and ship, the bounded distance to the periodic state below tol x "
                        "amplitude (default 0.005); SPH, the 95%% half-width of each crest below tol x crest, "
                        "no drift left (default 0.02); docs/steady.md")
    q.add_argument("--scheduler", default="local",
                   help="'local' (a Dask LocalCluster), 'serial' (this process) or a Dask scheduler address")
    q.add_argument("--workers", type=int, help="Dask workers of the local cluster (default: chains, cores)")
    q.add_argument("--out", help="folder (default: out/<scene name>-rao); a rerun finishes the sweep in it")
    q.add_argument("--force", action="store_true",
                   help="start over in a folder that holds a sweep of another scene or other settings")
    q.set_defaults(fn=cmd_rao)
    q = sub.add_parser("design", help="size an anti-roll tank: the ship's roll over fill depth and tank length")
    scene_args(q)
    q.add_argument("--depths", metavar="VALUES",
                   help="fill depths h [m], START:STOP:STEP or a,b,c (default: the scene's h x 0.5, 0.75, 1, 1.25, 1.5)")
    q.add_argument("--lengths", metavar="VALUES",
                   help="tank lengths L [m] (default: the scene's L x 0.8, 0.9, 1, 1.1, 1.2); each tank is centred on "
                        "the roll axis")
    q.add_argument("--breadths", metavar="VALUES", help="tank breadths D [m] (default: the scene's)")
    q.add_argument("--omega-ratio", default="0.5:1.5:0.025", metavar="START:STOP:STEP",
                   help="a harmonic wave moment: the band of omega / sqrt(c/I) whose largest steady roll is mapped")
    q.add_argument("--seeds", default="1,2,3", help="a JONSWAP sea: the seeds whose significant rolls are averaged")
    q.add_argument("--scheduler", default="local",
                   help="'local' (a Dask LocalCluster), 'serial' (this process) or a Dask scheduler address")
    q.add_argument("--workers", type=int, help="Dask workers of the local cluster (default 2)")
    q.add_argument("--out", help="folder (default: out/<scene name>-design); a rerun finishes the map in it")
    q.add_argument("--force", action="store_true", help="start over in a folder that holds another map")
    q.set_defaults(fn=cmd_design)
    q = sub.add_parser("rao-merge", help="join sweep folders of one sweep (parts run by other processes)")
    q.add_argument("folders", nargs="+", help="sweep folders of the same sweep (same sweep.json)")
    q.add_argument("--out", required=True, help="the folder they are joined into (it may hold points already)")
    q.set_defaults(fn=cmd_rao_merge)
    q = sub.add_parser("reproduce", help="the paper's figures 3-13 and a report (--quick or --full)")
    mode = q.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="coarse settings, minutes (the default)")
    mode.add_argument("--full", action="store_true", help="production settings (hours to days, see README)")
    q.add_argument("--figures", help="the figures to make, e.g. 3,10,11 (default: all of 3-13)")
    q.add_argument("--out", help="folder (default: out/reproduce)")
    q.add_argument("--scheduler", default="local", help="Dask: 'local', 'serial' or a scheduler address")
    q.set_defaults(fn=cmd_reproduce)
    q = sub.add_parser("stability", help="stability matrix: scenes at the extremes, outcome table")
    q.add_argument("--long", action="store_true",
                   help="the long runs (modal 2000, SPH 200 periods) and the violent set")
    q.add_argument("--violent", action="store_true",
                   help="the violent set: INSEAN breaking, A/h = 3, roll 30 deg, heave at 0.9 g, dam break")
    q.add_argument("--out", help="folder (default: out/stability)")
    q.set_defaults(fn=cmd_stability)
    q = sub.add_parser("demo", help="the main job: lr1 near resonance, modal and SPH (h/dx = 8), 20 s")
    q.add_argument("--out", help="folder (default: out/demo)")
    q.set_defaults(fn=cmd_demo)
    return p


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (UsageError), not usage + message."""

    def error(self, message):
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def _value_options(parser) -> set:
    """Option strings, over all sub-commands, that take one value."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    parsers = [parser] + [q for a in subs for q in a.choices.values()]
    return {o for q in parsers for a in q._actions if a.option_strings and a.nargs is None
            and not isinstance(a, (argparse._StoreTrueAction, argparse._HelpAction)) for o in a.option_strings}


def _join_values(argv, parser) -> list:
    """`--omega-ratio -1:1:0.1` as `--omega-ratio=-1:1:0.1`: argparse takes a value
    that starts with '-' (and is not a plain negative number) for an option."""
    options, out, i = _value_options(parser), [], 0
    while i < len(argv):
        if argv[i] in options and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and argv[i + 1] not in options and not argv[i + 1].startswith("--"):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv=None):
    from scene import SceneError

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(_join_values(argv, parser))
        args.argv = argv
        return args.fn(args) or 0
    except (SceneError, ValueError) as exc:  # UsageError, OutputError, ResumeError included
        print(f"slosh: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a write that failed (full disk, permissions) after the checks
        print(f"slosh: error: {f'{exc.filename}: {exc.strerror}' if exc.filename else exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("slosh: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

"""The `slosh` command line: parses, then calls library functions. Heavy
imports (numba, fmpy, matplotlib) are made lazily inside each command."""

import argparse
import json
import sys
import time
from pathlib import Path


def _scene(args):
    """The scene of the command line (name or file, --set and option overrides);
    prints the modal system's range warnings when the scene uses it."""
    from slosh.scene import load_scene

    overrides = list(getattr(args, "set", None) or [])
    if getattr(args, "solvers", None):
        overrides.append("run.solvers=" + json.dumps(args.solvers.split(",")))
    if getattr(args, "coupling", None):
        overrides.append("run.coupling=" + json.dumps(args.coupling))
    if getattr(args, "t_end", None) is not None:
        overrides.append(f"run.t_end={args.t_end!r}")
    scene = load_scene(args.scene, overrides)
    if "modal" in scene.run.solvers or getattr(args, "solver", None) == "modal":
        for w in scene.modal_warnings():
            print(f"slosh: warning: {w}", file=sys.stderr)
    return scene


def cmd_scenes(args):
    from slosh.scene import BUILTIN, read_raw

    for name in BUILTIN:
        raw, _ = read_raw(name)
        print(f"{name:10s} {raw.get('description', '')}")


def cmd_show(args):
    scene = _scene(args)
    d = scene.to_dict()
    d["omega_r"] = scene.omega_r
    print(json.dumps(d, indent=2))


def cmd_build(args):
    from fmus.build import build_fmus

    for name, path in build_fmus(args.out).items():
        print(f"{name}: {path}")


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


def cmd_run(args):
    from fmus.pipeline import run_scene

    scene = _scene(args)
    t0 = time.perf_counter()
    with StopRequest() as stop:
        res = run_scene(scene, args.out, resume=getattr(args, "resume", False), should_stop=stop.requested)
    r = res["result"]
    resumed = "" if r.resumed_at is None else f" (resumed at t = {r.resumed_at:.6g} s)"
    print(f"{scene.name}: {'completed' if r.completed else 'STOPPED'} at t = {r.time[-1]:.6g} s "
          f"in {time.perf_counter() - t0:.1f} s wall{resumed}")
    if not r.completed:
        print(f"  reason: {r.message}")
    for key, path in res["files"].items():
        for p in (path if isinstance(path, list) else [path]):
            print(f"  {key}: {p}")
    return 0 if r.completed else 130 if stop.requested() else 1


def cmd_rao(args):
    from fmus.rao import parse_range, sweep

    scene = _scene(args)
    ratios = parse_range(args.omega_ratio)
    t0 = time.perf_counter()
    rows = sweep(scene, ratios, args.direction, args.out, args.periods, args.window, args.solver, args.tol,
                 args.scheduler, args.workers)
    print(f"{len(rows)} points ({len(ratios)} frequencies, direction {args.direction}, {args.solver}, "
          f"at most {args.periods} periods each) in {time.perf_counter() - t0:.1f} s; "
          f"wrote {Path(args.out) / 'rao.csv'}")
    unsteady = [r for r in rows if not r["steady"]]
    if unsteady:
        print(f"  {len(unsteady)} point(s) reached --periods without a steady state (steady = 0 in rao.csv)")
    bad = [r for r in rows if not r["valid"]]
    if bad:
        print(f"  {len(bad)} point(s) left the solver's range (valid = 0 in rao.csv)")


def cmd_osp(args):
    """FMUs and OspSystemStructure.xml of a scene for an OSP host; --run runs it in libcosim."""
    import csv

    from fmus.build import build_fmus
    from fmus.master import SOLVER_FMUS
    from fmus.osp import system_structure
    from fmus.parameters import PROBE_OUTPUTS

    scene = _scene(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    build_fmus(out / "fmus", ["TankMotion"] + [SOLVER_FMUS[s][0] for s in scene.run.solvers])
    xml = out / "OspSystemStructure.xml"
    xml.write_text(system_structure(scene))
    print(f"wrote {xml} and {out / 'fmus'}")
    if args.run:
        from fmus.libcosim_host import run_osp

        steps = int(round(scene.run.t_end / scene.run.comm_step))
        t0 = time.perf_counter()
        res = run_osp(xml, steps, {s: list(PROBE_OUTPUTS) for s in scene.run.solvers})
        with open(out / "libcosim_signals.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(list(res))
            w.writerows(zip(*[[repr(float(x)) for x in v] for v in res.values()]))
        print(f"libcosim: {steps} steps in {time.perf_counter() - t0:.1f} s; wrote {out / 'libcosim_signals.csv'}")


def cmd_reproduce(args):
    """The paper's figures 3-13 and report.md (QUICK by default, FULL with --full)."""
    from slosh.reproduce import FULL, QUICK, reproduce

    t0 = time.perf_counter()
    res = reproduce(FULL if args.full else QUICK, args.out, args.scheduler)
    print(f"wrote {len(res['files'])} figures and {Path(args.out) / 'report.md'} in "
          f"{time.perf_counter() - t0:.0f} s")


def cmd_stability(args):
    """Run the stability matrix (QUICK, or LONG with --long); write stability.md and .json."""
    from slosh.stability import LONG, QUICK, as_json, markdown, run_case, violent

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = violent() if args.violent else (LONG + violent()) if args.long else QUICK
    outcomes = []
    for i, case in enumerate(cases):
        outcomes.append(run_case(case))
        o = outcomes[-1]
        print(f"[{i + 1}/{len(cases)}] {case.solver:5s} {case.name}: {o.verdict} "
              f"({o.periods:.3g} periods, {o.wall:.1f} s)", flush=True)
        (out / "stability.md").write_text(markdown(outcomes))  # as it goes
        (out / "stability.json").write_text(json.dumps(as_json(outcomes), indent=2))
    print(markdown(outcomes))
    return 0 if all(o.verdict != "FAIL" for o in outcomes) else 1


DEMO_OVERRIDES = ["run.t_end=20.0", "sph.resolution=8"]


def cmd_demo(args):
    """lr1 near resonance through all three FMUs: modal and SPH compared at the probes."""
    args.scene, args.set, args.solvers, args.t_end = "lr1", DEMO_OVERRIDES, "modal,sph", None
    code = cmd_run(args)
    print(f"demo plots are in {Path(args.out).resolve()}")
    return code


def build_parser():
    p = argparse.ArgumentParser(prog="slosh", description="Sloshing in ship tanks: scenes, FMUs, co-simulation")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("scenes", help="list the built-in scenes").set_defaults(fn=cmd_scenes)

    def scene_args(q):
        q.add_argument("scene", help="built-in scene name or path to a TOML file")
        q.add_argument("--set", action="append", metavar="KEY.PATH=VALUE", help="override a scene field")

    q = sub.add_parser("show", help="print the resolved scene")
    scene_args(q)
    q.set_defaults(fn=cmd_show)
    q = sub.add_parser("build-fmus", help="write the FMUs")
    q.add_argument("--out", default="fmus_out")
    q.set_defaults(fn=cmd_build)
    q = sub.add_parser("run", help="co-simulate a scene through the FMUs")
    scene_args(q)
    q.add_argument("--solvers", help="comma-separated, e.g. modal,sph")
    q.add_argument("--t-end", type=float)
    q.add_argument("--out", default="out/run")
    q.add_argument("--coupling", choices=("gauss-seidel", "jacobi"),
                   help="order of the motion -> solver exchange (default: the scene's run.coupling)")
    q.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from the checkpoint in --out")
    q.set_defaults(fn=cmd_run)
    q = sub.add_parser("osp", help="FMUs and OspSystemStructure.xml for libcosim / OSP hosts")
    scene_args(q)
    q.add_argument("--solvers", help="comma-separated, e.g. modal,sph")
    q.add_argument("--t-end", type=float)
    q.add_argument("--out", default="out/osp")
    q.add_argument("--run", action="store_true", help="also run it in libcosim (needs libcosimpy)")
    q.set_defaults(fn=cmd_osp)
    q = sub.add_parser("rao", help="frequency sweep (response amplitude operator)")
    scene_args(q)
    q.add_argument("--solver", default="modal", help="modal or sph")
    q.add_argument("--omega-ratio", required=True, metavar="START:STOP:STEP")
    q.add_argument("--direction", default="up", choices=("up", "down", "both", "none"))
    q.add_argument("--periods", type=int, default=100, help="most forcing periods per frequency")
    q.add_argument("--window", type=int, default=5,
                   help="periods that must be steady, and over which the extremes are taken")
    q.add_argument("--tol", type=float, default=5e-3,
                   help="steady: period-to-period change of max and min of eta(L) below tol x wave height")
    q.add_argument("--scheduler", default="local",
                   help="'local' (a Dask LocalCluster), 'serial' (this process) or a Dask scheduler address")
    q.add_argument("--workers", type=int, help="Dask workers of the local cluster (default: chains, cores)")
    q.add_argument("--out", default="out/rao")
    q.set_defaults(fn=cmd_rao)
    q = sub.add_parser("reproduce", help="the paper's figures 3-13 and a report (--quick or --full)")
    mode = q.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="coarse settings, minutes (the default)")
    mode.add_argument("--full", action="store_true", help="production settings (hours to days, see README)")
    q.add_argument("--out", default="out/reproduce")
    q.add_argument("--scheduler", default="local", help="Dask: 'local', 'serial' or a scheduler address")
    q.set_defaults(fn=cmd_reproduce)
    q = sub.add_parser("stability", help="stability matrix: scenes at the extremes, outcome table")
    q.add_argument("--long", action="store_true",
                   help="the long runs (modal 2000, SPH 200 periods) and the violent set")
    q.add_argument("--violent", action="store_true",
                   help="the violent set: INSEAN breaking, A/h = 3, roll 30 deg, heave at 0.9 g, dam break")
    q.add_argument("--out", default="out/stability")
    q.set_defaults(fn=cmd_stability)
    q = sub.add_parser("demo", help="the main job: lr1 near resonance, modal and SPH (h/dx = 8), 20 s")
    q.add_argument("--out", default="out/demo")
    q.set_defaults(fn=cmd_demo)
    return p


def main(argv=None):
    from slosh.scene import SceneError

    args = build_parser().parse_args(argv)
    try:
        return args.fn(args) or 0
    except (SceneError, ValueError) as exc:
        print(f"slosh: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("slosh: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

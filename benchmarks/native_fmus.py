"""Start and speed of the native FMUs against the pythonfmu ones (issue 44):
for TankMotion alone, TankMotion -> ModalSloshing at 32 and 64 modes (lr1),
and ShipRoll alone (antiroll, harmonic sea), of each kind, each case in a
fresh process:
  - in fmpy (cosim.slave): the start, from instantiation to the end of the
    first 0.01 s communication step (the pythonfmu FMUs' code cache filled by
    a run before), and the real-time factor over --span simulated seconds
    (simulated seconds per wall second, the exchange of every step included);
  - in libcosim (libcosimpy, the OSP structure of `slosh osp`): the start,
    from reading the structure to the end of the first step, and the
    real-time factor of ex.step over the same span.

    python benchmarks/native_fmus.py [--span 20]  -> benchmarks/results/native_fmus.json

Figures only; run with quiet cores."""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import write_results

ROOT = Path(__file__).resolve().parent.parent
CASES = {  # name -> (scene, overrides, the FMUs of the chain)
    "TankMotion": ("lr1", ["run.solvers=['modal']"], ("TankMotion",)),  # the motion alone (fmpy only)
    "ModalSloshing 32 modes": ("lr1", ["run.solvers=['modal']", "modal.modes=32"], ("TankMotion", "ModalSloshing")),
    "ModalSloshing 64 modes": ("lr1", ["run.solvers=['modal']", "modal.modes=64"], ("TankMotion", "ModalSloshing")),
    "ShipRoll": ("antiroll", ["run.solvers=[]"], ("ShipRoll",)),
}


def fmpy_case(folder: str, case: str, span: float) -> dict:
    """In this process: the case's chain stepped by cosim.slave as the master does (Gauss-Seidel)."""
    from cosim.master import connections, instances
    from cosim.slave import open_slave
    from scene import load_scene

    name, sets, chain = CASES[case]
    scene = load_scene(name, sets + [f"run.t_end={span!r}"])
    step = scene.run.comm_step
    t0 = time.perf_counter()
    slaves = [(n, open_slave(Path(folder) / f"{fmu}.fmu", n), values) for n, fmu, values in instances(scene)
              if fmu in chain]
    for _, s, values in slaves:
        s.initialize(0.0, span, values)
    links = connections(scene)
    by = {n: s for n, s, _ in slaves}
    steps = int(round(span / step))
    for k in range(steps):
        for n, s, _ in slaves:
            inputs = {inp: by[src].get([var])[0] for src, var, dst, inp in links if dst == n}
            if inputs:
                s.set(inputs)
            s.step(k * step, step)
        if k == 0:
            start, t1 = time.perf_counter() - t0, time.perf_counter()
    wall = time.perf_counter() - t1
    for _, s, _ in slaves:
        s.close()
    return {"start_s": start, "wall_s": wall, "real_time_factor": (span - step) / wall}


def libcosim_case(folder: str, case: str, span: float) -> dict:
    """In this process: the case's OSP structure stepped by libcosim."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    from cosim.osp import system_structure
    from scene import load_scene

    name, sets, _ = CASES[case]
    scene = load_scene(name, sets)
    xml = Path(folder) / f"osp-{case.replace(' ', '_')}.xml"
    xml.write_text(system_structure(scene, fmu_dir="."))
    log_output_level(CosimLogLevel.ERROR)
    steps = int(round(span / scene.run.comm_step))
    t0 = time.perf_counter()
    ex = CosimExecution.from_osp_config_file(str(xml))
    assert ex.step(1)
    start, t1 = time.perf_counter() - t0, time.perf_counter()
    assert ex.step(steps - 1)
    wall = time.perf_counter() - t1
    return {"start_s": start, "wall_s": wall, "real_time_factor": (span - scene.run.comm_step) / wall}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--span", type=float, default=20.0, help="simulated seconds timed")
    ap.add_argument("--child", nargs=4, metavar=("HOST", "FOLDER", "CASE", "SPAN"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        host, folder, case, span = args.child
        print(json.dumps((fmpy_case if host == "fmpy" else libcosim_case)(folder, case, float(span))))
        return
    from fmus.build import build_fmus

    out = {"what": "start [s] (instantiation, or reading the OSP structure, to the end of the first 0.01 s step) "
                   "and real-time factor (simulated s per wall s) of each FMU kind, a fresh process a case",
           "span_s": args.span, "cases": {}}
    with tempfile.TemporaryDirectory(prefix="slosh_native_bench_") as tmp:
        for kind in ("python", "native"):
            folder = Path(tmp) / kind
            build_fmus(folder, ("TankMotion", "ModalSloshing", "ShipRoll"), kind=kind)
            for case in CASES:
                for host in ("fmpy", "libcosim") if case != "TankMotion" else ("fmpy",):
                    runs = []
                    for _ in range(2 if kind == "python" else 1):  # the first pythonfmu run fills the code cache
                        r = subprocess.run([sys.executable, __file__, "--child", host, str(folder), case,
                                            repr(args.span)], capture_output=True, text=True, cwd=ROOT)
                        if r.returncode != 0:
                            sys.exit(r.stderr[-2000:])
                        runs.append(json.loads(r.stdout.splitlines()[-1]))
                    res = {k: round(v, 4) for k, v in runs[-1].items()}
                    out["cases"].setdefault(case, {}).setdefault(host, {})[kind] = res
                    print(f"{case:24s} {host:8s} {kind:6s} start {res['start_s']:.3f} s  "
                          f"real-time factor {res['real_time_factor']:.1f}", flush=True)
    for case, hosts in out["cases"].items():
        for host, kinds in hosts.items():
            kinds["start_ratio_python_over_native"] = round(kinds["python"]["start_s"] / kinds["native"]["start_s"], 1)
            kinds["speed_ratio_native_over_python"] = round(
                kinds["native"]["real_time_factor"] / kinds["python"]["real_time_factor"], 1)
    write_results("native_fmus", out)


if __name__ == "__main__":
    main()

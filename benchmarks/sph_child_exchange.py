"""The cost of running the SPH beside its host (issue 45): the native
SPHSloshing FMU, whose SPH runs in a child Python, against the pythonfmu
SPHSloshing in the host's own process, on lr1 at h/dx = 5 and 10.

Both instances run in this process (fmpy, cosim.slave), fed the same
kinematics by one native TankMotion, and step in turn, so that the machine
is the same for both at every step. Per case:
  - in_process_s, child_s: the wall time of their steps (the sets of the
    inputs and the gets of every output included);
  - the child's own account, logged by the FMU when it is freed: the SPH's
    work in the child and the exchange (the round trip less that work);
  - exchange_percent: the exchange over the work, and
    wall_difference_percent: (child_s - in_process_s) / in_process_s.
The signals of the two are checked equal (bit for bit) on the way.

    python benchmarks/sph_child_exchange.py [--span 0.5]  -> benchmarks/results/sph_child_exchange.json

Figures only; run with quiet cores."""

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

from common import write_results

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def case(native: dict, python: dict, resolution: int, span: float) -> dict:
    from cosim.master import connections, instances
    from cosim.slave import open_slave
    from scene import load_scene

    scene = load_scene("lr1", ["run.solvers=['sph']", f"sph.resolution={resolution}", f"run.t_end={span!r}",
                               "run.coupling='jacobi'"])
    step = scene.run.comm_step
    (motion_values, sph_values) = [v for _, _, v in instances(scene)]
    motion = open_slave(native["TankMotion"], "motion")
    motion.initialize(0.0, span, motion_values)
    kinds = {"in_process": open_slave(python["SPHSloshing"], "inside"),
             "child": open_slave(native["SPHSloshing"], "beside")}
    for s in kinds.values():
        s.initialize(0.0, span, sph_values)
    inputs = [(out, inp) for src, out, dst, inp in connections(scene) if src == "motion"]
    outputs = kinds["child"].outputs  # every output, `valid` included
    wall = {k: 0.0 for k in kinds}
    equal = True
    steps = int(round(span / step))
    for k in range(steps):
        values = {inp: motion.get([out])[0] for out, inp in inputs}
        got = {}
        for name, s in kinds.items():
            t0 = time.perf_counter()
            s.set(values)
            s.step(k * step, step)
            got[name] = s.get(outputs)
            wall[name] += time.perf_counter() - t0
        equal = equal and got["in_process"] == got["child"]
        motion.step(k * step, step)
    for s in kinds.values():
        s.close()
    motion.close()
    line = next(m for _, m in kinds["child"].messages if "the exchange" in m)
    work, exchange = (float(x) for x in re.search(r"child process ([\d.e+-]+) s, the exchange ([\d.e+-]+) s",
                                                  line).groups())
    return {"resolution": resolution, "steps": steps, "comm_step_s": step, "in_process_s": wall["in_process"],
            "child_s": wall["child"], "child_work_s": work, "child_exchange_s": exchange,
            "exchange_per_step_ms": 1e3 * exchange / steps, "exchange_percent": 100.0 * exchange / work,
            "wall_difference_percent": 100.0 * (wall["child"] - wall["in_process"]) / wall["in_process"],
            "signals_equal": equal, "child_log": line}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--span", type=float, default=0.5, help="simulated seconds per case [s]")
    args = ap.parse_args()
    from fmus.build import build_fmus

    with tempfile.TemporaryDirectory() as tmp:
        native = build_fmus(Path(tmp) / "native", ("TankMotion", "SPHSloshing"), kind="native")
        python = build_fmus(Path(tmp) / "python", ("SPHSloshing",))
        case(native, python, 4, 0.05)  # numba's cache filled, both kinds started once
        out = {"machine": _machine(), "span_s": args.span,
               "cases": [case(native, python, r, args.span) for r in (5, 10)]}
    for c in out["cases"]:
        print(f"h/dx {c['resolution']}: in process {c['in_process_s']:.2f} s, child {c['child_s']:.2f} s "
              f"({c['wall_difference_percent']:+.2f}%); exchange {c['exchange_per_step_ms']:.3f} ms a step = "
              f"{c['exchange_percent']:.3f}% of the work; equal: {c['signals_equal']}")
    write_results("sph_child_exchange", out)


def _machine() -> str:
    import os
    import platform

    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    return f"{model}, {os.cpu_count()} cores, {platform.python_version()}"


if __name__ == "__main__":
    main()

"""SPH scaling (issue 5, item 3): wall time per RK4 step of still water in the
lr1 tank against the particle count (h/dx = 5, 10, 20, 40: fluid particles
x64), the log-log slope, the speedup from 1 to 2 numba threads at each
count, and the memory per particle (bytes of the solver's arrays over the
particle count, fluid and ghosts). Writes benchmarks/results/sph_scaling.json.
Figures only.
    python benchmarks/sph_scaling.py [--quick]"""

import sys
import time

import numba
import numpy as np

from common import write_results
from sph_core import SPHConfig, SPHSolver


def array_bytes(obj, seen=None) -> int:
    """Bytes of the numpy arrays reachable from obj's attributes and its sph_core
    helpers' (a view counts as the array it views, once)."""
    seen = set() if seen is None else seen
    total = 0
    for v in vars(obj).values():
        if isinstance(v, np.ndarray):
            while isinstance(v.base, np.ndarray):
                v = v.base
            if id(v) not in seen:
                seen.add(id(v))
                total += v.nbytes
        elif hasattr(v, "__dict__") and not isinstance(v, type) and type(v).__module__.startswith("sph_core"):
            total += array_bytes(v, seen)
    return total


def step_time(resolution, threads, steps):
    numba.set_num_threads(threads)
    s = SPHSolver(SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=resolution))
    kin = np.zeros(9)
    s.advance(0.0, s.dt, kin)  # warm up
    best = np.inf
    for _ in range(3):
        t0, first = time.perf_counter(), s.steps
        for k in range(steps):
            s.advance(k * s.dt, s.dt, kin)
        best = min(best, (time.perf_counter() - t0) / (s.steps - first))  # s.dt may take two steps
    return best, s


def main(quick=False):
    resolutions = (5, 10) if quick else (5, 10, 20, 40)
    out = {"case": "still water, lr1 tank, one RK4 step (4 right-hand sides), fastest of 3 repeats", "runs": []}
    for r in resolutions:
        steps = 5 if quick else max(5, int(2000 / r))
        t2, s = step_time(r, 2, steps)
        t1, _ = step_time(r, 1, steps)
        row = {"resolution": r, "fluid": s.nf, "ghosts": s.ng, "seconds_per_step_2_threads": t2,
               "seconds_per_step_1_thread": t1, "speedup_1_to_2_threads": t1 / t2,
               "bytes_per_particle": array_bytes(s) / (s.nf + s.ng)}
        out["runs"].append(row)
        print(row, flush=True)
    n = np.array([r["fluid"] + r["ghosts"] for r in out["runs"]], float)
    for key in ("seconds_per_step_2_threads", "seconds_per_step_1_thread"):
        out[f"loglog_slope_{key}"] = float(np.polyfit(np.log(n), np.log([r[key] for r in out["runs"]]), 1)[0])
    print({k: v for k, v in out.items() if k.startswith("loglog")})
    write_results("sph_scaling", out, quick)


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)

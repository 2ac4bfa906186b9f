"""Modal solver cost: RK4 step time against N, and the 26-frequency lr1 sweep.

Writes benchmarks/results/modal_throughput.json. Not a test: figures only."""

import tempfile
import time
from pathlib import Path

import numpy as np

from common import write_results
from studies.rao import parse_range, sweep
from modal_core import ModalConfig, ModalSolver
from scene import load_scene


def step_cost(n_modes, repeats=2000):
    s = ModalSolver(ModalConfig(length=1.175, breadth=0.12, depth=0.06, modes=n_modes, dt=0.01))
    kin = np.zeros(9)
    kin[2] = 0.1
    s.advance(0.0, 0.01, kin)  # compile / warm up
    t0 = time.perf_counter()
    for i in range(repeats):
        s.advance(i * 0.01, 0.01, kin)
    return (time.perf_counter() - t0) / repeats


def main():
    out = {"rk4_step_seconds": {}}
    for n in (4, 8, 16, 32, 64, 128):
        out["rk4_step_seconds"][n] = step_cost(n)
        print(f"N = {n:4d}: {out['rk4_step_seconds'][n] * 1e6:8.1f} us per RK4 step (Python call included)")
    scene = load_scene("lr1", ["output.plots=false"])
    with tempfile.TemporaryDirectory() as tmp:  # fresh folders: a sweep skips the points it finds done
        sweep(scene, parse_range("0.8:0.8:0.1"), "up", Path(tmp) / "warm", 2, 1, scheduler="serial")
        for scheduler in ("serial", "local"):
            t0 = time.perf_counter()
            rows = sweep(scene, parse_range("0.8:1.3:0.02"), "both", Path(tmp) / scheduler, 100, 5,
                         scheduler=scheduler)
            key = f"rao_lr1_26_frequencies_both_branches_{scheduler}_seconds"
            out[key] = time.perf_counter() - t0
            out[f"rao_lr1_{scheduler}_periods_run"] = sum(r["periods"] for r in rows)
            print(f"rao lr1, 26 frequencies x 2 branches (<= 100 periods, steady over 5), {scheduler}: "
                  f"{out[key]:.2f} s, {out[f'rao_lr1_{scheduler}_periods_run']} periods")
    write_results("modal_throughput", out)


if __name__ == "__main__":
    main()

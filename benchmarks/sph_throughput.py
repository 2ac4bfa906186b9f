"""SPH throughput: particle-steps and neighbour pairs per second of whole time
steps, on 1 and 2 threads, at three particle counts, at eps/dx = 2 and 1.5;
plus the wall time of one lr1 period at h/dx = 10 and 20.

Writes benchmarks/results/sph_throughput.json. Not a test: figures only.
    python benchmarks/sph_throughput.py [--quick]"""

import sys
import time

import numba
import numpy as np

from common import write_results
from scene import load_scene
from scene.solvers import sph_config
from sph_core import SPHConfig, SPHSolver


def throughput(resolution, eps_over_dx, threads, steps=60):
    numba.set_num_threads(threads)
    cfg = SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=resolution,
                    eps_over_dx=eps_over_dx)
    s = SPHSolver(cfg)
    kin = np.zeros(9)
    s.advance(0.0, s.dt, kin)  # compile / warm up
    s.pairs = 0
    t0, first = time.perf_counter(), s.steps
    for k in range(steps):
        s.advance(k * s.dt, s.dt, kin)
    wall = time.perf_counter() - t0
    steps = s.steps - first  # an interval of s.dt takes two steps once the liquid moves
    return {"resolution": resolution, "eps_over_dx": eps_over_dx, "threads": threads,
            "fluid_particles": s.nf, "ghost_particles": s.ng, "steps": steps,
            "wall_s": wall, "particle_steps_per_s": s.nf * steps / wall,
            "neighbour_pairs_per_s": s.pairs / wall, "pairs_per_step": s.pairs / steps}


def lr1_period(resolution):
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    scene = load_scene("lr1", [f"sph.resolution={resolution}", "motion.sway.omega_ratio=1.0"])
    from motion import Motion
    m = Motion(scene.motion_config())
    s = SPHSolver(sph_config(scene), [0.95 * scene.tank.length, 0.99 * scene.tank.length, scene.tank.length])
    period = 2 * np.pi / scene.motion.sway.omega
    dt = 0.01
    s.advance(0.0, dt, m(0.0))
    t0 = time.perf_counter()
    n = int(round(period / dt))
    for k in range(1, n + 1):
        s.advance(k * dt, dt, m(k * dt))
        s.elevations()
    return {"resolution": resolution, "period_s": period, "wall_s": time.perf_counter() - t0,
            "fluid_particles": s.nf}


def main():
    quick = "--quick" in sys.argv
    out = {"machine_threads": numba.config.NUMBA_NUM_THREADS, "throughput": [], "lr1_period": []}
    for res in ((5, 10) if quick else (10, 20, 40)):
        for eod in (2.0, 1.5):
            for th in sorted({1, numba.config.NUMBA_NUM_THREADS}):
                r = throughput(res, eod, th, 10 if quick else 60)
                out["throughput"].append(r)
                print(f"h/dx={res:3d} eps/dx={eod} threads={th}: {r['fluid_particles']:6d} particles, "
                      f"{r['particle_steps_per_s']:.3g} particle-steps/s, {r['neighbour_pairs_per_s']:.3g} pairs/s")
    for res in ((5,) if quick else (10, 20)):
        r = lr1_period(res)
        out["lr1_period"].append(r)
        print(f"one lr1 period ({r['period_s']:.2f} s) at h/dx={res}: {r['wall_s']:.1f} s wall")
    write_results("sph_throughput", out, quick)


if __name__ == "__main__":
    main()

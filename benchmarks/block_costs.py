"""Where a stage of the SPH step goes, kernel by kernel, and how many
candidates the cell blocks (sph_core.blocks) evaluate per particle.

On the sloshing state of sph_speedup.py (the lr1 layer under the standing
wave of mode 1 at 0.3 h, after 5 steps; fixed ghost walls), at h/dx = 10, 20
and 45 on 1 and 2 threads: the fastest of `--repeats` calls of each pair
kernel on one stage (renormalization, continuity + momentum, the ghosts'
fit) and of the stage's set-up (bin, gather, pair up). Candidates per fluid
particle: inside the support 2 eps, in the chord-cut runs, in the runs
widened to LANES slots, and in the pair runs (the union of a pair's runs,
what the kernels evaluate); their ratio is the price of contiguous,
branch-free blocks against a list of the pairs inside the support.

    python benchmarks/block_costs.py [--resolutions 10,20,45] [--repeats 30]
Writes benchmarks/results/block_costs.json. Figures only."""

import argparse
import time

import numba as nb
import numpy as np

from common import standing_wave_solver, write_results
from sph_core.blocks import LANES, X, Y, pair_run, row_run, rows_within
from sph_core.boundary import update_ghosts
from sph_core.forces import fluid_rhs
from sph_core.renormalization import renormalize


@nb.njit(cache=True)
def candidates(C, A, B, start, x0, y0, hx, hy, ncx, ncy, eps):
    """Sums over the fluid particles of the pairs (A, B): (inside the
    support, chord-cut, widened, pair-run) candidates; a self-paired
    particle counts its runs once."""
    inside = chord = widened = union = 0
    for k in range(A.size):
        a, b = A[k], B[k]
        for m in range(1 if a == b else 2):
            p = a if m == 0 else b
            xi, yi = C[X, p], C[Y, p]
            top, bottom = rows_within(yi, eps, y0, hy, ncy)
            for row in range(top, bottom + 1):
                band = y0 + row * hy
                dy = max(0.0, max(band - yi, yi - band - hy))
                half = np.sqrt(max(0.0, 4.0 * eps * eps - dy * dy))
                ax = min(max(int((xi - half - x0) / hx), 0), ncx - 1)
                bx = min(max(int((xi + half - x0) / hx), 0), ncx - 1)
                chord += start[bx + 1 + ncx * row] - start[ax + ncx * row]
                lo, hi = row_run(row, xi, yi, eps, start, x0, y0, hx, hy, ncx)
                widened += hi - lo
                for s in range(lo, hi):
                    inside += (C[X, s] - xi) ** 2 + (C[Y, s] - yi) ** 2 < 4.0 * eps * eps
        xa, ya, xb, yb = C[X, a], C[Y, a], C[X, b], C[Y, b]
        top = rows_within(min(ya, yb), eps, y0, hy, ncy)[0]
        bottom = rows_within(max(ya, yb), eps, y0, hy, ncy)[1]
        for row in range(top, bottom + 1):
            lo, hi = pair_run(row, xa, ya, xb, yb, eps, start, x0, y0, hx, hy, ncx)
            union += (1 if a == b else 2) * (hi - lo)
    return inside, chord, widened, union


def fastest(f, repeats):
    """[ms] the fastest of `repeats` calls of f (after one untimed)."""
    f()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return 1e3 * best


def case(resolution, threads, repeats):
    nb.set_num_threads(threads)
    s = standing_wave_solver(resolution)
    for i in range(5):
        s.advance(i * s.dt, s.dt, np.zeros(9))
    s._prepare(s.S)
    s._body_force(s.S)
    b, c = s.blocks, s.cfg
    D = s.D.copy()
    ms = {
        "set_up": fastest(lambda: b.load(s.F, s.nf, s.ng), repeats),
        "ghosts_fit": fastest(lambda: update_ghosts(
            b.C, b.fluid_before, *b.geometry, s.w0, s.nf, s.mx, s.my, s.flip_x, s.flip_y, s.kappa_mirror, s.F,
            s.FXW, s.FYW, c.density, s.c0), repeats),
        "renormalization": fastest(lambda: renormalize(*b.args, s.g0, s.F, s.LAM, s.L11, s.L12, s.L21, s.L22,
                                                       not s.mirror),
                                   repeats),
        "equations": fastest(lambda: fluid_rhs(*b.args, s.g0, s.FX, s.FY, c.delta, s.c0, c.alpha, c.density,
                                               D[4], D[2], D[3], c.shifting, s.LAM, not s.mirror), repeats)}
    counts = candidates(b.C, b.A[:b.pairs], b.B[:b.pairs], *b.geometry)
    per = dict(zip(("inside", "chord_cut", "widened", "pair_runs"), (n / s.nf for n in counts)))
    terms = per["pair_runs"] * s.nf
    return {"resolution": resolution, "threads": threads, "fluid": s.nf, "walls": s.ng, "lanes": LANES,
            "ms_per_stage": ms, "candidates_per_particle": per,
            "ns_per_candidate": {k: 1e6 * ms[k] / terms for k in ("renormalization", "equations")}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", default="10,20,45")
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args(argv)
    out = {"workload": "lr1 standing wave a = 0.3 h, fixed ghosts", "runs": []}
    for res in (int(r) for r in args.resolutions.split(",")):
        for threads in (1, 2):
            r = case(res, threads, args.repeats)
            out["runs"].append(r)
            ms, per = r["ms_per_stage"], r["candidates_per_particle"]
            print(f"h/dx={res} ({r['fluid']} fluid, {r['walls']} ghosts) threads={threads}: "
                  + ", ".join(f"{k} {v:.3f} ms" for k, v in ms.items())
                  + "; candidates/particle " + ", ".join(f"{k} {v:.1f}" for k, v in per.items()), flush=True)
    write_results("block_costs", out)


if __name__ == "__main__":
    main()

"""Two particle-layout experiments for issue 13, item 1 (measured, not kept;
see docs/benchmarks.md "The SPH step against issue 13's targets").

listfree: the three pair passes of a right-hand side (list fill,
renormalization, continuity + momentum) as sph_core does them, against a
list-free variant: the fluid and ghost arrays permuted into cell order, so
that the candidates of a particle are five contiguous index ranges a grid,
the kernel gradient recomputed in each pass (double), the loops branch-free
(Wendland's (1 - q/2)^3 clipped at 0 is zero outside the support) and
fastmath reassociation so that LLVM may vectorize the sums. Same lr1
standing-wave state as sph_speedup.py; prints the largest difference of
each output against sph_core (relative to the field's largest value) and
the time per call, alternating, fastest of 2 s of repeats.

order: the time of an RK4 step on the final state of the 0.84 point of
docs/data/lr1-sph-rao-h10 (100 periods of sloshing) in its own particle
order, re-sorted by cell, and in a random order, and on the lattice at
h/dx = 10 and 45 against a random order of it.

    python benchmarks/sph_layout.py listfree RES THREADS
    python benchmarks/sph_layout.py order THREADS"""

import math
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fmus.archive import unpack  # noqa: E402
from motion.body_force import body_force  # noqa: E402
from sph_core import SPHConfig, SPHSolver  # noqa: E402
from sph_core.forces import fluid_rhs  # noqa: E402
from sph_core.neighbours import _cell_range  # noqa: E402
from sph_core.renormalization import SINGULAR, renormalize  # noqa: E402

FM = {"reassoc", "contract", "nsz", "arcp"}
@nb.njit(cache=True, parallel=True, fastmath=FM)
def renorm_direct(nf, x0, y0, size, ncx, ncy, cs_f, cs_g, X, Y, R, VOL, eps, GX, GY, LAM):
    c = -35.0 / (4.0 * math.pi * eps**4)
    inv_eps = 1.0 / eps
    for i in nb.prange(nf):
        ax, bx, ay, by = _cell_range(X[i], Y[i], x0, y0, size, ncx, ncy)
        xi, yi, ri = X[i], Y[i], R[i]
        m11 = 0.0; m12 = 0.0; m21 = 0.0; m22 = 0.0; sx = 0.0; sy = 0.0
        for g in range(2):
            cs = cs_f if g == 0 else cs_g
            off = 0 if g == 0 else nf
            for cy in range(ay, by + 1):
                lo = off + cs[ax + ncx * cy]
                hi = off + cs[bx + 1 + ncx * cy]
                for j in range(lo, hi):
                    rx = X[j] - xi
                    ry = Y[j] - yi
                    q = np.sqrt(rx * rx + ry * ry) * inv_eps
                    a = max(0.0, 1.0 - 0.5 * q)
                    d = c * a * a * a * VOL[j]
                    vx = -d * rx  # grad_i W = d (r_i - r_j)
                    vy = -d * ry
                    m11 += vx * rx; m12 += vx * ry; m21 += vy * rx; m22 += vy * ry
                    dr = R[j] - ri
                    sx += dr * vx; sy += dr * vy
        det = m11 * m22 - m12 * m21
        if abs(det) > SINGULAR:
            a11, a12, a21, a22 = m22 / det, -m12 / det, -m21 / det, m11 / det
        else:
            a11, a12, a21, a22 = 1.0, 0.0, 0.0, 1.0
        GX[i] = a11 * sx + a12 * sy
        GY[i] = a21 * sx + a22 * sy
        s12 = 0.5 * (m12 + m21)
        LAM[i] = 0.5 * (m11 + m22) - np.sqrt(0.25 * (m11 - m22) ** 2 + s12 * s12)

@nb.njit(cache=True, parallel=True, fastmath=FM)
def rhs_direct(nf, x0, y0, size, ncx, ncy, cs_f, cs_g, X, Y, U, V, R, P, VOL, GX, GY, FX, FY,
               delta, eps, c0, alpha, rho0, drho, du, dv, PW):
    c = -35.0 / (4.0 * math.pi * eps**4)
    inv_eps = 1.0 / eps
    kd = delta * eps * c0
    kv = alpha * eps * c0 * rho0
    inv_c = 1.0 / (0.01 * c0)
    for i in nb.prange(nf):
        ax, bx, ay, by = _cell_range(X[i], Y[i], x0, y0, size, ncx, ncy)
        xi, yi, ui, vi, ri, pi_, gxi, gyi = X[i], Y[i], U[i], V[i], R[i], P[i], GX[i], GY[i]
        div = 0.0; dif = 0.0; px = 0.0; py = 0.0; qx = 0.0; qy = 0.0
        for cy in range(ay, by + 1):
            lo = cs_f[ax + ncx * cy]
            hi = cs_f[bx + 1 + ncx * cy]
            for j in range(lo, hi):
                rx = X[j] - xi
                ry = Y[j] - yi
                r2 = rx * rx + ry * ry + 1e-300
                inv_r2 = 1.0 / r2
                q = np.sqrt(r2) * inv_eps
                a = max(0.0, 1.0 - 0.5 * q)
                d = c * a * a * a * VOL[j]
                wx = -d * rx
                wy = -d * ry
                ux = U[j] - ui
                uy = V[j] - vi
                div += ux * wx + uy * wy
                cc = 2.0 * (R[j] - ri) * inv_r2
                dif += (cc * rx - (gxi + GX[j])) * wx + (cc * ry - (gyi + GY[j])) * wy
                pij = pi_ + P[j]
                vis = (ux * rx + uy * ry) * inv_r2
                px += pij * wx; py += pij * wy
                qx += vis * wx; qy += vis * wy
        for cy in range(ay, by + 1):
            lo = nf + cs_g[ax + ncx * cy]
            hi = nf + cs_g[bx + 1 + ncx * cy]
            for j in range(lo, hi):
                rx = X[j] - xi
                ry = Y[j] - yi
                r2 = rx * rx + ry * ry + 1e-300
                inv_r2 = 1.0 / r2
                rr = np.sqrt(r2)
                q = rr * inv_eps
                a = max(0.0, 1.0 - 0.5 * q)
                d = c * a * a * a * VOL[j]
                wx = -d * rx
                wy = -d * ry
                ux = U[j] - ui
                uy = V[j] - vi
                div += ux * wx + uy * wy
                cc = 2.0 * (R[j] - ri) * inv_r2
                dif += (cc * rx - (gxi + GX[j])) * wx + (cc * ry - (gyi + GY[j])) * wy
                pw = PW[j]
                approach = -(ux * rx + uy * ry) / rr * inv_c
                pw += (1.0 - pw) * min(1.0, max(0.0, approach))
                pij = (pi_ + P[j]) * pw
                vis = (ux * rx + uy * ry) * inv_r2
                px += pij * wx; py += pij * wy
                qx += vis * wx; qy += vis * wy
        drho[i] = -ri * div + kd * dif
        du[i] = (-px + kv * qx) / ri + FX[i]
        dv[i] = (-py + kv * qy) / ri + FY[i]


def wave_solver(res):
    """lr1 with the mode-1 standing wave at 0.3 h, 5 steps on (sph_speedup.py's workload)."""
    cfg = SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=res)
    s = SPHSolver(cfg)
    h, a = cfg.depth, 0.3 * cfg.depth
    k = math.pi / cfg.length
    w = math.sqrt(cfg.g * k * math.tanh(k * h))
    x, y = s.S[0], s.S[1]
    s.S[2] = a * w * np.cosh(k * y) / np.sinh(k * h) * np.sin(k * x)
    s.S[3] = -a * w * np.sinh(k * y) / np.sinh(k * h) * np.cos(k * x)
    for i in range(5):
        s.advance(i * s.dt, s.dt, np.zeros(9))
    return s


def listfree(res):
    s = wave_solver(res)
    nf, c = s.nf, s.cfg
    s._prepare(s.S)
    body_force(s.kin, s.S[0], s.S[1], s.S[2], s.S[3], c.axis[0], c.axis[1], c.g, c.with_roll, s.FX, s.FY)
    d = np.zeros((5, nf))
    f = s.nl_fluid
    args = (nf, f.start, f.end, f.nbr, f.gx, f.gy, s.X, s.Y, s.U, s.V, s.R, s.P, s.VOL, s.GX, s.GY, s.FX, s.FY,
            c.delta, c.eps, s.c0, c.alpha, c.density, d[4], d[2], d[3], s.PW, False, s.LAM)
    fluid_rhs(*args)
    ref = {"GX": s.GX[:nf].copy(), "LAM": s.LAM.copy(), "drho": d[4].copy(), "du": d[2].copy(), "dv": d[3].copy()}
    g, wg = s.grid, s.wall_grid
    perm = np.concatenate([g.order, wg.order])
    A = {n: getattr(s, n)[perm].copy() for n in ("X", "Y", "U", "V", "R", "P", "VOL", "PW", "GX", "GY")}
    lam, fx, fy = np.zeros(nf), s.FX[g.order].copy(), s.FY[g.order].copy()
    out = np.zeros((3, nf))

    def passes_listfree():
        renorm_direct(nf, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, wg.cell_start, A["X"], A["Y"], A["R"],
                      A["VOL"], c.eps, A["GX"], A["GY"], lam)
        rhs_direct(nf, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, wg.cell_start, A["X"], A["Y"], A["U"], A["V"],
                   A["R"], A["P"], A["VOL"], A["GX"], A["GY"], fx, fy, c.delta, c.eps, s.c0, c.alpha, c.density,
                   out[0], out[1], out[2], A["PW"])

    def passes_sph_core():
        f = s.nl_fluid.build(s.X[:nf], s.Y[:nf], s.X, s.Y, s.grid, s.wall_grid)
        renormalize(nf, f.start, f.end, f.nbr, f.gx, f.gy, s.X, s.Y, s.R, s.VOL, s.GX, s.GY, s.LAM, s.L11, s.L12,
                    s.L21, s.L22)
        fluid_rhs(*args)

    passes_listfree()
    new = {"GX": A["GX"][:nf], "LAM": lam, "drho": out[0], "du": out[1], "dv": out[2]}
    for name, b in ref.items():
        print(f"{name}: largest difference {np.abs(new[name] - b[g.order]).max() / np.abs(b).max():.2g} of its largest value")
    best = {}
    for fn in (passes_sph_core, passes_listfree) * 2:
        t0, n = time.perf_counter(), 0
        while time.perf_counter() - t0 < 2.0:
            fn()
            n += 1
        best[fn.__name__] = min(best.get(fn.__name__, 1e9), (time.perf_counter() - t0) / n)
    print(f"h/dx = {res}, {nf} fluid particles, {nb.get_num_threads()} thread(s): sph_core "
          f"{best['passes_sph_core'] * 1e3:.2f} ms, list-free {best['passes_listfree'] * 1e3:.2f} ms "
          f"(x{best['passes_sph_core'] / best['passes_listfree']:.2f})")


def step_ms(s, n):
    kin = np.zeros(9)
    for _ in range(3):
        s.advance(0.0, s.dt, kin)
    t0, n0 = time.perf_counter(), s.steps
    while s.steps - n0 < n:
        s.advance(0.0, s.dt, kin)
    return (time.perf_counter() - t0) / (s.steps - n0) * 1e3


def spread(s):
    """Mean |j - i| over the fluid neighbours j of every 7th fluid particle i."""
    f = s.nl_fluid
    d = []
    for i in range(0, s.nf, 7):
        j = f.nbr[f.start[i]:f.end[i]]
        d.append(np.abs(j[j < s.nf] - i).mean())
    return float(np.mean(d))


def reordered(cfg, S, mass, how):
    s = SPHSolver(cfg)
    s.S[:], s.mass[:] = S, mass
    if how == "cell":
        s._prepare(s.S)
        p = s.grid.order.copy()
    elif how == "random":
        p = np.random.default_rng(1).permutation(s.nf)
    else:
        p = np.arange(s.nf)
    s.S[:], s.mass[:] = s.S[:, p], s.mass[p]
    s._prepare(s.S)
    return s


def order():
    st = unpack((ROOT / "docs/data/lr1-sph-rao-h10/states/up_0.84.npz").read_bytes())
    cfg = SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=10, c0=7.6828)
    for how in ("stored", "cell", "random", "stored"):
        s = reordered(cfg, st["S"], st["mass"], how)
        print(f"0.84 after 100 periods, {how} order: neighbour spread {spread(s):.1f}, "
              f"{min(step_ms(s, 40) for _ in range(3)):.2f} ms/step")
    for res in (10, 45):
        lat = SPHSolver(SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=res))
        for how in ("stored", "random"):
            s = reordered(lat.cfg, lat.S, lat.mass, how)
            print(f"lattice h/dx = {res} ({s.nf}), {'lattice' if how == 'stored' else how} order: neighbour spread "
                  f"{spread(s):.1f}, {min(step_ms(s, 40 if res == 10 else 8) for _ in range(2)):.2f} ms/step")


if __name__ == "__main__":
    if sys.argv[1] == "listfree":
        nb.set_num_threads(int(sys.argv[3]))
        listfree(int(sys.argv[2]))
    else:
        nb.set_num_threads(int(sys.argv[2]))
        order()

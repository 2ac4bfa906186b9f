"""Two variants of the fluid list fill (issue 13, item 1; measured, not kept):
a branch-free fill (every candidate written, the slot cursor advanced by
r2 < r2max, the positions read from per-grid copies in cell order) and a
fill with the renormalization sums of sph_core.renormalization accumulated
in the same pass (the float32-rounded gradients, so GX, GY, lambda and L are
bit for bit those of sph_core). Prints whether the renormalization outputs
are bit-identical and the time of list build + renormalization per call,
fastest of three 1.5 s blocks, interleaved, on sph_speedup.py's lr1
standing-wave state.
    python benchmarks/sph_fill_variants.py RES THREADS"""
import math, sys, time
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import numba as nb, numpy as np
from sph_core.neighbours import _cell_range, count_candidates, dw_dr_over_r, w
from sph_core.renormalization import renormalize, SINGULAR
from sph_core import SPHConfig, SPHSolver

@nb.njit(cache=True)
def sorted_copy(order, offset, x, y, xs, ys):
    for m in range(order.size):
        xs[m] = x[order[m]]
        ys[m] = y[order[m]]

@nb.njit(cache=True, inline="always")
def _fill_bf(qx, qy, xs, ys, eps, r2max, ax, bx, ay, by, ncx, cell_start, order, k, gradients, nbr, wij, gx, gy):
    for cy in range(ay, by + 1):
        for m in range(cell_start[ax + ncx * cy], cell_start[bx + 1 + ncx * cy]):
            dx = qx - xs[m]
            dy = qy - ys[m]
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            nbr[k] = order[m]
            if gradients:
                d = dw_dr_over_r(r, eps)
                gx[k] = d * dx
                gy[k] = d * dy
            else:
                wij[k] = w(r, eps)
            k += r2 < r2max
    return k

@nb.njit(cache=True, parallel=True)
def fill_bf(qx, qy, eps, x0, y0, size, ncx, ncy, start_a, order_a, xa, ya, start_b, order_b, xb, yb,
            start, end, gradients, nbr, wij, gx, gy):
    r2max = 4.0 * size * size
    pairs = 0
    for i in nb.prange(qx.size):
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        k = _fill_bf(qx[i], qy[i], xa, ya, eps, r2max, ax, bx, ay, by, ncx, start_a, order_a, start[i], gradients, nbr, wij, gx, gy)
        end[i] = _fill_bf(qx[i], qy[i], xb, yb, eps, r2max, ax, bx, ay, by, ncx, start_b, order_b, k, gradients, nbr, wij, gx, gy)
        pairs += end[i] - start[i]
    return pairs

@nb.njit(cache=True, inline="always")
def _fill_fused(qx, qy, ri, xs, ys, R, VOL, eps, r2max, ax, bx, ay, by, ncx, cell_start, order, k, nbr, gx, gy, m11, m12, m21, m22, sx, sy):
    for cy in range(ay, by + 1):
        for m in range(cell_start[ax + ncx * cy], cell_start[bx + 1 + ncx * cy]):
            dx = qx - xs[m]
            dy = qy - ys[m]
            r2 = dx * dx + dy * dy
            if r2 < r2max:
                j = order[m]
                nbr[k] = j
                d = dw_dr_over_r(np.sqrt(r2), eps)
                g1 = np.float32(d * dx)
                g2 = np.float32(d * dy)
                gx[k] = g1
                gy[k] = g2
                vx = g1 * VOL[j]
                vy = g2 * VOL[j]
                rx = -dx
                ry = -dy
                m11 += vx * rx; m12 += vx * ry; m21 += vy * rx; m22 += vy * ry
                dr = R[j] - ri
                sx += dr * vx; sy += dr * vy
                k += 1
    return k, m11, m12, m21, m22, sx, sy

@nb.njit(cache=True, parallel=True)
def fill_fused(nf, eps, x0, y0, size, ncx, ncy, start_a, order_a, xa, ya, start_b, order_b, xb, yb,
               start, end, nbr, gx, gy, X, Y, R, VOL, GX, GY, LAM, L11, L12, L21, L22):
    r2max = 4.0 * size * size
    pairs = 0
    for i in nb.prange(nf):
        ax, bx, ay, by = _cell_range(X[i], Y[i], x0, y0, size, ncx, ncy)
        k, m11, m12, m21, m22, sx, sy = _fill_fused(X[i], Y[i], R[i], xa, ya, R, VOL, eps, r2max, ax, bx, ay, by, ncx, start_a, order_a, start[i], nbr, gx, gy, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        k, m11, m12, m21, m22, sx, sy = _fill_fused(X[i], Y[i], R[i], xb, yb, R, VOL, eps, r2max, ax, bx, ay, by, ncx, start_b, order_b, k, nbr, gx, gy, m11, m12, m21, m22, sx, sy)
        end[i] = k
        pairs += end[i] - start[i]
        det = m11 * m22 - m12 * m21
        if abs(det) > SINGULAR:
            a11, a12, a21, a22 = m22 / det, -m12 / det, -m21 / det, m11 / det
        else:
            a11, a12, a21, a22 = 1.0, 0.0, 0.0, 1.0
        L11[i], L12[i], L21[i], L22[i] = a11, a12, a21, a22
        GX[i] = a11 * sx + a12 * sy
        GY[i] = a21 * sx + a22 * sy
        s12 = 0.5 * (m12 + m21)
        LAM[i] = 0.5 * (m11 + m22) - np.sqrt(0.25 * (m11 - m22) ** 2 + s12 * s12)
    return pairs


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


res, threads = int(sys.argv[1]), int(sys.argv[2])
nb.set_num_threads(threads)
s = wave_solver(res)
nf = s.nf
s._prepare(s.S)
g, wg = s.grid, s.wall_grid
f = s.nl_fluid
refG = (s.GX[:nf].copy(), s.GY[:nf].copy(), s.LAM.copy(), s.L11.copy())
xa, ya = np.empty(nf), np.empty(nf); xb, yb = np.empty(wg.order.size), np.empty(wg.order.size)
def cur():
    f.build(s.X[:nf], s.Y[:nf], s.X, s.Y, g, wg)
    renormalize(nf, f.start, f.end, f.nbr, f.gx, f.gy, s.X, s.Y, s.R, s.VOL, s.GX, s.GY, s.LAM, s.L11, s.L12, s.L21, s.L22)
def bf():
    count_candidates(s.X[:nf], s.Y[:nf], g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, wg.cell_start, f.counts)
    np.cumsum(f.counts, out=f.start[1:])
    sorted_copy(g.order, 0, s.X, s.Y, xa, ya)
    sorted_copy(wg.order, 0, s.X, s.Y, xb, yb)
    fill_bf(s.X[:nf], s.Y[:nf], f.eps, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, g.order, xa, ya, wg.cell_start, wg.order, xb, yb, f.start, f.end, True, f.nbr, f.w, f.gx, f.gy)
    renormalize(nf, f.start, f.end, f.nbr, f.gx, f.gy, s.X, s.Y, s.R, s.VOL, s.GX, s.GY, s.LAM, s.L11, s.L12, s.L21, s.L22)
def fused():
    count_candidates(s.X[:nf], s.Y[:nf], g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, wg.cell_start, f.counts)
    np.cumsum(f.counts, out=f.start[1:])
    sorted_copy(g.order, 0, s.X, s.Y, xa, ya)
    sorted_copy(wg.order, 0, s.X, s.Y, xb, yb)
    fill_fused(nf, f.eps, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, g.order, xa, ya, wg.cell_start, wg.order, xb, yb, f.start, f.end, f.nbr, f.gx, f.gy, s.X, s.Y, s.R, s.VOL, s.GX, s.GY, s.LAM, s.L11, s.L12, s.L21, s.L22)
for fn in (bf, fused):
    fn()
    sameG = all(np.array_equal(a, b) for a, b in zip((s.GX[:nf], s.GY[:nf], s.LAM, s.L11), refG))
    print(fn.__name__, "renorm bit-identical:", sameG, "largest difference", max(float(np.abs(a - b).max()) for a, b in zip((s.GX[:nf], s.GY[:nf], s.LAM, s.L11), refG)))
best = {}
for fn in (cur, bf, fused) * 3:
    t0, n = time.perf_counter(), 0
    while time.perf_counter() - t0 < 1.5:
        fn(); n += 1
    best[fn.__name__] = min(best.get(fn.__name__, 1e9), (time.perf_counter() - t0) / n * 1e3)
print(res, threads, nf, {k: round(v, 3) for k, v in best.items()})

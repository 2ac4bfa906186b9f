"""Prototype: the continuity + momentum pass on cluster pairs (Pall & Hess 2013,
"A flexible algorithm for calculating pair interactions on SIMD
architectures"), against today's pass (sph_core.forces.fluid_rhs on the
neighbour list). docs/benchmarks.md, "Cluster pairs", reports it.

Layout. The particles (fluid, then wall particles: ghosts or images) are cut
into columns of width 2 dx, sorted by y in each column and packed into
clusters of M (4 or 8) consecutive particles, a column padded with far-away
dummies to a multiple of M; a cluster's bounding box is that of its members.
The state is gathered into these slots as contiguous rows (struct of arrays).
The cluster-pair list holds, for each fluid cluster, every cluster (fluid or
wall) whose box lies within the support 2 eps of its box. Since the clusters
of a column are ordered by y, those of one column that a box meets are
consecutive: the list is stored as runs of slots.

Block kernel. For each particle i of a cluster, the sums run over the slots
of its cluster's runs, contiguous loads with j in the SIMD lanes, one
branch-free body: pairs beyond the support get a zero kernel gradient from
max(0, 1 - q/2) (Wendland C2, sph_core.kernel), self pairs and dummies zero
terms (r_ji = 0, or a zero gradient); the divisions take r^2 + TINY. The pair
arithmetic is that of fluid_rhs, with the kernel gradient computed in the
block instead of read from the list. float64 or float32 lanes (`dtype`), sums
in the lanes' type. It vectorizes only with error_model="numpy" (numba's
default puts a division-by-zero branch on every '/'), fastmath (the
reassociation of the sums) and loads from views that start at 0 (with the
index running from a run's start, numba's negative-index wrap makes LLVM
build each vector from scalar loads).

    python benchmarks/cluster_pairs.py [--sizes 10,20,45] [--threads 1,2] [--repeat 9] [--gap 0] [--multiple 1]
Writes benchmarks/results/cluster_pairs.json. Figures only."""

import argparse
import json
import math
import time

import numba as nb
import numpy as np

from common import write_results
from sph_core import SPHConfig, SPHSolver
from sph_core.forces import fluid_rhs

TINY = 1e-30  # [m^2] keeps r and r^2 of a self pair (r = 0) off zero; 1e-22 of a real pair's r^2 and below
FAR = 1e3     # [m] where dummy slots sit: beyond every support


@nb.njit(cache=True)
def pack(x, y, n_fluid, x0, col_w, n_cols, M):
    """Slots of the particles in cluster order: slot[s] = particle or -1 (a
    dummy); fluid clusters first, then wall clusters, each part by column and
    by y in a column. Returns (slot, n_fluid_clusters, column of each cluster)."""
    n = x.size
    col = np.empty(n, dtype=np.int64)
    for i in range(n):
        col[i] = min(max(int((x[i] - x0) / col_w), 0), n_cols - 1)
    slots = []
    ccol = []
    n_fc = 0
    for part in range(2):
        lo, hi = (0, n_fluid) if part == 0 else (n_fluid, n)
        idx = np.arange(lo, hi)
        key = col[lo:hi] * 1e6 + y[lo:hi]
        idx = idx[np.argsort(key)]
        m = 0
        while m < idx.size:
            c = col[idx[m]]
            e = m
            while e < idx.size and col[idx[e]] == c:
                e += 1
            for s in range(m, e):
                slots.append(idx[s])
            pad = (-(e - m)) % M
            for _ in range(pad):
                slots.append(-1)
            for _ in range((e - m + pad) // M):
                ccol.append(c)
            if part == 0:
                n_fc += (e - m + pad) // M
            m = e
    out = np.empty(len(slots), dtype=np.int64)
    for s in range(len(slots)):
        out[s] = slots[s]
    cc = np.empty(len(ccol), dtype=np.int64)
    for c in range(len(ccol)):
        cc[c] = ccol[c]
    return out, n_fc, cc


@nb.njit(cache=True)
def boxes(slot, x, y, M):
    """Bounding box of each cluster: (xmin, xmax, ymin, ymax)."""
    nc = slot.size // M
    b = np.empty((nc, 4))
    for c in range(nc):
        b[c, 0] = b[c, 2] = np.inf
        b[c, 1] = b[c, 3] = -np.inf
        for a in range(M):
            p = slot[c * M + a]
            if p >= 0:
                b[c, 0] = min(b[c, 0], x[p])
                b[c, 1] = max(b[c, 1], x[p])
                b[c, 2] = min(b[c, 2], y[p])
                b[c, 3] = max(b[c, 3], y[p])
    return b


@nb.njit(cache=True)
def column_starts(ccol, n_fc, n_cols):
    """starts[part, col]..starts[part, col + 1]: the clusters of a column in part 0 (fluid) and 1 (walls)."""
    st = np.zeros((2, n_cols + 1), dtype=np.int64)
    for c in range(ccol.size):
        st[0 if c < n_fc else 1, ccol[c] + 1] += 1
    st[1, 0] = n_fc
    st[0, 1:] = np.cumsum(st[0, 1:])
    for k in range(n_cols):
        st[1, k + 1] += st[1, k]
    return st


@nb.njit(cache=True, parallel=True)
def _candidates(b, ccol, starts, n_fc, reach, span, counts, cstart, clist, fill):
    r2 = reach * reach
    n_cols = starts.shape[1] - 1
    for ci in nb.prange(n_fc):
        k = cstart[ci]
        c = 0
        for part in range(2):
            for col in range(max(0, ccol[ci] - span), min(n_cols, ccol[ci] + span + 1)):
                for cj in range(starts[part, col], starts[part, col + 1]):
                    dx = max(0.0, max(b[cj, 0] - b[ci, 1], b[ci, 0] - b[cj, 1]))
                    dy = max(0.0, max(b[cj, 2] - b[ci, 3], b[ci, 2] - b[cj, 3]))
                    if dx * dx + dy * dy < r2:
                        if fill:
                            clist[k + c] = cj
                        c += 1
        counts[ci] = c


def cluster_pairs(b, ccol, n_fc, n_cols, reach, col_w):
    """(cstart, clist): the clusters within `reach` of fluid cluster ci are clist[cstart[ci]:cstart[ci+1]]."""
    starts = column_starts(ccol, n_fc, n_cols)
    span = int(math.ceil(reach / col_w)) + 1
    counts = np.zeros(n_fc, dtype=np.int64)
    _candidates(b, ccol, starts, n_fc, reach, span, counts, np.zeros(n_fc + 1, dtype=np.int64),
                np.zeros(1, dtype=np.int32), False)
    cstart = np.zeros(n_fc + 1, dtype=np.int64)
    np.cumsum(counts, out=cstart[1:])
    clist = np.empty(cstart[-1], dtype=np.int32)
    _candidates(b, ccol, starts, n_fc, reach, span, counts, cstart, clist, True)
    return cstart, clist


@nb.njit(cache=True, parallel=True)
def gather(slot, X, Y, U, V, R, P, VOL, GX, GY, PW, C, dummy):
    """The state into the slots (C rows as block_rhs reads them; the sign of
    p_i is 1: no tensile control); dummy values for an empty slot."""
    for s in nb.prange(slot.size):
        p = slot[s]
        if p < 0:
            for f in range(11):
                C[f, s] = dummy[f]
        else:
            C[0, s], C[1, s], C[2, s], C[3, s], C[4, s], C[5, s] = X[p], Y[p], U[p], V[p], R[p], P[p]
            C[6, s], C[7, s], C[8, s], C[9, s], C[10, s] = VOL[p], GX[p], GY[p], PW[p], 1.0


@nb.njit(cache=True)
def runs(cstart, clist, M, gap, multiple, n_slots):
    """The cluster-pair list as runs of slots: fluid cluster ci meets slots
    rlo[r]..rhi[r] for r in rstart[ci]..rstart[ci + 1]. Clusters are in column
    order, by y in a column, so the clusters a box meets in one column are one
    run. Runs less than `gap` slots apart are joined, and each run is lengthened
    towards a multiple of `multiple` slots (the vector loop's step) where no
    other run of ci is in the way: a slot beyond the support adds exactly zero,
    so a run may hold any slot once."""
    n_fc = cstart.size - 1
    rstart = np.zeros(n_fc + 1, dtype=np.int64)
    lo = np.empty(clist.size, dtype=np.int64)
    hi = np.empty(clist.size, dtype=np.int64)
    r = 0
    for ci in range(n_fc):
        first = r
        for m in range(cstart[ci], cstart[ci + 1]):  # clist of ci is ascending
            a, b = clist[m] * M, (clist[m] + 1) * M
            if r > first and a - hi[r - 1] <= gap:
                hi[r - 1] = b
            else:
                lo[r], hi[r] = a, b
                r += 1
        for q in range(first, r):
            limit = lo[q + 1] if q + 1 < r else n_slots
            hi[q] = min(limit, lo[q] + -(-(hi[q] - lo[q]) // multiple) * multiple)
        rstart[ci + 1] = r
    return rstart, lo[:r].copy(), hi[:r].copy()


@nb.njit(parallel=True, fastmath=True, error_model="numpy")
def block_rhs(n_fc, M, rstart, rlo, rhi, C, K, kd, kv, out):
    """C rows: x, y, u, v, rho, p, vol, grad rho x, grad rho y, pw, sign (of p_i,
    tic); K: the constants in C's type (block_constants); out rows: drho, du, dv
    (without the body force) of each fluid slot. For each particle i of a
    cluster, the sums run over the slots of its cluster's runs, j in the SIMD
    lanes (a reduction: fastmath lets LLVM reassociate it; error_model
    'numpy' drops the division-by-zero branch that numba puts on every '/')."""
    g0, inv_eps, inv_c, tiny, zero, half, one = K[0], K[1], K[2], K[3], K[4], K[5], K[6]
    for ci in nb.prange(n_fc):
        for a in range(M):
            i = ci * M + a
            xi, yi, ui, vi, ri, pi = C[0, i], C[1, i], C[2, i], C[3, i], C[4, i], C[5, i]
            gxi, gyi, spi = C[7, i], C[8, i], C[10, i] * C[5, i]
            div = dif = px = py = qx = qy = zero
            for r in range(rstart[ci], rstart[ci + 1]):
                lo, hi = rlo[r], rhi[r]
                X, Y, U, V, R, P = C[0, lo:hi], C[1, lo:hi], C[2, lo:hi], C[3, lo:hi], C[4, lo:hi], C[5, lo:hi]
                VOL, GX, GY, PW = C[6, lo:hi], C[7, lo:hi], C[8, lo:hi], C[9, lo:hi]
                for s in range(hi - lo):  # views from 0: LLVM sees contiguous loads (no negative-index wrap)
                    rx = X[s] - xi
                    ry = Y[s] - yi
                    r2 = rx * rx + ry * ry + tiny
                    inv_r = one / np.sqrt(r2)
                    inv_r2 = inv_r * inv_r
                    w = max(zero, one - half * r2 * inv_r * inv_eps)
                    d = g0 * w * w * w * VOL[s]         # (dW/dr)/r V_j, zero beyond the support
                    wx = -d * rx                         # grad_i W_ij V_j
                    wy = -d * ry
                    ux = U[s] - ui
                    uy = V[s] - vi
                    un = ux * rx + uy * ry
                    c = (R[s] - ri) * (inv_r2 + inv_r2)
                    div += ux * wx + uy * wy
                    dif += (c * rx - (gxi + GX[s])) * wx + (c * ry - (gyi + GY[s])) * wy
                    pw = PW[s] + (one - PW[s]) * min(one, max(zero, -un * inv_r * inv_c))
                    pij = (spi + P[s]) * pw
                    vis = un * inv_r2
                    px += pij * wx
                    py += pij * wy
                    qx += vis * wx
                    qy += vis * wy
            out[0, i] = -ri * div + kd * dif
            out[1, i] = (-px + kv * qx) / ri
            out[2, i] = (-py + kv * qy) / ri


def block_constants(eps, c0, dtype):
    """(dW/dr)/r's factor -35/(4 pi eps^4) (sph_core.kernel), 1/eps, 1/(0.01 c0), TINY (float32: 1e-20 m^2), 0, 1/2, 1."""
    tiny = TINY if dtype == np.float64 else 1e-20
    return np.array([-35.0 / (4.0 * math.pi * eps ** 4), 1.0 / eps, 1.0 / (0.01 * c0), tiny, 0.0, 0.5, 1.0],
                    dtype=dtype)


class ClusterLayout:
    """One stage's cluster layout of a solver's particles (after s._prepare)."""

    def __init__(self, s: SPHSolver, M: int, dtype=np.float64, gap=0, multiple=1):
        c = s.cfg
        n = s.nf + (s.ni if s.mirror else s.ng)
        self.M, self.s, self.n = M, s, n
        dx = s.lattice.dx_y
        x0 = -(s.lattice.n_layers + 1) * dx
        width = 2.0 * dx
        n_cols = int(math.ceil((c.length - 2 * x0) / width)) + 1
        self.slot, self.n_fc, ccol = pack(s.X[:n], s.Y[:n], s.nf, x0, width, n_cols, M)
        b = boxes(self.slot, s.X, s.Y, M)
        self.cstart, self.clist = cluster_pairs(b, ccol, self.n_fc, n_cols, 2.0 * c.eps, width)
        self.rstart, self.rlo, self.rhi = runs(self.cstart, self.clist, M, gap, multiple, self.slot.size)
        self.dtype = dtype
        self.K = block_constants(c.eps, s.c0, dtype)
        self.C = np.empty((11, self.slot.size), dtype=dtype)
        self.out = np.zeros((3, self.slot.size), dtype=dtype)
        self.dummy = np.array([FAR, FAR, 0, 0, c.density, 0, 0, 0, 0, 1, 1], dtype=dtype)

    def load(self):
        """Gather the stage's state into the slots."""
        s = self.s
        gather(self.slot, s.X, s.Y, s.U, s.V, s.R, s.P, s.VOL, s.GX, s.GY, s.PW, self.C, self.dummy)

    def rhs(self):
        s, c = self.s, self.s.cfg
        block_rhs(self.n_fc, self.M, self.rstart, self.rlo, self.rhi, self.C, self.K,
                  self.dtype(c.delta * c.eps * s.c0), self.dtype(c.alpha * c.eps * s.c0 * c.density), self.out)

    def scatter(self):
        """(drho, du, dv) of the fluid particles in their own order (without the body force)."""
        fl = self.slot[:self.n_fc * self.M]
        keep = fl >= 0
        res = np.zeros((3, self.s.nf))
        res[:, fl[keep]] = self.out[:, :self.n_fc * self.M][:, keep]
        return res

    @property
    def pairs(self) -> int:
        """Pairs the block kernel evaluates."""
        return int((self.rhi - self.rlo).sum()) * self.M


def stage_state(resolution: int, seed: int = 0) -> SPHSolver:
    """lr1's liquid at h/dx = resolution with a disturbed lattice (positions
    +-0.1 dx, velocities +-0.05 m/s, density +-0.1%), stages (1)-(4) done:
    every branch of the pair arithmetic is exercised (the approach term of the
    ghosts included)."""
    cfg = SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=resolution)
    s = SPHSolver(cfg)
    rng = np.random.default_rng(seed)
    dx = s.lattice.dx_y
    s.S[0] += rng.uniform(-0.1, 0.1, s.nf) * dx
    s.S[1] += rng.uniform(-0.1, 0.1, s.nf) * dx
    s.S[2] = rng.uniform(-0.05, 0.05, s.nf)
    s.S[3] = rng.uniform(-0.05, 0.05, s.nf)
    s.S[4] *= 1.0 + rng.uniform(-1e-3, 1e-3, s.nf)
    s._prepare(s.S)
    return s


def today(s: SPHSolver, out):
    c, f, z = s.cfg, s.nl_fluid, np.zeros(s.nf)
    fluid_rhs(s.nf, f.start, f.end, f.nbr, f.gx, f.gy, s.X, s.Y, s.U, s.V, s.R, s.P, s.VOL, s.GX, s.GY, z, z,
              c.delta, c.eps, s.c0, c.alpha, c.density, out[0], out[1], out[2], s.PW, False, s.LAM)


def deviation(a, b) -> list:
    """max |a - b| / max |b| of drho, du, dv."""
    return [float(np.abs(a[k] - b[k]).max() / np.abs(b[k]).max()) for k in range(3)]


def timed(fn) -> float:
    """Wall time [s] of one call of fn."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


VARIANTS = {"c4_f64": (4, np.float64), "c8_f32": (8, np.float32), "c4_f32": (4, np.float32)}


def asm_evidence(M, dtype) -> dict:
    """Counts of packed (ymm) and scalar arithmetic in the block kernel's assembly."""
    import re
    asm = "\n".join(v for sig, v in block_rhs.inspect_asm().items() if sig[5].dtype == nb.from_dtype(dtype))
    sfx = "ps" if dtype == np.float32 else "pd"
    sc = "ss" if dtype == np.float32 else "sd"
    ops = ("vmul", "vadd", "vsub", "vfmadd", "vfmsub", "vfnmadd", "vdiv", "vsqrt", "vmax", "vmin")
    packed = {op: len(re.findall(rf"\b{op}\w*{sfx}\s+%ymm", asm)) for op in ops}
    scalar = {op: len(re.findall(rf"\b{op}\w*{sc}\s", asm)) for op in ops}
    lines = [ln.strip() for ln in asm.splitlines() if re.search(rf"\bv(sqrt|div)\w*{sfx}\s+%ymm", ln)][:4]
    return {"packed_ymm": packed, "scalar": scalar, "examples": lines}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,20,45", help="h/dx of lr1: about 2k, 8k and 40k fluid particles")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--gap", type=int, default=0, help="join runs of a cluster closer than this many slots")
    ap.add_argument("--multiple", type=int, default=1, help="lengthen runs towards a multiple of this many slots")
    a = ap.parse_args()
    rows, evidence = [], {}
    for res in [int(v) for v in a.sizes.split(",")]:
        s = stage_state(res)
        ref = np.zeros((3, s.nf))
        today(s, ref)
        lay = {k: ClusterLayout(s, M, dt, a.gap, a.multiple) for k, (M, dt) in VARIANTS.items()}
        check = {}
        for k, L in lay.items():
            L.load()
            L.rhs()
            check[k] = deviation(L.scatter(), ref)
        for th in [int(v) for v in a.threads.split(",")]:
            nb.set_num_threads(th)
            row = {"resolution": res, "fluid": s.nf, "walls": s.ng, "threads": th,
                   "list_pairs": int(s.nl_fluid.pairs), "deviation": check}
            work = np.zeros((3, s.nf))
            f = s.nl_fluid
            t = {"today_pass": lambda: today(s, work),
                 "today_fill": lambda: f.build(s.X[:s.nf], s.Y[:s.nf], s.X, s.Y, s.grid, s.wall_grid)}
            for k, L in lay.items():
                t[f"{k}_pass"] = L.rhs
                t[f"{k}_gather"] = L.load
                t[f"{k}_build"] = lambda L=L: ClusterLayout(s, L.M, L.dtype, a.gap, a.multiple)
                row[f"{k}_pairs"] = L.pairs
            for fn in t.values():  # warm
                fn()
            times = {k: [] for k in t}
            for _ in range(a.repeat):  # interleaved
                for k, fn in t.items():
                    times[k].append(timed(fn))
            row["ms"] = {k: 1e3 * float(np.median(v)) for k, v in times.items()}
            row["speedup_pass"] = {k: row["ms"]["today_pass"] / row["ms"][f"{k}_pass"] for k in lay}
            row["speedup_pass_gather"] = {k: row["ms"]["today_pass"] / (row["ms"][f"{k}_pass"] +
                                                                       row["ms"][f"{k}_gather"]) for k in lay}
            print(json.dumps({kk: row[kk] for kk in ("resolution", "fluid", "threads", "speedup_pass",
                                                     "speedup_pass_gather")}), flush=True)
            print("   ms", {k: round(v, 3) for k, v in row["ms"].items()}, flush=True)
            rows.append(row)
    for k, (M, dt) in VARIANTS.items():
        evidence[k] = asm_evidence(M, dt)
    out = {"rows": rows, "asm": evidence, "cpu": "2 cores, AVX2 + FMA (no AVX-512)"}
    write_results("cluster_pairs", out)


if __name__ == "__main__":
    main()

"""Pair sums as SIMD blocks over cell-sorted particles.

The fluid and the wall particles (ghosts or mirror images) are counting-sorted
together by cells eps/4 wide and 2 eps high (sph_core.neighbours.CellGrid),
and their fields are gathered in that order into the columns of one array C.
The particles of one row of cells are then contiguous columns of C, so the
candidates of particle i are three runs of columns, one in each row of cells
within the support 2 eps, each cut to the cells that the support's chord at
the row's nearest height crosses. No neighbour list is stored or filled.

A pair kernel loops over the runs and, inside a run, over its columns with
one branch-free body, j in the SIMD lanes (the layout of the cluster-pair
scheme of Pall & Hess 2013, Comput. Phys. Commun. 184, with a row of cells
as the cluster): the kernel gradient is computed in the block; a candidate
beyond the support gets exactly zero from max(0, 1 - q/2) (Wendland C2,
sph_core.kernel) and the self pair zero from r_ji = 0; the divisions take
r^2 + TINY. Each run is widened within its row to a multiple of LANES
columns (the cells beyond the chord add zero), so the vector loop has no
scalar remainder. LLVM vectorizes the body only with three things, all set
by BLOCK: error_model="numpy" (numba's default puts a division-by-zero branch
on every '/'), fastmath's reassociation (of the sums) and loads from views
that start at 0 (`C[f, lo:hi][s]`: with the index running from lo, numba's
negative-index wrap makes LLVM build each vector from scalar loads).

numba's on-disk cache knows a kernel by its own source file only: after an
edit of an inline function here, the kernels of forces.py, renormalization.py,
shifting.py, free_surface.py and boundary.py that inline it keep their cached
code until `sph_core/__pycache__/*.nbi` is removed (an installed release has
new files, so a user never meets this)."""

import numba as nb
import numpy as np

from sph_core.neighbours import CellGrid

# rows of C (and of a solver's particle fields F); FLUID: 1 for a fluid particle, 0 for a wall particle
X, Y, U, V, R, P, VOL, GX, GY, PW, FLUID = range(11)
FIELDS = 11
STATE_ROWS = np.array([X, Y, U, V, R, P, VOL, PW, FLUID], dtype=np.int64)  # known before the ghosts' update
GHOST_ROWS = np.array([U, V, R, P, PW], dtype=np.int64)                    # set by the ghosts' update
GRADIENT_ROWS = np.array([GX, GY], dtype=np.int64)                         # <grad rho>, after the renormalization

CELL_WIDTH, CELL_HEIGHT = 0.25, 2.0  # of eps
LANES = 8                 # doubles in an AVX-512 register (two AVX2 registers)
TINY = 1e-30              # [m^2] keeps r of the self pair off zero; 1e-22 of a real pair's r^2 and below
BLOCK = {"cache": True, "parallel": True, "error_model": "numpy",
         "fastmath": {"reassoc", "contract", "nsz"}}  # no nnan/ninf: a non-finite state must stay visible


@nb.njit(cache=True, inline="always")
def rows_within(yi, eps, y0, hy, ncy):
    """(first, last) row of cells that the support around height yi meets."""
    return (min(max(int((yi - 2.0 * eps - y0) / hy), 0), ncy - 1),
            min(max(int((yi + 2.0 * eps - y0) / hy), 0), ncy - 1))


@nb.njit(cache=True, inline="always")
def row_run(row, xi, yi, eps, start, x0, y0, hx, hy, ncx):
    """Columns lo..hi of C holding the candidates of (xi, yi) in `row`: the
    row's cells that the support's chord at the row's nearest height crosses,
    widened within the row to a multiple of LANES columns where it holds them."""
    band = y0 + row * hy
    dy = max(0.0, max(band - yi, yi - band - hy))  # distance from yi to the row
    half = np.sqrt(max(0.0, 4.0 * eps * eps - dy * dy))
    ax = min(max(int((xi - half - x0) / hx), 0), ncx - 1)
    bx = min(max(int((xi + half - x0) / hx), 0), ncx - 1)
    lo, hi = start[ax + ncx * row], start[bx + 1 + ncx * row]
    m = -(-(hi - lo) // LANES) * LANES
    hi = min(start[ncx * (row + 1)], lo + m)
    return max(start[ncx * row], hi - m), hi


@nb.njit(cache=True, inline="always")
def pair_run(row, xa, ya, xb, yb, eps, start, x0, y0, hx, hy, ncx):
    """Columns lo..hi of C holding the candidates in `row` of both particles
    of a pair (row_run of each, joined: the columns between add zero)."""
    la, ha = row_run(row, xa, ya, eps, start, x0, y0, hx, hy, ncx)
    lb, hb = row_run(row, xb, yb, eps, start, x0, y0, hx, hy, ncx)
    return min(la, lb), max(ha, hb)


@nb.njit(cache=True)
def pair_up(order, cells, n, nf, ncx, C, eps, A, B):
    """Pair the fluid slots of C: a fluid slot with the next fluid slot in
    cell order where both lie in one row of cells within eps of each other
    in x (their candidates are nearly the same), otherwise with itself. A
    pair's two particles share each load of a candidate and each run's loop
    set-up, and cost 1.4x a single particle on the renormalization instead
    of 2x (docs/benchmarks.md). Fills A, B; returns the number of pairs."""
    k = 0
    a = -1
    for s in range(n):
        if order[s] >= nf:  # a wall particle
            continue
        if a < 0:
            a = s
        elif cells[order[s]] // ncx == cells[order[a]] // ncx and abs(C[X, s] - C[X, a]) <= eps:
            A[k], B[k] = a, s
            k += 1
            a = -1
        else:
            A[k], B[k] = a, a
            k += 1
            a = s
    if a >= 0:
        A[k], B[k] = a, a
        k += 1
    return k


@nb.njit(cache=True, inline="always")
def add3(a, b):
    """a + b term by term for tuples of three sums (kept in registers)."""
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


@nb.njit(cache=True, inline="always")
def add6(a, b):
    """a + b term by term for tuples of six sums."""
    return add3(a[:3], b[:3]) + add3(a[3:], b[3:])


@nb.njit(cache=True, parallel=True)
def gather(F, rows, order, n, C):
    """C[r, a] = F[r, order[a]] for a < n and the rows r (row by row: one
    stream written at a time, 2-5 times faster than all rows per a)."""
    for k in range(rows.size):
        r = rows[k]
        for a in nb.prange(n):
            C[r, a] = F[r, order[a]]


class CellBlocks:
    """The cells of a solver's fluid and wall particles together, the array C
    of their fields in cell order, the pairs of fluid slots (A, B) and the
    count of fluid slots before each slot (fluid_before: a run lo..hi holds
    fluid where fluid_before[hi] > fluid_before[lo]). `load`
    bins the nf fluid and nw wall particles of the fields F (FIELDS x n,
    fluid first) and gathers rows of F; `args` is what a block kernel reads
    first (C, the order, the pairs, the cell starts, the geometry, eps)."""

    def __init__(self, x0, y0, x1, y1, eps, capacity: int):
        self.grid = CellGrid(x0, y0, x1, y1, eps, capacity, hx=CELL_WIDTH * eps, hy=CELL_HEIGHT * eps)
        self.C = np.zeros((FIELDS, capacity))
        self.A, self.B = np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int64)
        self.fluid_before = np.zeros(capacity + 1, dtype=np.int64)
        self.nf = self.n = self.pairs = 0

    def load(self, F, nf, nw):
        """Bin the particles, gather the rows known before the renormalization, pair the fluid slots."""
        self.nf, self.n = nf, nf + nw
        g = self.grid.bin(F[X, :self.n], F[Y, :self.n])
        self.update(F, STATE_ROWS)
        np.cumsum(g.order[:self.n] < nf, out=self.fluid_before[1:self.n + 1])
        self.pairs = pair_up(g.order, g.cells, self.n, nf, g.ncx, self.C, g.eps, self.A, self.B)
        return self

    def update(self, F, rows):
        """Gather `rows` of F again (the same particles, binned)."""
        gather(F, rows, self.grid.order, self.n, self.C)
        return self

    @property
    def geometry(self) -> tuple:
        """The cell starts and the grid geometry, as a block kernel reads them after C (and the pairs)."""
        g = self.grid
        return g.cell_start, g.x0, g.y0, g.hx, g.hy, g.ncx, g.ncy, g.eps

    @property
    def args(self) -> tuple:
        """(C, order, A, B, the geometry): the first arguments of a pair kernel."""
        return (self.C, self.grid.order, self.A[:self.pairs], self.B[:self.pairs]) + self.geometry

"""Neighbour lists from cell-linked lists built by counting sort.

Cells have the size of the smoothing length eps (half the support radius), so
a query scans 5 x 5 cells, 25 eps^2 instead of the 36 eps^2 of 3 x 3 cells of
2 eps: a third fewer candidates. `build_cells` sorts the particles of one grid
by cell (counting sort, O(N)); the cells of a row are then one contiguous
range of the sorted order, so a query scans five ranges. The fluid and the
(fixed) ghost particles live in two grids of the same geometry: the ghost
grid is sorted once, the fluid grid at every stage, and a query that needs
fluid neighbours only never touches a ghost. Each query point gets a slot
as large as its candidates (`count_candidates`, no distances), so one pass
(`fill_neighbours`) writes the particles within the support into
start[i]..end[i] (fluid neighbours first), with the pair's kernel value or
gradient precomputed: every physics kernel is one plain loop over that range.
The slots take about twice the memory of an exact (two-pass) list and save
its counting pass, a quarter of the list's time (benchmarks/pysph_compare.py)."""

import numba as nb
import numpy as np

from sph_core.kernel import dw_dr_over_r, w

INDEX = np.int32   # neighbour indices (up to 2^31 particles)
PAIR = np.float32  # stored kernel values and gradients; every sum over pairs is in double


@nb.njit(cache=True)
def build_cells(x, y, offset, x0, y0, size, ncx, ncy, cell_start, order, cells, cursor):
    """Counting sort of particles into cells: order lists offset + i by cell;
    cell_start has ncx*ncy + 1 entries; cells (n) and cursor (ncx*ncy) are work arrays."""
    n = x.size
    ncell = ncx * ncy
    cell_start[:] = 0
    for i in range(n):
        cx = min(max(int((x[i] - x0) / size), 0), ncx - 1)
        cy = min(max(int((y[i] - y0) / size), 0), ncy - 1)
        cells[i] = cx + ncx * cy
        cell_start[cells[i] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    cursor[:] = cell_start[:-1]
    for i in range(n):
        order[cursor[cells[i]]] = offset + i
        cursor[cells[i]] += 1


@nb.njit(cache=True, inline="always")
def _cell_range(qx, qy, x0, y0, size, ncx, ncy):
    cx = min(max(int((qx - x0) / size), 0), ncx - 1)
    cy = min(max(int((qy - y0) / size), 0), ncy - 1)
    return max(cx - 2, 0), min(cx + 2, ncx - 1), max(cy - 2, 0), min(cy + 2, ncy - 1)


@nb.njit(cache=True, parallel=True)
def count_candidates(qx, qy, x0, y0, size, ncx, ncy, start_a, start_b, counts):
    """counts[i] = particles of grids a and b in the 5 x 5 cells around query
    point i: an upper bound of its neighbours, from 10 subtractions."""
    for i in nb.prange(qx.size):
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        c = 0
        for cy in range(ay, by + 1):
            lo, hi = ax + ncx * cy, bx + 1 + ncx * cy
            c += start_a[hi] - start_a[lo] + start_b[hi] - start_b[lo]
        counts[i] = c


@nb.njit(cache=True, inline="always")
def _fill_in(qx, qy, x, y, eps, r2max, ax, bx, ay, by, ncx, cell_start, order, k, gradients, nbr, wij, gx, gy):
    for cy in range(ay, by + 1):
        for m in range(cell_start[ax + ncx * cy], cell_start[bx + 1 + ncx * cy]):
            j = order[m]
            dx = qx - x[j]
            dy = qy - y[j]
            r2 = dx * dx + dy * dy
            if r2 < r2max:
                nbr[k] = j
                r = np.sqrt(r2)
                if gradients:
                    d = dw_dr_over_r(r, eps)
                    gx[k] = d * dx
                    gy[k] = d * dy
                else:
                    wij[k] = w(r, eps)
                k += 1
    return k


@nb.njit(cache=True, parallel=True)
def fill_neighbours(qx, qy, x, y, eps, x0, y0, size, ncx, ncy, start_a, order_a, start_b, order_b,
                    start, end, gradients, nbr, wij, gx, gy):
    """Fill the list of query point i from start[i] on and set end[i]: nbr[k] = j
    and either wij[k] = W(r_ij) or (gx, gy)[k] = grad_i W_ij (the gradient with
    respect to the query point, (dW/dr)/r (r_i - r_j)), as `gradients` says.
    Returns the number of pairs written."""
    r2max = 4.0 * size * size
    pairs = 0
    for i in nb.prange(qx.size):
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        k = _fill_in(qx[i], qy[i], x, y, eps, r2max, ax, bx, ay, by, ncx, start_a, order_a, start[i],
                     gradients, nbr, wij, gx, gy)
        end[i] = _fill_in(qx[i], qy[i], x, y, eps, r2max, ax, bx, ay, by, ncx, start_b, order_b, k,
                          gradients, nbr, wij, gx, gy)
        pairs += end[i] - start[i]
    return pairs


class CellGrid:
    """Cells of size eps over the padded tank [x0, x1] x [y0, y1], holding
    n_particles particles; a grid binned with nothing is empty."""

    def __init__(self, x0, y0, x1, y1, eps, n_particles):
        self._geometry = (x0, y0, x1, y1, eps)
        self._empty = None
        self.size = eps
        self.x0, self.y0 = x0, y0
        self.ncx = int(np.ceil((x1 - x0) / self.size)) + 1
        self.ncy = int(np.ceil((y1 - y0) / self.size)) + 1
        self.cell_start = np.zeros(self.ncx * self.ncy + 1, dtype=np.int64)
        self.order = np.empty(n_particles, dtype=np.int64)
        self._cells = np.empty(n_particles, dtype=np.int64)
        self._cursor = np.empty(self.ncx * self.ncy, dtype=np.int64)

    def bin(self, x, y, offset=0):
        """Sort the particles (x, y), known by their indices offset + i."""
        build_cells(x, y, offset, self.x0, self.y0, self.size, self.ncx, self.ncy, self.cell_start,
                    self.order, self._cells, self._cursor)
        return self

    def empty(self) -> "CellGrid":
        """A grid of the same geometry holding no particles."""
        if self._empty is None:
            self._empty = CellGrid(*self._geometry, 0)
        return self._empty


class NeighbourList:
    """Neighbour list of a fixed set of query points: point i's neighbours are
    nbr[start[i]:end[i]], with the kernel values w (interpolation: ghosts,
    probes) or, if `gradients`, the kernel gradients gx, gy (the fluid's
    equations) - no kernel uses both; reusable buffers, grown outside the
    kernels only when a denser configuration needs it."""

    def __init__(self, n_query, eps, gradients=False):
        self.eps = eps
        self.gradients = gradients
        self.counts = np.empty(n_query, dtype=np.int64)
        self.start = np.zeros(n_query + 1, dtype=np.int64)
        self.end = np.zeros(n_query, dtype=np.int64)
        self.pairs = 0  # written by the last build
        self._capacity = -1
        self._reserve(0)

    def _reserve(self, n):
        if n > self._capacity:
            self._capacity = c = int(n * 1.25) + 16
            self.nbr = np.empty(c, dtype=INDEX)
            self.w = np.empty(0 if self.gradients else c, dtype=PAIR)
            self.gx, self.gy = (np.empty(c if self.gradients else 0, dtype=PAIR) for _ in range(2))

    def build(self, qx, qy, x, y, grid: CellGrid, more: CellGrid = None):
        """Neighbours of the query points among the particles binned in grid
        (and in `more`, a grid of the same geometry); x, y hold the positions
        of all of them by index."""
        g, h = grid, (more if more is not None else grid.empty())
        count_candidates(qx, qy, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, h.cell_start, self.counts)
        np.cumsum(self.counts, out=self.start[1:])
        self._reserve(self.start[-1])
        self.pairs = fill_neighbours(qx, qy, x, y, self.eps, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, g.order,
                        h.cell_start, h.order, self.start, self.end, self.gradients, self.nbr, self.w, self.gx, self.gy)
        return self

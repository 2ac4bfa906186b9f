"""Cell grids built by counting sort, and the neighbour lists of query points.

`build_cells` sorts the particles of one grid by cell (counting sort, O(N)),
row by row and by column in a row; the cells of a row are then one
contiguous range of the sorted order. The fluid's equations sum over a grid
of the fluid and wall particles together, in SIMD blocks (sph_core.blocks);
this module's lists serve the points that are not particles: wave probes
and pressure gauges, which interpolate the fluid with kernel values. Their
cells have the size of the smoothing length eps (half the support radius),
so a query scans 5 x 5 cells, 25 eps^2 instead of the 36 eps^2 of 3 x 3
cells of 2 eps: a third fewer candidates. Each query point gets a slot as
large as its candidates (`count_candidates`, no distances), so one pass
(`fill_neighbours`) writes the particles within the support into
start[i]..end[i] with their kernel values."""

import numba as nb
import numpy as np

from sph_core.kernel import w

INDEX = np.int32   # neighbour indices (up to 2^31 particles)
PAIR = np.float32  # stored kernel values; every sum over pairs is in double


@nb.njit(cache=True)
def build_cells(x, y, x0, y0, hx, hy, ncx, ncy, cell_start, order, cells, cursor):
    """Counting sort of particles into cells: order lists the indices i by cell,
    cells[i] is the cell of particle i; cell_start has ncx*ncy + 1 entries,
    cursor (ncx*ncy) is a work array."""
    n = x.size
    ncell = ncx * ncy
    cell_start[:] = 0
    for i in range(n):
        cx = min(max(int((x[i] - x0) / hx), 0), ncx - 1)
        cy = min(max(int((y[i] - y0) / hy), 0), ncy - 1)
        cells[i] = cx + ncx * cy
        cell_start[cells[i] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    cursor[:] = cell_start[:-1]
    for i in range(n):
        order[cursor[cells[i]]] = i
        cursor[cells[i]] += 1


@nb.njit(cache=True, inline="always")
def cell_window(qx, qy, x0, y0, hx, hy, ncx, ncy, kx, ky):
    """(first column, last column, first row, last row) of the cells within kx
    columns and ky rows of the cell of (qx, qy)."""
    cx = min(max(int((qx - x0) / hx), 0), ncx - 1)
    cy = min(max(int((qy - y0) / hy), 0), ncy - 1)
    return max(cx - kx, 0), min(cx + kx, ncx - 1), max(cy - ky, 0), min(cy + ky, ncy - 1)


@nb.njit(cache=True, parallel=True)
def count_candidates(qx, qy, x0, y0, hx, hy, ncx, ncy, kx, ky, cell_start, counts):
    """counts[i] = particles in the cells within 2 eps of query point i: an
    upper bound of its neighbours, from 10 subtractions."""
    for i in nb.prange(qx.size):
        ax, bx, ay, by = cell_window(qx[i], qy[i], x0, y0, hx, hy, ncx, ncy, kx, ky)
        c = 0
        for cy in range(ay, by + 1):
            c += cell_start[bx + 1 + ncx * cy] - cell_start[ax + ncx * cy]
        counts[i] = c


@nb.njit(cache=True, parallel=True)
def fill_neighbours(qx, qy, x, y, eps, x0, y0, hx, hy, ncx, ncy, kx, ky, cell_start, order, start, end, nbr, wij):
    """Fill the list of query point i from start[i] on and set end[i]: nbr[k] = j
    and wij[k] = W(r_ij). Returns the number of pairs written."""
    r2max = 4.0 * eps * eps
    pairs = 0
    for i in nb.prange(qx.size):
        ax, bx, ay, by = cell_window(qx[i], qy[i], x0, y0, hx, hy, ncx, ncy, kx, ky)
        k = start[i]
        for cy in range(ay, by + 1):
            for m in range(cell_start[ax + ncx * cy], cell_start[bx + 1 + ncx * cy]):
                j = order[m]
                dx = qx[i] - x[j]
                dy = qy[i] - y[j]
                r2 = dx * dx + dy * dy
                if r2 < r2max:
                    nbr[k] = j
                    wij[k] = w(np.sqrt(r2), eps)
                    k += 1
        end[i] = k
        pairs += k - start[i]
    return pairs


class CellGrid:
    """Cells hx wide and hy high (default eps) over the padded tank [x0, x1] x
    [y0, y1], holding up to n_particles particles; kx, ky: the columns and
    rows of cells a query within the support 2 eps scans on each side of its own."""

    def __init__(self, x0, y0, x1, y1, eps, n_particles, hx=None, hy=None):
        self.eps = eps
        self.hx, self.hy = hx or eps, hy or eps
        self.kx, self.ky = (int(np.ceil(2.0 * eps / h - 1e-9)) for h in (self.hx, self.hy))
        self.x0, self.y0 = x0, y0
        self.ncx = int(np.ceil((x1 - x0) / self.hx)) + 1
        self.ncy = int(np.ceil((y1 - y0) / self.hy)) + 1
        self.cell_start = np.zeros(self.ncx * self.ncy + 1, dtype=np.int64)
        self.order = np.empty(n_particles, dtype=np.int64)
        self.cells = np.empty(n_particles, dtype=np.int64)  # cell of each particle, by index
        self._cursor = np.empty(self.ncx * self.ncy, dtype=np.int64)

    def bin(self, x, y):
        """Sort the particles (x, y), known by their indices."""
        build_cells(x, y, self.x0, self.y0, self.hx, self.hy, self.ncx, self.ncy, self.cell_start,
                    self.order, self.cells, self._cursor)
        return self


class NeighbourList:
    """Neighbour list of a fixed set of query points: point i's neighbours are
    nbr[start[i]:end[i]], with the kernel values w; reusable buffers, grown
    outside the kernels only when a denser configuration needs it."""

    def __init__(self, n_query, eps):
        self.eps = eps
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
            self.w = np.empty(c, dtype=PAIR)

    def build(self, qx, qy, x, y, grid: CellGrid):
        """Neighbours of the query points among the particles binned in grid;
        x, y hold their positions by index."""
        g = grid
        count_candidates(qx, qy, g.x0, g.y0, g.hx, g.hy, g.ncx, g.ncy, g.kx, g.ky, g.cell_start, self.counts)
        np.cumsum(self.counts, out=self.start[1:])
        self._reserve(self.start[-1])
        self.pairs = fill_neighbours(qx, qy, x, y, self.eps, g.x0, g.y0, g.hx, g.hy, g.ncx, g.ncy, g.kx, g.ky,
                                     g.cell_start, g.order, self.start, self.end, self.nbr, self.w)
        return self

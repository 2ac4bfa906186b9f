"""Neighbour lists from a cell-linked list built by counting sort.

Cells have the size of the smoothing length eps (half the support radius, so
a query scans 5 x 5 cells, 100 eps^2 instead of the 144 eps^2 of 3 x 3 cells of
2 eps: a third fewer candidates); `build_cells` sorts all
particles by cell (counting sort, O(N)); `count_neighbours` and
`fill_neighbours` then write, for each query point, the indices of the
particles within the support into a CSR list (start[i]..start[i+1]), with
the pair's kernel value and gradient precomputed, so that every physics
kernel is one plain loop over that list."""

import numba as nb
import numpy as np

from sph_core.kernel import dw_dr, w


@nb.njit(cache=True)
def build_cells(x, y, x0, y0, size, ncx, ncy, cell_start, order, cells, cursor):
    """Counting sort of particles into cells; cell_start has ncx*ncy + 1 entries;
    cells (n) and cursor (ncx*ncy) are work arrays."""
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
        order[cursor[cells[i]]] = i
        cursor[cells[i]] += 1


@nb.njit(cache=True, inline="always")
def _cell_range(qx, qy, x0, y0, size, ncx, ncy):
    cx = min(max(int((qx - x0) / size), 0), ncx - 1)
    cy = min(max(int((qy - y0) / size), 0), ncy - 1)
    return max(cx - 2, 0), min(cx + 2, ncx - 1), max(cy - 2, 0), min(cy + 2, ncy - 1)


@nb.njit(cache=True, parallel=True)
def count_neighbours(qx, qy, x, y, jmax, x0, y0, size, ncx, ncy, cell_start, order, counts):
    """counts[i] = number of particles j < jmax within 2 eps = 2 size of query point i."""
    r2max = 4.0 * size * size
    for i in nb.prange(qx.size):
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        c = 0
        for cy in range(ay, by + 1):
            for cx in range(ax, bx + 1):
                cell = cx + ncx * cy
                for k in range(cell_start[cell], cell_start[cell + 1]):
                    j = order[k]
                    if j < jmax:
                        dx = qx[i] - x[j]
                        dy = qy[i] - y[j]
                        if dx * dx + dy * dy < r2max:
                            c += 1
        counts[i] = c


@nb.njit(cache=True, parallel=True)
def fill_neighbours(qx, qy, x, y, jmax, eps, x0, y0, size, ncx, ncy, cell_start, order,
                    start, nbr, wij, gx, gy):
    """Fill the CSR list: nbr[k] = j, wij[k] = W(r_ij), (gx, gy)[k] = grad_i W_ij
    (the gradient with respect to the query point, i.e. dW/dr (r_i - r_j)/r)."""
    r2max = 4.0 * size * size
    for i in nb.prange(qx.size):
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        k = start[i]
        for cy in range(ay, by + 1):
            for cx in range(ax, bx + 1):
                cell = cx + ncx * cy
                for m in range(cell_start[cell], cell_start[cell + 1]):
                    j = order[m]
                    if j < jmax:
                        dx = qx[i] - x[j]
                        dy = qy[i] - y[j]
                        r2 = dx * dx + dy * dy
                        if r2 < r2max:
                            r = np.sqrt(r2)
                            nbr[k] = j
                            wij[k] = w(r, eps)
                            if r > 0.0:
                                d = dw_dr(r, eps) / r
                                gx[k] = d * dx
                                gy[k] = d * dy
                            else:
                                gx[k] = 0.0
                                gy[k] = 0.0
                            k += 1


class CellGrid:
    """Cells of size eps over the padded tank [x0, x1] x [y0, y1]."""

    def __init__(self, x0, y0, x1, y1, eps, n_particles):
        self.size = eps
        self.x0, self.y0 = x0, y0
        self.ncx = int(np.ceil((x1 - x0) / self.size)) + 1
        self.ncy = int(np.ceil((y1 - y0) / self.size)) + 1
        self.cell_start = np.zeros(self.ncx * self.ncy + 1, dtype=np.int64)
        self.order = np.empty(n_particles, dtype=np.int64)
        self._cells = np.empty(n_particles, dtype=np.int64)
        self._cursor = np.empty(self.ncx * self.ncy, dtype=np.int64)

    def bin(self, x, y):
        build_cells(x, y, self.x0, self.y0, self.size, self.ncx, self.ncy, self.cell_start,
                    self.order, self._cells, self._cursor)


class NeighbourList:
    """CSR neighbour list of a fixed set of query points, with reusable buffers
    (grown, outside the kernels, only when a denser configuration needs it)."""

    def __init__(self, n_query, eps, per_point=64):
        self.eps = eps
        self.counts = np.empty(n_query, dtype=np.int64)
        self.start = np.zeros(n_query + 1, dtype=np.int64)
        self._capacity = 0
        self._reserve(n_query * per_point)

    def _reserve(self, n):
        if n > self._capacity:
            self._capacity = int(n * 1.25) + 16
            self.nbr = np.empty(self._capacity, dtype=np.int64)
            self.w = np.empty(self._capacity)
            self.gx = np.empty(self._capacity)
            self.gy = np.empty(self._capacity)

    @property
    def pairs(self) -> int:
        return int(self.start[-1])

    def build(self, grid: CellGrid, qx, qy, x, y, jmax):
        """Neighbours j < jmax of the query points among the particles binned in grid."""
        g = grid
        count_neighbours(qx, qy, x, y, jmax, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start,
                         g.order, self.counts)
        np.cumsum(self.counts, out=self.start[1:])
        self._reserve(self.start[-1])
        fill_neighbours(qx, qy, x, y, jmax, self.eps, g.x0, g.y0, g.size, g.ncx, g.ncy,
                        g.cell_start, g.order, self.start, self.nbr, self.w, self.gx, self.gy)
        return self

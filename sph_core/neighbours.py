"""Neighbour lists from cell-linked lists built by counting sort.

Cells have the size of the smoothing length eps (half the support radius), so
a query scans 5 x 5 cells, 25 eps^2 instead of the 36 eps^2 of 3 x 3 cells of
2 eps: a third fewer candidates. `build_cells` sorts the particles of one grid
by cell (counting sort, O(N)), column by column: the cells of a column are one
contiguous range of the sorted order, so a query scans five ranges, and a
strip of STRIP columns is one range too. The fluid
and the (fixed) ghost particles live in two grids of the same geometry: the
ghost grid is sorted once, the fluid grid at every stage, and a query that
needs fluid neighbours only never touches a ghost. Each query point gets a
slot as large as its candidates (`count_candidates`, no distances), so one
pass (`fill_neighbours`) writes the particles within the support into
start[i]..end[i] (fluid neighbours first), with the pair's kernel value or
gradient precomputed: every physics kernel is one plain loop over that range.
The slots take about twice the memory of an exact (two-pass) list and save
its counting pass, a quarter of the list's time (benchmarks/pysph_compare.py).

A half list (`half`, the fluid's own list) keeps each fluid pair once, at
the particle further left (x_j > x_i, or x_j = x_i and j > i), and every
ghost pair: the pair terms of eq. II.1 are symmetric or antisymmetric in i
and j, so one evaluation serves both particles (sph_core.renormalization,
sph_core.forces). A strip of three columns (3 eps) is wider than the support
radius 2 eps by a cell (a cell index rounded at a cell edge cannot make a
pair skip a strip), so a pair reaches at most the next strip to the right, and
the strips of one parity can be summed in parallel without two threads ever
writing to one particle: the sums do not depend on the thread count."""

import numba as nb
import numpy as np

from sph_core.kernel import dw_dr_over_r, w

INDEX = np.int32   # neighbour indices (up to 2^31 particles)
PAIR = np.float32  # stored kernel values and gradients; every sum over pairs is in double
STRIP = 3          # cell columns per strip of the half lists' parallel sums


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
        cells[i] = cy + ncy * cx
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
def count_candidates(qx, qy, x0, y0, size, ncx, ncy, start_a, start_b, slots, counts):
    """counts[m] = particles of grids a and b in the 5 x 5 cells around query
    point slots[m] (m itself where slots is empty): an upper bound of its
    neighbours, from 10 subtractions."""
    for m in nb.prange(counts.size):
        i = slots[m] if slots.size else np.int64(m)
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        c = 0
        for cx in range(ax, bx + 1):
            lo, hi = ay + ncy * cx, by + 1 + ncy * cx
            c += start_a[hi] - start_a[lo] + start_b[hi] - start_b[lo]
        counts[m] = c


@nb.njit(cache=True, inline="always")
def _fill_in(i, qx, qy, x, y, eps, r2max, ax, bx, ay, by, ncy, cell_start, order, k, half, gradients,
             nbr, wij, gx, gy):
    for cx in range(ax, bx + 1):
        for m in range(cell_start[ay + ncy * cx], cell_start[by + 1 + ncy * cx]):
            j = order[m]
            dx = qx - x[j]
            if half and (dx > 0.0 or (dx == 0.0 and j <= i)):  # the pair is j's (or the particle itself)
                continue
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
                    slots, start, end, half, gradients, nbr, wij, gx, gy):
    """Fill the list of query point i = slots[m] (m where slots is empty) from
    start[m] on and set end[m]: nbr[k] = j and either wij[k] = W(r_ij) or
    (gx, gy)[k] = grad_i W_ij (the gradient with respect to the query point,
    (dW/dr)/r (r_i - r_j)), as `gradients` says; with `half`, query point i is
    particle i of grid a and keeps a pair of grid a only where it is the left
    one. Returns the number of particle-neighbour interactions the list
    serves (a half list's fluid pairs twice)."""
    r2max = 4.0 * size * size
    pairs = 0
    for m in nb.prange(end.size):
        i = slots[m] if slots.size else np.int64(m)
        ax, bx, ay, by = _cell_range(qx[i], qy[i], x0, y0, size, ncx, ncy)
        k = _fill_in(i, qx[i], qy[i], x, y, eps, r2max, ax, bx, ay, by, ncy, start_a, order_a, start[m],
                     half, gradients, nbr, wij, gx, gy)
        end[m] = _fill_in(i, qx[i], qy[i], x, y, eps, r2max, ax, bx, ay, by, ncy, start_b, order_b, k,
                          False, gradients, nbr, wij, gx, gy)
        pairs += (2 if half else 1) * (k - start[m]) + end[m] - k
    return pairs


class CellGrid:
    """Cells of size eps over the padded tank [x0, x1] x [y0, y1], holding
    n_particles particles; a grid binned with nothing is empty. After `bin`,
    strip s (cell columns STRIP s to STRIP (s + 1) - 1) holds order[strips[s]:strips[s + 1]];
    `schedule` lists the even strips, then the odd ones, each parity in an
    order that spreads neighbouring strips over the threads (a dam break's
    block fills a few strips at one end)."""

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
        self._strip_at = np.append(np.arange(0, self.ncx * self.ncy, STRIP * self.ncy), self.ncx * self.ncy)
        self.strips = self.cell_start[self._strip_at]
        n_strips = self._strip_at.size - 1
        spread = [p[np.argsort((np.arange(p.size) * 0.6180339887498949) % 1.0, kind="stable")]
                  for p in (np.arange(0, n_strips, 2), np.arange(1, n_strips, 2))]
        self.schedule = np.concatenate(spread)
        self.n_even = spread[0].size

    def bin(self, x, y, offset=0):
        """Sort the particles (x, y), known by their indices offset + i."""
        build_cells(x, y, offset, self.x0, self.y0, self.size, self.ncx, self.ncy, self.cell_start,
                    self.order, self._cells, self._cursor)
        self.strips = self.cell_start[self._strip_at]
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
    kernels only when a denser configuration needs it. A half list is kept in
    its grid's cell order: the neighbours of particle grid.order[m] are
    nbr[start[m]:end[m]], so the strip sums read it front to back."""

    def __init__(self, n_query, eps, gradients=False, half=False):
        self.eps = eps
        self.gradients = gradients
        self.half = half
        self.counts = np.empty(n_query, dtype=np.int64)
        self.start = np.zeros(n_query + 1, dtype=np.int64)
        self.end = np.zeros(n_query, dtype=np.int64)
        self.pairs = 0  # written by the last build
        self._all = np.empty(0, dtype=np.int64)  # no slot permutation: slot m is query point m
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
        of all of them by index. A half list's query points are the particles
        of `grid` (offset 0)."""
        g, h = grid, (more if more is not None else grid.empty())
        slots = g.order if self.half else self._all
        count_candidates(qx, qy, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, h.cell_start, slots, self.counts)
        np.cumsum(self.counts, out=self.start[1:])
        self._reserve(self.start[-1])
        self.pairs = fill_neighbours(qx, qy, x, y, self.eps, g.x0, g.y0, g.size, g.ncx, g.ncy, g.cell_start, g.order,
                                     h.cell_start, h.order, slots, self.start, self.end, self.half, self.gradients,
                                     self.nbr, self.w, self.gx, self.gy)
        return self

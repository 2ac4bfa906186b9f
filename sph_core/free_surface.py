"""Free-surface detection of Marrone et al. (2010).

lambda_i (smallest eigenvalue of the renormalization matrix) <= 0.2: surface;
> 0.75: interior; in between, the scan region decides: with the normal
n_i = -L_i sum_j grad_i W_ij V_j / |.| and T = r_i + eps n_i, particle i is at the
surface unless a neighbour j lies in the umbrella-shaped region
(|r_ji| >= sqrt(2) eps and |r_j - T| < eps) or (|r_ji| < sqrt(2) eps and the
angle between n_i and r_ji is below pi/4). Scalar loops over the cell blocks
(sph_core.blocks): it runs for output only."""

import numba as nb
import numpy as np

from sph_core.blocks import VOL, X, Y, row_run, rows_within
from sph_core.kernel import dw_dr_over_r

LAMBDA_SURFACE = 0.2
LAMBDA_INTERIOR = 0.75


@nb.njit(cache=True, parallel=True)
def detect_free_surface(C, order, A, B, start, x0, y0, hx, hy, ncx, ncy, eps, LAM, L11, L12, L21, L22, flag):
    """flag[i]: particle i is at the free surface (sph_core.blocks: C .. eps)."""
    for k in nb.prange(2 * A.size):
        a = A[k // 2] if k % 2 == 0 else B[k // 2]
        if k % 2 == 1 and a == A[k // 2]:  # a particle without a partner
            continue
        i = order[a]
        if LAM[i] <= LAMBDA_SURFACE:
            flag[i] = True
            continue
        if LAM[i] > LAMBDA_INTERIOR:
            flag[i] = False
            continue
        xi, yi = C[X, a], C[Y, a]
        top, bottom = rows_within(yi, eps, y0, hy, ncy)
        sx = 0.0
        sy = 0.0
        for row in range(top, bottom + 1):
            lo, hi = row_run(row, xi, yi, eps, start, x0, y0, hx, hy, ncx)
            for j in range(lo, hi):
                rx = C[X, j] - xi
                ry = C[Y, j] - yi
                d = dw_dr_over_r(np.sqrt(rx * rx + ry * ry), eps) * C[VOL, j]
                sx -= d * rx  # grad_i W_ij V_j
                sy -= d * ry
        nx = -(L11[i] * sx + L12[i] * sy)
        ny = -(L21[i] * sx + L22[i] * sy)
        norm = np.sqrt(nx * nx + ny * ny)
        if norm == 0.0:
            flag[i] = False
            continue
        nx /= norm
        ny /= norm
        tx = xi + eps * nx
        ty = yi + eps * ny
        surface = True
        for row in range(top, bottom + 1):
            lo, hi = row_run(row, xi, yi, eps, start, x0, y0, hx, hy, ncx)
            for j in range(lo, hi):
                rx = C[X, j] - xi
                ry = C[Y, j] - yi
                r = np.sqrt(rx * rx + ry * ry)
                if r == 0.0 or r >= 2.0 * eps:  # itself, or beyond the support
                    continue
                if r >= np.sqrt(2.0) * eps:
                    if (C[X, j] - tx) ** 2 + (C[Y, j] - ty) ** 2 < eps * eps:
                        surface = False
                elif nx * rx + ny * ry > r * np.cos(np.pi / 4):
                    surface = False
        flag[i] = surface

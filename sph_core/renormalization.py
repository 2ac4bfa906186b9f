"""Renormalized density gradient and the renormalization matrix (DESIGN section 5).

M_i = sum_j grad_i W_ij (x) (r_j - r_i) V_j, L_i = M_i^-1 (identity where M_i is
near-singular, at isolated particles), <grad rho>_i = L_i sum_j (rho_j - rho_i)
grad_i W_ij V_j. Written with grad W first so that <grad rho> is exact for a
linear density field (DESIGN writes the transpose; the two share eigenvalues).
lambda_i, the smallest eigenvalue of the symmetric part of M_i, is the
free-surface indicator of Marrone et al. (2010): ~1 inside, small at the surface.

Over the fluid's half list (sph_core.neighbours): with grad_j W_ji = -grad_i W_ij
and r_i - r_j = -(r_j - r_i), a fluid pair adds grad_i W_ij (x) (r_j - r_i) and
(rho_j - rho_i) grad_i W_ij to both particles, times V_j for i and V_i for j."""

import numba as nb
import numpy as np

SINGULAR = 0.05  # |det M| below this: no renormalization (isolated particles, splashes)


@nb.njit(cache=True, parallel=True)
def renormalize(nf, strips, schedule, n_even, order, start, end, nbr, gx, gy, X, Y, R, VOL, A,
                GX, GY, LAM, L11, L12, L21, L22):
    """Fill GX, GY (<grad rho>) and LAM (lambda) for the fluid particles i < nf,
    and keep L_i (L11.. L22) for the free-surface normal. The half list's
    strips (strips, schedule, n_even, order: neighbours.CellGrid) are summed
    even ones first, then odd ones; A (6, nf) holds the sums."""
    for i in nb.prange(nf):
        for c in range(6):
            A[c, i] = 0.0
    for lo, hi in ((0, n_even), (n_even, schedule.size)):
        for q in nb.prange(hi - lo):
            s = schedule[lo + q]
            for m in range(strips[s], strips[s + 1]):
                i = order[m]
                xi, yi, ri, vi = X[i], Y[i], R[i], VOL[i]
                m11 = m12 = m21 = m22 = sx = sy = 0.0
                for k in range(start[m], end[m]):
                    j = nbr[k]
                    rx = X[j] - xi
                    ry = Y[j] - yi
                    t11 = gx[k] * rx
                    t12 = gx[k] * ry
                    t21 = gy[k] * rx
                    t22 = gy[k] * ry
                    dr = R[j] - ri
                    vj = VOL[j]
                    m11 += t11 * vj
                    m12 += t12 * vj
                    m21 += t21 * vj
                    m22 += t22 * vj
                    sx += dr * gx[k] * vj
                    sy += dr * gy[k] * vj
                    if j < nf:
                        A[0, j] += t11 * vi
                        A[1, j] += t12 * vi
                        A[2, j] += t21 * vi
                        A[3, j] += t22 * vi
                        A[4, j] += dr * gx[k] * vi
                        A[5, j] += dr * gy[k] * vi
                A[0, i] += m11
                A[1, i] += m12
                A[2, i] += m21
                A[3, i] += m22
                A[4, i] += sx
                A[5, i] += sy
    for i in nb.prange(nf):
        m11, m12, m21, m22, sx, sy = A[0, i], A[1, i], A[2, i], A[3, i], A[4, i], A[5, i]
        det = m11 * m22 - m12 * m21
        if abs(det) > SINGULAR:
            a11, a12, a21, a22 = m22 / det, -m12 / det, -m21 / det, m11 / det
        else:
            a11, a12, a21, a22 = 1.0, 0.0, 0.0, 1.0
        L11[i], L12[i], L21[i], L22[i] = a11, a12, a21, a22
        GX[i] = a11 * sx + a12 * sy
        GY[i] = a21 * sx + a22 * sy
        # smallest eigenvalue of the symmetric part of M
        s12 = 0.5 * (m12 + m21)
        LAM[i] = 0.5 * (m11 + m22) - np.sqrt(0.25 * (m11 - m22) ** 2 + s12 * s12)

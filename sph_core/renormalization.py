"""Renormalized density gradient and the renormalization matrix (DESIGN section 5).

M_i = sum_j grad_i W_ij (x) (r_j - r_i) V_j, L_i = M_i^-1 (identity where M_i is
near-singular, at isolated particles), <grad rho>_i = L_i sum_j (rho_j - rho_i)
grad_i W_ij V_j. Written with grad W first so that <grad rho> is exact for a
linear density field (DESIGN writes the transpose; the two share eigenvalues).
lambda_i, the smallest eigenvalue of the symmetric part of M_i, is the
free-surface indicator of Marrone et al. (2010): ~1 inside, small at the surface."""

import numba as nb
import numpy as np

SINGULAR = 0.05  # |det M| below this: no renormalization (isolated particles, splashes)


@nb.njit(cache=True, parallel=True)
def renormalize(nf, start, end, nbr, gx, gy, X, Y, R, VOL, GX, GY, LAM, L11, L12, L21, L22):
    """Fill GX, GY (<grad rho>) and LAM (lambda) for the fluid particles i < nf,
    and keep L_i (L11.. L22) for the free-surface normal."""
    for i in nb.prange(nf):
        m11 = 0.0
        m12 = 0.0
        m21 = 0.0
        m22 = 0.0
        sx = 0.0
        sy = 0.0
        for k in range(start[i], end[i]):
            j = nbr[k]
            rx = X[j] - X[i]
            ry = Y[j] - Y[i]
            vx = gx[k] * VOL[j]
            vy = gy[k] * VOL[j]
            m11 += vx * rx
            m12 += vx * ry
            m21 += vy * rx
            m22 += vy * ry
            dr = R[j] - R[i]
            sx += dr * vx
            sy += dr * vy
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

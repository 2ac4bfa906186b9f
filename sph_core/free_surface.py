"""Free-surface detection of Marrone et al. (2010).

lambda_i (smallest eigenvalue of the renormalization matrix) <= 0.2: surface;
> 0.75: interior; in between, the scan region decides: with the normal
n_i = -L_i sum_j grad_i W_ij V_j / |.| and T = r_i + eps n_i, particle i is at the
surface unless a neighbour j lies in the umbrella-shaped region
(|r_ji| >= sqrt(2) eps and |r_j - T| < eps) or (|r_ji| < sqrt(2) eps and the
angle between n_i and r_ji is below pi/4)."""

import numba as nb
import numpy as np

LAMBDA_SURFACE = 0.2
LAMBDA_INTERIOR = 0.75


@nb.njit(cache=True, parallel=True)
def detect_free_surface(nf, start, end, nbr, gx, gy, X, Y, VOL, LAM, L11, L12, L21, L22, eps, flag):
    for i in nb.prange(nf):
        if LAM[i] <= LAMBDA_SURFACE:
            flag[i] = True
            continue
        if LAM[i] > LAMBDA_INTERIOR:
            flag[i] = False
            continue
        sx = 0.0
        sy = 0.0
        for k in range(start[i], end[i]):
            sx += gx[k] * VOL[nbr[k]]
            sy += gy[k] * VOL[nbr[k]]
        nx = -(L11[i] * sx + L12[i] * sy)
        ny = -(L21[i] * sx + L22[i] * sy)
        norm = np.sqrt(nx * nx + ny * ny)
        if norm == 0.0:
            flag[i] = False
            continue
        nx /= norm
        ny /= norm
        tx = X[i] + eps * nx
        ty = Y[i] + eps * ny
        surface = True
        for k in range(start[i], end[i]):
            j = nbr[k]
            if j == i:
                continue
            rx = X[j] - X[i]
            ry = Y[j] - Y[i]
            r = np.sqrt(rx * rx + ry * ry)
            if r >= np.sqrt(2.0) * eps:
                if (X[j] - tx) ** 2 + (Y[j] - ty) ** 2 < eps * eps:
                    surface = False
                    break
            elif nx * rx + ny * ry > r * np.cos(np.pi / 4):
                surface = False
                break
        flag[i] = surface

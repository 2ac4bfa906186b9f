"""Particle shifting of the delta-plus-SPH scheme (Sun et al. 2017, Comput.
Methods Appl. Mech. Engrg. 315, eq. 25-27), an option (`sph.shifting`): it
changes the paper's scheme.

    dr_i = -CFL Ma (2 eps)^2 sum_j [1 + R (W_ij/W(dx))^n] grad_i W_ij V_j,   R = 0.2, n = 4

(CFL and Ma = max|u|/c0 of the step: no shift in a liquid at rest; the
second term is the anti-clustering part that keeps pairs apart under
tension). Near the free surface (lambda_i < LAMBDA_NEAR, lambda the smallest
eigenvalue of the renormalization matrix, ~1 inside) only the component
tangent to the surface is kept, dr <- (I - n n) dr, with the normal
n = -L_i sum grad_i W_ij V_j / |.| of Marrone et al. (2010); splash particles
(lambda_i < LAMBDA_SPLASH) are not shifted. |dr_i| is capped at MAX_SHIFT dx
a step. The density follows the shift to first order, rho_i += <grad rho>_i.dr_i.

Tensile instability control (Sun et al. 2017, eq. 19): in the momentum
equation the pair pressure is p_j - p_i instead of p_j + p_i where p_i < 0
and i is inside the liquid (lambda_i >= LAMBDA_NEAR), which removes the
attraction that clumps particles under negative pressure (sph_core.forces)."""

import numba as nb
import numpy as np

from sph_core.blocks import BLOCK, VOL, X, Y, row_run, rows_within
from sph_core.kernel import w

R_ANTI, N_ANTI = 0.2, 4
LAMBDA_NEAR = 0.75    # below: the free-surface region (free_surface.LAMBDA_INTERIOR)
LAMBDA_SPLASH = 0.2   # below: detached particles (free_surface.LAMBDA_SURFACE), not shifted
MAX_SHIFT = 0.05      # of dx per step


@nb.njit(**BLOCK)
def shift_vectors(C, order, A, B, start, x0, y0, hx, hy, ncx, ncy, eps, g0, w0, LAM, L11, L12, L21, L22,
                  dx, cfl, mach, DRX, DRY):
    """Fill DRX, DRY [m] with the shift of each fluid particle from the cell
    blocks (sph_core.blocks: C .. eps; g0 = kernel.gradient_factor(eps), w0 =
    kernel.value_factor(eps)), one particle of a pair at a time."""
    inv_eps = 1.0 / eps
    inv_w_dx = 1.0 / w(dx, eps)
    k0 = cfl * mach * 4.0 * eps * eps
    cap = MAX_SHIFT * dx
    for k in nb.prange(2 * A.size):
        a = A[k // 2] if k % 2 == 0 else B[k // 2]
        if k % 2 == 1 and a == A[k // 2]:  # a particle without a partner
            continue
        i = order[a]
        xi, yi = C[X, a], C[Y, a]
        sx = sy = nx = ny = 0.0
        top, bottom = rows_within(yi, eps, y0, hy, ncy)
        for row in range(top, bottom + 1):
            lo, hi = row_run(row, xi, yi, eps, start, x0, y0, hx, hy, ncx)
            Xj, Yj, VOLj = C[X, lo:hi], C[Y, lo:hi], C[VOL, lo:hi]
            for s in range(hi - lo):  # views from 0: contiguous vector loads
                rx = Xj[s] - xi
                ry = Yj[s] - yi
                rq = np.sqrt(rx * rx + ry * ry) * inv_eps
                q = max(0.0, 1.0 - 0.5 * rq)
                d = g0 * q * q * q * VOLj[s]  # (dW/dr)/r V_j, zero beyond the support and for j = i
                vx = -d * rx                  # grad_i W_ij V_j
                vy = -d * ry
                wr = w0 * q * q * q * q * (2.0 * rq + 1.0) * inv_w_dx  # W_ij/W(dx)
                f = 1.0 + R_ANTI * wr ** N_ANTI
                sx += f * vx
                sy += f * vy
                nx += vx
                ny += vy
        dxi = -k0 * sx
        dyi = -k0 * sy
        lam = LAM[i]
        if lam < LAMBDA_SPLASH:
            dxi = 0.0
            dyi = 0.0
        elif lam < LAMBDA_NEAR:
            mx = -(L11[i] * nx + L12[i] * ny)
            my = -(L21[i] * nx + L22[i] * ny)
            norm = np.sqrt(mx * mx + my * my)
            if norm > 0.0:
                mx /= norm
                my /= norm
                dn = dxi * mx + dyi * my
                dxi -= dn * mx
                dyi -= dn * my
        mag = np.sqrt(dxi * dxi + dyi * dyi)
        if mag > cap:
            dxi *= cap / mag
            dyi *= cap / mag
        DRX[i] = dxi
        DRY[i] = dyi


@nb.njit(cache=True, parallel=True)
def apply_shift(s, DRX, DRY, GX, GY):
    """Move the particles of s = [x, y, u, v, rho] by (DRX, DRY), density to first order."""
    for i in nb.prange(s.shape[1]):
        s[0, i] += DRX[i]
        s[1, i] += DRY[i]
        s[4, i] += GX[i] * DRX[i] + GY[i] * DRY[i]

"""Right-hand side of the delta-SPH scheme for the fluid particles (paper eq. II.1):

  D rho_i/Dt = -rho_i sum_j (u_j - u_i).grad_i W_ij V_j + delta eps c0 sum_j psi_ij.grad_i W_ij V_j
  rho_i D u_i/Dt = -sum_j (p_j + p_i) grad_i W_ij V_j + rho_i f_i + alpha eps c0 rho0 sum_j pi_ij grad_i W_ij V_j

  psi_ij = 2 (rho_j - rho_i) r_ji/|r_ji|^2 - (<grad rho>_i + <grad rho>_j)   (density diffusion)
  pi_ij = (u_j - u_i).r_ji/|r_ji|^2                                           (artificial viscosity)

with r_ji = r_j - r_i and the sums over fluid and ghost neighbours."""

import numba as nb
import numpy as np

from sph_core.diffusion import psi_dot_grad
from sph_core.shifting import LAMBDA_NEAR
from sph_core.viscosity import pi_ij


@nb.njit(cache=True, parallel=True)
def fluid_rhs(nf, start, end, nbr, gx, gy, X, Y, U, V, R, P, VOL, GX, GY, FX, FY,
              delta, eps, c0, alpha, rho0, drho, du, dv, PW, tic, LAM):
    """Fill drho, du, dv of the fluid particles i < nf; FX, FY is the body force;
    PW weights the pair pressure of each neighbour (1 for fluid and mirror
    images, the wetness of a fixed ghost's mirror point, boundary.py), raised
    smoothly to 1 for a ghost that particle i approaches faster than 0.01 c0
    (walls resist impacts in full). With `tic`, tensile instability control
    (sph_core.shifting): p_j - p_i where p_i < 0 inside the liquid (LAM = lambda)."""
    kd = delta * eps * c0
    kv = alpha * eps * c0 * rho0
    for i in nb.prange(nf):
        div = 0.0
        dif = 0.0
        px = 0.0
        py = 0.0
        qx = 0.0
        qy = 0.0
        pi_sign = -1.0 if tic and P[i] < 0.0 and LAM[i] >= LAMBDA_NEAR else 1.0
        for k in range(start[i], end[i]):
            j = nbr[k]
            if j == i:
                continue
            rx = X[j] - X[i]
            ry = Y[j] - Y[i]
            r2 = rx * rx + ry * ry
            inv_r2 = 1.0 / r2
            wx = gx[k] * VOL[j]
            wy = gy[k] * VOL[j]
            ux = U[j] - U[i]
            uy = V[j] - V[i]
            div += ux * wx + uy * wy
            dif += psi_dot_grad(R[j] - R[i], rx, ry, inv_r2, GX[i] + GX[j], GY[i] + GY[j], wx, wy)
            pw = PW[j]
            if pw < 1.0:  # a ghost that i approaches resists with up to its full pressure
                approach = -(ux * rx + uy * ry) / (np.sqrt(r2) * 0.01 * c0)
                pw += (1.0 - pw) * min(1.0, max(0.0, approach))
            pij = (pi_sign * P[i] + P[j]) * pw
            px += pij * wx
            py += pij * wy
            vis = pi_ij(ux, uy, rx, ry, inv_r2)
            qx += vis * wx
            qy += vis * wy
        drho[i] = -R[i] * div + kd * dif
        du[i] = (-px + kv * qx) / R[i] + FX[i]
        dv[i] = (-py + kv * qy) / R[i] + FY[i]

"""Right-hand side of the delta-SPH scheme for the fluid particles (paper eq. II.1):

  D rho_i/Dt = -rho_i sum_j (u_j - u_i).grad_i W_ij V_j + delta eps c0 sum_j psi_ij.grad_i W_ij V_j
  rho_i D u_i/Dt = -sum_j (p_j + p_i) grad_i W_ij V_j + rho_i f_i + alpha eps c0 rho0 sum_j pi_ij grad_i W_ij V_j

  psi_ij = 2 (rho_j - rho_i) r_ji/|r_ji|^2 - (<grad rho>_i + <grad rho>_j)   (density diffusion)
  pi_ij = (u_j - u_i).r_ji/|r_ji|^2                                           (artificial viscosity)

with r_ji = r_j - r_i and the sums over fluid and ghost neighbours.

Over the fluid's half list (sph_core.neighbours) one evaluation serves both
particles of a fluid pair: with grad_j W_ji = -grad_i W_ij, the divergence
(u_j - u_i).grad_i W_ij, psi_ij (= psi_ji) and pi_ij (= pi_ji) are shared;
j receives the divergence term with V_i, the diffusion, pressure and
viscous terms with V_i and the opposite sign (the pair pressure with
p_j's own sign under tensile control)."""

import numba as nb
import numpy as np

from sph_core.diffusion import psi_dot_grad
from sph_core.shifting import LAMBDA_NEAR
from sph_core.viscosity import pi_ij


@nb.njit(cache=True, parallel=True)
def fluid_rhs(nf, strips, schedule, n_even, order, start, end, nbr, gx, gy, X, Y, U, V, R, P, VOL, GX, GY,
              FX, FY, delta, eps, c0, alpha, rho0, drho, du, dv, PW, tic, LAM, A):
    """Fill drho, du, dv of the fluid particles i < nf; FX, FY is the body force;
    PW weights the pair pressure of each ghost (the wetness of its mirror
    point, boundary.py), raised smoothly to 1 for a ghost that particle i
    approaches faster than 0.01 c0 (walls resist impacts in full). With
    `tic`, tensile instability control (sph_core.shifting): p_j - p_i where
    p_i < 0 inside the liquid (LAM = lambda). The half list's strips
    (renormalization.renormalize) are summed into A (6, nf): divergence,
    diffusion, pressure and viscous sums."""
    kd = delta * eps * c0
    kv = alpha * eps * c0 * rho0
    for i in nb.prange(nf):
        for c in range(6):
            A[c, i] = 0.0
    for lo, hi in ((0, n_even), (n_even, schedule.size)):
        for q in nb.prange(hi - lo):
            s = schedule[lo + q]
            for m in range(strips[s], strips[s + 1]):
                i = order[m]
                xi, yi, ui, vi, ri, voli = X[i], Y[i], U[i], V[i], R[i], VOL[i]
                pi = P[i] * (-1.0 if tic and P[i] < 0.0 and LAM[i] >= LAMBDA_NEAR else 1.0)
                div = dif = px = py = qx = qy = 0.0
                for k in range(start[m], end[m]):
                    j = nbr[k]
                    rx = X[j] - xi
                    ry = Y[j] - yi
                    r2 = rx * rx + ry * ry
                    inv_r2 = 1.0 / r2
                    g1 = gx[k]
                    g2 = gy[k]
                    ux = U[j] - ui
                    uy = V[j] - vi
                    dg = ux * g1 + uy * g2
                    pg = psi_dot_grad(R[j] - ri, rx, ry, inv_r2, GX[i] + GX[j], GY[i] + GY[j], g1, g2)
                    vis = pi_ij(ux, uy, rx, ry, inv_r2)
                    vj = VOL[j]
                    div += dg * vj
                    dif += pg * vj
                    qx += vis * g1 * vj
                    qy += vis * g2 * vj
                    if j < nf:
                        px += (pi + P[j]) * g1 * vj
                        py += (pi + P[j]) * g2 * vj
                        pj = P[j] * (-1.0 if tic and P[j] < 0.0 and LAM[j] >= LAMBDA_NEAR else 1.0)
                        A[0, j] += dg * voli
                        A[1, j] -= pg * voli
                        A[2, j] -= (pj + P[i]) * g1 * voli
                        A[3, j] -= (pj + P[i]) * g2 * voli
                        A[4, j] -= vis * g1 * voli
                        A[5, j] -= vis * g2 * voli
                    else:
                        pw = PW[j]
                        if pw < 1.0:  # a ghost that i approaches resists with up to its full pressure
                            approach = -(ux * rx + uy * ry) / (np.sqrt(r2) * 0.01 * c0)
                            pw += (1.0 - pw) * min(1.0, max(0.0, approach))
                        px += (pi + P[j]) * pw * g1 * vj
                        py += (pi + P[j]) * pw * g2 * vj
                A[0, i] += div
                A[1, i] += dif
                A[2, i] += px
                A[3, i] += py
                A[4, i] += qx
                A[5, i] += qy
    for i in nb.prange(nf):
        drho[i] = -R[i] * A[0, i] + kd * A[1, i]
        du[i] = (-A[2, i] + kv * A[4, i]) / R[i] + FX[i]
        dv[i] = (-A[3, i] + kv * A[5, i]) / R[i] + FY[i]

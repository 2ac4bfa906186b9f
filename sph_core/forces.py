"""Right-hand side of the delta-SPH scheme for the fluid particles (paper eq. II.1):

  D rho_i/Dt = -rho_i sum_j (u_j - u_i).grad_i W_ij V_j + delta eps c0 sum_j psi_ij.grad_i W_ij V_j
  rho_i D u_i/Dt = -sum_j (p_j + p_i) grad_i W_ij V_j + rho_i f_i + alpha eps c0 rho0 sum_j pi_ij grad_i W_ij V_j

  psi_ij = 2 (rho_j - rho_i) r_ji/|r_ji|^2 - (<grad rho>_i + <grad rho>_j)   (density diffusion)
  pi_ij = (u_j - u_i).r_ji/|r_ji|^2                                           (artificial viscosity)

with r_ji = r_j - r_i and the sums over fluid and wall neighbours, as SIMD
blocks over the cells (sph_core.blocks), but for the diffusion with fixed
ghosts: its sum runs over the fluid alone, so that no diffusive flux crosses
a wall (the density's Neumann condition). A ghost's density comes from the
MLS fit at its mirror point, a smoothed value that differs from the
particle's own wherever the flow is not hydrostatic; summed with the
ghosts, the diffusion would pull each particle near a wall towards it, a
sink and source of the wave's density (its energy) and of the liquid's
volume (docs/walls.md measures it). Mirror images carry their
source's density, and their fluxes cancel by symmetry: they stay in the sum."""

import numba as nb
import numpy as np

from sph_core.blocks import BLOCK, FLUID, GX, GY, P, PW, R, TINY, U, V, VOL, X, Y, add3, pair_run, rows_within
from sph_core.diffusion import psi_dot_grad
from sph_core.shifting import LAMBDA_NEAR
from sph_core.viscosity import pi_ij

APPROACH = 0.01  # of c0: a wall particle approached at this speed resists with its full pressure


@nb.njit(cache=True, inline="always")
def _pair_terms(rx, ry, ux, uy, drho, sgx, sgy, ppi, pw, wd, vol, ri, kd, kv, g0, inv_eps, inv_approach):
    """The terms of pair ij in D rho_i/Dt and in rho_i D u_i/Dt (less the body
    force), for r_ji = (rx, ry), u_j - u_i = (ux, uy), drho = rho_j - rho_i,
    (sgx, sgy) = <grad rho>_i + <grad rho>_j, ppi the pair pressure p_j +- p_i,
    pw the pressure weight of j, wd its weight in the diffusion (0 for a
    fixed ghost, else 1): the kernel gradient from the Wendland C2 kernel,
    zero beyond the support and for j = i."""
    r2 = rx * rx + ry * ry + TINY
    inv_r = 1.0 / np.sqrt(r2)
    inv_r2 = inv_r * inv_r
    q = max(0.0, 1.0 - 0.5 * r2 * inv_r * inv_eps)
    d = g0 * q * q * q * vol  # (dW/dr)/r V_j
    wx = -d * rx              # grad_i W_ij V_j
    wy = -d * ry
    continuity = -ri * (ux * wx + uy * wy) + wd * kd * psi_dot_grad(drho, rx, ry, inv_r2, sgx, sgy, wx, wy)
    approach = min(1.0, max(0.0, -(ux * rx + uy * ry) * inv_r * inv_approach))
    f = kv * pi_ij(ux, uy, rx, ry, inv_r2) - ppi * (pw + (1.0 - pw) * approach)
    return continuity, f * wx, f * wy


@nb.njit(cache=True, inline="always")
def _own(a, C, LAM, order, tic):
    """x, y, u, v, rho, <grad rho> and the pair-pressure sign times p of the particle in slot a."""
    p = C[P, a]
    sp = -p if tic and p < 0.0 and LAM[order[a]] >= LAMBDA_NEAR else p
    return C[X, a], C[Y, a], C[U, a], C[V, a], C[R, a], C[GX, a], C[GY, a], sp


@nb.njit(**BLOCK)
def fluid_rhs(C, order, A, B, start, x0, y0, hx, hy, ncx, ncy, eps, g0, FX, FY,
              delta, c0, alpha, rho0, drho, du, dv, tic, LAM, ghosts):
    """Fill drho, du, dv of the fluid particles from the cell blocks
    (sph_core.blocks: C .. eps, every row of C loaded; g0 =
    kernel.gradient_factor(eps)), the two particles of a pair A[k], B[k] in
    one pass; FX, FY is the body force. Row PW of C weights the pair
    pressure of each neighbour (1 for fluid and mirror images, the wetness of
    a fixed ghost's mirror point, boundary.py), raised smoothly to 1 for a
    wall particle that i approaches faster than APPROACH c0 (walls resist
    impacts in full; the raise is 0 for PW = 1). With `tic`, tensile
    instability control (sph_core.shifting): p_j - p_i where p_i < 0 inside
    the liquid (LAM = lambda). ghosts: the wall particles are fixed ghosts,
    left out of the diffusion (module docstring), else mirror images."""
    inv_eps = 1.0 / eps
    inv_approach = 1.0 / (APPROACH * c0)
    kd = delta * eps * c0
    kv = alpha * eps * c0 * rho0
    wall = 0.0 if ghosts else 1.0  # a wall particle's weight in the diffusion
    for k in nb.prange(A.size):
        a, b = A[k], B[k]
        xa, ya, ua, va, ra, gxa, gya, spa = _own(a, C, LAM, order, tic)
        xb, yb, ub, vb, rb, gxb, gyb, spb = _own(b, C, LAM, order, tic)
        sa = sb = (0.0, 0.0, 0.0)  # D rho/Dt and rho D u/Dt less the body force, of a and of b
        top = rows_within(min(ya, yb), eps, y0, hy, ncy)[0]
        bottom = rows_within(max(ya, yb), eps, y0, hy, ncy)[1]
        for row in range(top, bottom + 1):
            lo, hi = pair_run(row, xa, ya, xb, yb, eps, start, x0, y0, hx, hy, ncx)
            Xj, Yj, Uj, Vj, Rj, Pj = C[X, lo:hi], C[Y, lo:hi], C[U, lo:hi], C[V, lo:hi], C[R, lo:hi], C[P, lo:hi]
            VOLj, GXj, GYj, PWj, FLj = C[VOL, lo:hi], C[GX, lo:hi], C[GY, lo:hi], C[PW, lo:hi], C[FLUID, lo:hi]
            for s in range(hi - lo):  # views from 0: contiguous vector loads
                wd = FLj[s] + (1.0 - FLj[s]) * wall
                sa = add3(sa, _pair_terms(Xj[s] - xa, Yj[s] - ya, Uj[s] - ua, Vj[s] - va, Rj[s] - ra, gxa + GXj[s],
                                          gya + GYj[s], spa + Pj[s], PWj[s], wd, VOLj[s], ra, kd, kv, g0, inv_eps,
                                          inv_approach))
                sb = add3(sb, _pair_terms(Xj[s] - xb, Yj[s] - yb, Uj[s] - ub, Vj[s] - vb, Rj[s] - rb, gxb + GXj[s],
                                          gyb + GYj[s], spb + Pj[s], PWj[s], wd, VOLj[s], rb, kd, kv, g0, inv_eps,
                                          inv_approach))
        i, j = order[a], order[b]
        drho[i], du[i], dv[i] = sa[0], sa[1] / ra + FX[i], sa[2] / ra + FY[i]
        drho[j], du[j], dv[j] = sb[0], sb[1] / rb + FX[j], sb[2] / rb + FY[j]

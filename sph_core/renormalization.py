"""Renormalized density gradient and the renormalization matrix (DESIGN section 5).

M_i = sum_j grad_i W_ij (x) (r_j - r_i) V_j, L_i = M_i^-1 (identity where M_i is
near-singular, at isolated particles), <grad rho>_i = L_i sum_j (rho_j - rho_i)
grad_i W_ij V_j. Written with grad W first so that <grad rho> is exact for a
linear density field (DESIGN writes the transpose; the two share eigenvalues).
lambda_i, the smallest eigenvalue of the symmetric part of M_i, is the
free-surface indicator of Marrone et al. (2010): ~1 inside, small at the surface.

With fixed ghosts the gradient, which only the density diffusion uses, sums
over the fluid neighbours alone, with their own M_i (still exact for a linear
field: the renormalization corrects the truncated kernel), as the diffusion
does (sph_core.forces: no diffusive flux through a wall); M_i, L_i and
lambda_i keep every neighbour. With mirror particles both sums keep the
images, whose densities are their sources' (sph_core.mirror)."""

import numba as nb
import numpy as np

from sph_core.blocks import BLOCK, FLUID, GX, GY, R, VOL, X, Y, add6, pair_run, rows_within

SINGULAR = 0.05  # |det M| below this: no renormalization (isolated particles, splashes)


@nb.njit(cache=True, inline="always")
def _pair_terms(rx, ry, drho, vol, g0, inv_eps):
    """The terms of M_i (m11, m12, m21, m22) and of sum (rho_j - rho_i) grad_i W_ij V_j
    for r_ji = (rx, ry): (dW/dr)/r V_j from the Wendland C2 kernel, zero beyond the support."""
    q = max(0.0, 1.0 - 0.5 * np.sqrt(rx * rx + ry * ry) * inv_eps)
    d = g0 * q * q * q * vol
    vx = -d * rx  # grad_i W_ij V_j
    vy = -d * ry
    return vx * rx, vx * ry, vy * rx, vy * ry, drho * vx, drho * vy


@nb.njit(cache=True, inline="always")
def _scaled(w, t):
    """w t for a tuple of six terms."""
    return w * t[0], w * t[1], w * t[2], w * t[3], w * t[4], w * t[5]


@nb.njit(cache=True, inline="always")
def _inverse(m11, m12, m21, m22):
    """M^-1, or the identity where |det M| <= SINGULAR."""
    det = m11 * m22 - m12 * m21
    if abs(det) > SINGULAR:
        return m22 / det, -m12 / det, -m21 / det, m11 / det
    return 1.0, 0.0, 0.0, 1.0


@nb.njit(cache=True, inline="always")
def _finish(i, sums, own, F, LAM, L11, L12, L21, L22):
    """L_i and lambda_i from M_i of every neighbour (the first four of sums), <grad rho>_i from the
    gradient's own sums (own: its M_i and density sums) of particle i."""
    m11, m12, m21, m22 = sums[0], sums[1], sums[2], sums[3]
    a11, a12, a21, a22 = _inverse(m11, m12, m21, m22)
    L11[i], L12[i], L21[i], L22[i] = a11, a12, a21, a22
    b11, b12, b21, b22 = _inverse(own[0], own[1], own[2], own[3])
    F[GX, i] = b11 * own[4] + b12 * own[5]
    F[GY, i] = b21 * own[4] + b22 * own[5]
    s12 = 0.5 * (m12 + m21)  # smallest eigenvalue of the symmetric part of M
    LAM[i] = 0.5 * (m11 + m22) - np.sqrt(0.25 * (m11 - m22) ** 2 + s12 * s12)


@nb.njit(**BLOCK)
def renormalize(C, order, A, B, start, x0, y0, hx, hy, ncx, ncy, eps, g0, F, LAM, L11, L12, L21, L22, ghosts):
    """Fill F's rows GX, GY (<grad rho>) and LAM (lambda) of the fluid
    particles and keep L_i (L11.. L22) for the free-surface normal, from the
    cell blocks (sph_core.blocks: C .. eps; g0 = kernel.gradient_factor(eps)),
    the two particles of a pair A[k], B[k] in one pass over their candidates;
    ghosts: the wall particles are fixed ghosts (left out of the gradient,
    module docstring), else mirror images. Returns the pair terms evaluated."""
    inv_eps = 1.0 / eps
    wall = 0.0 if ghosts else 1.0  # a wall particle's weight in the gradient
    evaluated = 0
    for k in nb.prange(A.size):
        a, b = A[k], B[k]
        xa, ya, ra = C[X, a], C[Y, a], C[R, a]
        xb, yb, rb = C[X, b], C[Y, b], C[R, b]
        sa = sb = ga = gb = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # M_i and density sums: every neighbour, the gradient's
        top = rows_within(min(ya, yb), eps, y0, hy, ncy)[0]
        bottom = rows_within(max(ya, yb), eps, y0, hy, ncy)[1]
        for row in range(top, bottom + 1):
            lo, hi = pair_run(row, xa, ya, xb, yb, eps, start, x0, y0, hx, hy, ncx)
            Xj, Yj, Rj, Vj, FLj = C[X, lo:hi], C[Y, lo:hi], C[R, lo:hi], C[VOL, lo:hi], C[FLUID, lo:hi]
            evaluated += 2 * (hi - lo)
            for s in range(hi - lo):  # views from 0: contiguous vector loads
                wg = FLj[s] + (1.0 - FLj[s]) * wall
                ta = _pair_terms(Xj[s] - xa, Yj[s] - ya, Rj[s] - ra, Vj[s], g0, inv_eps)
                tb = _pair_terms(Xj[s] - xb, Yj[s] - yb, Rj[s] - rb, Vj[s], g0, inv_eps)
                sa, ga = add6(sa, ta), add6(ga, _scaled(wg, ta))
                sb, gb = add6(sb, tb), add6(gb, _scaled(wg, tb))
        _finish(order[a], sa, ga, F, LAM, L11, L12, L21, L22)
        _finish(order[b], sb, gb, F, LAM, L11, L12, L21, L22)
    return evaluated

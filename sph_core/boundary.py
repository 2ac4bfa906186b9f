"""Fixed ghost particles (Marrone et al. 2011; DESIGN section 5).

Each ghost takes its values from its mirror point inside the tank, where
pressure, its gradient and the velocity are interpolated from the fluid
particles by first-order moving least squares (Shepard's zeroth order where
the MLS matrix is ill-conditioned; zero pressure and velocity where the
mirror point is dry, i.e. its fluid fraction, the Shepard sum over kappa (the
kernel mass inside the tank there), is below 5%). The fitted pressure and
velocity are limited to the neighbours' range widened by its own width
(OVERSHOOT): where the mirror point lies off a sheet one or two particles
thick, the linear fit extrapolates across the sheet, and in the A/h = 3 case
it had put ghost pressures at 10x the neighbours' largest, the source of the
fast particles and the 20-60% density errors at the walls (docs/limitations.md).
A smooth field's legitimate extrapolation past the cloud is a fraction of its
range, so the limiter leaves still water and the standing wave as they were.
Ghosts keep the lattice volume everywhere, so the wall is present above the
free surface too (run-up sheets) in the continuity equation and the
viscosity. In the pressure term a ghost's pair pressure is weighted by the
wetness of its mirror point on the end walls and in the corners,
PW = clip((fraction - 0.2)/0.3, 0, 1) (bottom and roof ghosts keep full
weight: a thin sheet running over the bottom is carried by it; with the weight
there, the Martin & Moyce front ran 18% ahead instead of 11%). With full
weight on the end walls, the dry ghosts above
the surface complete the kernel of the surface particles on the wall side
only, and push them off the wall-surface corner (still water: the liquid sat
0.25 dx lower along the walls, -2.4% of h at h/dx = 10); with the weight, the
wall probe stays within 1% of h. Measured alternatives: a sharp switch at 50%
lets the surface creep up the walls, at 30% leaves a -1% offset; volumes
weighted by the fraction open the wall (particles leaked on a run-up). A
particle that approaches a ghost gets that ghost's full pressure back in
proportion to its approach speed over 0.01 c0 (forces.py): without this, the
Lobovsky dam break pushed a particle through the end wall at its impact.
  - free slip: the velocity component normal to the wall is reversed
    (both components in a corner), the tangential one kept;
  - Neumann dp/dn = rho f.n: p_ghost = p_mirror + rho_mirror f.(r_ghost - r_mirror).
The density diffusion leaves the ghosts out (no diffusive flux through a
wall, sph_core.forces), so a ghost needs no density gradient."""

import numba as nb
import numpy as np

from sph_core.blocks import BLOCK, FLUID, P, PW, R, U, V, VOL, X, Y, row_run, rows_within
from sph_core.eos import density

DRY = 0.05            # mirror points with a fluid fraction below 5% are dry
WET_FROM, WET_FULL = 0.2, 0.5  # pressure weight of a ghost: 0 below, 1 above these fractions
OVERSHOOT = 1.0       # MLS values stay within the neighbours' range widened by this fraction of it
MLS_CONDITION = 1e-3  # det(A)/(A00 A11 A22) below this: fall back to Shepard


@nb.njit(cache=True, inline="always")
def _det3(a00, a01, a02, a11, a12, a22):
    """Determinant of the symmetric 3x3 matrix [[a00, a01, a02], [., a11, a12], [., ., a22]]."""
    return a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (a01 * a12 - a11 * a02)


@nb.njit(cache=True, inline="always")
def _solve3(a00, a01, a02, a11, a12, a22, b0, b1, b2, det):
    """Solve the symmetric 3x3 system a x = b (det = det a) by Cramer's rule."""
    x0 = (b0 * (a11 * a22 - a12 * a12) - a01 * (b1 * a22 - a12 * b2) + a02 * (b1 * a12 - a11 * b2)) / det
    x1 = (a00 * (b1 * a22 - a12 * b2) - b0 * (a01 * a22 - a12 * a02) + a02 * (a01 * b2 - b1 * a02)) / det
    x2 = (a00 * (a11 * b2 - b1 * a12) - a01 * (a01 * b2 - b1 * a02) + b0 * (a01 * a12 - a11 * a02)) / det
    return x0, x1, x2


@nb.njit(cache=True, inline="always")
def _limit(value, lo, hi):
    """value clipped to [lo - OVERSHOOT (hi - lo), hi + OVERSHOOT (hi - lo)]."""
    spread = OVERSHOOT * (hi - lo)
    return min(max(value, lo - spread), hi + spread)


@nb.njit(**BLOCK)
def update_ghosts(C, fluid_before, start, x0, y0, hx, hy, ncx, ncy, eps, w0, nf, mx, my, flip_x, flip_y, kappa,
                  F, fxw, fyw, rho0, c0):
    """Set rows R, P, U, V and PW (pressure weight) of F for
    the ghosts (indices nf + k) from their mirror points (mx, my), whose
    fluid neighbours are read from the cell blocks (sph_core.blocks: C, the
    count of fluid slots before each slot, the geometry; the state rows
    loaded; row FLUID masks the walls out, a run of walls only is skipped; w0 =
    kernel.value_factor(eps)); kappa is the kernel mass inside the tank at
    each mirror point, (fxw, fyw) the body force at the wall point. MLS
    moments in scalars: no allocation per ghost. Returns the candidates evaluated."""
    inv_eps = 1.0 / eps
    r2max = 4.0 * eps * eps
    evaluated = 0
    for k in nb.prange(mx.size):
        xm, ym = mx[k], my[k]
        a00 = a01 = a02 = a11 = a12 = a22 = 0.0
        bp0 = bp1 = bp2 = bu0 = bu1 = bu2 = bv0 = bv1 = bv2 = 0.0
        p_lo = u_lo = v_lo = np.inf
        p_hi = u_hi = v_hi = -np.inf
        top, bottom = rows_within(ym, eps, y0, hy, ncy)
        for row in range(top, bottom + 1):
            lo, hi = row_run(row, xm, ym, eps, start, x0, y0, hx, hy, ncx)
            if fluid_before[hi] == fluid_before[lo]:  # walls only (the roof's ghosts, the bottom's first row)
                continue
            Xj, Yj, Uj, Vj, Pj = C[X, lo:hi], C[Y, lo:hi], C[U, lo:hi], C[V, lo:hi], C[P, lo:hi]
            VOLj, FLj = C[VOL, lo:hi], C[FLUID, lo:hi]
            evaluated += hi - lo
            for s in range(hi - lo):  # views from 0: contiguous vector loads
                dx = Xj[s] - xm
                dy = Yj[s] - ym
                rq = np.sqrt(dx * dx + dy * dy) * inv_eps
                q = max(0.0, 1.0 - 0.5 * rq)
                wv = w0 * q * q * q * q * (2.0 * rq + 1.0) * VOLj[s] * FLj[s]  # W V_j of fluid, zero beyond 2 eps
                a00 += wv
                a01 += wv * dx
                a02 += wv * dy
                a11 += wv * dx * dx
                a12 += wv * dx * dy
                a22 += wv * dy * dy
                bp0 += wv * Pj[s]
                bp1 += wv * Pj[s] * dx
                bp2 += wv * Pj[s] * dy
                bu0 += wv * Uj[s]
                bu1 += wv * Uj[s] * dx
                bu2 += wv * Uj[s] * dy
                bv0 += wv * Vj[s]
                bv1 += wv * Vj[s] * dx
                bv2 += wv * Vj[s] * dy
            for s in range(hi - lo):  # the range of the fluid neighbours: LLVM vectorizes no min/max of numba's
                dx = Xj[s] - xm
                dy = Yj[s] - ym
                near = FLj[s] > 0.0 and dx * dx + dy * dy < r2max
                p_lo, p_hi = min(p_lo, Pj[s] if near else np.inf), max(p_hi, Pj[s] if near else -np.inf)
                u_lo, u_hi = min(u_lo, Uj[s] if near else np.inf), max(u_hi, Uj[s] if near else -np.inf)
                v_lo, v_hi = min(v_lo, Vj[s] if near else np.inf), max(v_hi, Vj[s] if near else -np.inf)
        pm = 0.0
        um = 0.0
        vm = 0.0
        fraction = min(1.0, a00 / kappa[k])
        if fraction > DRY:
            det = _det3(a00, a01, a02, a11, a12, a22)
            if det > MLS_CONDITION * a00 * a11 * a22:
                pm, _, _ = _solve3(a00, a01, a02, a11, a12, a22, bp0, bp1, bp2, det)
                um, _, _ = _solve3(a00, a01, a02, a11, a12, a22, bu0, bu1, bu2, det)
                vm, _, _ = _solve3(a00, a01, a02, a11, a12, a22, bv0, bv1, bv2, det)
            else:
                pm = bp0 / a00
                um = bu0 / a00
                vm = bv0 / a00
            pm = _limit(pm, p_lo, p_hi)
            um = _limit(um, u_lo, u_hi)
            vm = _limit(vm, v_lo, v_hi)
        i = nf + k
        F[PW, i] = min(1.0, max(0.0, (fraction - WET_FROM) / (WET_FULL - WET_FROM))) if flip_x[k] else 1.0
        fx = fxw[k]
        fy = fyw[k]
        pm = max(pm, 0.0)  # no tension from extrapolation above the free surface
        rho_m = density(pm, rho0, c0)
        F[P, i] = pm + rho_m * (fx * (F[X, i] - xm) + fy * (F[Y, i] - ym))
        F[R, i] = density(F[P, i], rho0, c0)
        F[U, i] = -um if flip_x[k] else um
        F[V, i] = -vm if flip_y[k] else vm
    return evaluated


WALL_GUARD_RANGE = 0.25   # of dx: the guard acts closer to a wall than dx/4 (still water sits at dx/2)
WALL_GUARD_STRENGTH = 0.01  # of c0^2: stops a particle arriving at up to 0.08 c0; omega dt ~ 1 for RK4


@nb.njit(cache=True, parallel=True)
def add_wall_guard(nf, X, Y, L, H, dx, c0, du, dv):
    """Short-range wall repulsion, a safety net that the fixed-ghost scheme lacks
    (the Neumann ghosts carry no pressure jump, so a particle driven hard
    enough can slip through a wall). Acceleration away from each wall at
    distance d < d0 = dx/4: a = k (1 - d/d0)^2/d0, k = 0.01 c0^2 (the form of
    Monaghan's boundary forces; zero at d0, so particles on the still-water
    lattice, d >= dx/2, never feel it). Not part of eq. II.1: reported as such."""
    d0 = WALL_GUARD_RANGE * dx
    k = WALL_GUARD_STRENGTH * c0 * c0 / d0
    for i in nb.prange(nf):
        d = X[i]
        if d < d0:
            du[i] += k * (1.0 - d / d0) ** 2
        d = L - X[i]
        if d < d0:
            du[i] -= k * (1.0 - d / d0) ** 2
        d = Y[i]
        if d < d0:
            dv[i] += k * (1.0 - d / d0) ** 2
        d = H - Y[i]
        if d < d0:
            dv[i] -= k * (1.0 - d / d0) ** 2

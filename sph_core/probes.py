"""Wave probes and liquid loads (DESIGN section 5).

Probe: eta(x_p) is the height where the fluid fraction along the vertical line
x = x_p falls through 0.5 (first crossing from the bottom), minus h. The fluid
fraction is the Shepard sum of the fluid particles, sum_j W(r - r_j) V_j,
divided by kappa(r), the part of the kernel's mass that lies inside the tank:
kappa = 1 away from the walls, ~1/2 on a wall and ~1/4 in a corner. This is
the sum that ghost particles of a wet wall would complete, and it makes the
definition the same at every probe (x/L = 0.95, 0.99 and the wall itself) and
at every resolution. Samples every dx/4 along the line, linear interpolation
of the crossing.

Loads: the liquid acts on the tank with F = D sum_i m_i (f_i - Du_i/Dt) and the
moment about r0 M = D sum_i m_i (r_i - r0) x (f_i - Du_i/Dt) (momentum balance
of the fluid in the tank frame; m_i per unit breadth, D the breadth)."""

import numba as nb
import numpy as np

from sph_core.kernel import w

_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)


@nb.njit(cache=True)
def kernel_mass_inside(px, py, L, H, eps, glx, glw):
    """kappa: integral of W(|r - p|) over the tank [0, L] x [0, H] (Gauss-Legendre
    on the intersection of the tank with the support square)."""
    ax, bx = max(0.0, px - 2 * eps), min(L, px + 2 * eps)
    ay, by = max(0.0, py - 2 * eps), min(H, py + 2 * eps)
    if bx <= ax or by <= ay:
        return 0.0
    s = 0.0
    for i in range(glx.size):
        x = 0.5 * (ax + bx) + 0.5 * (bx - ax) * glx[i]
        for j in range(glx.size):
            y = 0.5 * (ay + by) + 0.5 * (by - ay) * glx[j]
            s += glw[i] * glw[j] * w(np.sqrt((x - px) ** 2 + (y - py) ** 2), eps)
    return s * 0.25 * (bx - ax) * (by - ay)


@nb.njit(cache=True, parallel=True)
def _kernel_mass_table(px, py, L, H, eps, glx, glw, out):
    for i in nb.prange(px.size):
        out[i] = kernel_mass_inside(px[i], py[i], L, H, eps, glx, glw)


def kernel_mass_table(px, py, L, H, eps):
    """kappa at each point (px, py) (fixed geometry: computed once)."""
    out = np.zeros(len(px))
    _kernel_mass_table(np.asarray(px, float), np.asarray(py, float), L, H, eps, _GL_X, _GL_W, out)
    return out


def probe_samples(x_probes, L, H, dx, eps):
    """Sample points of every probe line and their kappa."""
    ys = np.arange(0.0, H + 1e-12, dx / 4.0)
    qx = np.repeat(np.asarray(x_probes, dtype=float), ys.size)
    qy = np.tile(ys, len(x_probes))
    return qx, qy, kernel_mass_table(qx, qy, L, H, eps), ys.size


@nb.njit(cache=True)
def probe_elevations(start, end, wij, nbr, VOL, kappa, n_per_probe, dy, depth, out):
    """eta of each probe from the Shepard sums at its samples (list over the fluid)."""
    for p in range(out.size):
        prev = 1.0
        eta = -depth
        for s in range(n_per_probe):
            q = p * n_per_probe + s
            frac = 0.0
            for k in range(start[q], end[q]):
                frac += wij[k] * VOL[nbr[k]]
            frac = frac / kappa[q] if kappa[q] > 0.0 else 0.0
            if frac < 0.5:
                if s > 0:
                    eta = (s - 1 + (prev - 0.5) / (prev - frac)) * dy - depth
                break
            prev = frac
            if s == n_per_probe - 1:
                eta = s * dy - depth
        out[p] = eta


@nb.njit(cache=True)
def liquid_loads(x, y, mass, fx, fy, ax, ay, x0, y0, breadth):
    """(force_x, force_y, moment) on the tank [N, N, N m] from the fluid's momentum balance."""
    sx = 0.0
    sy = 0.0
    mz = 0.0
    for i in range(x.size):
        gx = mass[i] * (fx[i] - ax[i])
        gy = mass[i] * (fy[i] - ay[i])
        sx += gx
        sy += gy
        mz += (x[i] - x0) * gy - (y[i] - y0) * gx
    return sx * breadth, sy * breadth, mz * breadth

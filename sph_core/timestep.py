"""The largest stable step of the current state (Monaghan 1992, Annu. Rev.
Astron. Astrophys. 30; Morris et al. 1997 for the viscous limit; Marrone et
al. 2011 for delta-SPH):

    dt = min(cfl eps/(c0 + max|u|), 0.125 eps^2/nu_sph, 0.25 sqrt(eps/max|a|))

acoustic with the flow speed, viscous, and the acceleration (force) limit,
max|a| over the fluid particles' accelerations Du/Dt (body force included)."""

import math

import numba as nb
import numpy as np


@nb.njit(cache=True)
def stable_step(s, d, eps, c0, nu, cfl):
    """(dt [s], max|u| [m/s]) for s = [x, y, u, v, rho] and d = dS/dt of the fluid particles."""
    u2 = 0.0
    a2 = 0.0
    for i in range(s.shape[1]):
        u2 = max(u2, s[2, i] * s[2, i] + s[3, i] * s[3, i])
        a2 = max(a2, d[2, i] * d[2, i] + d[3, i] * d[3, i])
    dt = cfl * eps / (c0 + np.sqrt(u2))
    if nu > 0.0:
        dt = min(dt, 0.125 * eps * eps / nu)
    if a2 > 0.0:
        dt = min(dt, 0.25 * math.sqrt(eps / np.sqrt(a2)))
    return dt, np.sqrt(u2)


@nb.njit(cache=True)
def power(mass, s, fx, fy):
    """sum_i m_i f_i.u_i [W per metre of breadth]: the rate of work of the body force."""
    p = 0.0
    for i in range(mass.size):
        p += mass[i] * (fx[i] * s[2, i] + fy[i] * s[3, i])
    return p


@nb.njit(cache=True)
def internal_energy(mass, rho, rho0, c0):
    """sum_i m_i e(rho_i) [J per metre], e = int p/rho^2 drho = c0^2 (ln(rho/rho0) + rho0/rho - 1)
    for p = c0^2 (rho - rho0) (II.1): the energy stored by compression."""
    e = 0.0
    for i in range(mass.size):
        e += mass[i] * (np.log(rho[i] / rho0) + rho0 / rho[i] - 1.0)
    return e * c0 * c0

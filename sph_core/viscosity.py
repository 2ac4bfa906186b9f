"""Artificial viscosity of the delta-SPH scheme (Monaghan 2005; paper eq. II.1):
pi_ij = (u_j - u_i).(r_j - r_i)/|r_j - r_i|^2, with alpha = 8 nu_sph/(eps c0) in 2D."""

import numba as nb


@nb.njit(cache=True, inline="always")
def pi_ij(ux, uy, rx, ry, r2):
    return (ux * rx + uy * ry) / r2

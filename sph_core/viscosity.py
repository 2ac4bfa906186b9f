"""Artificial viscosity of the delta-SPH scheme (Monaghan 2005; paper eq. II.1):
pi_ij = (u_j - u_i).(r_j - r_i)/|r_j - r_i|^2, with alpha = 8 nu_sph/(eps c0) in 2D."""

import numba as nb


@nb.njit(cache=True, inline="always")
def pi_ij(ux, uy, rx, ry, inv_r2):
    """inv_r2 = 1/|r_j - r_i|^2 (one division per pair, shared with the diffusion term)."""
    return (ux * rx + uy * ry) * inv_r2

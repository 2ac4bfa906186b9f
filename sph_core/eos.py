"""Linear equation of state p = c0^2 (rho - rho0) (paper eq. II.1) and its inverse."""

import numba as nb


@nb.njit(cache=True, inline="always")
def pressure(rho, rho0, c0):
    return c0 * c0 * (rho - rho0)


@nb.njit(cache=True, inline="always")
def density(p, rho0, c0):
    return rho0 + p / (c0 * c0)

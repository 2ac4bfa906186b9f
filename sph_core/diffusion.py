"""Renormalized density diffusion of the delta-SPH scheme (Antuono et al. 2010;
paper eq. II.1): the pair term psi_ij . grad_i W_ij V_j, with
psi_ij = 2 (rho_j - rho_i) r_ji/|r_ji|^2 - (<grad rho>_i + <grad rho>_j).
For a linear density field with exact gradients it vanishes pair by pair."""

import numba as nb


@nb.njit(cache=True, inline="always")
def psi_dot_grad(drho, rx, ry, inv_r2, sgx, sgy, wx, wy):
    """psi_ij . (grad_i W_ij V_j) for drho = rho_j - rho_i, r_ji = (rx, ry),
    inv_r2 = 1/|r_ji|^2, (sgx, sgy) = <grad rho>_i + <grad rho>_j, (wx, wy) = grad_i W_ij V_j."""
    c = 2.0 * drho * inv_r2
    return (c * rx - sgx) * wx + (c * ry - sgy) * wy

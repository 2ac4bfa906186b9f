"""Right-hand side of the 2N modal ODEs (DESIGN section 4, from III.7 with
the expansions III.6 and III.8), with quadratic terms by direct O(N^2) sums:

  H_m' = -h m k U_m - (m k/2) sum_ij H_i U_j [d(i+j,m) + d(j-i,m) - d(i-j,m)]
  U_m' = [M_m F1 - F2 m k H_m - (m k/4) sum_ij U_i U_j [d(i+j,m) - d(|i-j|,m)]]
         / (1 + (m k h)^2/3) - beta_m U_m

State y = [H_1..H_N, U_1..U_N] in m and m/s; F1, F2 the uniform forcing [m/s^2].
"""

import numba as nb


@nb.njit(cache=True, nogil=True)
def quadratic_sums(H, U, conv_h, conv_u):
    """conv_h[m-1] = sum H_i U_j [d(i+j,m) + d(j-i,m) - d(i-j,m)],
    conv_u[m-1] = sum U_i U_j [d(i+j,m) - d(|i-j|,m)], over 1 <= i, j <= N."""
    n = H.size
    for m in range(1, n + 1):
        sh = 0.0
        su = 0.0
        for i in range(1, m):          # i + j = m
            sh += H[i - 1] * U[m - i - 1]
            su += U[i - 1] * U[m - i - 1]
        for i in range(1, n - m + 1):  # j - i = m and i - j = m
            sh += H[i - 1] * U[i + m - 1] - H[i + m - 1] * U[i - 1]
            su -= 2.0 * U[i - 1] * U[i + m - 1]
        conv_h[m - 1] = sh
        conv_u[m - 1] = su


@nb.njit(cache=True, nogil=True)
def rhs(y, F1, F2, h, mk, M, inv_inertia, beta, dydt, work):
    """Fill dydt with the time derivative of y under uniform forcing (F1, F2)."""
    n = mk.size
    H = y[:n]
    U = y[n:]
    conv_h = work[:n]
    conv_u = work[n:]
    quadratic_sums(H, U, conv_h, conv_u)
    for m in range(n):
        dydt[m] = -h * mk[m] * U[m] - 0.5 * mk[m] * conv_h[m]
        dydt[n + m] = (inv_inertia[m] * (M[m] * F1 - F2 * mk[m] * H[m] - 0.25 * mk[m] * conv_u[m])
                       - beta[m] * U[m])


@nb.njit(cache=True, nogil=True)
def rk4_step(y, dt, F1a, F2a, F1b, F2b, F1c, F2c, h, mk, M, inv_inertia, beta, scratch):
    """Classical 4th-order Runge-Kutta step of size dt in place, with the
    forcing at t (a), t + dt/2 (b) and t + dt (c); a held forcing passes the
    same values three times. scratch has shape (6, 2N)."""
    k1 = scratch[0]
    k2 = scratch[1]
    k3 = scratch[2]
    k4 = scratch[3]
    tmp = scratch[4]
    work = scratch[5]
    rhs(y, F1a, F2a, h, mk, M, inv_inertia, beta, k1, work)
    for i in range(y.size):
        tmp[i] = y[i] + 0.5 * dt * k1[i]
    rhs(tmp, F1b, F2b, h, mk, M, inv_inertia, beta, k2, work)
    for i in range(y.size):
        tmp[i] = y[i] + 0.5 * dt * k2[i]
    rhs(tmp, F1b, F2b, h, mk, M, inv_inertia, beta, k3, work)
    for i in range(y.size):
        tmp[i] = y[i] + dt * k3[i]
    rhs(tmp, F1c, F2c, h, mk, M, inv_inertia, beta, k4, work)
    for i in range(y.size):
        y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@nb.njit(cache=True, nogil=True)
def advance_held(y, dt, nsub, F1, F2, h, mk, M, inv_inertia, beta, scratch):
    """nsub RK4 steps of dt/nsub with the forcing held at (F1, F2)."""
    d = dt / nsub
    for _ in range(nsub):
        rk4_step(y, d, F1, F2, F1, F2, F1, F2, h, mk, M, inv_inertia, beta, scratch)

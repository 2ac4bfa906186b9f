"""Right-hand side of the 2N modal ODEs (DESIGN section 4, from III.7 with
the expansions III.6 and III.8), with the quadratic terms by direct O(N^2)
sums or pseudo-spectrally by FFT in O(N log N) (`quadratic_sums_fft`):

  H_m' = -h m k U_m - (m k/2) sum_ij H_i U_j [d(i+j,m) + d(j-i,m) - d(i-j,m)]
  U_m' = [M_m F1 - F2 m k H_m - (m k/4) sum_ij U_i U_j [d(i+j,m) - d(|i-j|,m)]]
         / (1 + (m k h)^2/3) - beta_m U_m

State y = [H_1..H_N, U_1..U_N] in m and m/s; F1, F2 the uniform forcing [m/s^2].
"""

import numba as nb
import numpy as np

from modal_core.fft import fft_inplace, fft_size, twiddles

FFT_FROM = 128  # modes: "auto" sums by FFT from here on (benchmarks/modal_sums.py: the costs cross at N = 105-122)


def sums_work(modes: int, sums: str = "auto") -> np.ndarray:
    """Work array of the quadratic sums, complex (3, Q): FFT buffers and
    twiddles, Q = fft_size(N); shape (3, 0) for the direct sums. sums is
    "direct", "fft" or "auto" (FFT from FFT_FROM modes)."""
    if sums == "direct" or (sums == "auto" and modes < FFT_FROM):
        return np.zeros((3, 0), dtype=np.complex128)
    q = fft_size(modes)
    fw = np.zeros((3, q), dtype=np.complex128)
    fw[2, : q // 2] = twiddles(q)
    return fw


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
def quadratic_sums_fft(H, U, conv_h, conv_u, fw):
    """The sums of quadratic_sums from the series on Q points theta_p = 2 pi p/Q:
    H_c = sum H_i cos(i theta), U_s = sum U_j sin(j theta); conv_h[m-1] is twice
    the sin(m theta) coefficient of H_c U_s, conv_u[m-1] minus twice the
    cos(m theta) coefficient of U_s^2 (product-to-sum identities). One inverse
    FFT of H + iU gives both series (real coefficients: conjugate symmetry),
    one forward FFT of H_c U_s + i U_s^2 both products. Exact to round-off for
    Q > 3N (fft.fft_size). fw: sums_work()."""
    n = H.size
    c = fw[0]
    z = fw[1]
    q = c.size
    tw = fw[2, : q // 2]
    c[:] = 0.0
    for i in range(n):
        c[i + 1] = H[i] + 1j * U[i]
    fft_inplace(c, tw, True)
    for p in range(q):
        a = c[p].real
        b = c[(q - p) % q].real
        hc = 0.5 * (a + b)
        us = 0.5 * (b - a)
        z[p] = hc * us + 1j * us * us
    fft_inplace(z, tw, False)
    for m in range(1, n + 1):
        conv_h[m - 1] = -2.0 * (z[m].imag - z[q - m].imag) / q
        conv_u[m - 1] = -2.0 * (z[m].imag + z[q - m].imag) / q


@nb.njit(cache=True, nogil=True)
def rhs(y, F1, F2, h, mk, M, inv_inertia, beta, dydt, work, fw):
    """Fill dydt with the time derivative of y under uniform forcing (F1, F2);
    work: 2N reals; fw: sums_work() (direct sums when empty)."""
    n = mk.size
    H = y[:n]
    U = y[n:]
    conv_h = work[:n]
    conv_u = work[n:]
    if fw.shape[1] > 0:
        quadratic_sums_fft(H, U, conv_h, conv_u, fw)
    else:
        quadratic_sums(H, U, conv_h, conv_u)
    for m in range(n):
        dydt[m] = -h * mk[m] * U[m] - 0.5 * mk[m] * conv_h[m]
        dydt[n + m] = (inv_inertia[m] * (M[m] * F1 - F2 * mk[m] * H[m] - 0.25 * mk[m] * conv_u[m])
                       - beta[m] * U[m])


@nb.njit(cache=True, nogil=True)
def rk4_step(y, dt, F1a, F2a, F1b, F2b, F1c, F2c, h, mk, M, inv_inertia, beta, scratch, fw):
    """Classical 4th-order Runge-Kutta step of size dt in place, with the
    forcing at t (a), t + dt/2 (b) and t + dt (c); a held forcing passes the
    same values three times. scratch has shape (6, 2N); fw: sums_work()."""
    k1 = scratch[0]
    k2 = scratch[1]
    k3 = scratch[2]
    k4 = scratch[3]
    tmp = scratch[4]
    work = scratch[5]
    rhs(y, F1a, F2a, h, mk, M, inv_inertia, beta, k1, work, fw)
    for i in range(y.size):
        tmp[i] = y[i] + 0.5 * dt * k1[i]
    rhs(tmp, F1b, F2b, h, mk, M, inv_inertia, beta, k2, work, fw)
    for i in range(y.size):
        tmp[i] = y[i] + 0.5 * dt * k2[i]
    rhs(tmp, F1b, F2b, h, mk, M, inv_inertia, beta, k3, work, fw)
    for i in range(y.size):
        tmp[i] = y[i] + dt * k3[i]
    rhs(tmp, F1c, F2c, h, mk, M, inv_inertia, beta, k4, work, fw)
    for i in range(y.size):
        y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@nb.njit(cache=True, nogil=True)
def advance_linear(y, dt, nsub, F1, F2, F1e, F2e, h, mk, M, inv_inertia, beta, scratch, fw):
    """nsub RK4 steps of dt/nsub with the forcing linear in time from (F1, F2)
    at the start to (F1e, F2e) at the end; held when both are the same (then
    bit for bit the held forcing: F + 0 s = F)."""
    d = dt / nsub
    for i in range(nsub):
        sa, sb, sc = i / nsub, (i + 0.5) / nsub, (i + 1.0) / nsub
        rk4_step(y, d, F1 + (F1e - F1) * sa, F2 + (F2e - F2) * sa, F1 + (F1e - F1) * sb, F2 + (F2e - F2) * sb,
                 F1 + (F1e - F1) * sc, F2 + (F2e - F2) * sc, h, mk, M, inv_inertia, beta, scratch, fw)

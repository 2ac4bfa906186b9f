"""Radix-2 complex FFT for the pseudo-spectral quadratic sums (numba has no
np.fft): iterative Cooley-Tukey with bit reversal (Press et al., Numerical
Recipes, 3rd ed., section 12.2), unnormalized in both directions:
forward X_m = sum_p x_p e^{-2 pi i m p/Q}, inverse x_p = sum_m X_m e^{+2 pi i m p/Q}."""

import numba as nb
import numpy as np


def fft_size(modes: int) -> int:
    """Q, the smallest power of two above 3N: the product of two series of
    degree N has degree 2N, and Q > 3N keeps its aliases (m - Q) off modes 1..N."""
    q = 2
    while q <= 3 * modes:
        q *= 2
    return q


def twiddles(q: int) -> np.ndarray:
    """e^{-2 pi i k/Q}, k < Q/2."""
    return np.exp(-2j * np.pi * np.arange(q // 2) / q)


@nb.njit(cache=True, nogil=True)
def fft_inplace(a, tw, inverse):
    """Transform a (complex, length Q = 2^p) in place; tw = twiddles(Q)."""
    n = a.size
    j = 0
    for i in range(1, n):  # bit-reversal permutation
        bit = n >> 1
        while j & bit:
            j ^= bit
            bit >>= 1
        j ^= bit
        if i < j:
            a[i], a[j] = a[j], a[i]
    size = 2
    while size <= n:
        half = size // 2
        step = n // size
        for s in range(0, n, size):
            for k in range(half):
                t = tw[k * step]
                if inverse:
                    t = t.conjugate()
                v = a[s + k + half] * t
                a[s + k + half] = a[s + k] - v
                a[s + k] += v
        size *= 2

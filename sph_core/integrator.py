"""Classical 4th-order Runge-Kutta for the particle state S = [x, y, u, v, rho]
(shape (5, n)); the right-hand side fills D = dS/dt in place. Preallocated
buffers: no allocation per step."""

import numba as nb
import numpy as np


@nb.njit(cache=True, parallel=True)
def _combine(out, s, a, k):
    """out = s + a k (elementwise over the (5, n) state)."""
    for c in range(s.shape[0]):
        for i in nb.prange(s.shape[1]):
            out[c, i] = s[c, i] + a * k[c, i]


@nb.njit(cache=True, parallel=True)
def _finish(s, h, k1, k2, k3, k4):
    for c in range(s.shape[0]):
        for i in nb.prange(s.shape[1]):
            s[c, i] += h / 6.0 * (k1[c, i] + 2.0 * k2[c, i] + 2.0 * k3[c, i] + k4[c, i])


class RK4:
    """Advances S by one step h with four evaluations of rhs(T, D); order 4."""

    order = 4

    def __init__(self, shape):
        self.k = np.zeros((4,) + tuple(shape))
        self.tmp = np.zeros(shape)

    def step(self, s, h, rhs):
        k1, k2, k3, k4 = self.k
        rhs(s, k1)
        _combine(self.tmp, s, 0.5 * h, k1)
        rhs(self.tmp, k2)
        _combine(self.tmp, s, 0.5 * h, k2)
        rhs(self.tmp, k3)
        _combine(self.tmp, s, h, k3)
        rhs(self.tmp, k4)
        _finish(s, h, k1, k2, k3, k4)

"""Classical 4th-order Runge-Kutta for the particle state S = [x, y, u, v, rho]
(shape (5, n)); the right-hand side fills D = dS/dt in place and returns the
rate of one auxiliary scalar (the power of the body force, for the energy
balance), which the step integrates with the same weights. Preallocated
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
    """Advances S by one step with four evaluations of rhs(T, D); order 4."""

    order = 4

    def __init__(self, shape):
        self.k = np.zeros((4,) + tuple(shape))
        self.tmp = np.zeros(shape)

    def step(self, s, h, rhs, size=None):
        """One step of length h, or of length size(k1) when `size` is given (a
        step sized by the state it starts from: k1 = dS/dt there). Returns
        (h, the increment of the auxiliary scalar)."""
        k1, k2, k3, k4 = self.k
        a1 = rhs(s, k1)
        if size is not None:
            h = size(k1)
        _combine(self.tmp, s, 0.5 * h, k1)
        a2 = rhs(self.tmp, k2)
        _combine(self.tmp, s, 0.5 * h, k2)
        a3 = rhs(self.tmp, k3)
        _combine(self.tmp, s, h, k3)
        a4 = rhs(self.tmp, k4)
        _finish(s, h, k1, k2, k3, k4)
        return h, h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)

"""Wendland C2 kernel in 2D with support radius 2 eps:
W(r) = 7/(4 pi eps^2) (1 - q/2)^4 (2 q + 1), q = r/eps  (Wendland 1995);
dW/dr = 7/(4 pi eps^3) (-5 q) (1 - q/2)^3, so (dW/dr)/r = -35/(4 pi eps^4) (1 - q/2)^3,
finite at r = 0 (the gradient (dW/dr) r_vec/r without a division)."""

import math

import numba as nb


def value_factor(eps: float) -> float:
    """7/(4 pi eps^2): W = factor (1 - q/2)^4 (2 q + 1), the factor that w applies
    and that the pair blocks (sph_core.blocks) take as an argument."""
    return 7.0 / (4.0 * math.pi * eps * eps)


def gradient_factor(eps: float) -> float:
    """-35/(4 pi eps^4): (dW/dr)/r = factor (1 - q/2)^3, as dw_dr_over_r, for the pair blocks."""
    return -35.0 / (4.0 * math.pi * eps ** 4)


@nb.njit(cache=True, inline="always")
def w(r, eps):
    q = r / eps
    if q >= 2.0:
        return 0.0
    a = 1.0 - 0.5 * q
    return 7.0 / (4.0 * math.pi * eps * eps) * a * a * a * a * (2.0 * q + 1.0)


@nb.njit(cache=True, inline="always")
def dw_dr_over_r(r, eps):
    q = r / eps
    if q >= 2.0:
        return 0.0
    a = 1.0 - 0.5 * q
    return -35.0 / (4.0 * math.pi * eps * eps * eps * eps) * a * a * a

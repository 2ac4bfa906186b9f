"""Polynomial ramp r(tau) = tau^3 (6 tau^2 - 15 tau + 10) (paper eq. III.10).

tau = (t - t0)/Td clipped to [0, 1]; r(0) = r'(0) = r''(0) = 0, r(1) = 1,
r'(1) = r''(1) = 0. A duration Td = 0 means no ramp (r = 1 at all times).
"""

import numba as nb


@nb.njit(cache=True)
def ramp(t, t0, duration):
    """Return (r, dr/dt, d2r/dt2) at time t [s] (eq. III.10)."""
    if duration <= 0.0:
        return 1.0, 0.0, 0.0
    tau = (t - t0) / duration
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    r = tau**3 * (6.0 * tau**2 - 15.0 * tau + 10.0)
    dr = 30.0 * tau**2 * (tau - 1.0) ** 2 / duration
    d2r = 60.0 * tau * (2.0 * tau - 1.0) * (tau - 1.0) / duration**2
    return r, dr, d2r

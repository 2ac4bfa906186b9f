"""Exact kinematics of the ramped tank motion (DESIGN section 2).

Each degree of freedom is q(t) = r(t) qhat(t), with qhat a harmonic or a
tabulated spline and r the ramp of eq. III.10; velocity and acceleration are
its exact derivatives by the product rule:
    q' = r' qhat + r qhat',   q'' = r'' qhat + 2 r' qhat' + r qhat''.

The hot path is `kinematics(t, params, breaks, coefs, out)`, a numba function
on flat arrays so that solvers can call it inside their own compiled loops.
"""

import numba as nb
import numpy as np
from scipy.interpolate import CubicSpline

from motion.config import MotionConfig
from motion.ramp import ramp

KINEMATICS_NAMES = (
    "sway", "sway_vel", "sway_acc",
    "heave", "heave_vel", "heave_acc",
    "roll", "roll_rate", "roll_acc",
)

# layout of the flat parameter vector
_N_PARAMS = 12
_T0, _TD, _USE_TABLE = 9, 10, 11


@nb.njit(cache=True)
def _harmonic(t, a, w, p):
    s = np.sin(w * t + p)
    c = np.cos(w * t + p)
    return a * s, a * w * c, -a * w * w * s


@nb.njit(cache=True)
def _spline(t, breaks, coefs, dof):
    """Value and two derivatives of a scipy-style piecewise cubic (c[k] multiplies dt^(3-k))."""
    n = breaks.size - 1
    i = np.searchsorted(breaks, t, side="right") - 1
    if i < 0:
        i = 0
    elif i > n - 1:
        i = n - 1
    d = t - breaks[i]
    c0, c1, c2, c3 = coefs[0, i, dof], coefs[1, i, dof], coefs[2, i, dof], coefs[3, i, dof]
    q = ((c0 * d + c1) * d + c2) * d + c3
    dq = (3.0 * c0 * d + 2.0 * c1) * d + c2
    d2q = 6.0 * c0 * d + 2.0 * c1
    return q, dq, d2q


@nb.njit(cache=True)
def kinematics(t, params, breaks, coefs, out):
    """Fill out[0:9] with the nine kinematics of DESIGN section 2 at time t [s]."""
    r, dr, d2r = ramp(t, params[_T0], params[_TD])
    for dof in range(3):
        if params[_USE_TABLE] != 0.0:
            q, dq, d2q = _spline(t, breaks, coefs, dof)
        else:
            q, dq, d2q = _harmonic(t, params[3 * dof], params[3 * dof + 1], params[3 * dof + 2])
        out[3 * dof] = r * q
        out[3 * dof + 1] = dr * q + r * dq
        out[3 * dof + 2] = d2r * q + 2.0 * dr * dq + r * d2q


def flat_params(config: MotionConfig):
    """Return (params, breaks, coefs): the flat arrays that `kinematics` reads."""
    params = np.zeros(_N_PARAMS)
    for dof, h in enumerate((config.sway, config.heave, config.roll)):
        if h is not None:
            params[3 * dof: 3 * dof + 3] = (h.amplitude, h.omega, h.phase)
    params[_T0] = config.ramp_start
    params[_TD] = config.ramp_duration
    if config.table is None:
        return params, np.zeros(2), np.zeros((4, 1, 3))
    tab = config.table
    spline = CubicSpline(tab.time, np.column_stack([tab.sway, tab.heave, tab.roll]), axis=0)
    params[_USE_TABLE] = 1.0
    return params, np.ascontiguousarray(spline.x), np.ascontiguousarray(spline.c)


class Motion:
    """Python face of the kinematics: `Motion(config)(t)` returns the nine values."""

    def __init__(self, config: MotionConfig):
        self.config = config
        self.params, self.breaks, self.coefs = flat_params(config)
        self.has_roll = config.has_roll
        self._out = np.zeros(9)

    def __call__(self, t: float) -> np.ndarray:
        kinematics(float(t), self.params, self.breaks, self.coefs, self._out)
        return self._out.copy()

    def sample(self, times) -> np.ndarray:
        """Kinematics at each time, shape (len(times), 9)."""
        return np.array([self(t) for t in np.asarray(times, dtype=float)])

"""Frequency sweeps (response amplitude operators) of the modal system.

Each frequency runs a whole number of forcing periods with the exact forcing
at the RK4 stages; the extremes of eta at the probes are taken over the last
`window` periods. With continuation ('up', 'down') every frequency starts from
the final state of the previous one, so that both branches of the
bifurcation can be followed; 'none' starts every point from rest."""

from dataclasses import dataclass, replace

import numba as nb
import numpy as np

from motion.kinematics import flat_params, kinematics
from motion.body_force import translational_force
from motion.config import MotionConfig
from modal_core.coefficients import ModalCoefficients
from modal_core.config import ModalConfig
from modal_core.observe import NOT_FINITE, VALID, validity_code
from modal_core.rhs import rk4_step


@nb.njit(cache=True, nogil=True)
def integrate_forced(y, t0, dt, nsteps, record_from, steps_per_check, params, breaks, mcoefs, g,
                     xprobe, h, length, k, mk, M, inv_inertia, beta, steepness_limit,
                     scratch, extremes):
    """RK4 from t0 over nsteps of dt with the exact forcing of the motion
    (params, breaks, mcoefs); extremes[p] = (max, min) of eta(xprobe[p]) over
    steps >= record_from. Returns the worst validity code met."""
    kin = np.zeros(9)
    worst = VALID
    n = mk.size
    for p in range(xprobe.size):
        extremes[p, 0] = -np.inf
        extremes[p, 1] = np.inf
    kinematics(t0, params, breaks, mcoefs, kin)
    F1a, F2a = translational_force(kin, g)
    for s in range(nsteps):
        t = t0 + s * dt
        kinematics(t + 0.5 * dt, params, breaks, mcoefs, kin)
        F1b, F2b = translational_force(kin, g)
        kinematics(t + dt, params, breaks, mcoefs, kin)
        F1c, F2c = translational_force(kin, g)
        rk4_step(y, dt, F1a, F2a, F1b, F2b, F1c, F2c, h, mk, M, inv_inertia, beta, scratch)
        F1a, F2a = F1c, F2c
        if s + 1 >= record_from:
            for p in range(xprobe.size):
                eta = 0.0
                for m in range(n):
                    eta += y[m] * np.cos((m + 1) * k * xprobe[p])
                extremes[p, 0] = max(extremes[p, 0], eta)
                extremes[p, 1] = min(extremes[p, 1], eta)
        if (s + 1) % steps_per_check == 0 or s + 1 == nsteps:
            code, _, _ = validity_code(y, h, k, length, steepness_limit, 4 * n + 1)
            worst = max(worst, code)
            if code == NOT_FINITE:
                return worst
    return worst


@dataclass(frozen=True)
class SweepPoint:
    omega_ratio: float
    direction: str
    extremes: np.ndarray  # (n_probes, 2): max, min [m]
    validity: int


def run_branch(config: ModalConfig, motion: MotionConfig, omega_r: float, ratios, direction: str,
               probes_x, n_periods=100, window=10, on_point=None):
    """Sweep the sway frequency over `ratios` (x omega_r) along one branch."""
    coefs = ModalCoefficients(config)
    dt_max = coefs.step()
    xprobe = np.asarray(probes_x, dtype=float)
    y = np.zeros(2 * config.modes)
    scratch = np.zeros((6, 2 * config.modes))
    ext = np.zeros((xprobe.size, 2))
    out = []
    for i, ratio in enumerate(ratios):
        omega = ratio * omega_r
        cold = direction == "none" or i == 0
        mot = replace(motion, sway=replace(motion.sway, omega=omega))
        if not cold:
            mot = replace(mot, ramp_duration=0.0)
        else:
            y[:] = 0.0
        params, breaks, mcoefs = flat_params(mot)
        period = 2.0 * np.pi / omega
        steps_per_period = int(np.ceil(period / dt_max))
        dt = period / steps_per_period
        nsteps = steps_per_period * n_periods
        code = integrate_forced(y, 0.0, dt, nsteps, nsteps - steps_per_period * window,
                                steps_per_period, params, breaks, mcoefs, config.g, xprobe,
                                config.depth, config.length, coefs.k, coefs.mk, coefs.M,
                                coefs.inv_inertia, coefs.beta, config.steepness_limit,
                                scratch, ext)
        point = SweepPoint(float(ratio), direction, ext.copy(), int(code))
        out.append(point)
        if on_point is not None:
            on_point(point)
        if code == NOT_FINITE:
            y[:] = 0.0
    return out

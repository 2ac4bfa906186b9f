"""Frequency sweeps (response amplitude operators) of the modal system: one
frequency at a time, a whole forcing period per call, with the exact forcing
at the RK4 stages. The sweep itself (continuation, steady state, scheduling)
is studies/rao.py; with continuation every frequency starts from the final
state of the previous one, so that both branches of the bifurcation appear."""


import numba as nb
import numpy as np

from motion.kinematics import flat_params, kinematics
from motion.body_force import translational_force
from motion.config import MotionConfig, sway_at
from modal_core.coefficients import ModalCoefficients
from modal_core.config import ModalConfig
from modal_core.observe import NOT_FINITE, VALID, validity_code
from modal_core.rhs import rk4_step, sums_work


@nb.njit(cache=True, nogil=True)
def integrate_forced(y, t0, dt, nsteps, record_from, steps_per_check, params, breaks, mcoefs, g,
                     xprobe, h, length, k, mk, M, inv_inertia, beta, steepness_limit,
                     scratch, fw, extremes, trace):
    """RK4 from t0 over nsteps of dt with the exact forcing of the motion
    (params, breaks, mcoefs); extremes[p] = (max, min) of eta(xprobe[p]) over
    steps >= record_from, and trace[p, s - record_from] = eta(xprobe[p]) after
    step s (where trace has room). Returns the worst validity code met."""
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
        rk4_step(y, dt, F1a, F2a, F1b, F2b, F1c, F2c, h, mk, M, inv_inertia, beta, scratch, fw)
        F1a, F2a = F1c, F2c
        if s + 1 >= record_from:
            for p in range(xprobe.size):
                eta = 0.0
                for m in range(n):
                    eta += y[m] * np.cos((m + 1) * k * xprobe[p])
                extremes[p, 0] = max(extremes[p, 0], eta)
                extremes[p, 1] = min(extremes[p, 1], eta)
                if s + 1 - record_from < trace.shape[1]:
                    trace[p, s + 1 - record_from] = eta
        if (s + 1) % steps_per_check == 0 or s + 1 == nsteps:
            code, _, _ = validity_code(y, h, k, length, steepness_limit, 4 * n + 1)
            worst = max(worst, code)
            if code == NOT_FINITE:
                return worst
    return worst


class ModalPeriods:
    """One frequency of a sweep: advances whole forcing periods of the sway at
    omega (exact forcing at the RK4 stages, dt = period / ceil(period/dt_auto)),
    from rest (with the scene's ramp) or from the state y0 of the previous
    frequency (no ramp). period() returns (extremes (n_probes, 2): max, min of
    eta [m] over that period, worst validity code); `trace` (n_probes, n)
    holds that period's eta after each of its n steps."""

    def __init__(self, config: ModalConfig, motion: MotionConfig, omega: float, probes_x, y0=None):
        self.config, self.coefs = config, ModalCoefficients(config)
        mot = sway_at(motion, omega, warm=y0 is not None)
        self.params, self.breaks, self.mcoefs = flat_params(mot)
        self.T = 2.0 * np.pi / omega
        self.n = int(np.ceil(self.T / self.coefs.step()))
        self.xprobe = np.asarray(probes_x, dtype=float)
        self.y = np.zeros(2 * config.modes) if y0 is None else np.array(y0["y"], dtype=float)
        self.scratch = np.zeros((6, 2 * config.modes))
        self.fw = sums_work(config.modes, config.sums)
        self.trace = np.zeros((self.xprobe.size, self.n))
        self.t = 0.0

    def period(self):
        c, k = self.config, self.coefs
        ext = np.zeros((self.xprobe.size, 2))
        code = integrate_forced(self.y, self.t, self.T / self.n, self.n, 0, self.n, self.params, self.breaks,
                                self.mcoefs, c.g, self.xprobe, c.depth, c.length, k.k, k.mk, k.M,
                                k.inv_inertia, k.beta, c.steepness_limit, self.scratch, self.fw, ext, self.trace)
        self.t += self.T
        return ext, int(code)

    def state(self) -> dict:
        return {"y": self.y.copy()}

"""One frequency of a sweep with the delta-SPH solver: whole forcing periods
of the sway at omega, from the settled layer (with the scene's ramp), from
the particle state of the previous frequency, or from a layer laid under
the modal system's wave at that frequency (no ramp for either), or from a
checkpoint of its own (resume: the motion, the time and the particles of a
whole period, so that it goes on bit for bit). The sweep itself
(continuation, steady state, scheduling) is studies/rao.py."""

import numpy as np

from motion import Motion
from motion.config import MotionConfig, sway_at
from sph_core.config import SPHConfig
from sph_core.solver import SPHFailure, SPHSolver

SAMPLES_PER_PERIOD = 40  # probe readings per period for the extremes (cf. 0.01 s at lr1's 3 s period: 300)


class SPHPeriods:
    """period() -> (extremes (n_probes, 2): max, min of eta [m] over the period,
    code 0, or 1 once the SPH run failed). The probes are read `samples` times
    a period, at equal intervals that the solver divides into its own steps
    (sized by the state); the kinematics are exact at each step's start.
    After each period, `trace` (n_probes, samples) holds its readings of eta
    [m] and `level` the period mean of the liquid's volume level [m]: its
    volume sum m_i / rho_i per unit breadth over L, minus the depth (a weakly
    compressible liquid whose density falls rises by that much everywhere)."""

    def __init__(self, cfg: SPHConfig, motion: MotionConfig, omega: float, probes_x, state0=None,
                 samples=SAMPLES_PER_PERIOD, wave=None, resume=None):
        self.warm = bool(resume["warm"]) if resume is not None else state0 is not None or wave is not None
        self.solver = SPHSolver(cfg if not (self.warm or resume is not None) else _no_settle(cfg), probes_x)
        if resume is not None:  # checkpoint(): the particles and the time of its last whole period
            self.solver.restore(resume["solver"])
        elif state0 is not None:
            self.solver.restore({**state0, "t": 0.0})
        elif wave is not None:  # (H, U): the modal system's state at the forcing phase of t = 0
            self.solver.lay_wave(*wave)
        self.motion = Motion(sway_at(motion, omega, self.warm))
        self.T = 2.0 * np.pi / omega
        self.samples = samples
        self.t = 0.0 if resume is None else float(resume["t"])
        self.failed = None
        self.trace = np.zeros((self.solver.probes_x.size, samples))
        self.level = 0.0

    def period(self):
        s, h = self.solver, self.T / self.samples
        ext = np.array([[-np.inf, np.inf]] * s.probes_x.size)
        if self.failed:
            return ext, 1
        level = 0.0
        try:
            for k in range(self.samples):
                s.advance(self.t + k * h, h, self.motion)
                eta = s.elevations()
                self.trace[:, k] = eta
                ext[:, 0] = np.maximum(ext[:, 0], eta)
                ext[:, 1] = np.minimum(ext[:, 1], eta)
                level += s.volume_level()
        except SPHFailure as exc:
            self.failed = str(exc)
            return ext, 1
        self.level = level / self.samples
        self.t += self.T
        return ext, 0

    def state(self) -> dict:
        return self.solver.state()

    def checkpoint(self) -> dict:
        """What resume= needs to go on from here: the solver's state, the
        period's time [s] and whether the motion started without its ramp."""
        return {"solver": self.solver.state(), "t": self.t, "warm": self.warm}


def _no_settle(cfg: SPHConfig) -> SPHConfig:
    from dataclasses import replace

    return replace(cfg, settle=0.0)

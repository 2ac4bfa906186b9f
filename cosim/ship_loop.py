"""The ship-tank loop in one process, step for step what cosim.master does
with ShipRoll and one solver FMU under Gauss-Seidel (ShipRoll steps first
with the tank moment of t_k held, then the solver with the ship's kinematics
at t_k+1; tests/test_ship.py checks that both give the same signals), for
the frequency sweeps of `slosh rao` on a scene with [ship], where the FMU
calls would cost more than the modal system itself.

ShipPeriods runs whole periods of the wave moment: n = ceil(T / comm_step)
communication steps of T/n per period, from rest (with the scene's ramp) or
from the state of the previous frequency (no ramp)."""

from dataclasses import replace
from functools import lru_cache

import numpy as np

from fmus.adapter import step_inputs
from motion.ship_roll import RollShip, RollState
from motion.still_liquid import liquid_roll_inertia
from scene.solvers import modal_config, modal_only, sph_config, sph_sound_speed


def roll_ship(scene, omega=None, warm=False) -> RollShip:
    """The RollShip of a scene with [ship] (fmus.parameters.ship_values: the
    same numbers ShipRoll gets), its wave frequency replaced by omega [rad/s]
    if given; a warm sweep point starts without the ramp."""
    from fmus.parameters import roll_ship as of_values, ship_values

    p = ship_values(scene)
    return of_values({**p, "wave_omega": p["wave_omega"] if omega is None else omega,
                      **({"ramp_start": 0.0, "ramp_duration": 0.0} if warm else {})})


def tank_solver(scene, probes_x):
    """The scene's solver object (modal or SPH) and a function giving eta at probes_x [m], or (None, None)."""
    if not scene.run.solvers:
        return None, None
    if scene.run.solvers[0] == "modal":
        from modal_core import ModalSolver

        s = ModalSolver(modal_config(scene))
        return s, lambda: s.elevation(probes_x)
    from sph_core.solver import SPHSolver

    s = SPHSolver(sph_config(scene, _exit_test(scene)), list(probes_x))
    return s, s.elevations


def modal_exit(scene):
    """(t [s], reason) where the modal tank on the scene's ship (ShipLoop,
    the ship's own wave frequency) first leaves its range, or None: the test
    of the SPH sound speed for a scene with [ship] (scene.solvers.sph_sound_speed)."""
    return _modal_exit(modal_only(scene))


def _exit_test(scene):
    """The modal-exit test of the scene's SPH sound speed: for a scene with
    [ship] its coupled modal run (modal_exit); None: the scene's own
    (scene.solvers.sph_sound_speed's default)."""
    return None if scene.ship is None else lambda: modal_exit(scene)


def sound_speed(scene):
    """(c0 [m/s], why) of the scene's SPH tank (scene.solvers.sph_sound_speed with _exit_test)."""
    return sph_sound_speed(scene, _exit_test(scene))


@lru_cache(maxsize=16)
def _modal_exit(modal):
    loop, h = ShipLoop(modal, roll_ship(modal)), modal.run.comm_step
    for k in range(int(np.ceil(modal.run.t_end / h - 1e-9))):
        loop.step(k * h, h)
        if not (v := loop.solver.validity()).ok:  # read at every communication point, as the master
            return float((k + 1) * h), v.reason
    return None


class ShipLoop:
    """ShipRoll and the scene's solver (if any) coupled as the master couples
    their FMUs (module docstring). `tank_moment` is what ShipRoll holds."""

    def __init__(self, scene, ship: RollShip, probes_x=()):
        self.ship = RollState(ship)
        self.solver, self._eta = tank_solver(scene, np.asarray(probes_x, dtype=float))
        self.split = scene.ship.coupling == "split"
        self.inertia = liquid_roll_inertia(**scene.liquid)
        self.tank_moment = 0.0
        # input modes as the master sets them under Gauss-Seidel (fmus.parameters.input_mode)
        self.modes = ("extrapolate", "interpolate") if scene.run.inputs == "linear" else ("hold", "hold")
        self._last = None  # (tank moment, kinematics, step) of the previous step

    def step(self, t: float, h: float) -> None:
        prev_m, prev_kin, prev_h = self._last or (None, None, 0.0)
        (m_start,), m_end = step_inputs(self.modes[0], [self.tank_moment], prev_m, h, prev_h)
        m_end = None if m_end is None else m_end[0]
        if not self.ship.advance(h, m_start, m_end):
            raise FloatingPointError(f"the roll diverged in the step from t = {t:g} s")
        kin = self.ship.kinematics(m_start if m_end is None else m_end)
        if self.solver is not None:
            self.solver.advance(t, h, *step_inputs(self.modes[1], kin, prev_kin, h, prev_h))
            moment = self.solver.loads()[2]
            self._last = ([self.tank_moment], kin, h)
            self.tank_moment = moment + self.inertia * kin[8] if self.split else moment

    def elevations(self) -> np.ndarray:
        return self._eta() if self._eta is not None else np.zeros(0)

    def state(self) -> dict:
        return {"phi": self.ship.phi, "rate": self.ship.rate, "tank_moment": self.tank_moment,
                "solver": None if self.solver is None else self.solver.state()}

    def restore(self, state: dict) -> None:
        """Continue from a state() of another frequency (time restarts at 0)."""
        self.ship.phi, self.ship.rate, self.tank_moment = state["phi"], state["rate"], state["tank_moment"]
        if self.solver is not None:
            self.solver.restore({**state["solver"], "t": 0.0})


class ShipPeriods:
    """One wave frequency of a ship sweep: period() -> (extremes (n_probes + 1, 2):
    max, min of eta [m] at each probe and, last, of the roll [rad] over the
    period; validity code: 0, or 1 once the solver left its range or failed).
    `trace` (n_probes + 1, n) holds the same values after each of the
    period's n communication steps."""

    def __init__(self, scene, omega: float, probes_x, state0=None, resume=None):
        self.warm = bool(resume["warm"]) if resume is not None else state0 is not None
        if (self.warm or resume is not None) and "sph" in scene.run.solvers:  # a warm SPH state needs no settling
            scene = replace(scene, sph=replace(scene.sph, settle=0.0))
        self.loop = ShipLoop(scene, roll_ship(scene, omega, self.warm), probes_x)
        if resume is not None or state0 is not None:  # checkpoint(), or the previous point's state
            self.loop.restore(state0 if resume is None else resume["loop"])
        self.T = 2.0 * np.pi / omega
        self.n = int(np.ceil(self.T / scene.run.comm_step - 1e-9))
        self.t, self.failed = 0.0 if resume is None else float(resume["t"]), False
        self.nprobes = len(probes_x) if self.loop.solver is not None else 0  # the ship alone: the roll only
        self.trace = np.zeros((self.nprobes + 1, self.n))

    def _valid(self) -> bool:
        s = self.loop.solver
        return s is None or not hasattr(s, "validity") or s.validity().ok

    def period(self):
        ext = np.array([[-np.inf, np.inf]] * (self.nprobes + 1))
        if self.failed:
            return ext, 1
        h = self.T / self.n
        try:
            for k in range(self.n):
                self.loop.step(self.t + k * h, h)
                values = np.append(self.loop.elevations(), self.loop.ship.phi)
                self.trace[:, k] = values
                ext[:, 0] = np.maximum(ext[:, 0], values)
                ext[:, 1] = np.minimum(ext[:, 1], values)
        except Exception:  # the solver failed (SPHFailure) or the roll diverged: the point ends here
            self.failed = True
            return ext, 1
        self.t += self.T
        if not self._valid():
            self.failed = True
            return ext, 1
        return ext, 0

    def state(self) -> dict:
        return self.loop.state()

    def checkpoint(self) -> dict:
        """What resume= needs to go on from here (as SPHPeriods.checkpoint)."""
        return {"loop": self.loop.state(), "t": self.t, "warm": self.warm}

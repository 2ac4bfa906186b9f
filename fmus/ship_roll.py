"""The ShipRoll FMU's model (issue 12, item 1): one-degree-of-freedom roll of
a ship without its tank liquid,

    (I + I_l) phi'' + b phi' + c phi = r(t) A sin(omega t + phase) + M_tank,

with the wave moment ramped by r(t) of eq. III.10 (as TankMotion), M_tank the
input `tank_moment` (counter-clockwise about the roll axis, DESIGN section 6,
held over a communication step) and I_l the frozen liquid's inertia moved to
the ship side (0 by default; then M_tank is the solvers' whole `moment`).
Outputs the nine kinematics of DESIGN section 2 (sway and heave zero), so
that it replaces TankMotion where the roll is computed. Integrated with RK4
in sub-steps of at most 1/200 of the shortest period (natural or forcing).
The master does not connect it yet."""

import math

from fmus import adapter
from fmus.parameters import KINEMATICS, SHIP_PARAMETERS
from motion.ramp import ramp


class ShipRollModel:
    """One-degree-of-freedom ship roll driven by a wave moment and the tank's moment"""

    PARAMETERS = SHIP_PARAMETERS
    STATE_ATTRS = ("_refusal", "_initialized", "_start", "_t", "_phi", "_rate")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.author, self.description = "slosh", self.__doc__
        self._refusal, self._initialized = None, False
        self._start, self._t, self._phi, self._rate = 0.0, 0.0, 0.0, 0.0
        adapter.register_parameters(self, SHIP_PARAMETERS)
        self.tank_moment = 0.0
        self.register_variable(self.API.variable(
            "real", "tank_moment", "input",
            description="liquid moment on the tank about the roll axis, counter-clockwise [N m] "
                        "(with liquid_inertia > 0: the moment less its frozen-liquid inertial part)"))
        adapter.register_kinematics(self, "output")
        self.API.finish(self)

    def _build(self):
        """The ship of the parameters (their errors: adapter.initialize)."""
        from scene import motion_from_dict, ship_from_dict

        p = adapter.parameter_values(self, SHIP_PARAMETERS)
        self._ship = ship_from_dict({
            "roll_inertia": p["roll_inertia"], "roll_damping": p["roll_damping"],
            "roll_stiffness": p["roll_stiffness"], "liquid_inertia": p["liquid_inertia"], "roll_axis": [0.0, 0.0],
            "wave_moment": {"amplitude": p["wave_amplitude"], "omega": p["wave_omega"], "phase": p["wave_phase"]}})
        motion_from_dict({"ramp": {"start": p["ramp_start"], "duration": p["ramp_duration"]}},  # the ramp's checks
                         omega_r=float("nan"), default_axis=(0.0, 0.0))
        self._t = self._start
        self._publish()

    def _acceleration(self, t, phi, rate):
        """phi'' [rad/s^2] of the equation of motion (module docstring), M_tank held."""
        s, w = self._ship, self._ship.wave_moment
        r = ramp(t, self.ramp_start, self.ramp_duration)[0]
        wave = r * w.amplitude * math.sin(w.omega * t + w.phase)
        return (wave + self.tank_moment - s.roll_damping * rate - s.roll_stiffness * phi) / (
            s.roll_inertia + s.liquid_inertia)

    def _publish(self):
        for name in KINEMATICS:
            setattr(self, name, 0.0)
        self.roll, self.roll_rate = self._phi, self._rate
        self.roll_acc = self._acceleration(self._t, self._phi, self._rate)

    def _step(self, t, dt):
        """RK4 from t to t + dt in n equal sub-steps."""
        s = self._ship
        fastest = max(math.sqrt(s.roll_stiffness / (s.roll_inertia + s.liquid_inertia)), s.wave_moment.omega)
        n = max(1, math.ceil(dt / (2 * math.pi / fastest / 200)))
        h, phi, rate = dt / n, self._phi, self._rate
        for i in range(n):
            ti = t + i * h
            k1p, k1v = rate, self._acceleration(ti, phi, rate)
            k2p, k2v = rate + 0.5 * h * k1v, self._acceleration(ti + 0.5 * h, phi + 0.5 * h * k1p, rate + 0.5 * h * k1v)
            k3p, k3v = rate + 0.5 * h * k2v, self._acceleration(ti + 0.5 * h, phi + 0.5 * h * k2p, rate + 0.5 * h * k2v)
            k4p, k4v = rate + h * k3v, self._acceleration(ti + h, phi + h * k3p, rate + h * k3v)
            phi += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
            rate += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if not (math.isfinite(phi) and math.isfinite(rate)):
            adapter.log_error(self, f"the roll diverged in the step from t = {t:g} s")
            return False
        self._t, self._phi, self._rate = t + dt, phi, rate
        self._publish()
        return True

    def do_step(self, current_time, step_size):
        if not math.isfinite(self.tank_moment):
            adapter.log_error(self, f"non-finite input tank_moment at t = {current_time:g} s; step refused")
            return False
        return adapter.guarded(self, "ShipRoll.do_step", self._step, current_time, step_size)

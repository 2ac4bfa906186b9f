"""The TankMotion FMU's model: the nine tank kinematics of DESIGN section 2
(sway, heave, roll; harmonic or tabulated, with the ramp of eq. III.10) as
outputs. An FMU class for FMI 2.0 or 3.0 is made of it by fmus.adapter.fmu_class
(the FMU scripts are written by fmus.bundle)."""

from fmus import adapter
from fmus.parameters import KINEMATICS, MOTION_PARAMETERS, motion_section


class TankMotionModel:
    """Tank kinematics (sway, heave, roll) with exact velocities and accelerations"""

    PARAMETERS = MOTION_PARAMETERS
    STATE_ATTRS = ("_refusal", "_initialized", "_start")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.author, self.description = "slosh", self.__doc__
        self._refusal = None
        self._initialized = False
        self._motion = None
        self._start = 0.0
        adapter.register_parameters(self, MOTION_PARAMETERS)
        adapter.register_kinematics(self, "output")
        self.API.finish(self)

    def _build(self):
        """The motion of the parameters (their errors: adapter.initialize)."""
        from motion import Motion
        from scene import motion_config, motion_from_dict

        values = adapter.parameter_values(self, MOTION_PARAMETERS)
        spec = motion_from_dict(motion_section(values), omega_r=float("nan"),
                                default_axis=(self.roll_axis_x, self.roll_axis_y))
        self._motion = Motion(motion_config(spec))
        self._publish(self._start)

    def _publish(self, t):
        for name, value in zip(KINEMATICS, self._motion(t)):
            setattr(self, name, float(value))

    def do_step(self, current_time, step_size):
        return adapter.guarded(self, "TankMotion.do_step", self._publish, current_time + step_size)

"""Tank kinematics: sway, heave and roll (sinusoidal or tabulated) with the
smooth polynomial ramp (paper eq. III.10), exact derivatives, and the body
force felt by the liquid in the tank frame (DESIGN section 3)."""

from motion.config import Harmonic, MotionConfig, MotionTable
from motion.kinematics import KINEMATICS_NAMES, Motion
from motion.body_force import G, body_force, body_force_at_axis, body_force_field, effective_gravity

__all__ = [
    "Harmonic",
    "MotionConfig",
    "MotionTable",
    "Motion",
    "KINEMATICS_NAMES",
    "body_force",
    "body_force_at_axis",
    "body_force_field",
    "effective_gravity",
    "G",
]

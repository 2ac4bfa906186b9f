"""Typed description of a tank motion. Ranges are checked by the scene
loader (scene), the one place where input is validated."""

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class Harmonic:
    """q(t) = amplitude sin(omega t + phase); amplitude in m (sway, heave)
    or rad (roll), omega in rad/s, phase in rad."""

    amplitude: float
    omega: float
    phase: float = 0.0


@dataclass(frozen=True)
class MotionTable:
    """Tabulated motion: time [s], sway x_T [m], heave y_T [m], roll theta [rad].

    Derivatives come from a C2 cubic spline through the samples
    (scipy.interpolate.CubicSpline, not-a-knot ends)."""

    time: np.ndarray
    sway: np.ndarray
    heave: np.ndarray
    roll: np.ndarray


@dataclass(frozen=True)
class MotionConfig:
    """Sway, heave, roll (each optional), roll axis (x0, y0) in the tank frame [m],
    ramp start and duration [s] (eq. III.10), or a table instead of harmonics."""

    sway: Optional[Harmonic] = None
    heave: Optional[Harmonic] = None
    roll: Optional[Harmonic] = None
    axis: tuple = (0.0, 0.0)
    ramp_start: float = 0.0
    ramp_duration: float = 0.0
    table: Optional[MotionTable] = field(default=None, compare=False)

    @property
    def has_roll(self) -> bool:
        if self.table is not None:
            return bool(np.any(self.table.roll != 0.0))
        return self.roll is not None and self.roll.amplitude != 0.0


def sway_at(config: MotionConfig, omega: float, warm: bool) -> MotionConfig:
    """The sway frequency of a sweep point: sway omega replaced; a warm point
    (continuing from the previous point's state) starts without its ramp."""
    from dataclasses import replace

    if config.sway is None:
        raise ValueError("a frequency sweep needs a sway motion")
    out = replace(config, sway=replace(config.sway, omega=omega))
    return replace(out, ramp_start=0.0, ramp_duration=0.0) if warm else out

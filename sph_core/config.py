"""Typed configuration of the SPH solver (ranges are checked by scene)."""

import math
from dataclasses import dataclass


MACH_MAX = 0.2  # flow speed / c0 of the default sound speed at a bore front (density errors ~ Mach^2 = 4%)


@dataclass(frozen=True)
class SPHConfig:
    """Tank L x H [m] (breadth D only scales the loads), filling depth h [m];
    nu_sph [m^2/s] the SPH viscosity (alpha = 8 nu_sph/(eps c0), II.1);
    resolution h/dx; eps_over_dx the smoothing length in particle spacings;
    cfl in dt = cfl eps/(c0 + max|u|) (sph_core.timestep); c0 [m/s] (0:
    10 sqrt(g_max h), paper II); g_max [m/s^2] the largest effective gravity
    of the scene; walls "ghosts" (fixed ghosts, sph_core.boundary) or
    "mirror" (mirror particles, sph_core.mirror); shifting: delta-plus-SPH
    shifting and tensile instability control (sph_core.shifting); the initial fluid
    region is a layer of depth h, or a block (width x height at the left wall);
    a layer may first settle at rest for `settle` seconds with its velocities
    damped, so that the discrete surface starts in equilibrium."""

    length: float
    height: float
    depth: float
    breadth: float = 1.0
    density: float = 1000.0
    nu_sph: float = 2.4e-4
    resolution: float = 10.0
    eps_over_dx: float = 2.0
    cfl: float = 1.5
    c0: float = 0.0
    g_max: float = 9.81
    delta: float = 0.1
    axis: tuple = (0.0, 0.0)
    with_roll: bool = False
    block_width: float = 0.0   # 0: a layer over the whole length
    block_height: float = 0.0
    settle: float = 0.0        # [s] of damped settling at rest before t = 0 (layers only)
    g: float = 9.81
    walls: str = "ghosts"
    shifting: bool = False

    @property
    def dx(self) -> float:
        h = self.block_height if self.block_width > 0.0 else self.depth
        return h / self.resolution

    @property
    def eps(self) -> float:
        return self.eps_over_dx * self.dx

    @property
    def sound_speed(self) -> float:
        """c0 = 10 sqrt(g_max h) (paper section II, after Madsen & Schaffer: ten
        times the largest long-wave celerity, i.e. Mach 0.2 for the 2 sqrt(g h)
        of a bore front or dam break) unless set."""
        if self.c0 > 0.0:
            return self.c0
        h = self.block_height if self.block_width > 0.0 else self.depth
        return 10.0 * math.sqrt(self.g_max * h)

    @property
    def alpha(self) -> float:
        """Artificial viscosity coefficient from nu_sph = alpha eps c0/8 (Monaghan 2005, 2D)."""
        return 8.0 * self.nu_sph / (self.eps * self.sound_speed)

    @property
    def time_step(self) -> float:
        """Largest step, of the liquid at rest: dt = min(cfl eps/c0,
        0.125 eps^2/nu_sph, 0.25 sqrt(eps/g_max)), acoustic, viscous and
        body-force limits (the run shortens it by the state, sph_core.timestep)."""
        dt = self.cfl * self.eps / self.sound_speed
        if self.nu_sph > 0.0:
            dt = min(dt, 0.125 * self.eps**2 / self.nu_sph)
        return min(dt, 0.25 * math.sqrt(self.eps / self.g_max))

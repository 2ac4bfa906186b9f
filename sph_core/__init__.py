"""2D delta-SPH solver for sloshing (paper eq. II.1; DESIGN section 5): weakly
compressible, renormalized density diffusion, artificial viscosity, fixed
ghost particles on the walls, free-surface detection, wave probes and wall
loads, in the tank frame. Pure numerics: no FMI, files or plots."""

from sph_core.threads import configure

configure()  # before any parallel kernel runs

from sph_core.config import SPHConfig  # noqa: E402
from sph_core.solver import SPHFailure, SPHSolver  # noqa: E402

__all__ = ["SPHConfig", "SPHSolver", "SPHFailure"]

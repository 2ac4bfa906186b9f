"""Boussinesq modal system for shallow-water sloshing (paper eqs. III.3-III.9,
Keulegan damping eq. II.2; DESIGN section 4). Pure numerics: no FMI, no files."""

from modal_core.config import ModalConfig
from modal_core.coefficients import ModalCoefficients, omega_boussinesq, omega_potential, keulegan_beta
from modal_core.solver import ModalSolver, solve_reference
from modal_core.observe import Validity

__all__ = [
    "ModalConfig",
    "ModalCoefficients",
    "ModalSolver",
    "Validity",
    "keulegan_beta",
    "omega_boussinesq",
    "omega_potential",
    "solve_reference",
]

"""Coefficients of the modal system, built once per configuration.

k = pi/L (III.6); M_m = -2((-1)^m - 1)/(m pi) (III.9); inertia
1 + (m k h)^2/3 from the dispersive term h^2/3 u_xxt (III.3); Keulegan
damping beta_m (II.2)."""

import numpy as np

from modal_core.config import ModalConfig


def keulegan_beta(m, length, breadth, depth, viscosity, g=9.81):
    """Keulegan damping of mode m [1/s] (paper eq. II.2):
    beta_m = sqrt(m k c nu/2) (2h + D)/(h D) + 4 nu m^2 k^2, c = sqrt(g h), k = pi/L."""
    m = np.asarray(m, dtype=float)
    k = np.pi / length
    c = np.sqrt(g * depth)
    return (np.sqrt(m * k * c * viscosity / 2.0) * (2.0 * depth + breadth) / (depth * breadth)
            + 4.0 * viscosity * m**2 * k**2)


def omega_boussinesq(m, length, depth, g=9.81):
    """Linear natural frequency of the modal system [rad/s] (DESIGN section 4):
    omega_m^2 = g h (m k)^2 / (1 + (m k h)^2/3)."""
    mk = np.asarray(m, dtype=float) * np.pi / length
    return np.sqrt(g * depth * mk**2 / (1.0 + (mk * depth) ** 2 / 3.0))


def omega_potential(m, length, depth, g=9.81):
    """Linear potential-flow natural frequency [rad/s]: omega_m^2 = g m k tanh(m k h)."""
    mk = np.asarray(m, dtype=float) * np.pi / length
    return np.sqrt(g * mk * np.tanh(mk * depth))


# Range of the modal system (each warning names what it compares):
DISPERSION_LIMIT = 0.01    # |omega_2 Boussinesq / potential - 1|: mode 2 is the first harmonic a resonant mode 1 feeds
BOUNDARY_LAYER_LIMIT = 0.1  # Stokes layer sqrt(2 nu/omega_1) over h: Keulegan's damping (II.2) assumes a thin layer


def range_warnings(length, breadth, depth, viscosity, g=9.81) -> list:
    """Why a tank and filling lie outside the range of the Boussinesq modal
    system (empty list: inside). Weak dispersion: the Boussinesq frequency of
    mode 2 within DISPERSION_LIMIT of potential flow; thin boundary layers:
    sqrt(2 nu/omega_1) below BOUNDARY_LAYER_LIMIT h."""
    out = []
    err2 = float(omega_boussinesq(2, length, depth, g) / omega_potential(2, length, depth, g) - 1.0)
    if abs(err2) > DISPERSION_LIMIT:
        out.append(f"h/L = {depth / length:.3g} is too deep for the Boussinesq model: its mode-2 frequency is "
                   f"{100 * err2:+.2g}% off potential flow (limit {100 * DISPERSION_LIMIT:g}%)")
    if viscosity > 0.0:
        delta = float(np.sqrt(2.0 * viscosity / omega_potential(1, length, depth, g)))
        if delta > BOUNDARY_LAYER_LIMIT * depth:
            out.append(f"h = {depth:.3g} m is too shallow for Keulegan's damping: the boundary layer "
                       f"sqrt(2 nu/omega_1) = {delta:.3g} m is {delta / depth:.2g} h (limit {BOUNDARY_LAYER_LIMIT:g} h)")
    return out


class ModalCoefficients:
    """Flat arrays read by the numba right-hand side (index n-1 holds mode n)."""

    def __init__(self, config: ModalConfig):
        n = np.arange(1, config.modes + 1, dtype=float)
        self.config = config
        self.n = n
        self.k = np.pi / config.length
        self.mk = n * self.k
        self.M = -2.0 * ((-1.0) ** n - 1.0) / (n * np.pi)  # III.9
        self.inv_inertia = 1.0 / (1.0 + (self.mk * config.depth) ** 2 / 3.0)
        self.beta = keulegan_beta(n, config.length, config.breadth, config.depth,
                                  config.viscosity, config.g)
        self.omega = omega_boussinesq(n, config.length, config.depth, config.g)

    def auto_step(self) -> float:
        """Default RK4 step [s]: 0.25/omega_N, i.e. 25 steps per period of the
        fastest mode (RK4 is stable to omega dt < 2.8; the Boussinesq dispersion
        bounds omega_N below sqrt(3 g/h) for any N)."""
        return 0.25 / self.omega[-1]

    def step(self) -> float:
        return self.config.dt if self.config.dt > 0.0 else self.auto_step()

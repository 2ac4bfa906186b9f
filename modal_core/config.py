"""Typed configuration of the modal solver (ranges are checked by scene)."""

from dataclasses import dataclass


@dataclass(frozen=True)
class ModalConfig:
    """Tank length L, breadth D, filling depth h [m]; kinematic viscosity nu
    [m^2/s] (Keulegan damping); density rho [kg/m^3] (loads only); N modes;
    solver step dt [s] (0: automatic, see ModalCoefficients.auto_step);
    roll axis (x0, y0) [m] for the moment; steepness limit of the validity
    monitor (max |d eta/dx|); quadratic sums "direct" (O(N^2)), "fft"
    (O(N log N)) or "auto" (the faster for N, rhs.FFT_FROM)."""

    length: float
    breadth: float
    depth: float
    viscosity: float = 1.0e-6
    density: float = 1000.0
    modes: int = 32
    dt: float = 0.0
    axis: tuple = (0.0, 0.0)
    steepness_limit: float = 1.0
    g: float = 9.81
    sums: str = "auto"

"""Initial particles and fixed ghost particles (Marrone et al. 2011).

Fluid particles sit on a lattice of spacing (dx_x, dx) with hydrostatic
density rho = rho0 + rho0 g (h - y)/c0^2 (p = c0^2 (rho - rho0), II.1) and
mass m = rho dx_x dx, fixed for the whole run.
Ghost particles continue the lattice outside each wall (bottom, both ends,
roof) over the kernel support 2 eps, and in the four corners; each carries its
mirror point inside the tank (reflection through the wall, through both walls
in a corner) and flags saying which velocity components the wall reverses."""

from dataclasses import dataclass

import numpy as np

from sph_core.config import SPHConfig


@dataclass
class Lattice:
    dx_x: float
    dx_y: float
    n_layers: int


def lattice(cfg: SPHConfig) -> Lattice:
    dx = cfg.dx
    nx = max(1, int(round(cfg.length / dx)))
    return Lattice(cfg.length / nx, dx, int(np.ceil(2.0 * cfg.eps / dx - 1e-9)))


def fluid_particles(cfg: SPHConfig, lat: Lattice):
    """Positions, densities and masses of the initial fluid (layer or block)."""
    width = cfg.block_width if cfg.block_width > 0.0 else cfg.length
    top = cfg.block_height if cfg.block_width > 0.0 else cfg.depth
    nx = int(round(width / lat.dx_x))
    ny = int(round(top / lat.dx_y))
    xs = (np.arange(nx) + 0.5) * lat.dx_x
    ys = (np.arange(ny) + 0.5) * (top / ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    x, y = X.ravel().copy(), Y.ravel().copy()
    rho = cfg.density * (1.0 + cfg.g * (top - y) / cfg.sound_speed**2)  # hydrostatic, p = c0^2 (rho - rho0)
    mass = rho * lat.dx_x * (top / ny)
    return x, y, rho, mass


def ghost_particles(cfg: SPHConfig, lat: Lattice):
    """Ghost positions, mirror points and reversal flags (flip_x, flip_y)."""
    L, H = cfg.length, cfg.height
    ny = max(1, int(round(H / lat.dx_y)))
    dy = H / ny
    nx = int(round(L / lat.dx_x))
    layers = np.arange(lat.n_layers) + 0.5
    xin = (np.arange(nx) + 0.5) * lat.dx_x
    yin = (np.arange(ny) + 0.5) * dy
    gx, gy, mx, my, fx, fy = [], [], [], [], [], []

    def add(x, y, mxv, myv, flip_x, flip_y):
        gx.append(x), gy.append(y), mx.append(mxv), my.append(myv)
        fx.append(np.full(x.size, flip_x)), fy.append(np.full(x.size, flip_y))

    for sign, wall in ((-1.0, 0.0), (1.0, H)):  # bottom, roof
        X, Y = np.meshgrid(xin, wall + sign * layers * dy, indexing="ij")
        add(X.ravel(), Y.ravel(), X.ravel(), 2 * wall - Y.ravel(), False, True)
    for sign, wall in ((-1.0, 0.0), (1.0, L)):  # left, right
        X, Y = np.meshgrid(wall + sign * layers * lat.dx_x, yin, indexing="ij")
        add(X.ravel(), Y.ravel(), 2 * wall - X.ravel(), Y.ravel(), True, False)
    for sx, wx in ((-1.0, 0.0), (1.0, L)):  # corners: mirrored through both walls
        for sy, wy in ((-1.0, 0.0), (1.0, H)):
            X, Y = np.meshgrid(wx + sx * layers * lat.dx_x, wy + sy * layers * dy, indexing="ij")
            add(X.ravel(), Y.ravel(), 2 * wx - X.ravel(), 2 * wy - Y.ravel(), True, True)
    cat = np.concatenate
    return (cat(gx), cat(gy), cat(mx), cat(my), cat(fx).astype(np.bool_), cat(fy).astype(np.bool_),
            lat.dx_x * dy)


def wave_particles(cfg: SPHConfig, lat: Lattice, H, U):
    """The layer's lattice laid under a long wave given by its modal amplitudes
    (DESIGN section 4, paper eq. III.3): eta(x) = sum_n H_n cos(n k x) and the
    depth-averaged velocity u(x) = sum_n U_n sin(n k x), k = pi/L. Each lattice
    column keeps its rows, spaced evenly over the local depth h + eta(x); u is
    uniform over the depth and v = -y du/dx (continuity, div u = 0, v = 0 at
    the bottom); density hydrostatic under the local surface, mass = rho x
    the particle's area, so each column carries the liquid above its width.
    Returns x, y, u, v, rho, mass (the lattice's order and count)."""
    H, U = np.asarray(H, float), np.asarray(U, float)
    h, L = cfg.depth, cfg.length
    nx = int(round(L / lat.dx_x))
    ny = int(round(h / lat.dx_y))
    xs = (np.arange(nx) + 0.5) * lat.dx_x
    nk = np.arange(1, H.size + 1) * np.pi / L
    eta = np.cos(np.outer(xs, nk)) @ H
    u = np.sin(np.outer(xs, nk)) @ U
    du_dx = np.cos(np.outer(xs, nk)) @ (nk * U)
    depth = h + eta
    if not np.all(depth > 2.0 * lat.dx_y):
        raise ValueError(f"the wave leaves less than two particle rows of depth (min h + eta = {depth.min():.4g} m)")
    dy = depth / ny
    Y = (np.arange(ny)[None, :] + 0.5) * dy[:, None]                     # (nx, ny), as fluid_particles
    rho = cfg.density * (1.0 + cfg.g * (depth[:, None] - Y) / cfg.sound_speed**2)
    X = np.repeat(xs[:, None], ny, axis=1)
    return (X.ravel(), Y.ravel(), np.repeat(u[:, None], ny, axis=1).ravel(), (-Y * du_dx[:, None]).ravel(),
            rho.ravel(), (rho * lat.dx_x * dy[:, None]).ravel())

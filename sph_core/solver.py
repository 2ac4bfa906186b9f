"""The delta-SPH solver: state, time stepping with held kinematics, and what a
co-simulation reads from it (probes, loads, diagnostics, snapshots).

Stage order of one right-hand side: (1) EOS and volumes of the fluid, (2) cell
list of the fluid (the ghosts' is sorted once: they are fixed in the tank
frame), (3) ghosts from their mirror points (MLS, free slip,
Neumann), (4) renormalization matrix and <grad rho>, (5) body force,
(6) continuity with density diffusion and momentum with viscosity, (7) the
short-range wall guard (boundary.add_wall_guard)."""

import numba as nb
import numpy as np

from motion.body_force import body_force
from sph_core.boundary import add_wall_guard, update_ghosts
from sph_core.config import SPHConfig
from sph_core.forces import fluid_rhs
from sph_core.free_surface import detect_free_surface
from sph_core.integrator import RK4
from sph_core.neighbours import CellGrid, NeighbourList
from sph_core.particles import fluid_particles, ghost_particles, lattice
from sph_core.probes import kernel_mass_table, liquid_loads, probe_elevations, probe_samples
from sph_core.renormalization import renormalize


class SPHFailure(RuntimeError):
    """The run cannot go on (particles outside the tank, non-finite state); the
    solver keeps the state it failed in for inspection."""


@nb.njit(cache=True, parallel=True)
def _load_fluid(s, mass, nf, rho0, c0, X, Y, U, V, R, P, VOL):
    for i in nb.prange(nf):
        X[i] = s[0, i]
        Y[i] = s[1, i]
        U[i] = s[2, i]
        V[i] = s[3, i]
        R[i] = s[4, i]
        P[i] = c0 * c0 * (s[4, i] - rho0)  # EOS, II.1
        VOL[i] = mass[i] / s[4, i]


@nb.njit(cache=True)
def _check_state(s, L, H):
    """(particles outside [0, L] x [0, H], index of the first, non-finite entries)."""
    outside = 0
    first = -1
    bad = 0
    for i in range(s.shape[1]):
        for c in range(5):
            if not np.isfinite(s[c, i]):
                bad += 1
        if not (0.0 <= s[0, i] <= L and 0.0 <= s[1, i] <= H):
            outside += 1
            if first < 0:
                first = i
    return outside, first, bad


@nb.njit(cache=True)
def shepard(start, end, nbr, wij, field, VOL, out):
    for q in range(out.size):
        num = 0.0
        den = 0.0
        for k in range(start[q], end[q]):
            wv = wij[k] * VOL[nbr[k]]
            num += field[nbr[k]] * wv
            den += wv
        out[q] = num / den if den > 0.0 else 0.0


class SPHSolver:
    def __init__(self, cfg: SPHConfig, probes_x=()):
        self.cfg = cfg
        self.lattice = lat = lattice(cfg)
        x, y, rho, self.mass = fluid_particles(cfg, lat)
        gx, gy, self.mx, self.my, self.flip_x, self.flip_y, vol_ghost = ghost_particles(cfg, lat)
        self.nf, self.ng = nf, ng = x.size, gx.size
        n = nf + ng
        self.S = np.zeros((5, nf))
        self.S[0], self.S[1], self.S[4] = x, y, rho
        self.D = np.zeros((5, nf))
        self.X, self.Y = np.zeros(n), np.zeros(n)
        self.X[nf:], self.Y[nf:] = gx, gy
        self.U, self.V, self.R, self.P = (np.zeros(n) for _ in range(4))
        self.VOL = np.full(n, vol_ghost)  # fluid entries are m/rho, set at every stage
        self.kappa_mirror = kernel_mass_table(self.mx, self.my, cfg.length, cfg.height, cfg.eps)
        self.GX, self.GY = np.zeros(n), np.zeros(n)
        self.PW = np.ones(n)  # pressure weight: 1 for fluid, mirror wetness for ghosts
        self.FX, self.FY = np.zeros(nf), np.zeros(nf)
        self.wall_x, self.wall_y = 0.5 * (gx + self.mx), 0.5 * (gy + self.my)
        self.FXW, self.FYW = np.zeros(ng), np.zeros(ng)
        self._zeros_g = np.zeros(ng)
        self.LAM, self.L11, self.L12, self.L21, self.L22 = (np.zeros(nf) for _ in range(5))
        pad = (lat.n_layers + 1) * lat.dx_y
        box = (-pad, -pad, cfg.length + pad, cfg.height + pad, cfg.eps)
        self.grid = CellGrid(*box, nf)                                  # fluid: sorted at every stage
        self.wall_grid = CellGrid(*box, ng).bin(gx, gy, offset=nf)     # ghosts: fixed in the tank frame
        self.nl_fluid = NeighbourList(nf, cfg.eps, gradients=True)
        self.nl_mirror = NeighbourList(ng, cfg.eps)
        self.probes_x = np.asarray(probes_x, dtype=float)
        self.qx, self.qy, self.kappa, self.n_per_probe = probe_samples(
            self.probes_x, cfg.length, cfg.height, lat.dx_y, cfg.eps)
        self.nl_probe = NeighbourList(self.qx.size, cfg.eps)
        self.c0 = cfg.sound_speed
        self.dt = cfg.time_step
        self.rk = RK4(self.S.shape)
        self.kin = np.zeros(9)
        self.t = 0.0
        self.steps = 0
        self.settle_steps = 0
        self.pairs = 0  # neighbour pairs evaluated, for throughput figures
        self._observed = -1  # step count at which stages (1)-(4) last ran on self.S
        self._set_wall_force()
        if cfg.settle > 0.0:
            self.settle(cfg.settle)
        self._potential0 = self._potential()

    def settle(self, duration: float) -> None:
        """Relax the initial layer at rest (gravity only) for `duration` seconds,
        damping the velocities with the time constant duration/10 and zeroing
        them at the end: the lattice's surface rows are not in discrete
        equilibrium (they start falling at ~0.16 g) and would otherwise carry
        a start-up transient into the run. Time and step count stay at 0."""
        n = max(1, int(np.ceil(duration / self.dt)))
        damp = np.exp(-self.dt / (duration / 10.0))
        for _ in range(n):
            self.rk.step(self.S, self.dt, self.rhs)
            self.S[2:4] *= damp
        self.S[2:4] = 0.0
        self.settle_steps = n
        self._observed = -1

    # --- right-hand side -------------------------------------------------
    def _set_wall_force(self):
        c = self.cfg
        body_force(self.kin, self.wall_x, self.wall_y, self._zeros_g, self._zeros_g, c.axis[0], c.axis[1],
                   c.g, c.with_roll, self.FXW, self.FYW)

    def _prepare(self, s):
        """Stages (1)-(4): fluid EOS, cells, ghosts, renormalization at state s."""
        c, nf = self.cfg, self.nf
        _load_fluid(s, self.mass, nf, c.density, self.c0, self.X, self.Y, self.U, self.V, self.R, self.P, self.VOL)
        self.grid.bin(s[0], s[1])
        m = self.nl_mirror.build(self.mx, self.my, self.X, self.Y, self.grid)
        update_ghosts(nf, self.mx, self.my, self.flip_x, self.flip_y, self.kappa_mirror, m.start, m.end, m.nbr, m.w,
                      self.X, self.Y, self.U, self.V, self.R, self.P, self.VOL, self.GX, self.GY, self.FXW, self.FYW,
                      c.density, self.c0, self.PW)
        f = self.nl_fluid.build(self.X[:nf], self.Y[:nf], self.X, self.Y, self.grid, self.wall_grid)
        renormalize(nf, f.start, f.end, f.nbr, f.gx, f.gy, self.X, self.Y, self.R, self.VOL, self.GX, self.GY,
                    self.LAM, self.L11, self.L12, self.L21, self.L22)
        self.pairs += m.pairs + 2 * f.pairs

    def rhs(self, s, d):
        """d = dS/dt at state s (stages (1)-(6))."""
        c, nf = self.cfg, self.nf
        self._prepare(s)
        body_force(self.kin, s[0], s[1], s[2], s[3], c.axis[0], c.axis[1], c.g, c.with_roll, self.FX, self.FY)
        f = self.nl_fluid
        fluid_rhs(nf, f.start, f.end, f.nbr, f.gx, f.gy, self.X, self.Y, self.U, self.V, self.R, self.P, self.VOL,
                  self.GX, self.GY, self.FX, self.FY, c.delta, c.eps, self.c0, c.alpha, c.density,
                  d[4], d[2], d[3], self.PW)
        add_wall_guard(nf, s[0], s[1], c.length, c.height, self.lattice.dx_y, self.c0, d[2], d[3])
        d[0, :] = s[2]
        d[1, :] = s[3]

    # --- time stepping ---------------------------------------------------
    def advance(self, t: float, dt: float, kin) -> None:
        """Advance from t to t + dt with the kinematics kin (at t) held, in
        n = ceil(dt/dt_sph) equal RK4 steps. Raises SPHFailure (state kept)."""
        self.kin[:] = kin
        self._set_wall_force()
        n = max(1, int(np.ceil(dt / self.dt - 1e-9)))
        h = dt / n
        for k in range(n):
            self.rk.step(self.S, h, self.rhs)
            self.steps += 1
            outside, first, bad = _check_state(self.S, self.cfg.length, self.cfg.height)
            if bad or outside:
                self.t = t + (k + 1) * h
                where = ("" if first < 0 else
                         f"; first particle {first} at ({self.S[0, first]:.5g}, {self.S[1, first]:.5g}) m")
                raise SPHFailure(f"at t = {self.t:.6g} s: {outside} particle(s) outside the tank, "
                                 f"{bad} non-finite value(s){where}")
        self.t = t + dt

    def state(self) -> dict:
        """The whole evolving state as copies: particle arrays S = [x, y, u, v,
        rho], held kinematics, time and counters. Everything else is rebuilt
        from these at each stage, so restore() makes later steps repeat bit for bit."""
        return {"S": self.S.copy(), "kin": self.kin.copy(), "t": self.t, "steps": self.steps,
                "settle_steps": self.settle_steps, "pairs": self.pairs}

    def restore(self, state: dict) -> None:
        if np.shape(state["S"]) != self.S.shape:
            raise ValueError(f"state holds {np.shape(state['S'])[1]} particles, this solver {self.nf}")
        self.S[:] = state["S"]
        self.kin[:] = state["kin"]
        self.t = float(state["t"])
        self.steps, self.settle_steps, self.pairs = (int(state[k]) for k in ("steps", "settle_steps", "pairs"))
        self._set_wall_force()
        self._observed = -1

    # --- observables -----------------------------------------------------
    def _observe(self):
        """Stages (1)-(4) on the current state, once per state: probes, pressures,
        loads and the free surface share them (S changes only in advance/settle)."""
        if self._observed != self.steps:
            self._prepare(self.S)
            self._observed = self.steps

    def elevations(self) -> np.ndarray:
        """eta [m] at the probes given at construction."""
        self._observe()
        q = self.nl_probe.build(self.qx, self.qy, self.X, self.Y, self.grid)
        out = np.zeros(self.probes_x.size)
        probe_elevations(q.start, q.end, q.w, q.nbr, self.VOL, self.kappa, self.n_per_probe,
                         self.lattice.dx_y / 4.0, self.cfg.depth, out)
        return out

    def pressures(self, px, py) -> np.ndarray:
        """Pressure [Pa] at points (px, py): Shepard interpolation of the fluid
        particles' pressures, sum p_j W V_j / sum W V_j (0 where no fluid is near)."""
        px, py = np.atleast_1d(np.asarray(px, float)), np.atleast_1d(np.asarray(py, float))
        self._observe()
        q = NeighbourList(px.size, self.cfg.eps).build(px, py, self.X, self.Y, self.grid)
        out = np.zeros(px.size)
        shepard(q.start, q.end, q.nbr, q.w, self.P, self.VOL, out)
        return out

    def loads(self):
        """(force_x [N], force_y [N], moment [N m]) of the liquid on the tank."""
        self.rhs(self.S, self.D)
        self._observed = self.steps
        c = self.cfg
        return liquid_loads(self.S[0], self.S[1], self.mass, self.FX, self.FY, self.D[2], self.D[3],
                            c.axis[0], c.axis[1], c.breadth)

    def free_surface(self) -> np.ndarray:
        """Free-surface flag of each fluid particle (Marrone et al. 2010)."""
        self._observe()
        f = self.nl_fluid
        flag = np.zeros(self.nf, dtype=np.bool_)
        detect_free_surface(self.nf, f.start, f.end, f.nbr, f.gx, f.gy, self.X, self.Y, self.VOL, self.LAM,
                            self.L11, self.L12, self.L21, self.L22, self.cfg.eps, flag)
        return flag

    def _potential(self) -> float:
        """Potential energy D sum m g y [J] of the liquid in the tank frame (gravity g only)."""
        return float(self.cfg.breadth * self.cfg.g * np.sum(self.mass * self.S[1]))

    def diagnostics(self) -> dict:
        s, c = self.S, self.cfg
        return {"particles": self.nf, "ghosts": self.ng, "dt": self.dt, "steps": self.steps,
                "rho_min": float(s[4].min()), "rho_max": float(s[4].max()),
                "kinetic_energy": float(0.5 * c.breadth * np.sum(self.mass * (s[2] ** 2 + s[3] ** 2))),
                "potential_energy": self._potential() - self._potential0,
                "mach": float(np.sqrt(np.max(s[2] ** 2 + s[3] ** 2)) / self.c0),  # WCSPH assumes < 0.1
                "mass": float(c.breadth * self.mass.sum())}

    def snapshot(self) -> dict:
        """Particle arrays for output: position, velocity, pressure, free-surface flag."""
        fs = self.free_surface()
        s = self.S
        return {"x": s[0].copy(), "y": s[1].copy(), "u": s[2].copy(), "v": s[3].copy(),
                "p": self.c0**2 * (s[4] - self.cfg.density), "free_surface": fs}

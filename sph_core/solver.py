"""The delta-SPH solver: state, time stepping with held kinematics, and what a
co-simulation reads from it (probes, loads, diagnostics, snapshots).

Stage order of one right-hand side: (1) EOS and volumes of the fluid, (2) the
mirror images of the fluid near the walls (sph_core.mirror), (3) the cells of
the fluid and wall particles and their fields gathered in cell order
(sph_core.blocks), (4) the fixed ghosts from their mirror points
(sph_core.boundary: MLS, free slip, Neumann), (5) renormalization matrix and
<grad rho> (and the images' gradients), (6) body force, (7) continuity with
density diffusion and momentum with viscosity, (8) with fixed ghosts only,
the short-range wall guard. Every sum over particle pairs runs in SIMD
blocks over the cells; the probes and gauges interpolate from a list over a
grid of the fluid alone, binned when they read.

Time stepping: RK4 with the step sized at its start by the state
(sph_core.timestep), the communication interval divided into equal steps so
that it ends exactly on it; after each step the wall safety net
(mirror.reflect_into_tank) puts back, and counts, any particle the step
carried through a wall."""

import numba as nb
import numpy as np

from motion.body_force import body_force
from sph_core.blocks import FIELDS, GHOST_ROWS, GRADIENT_ROWS, CellBlocks
from sph_core.boundary import add_wall_guard, update_ghosts
from sph_core.mirror import image_gradients, make_images, reflect_into_tank
from sph_core.config import SPHConfig
from sph_core.forces import fluid_rhs
from sph_core.free_surface import detect_free_surface
from sph_core.integrator import RK4
from sph_core.kernel import gradient_factor, value_factor
from sph_core.neighbours import CellGrid, NeighbourList
from sph_core.particles import fluid_particles, ghost_particles, lattice, wave_particles
from sph_core.probes import kernel_mass_table, liquid_loads, probe_elevations, probe_samples
from sph_core.renormalization import renormalize
from sph_core.shifting import apply_shift, shift_vectors
from sph_core.timestep import internal_energy, power, stable_step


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


GAUGE_WET = 0.1  # kernel mass sum W V below which a pressure gauge reads dry (0): a stray particle is no reading


@nb.njit(cache=True)
def gauge_pressures(qx, qy, start, end, nbr, wij, X, Y, P, R, VOL, FX, FY, out):
    """Pressure at the points q: the fluid's pressures carried to q by the
    hydrostatic gradient grad p = rho f (the Neumann condition of the ghosts,
    DESIGN section 4) and Shepard-normalized,
        p_q = sum_j (p_j + rho_j f_j . (x_q - x_j)) W_qj V_j / sum_j W_qj V_j,
    so that a gauge on a wall, whose kernel holds fluid on one side only,
    reads no offset of its fluid's centroid; 0 where sum_j W_qj V_j < GAUGE_WET."""
    for q in range(out.size):
        num = 0.0
        den = 0.0
        for k in range(start[q], end[q]):
            j = nbr[k]
            wv = wij[k] * VOL[j]
            num += (P[j] + R[j] * (FX[j] * (qx[q] - X[j]) + FY[j] * (qy[q] - Y[j]))) * wv
            den += wv
        out[q] = num / den if den >= GAUGE_WET else 0.0


def _kinematics_after(t, dt, kin, kin_end):
    """The kinematics `done` seconds into the interval [t, t + dt] of
    SPHSolver.advance: kin(t + done) for a callable kin, kin + (kin_end - kin)
    done/dt given kin_end, or None where kin is held over the interval."""
    if callable(kin):
        return lambda done: kin(t + done)
    if kin_end is None:
        return None
    start = np.array(kin, dtype=float)
    ramp = np.asarray(kin_end, dtype=float) - start
    return lambda done: start + ramp * (done / dt)


class SPHSolver:
    def __init__(self, cfg: SPHConfig, probes_x=(), sensors=()):
        """probes_x: x [m] of the wave probes (elevations()); sensors: (x, y)
        [m] of the pressure gauges, read at every SPH step (sensor_peaks())."""
        if cfg.walls not in ("mirror", "ghosts"):
            raise ValueError(f"walls must be 'mirror' or 'ghosts', got {cfg.walls!r}")
        self.cfg = cfg
        self.mirror = cfg.walls == "mirror"
        self.lattice = lat = lattice(cfg)
        x, y, rho, self.mass = fluid_particles(cfg, lat)
        self.nf = nf = x.size
        pad = (lat.n_layers + 1) * lat.dx_y
        box = (-pad, -pad, cfg.length + pad, cfg.height + pad, cfg.eps)
        if self.mirror:
            self.ng = ng = 3 * nf  # room for the images: at most three a particle (in a corner)
            self.ni = 0            # images in use, set at every stage
            self.src = np.zeros(nf + ng, dtype=np.int64)
            self.FLX, self.FLY = (np.zeros(nf + ng, dtype=np.bool_) for _ in range(2))
            self.FWX, self.FWY = np.zeros(nf + ng), np.zeros(nf + ng)
        else:
            gx, gy, self.mx, self.my, self.flip_x, self.flip_y, vol_ghost = ghost_particles(cfg, lat)
            self.ng = ng = gx.size
            self.kappa_mirror = kernel_mass_table(self.mx, self.my, cfg.length, cfg.height, cfg.eps)
            self.wall_x, self.wall_y = 0.5 * (gx + self.mx), 0.5 * (gy + self.my)
            self.FXW, self.FYW = np.zeros(ng), np.zeros(ng)
            self._zeros_g = np.zeros(ng)
        n = nf + ng
        self.S = np.zeros((5, nf))
        self.S[0], self.S[1], self.S[4] = x, y, rho
        self.D = np.zeros((5, nf))
        # particle fields, fluid then walls, as the rows of F (sph_core.blocks): VOL = m/rho, set at every
        # stage (fixed ghosts: the lattice volume); PW the pressure weight: 1 for fluid and images, mirror
        # wetness for fixed ghosts
        self.F = np.zeros((FIELDS, n))
        self.X, self.Y, self.U, self.V, self.R, self.P, self.VOL, self.GX, self.GY, self.PW, fluid = self.F
        self.PW[:] = 1.0
        fluid[:nf] = 1.0
        if not self.mirror:
            self.X[nf:], self.Y[nf:], self.VOL[nf:] = gx, gy, vol_ghost
        self.FX, self.FY = np.zeros(nf), np.zeros(nf)
        self.LAM, self.L11, self.L12, self.L21, self.L22 = (np.zeros(nf) for _ in range(5))
        self.DRX, self.DRY = np.zeros(nf), np.zeros(nf)  # particle shifts (sph.shifting)
        self.grid = CellGrid(*box, nf)     # the fluid, for probes and gauges: binned when they read
        self.blocks = CellBlocks(*box, n)  # fluid and walls, for the equations: binned at every stage
        self._binned = False
        self.g0, self.w0 = gradient_factor(cfg.eps), value_factor(cfg.eps)
        self.probes_x = np.asarray(probes_x, dtype=float)
        self.qx, self.qy, self.kappa, self.n_per_probe = probe_samples(
            self.probes_x, cfg.length, cfg.height, lat.dx_y, cfg.eps)
        self.nl_probe = NeighbourList(self.qx.size, cfg.eps)
        sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
        self.sx, self.sy = sensors[:, 0].copy(), sensors[:, 1].copy()
        self.nl_sensor = NeighbourList(self.sx.size, cfg.eps)
        self.peaks = np.zeros(self.sx.size)  # largest gauge pressures over the last advance [Pa]
        self.sensor_log = None  # a list to receive (t, pressures) at every SPH step's start, for benchmarks
        self.c0 = cfg.sound_speed
        self.dt = cfg.time_step  # the largest step (liquid at rest); each step is sized by the state
        self.rk = RK4(self.S.shape)
        self.kin = np.zeros(9)
        self.t = 0.0
        self.steps = 0
        self.settle_steps = 0
        self.pairs = 0         # neighbour pairs evaluated, for throughput figures
        self.dt_min = self.dt  # smallest step taken
        self.dt_last = self.dt
        self.reflections = 0   # uses of the wall safety net
        self.work = 0.0        # [J] work of the body force on the liquid since t = 0
        self._observed = -1  # step count at which stages (1)-(5) last ran on self.S
        self._set_wall_force()
        if cfg.settle > 0.0:
            self.settle(cfg.settle)
        self._potential0 = self._potential()
        self._energy0 = self._stored_energy()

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
            if self.mirror:
                reflect_into_tank(self.S, self.cfg.length, self.cfg.height)
            self.S[2:4] *= damp
        self.S[2:4] = 0.0
        self.settle_steps = n
        self._observed = -1

    def lay_wave(self, H, U) -> None:
        """Replace the layer by one under the long wave of modal amplitudes H
        (eta [m]) and U (depth-averaged u [m/s]) (particles.wave_particles), at
        t = 0 with zeroed counters: a sweep point that starts from the modal
        system's state. The particle count stays; the masses are the new layer's."""
        if self.cfg.block_width > 0.0:
            raise ValueError("a wave start needs a layer, not a block")
        x, y, u, v, rho, mass = wave_particles(self.cfg, self.lattice, H, U)
        self.S[:] = x, y, u, v, rho
        self.mass[:] = mass
        self.t, self.steps, self.settle_steps, self.work = 0.0, 0, 0, 0.0
        self._observed = -1
        self._potential0 = self._potential()
        self._energy0 = self._stored_energy()

    # --- right-hand side -------------------------------------------------
    def _set_wall_force(self):
        c = self.cfg
        if not self.mirror:  # the images take theirs at every stage
            body_force(self.kin, self.wall_x, self.wall_y, self._zeros_g, self._zeros_g, c.axis[0], c.axis[1],
                       c.g, c.with_roll, self.FXW, self.FYW)

    def _prepare(self, s):
        """Stages (1)-(5): fluid EOS, wall particles, cells, renormalization at state s."""
        c, nf = self.cfg, self.nf
        _load_fluid(s, self.mass, nf, c.density, self.c0, self.X, self.Y, self.U, self.V, self.R, self.P, self.VOL)
        self._binned = False  # the fluid grid (probes, gauges) is binned when they read
        if self.mirror:
            self.ni = make_images(nf, c.length, c.height, 2.0 * c.eps, self.X, self.Y, self.U, self.V, self.R,
                                  self.P, self.VOL, self.mass, self.kin, c.axis[0], c.axis[1], c.g,
                                  c.with_roll, c.density, self.c0, self.src, self.FLX, self.FLY, self.FWX, self.FWY)
        b = self.blocks.load(self.F, nf, self.ni if self.mirror else self.ng)
        if not self.mirror:
            self.pairs += update_ghosts(b.C, b.fluid_before, *b.geometry, self.w0, nf, self.mx, self.my, self.flip_x,
                                        self.flip_y, self.kappa_mirror, self.F, self.FXW, self.FYW, c.density, self.c0)
            b.update(self.F, GHOST_ROWS)
        pairs = renormalize(*b.args, self.g0, self.F, self.LAM, self.L11, self.L12, self.L21, self.L22, not self.mirror)
        if self.mirror:
            image_gradients(nf, self.ni, self.src, self.FLX, self.FLY, self.FWX, self.FWY, self.R, self.c0,
                            self.GX, self.GY)
        b.update(self.F, GRADIENT_ROWS)
        self.pairs += 2 * pairs  # the equations evaluate as many as the renormalization

    def _fluid_grid(self) -> CellGrid:
        """The fluid's cells at the current stage (binned once per stage, when first read)."""
        if not self._binned:
            self.grid.bin(self.X[:self.nf], self.Y[:self.nf])
            self._binned = True
        return self.grid

    def _body_force(self, s) -> None:
        """FX, FY: the body force [m/s^2] on the fluid particles of state s (DESIGN section 3)."""
        c = self.cfg
        body_force(self.kin, s[0], s[1], s[2], s[3], c.axis[0], c.axis[1], c.g, c.with_roll, self.FX, self.FY)

    def rhs(self, s, d):
        """d = dS/dt at state s (stages (1)-(8)); returns the power of the body
        force on the liquid [W] (for the energy balance)."""
        c, nf = self.cfg, self.nf
        self._prepare(s)
        self._body_force(s)
        fluid_rhs(*self.blocks.args, self.g0, self.FX, self.FY, c.delta, self.c0, c.alpha, c.density,
                  d[4], d[2], d[3], c.shifting, self.LAM, not self.mirror)
        if not self.mirror:
            add_wall_guard(nf, s[0], s[1], c.length, c.height, self.lattice.dx_y, self.c0, d[2], d[3])
        d[0, :] = s[2]
        d[1, :] = s[3]
        return c.breadth * power(self.mass, s, self.FX, self.FY)

    # --- time stepping ---------------------------------------------------
    def advance(self, t: float, dt: float, kin, kin_end=None) -> None:
        """Advance from t to t + dt with the kinematics kin (at t) held, or,
        given kin_end at t + dt, linear in time between them, or, for a
        callable kin(time), exact at each SPH step's start; in RK4 steps each
        sized at its start by the state (timestep.stable_step) and shortened so
        that the interval is divided evenly: the last one ends exactly on
        t + dt. A caller that knows the motion passes it as a callable over
        its whole output interval: intervals of one nominal step self.dt would
        be split in two as soon as the liquid moves (c0 + max|u| > c0).
        Raises SPHFailure (state kept)."""
        self.kin[:] = kin(t) if callable(kin) else kin
        self._set_wall_force()
        after = _kinematics_after(t, dt, kin, kin_end)  # elapsed time -> kinematics; None: held
        c = self.cfg
        done = 0.0
        last = False

        self.peaks[:] = -np.inf

        def size(k1):
            nonlocal last
            if self.sx.size:  # the first stage has just run on the step's start: its pressures are the state's
                self._read_gauges(t + done)
            remaining = dt - done
            h_max, u_max = stable_step(self.S, k1, c.eps, self.c0, c.nu_sph, c.cfl)
            if c.shifting:  # from the cell blocks of the step's start (its first stage)
                shift_vectors(*self.blocks.args, self.g0, self.w0, self.LAM, self.L11, self.L12, self.L21,
                              self.L22, self.lattice.dx_y, c.cfl, u_max / self.c0, self.DRX, self.DRY)
            n = max(1, int(np.ceil(remaining / h_max - 1e-9)))
            last = n == 1
            return remaining if last else remaining / n

        while not last:
            if done > 0.0 and after is not None:
                self.kin[:] = after(done)
                self._set_wall_force()
            h, work = self.rk.step(self.S, 0.0, self.rhs, size)
            if c.shifting:
                apply_shift(self.S, self.DRX, self.DRY, self.GX, self.GY)
            done += h
            self.work += work
            self.steps += 1
            self.dt_min, self.dt_last = min(self.dt_min, h), h
            self.reflections += reflect_into_tank(self.S, c.length, c.height)
            outside, first, bad = _check_state(self.S, c.length, c.height)
            if bad or outside:
                self.t = t + done
                where = ("" if first < 0 else
                         f"; first particle {first} at ({self.S[0, first]:.5g}, {self.S[1, first]:.5g}) m")
                raise SPHFailure(f"at t = {self.t:.6g} s: {outside} particle(s) outside the tank, "
                                 f"{bad} non-finite value(s){where}")
        if after is not None:
            self.kin[:] = after(dt)  # the loads and probes at t + dt see its kinematics
            self._set_wall_force()
        self.t = t + dt

    def state(self) -> dict:
        """The whole evolving state as copies: particle arrays S = [x, y, u, v,
        rho] and masses, held kinematics, time, counters and the energy
        references of t = 0 (a laid wave has its own). Everything else is rebuilt
        from these at each stage, so restore() makes later steps repeat bit for bit."""
        return {"S": self.S.copy(), "mass": self.mass.copy(), "kin": self.kin.copy(), "t": self.t,
                "steps": self.steps, "settle_steps": self.settle_steps, "pairs": self.pairs, "dt_min": self.dt_min,
                "dt_last": self.dt_last, "reflections": self.reflections, "work": self.work,
                "energy0": self._energy0, "potential0": self._potential0}

    def restore(self, state: dict) -> None:
        if np.shape(state["S"]) != self.S.shape:
            raise ValueError(f"state holds {np.shape(state['S'])[1]} particles, this solver {self.nf}")
        self.S[:] = state["S"]
        if "mass" in state:  # a layer laid under a wave has its own masses (lay_wave); older states: the lattice's
            self.mass[:] = state["mass"]
            self._energy0, self._potential0 = float(state["energy0"]), float(state["potential0"])
        self.kin[:] = state["kin"]
        self.t = float(state["t"])
        self.steps, self.settle_steps, self.pairs, self.reflections = (
            int(state[k]) for k in ("steps", "settle_steps", "pairs", "reflections"))
        self.dt_min, self.dt_last, self.work = (float(state[k]) for k in ("dt_min", "dt_last", "work"))
        self._set_wall_force()
        self._observed = -1
        self.peaks[:] = -np.inf  # peaks belong to an advance: after a restore, sensor_peaks() reads the state

    # --- observables -----------------------------------------------------
    def _observe(self):
        """Stages (1)-(5) on the current state, once per state: probes, pressures,
        loads and the free surface share them (S changes only in advance/settle)."""
        if self._observed != self.steps:
            self._prepare(self.S)
            self._observed = self.steps

    def elevations(self) -> np.ndarray:
        """eta [m] at the probes given at construction."""
        self._observe()
        q = self.nl_probe.build(self.qx, self.qy, self.X, self.Y, self._fluid_grid())
        out = np.zeros(self.probes_x.size)
        probe_elevations(q.start, q.end, q.w, q.nbr, self.VOL, self.kappa, self.n_per_probe,
                         self.lattice.dx_y / 4.0, self.cfg.depth, out)
        return out

    def volume_level(self) -> float:
        """[m] the liquid's volume per unit breadth, sum m_i / rho_i, over the
        tank length, minus the depth: the rise of the mean level that a change
        of the particles' density alone makes (mass is fixed)."""
        return float(np.sum(self.mass / self.S[4]) / self.cfg.length - self.cfg.depth)

    def pressures(self, px, py) -> np.ndarray:
        """Pressure [Pa] at points (px, py) [m] now: gauge_pressures, the
        fluid's pressures carried to each point hydrostatically and
        Shepard-normalized (0 where no fluid is near)."""
        px, py = np.atleast_1d(np.asarray(px, float)), np.atleast_1d(np.asarray(py, float))
        self._observe()
        self._body_force(self.S)
        return self._gauges(NeighbourList(px.size, self.cfg.eps), px, py)

    def _gauges(self, nl, px, py) -> np.ndarray:
        """gauge_pressures at (px, py) on the current stage (positions, pressures, body force)."""
        q = nl.build(px, py, self.X, self.Y, self._fluid_grid())
        out = np.zeros(px.size)
        gauge_pressures(px, py, q.start, q.end, q.nbr, q.w, self.X, self.Y, self.P, self.R, self.VOL,
                        self.FX, self.FY, out)
        return out

    def sensor_pressures(self) -> np.ndarray:
        """Pressure [Pa] at the sensors given at construction, now (pressures())."""
        self._observe()
        self._body_force(self.S)
        return self._gauges(self.nl_sensor, self.sx, self.sy)

    def sensor_peaks(self, now=None) -> np.ndarray:
        """Largest pressure [Pa] at each sensor over the last advance: read at
        each SPH step's start (from its first stage, at no extra stage) and now
        (`now`: sensor_pressures() if the caller has it already).
        An impact lasts milliseconds; a communication step may hold many SPH steps."""
        return np.maximum(self.peaks, self.sensor_pressures() if now is None else now)

    def _read_gauges(self, t):
        """Fold the gauges' pressures of the current stage into the peaks (and sensor_log)."""
        p = self._gauges(self.nl_sensor, self.sx, self.sy)
        np.maximum(self.peaks, p, out=self.peaks)
        if self.sensor_log is not None:
            self.sensor_log.append((t, p.copy()))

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
        flag = np.zeros(self.nf, dtype=np.bool_)
        detect_free_surface(*self.blocks.args, self.LAM, self.L11, self.L12, self.L21, self.L22, flag)
        return flag

    def _potential(self) -> float:
        """Potential energy D sum m g y [J] of the liquid in the tank frame (gravity g only)."""
        return float(self.cfg.breadth * self.cfg.g * np.sum(self.mass * self.S[1]))

    def _stored_energy(self) -> float:
        """Kinetic (tank frame) plus compression energy of the liquid [J]."""
        s, c = self.S, self.cfg
        return float(c.breadth * (0.5 * np.sum(self.mass * (s[2] ** 2 + s[3] ** 2))
                                  + internal_energy(self.mass, s[4], c.density, self.c0)))

    def diagnostics(self) -> dict:
        """State figures; energy_excess [J] = stored energy gained minus the
        body force's work since t = 0 (the viscosity and the walls can only
        take energy: > 0 is energy the scheme made)."""
        s, c = self.S, self.cfg
        return {"particles": self.nf, "ghosts": self.ni if self.mirror else self.ng, "dt": self.dt_last,
                "dt_min": self.dt_min, "steps": self.steps, "reflections": self.reflections,
                "work": self.work, "energy_excess": self._stored_energy() - self._energy0 - self.work,
                "rho_min": float(s[4].min()), "rho_max": float(s[4].max()),
                "kinetic_energy": float(0.5 * c.breadth * np.sum(self.mass * (s[2] ** 2 + s[3] ** 2))),
                "potential_energy": self._potential() - self._potential0,
                "mach": float(np.sqrt(np.max(s[2] ** 2 + s[3] ** 2)) / self.c0),
                "mass": float(c.breadth * self.mass.sum())}

    def snapshot(self) -> dict:
        """Particle arrays for output: position, velocity, pressure, free-surface flag."""
        fs = self.free_surface()
        s = self.S
        return {"x": s[0].copy(), "y": s[1].copy(), "u": s[2].copy(), "v": s[3].copy(),
                "p": self.c0**2 * (s[4] - self.cfg.density), "free_surface": fs}

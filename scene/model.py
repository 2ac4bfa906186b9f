"""The typed scene: tank, fluid, motion, run and solver settings (SI units),
as built by scene.parse from a validated TOML file."""

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from scene.fields import SceneError

G = 9.81  # m/s^2, DESIGN section 1
SOLVERS = ("modal", "sph")
WALLS = ("ghosts", "mirror")  # SPH wall treatments (sph_core.boundary, sph_core.mirror)
COUPLINGS = ("gauss-seidel", "jacobi")
INPUTS = ("hold", "linear")  # inputs over a communication step: held (1st order) or linear in time (2nd)
FMI_VERSIONS = (2, 3)  # FMI 2.0 (pythonfmu) or 3.0 (pythonfmu3) FMUs
FMU_PROBES = (0.95, 0.99, 1.0)  # x/L of the FMUs' probe outputs eta_095, eta_099, eta_100 (fmus.parameters)
FMU_KINDS = ("auto", "python", "native")  # run.fmu_kind: auto is python under fmpy (slosh run), native for C++ hosts
ON_INVALID = ("stop", "mask", "continue")  # what the master does when a solver's `valid` goes false
SUMS = ("auto", "direct", "fft")  # quadratic sums of the modal system (modal_core.rhs.sums_work)
BUILTIN = ("lr1", "lr2", "general2d", "insean", "still", "antiroll", "antiroll_sea")


@dataclass(frozen=True)
class Tank:
    length: float   # L [m]
    breadth: float  # D [m]
    height: float   # H [m] (roof of the SPH domain)


@dataclass(frozen=True)
class Fluid:
    depth: float              # h [m]
    density: float = 1000.0   # rho [kg/m^3]
    viscosity: float = 1.0e-6  # nu [m^2/s] (Keulegan damping, eq. II.2)


@dataclass(frozen=True)
class Dof:
    amplitude: float  # m (sway, heave) or rad (roll)
    omega: float      # rad/s (resolved from omega_ratio if given)
    phase: float = 0.0
    omega_ratio: Optional[float] = None


@dataclass(frozen=True)
class MotionSpec:
    sway: Optional[Dof] = None
    heave: Optional[Dof] = None
    roll: Optional[Dof] = None
    axis: tuple = (0.0, 0.0)
    ramp_start: float = 0.0
    ramp_duration: float = 0.0
    table: Optional[str] = None


SHIP_COUPLINGS = ("split", "whole")  # how the liquid's inertia crosses the ship-tank exchange (cosim/master.py)
SEAS = ("jonswap", "table")  # irregular wave moments of [ship.wave_moment] besides the harmonic
LARGEST_OF_1000 = 1.86  # most probable largest amplitude of 1000 Rayleigh ones / the significant (Longuet-Higgins 1952)


@dataclass(frozen=True)
class SeaSpec:
    """An irregular wave moment ([ship.wave_moment] spectrum or table;
    motion.wave_moment): a JONSWAP sea of significant amplitude 2 sqrt(m0)
    [N m] and peak frequency [rad/s], or a table of t [s], M [N m]."""
    kind: str                             # "jonswap" or "table"
    significant_amplitude: float = 0.0    # [N m] (jonswap)
    peak_omega: float = 0.0               # [rad/s] (jonswap)
    peak_enhancement: float = 3.3         # gamma (jonswap; 1: Pierson-Moskowitz)
    seed: int = 1                         # of the random phases and frequencies (jonswap)
    components: int = 200                 # (jonswap)
    table: Optional[str] = None           # CSV t, M, relative to the scene file (table)


@dataclass(frozen=True)
class ShipSpec:
    """[ship]: roll of the ship without its tank liquid (issue 12); the tank
    rolls with it about roll_axis."""
    roll_inertia: float    # I [kg m^2], added inertia included
    roll_damping: float    # b [N m s/rad]
    roll_stiffness: float  # c [N m/rad]
    roll_axis: tuple       # (x0, y0) in the tank frame [m]
    wave_moment: Dof       # amplitude [N m], omega [rad/s], phase [rad]
    coupling: str = "split"  # "split": the frozen liquid's inertia on the ship side; "whole": all in the moment
    sea: Optional[SeaSpec] = None  # an irregular wave moment; wave_moment then holds its bound (parse.ship_from_dict)

    @property
    def natural_frequency(self) -> float:
        """sqrt(c/I) [rad/s] of the ship alone."""
        return math.sqrt(self.roll_stiffness / self.roll_inertia)


@dataclass(frozen=True)
class RunSpec:
    t_end: float
    comm_step: float = 0.01
    solvers: tuple = ("modal",)
    coupling: str = "gauss-seidel"    # or "jacobi" (cosim/master.py)
    checkpoint_interval: float = 10.0  # [s] of simulated time between checkpoints; 0: only when interrupted
    on_invalid: str = "stop"          # or "mask", "continue" (cosim/master.py)
    fmi: int = 2                      # FMI version of the FMUs a run builds: 2 or 3 (fmus/build.py)
    inputs: str = "linear"            # "linear" (second order) or "hold" (fmus.adapter.input_values)
    fmu_kind: str = "auto"            # FMU_KINDS: pythonfmu FMUs, or native C ones (fmus/native; the SPH in a child Python)


@dataclass(frozen=True)
class ModalSpec:
    modes: int = 32
    dt: float = 0.0               # 0: automatic (0.25/omega_N)
    steepness_limit: float = 1.0  # max |d eta/dx| before the run is flagged invalid
    sums: str = "auto"            # quadratic sums: "direct", "fft" or "auto" (modal_core.rhs)


@dataclass(frozen=True)
class SphSpec:
    resolution: float = 10.0   # h/dx
    viscosity: float = 2.4e-4  # nu_sph [m^2/s]
    eps_over_dx: float = 2.0   # smoothing length / particle spacing
    cfl: float = 1.5           # dt = cfl eps/c0
    sound_speed: float = 0.0   # c0 [m/s]; 0: 10 or 25 sqrt(g_max h) by the scene (scene.solvers.sph_sound_speed)
    block: tuple = ()          # (width, height) [m] of a dam-break block at the left wall; empty: a layer
    snapshot_interval: float = 0.0  # [s] between VTK particle snapshots; 0: none
    settle: float = 0.5        # [s] of damped settling of a layer before t = 0 (0 for a block)
    walls: str = "ghosts"      # "ghosts" (fixed ghosts, Marrone et al. 2011) or "mirror" (mirror particles)
    shifting: bool = False     # delta-plus-SPH particle shifting and tensile instability control


SENSOR_SLOTS = 8  # pressure sensors an FMU carries (its outputs p_1 .. p_8; a scene names the ones it uses)


@dataclass(frozen=True)
class PressureSensor:
    """A named pressure gauge at (x, y) [m] in the tank frame (origin at the
    left bottom corner), on a wall or inside the tank."""
    name: str
    x: float
    y: float


@dataclass(frozen=True)
class Scene:
    name: str
    tank: Tank
    fluid: Fluid
    motion: MotionSpec
    run: RunSpec
    modal: ModalSpec = field(default_factory=ModalSpec)
    sph: SphSpec = field(default_factory=SphSpec)
    probes: tuple = (0.95, 0.99, 1.0)
    plots: bool = True
    base_dir: str = "."
    ship: Optional[ShipSpec] = None  # [ship]: the roll is computed (ShipRoll), not prescribed
    sensors: tuple = ()  # [sensors] pressure: PressureSensor, at most SENSOR_SLOTS
    impact_threshold_pa: Optional[float] = None  # [sensors] impact_threshold; None: see impact_threshold
    impact_separation: float = 0.1  # [s] [sensors] impact_separation: closer runs above the threshold are one impact

    @property
    def liquid(self) -> dict:
        """Tank and filling as motion.still_liquid takes them (about the roll axis)."""
        return {"length": self.tank.length, "breadth": self.tank.breadth, "depth": self.fluid.depth,
                "density": self.fluid.density, "axis": self.motion.axis}

    @property
    def impact_threshold(self) -> float:
        """[Pa] the pressure above which a sensor's run counts as an impact
        (cosim.impacts): [sensors] impact_threshold, by default 2 rho g h,
        twice the still-water pressure at the bottom (a wall gauge in
        sloshing without impacts stays below it, docs/scenes.md)."""
        if self.impact_threshold_pa is not None:
            return self.impact_threshold_pa
        return 2.0 * self.fluid.density * G * self.fluid.depth

    @property
    def omega_r(self) -> float:
        """First natural frequency of linear potential flow, sqrt(g k tanh(k h)), k = pi/L [rad/s]."""
        return first_natural_frequency(self.tank.length, self.fluid.depth)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("base_dir")
        return d

    def motion_config(self):
        return motion_config(self.motion, self.base_dir)

    @property
    def rolls(self) -> bool:
        """Whether the tank rolls: a prescribed roll or a ship."""
        return self.ship is not None or self.motion_config().has_roll

    def ship_roll_estimate(self) -> float:
        """Twice the steady roll amplitude [rad] of the ship with its liquid
        frozen (no sloshing), A / |c - c_l - (I + I_l) w^2 + i b w|
        (motion.still_liquid): a bound of the roll for the SPH sound speed,
        with a factor 2 for the sloshing's share (the two peaks of a tuned
        tank lie near the frozen ship's resonance and below it)."""
        from motion.still_liquid import liquid_roll_inertia, liquid_roll_stiffness

        s, w = self.ship, self.ship.wave_moment.omega
        c = s.roll_stiffness - liquid_roll_stiffness(**self.liquid)
        inertia = s.roll_inertia + liquid_roll_inertia(**self.liquid)
        return 2.0 * s.wave_moment.amplitude / math.hypot(c - inertia * w**2, s.roll_damping * w)

    def gravity_bound(self) -> float:
        """Upper bound of the effective gravity |f| [m/s^2] over the motion (for c0):
        g plus the translational and rotational acceleration amplitudes."""
        m, g = self.motion, G
        if m.table is not None:
            k = self.motion_config()
            from motion import Motion
            acc = Motion(k).sample(np.linspace(0.0, self.run.t_end, 2001))
            return g + float(np.max(np.hypot(acc[:, 2], acc[:, 5])))
        r = math.hypot(self.tank.length, self.tank.height)
        bound = g
        for d in (m.sway, m.heave):
            if d is not None:
                bound += d.amplitude * d.omega**2
        roll = m.roll if self.ship is None else Dof(self.ship_roll_estimate(), self.ship.wave_moment.omega)
        if roll is not None:  # Euler and centrifugal terms at the farthest point, DESIGN section 3
            th, w = roll.amplitude, roll.omega
            bound += th * w**2 * r + (th * w) ** 2 * r
        return bound

    def min_effective_gravity(self):
        """(smallest -f_y [m/s^2] at the roll axis over [0, t_end], its time [s];
        the first value <= 0 and its time if there is one):
        motion.effective_gravity (DESIGN section 3), sampled at 40 points per
        shortest forcing period (2001 at least, 200001 at most)."""
        from motion import Motion, effective_gravity

        m = self.motion
        omegas = [d.omega for d in (m.sway, m.heave, m.roll) if d is not None and d.amplitude > 0]
        n = 2001 if not omegas else int(min(200001, max(2001, 40 * self.run.t_end * max(omegas) / (2 * math.pi))))
        t = np.linspace(0.0, self.run.t_end, n)
        geff = np.array([effective_gravity(kin, G) for kin in Motion(self.motion_config()).sample(t)])
        below = np.flatnonzero(geff <= 0.0)
        i = int(below[0]) if below.size else int(np.argmin(geff))
        return float(geff[i]), float(t[i])


def motion_config(spec: MotionSpec, base_dir="."):
    """The typed motion.MotionConfig of a validated [motion] section."""
    from motion import Harmonic, MotionConfig

    harm = {k: (None if getattr(spec, k) is None else
                Harmonic(getattr(spec, k).amplitude, getattr(spec, k).omega, getattr(spec, k).phase))
            for k in ("sway", "heave", "roll")}
    table = None if spec.table is None else read_motion_table(Path(base_dir) / spec.table)
    return MotionConfig(axis=spec.axis, ramp_start=spec.ramp_start, ramp_duration=spec.ramp_duration,
                        table=table, **harm)


def first_natural_frequency(length, depth, g=G):
    k = math.pi / length
    return math.sqrt(g * k * math.tanh(k * depth))


def read_motion_table(path):
    """Motion table (CSV, '#' comments, optional header): t [s], x_T [m], y_T [m], theta [rad]."""
    from motion import MotionTable

    path = Path(path)
    if not path.is_file():
        raise SceneError("motion.table", f"file not found: {path}")
    try:
        arr = np.genfromtxt(path, delimiter=",", comments="#", dtype=float)
    except ValueError as exc:
        raise SceneError("motion.table", f"cannot read {path}: {exc}") from None
    arr = np.atleast_2d(arr)
    arr = arr[~np.all(np.isnan(arr), axis=1)]  # drop a header line
    if arr.ndim != 2 or arr.shape[1] != 4 or arr.shape[0] < 4:
        raise SceneError("motion.table", "needs at least 4 rows of 4 columns: t, x_T, y_T, theta")
    if not np.all(np.isfinite(arr)):
        raise SceneError("motion.table", "contains non-finite values")
    if np.any(np.diff(arr[:, 0]) <= 0):
        raise SceneError("motion.table", "time column must be strictly increasing")
    return MotionTable(arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy(), arr[:, 3].copy())

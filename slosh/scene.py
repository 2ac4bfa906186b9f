"""Scenes: the TOML file that is the single source of truth of a run.

All input is validated here, once, before any computation: each bad value
raises SceneError naming the field and its allowed range. FMU parameters set
by a host go through the same checks (fmus.adapter builds a scene dict).
"""

import math
import tomllib
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Optional

import numpy as np

G = 9.81  # m/s^2, DESIGN section 1
SOLVERS = ("modal", "sph")
WALLS = ("ghosts", "mirror")  # SPH wall treatments (sph_core.boundary, sph_core.mirror)
COUPLINGS = ("gauss-seidel", "jacobi")
ON_INVALID = ("stop", "mask", "continue")  # what the master does when a solver's `valid` goes false
SUMS = ("auto", "direct", "fft")  # quadratic sums of the modal system (modal_core.rhs.sums_work)
BUILTIN = ("lr1", "lr2", "general2d", "insean", "still")
_REQ = object()


class SceneError(ValueError):
    """A scene field is missing, unknown or out of range."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        super().__init__(f"{field_name}: {message}")


class _Section:
    """Reads one TOML table, checks types and ranges, and rejects unknown keys."""

    def __init__(self, data, path):
        if not isinstance(data, dict):
            raise SceneError(path, f"must be a table, got {type(data).__name__}")
        self.data, self.path, self.used = data, path, set()

    def name(self, key):
        return f"{self.path}.{key}" if self.path else key

    def get(self, key, default=_REQ):
        self.used.add(key)
        if key not in self.data:
            if default is _REQ:
                raise SceneError(self.name(key), "missing (required)")
            return default
        return self.data[key]

    def num(self, key, default=_REQ, lo=None, hi=None, lo_open=True, hi_open=True, rng=None):
        """A finite float in (lo, hi) (bounds open unless lo_open/hi_open is False)."""
        v = self.get(key, default)
        if v is None:
            return None
        rng = rng or _range_text(lo, hi, lo_open, hi_open)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise SceneError(self.name(key), f"must be a number {rng}, got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise SceneError(self.name(key), f"must be a finite number {rng}, got {v}")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise SceneError(self.name(key), f"= {v:g} is out of range: allowed {rng}")
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise SceneError(self.name(key), f"= {v:g} is out of range: allowed {rng}")
        return v

    def integer(self, key, default=_REQ, lo=None, hi=None):
        v = self.get(key, default)
        rng = f"in [{lo}, {hi}]"
        if isinstance(v, bool) or not isinstance(v, int):
            raise SceneError(self.name(key), f"must be an integer {rng}, got {v!r}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise SceneError(self.name(key), f"= {v} is out of range: allowed {rng}")
        return v

    def boolean(self, key, default=_REQ):
        v = self.get(key, default)
        if not isinstance(v, bool):
            raise SceneError(self.name(key), f"must be true or false, got {v!r}")
        return v

    def text(self, key, default=_REQ):
        v = self.get(key, default)
        if v is not None and not isinstance(v, str):
            raise SceneError(self.name(key), f"must be a string, got {v!r}")
        return v

    def sub(self, key, required=False):
        if key not in self.data and not required:
            self.used.add(key)
            return None
        return _Section(self.get(key), self.name(key))

    def finish(self, allowed=None):
        unknown = set(self.data) - self.used - set(allowed or ())
        if unknown:
            known = ", ".join(sorted(self.used | set(allowed or ()))) or "(none)"
            raise SceneError(self.name(sorted(unknown)[0]), f"unknown key; allowed keys here: {known}")


def _range_text(lo, hi, lo_open, hi_open):
    if lo is None and hi is None:
        return "(any finite value)"
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    return f"in {left}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}{right}"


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


@dataclass(frozen=True)
class RunSpec:
    t_end: float
    comm_step: float = 0.01
    solvers: tuple = ("modal",)
    coupling: str = "gauss-seidel"    # or "jacobi" (fmus/master.py)
    checkpoint_interval: float = 10.0  # [s] of simulated time between checkpoints; 0: only when interrupted
    on_invalid: str = "stop"          # or "mask", "continue" (fmus/master.py)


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
    sound_speed: float = 0.0   # c0 [m/s]; 0: 10 sqrt(g_max h)
    block: tuple = ()          # (width, height) [m] of a dam-break block at the left wall; empty: a layer
    snapshot_interval: float = 0.0  # [s] between VTK particle snapshots; 0: none
    settle: float = 0.5        # [s] of damped settling of a layer before t = 0 (0 for a block)
    walls: str = "ghosts"      # "ghosts" (fixed ghosts, Marrone et al. 2011) or "mirror" (mirror particles)
    shifting: bool = False     # delta-plus-SPH particle shifting and tensile instability control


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
        if m.roll is not None:  # Euler and centrifugal terms at the farthest point, DESIGN section 3
            th, w = m.roll.amplitude, m.roll.omega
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

    def modal_warnings(self) -> list:
        """Why this tank and filling lie outside the range of the modal system (modal_core)."""
        from modal_core.coefficients import range_warnings

        return range_warnings(self.tank.length, self.tank.breadth, self.fluid.depth, self.fluid.viscosity, G)

    def sph_config(self):
        from sph_core import SPHConfig

        sp, blk = self.sph, self.sph.block
        return SPHConfig(length=self.tank.length, height=self.tank.height, depth=self.fluid.depth,
                         breadth=self.tank.breadth, density=self.fluid.density, nu_sph=sp.viscosity,
                         resolution=sp.resolution, eps_over_dx=sp.eps_over_dx, cfl=sp.cfl,
                         c0=sp.sound_speed, g_max=self.gravity_bound(), axis=self.motion.axis,
                         with_roll=self.motion_config().has_roll,
                         block_width=blk[0] if blk else 0.0, block_height=blk[1] if blk else 0.0,
                         settle=sp.settle, walls=sp.walls, shifting=sp.shifting)

    def modal_config(self):
        from modal_core import ModalConfig

        return ModalConfig(length=self.tank.length, breadth=self.tank.breadth, depth=self.fluid.depth,
                           viscosity=self.fluid.viscosity, density=self.fluid.density,
                           modes=self.modal.modes, dt=self.modal.dt, axis=self.motion.axis,
                           steepness_limit=self.modal.steepness_limit, sums=self.modal.sums)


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


def _dof(sec, omega_r, roll=False):
    if sec is None:
        return None
    amp_hi = math.pi / 2 if roll else None
    amplitude = sec.num("amplitude", lo=0.0, hi=amp_hi, lo_open=False,
                        rng="in [0, pi/2) rad" if roll else "in [0, inf) m")
    has_w, has_r = "omega" in sec.data, "omega_ratio" in sec.data
    if has_w == has_r:
        raise SceneError(sec.name("omega"), "give exactly one of omega [rad/s] or omega_ratio (to omega_r)")
    if has_w:
        omega, ratio = sec.num("omega", lo=0.0), None
    else:
        ratio = sec.num("omega_ratio", lo=0.0)
        omega = ratio * omega_r
    phase = sec.num("phase", 0.0)
    return Dof(amplitude, omega, phase, ratio)


def tank_from_dict(d) -> Tank:
    t = d if isinstance(d, _Section) else _Section(d, "tank")
    tank = Tank(t.num("length", lo=0.0), t.num("breadth", lo=0.0), t.num("height", lo=0.0))
    t.finish()
    return tank


def fluid_from_dict(d, tank: Tank) -> Fluid:
    f = d if isinstance(d, _Section) else _Section(d, "fluid")
    fluid = Fluid(f.num("depth", lo=0.0, hi=tank.height, rng=f"in (0, tank.height = {tank.height:g}) m"),
                  f.num("density", 1000.0, lo=0.0), f.num("viscosity", 1.0e-6, lo=0.0, lo_open=False))
    f.finish()
    return fluid


def motion_from_dict(d, omega_r: float, default_axis) -> MotionSpec:
    """[motion]: harmonics (omega or omega_ratio x omega_r), roll axis, ramp, or a table."""
    m = d if isinstance(d, _Section) else _Section(d, "motion")
    sway_sec, heave_sec, roll_sec = m.sub("sway"), m.sub("heave"), m.sub("roll")
    sway, heave = _dof(sway_sec, omega_r), _dof(heave_sec, omega_r)
    roll = _dof(roll_sec, omega_r, roll=True)
    axis = tuple(float(a) for a in default_axis)
    if roll_sec is not None:
        ax = roll_sec.get("axis", list(axis))
        if (not isinstance(ax, list) or len(ax) != 2
                or not all(isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a) for a in ax)):
            raise SceneError("motion.roll.axis", f"must be [x0, y0], two finite numbers in m, got {ax!r}")
        axis = (float(ax[0]), float(ax[1]))
    for sec in (sway_sec, heave_sec, roll_sec):
        if sec is not None:
            sec.finish()
    r = m.sub("ramp") or _Section({}, "motion.ramp")
    ramp_start = r.num("start", 0.0, lo=0.0, lo_open=False)
    ramp_duration = r.num("duration", 0.0, lo=0.0, lo_open=False)
    r.finish()
    table = m.text("table", None)
    if table is not None and any(x is not None for x in (sway, heave, roll)):
        raise SceneError("motion.table", "a motion table replaces [motion.sway/heave/roll]; give one or the other")
    m.finish()
    return MotionSpec(sway, heave, roll, axis, ramp_start, ramp_duration, table)


def modal_from_dict(d) -> ModalSpec:
    md = d if isinstance(d, _Section) else _Section(d, "modal")
    sums = md.text("sums", "auto")
    if sums not in SUMS:
        raise SceneError("modal.sums", f"must be one of {list(SUMS)}, got {sums!r}")
    modal = ModalSpec(md.integer("modes", 32, lo=1, hi=512), md.num("dt", 0.0, lo=0.0, lo_open=False),
                      md.num("steepness_limit", 1.0, lo=0.0), sums)
    md.finish()
    return modal


def sph_from_dict(d, tank: Tank, fluid: Fluid) -> SphSpec:
    """[sph]: resolution 2..400 (h/dx), viscosity >= 0, eps/dx in [1, 3], CFL in (0, 2]
    (RK4 with these kernels is unstable beyond), sound speed >= 0, optional block."""
    sp = d if isinstance(d, _Section) else _Section(d, "sph")
    block = sp.get("block", [])
    if block != [] and (not isinstance(block, list) or len(block) != 2 or not all(
            isinstance(b, (int, float)) and not isinstance(b, bool) and math.isfinite(b) for b in block)
            or not (0 < block[0] <= tank.length and 0 < block[1] < tank.height)):
        raise SceneError(sp.name("block"), f"must be [width, height] with 0 < width <= tank.length = "
                         f"{tank.length:g} and 0 < height < tank.height = {tank.height:g} m, got {block!r}")
    spec = SphSpec(sp.num("resolution", 10.0, lo=2.0, hi=400.0, lo_open=False, hi_open=False),
                   sp.num("viscosity", 2.4e-4, lo=0.0, lo_open=False),
                   sp.num("eps_over_dx", 2.0, lo=1.0, hi=3.0, lo_open=False, hi_open=False),
                   sp.num("cfl", 1.5, lo=0.0, hi=2.0, hi_open=False),
                   sp.num("sound_speed", 0.0, lo=0.0, lo_open=False),
                   tuple(float(b) for b in block),
                   sp.num("snapshot_interval", 0.0, lo=0.0, lo_open=False),
                   sp.num("settle", 0.0 if block else 0.5, lo=0.0, lo_open=False),
                   sp.text("walls", "ghosts"), sp.boolean("shifting", False))
    if spec.walls not in WALLS:
        raise SceneError(sp.name("walls"), f"must be one of {list(WALLS)}, got {spec.walls!r}")
    if block and spec.settle > 0.0:
        raise SceneError(sp.name("settle"), "must be 0 with a dam-break block (it would collapse while settling)")
    sp.finish()
    return spec


def scene_from_dict(raw: dict, base_dir=".") -> Scene:
    """Validate a scene dictionary (parsed TOML) and build the typed Scene."""
    top = _Section(raw, "")
    name = top.text("name", "scene")
    top.text("description", "")
    tank = tank_from_dict(top.sub("tank", required=True))
    fluid = fluid_from_dict(top.sub("fluid", required=True), tank)
    omega_r = first_natural_frequency(tank.length, fluid.depth)
    motion = motion_from_dict(top.sub("motion") or _Section({}, "motion"), omega_r, (tank.length / 2.0, 0.0))

    rs = top.sub("run", required=True)
    t_end = rs.num("t_end", lo=0.0)
    comm = rs.num("comm_step", 0.01, lo=0.0, hi=t_end, hi_open=False,
                  rng=f"in (0, run.t_end = {t_end:g}] s")
    solvers = rs.get("solvers", ["modal"])
    if (not isinstance(solvers, list) or not solvers
            or any(s not in SOLVERS for s in solvers) or len(set(solvers)) != len(solvers)):
        raise SceneError("run.solvers", f"must be a non-empty list of distinct names from {list(SOLVERS)}, got {solvers!r}")
    coupling = rs.text("coupling", "gauss-seidel")
    if coupling not in COUPLINGS:
        raise SceneError("run.coupling", f"must be one of {list(COUPLINGS)}, got {coupling!r}")
    checkpoint_interval = rs.num("checkpoint_interval", 10.0, lo=0.0, lo_open=False)
    on_invalid = rs.text("on_invalid", "stop")
    if on_invalid not in ON_INVALID:
        raise SceneError("run.on_invalid", f"must be one of {list(ON_INVALID)}, got {on_invalid!r}")
    rs.finish()

    modal = modal_from_dict(top.sub("modal") or _Section({}, "modal"))
    sph = sph_from_dict(top.sub("sph") or _Section({}, "sph"), tank, fluid)
    pr = top.sub("probes") or _Section({}, "probes")
    probes = pr.get("x_over_L", [0.95, 0.99, 1.0])
    if (not isinstance(probes, list) or not probes or
            not all(isinstance(p, (int, float)) and not isinstance(p, bool) and 0.0 <= p <= 1.0 for p in probes)):
        raise SceneError("probes.x_over_L", f"must be a non-empty list of numbers in [0, 1], got {probes!r}")
    pr.finish()
    out = top.sub("output") or _Section({}, "output")
    plots = out.boolean("plots", True)
    out.finish()
    top.finish()

    run = RunSpec(t_end, comm, tuple(solvers), coupling, checkpoint_interval, on_invalid)
    scene = Scene(name, tank, fluid, motion, run, modal, sph, tuple(float(p) for p in probes), plots, str(base_dir))
    if motion.table is not None:
        tab = scene.motion_config().table
        if t_end > tab.time[-1]:
            raise SceneError("run.t_end", f"= {t_end:g} s lies beyond the end of the motion table ({tab.time[-1]:g} s)")
    geff, when = scene.min_effective_gravity()
    if geff <= 0.0:
        where = "motion.table" if motion.table is not None else "motion.heave.amplitude"
        raise SceneError(where, f"the effective gravity normal to the tank bottom reaches {geff:.3g} m/s^2 "
                         f"at t = {when:.4g} s: the liquid would leave the bottom, which neither solver models; "
                         f"allowed: g cos(theta) + heave_acc cos(theta) - sway_acc sin(theta) > 0 "
                         f"(harmonic heave: amplitude omega^2 < g = {G} m/s^2)")
    return scene


def apply_override(raw: dict, assignment: str) -> None:
    """Apply one --set key.path=value (value in TOML syntax; bare words are strings)."""
    if "=" not in assignment:
        raise SceneError(assignment, "--set needs key.path=value")
    key, value = assignment.split("=", 1)
    parts = key.strip().split(".")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    node = raw
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise SceneError(key, "is not a table in this scene")
    node[parts[-1]] = parsed


def read_raw(name_or_path: str):
    """Return (raw dict, base_dir) of a built-in scene name or a TOML file path."""
    if name_or_path in BUILTIN:
        text = resources.files("slosh").joinpath("scenes", f"{name_or_path}.toml").read_text()
        base = str(resources.files("slosh").joinpath("scenes"))
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise SceneError("scene", f"{name_or_path!r} is neither a built-in scene ({', '.join(BUILTIN)}) nor a file")
        text, base = path.read_text(), str(path.parent)
    try:
        return tomllib.loads(text), base
    except tomllib.TOMLDecodeError as exc:
        raise SceneError("scene", f"{name_or_path}: invalid TOML: {exc}") from None


def load_scene(name_or_path: str, overrides=()) -> Scene:
    raw, base = read_raw(name_or_path)
    for a in overrides:
        apply_override(raw, a)
    return scene_from_dict(raw, base)

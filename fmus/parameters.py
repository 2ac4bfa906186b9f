"""The one mapping between scene fields and FMU parameters.

The master uses it to set parameters from a scene; the FMUs use it to rebuild
the scene sections from their parameters and validate them with
scene, so that a host gets the same checks and messages as the CLI."""

from pathlib import Path

from scene import Scene
from scene.model import FMU_PROBES, SENSOR_SLOTS, SeaSpec

KINEMATICS = (
    "sway", "sway_vel", "sway_acc",
    "heave", "heave_vel", "heave_acc",
    "roll", "roll_rate", "roll_acc",
)
PROBE_OUTPUTS = {f"eta_{round(100 * x):03d}": x for x in FMU_PROBES}  # eta_095, eta_099, eta_100
LOAD_OUTPUTS = ("force_x", "force_y", "moment", "ship_moment")  # ship_moment: fmus.adapter.publish_loads
SENSOR_OUTPUTS = tuple(f"p_{k}" for k in range(1, SENSOR_SLOTS + 1))  # [Pa] at the pressure sensors
SENSOR_PEAKS = tuple(f"p_{k}_peak" for k in range(1, SENSOR_SLOTS + 1))  # [Pa] largest over the step (SPH)

# (FMU parameter, scene field, type, unit, description); start values: default_values()
MOTION_PARAMETERS = tuple(
    [(f"{dof}_{q}", f"motion.{dof}.{q}", float, unit, f"{dof} {q}")
     for dof, aunit in (("sway", "m"), ("heave", "m"), ("roll", "rad"))
     for q, unit in (("amplitude", aunit), ("omega", "rad/s"), ("phase", "rad"))]
    + [("roll_axis_x", "motion.roll.axis[0]", float, "m", "roll axis x0 in the tank frame"),
       ("roll_axis_y", "motion.roll.axis[1]", float, "m", "roll axis y0 in the tank frame"),
       ("ramp_start", "motion.ramp.start", float, "s", "ramp start t0 (eq. III.10)"),
       ("ramp_duration", "motion.ramp.duration", float, "s", "ramp duration; 0: no ramp"),
       ("motion_table", "motion.table", str, "", "CSV motion table t,x_T,y_T,theta (empty: harmonics)")]
)
TANK_PARAMETERS = (
    ("tank_length", "tank.length", float, "m", "tank length L"),
    ("tank_breadth", "tank.breadth", float, "m", "tank breadth D"),
    ("tank_height", "tank.height", float, "m", "tank height H"),
    ("fluid_depth", "fluid.depth", float, "m", "filling depth h"),
    ("fluid_density", "fluid.density", float, "kg/m3", "liquid density"),
    ("fluid_viscosity", "fluid.viscosity", float, "m2/s", "kinematic viscosity nu"),
    ("roll_axis_x", "motion.roll.axis[0]", float, "m", "roll axis x0 for the moment"),
    ("roll_axis_y", "motion.roll.axis[1]", float, "m", "roll axis y0 for the moment"),
)
SENSOR_PARAMETERS = (("sensor_count", "sensors.pressure", int, "",
                      f"pressure sensors in use: p_1 .. p_n (n <= {SENSOR_SLOTS}); 0: none, nothing computed"),) + tuple(
    (f"sensor_{k}_{c}", f"sensors.pressure[{k - 1}].{c}", float, "m", f"{c} of pressure sensor {k}, tank frame")
    for k in range(1, SENSOR_SLOTS + 1) for c in ("x", "y"))
INPUT_MODES = ("hold", "interpolate", "extrapolate")  # fmus.adapter.input_values
INPUT_PARAMETER = ("input_mode", "run.inputs", str, "",
                   "inputs over a step: hold; interpolate (set at the step's end, Gauss-Seidel) or "
                   "extrapolate (set at its start, Jacobi) linearly from the previous step's")
MODAL_PARAMETERS = TANK_PARAMETERS + (INPUT_PARAMETER,) + SENSOR_PARAMETERS + (
    ("modes", "modal.modes", int, "", "number of modes N"),
    ("solver_step", "modal.dt", float, "s", "RK4 step; 0: automatic 0.25/omega_N"),
    ("steepness_limit", "modal.steepness_limit", float, "", "max |d eta/dx| of the validity monitor"),
)

SPH_PARAMETERS = TANK_PARAMETERS + (INPUT_PARAMETER,) + SENSOR_PARAMETERS + (
    ("resolution", "sph.resolution", float, "", "particles over the depth, h/dx"),
    ("sph_viscosity", "sph.viscosity", float, "m2/s", "SPH viscosity nu_sph"),
    ("eps_over_dx", "sph.eps_over_dx", float, "", "smoothing length / particle spacing"),
    ("cfl", "sph.cfl", float, "", "CFL number, dt = cfl eps/c0"),
    ("sound_speed", "sph.sound_speed", float, "m/s", "c0; 0: 10 sqrt(gravity_bound h) (the master passes the scene's rule)"),
    ("gravity_bound", "sph.gravity_bound", float, "m/s2", "largest effective gravity of the motion"),
    ("walls", "sph.walls", str, "", "wall treatment: ghosts (fixed ghosts) or mirror (mirror particles)"),
    ("shifting", "sph.shifting", int, "", "1: delta-plus-SPH particle shifting and tensile instability control"),
    ("with_roll", "motion.roll", int, "", "1: evaluate the rotational body-force terms"),
    ("block_width", "sph.block[0]", float, "m", "dam-break block width; 0: a layer of depth h"),
    ("block_height", "sph.block[1]", float, "m", "dam-break block height"),
    ("snapshot_interval", "sph.snapshot_interval", float, "s", "VTK snapshot interval; 0: none"),
    ("settle", "sph.settle", float, "s", "damped settling of a layer at rest before t = 0"),
    ("snapshot_dir", "sph.snapshot_dir", str, "", "folder of the VTK snapshots"),
)
_RAMP = tuple(p for p in MOTION_PARAMETERS if p[0] in ("ramp_start", "ramp_duration"))
SHIP_PARAMETERS = (
    ("roll_inertia", "ship.roll_inertia", float, "kg.m2", "roll inertia I of the ship without the tank liquid"),
    ("roll_damping", "ship.roll_damping", float, "N.m.s", "linear roll damping b [N m s/rad]"),
    ("roll_stiffness", "ship.roll_stiffness", float, "N.m", "roll stiffness c [N m/rad] without the tank liquid"),
    ("liquid_inertia", "ship.liquid_inertia", float, "kg.m2",
     "frozen tank liquid's inertia about the roll axis, moved to the ship side (0: none)"),
    ("wave_kind", "ship.wave_moment.spectrum", str, "",
     "wave moment: harmonic; jonswap (an irregular sea, motion.wave_moment); table (wave_table)"),
    ("wave_amplitude", "ship.wave_moment.amplitude", float, "N.m",
     "wave roll moment amplitude (jonswap: its significant amplitude 2 sqrt(m0))"),
    ("wave_omega", "ship.wave_moment.omega", float, "rad/s", "wave roll moment frequency (jonswap: the peak's)"),
    ("wave_phase", "ship.wave_moment.phase", float, "rad", "wave roll moment phase (harmonic)"),
    ("wave_peak_enhancement", "ship.wave_moment.peak_enhancement", float, "", "JONSWAP gamma, 1..7"),
    ("wave_seed", "ship.wave_moment.seed", int, "", "seed of the sea's random phases and frequencies (jonswap)"),
    ("wave_components", "ship.wave_moment.components", int, "", "components of the synthesised sea (jonswap)"),
    ("wave_table", "ship.wave_moment.table", str, "", "CSV wave moment table t,M (table)"),
    INPUT_PARAMETER,
) + _RAMP
DEFAULT_SCENE = "lr1"  # the FMUs' start values and default experiment: `slosh run lr1`
DEFAULT_SHIP_SCENE = "antiroll"  # ShipRoll's start values: the anti-roll tank's model ship (docs/ship.md)


# units of the inputs and outputs (FMI UnitDefinitions; "" : dimensionless)
PROFILE_X = tuple(k / 100 for k in range(101))  # x/L of the free-surface profile output (FMI 3.0)
UNITS = {"tank_moment": "N.m", "eta_profile": "m", "sway": "m", "sway_vel": "m/s", "sway_acc": "m/s2", "heave": "m", "heave_vel": "m/s",
         "heave_acc": "m/s2", "roll": "rad", "roll_rate": "rad/s", "roll_acc": "rad/s2",
         "eta_095": "m", "eta_099": "m", "eta_100": "m", "force_x": "N", "force_y": "N", "moment": "N.m", "ship_moment": "N.m",
         "time_step": "s", "time_step_min": "s", "rho_min": "kg/m3", "rho_max": "kg/m3", "kinetic_energy": "J",
         **{p: "Pa" for p in SENSOR_OUTPUTS + SENSOR_PEAKS}}
DIAGNOSTIC_OUTPUTS = ("particles", "time_step", "time_step_min", "rho_min", "rho_max", "kinetic_energy", "mach",
                      "steps", "wall_reflections")


def parameter_name(params, field: str) -> str:
    """FMU parameter behind a scene field (for error messages), or the field itself."""
    for name, f, *_ in params:
        if field == f or field == f.split("[")[0]:
            return name
    return field


def fmi_type(value) -> str:
    """The FMI type name of a parameter value (str, int or float)."""
    return "String" if isinstance(value, str) else "Integer" if isinstance(value, int) else "Real"


def motion_values(scene: Scene) -> dict:
    m = scene.motion
    out = {"roll_axis_x": m.axis[0], "roll_axis_y": m.axis[1], "ramp_start": m.ramp_start,
           "ramp_duration": m.ramp_duration, "motion_table": ""}
    if m.table is not None:
        out["motion_table"] = str((Path(scene.base_dir) / m.table).resolve())
    for dof in ("sway", "heave", "roll"):
        d = getattr(m, dof)
        out[f"{dof}_amplitude"] = 0.0 if d is None else d.amplitude
        out[f"{dof}_omega"] = 1.0 if d is None else d.omega
        out[f"{dof}_phase"] = 0.0 if d is None else d.phase
    return out


def input_mode(scene: Scene, ship=False) -> str:
    """input_mode of an FMU in the scene's run: run.inputs = "linear" makes a
    solver interpolate under Gauss-Seidel (its inputs come from FMUs stepped
    before it, at the step's end) and extrapolate under Jacobi; ShipRoll steps
    before the solvers, so it extrapolates under both."""
    if scene.run.inputs == "hold":
        return "hold"
    return "extrapolate" if ship or scene.run.coupling == "jacobi" else "interpolate"


def sensor_values(scene: Scene) -> dict:
    """The sensor parameters of a scene: its [sensors] in slots 1 .. n, the rest at (0, 0)."""
    out = {"sensor_count": len(scene.sensors)}
    for k in range(1, SENSOR_SLOTS + 1):
        s = scene.sensors[k - 1] if k <= len(scene.sensors) else None
        out[f"sensor_{k}_x"], out[f"sensor_{k}_y"] = (s.x, s.y) if s else (0.0, 0.0)
    return out


def sensor_columns(scene: Scene) -> dict:
    """FMU output -> the scene's signal name: p_k -> p_<name>, p_k_peak ->
    p_<name>_peak for the sensors in use."""
    out = {}
    for k, s in enumerate(scene.sensors, start=1):
        out[f"p_{k}"], out[f"p_{k}_peak"] = f"p_{s.name}", f"p_{s.name}_peak"
    return out


def modal_values(scene: Scene) -> dict:
    t, f, md = scene.tank, scene.fluid, scene.modal
    return {"input_mode": input_mode(scene), "tank_length": t.length, "tank_breadth": t.breadth, "tank_height": t.height,
            "fluid_depth": f.depth, "fluid_density": f.density, "fluid_viscosity": f.viscosity,
            "roll_axis_x": scene.motion.axis[0], "roll_axis_y": scene.motion.axis[1],
            "modes": md.modes, "solver_step": md.dt, "steepness_limit": md.steepness_limit, **sensor_values(scene)}


def sph_values(scene: Scene, snapshot_dir="", sound_speed=None) -> dict:
    """SPHSloshing's parameter values; sound_speed [m/s]: the c0 the master
    chose (cosim.ship_loop.sound_speed), else the scene's sph.sound_speed
    (0: the FMU's own 10 sqrt(gravity_bound h))."""
    sp = scene.sph
    c0 = sp.sound_speed if sound_speed is None else sound_speed
    shared = {n for n, *_ in TANK_PARAMETERS + (INPUT_PARAMETER,) + SENSOR_PARAMETERS}
    return {**{k: v for k, v in modal_values(scene).items() if k in shared},
            "resolution": sp.resolution, "sph_viscosity": sp.viscosity, "eps_over_dx": sp.eps_over_dx,
            "cfl": sp.cfl, "sound_speed": c0, "gravity_bound": scene.gravity_bound(),
            "walls": sp.walls, "shifting": int(sp.shifting),
            "with_roll": int(scene.rolls),
            "block_width": sp.block[0] if sp.block else 0.0, "block_height": sp.block[1] if sp.block else 0.0,
            "snapshot_interval": sp.snapshot_interval, "settle": sp.settle, "snapshot_dir": str(snapshot_dir)}


def motion_section(p) -> dict:
    """Scene [motion] table from TankMotion parameter values (p: name -> value).
    A degree of freedom of zero amplitude is left out, so it costs nothing."""
    d = {"ramp": {"start": p["ramp_start"], "duration": p["ramp_duration"]}}
    if p["motion_table"]:
        d["table"] = p["motion_table"]
        return d
    for dof in ("sway", "heave", "roll"):
        if p[f"{dof}_amplitude"] != 0.0:
            d[dof] = {"amplitude": p[f"{dof}_amplitude"], "omega": p[f"{dof}_omega"],
                      "phase": p[f"{dof}_phase"]}
    if "roll" in d:
        d["roll"]["axis"] = [p["roll_axis_x"], p["roll_axis_y"]]
    return d


def ship_values(scene: Scene) -> dict:
    """ShipRoll's parameters of a scene with [ship]: with ship.coupling =
    "split" the frozen liquid's roll inertia I_l (motion.still_liquid) is on
    the ship side, and the solvers' `ship_moment` (moment + I_l roll_acc) is
    its tank_moment; with "whole" I_l = 0 and tank_moment is the `moment`."""
    from motion.still_liquid import liquid_roll_inertia

    s, m, w, sea = scene.ship, scene.motion, scene.ship.wave_moment, scene.ship.sea
    split = s.coupling == "split" and bool(scene.run.solvers)
    spec = sea or SeaSpec("jonswap")  # a harmonic's sea parameters: unused, at their defaults
    wave = {"wave_peak_enhancement": spec.peak_enhancement, "wave_seed": spec.seed, "wave_components": spec.components,
            "wave_table": "" if spec.table is None else str((Path(scene.base_dir) / spec.table).resolve()),
            "wave_kind": "harmonic" if sea is None else sea.kind,
            "wave_amplitude": w.amplitude if sea is None else sea.significant_amplitude,
            "wave_omega": w.omega if sea is None else sea.peak_omega,
            "wave_phase": w.phase if sea is None else 0.0}
    return {"roll_inertia": s.roll_inertia, "roll_damping": s.roll_damping, "roll_stiffness": s.roll_stiffness,
            "liquid_inertia": liquid_roll_inertia(**scene.liquid) if split else 0.0, **wave,
            "ramp_start": m.ramp_start, "ramp_duration": m.ramp_duration, "input_mode": input_mode(scene, ship=True)}


def roll_ship(p: dict):
    """motion.ship_roll.RollShip of ShipRoll's parameter values p (as ship_values gives them)."""
    from motion.ship_roll import RollShip
    from motion.wave_moment import jonswap_components, read_moment_table

    kind = p.get("wave_kind", "harmonic")
    comps = jonswap_components(p["wave_amplitude"], p["wave_omega"], p["wave_peak_enhancement"], p["wave_seed"],
                               p["wave_components"]) if kind == "jonswap" else ()
    table = read_moment_table(p["wave_table"]) if kind == "table" else ()
    return RollShip(p["roll_inertia"], p["roll_damping"], p["roll_stiffness"], p["wave_amplitude"],
                    p["wave_omega"], p["wave_phase"], p["ramp_start"], p["ramp_duration"], p["liquid_inertia"],
                    comps, table)


def default_values() -> dict:
    """Start values of every FMU parameter: those the master sets for the
    default scene under Jacobi coupling, the order of fixed-step hosts (fmpy's
    SSP runner, libcosim, ecos); ShipRoll's those of the built-in ship
    (DEFAULT_SHIP_SCENE: a ship that makes sense on its own), but for the ramp,
    which every FMU shares with the default scene."""
    from scene import load_scene

    scene = load_scene(DEFAULT_SCENE)
    ship = {k: v for k, v in ship_values(load_scene(DEFAULT_SHIP_SCENE)).items()
            if k not in ("ramp_start", "ramp_duration", "input_mode")}
    return {**motion_values(scene), **modal_values(scene), **sph_values(scene), **ship,
            "input_mode": "extrapolate"}  # right in a host that steps every FMU from the last outputs (Jacobi)


def default_experiment():
    """(start, stop, step) [s] of the default scene's run."""
    from scene import load_scene

    run = load_scene(DEFAULT_SCENE).run
    return 0.0, run.t_end, run.comm_step


# FMI unit definitions: exponents of the SI base units (and rad)
BASE_UNITS = {"m": {"m": 1}, "s": {"s": 1}, "rad": {"rad": 1}, "m/s": {"m": 1, "s": -1},
              "m/s2": {"m": 1, "s": -2}, "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2},
              "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2}, "J": {"kg": 1, "m": 2, "s": -2},
              "kg/m3": {"kg": 1, "m": -3}, "m2/s": {"m": 2, "s": -1},
              "kg.m2": {"kg": 1, "m": 2}, "N.m.s": {"kg": 1, "m": 2, "s": -1}, "Pa": {"kg": 1, "m": -1, "s": -2}}


def unit_of(name: str) -> str:
    """Unit of an FMU variable ("" if dimensionless or not known)."""
    for n, _, _, unit, _ in MOTION_PARAMETERS + SPH_PARAMETERS + MODAL_PARAMETERS + SHIP_PARAMETERS:
        if n == name:
            return unit
    return UNITS.get(name, "")

"""The one mapping between scene fields and FMU parameters.

The master uses it to set parameters from a scene; the FMUs use it to rebuild
the scene sections from their parameters and validate them with
slosh.scene, so that a host gets the same checks and messages as the CLI."""

from slosh.scene import Scene

KINEMATICS = (
    "sway", "sway_vel", "sway_acc",
    "heave", "heave_vel", "heave_acc",
    "roll", "roll_rate", "roll_acc",
)
PROBE_OUTPUTS = {"eta_095": 0.95, "eta_099": 0.99, "eta_100": 1.0}
LOAD_OUTPUTS = ("force_x", "force_y", "moment")

# (FMU parameter, scene field, default, description); Real unless the default is int or str
MOTION_PARAMETERS = tuple(
    [(f"{dof}_{q}", f"motion.{dof}.{q}", dflt, f"{dof} {q} [{unit}]")
     for dof, aunit in (("sway", "m"), ("heave", "m"), ("roll", "rad"))
     for q, dflt, unit in (("amplitude", 0.0, aunit), ("omega", 1.0, "rad/s"), ("phase", 0.0, "rad"))]
    + [("roll_axis_x", "motion.roll.axis[0]", 0.0, "roll axis x0 in the tank frame [m]"),
       ("roll_axis_y", "motion.roll.axis[1]", 0.0, "roll axis y0 in the tank frame [m]"),
       ("ramp_start", "motion.ramp.start", 0.0, "ramp start t0 [s] (eq. III.10)"),
       ("ramp_duration", "motion.ramp.duration", 0.0, "ramp duration [s]; 0: no ramp"),
       ("motion_table", "motion.table", "", "CSV motion table t,x_T,y_T,theta (empty: harmonics)")]
)
TANK_PARAMETERS = (
    ("tank_length", "tank.length", 1.175, "tank length L [m]"),
    ("tank_breadth", "tank.breadth", 0.12, "tank breadth D [m]"),
    ("tank_height", "tank.height", 0.3, "tank height H [m]"),
    ("fluid_depth", "fluid.depth", 0.06, "filling depth h [m]"),
    ("fluid_density", "fluid.density", 1000.0, "liquid density [kg/m^3]"),
    ("fluid_viscosity", "fluid.viscosity", 0.94e-6, "kinematic viscosity nu [m^2/s]"),
    ("roll_axis_x", "motion.roll.axis[0]", 0.5875, "roll axis x0 for the moment [m]"),
    ("roll_axis_y", "motion.roll.axis[1]", 0.0, "roll axis y0 for the moment [m]"),
)
MODAL_PARAMETERS = TANK_PARAMETERS + (
    ("modes", "modal.modes", 32, "number of modes N"),
    ("solver_step", "modal.dt", 0.0, "RK4 step [s]; 0: automatic 0.25/omega_N"),
    ("steepness_limit", "modal.steepness_limit", 1.0, "max |d eta/dx| of the validity monitor"),
)

SPH_PARAMETERS = TANK_PARAMETERS + (
    ("resolution", "sph.resolution", 10.0, "particles over the depth, h/dx"),
    ("sph_viscosity", "sph.viscosity", 2.4e-4, "SPH viscosity nu_sph [m^2/s]"),
    ("eps_over_dx", "sph.eps_over_dx", 2.0, "smoothing length / particle spacing"),
    ("cfl", "sph.cfl", 1.5, "CFL number, dt = cfl eps/c0"),
    ("sound_speed", "sph.sound_speed", 0.0, "c0 [m/s]; 0: 10 sqrt(gravity_bound h)"),
    ("gravity_bound", "sph.gravity_bound", 9.81, "largest effective gravity of the motion [m/s^2]"),
    ("walls", "sph.walls", "ghosts", "wall treatment: ghosts (fixed ghosts) or mirror (mirror particles)"),
    ("shifting", "sph.shifting", 0, "1: delta-plus-SPH particle shifting and tensile instability control"),
    ("with_roll", "motion.roll", 0, "1: evaluate the rotational body-force terms"),
    ("block_width", "sph.block[0]", 0.0, "dam-break block width [m]; 0: a layer of depth h"),
    ("block_height", "sph.block[1]", 0.0, "dam-break block height [m]"),
    ("snapshot_interval", "sph.snapshot_interval", 0.0, "VTK snapshot interval [s]; 0: none"),
    ("settle", "sph.settle", 0.5, "damped settling of a layer at rest before t = 0 [s]"),
    ("snapshot_dir", "sph.snapshot_dir", "", "folder of the VTK snapshots"),
)
DIAGNOSTIC_OUTPUTS = ("particles", "time_step", "time_step_min", "rho_min", "rho_max", "kinetic_energy", "mach",
                      "steps", "wall_reflections")


def parameter_name(params, field: str) -> str:
    """FMU parameter behind a scene field (for error messages), or the field itself."""
    for name, f, _, _ in params:
        if field == f or field == f.split("[")[0]:
            return name
    return field


def motion_values(scene: Scene) -> dict:
    m = scene.motion
    out = {"roll_axis_x": m.axis[0], "roll_axis_y": m.axis[1], "ramp_start": m.ramp_start,
           "ramp_duration": m.ramp_duration, "motion_table": ""}
    if m.table is not None:
        from pathlib import Path
        out["motion_table"] = str((Path(scene.base_dir) / m.table).resolve())
    for dof in ("sway", "heave", "roll"):
        d = getattr(m, dof)
        out[f"{dof}_amplitude"] = 0.0 if d is None else d.amplitude
        out[f"{dof}_omega"] = 1.0 if d is None else d.omega
        out[f"{dof}_phase"] = 0.0 if d is None else d.phase
    return out


def modal_values(scene: Scene) -> dict:
    t, f, md = scene.tank, scene.fluid, scene.modal
    return {"tank_length": t.length, "tank_breadth": t.breadth, "tank_height": t.height,
            "fluid_depth": f.depth, "fluid_density": f.density, "fluid_viscosity": f.viscosity,
            "roll_axis_x": scene.motion.axis[0], "roll_axis_y": scene.motion.axis[1],
            "modes": md.modes, "solver_step": md.dt, "steepness_limit": md.steepness_limit}


def sph_values(scene: Scene, snapshot_dir="") -> dict:
    sp = scene.sph
    return {**{k: v for k, v in modal_values(scene).items() if k in {n for n, *_ in TANK_PARAMETERS}},
            "resolution": sp.resolution, "sph_viscosity": sp.viscosity, "eps_over_dx": sp.eps_over_dx,
            "cfl": sp.cfl, "sound_speed": sp.sound_speed, "gravity_bound": scene.gravity_bound(),
            "walls": sp.walls, "shifting": int(sp.shifting),
            "with_roll": int(scene.motion_config().has_roll),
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

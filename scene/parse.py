"""Scene files -> the typed Scene: every field validated here, once, before
any computation; each bad value raises SceneError naming the field and its
allowed range. FMU parameters set by a host go through the same functions
(fmus.adapter builds the dicts)."""

import math
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

from scene.fields import Section, SceneError
from scene.model import (BUILTIN, COUPLINGS, FMU_KINDS, FMU_PROBES, G, INPUTS, LARGEST_OF_1000, ON_INVALID, SEAS, SENSOR_SLOTS,
                         SHIP_COUPLINGS, SOLVERS, SUMS, WALLS, Dof, Fluid, ModalSpec, MotionSpec, PressureSensor,
                         RunSpec, Scene, SeaSpec, ShipSpec, SphSpec, Tank, first_natural_frequency)


def _dof(sec, omega_r, roll=False, unit="m", reference="omega_r"):
    """A harmonic: amplitude [unit], omega [rad/s] or omega_ratio (to `reference`), phase [rad]."""
    if sec is None:
        return None
    amp_hi = math.pi / 2 if roll else None
    amplitude = sec.num("amplitude", lo=0.0, hi=amp_hi, lo_open=False,
                        rng="in [0, pi/2) rad" if roll else f"in [0, inf) {unit}")
    has_w, has_r = "omega" in sec.data, "omega_ratio" in sec.data
    if has_w == has_r:
        raise SceneError(sec.name("omega"), f"give exactly one of omega [rad/s] or omega_ratio (to {reference})")
    if has_w:
        omega, ratio = sec.num("omega", lo=0.0), None
    else:
        ratio = sec.num("omega_ratio", lo=0.0)
        omega = ratio * omega_r
    phase = sec.num("phase", 0.0)
    return Dof(amplitude, omega, phase, ratio)


def tank_from_dict(d) -> Tank:
    t = d if isinstance(d, Section) else Section(d, "tank")
    tank = Tank(t.num("length", lo=0.0), t.num("breadth", lo=0.0), t.num("height", lo=0.0))
    t.finish()
    return tank


def fluid_from_dict(d, tank: Tank) -> Fluid:
    f = d if isinstance(d, Section) else Section(d, "fluid")
    fluid = Fluid(f.num("depth", lo=0.0, hi=tank.height, rng=f"in (0, tank.height = {tank.height:g}) m"),
                  f.num("density", 1000.0, lo=0.0), f.num("viscosity", 1.0e-6, lo=0.0, lo_open=False))
    f.finish()
    return fluid


def _point(value, field) -> tuple:
    """(x0, y0) [m] of a TOML list of two finite numbers, or a SceneError naming field."""
    if (not isinstance(value, list) or len(value) != 2 or not all(
            isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a) for a in value)):
        raise SceneError(field, f"must be [x0, y0], two finite numbers in m, got {value!r}")
    return float(value[0]), float(value[1])


def motion_from_dict(d, omega_r: float, default_axis) -> MotionSpec:
    """[motion]: harmonics (omega or omega_ratio x omega_r), roll axis, ramp, or a table."""
    m = d if isinstance(d, Section) else Section(d, "motion")
    sway_sec, heave_sec, roll_sec = m.sub("sway"), m.sub("heave"), m.sub("roll")
    sway, heave = _dof(sway_sec, omega_r), _dof(heave_sec, omega_r)
    roll = _dof(roll_sec, omega_r, roll=True)
    axis = tuple(float(a) for a in default_axis)
    if roll_sec is not None:
        axis = _point(roll_sec.get("axis", list(axis)), "motion.roll.axis")
    for sec in (sway_sec, heave_sec, roll_sec):
        if sec is not None:
            sec.finish()
    r = m.sub("ramp") or Section({}, "motion.ramp")
    ramp_start = r.num("start", 0.0, lo=0.0, lo_open=False)
    ramp_duration = r.num("duration", 0.0, lo=0.0, lo_open=False)
    r.finish()
    table = m.text("table", None)
    if table is not None and any(x is not None for x in (sway, heave, roll)):
        raise SceneError("motion.table", "a motion table replaces [motion.sway/heave/roll]; give one or the other")
    m.finish()
    return MotionSpec(sway, heave, roll, axis, ramp_start, ramp_duration, table)


def ship_from_dict(d) -> ShipSpec:
    """[ship]: one-degree-of-freedom roll of the ship without the tank liquid
    (issue 12): inertia > 0 [kg m^2], damping >= 0 [N m s/rad], stiffness > 0
    [N m/rad], roll axis [x0, y0] in the tank frame [m], [ship.wave_moment]
    (amplitude [N m], omega or omega_ratio to sqrt(c/I), phase) and the
    coupling of the liquid's inertia (SHIP_COUPLINGS)."""
    s = d if isinstance(d, Section) else Section(d, "ship")
    inertia = s.num("roll_inertia", lo=0.0, rng="in (0, inf) kg m^2")
    damping = s.num("roll_damping", lo=0.0, lo_open=False, rng="in [0, inf) N m s/rad")
    stiffness = s.num("roll_stiffness", lo=0.0, rng="in (0, inf) N m/rad")
    axis = _point(s.get("roll_axis"), "ship.roll_axis")
    coupling = s.text("coupling", "split")
    if coupling not in SHIP_COUPLINGS:
        raise SceneError("ship.coupling", f"must be one of {list(SHIP_COUPLINGS)}, got {coupling!r}")
    ws = s.sub("wave_moment", required=True)
    wave, sea = _wave_moment(ws, math.sqrt(stiffness / inertia))
    ws.finish()
    s.finish()
    return ShipSpec(inertia, damping, stiffness, axis, wave, coupling, sea)


def _wave_moment(ws: Section, omega_n: float):
    """([ship.wave_moment] as a harmonic Dof, SeaSpec or None). A harmonic:
    amplitude, omega or omega_ratio (to omega_n), phase. spectrum = "jonswap":
    significant_amplitude [N m], peak_omega or peak_omega_ratio, peak_enhancement
    in [1, 7] (DNV-RP-C205 3.5.5), seed, components in [10, 10000]; its Dof is
    the most probable largest amplitude of 1000 at the peak (a bound for the
    SPH sound speed). table = CSV of t [s], M [N m]; its Dof: the natural
    frequency, amplitude unknown until the table is read (check_sea_table)."""
    reference = "the ship's natural roll frequency sqrt(roll_stiffness/roll_inertia)"
    kind = ws.text("spectrum", None)
    table = ws.text("table", None)
    if kind is not None and table is not None:
        raise SceneError(ws.name("table"), "give either spectrum or table, not both")
    if table is not None:
        return Dof(0.0, omega_n), SeaSpec("table", table=table)
    if kind is None:
        return _dof(ws, omega_n, unit="N m", reference=reference), None
    if kind != "jonswap":
        raise SceneError(ws.name("spectrum"), f"must be \"jonswap\" (or give table, or a harmonic), got {kind!r}")
    hs = ws.num("significant_amplitude", lo=0.0, rng="in (0, inf) N m")
    has_w, has_r = "peak_omega" in ws.data, "peak_omega_ratio" in ws.data
    if has_w == has_r:
        raise SceneError(ws.name("peak_omega"), f"give exactly one of peak_omega [rad/s] or peak_omega_ratio "
                         f"(to {reference})")
    wp = ws.num("peak_omega", lo=0.0) if has_w else ws.num("peak_omega_ratio", lo=0.0) * omega_n
    gamma = ws.num("peak_enhancement", SeaSpec.peak_enhancement, lo=1.0, hi=7.0, lo_open=False, hi_open=False)
    seed = ws.integer("seed", SeaSpec.seed, lo=0, hi=2**32 - 1)
    n = ws.integer("components", SeaSpec.components, lo=10, hi=10000)
    return Dof(LARGEST_OF_1000 * hs, wp), SeaSpec("jonswap", hs, wp, gamma, seed, n)


SPH_HOLD_STEP, SPH_LINEAR_STEP = 0.005, 0.002  # [s] the longest steps at which the SPH tank takes I_l/I = 0.5


def sph_inertia_ratio(inputs: str, comm_step: float) -> float:
    """Largest liquid-to-ship roll inertia ratio I_l/I with the SPH tank at
    which the exchange stays within 5% of the modal tank's roll (measured,
    benchmarks/ship_coupling.py, docs/ship.md): 0.5 at communication steps up
    to 0.005 s with held inputs or up to 0.002 s with linear ones; 0.1 at
    longer steps (the weakly compressible liquid's late inertial reaction:
    7-19% off at 0.5 with linear inputs at 0.005 and 0.01 s, 8% with held
    ones at 0.01 s)."""
    return 0.5 if comm_step <= (SPH_HOLD_STEP if inputs == "hold" else SPH_LINEAR_STEP) else 0.1


def check_ship(ship: ShipSpec, motion: MotionSpec, solvers, tank: Tank, fluid: Fluid,
               inputs="linear", comm_step=0.01) -> None:
    """What a scene with [ship] may not hold: a prescribed roll (or a motion
    table, which prescribes it), more than one solver (each needs its own
    ship), an SPH liquid of more than sph_inertia_ratio() times the ship's
    roll inertia (the weakly compressible liquid's inertial reaction arrives
    through its sound speed, over ~h/c0, so no exchange over a step is exact;
    beyond the ratio the roll errs by more than 5% or grows: measured), or a
    liquid whose heeling stiffness c_l (motion.still_liquid) reaches the
    ship's: the ship would capsize statically."""
    from motion.still_liquid import liquid_roll_inertia, liquid_roll_stiffness

    if motion.roll is not None:
        raise SceneError("motion.roll", "a scene with [ship] computes the roll (ShipRoll): "
                         "remove [motion.roll] or [ship]; prescribed sway and heave may stay")
    if motion.table is not None:
        raise SceneError("motion.table", "a motion table prescribes the roll, which [ship] computes: "
                         "give harmonic sway/heave with [ship]")
    if len(solvers) > 1:
        raise SceneError("run.solvers", f"with [ship] at most one solver (each solver needs its own ship; "
                         f"run them one after the other), got {list(solvers)!r}")
    if "sph" in solvers:
        i_l = liquid_roll_inertia(tank.length, tank.breadth, fluid.depth, fluid.density, ship.roll_axis)
        ratio = sph_inertia_ratio(inputs, comm_step)
        if i_l > ratio * ship.roll_inertia:
            raise SceneError("ship.roll_inertia", f"= {ship.roll_inertia:g} kg m^2 is below 1/{ratio:g} "
                             f"of the liquid's roll inertia I_l = {i_l:.6g} kg m^2: with the SPH tank the exchange "
                             f"holds up to I_l/I = {ratio:g} at run.inputs = {inputs!r}, run.comm_step = "
                             f"{comm_step:g} s (0.5 at a step <= {SPH_HOLD_STEP:g} s with 'hold', "
                             f"<= {SPH_LINEAR_STEP:g} s with 'linear'; measured, docs/ship.md); "
                             f"allowed: [{i_l / ratio:.6g}, inf) kg m^2, or the modal tank")
    if solvers:
        c_l = liquid_roll_stiffness(tank.length, tank.breadth, fluid.depth, fluid.density, ship.roll_axis, G)
        if ship.roll_stiffness <= c_l:
            raise SceneError("ship.roll_stiffness", f"= {ship.roll_stiffness:g} N m/rad must exceed the "
                             f"liquid's heeling stiffness m g (h/2 - y0) + rho g D L^3/12 = {c_l:.6g} N m/rad "
                             f"(below it the ship capsizes with its tank); allowed: ({c_l:.6g}, inf) N m/rad")


def modal_from_dict(d) -> ModalSpec:
    md = d if isinstance(d, Section) else Section(d, "modal")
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
    sp = d if isinstance(d, Section) else Section(d, "sph")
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
    top = Section(raw, "")
    name = top.text("name", "scene")
    top.text("description", "")
    tank = tank_from_dict(top.sub("tank", required=True))
    fluid = fluid_from_dict(top.sub("fluid", required=True), tank)
    omega_r = first_natural_frequency(tank.length, fluid.depth)
    ship_sec = top.sub("ship")
    ship = None if ship_sec is None else ship_from_dict(ship_sec)
    motion = motion_from_dict(top.sub("motion") or Section({}, "motion"), omega_r,
                              (tank.length / 2.0, 0.0) if ship is None else ship.roll_axis)

    rs = top.sub("run", required=True)
    t_end = rs.num("t_end", lo=0.0)
    comm = rs.num("comm_step", 0.01, lo=0.0, hi=t_end, hi_open=False,
                  rng=f"in (0, run.t_end = {t_end:g}] s")
    solvers = rs.get("solvers", ["modal"])
    check_solvers(solvers, ship)
    coupling = rs.text("coupling", "gauss-seidel")
    if coupling not in COUPLINGS:
        raise SceneError("run.coupling", f"must be one of {list(COUPLINGS)}, got {coupling!r}")
    checkpoint_interval = rs.num("checkpoint_interval", 10.0, lo=0.0, lo_open=False)
    on_invalid = rs.text("on_invalid", "stop")
    if on_invalid not in ON_INVALID:
        raise SceneError("run.on_invalid", f"must be one of {list(ON_INVALID)}, got {on_invalid!r}")
    fmi = rs.integer("fmi", 2, lo=2, hi=3)
    inputs = rs.text("inputs", "linear")
    if inputs not in INPUTS:
        raise SceneError("run.inputs", f"must be one of {list(INPUTS)}, got {inputs!r}")
    fmu_kind = rs.text("fmu_kind", "auto")
    if fmu_kind not in FMU_KINDS:
        raise SceneError("run.fmu_kind", f"must be one of {list(FMU_KINDS)}, got {fmu_kind!r}")
    rs.finish()
    if ship is not None:
        check_ship(ship, motion, solvers, tank, fluid, inputs, comm)

    modal = modal_from_dict(top.sub("modal") or Section({}, "modal"))
    sph = sph_from_dict(top.sub("sph") or Section({}, "sph"), tank, fluid)
    pr = top.sub("probes") or Section({}, "probes")
    probes = pr.get("x_over_L", list(FMU_PROBES))
    if (not isinstance(probes, list) or not probes or
            not all(isinstance(p, (int, float)) and not isinstance(p, bool) and 0.0 <= p <= 1.0 for p in probes)):
        raise SceneError("probes.x_over_L", f"must be a non-empty list of numbers in [0, 1], got {probes!r}")
    if tuple(float(p) for p in probes) != FMU_PROBES:  # the FMUs compute these probes and no others
        raise SceneError("probes.x_over_L", f"= {probes!r}: the FMUs' probe outputs (eta_095, eta_099, eta_100) "
                         f"sit at x/L = 0.95, 0.99 and 1 and no other probe is computed; allowed "
                         f"{list(FMU_PROBES)} (or leave [probes] out)")
    pr.finish()
    sensors, impact_threshold, impact_separation = sensors_from_dict(top.sub("sensors") or Section({}, "sensors"),
                                                                     tank)
    out = top.sub("output") or Section({}, "output")
    plots = out.boolean("plots", True)
    out.finish()
    top.finish()

    run = RunSpec(t_end, comm, tuple(solvers), coupling, checkpoint_interval, on_invalid, fmi, inputs, fmu_kind)
    scene = Scene(name, tank, fluid, motion, run, modal, sph, tuple(float(p) for p in probes), plots, str(base_dir),
                  ship, sensors, impact_threshold, impact_separation)
    scene = check_table_end(scene)
    geff, when = scene.min_effective_gravity()
    if geff <= 0.0:
        where = "motion.table" if motion.table is not None else "motion.heave.amplitude"
        raise SceneError(where, f"the effective gravity normal to the tank bottom reaches {geff:.3g} m/s^2 "
                         f"at t = {when:.4g} s: the liquid would leave the bottom, which neither solver models; "
                         f"allowed: g cos(theta) + heave_acc cos(theta) - sway_acc sin(theta) > 0 "
                         f"(harmonic heave: amplitude omega^2 < g = {G} m/s^2)")
    return scene


def sensors_from_dict(sec: Section, tank: Tank) -> tuple:
    """[sensors]: pressure = [{name, x, y}, ...],
    named points [m] in the tank frame, inside the tank or on its walls
    (0 <= x <= L, 0 <= y <= H), names of letters, digits and _ (the signal
    is p_<name>), distinct, at most SENSOR_SLOTS; impact_threshold [Pa] > 0
    or None (Scene.impact_threshold's default); impact_separation [s] >= 0,
    default 0.1 s: runs above the threshold closer than it are one impact
    (cosim.impacts).
    Returns (sensors, impact_threshold, impact_separation)."""
    raw = sec.get("pressure", [])
    threshold = sec.num("impact_threshold", None, lo=0.0)
    separation = sec.num("impact_separation", 0.1, lo=0.0, lo_open=False)
    sec.finish()
    if not isinstance(raw, list) or len(raw) > SENSOR_SLOTS:
        raise SceneError("sensors.pressure", f"must be a list of at most {SENSOR_SLOTS} tables "
                         f"{{name, x, y}}, got {raw!r}")
    out, names = [], set()
    for i, item in enumerate(raw):
        pt = Section(item, f"sensors.pressure[{i}]")
        name = pt.text("name")
        if not name or not all(c.isalnum() or c == "_" for c in name) or not name.isascii():
            raise SceneError(pt.name("name"), f"must be a non-empty name of letters, digits and _ "
                             f"(the signal is p_<name>), got {name!r}")
        if name in names:
            raise SceneError(pt.name("name"), f"= {name!r} names two sensors; each name must be distinct")
        names.add(name)
        x = pt.num("x", lo=0.0, hi=tank.length, lo_open=False, hi_open=False,
                   rng=f"in [0, tank.length = {tank.length:g}] m (inside the tank or on a wall)")
        y = pt.num("y", lo=0.0, hi=tank.height, lo_open=False, hi_open=False,
                   rng=f"in [0, tank.height = {tank.height:g}] m (inside the tank or on a wall)")
        pt.finish()
        out.append(PressureSensor(name, x, y))
    return tuple(out), threshold, separation


def check_solvers(solvers, ship) -> None:
    """run.solvers: distinct names from SOLVERS, at least one unless the ship runs alone."""
    if (not isinstance(solvers, list) or (not solvers and ship is None)
            or any(s not in SOLVERS for s in solvers) or len(set(solvers)) != len(solvers)):
        what = "a list" if ship is not None else "a non-empty list"  # [ship] alone: no solver
        raise SceneError("run.solvers", f"must be {what} of distinct names from {list(SOLVERS)}, got {solvers!r}")


def check_table_end(scene: Scene) -> Scene:
    """run.t_end within a motion table and a wave-moment table, where they
    are given; returns the scene with a wave-moment table's bound (its
    largest |M|) in ship.wave_moment."""
    if scene.motion.table is not None:
        tab = scene.motion_config().table
        if scene.run.t_end > tab.time[-1]:
            raise SceneError("run.t_end", f"= {scene.run.t_end:g} s lies beyond the end of the motion table "
                             f"({tab.time[-1]:g} s)")
    sea = None if scene.ship is None else scene.ship.sea
    if sea is not None and sea.kind == "table":
        import numpy as np

        from motion.wave_moment import read_moment_table

        try:
            t, m = read_moment_table(Path(scene.base_dir) / sea.table)
        except (OSError, ValueError, IndexError) as exc:
            raise SceneError("ship.wave_moment.table", f"cannot be read: {exc}") from None
        if scene.run.t_end > t[-1]:
            raise SceneError("run.t_end", f"= {scene.run.t_end:g} s lies beyond the end of the wave-moment table "
                             f"({t[-1]:g} s)")
        wave = replace(scene.ship.wave_moment, amplitude=float(np.max(np.abs(m))))
        scene = replace(scene, ship=replace(scene.ship, wave_moment=wave))
    return scene


def with_run(scene: Scene, solvers=None, t_end=None) -> Scene:
    """The scene with run.solvers and/or run.t_end [s] replaced, checked as in a scene file."""
    run = scene.run
    if solvers is not None:
        check_solvers(list(solvers), scene.ship)
        if scene.ship is not None:
            check_ship(scene.ship, scene.motion, list(solvers), scene.tank, scene.fluid, run.inputs, run.comm_step)
        run = replace(run, solvers=tuple(solvers))
    if t_end is not None:
        if not (math.isfinite(t_end) and t_end >= run.comm_step):
            raise SceneError("run.t_end", f"= {t_end!r} is out of range: allowed >= run.comm_step = "
                             f"{run.comm_step:g} s (finite)")
        run = replace(run, t_end=float(t_end))
    out = replace(scene, run=run)
    check_table_end(out)
    return out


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
        folder = resources.files(__package__).joinpath("builtin")
        text, base = folder.joinpath(f"{name_or_path}.toml").read_text(), str(folder)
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

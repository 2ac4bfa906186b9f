"""Helpers shared by the FMU models: variable registration, validation
through scene, the translation of Python errors into FMI status, and
`fmu_class`, which makes an FMU class of a model for FMI 2.0 or 3.0 (the
model's API attribute: fmus.fmi2_api or fmus.fmi3_api).

pythonfmu turns an exception escaping a callback into fmi2Fatal and drops the
instance, so every callback that can fail goes through `guarded`: the error
is logged at fmi2Error and do_step answers False, which the FMI layer returns
as fmi2Discard. An instance whose parameters were refused at
exitInitializationMode keeps refusing every step, with the same message.
exitInitializationMode itself answers fmi2OK: pythonfmu 0.7 can answer only
fmi2OK or fmi2Fatal there, and libcosim aborts its process on fmi2Fatal
(measured). pythonfmu forwards log messages only to a host that turned
logging on, so every error is also written as one line on stderr (the
host's), unless the host collects the log itself and says so by setting
SLOSH_FMU_ECHO=0 (cosim.slave does)."""

import math
import os
import sys
import traceback

import numpy as np

from fmus.archive import pack, unpack
from fmus.parameters import (INPUT_MODES, KINEMATICS, PROBE_OUTPUTS, PROFILE_X, SENSOR_OUTPUTS, SENSOR_PEAKS,
                             parameter_name)
from scene import G


SOLVER_OUTPUT_DESCRIPTIONS = {
    "eta_095": "free-surface elevation at x/L = 0.95 [m above still level]",
    "eta_099": "free-surface elevation at x/L = 0.99 [m above still level]",
    "eta_100": "free-surface elevation at the right wall x/L = 1 [m above still level]",
    "force_x": "liquid force on the tank along tank x [N]",
    "force_y": "liquid force on the tank along tank y [N]",
    "moment": "liquid moment on the tank about the roll axis, counter-clockwise [N m]",
    "ship_moment": "moment + I_l roll_acc [N m]: the moment less the frozen liquid's inertial part -I_l roll_acc "
                   "(I_l = rho D int r^2 about the roll axis), for a ShipRoll whose liquid_inertia is I_l",
    **{p: f"pressure at sensor {k} (sensor_{k}_x, sensor_{k}_y) at the communication point [Pa]; 0 unused"
       for k, p in enumerate(SENSOR_OUTPUTS, start=1)},
}
SENSOR_PEAK_DESCRIPTIONS = {
    p: f"largest pressure at sensor {k} over the SPH steps of the last communication step [Pa]; 0 unused"
    for k, p in enumerate(SENSOR_PEAKS, start=1)}


def sensor_points(slave, tank) -> list:
    """(x, y) [m] of the sensors in use, validated as a scene's [sensors]
    (scene.parse.sensors_from_dict: inside the tank, at most the slots)."""
    from scene import SceneError
    from scene.fields import Section
    from scene.parse import sensors_from_dict

    n = slave.sensor_count
    if n == 0:
        return []
    if not 0 <= n <= len(SENSOR_OUTPUTS):
        raise SceneError("sensors.pressure", f"sensor_count = {n} is out of range: allowed in [0, {len(SENSOR_OUTPUTS)}]")
    raw = [{"name": f"s{k}", "x": getattr(slave, f"sensor_{k}_x"), "y": getattr(slave, f"sensor_{k}_y")}
           for k in range(1, n + 1)]
    return [(s.x, s.y) for s in sensors_from_dict(Section({"pressure": raw}, "sensors"), tank)[0]]


def publish_sensors(slave, pressures, peaks=None) -> None:
    """Pressures [Pa] of the sensors in use to p_1 .. p_n (and their peaks to p_k_peak)."""
    for k, value in enumerate(pressures):
        setattr(slave, SENSOR_OUTPUTS[k], float(value))
    for k, value in enumerate(() if peaks is None else peaks):
        setattr(slave, SENSOR_PEAKS[k], float(value))


def tank_and_fluid(p):
    """Validated scene Tank and Fluid from the shared tank parameters (fmus.parameters)."""
    from scene import fluid_from_dict, tank_from_dict

    tank = tank_from_dict({"length": p["tank_length"], "breadth": p["tank_breadth"], "height": p["tank_height"]})
    fluid = fluid_from_dict({"depth": p["fluid_depth"], "density": p["fluid_density"],
                             "viscosity": p["fluid_viscosity"]}, tank)
    return tank, fluid


def register_parameters(slave, specs):
    """Register FMU parameters (fixed variability), started at the default scene's values."""
    from fmus.parameters import default_values

    start = default_values()
    for name, _, typ, unit, desc in specs:
        setattr(slave, name, typ(start[name]))
        kind = {str: "string", int: "integer", float: "real"}[typ]
        slave.register_variable(slave.API.variable(kind, name, "parameter", "fixed", desc))


def register_outputs(slave, names, descriptions=None, boolean=()):
    for name in names:
        setattr(slave, name, True if name in boolean else 0.0)
        desc = (descriptions or {}).get(name)
        if name in boolean:
            var = slave.API.variable("boolean", name, "output", "discrete", desc)
        else:
            var = slave.API.variable("real", name, "output", description=desc)
        slave.register_variable(var)


def register_kinematics(slave, causality):
    """The nine kinematics of DESIGN section 2 as inputs or outputs (SI units)."""
    for name in KINEMATICS:
        setattr(slave, name, 0.0)
        slave.register_variable(slave.API.variable("real", name, causality,
                                                   description=f"tank {name.replace('_', ' ')}"))


def start_solver(slave, parameters, outputs, descriptions) -> None:
    """The start of a solver model's __init__: no solver yet, not refused,
    not initialized, no warning given; its variables: the parameters, the
    nine kinematics as inputs, the outputs (`valid` boolean) and, in FMI
    3.0, the profile."""
    slave.author, slave.description = "slosh", slave.__doc__
    slave._refusal, slave._initialized, slave._solver, slave._warned = None, False, None, False
    slave._previous, slave._previous_dt = None, 0.0  # inputs of the last step (input_values)
    register_parameters(slave, parameters)
    register_kinematics(slave, "input")
    register_outputs(slave, outputs, descriptions, boolean=("valid",))
    register_profile(slave)
    slave.API.finish(slave)


def register_profile(slave) -> None:
    """The free-surface profile eta(x) at x/L = PROFILE_X as one array output,
    where the FMI version has arrays (3.0)."""
    if slave.API.ARRAYS:
        slave.eta_profile = np.zeros(len(PROFILE_X))
        slave.register_variable(slave.API.variable(
            "real", "eta_profile", "output", size=len(PROFILE_X),
            description=f"free-surface elevation at x/L = 0, {PROFILE_X[1]:g}, ..., 1 [m above still level]"))


def probe_points(slave) -> list:
    """x/L of the elevations a solver computes: the probes, then the profile (if any)."""
    return list(PROBE_OUTPUTS.values()) + (list(PROFILE_X) if slave.API.ARRAYS else [])


def publish_elevations(slave, values) -> None:
    """Elevations at probe_points(slave) [m] to the probe outputs and the profile."""
    for name, value in zip(PROBE_OUTPUTS, values):
        setattr(slave, name, float(value))
    if slave.API.ARRAYS:
        slave.eta_profile = np.asarray(values[len(PROBE_OUTPUTS):], dtype=float)


def publish_loads(slave, loads, roll_acc) -> None:
    """(force_x, force_y, moment) [N, N, N m] of a solver to its outputs, and
    ship_moment = moment + I_l roll_acc (roll_acc [rad/s^2] the solver's at
    the step's end) with I_l = motion.still_liquid's
    liquid_roll_inertia of the tank parameters (issue 12, item 3: a ship that
    carries I_l itself takes this moment; the frozen liquid's inertial part
    then never crosses the communication step)."""
    from motion.still_liquid import liquid_roll_inertia

    slave.force_x, slave.force_y, slave.moment = (float(v) for v in loads)
    inertia = liquid_roll_inertia(slave.tank_length, slave.tank_breadth, slave.fluid_depth, slave.fluid_density,
                                  (slave.roll_axis_x, slave.roll_axis_y))
    slave.ship_moment = slave.moment + inertia * roll_acc


def check_input_mode(slave) -> None:
    from scene import SceneError

    if slave.input_mode not in INPUT_MODES:
        raise SceneError("run.inputs", f"input_mode must be one of {list(INPUT_MODES)}, got {slave.input_mode!r}")


def input_values(slave, names, dt):
    """(inputs over the step from t to t + dt at its start, at its end or
    None when held) by the parameter input_mode (FMI 2.0 and 3.0 take no
    input derivatives, so the FMU reconstructs the slope from its inputs at
    the previous step, kept in _previous and _previous_dt):
    - hold: the inputs as set, held (first order in dt);
    - interpolate: the inputs were set at t + dt (Gauss-Seidel, from FMUs
      stepped first): linear from the previous step's to these;
    - extrapolate: the inputs were set at t (Jacobi, or upstream of the FMUs
      they come from): linear through the previous step's, to t + dt.
    Both linear modes are second order; the first step holds (step_inputs)."""
    now = [float(getattr(slave, n)) for n in names]
    prev, prev_dt = slave._previous, slave._previous_dt
    slave._previous, slave._previous_dt = now, dt
    return step_inputs(slave.input_mode, now, prev, dt, prev_dt)


def step_inputs(mode, now, prev, dt, prev_dt):
    """(start, end or None) of inputs `now` over a step of dt, the previous
    step's inputs `prev` (None: none yet) over prev_dt, by mode (input_values)."""
    if mode == "hold" or prev is None:
        return now, None
    if mode == "interpolate":
        return prev, now
    return now, [a + (a - b) * dt / prev_dt for a, b in zip(now, prev)]


def parameter_values(slave, specs) -> dict:
    return {name: getattr(slave, name) for name, *_ in specs}


def log_error(slave, message):
    """At fmi2Error in the FMU log, and on stderr (see the module's docstring)."""
    slave.log(message, slave.API.Status.error)
    if os.environ.get("SLOSH_FMU_ECHO", "1") != "0":
        print(f"{type(slave).__name__} '{slave.instance_name}': error: {message.splitlines()[0]}",
              file=sys.stderr, flush=True)


def guarded(slave, what, fn, *args):
    """Run fn(*args); on any exception log it at fmi2Error and return False."""
    if slave._refusal is not None:
        log_error(slave, slave._refusal)
        return False
    try:
        result = fn(*args)
        return True if result is None else bool(result)
    except Exception as exc:  # an FMU must not crash its host
        log_error(slave, f"{what} failed: {exc}\n{traceback.format_exc(limit=3)}")
        return False


def initialize(slave, build) -> None:
    """exitInitializationMode of a model: build() makes its state from the
    parameters and publishes the outputs. A bad parameter (SceneError) is
    refused naming the FMU parameter and its range, any other error with the
    FMU's name; the instance then refuses its steps (see the module's docstring)."""
    from scene import SceneError

    try:
        build()
        slave._initialized = True
    except SceneError as exc:
        refuse(slave, f"parameter {parameter_name(slave.PARAMETERS, exc.field)}: {exc}")
    except Exception as exc:
        refuse(slave, f"{type(slave).__name__} initialisation failed: {exc}")


def refuse(slave, message):
    """Mark the instance unusable (bad parameters): logged now and at every step."""
    slave._refusal = message
    log_error(slave, message)


def inputs_usable(slave, t) -> bool:
    """False, logged at fmi2Error, if kinematics inputs are NaN or infinite (named)
    or the effective gravity normal to the bottom (motion.effective_gravity) is
    <= 0: the liquid would leave the bottom."""
    from motion import effective_gravity

    bad = [n for n in KINEMATICS if not math.isfinite(getattr(slave, n))]
    if bad:
        log_error(slave, f"non-finite inputs {bad} at t = {t:g} s; step refused, state unchanged")
        return False
    geff = effective_gravity(np.array([getattr(slave, n) for n in KINEMATICS]), G)
    if geff <= 0.0:
        log_error(slave, f"effective gravity {geff:.4g} m/s^2 <= 0 at t = {t:g} s (heave_acc = "
                  f"{slave.heave_acc:.4g} m/s^2): the liquid would leave the tank bottom, which this solver "
                  f"does not model; step refused, state unchanged")
        return False
    return True


# --- FMU state (fmi2GetFMUstate / fmi2SetFMUstate / serialization) -------------
# pythonfmu (and pythonfmu3) keep the Python object returned by _get_fmu_state as
# the FMU state and serialize it with the class's static _fmu_state_to_bytes
# (fmus.archive). fmu_class binds the functions below to an FMU class; the
# solver (if any) has state()/restore().

def _setup_experiment(slave, start_time, stop_time=None, tolerance=None):
    slave._start = start_time


def _exit_initialization_mode(slave):
    initialize(slave, slave._build)


def fmu_class(model, api):
    """Class decorator of an FMU script: the FMU class `class Name(Fmi2Slave)`
    (or Fmi3Slave), pythonfmu's line that names it, becomes `model` on that
    base, with api (fmus.fmi2_api, fmus.fmi3_api), the FMU-state callbacks
    below, the start time kept as `_start` and exitInitializationMode through
    `initialize(slave, model._build)`. The model declares STATE_ATTRS (private
    attributes that evolve during a run) and PARAMETERS (its parameter specs,
    fmus.parameters)."""
    def wrap(base):
        cls = type(base.__name__, (model, base), {"API": api, "__module__": base.__module__,
                                                  "__qualname__": base.__qualname__, "__doc__": model.__doc__,
                                                  "setup_experiment": _setup_experiment,
                                                  "exit_initialization_mode": _exit_initialization_mode})
        cls.PARAMETER_NAMES = tuple(spec[0] for spec in model.PARAMETERS)
        cls._get_fmu_state = get_fmu_state
        cls._set_fmu_state = set_fmu_state
        cls._fmu_state_to_bytes = staticmethod(pack)
        cls._fmu_state_from_bytes = staticmethod(unpack)
        return cls
    return wrap


def get_fmu_state(slave) -> dict:
    """Variables, evolving private attributes and the solver state, as copies."""
    solver = getattr(slave, "_solver", None)
    return {"vars": {v.name: getattr(slave, v.name) for v in slave.vars.values()},
            "private": {a: getattr(slave, a) for a in slave.STATE_ATTRS},
            "solver": None if solver is None else solver.state()}


def set_fmu_state(slave, state: dict) -> None:
    """Restore a state from get_fmu_state. An instance that is not initialized,
    or was initialized with other parameters, is first rebuilt from the
    state's parameters (exit_initialization_mode)."""
    try:
        params = {n: state["vars"][n] for n in slave.PARAMETER_NAMES}
        rebuild = state["private"]["_initialized"] and (
            not slave._initialized or params != {n: getattr(slave, n) for n in params})
        for name, value in state["vars"].items():
            setattr(slave, name, value)
        if rebuild:
            slave._refusal = None
            slave.exit_initialization_mode()
        for name, value in state["private"].items():
            setattr(slave, name, value)
        if state["solver"] is not None and slave._refusal is None:
            slave._solver.restore(state["solver"])
    except Exception as exc:  # an FMU must not crash its host
        refuse(slave, f"fmi2SetFMUstate failed: {exc}")

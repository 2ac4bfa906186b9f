"""FMI 3.0 through pythonfmu3: the names of fmus/fmi2_api.py, for FMI 3.0
co-simulation FMUs. Real variables are Float64 with their unit
(fmus.parameters.unit_of) and the unit definitions; arrays are declared with
a fixed dimension; FMI 3.0 asks for the independent variable `time`."""

from pythonfmu3 import Boolean, DefaultExperiment, Dimension, Fmi3Causality, Fmi3Variability, Float64, Int32, String
from pythonfmu3.enums import Fmi3Status as Status
from pythonfmu3.unit import Unit

from fmus.parameters import BASE_UNITS, default_experiment, unit_of

VERSION = 3
ARRAYS = True
_KINDS = {"real": Float64, "integer": Int32, "string": String, "boolean": Boolean}


def variable(kind, name, causality, variability=None, description=None, size=None):
    """A pythonfmu3 variable (see fmus.fmi2_api.variable); size: a 1-D array of that length."""
    extra = {"unit": unit_of(name) or None} if kind == "real" else {}
    if size is not None:
        extra["dimensions"] = [Dimension(start=str(size))]
    return _KINDS[kind](name, causality=Fmi3Causality[causality], description=description,
                        variability=None if variability is None else Fmi3Variability[variability], **extra)


def finish(slave) -> None:
    """The independent variable `time`, the definitions of the units used and
    the default scene's experiment."""
    slave.time = 0.0
    slave.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                    variability=Fmi3Variability.continuous, description="simulation time [s]"))
    used = sorted({v.unit for v in slave.vars.values() if getattr(v, "unit", None)})
    slave.register_units([Unit(u, **BASE_UNITS[u]) for u in used])
    start, stop, step = default_experiment()
    slave.default_experiment = DefaultExperiment(start_time=start, stop_time=stop, step_size=step)

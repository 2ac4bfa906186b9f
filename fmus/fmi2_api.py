"""FMI 2.0 through pythonfmu: how the FMU models (fmus/tank_motion.py,
fmus/modal_sloshing.py, fmus/sph_sloshing.py) declare variables and log.
fmus/fmi3_api.py offers the same names for FMI 3.0; fmus.adapter.fmu_class
binds a model to one of them. Units and the default experiment are added to
the FMI 2.0 model description by fmus.build (pythonfmu has no units)."""

from pythonfmu import Boolean, Fmi2Causality, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status as Status

VERSION = 2
ARRAYS = False  # FMI 2.0 has scalar variables only
_KINDS = {"real": Real, "integer": Integer, "string": String, "boolean": Boolean}


def variable(kind, name, causality, variability=None, description=None, size=None):
    """A pythonfmu variable; kind: real, integer, string or boolean; causality
    and variability by their FMI names."""
    if size is not None:
        raise ValueError("FMI 2.0 has no array variables")
    return _KINDS[kind](name, causality=Fmi2Causality[causality], description=description,
                        variability=None if variability is None else Fmi2Variability[variability])


def finish(slave) -> None:
    """Nothing more to declare in FMI 2.0."""

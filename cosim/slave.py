"""A thin wrapper over fmpy's FMU2Slave and FMU3Slave: variables by name,
FMU log messages collected, and every FMI status checked in one place."""

import os
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       free)
from fmpy.fmi3 import FMU3Slave

_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
os.environ["SLOSH_FMU_ECHO"] = "0"  # this host collects the FMUs' log (fmus.adapter echoes errors otherwise)
_INSTANCES = {}  # instance name -> Slave: fmpy's logger proxy keeps one callback per process


def _dispatch_log(env, name, status, category, message):
    slave = _INSTANCES.get(name.decode("utf-8", "replace"))
    if slave is not None:
        slave.messages.append((_LABELS[status] if 0 <= status < 6 else str(status),
                               message.decode("utf-8", "replace")))


_CALLBACKS = fmi2CallbackFunctions()
_CALLBACKS.logger = fmi2CallbackLoggerTYPE(_dispatch_log)
_CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
_CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
try:
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(_CALLBACKS))
except ImportError:  # older fmpy: messages arrive unformatted
    pass


class FmuStepRefused(RuntimeError):
    """An FMU answered a call with fmi2Discard, fmi2Error or fmi2Fatal."""


class Slave:
    """One FMU instance (FMI 2.0; FMI 3.0 in Slave3; open_slave picks). `messages`
    keeps what the FMU logged, newest last. An array output is read as one
    output per element, `name[i]`."""

    SETTERS = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean", "String": "setString"}
    GETTERS = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean"}
    STATE = {"get": "getFMUstate", "set": "setFMUstate", "free": "freeFMUstate",
             "serialize": "serializeFMUstate", "deserialize": "deSerializeFMUstate"}

    def __init__(self, fmu_path, instance_name: str, description=None):
        self.name = instance_name
        self.description = description or read_model_description(str(fmu_path))
        self.unzip_dir = extract(str(fmu_path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.sizes = {v.name: int(v.dimensions[0].start) for v in self.description.modelVariables
                      if getattr(v, "dimensions", None)}
        self.outputs = [f"{v.name}[{i}]" if v.name in self.sizes else v.name
                        for v in self.description.modelVariables if v.causality == "output"
                        for i in range(self.sizes.get(v.name, 1))]
        self.messages = []
        self.fmu = self._instantiate()

    def _instantiate(self):
        _INSTANCES[self.name] = self
        fmu = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                        modelIdentifier=self.description.coSimulation.modelIdentifier, instanceName=self.name)
        fmu.instantiate(callbacks=_CALLBACKS, loggingOn=True)
        return fmu

    def last_message(self) -> str:
        return self.messages[-1][1] if self.messages else "(the FMU logged nothing)"

    def _call(self, what, fn, *args):
        seen = len(self.messages)
        try:
            return fn(*args)
        except FMICallException as exc:
            # the FMU's own error first: pythonfmu adds a generic one when it answers fmi2Fatal
            errors = [m for level, m in self.messages[seen:] if level == "ERROR"]
            says = errors[0] if errors else self.last_message()
            raise FmuStepRefused(f"{self.name}: {what} refused ({exc}); FMU says: {says}") from None

    def set(self, values: dict) -> None:
        """Set variables by name, dispatching on their FMI type."""
        by_type = {}
        for name, value in values.items():
            v = self.variables.get(name)
            if v is None:
                raise KeyError(f"{self.name} has no variable {name!r}")
            by_type.setdefault(v.type, ([], []))
            by_type[v.type][0].append(v.valueReference)
            by_type[v.type][1].append(value)
        for typ, (vrs, vals) in by_type.items():
            if typ == "String":
                vals = [str(x) for x in vals]
            self._call(f"set {typ}", getattr(self.fmu, self.SETTERS[typ]), vrs, vals)

    def get(self, names) -> list:
        """Values (floats) of scalar variables and array elements `name[i]`; an
        array is read once per call."""
        arrays, out = {}, []
        for name in names:
            base, _, index = name.partition("[")
            v = self.variables[base]
            getter = getattr(self.fmu, self.GETTERS[v.type])
            if index:
                if base not in arrays:
                    arrays[base] = self._call(f"get {base}", getter, [v.valueReference], self.sizes[base])
                out.append(float(arrays[base][int(index[:-1])]))
            else:
                out.append(float(self._call(f"get {name}", getter, [v.valueReference])[0]))
        return out

    def initialize(self, start_time: float, stop_time: float, parameters: dict) -> None:
        self._call("setupExperiment", self.fmu.setupExperiment, None, start_time, stop_time)
        self.set(parameters)
        self._call("enterInitializationMode", self.fmu.enterInitializationMode)
        self._call("exitInitializationMode", self.fmu.exitInitializationMode)

    def step(self, t: float, dt: float) -> None:
        self._call(f"doStep at t = {t:g} s", self.fmu.doStep, t, dt)

    # FMU state: in memory (opaque handle) and serialized (bytes)
    def get_state(self):
        return self._call("getFMUstate", getattr(self.fmu, self.STATE["get"]))

    def set_state(self, state) -> None:
        """fmi2SetFMUstate; pythonfmu cannot return an error from it, so a
        failure is read from the error the FMU logs."""
        seen = len(self.messages)
        self._call("setFMUstate", getattr(self.fmu, self.STATE["set"]), state)
        errors = [m for level, m in self.messages[seen:] if level == "ERROR"]
        if errors:
            raise FmuStepRefused(f"{self.name}: setFMUstate failed; FMU says: {errors[-1]}")

    def free_state(self, state) -> None:
        self._call("freeFMUstate", getattr(self.fmu, self.STATE["free"]), state)

    def save_state(self) -> bytes:
        state = self.get_state()
        try:
            return self._call("serializeFMUstate", getattr(self.fmu, self.STATE["serialize"]), state)
        finally:
            self.free_state(state)

    def load_state(self, data: bytes) -> None:
        state = self._call("deserializeFMUstate", getattr(self.fmu, self.STATE["deserialize"]), data)
        try:
            self.set_state(state)
        finally:
            self.free_state(state)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()
        if _INSTANCES.get(self.name) is self:
            del _INSTANCES[self.name]


class Slave3(Slave):
    """One FMI 3.0 co-simulation instance (fmpy's FMU3Slave), as Slave."""

    SETTERS = {"Float64": "setFloat64", "Int32": "setInt32", "Boolean": "setBoolean", "String": "setString"}
    GETTERS = {"Float64": "getFloat64", "Int32": "getInt32", "Boolean": "getBoolean"}
    STATE = {"get": "getFMUState", "set": "setFMUState", "free": "freeFMUState",
             "serialize": "serializeFMUState", "deserialize": "deserializeFMUState"}

    def _instantiate(self):
        def log(env, status, category, message):
            self.messages.append((_LABELS[status] if 0 <= status < 6 else str(status),
                                  message.decode("utf-8", "replace")))

        fmu = FMU3Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                        modelIdentifier=self.description.coSimulation.modelIdentifier, instanceName=self.name)
        fmu.instantiate(loggingOn=True, logMessage=log)
        return fmu

    def initialize(self, start_time: float, stop_time: float, parameters: dict) -> None:
        self.set(parameters)
        self._call("enterInitializationMode", self.fmu.enterInitializationMode, None, start_time, stop_time)
        self._call("exitInitializationMode", self.fmu.exitInitializationMode)


def open_slave(fmu_path, instance_name: str) -> Slave:
    """A Slave of the FMU's FMI version (2.0 or 3.0)."""
    description = read_model_description(str(fmu_path))
    cls = Slave3 if description.fmiVersion.startswith("3") else Slave
    return cls(fmu_path, instance_name, description)

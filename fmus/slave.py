"""A thin wrapper over fmpy's FMU2Slave: variables by name, FMU log messages
collected, and every FMI status checked in one place."""

import os
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       free)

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
    """One FMU instance. `messages` keeps what the FMU logged, newest last."""

    def __init__(self, fmu_path, instance_name: str):
        self.name = instance_name
        self.description = read_model_description(str(fmu_path))
        self.unzip_dir = extract(str(fmu_path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.outputs = [v.name for v in self.description.modelVariables if v.causality == "output"]
        self.messages = []
        _INSTANCES[instance_name] = self
        self.fmu = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.description.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        self.fmu.instantiate(callbacks=_CALLBACKS, loggingOn=True)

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
        setters = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
                   "Boolean": self.fmu.setBoolean, "String": self.fmu.setString}
        for typ, (vrs, vals) in by_type.items():
            if typ == "String":
                vals = [str(x) for x in vals]
            self._call(f"set {typ}", setters[typ], vrs, vals)

    def get(self, names) -> list:
        out = []
        for name in names:
            v = self.variables[name]
            getter = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                      "Boolean": self.fmu.getBoolean}[v.type]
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
        return self._call("getFMUstate", self.fmu.getFMUstate)

    def set_state(self, state) -> None:
        """fmi2SetFMUstate; pythonfmu cannot return an error from it, so a
        failure is read from the error the FMU logs."""
        seen = len(self.messages)
        self._call("setFMUstate", self.fmu.setFMUstate, state)
        errors = [m for level, m in self.messages[seen:] if level == "ERROR"]
        if errors:
            raise FmuStepRefused(f"{self.name}: setFMUstate failed; FMU says: {errors[-1]}")

    def free_state(self, state) -> None:
        self._call("freeFMUstate", self.fmu.freeFMUstate, state)

    def save_state(self) -> bytes:
        state = self.get_state()
        try:
            return self._call("serializeFMUstate", self.fmu.serializeFMUstate, state)
        finally:
            self.free_state(state)

    def load_state(self, data: bytes) -> None:
        state = self._call("deSerializeFMUstate", self.fmu.deSerializeFMUstate, data)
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

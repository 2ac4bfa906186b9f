"""The calling rules of FMI 2.0 and 3.0 that a strict host relies on
(fmus/strict, docs/fmus.md "What a host may call"): every misuse is answered
fmi2Error (fmi3Error) with one log line naming the rule and the values,
nothing is applied, and the next legal step equals that of an undisturbed
run, bit for bit. Through fmpy (a Python host) and libcosim (a C++ host)."""

import os
import subprocess
import sys

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)
from fmpy.fmi3 import FMU3Slave

from fmus.strict import compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="the FMUs are built without the layer (no C compiler)")
ERROR = 3  # fmi2Error, fmi3Error


OPEN = []  # every Host, freed when the module's tests end (an instance left to the interpreter's exit can crash it)


@pytest.fixture(scope="module", autouse=True)
def _free_instances():
    yield
    while OPEN:
        OPEN.pop().s.freeInstance()


class Host:
    """An fmpy slave of either FMI version that records its log; `call`
    answers (status, new log lines) in a vocabulary of both versions."""

    def __init__(self, fmu, fmi, name="tank"):
        md = read_model_description(fmu)
        self.fmi, self.vr, self.log = fmi, {v.name: v.valueReference for v in md.modelVariables}, []
        self.p, self.real = ("fmi2", "Real") if fmi == 2 else ("fmi3", "Float64")
        args = dict(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
        if fmi == 2:
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.log.append(msg.decode()))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._cb = cb
            self.s = FMU2Slave(**args)
            self.s.instantiate(callbacks=cb)
        else:
            self.s = FMU3Slave(**args)
            self.s.instantiate(logMessage=lambda env, status, cat, msg: self.log.append(msg.decode()))
        OPEN.append(self)

    METHODS = {2: {"setup": "setupExperiment", "enter": "enterInitializationMode", "exit": "exitInitializationMode",
                   "set": "setReal", "get": "getReal", "step": "doStep", "terminate": "terminate"},
               3: {"enter": "enterInitializationMode", "exit": "exitInitializationMode", "set": "setFloat64",
                   "get": "getFloat64", "step": "doStep", "terminate": "terminate"}}

    def call(self, what, *args):
        if what in ("set", "get") and isinstance(args[0][0], str):
            args = ([self.vr[n] for n in args[0]],) + args[1:]
        if what == "enter" and self.fmi == 3:
            args = (None, 0.0)
        seen = len(self.log)
        try:
            getattr(self.s, self.METHODS[self.fmi][what])(*args)
            status = 0
        except Exception as exc:  # fmpy raises on a status above warning
            status = int(str(exc).split("status ")[1].split()[0])
        return status, self.log[seen:]

    def start(self):
        if self.fmi == 2:
            self.s.setupExperiment(startTime=0.0)
        assert self.call("enter") == (0, []) and self.call("exit") == (0, [])
        assert self.call("set", ["sway_acc"], [0.5]) == (0, [])  # a forced tank: the outputs move
        return self

    def outputs(self):
        return self.call_values(["eta_095", "eta_099", "eta_100", "force_x", "moment"])

    def call_values(self, names):
        return getattr(self.s, self.METHODS[self.fmi]["get"])([self.vr[n] for n in names])


# (case, calls before the misuse, the misuse, its log line ({p}: fmi2 or fmi3, {real}: Real or Float64),
#  the legal step after it)
MISUSE = [
    ("step size 0", [("step", 0.0, 0.01)], ("step", 0.01, 0.0),
     "{p}DoStep: communication step size must be > 0 but was 0", ("step", 0.01, 0.01)),
    ("negative step size", [("step", 0.0, 0.01)], ("step", 0.01, -0.01),
     "{p}DoStep: communication step size must be > 0 but was -0.01", ("step", 0.01, 0.01)),
    ("a gap in time", [("step", 0.0, 0.1)], ("step", 5.0, 0.01),
     "{p}DoStep: expected currentCommunicationPoint = 0.10000000000000001 (the FMU's time) but was 5",
     ("step", 0.1, 0.01)),
    ("a step back without a restored state", [("step", 0.0, 0.1)], ("step", 0.0, 0.01),
     "{p}DoStep: expected currentCommunicationPoint = 0.10000000000000001 (the FMU's time) but was 0",
     ("step", 0.1, 0.01)),
    ("a fixed parameter set in step mode", [("step", 0.0, 0.01)], ("set", ["tank_length"], [3.0]),
     "{p}Set{real}: variable tank_length (value reference 0) is a fixed parameter; it can be set only before "
     "{p}ExitInitializationMode, not in step mode", ("step", 0.01, 0.01)),
    ("an output set", [("step", 0.0, 0.01)], ("set", ["eta_100"], [1.0]),
     "{p}Set{real}: variable eta_100 (value reference {eta_100}) is not an input or a parameter and cannot be set",
     ("step", 0.01, 0.01)),
    ("an unknown value reference", [("step", 0.0, 0.01)], ("get", [99999]),
     "{p}Get{real}: unknown value reference 99999 (no {real} variable has it)", ("step", 0.01, 0.01)),
    ("an unknown value reference in a set", [("step", 0.0, 0.01)], ("set", [99999], [1.0]),
     "{p}Set{real}: unknown value reference 99999 (no {real} variable has it)", ("step", 0.01, 0.01)),
    ("a second exitInitializationMode", [("step", 0.0, 0.01)], ("exit",),
     "{p}ExitInitializationMode: not allowed in step mode (only in initialization mode)", ("step", 0.01, 0.01)),
    ("enterInitializationMode in step mode", [("step", 0.0, 0.01)], ("enter",),
     "{p}EnterInitializationMode: not allowed in step mode (only in instantiated)", ("step", 0.01, 0.01)),
]


@pytest.fixture(scope="module", params=[("python", 2), ("python", 3), ("native", 2), ("native", 3)],
                ids=["fmi2", "fmi3", "native-fmi2", "native-fmi3"])
def modal(request):
    """ModalSloshing of both kinds (pythonfmu behind fmus/strict, and native C over fmi_rules.h) and versions."""
    kind, fmi = request.param
    if kind == "native":
        return request.getfixturevalue("native")[fmi]["ModalSloshing"], fmi
    return request.getfixturevalue("fmus" if fmi == 2 else "fmus3")["ModalSloshing"], fmi


@pytest.mark.parametrize("case, before, misuse, line, after", MISUSE, ids=[m[0] for m in MISUSE])
def test_a_misuse_is_refused_and_the_next_step_is_undisturbed(modal, case, before, misuse, line, after):
    host, calm = Host(*modal).start(), Host(*modal, name="calm").start()
    for call in before:
        assert host.call(*call) == (0, []) and calm.call(*call) == (0, [])
    status, log = host.call(*misuse)
    assert status == ERROR and log == [line.format(p=host.p, real=host.real, eta_100=host.vr["eta_100"])]
    assert host.call_values(["tank_length"]) == [1.175]  # the value the model computes with
    assert host.call(*after) == (0, []) and calm.call(*after) == (0, [])
    assert host.outputs() == calm.outputs() and host.outputs()[2] != 0.0


def test_the_phases_before_and_after_the_run(modal):
    host = Host(*modal)
    p = host.p
    assert host.call("get", ["eta_100"]) == (ERROR, [f"{p}Get{host.real}: not allowed before "
                                                     f"{p}EnterInitializationMode"])
    assert host.call("set", ["tank_length"], [1.2]) == (0, [])  # a parameter, before initialization
    assert host.call("step", 0.0, 0.01) == (ERROR, [f"{p}DoStep: not allowed in instantiated (only in step mode)"])
    if host.fmi == 2:
        host.s.setupExperiment(startTime=0.0)
    assert host.call("enter") == (0, []) and host.call("exit") == (0, [])
    assert host.call_values(["tank_length"]) == [1.2]
    assert host.call("step", 0.0, 0.01) == (0, [])
    assert host.call("terminate") == (0, [])
    assert host.call("step", 0.01, 0.01) == (ERROR, [f"{p}DoStep: not allowed in terminated (only in step mode)"])
    assert host.call("set", ["sway_acc"], [1.0]) == (ERROR, [f"{p}Set{host.real}: not allowed after {p}Terminate"])
    assert host.call("get", ["eta_100"])[0] == 0  # final values stay readable


def test_a_restored_state_sets_the_time_the_host_may_step_from(modal):
    """After fmiXSetFMUstate (also from serialized bytes) the FMU's time is the state's."""
    host = Host(*modal).start()
    get, put, ser, des = (("getFMUstate", "setFMUstate", "serializeFMUstate", "deSerializeFMUstate") if host.fmi == 2
                          else ("getFMUState", "setFMUState", "serializeFMUState", "deserializeFMUState"))
    assert host.call("step", 0.0, 0.1) == (0, [])
    state = getattr(host.s, get)()
    assert host.call("step", 0.1, 0.1) == (0, [])
    later = host.outputs()
    getattr(host.s, put)(getattr(host.s, des)(getattr(host.s, ser)(state)))
    assert host.call("step", 0.2, 0.1)[0] == ERROR  # the FMU is back at 0.1
    assert host.call("step", 0.1, 0.1) == (0, [])
    assert host.outputs() == later


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ["TankMotion", "SPHSloshing", "ShipRoll", "native TankMotion", "native ShipRoll",
                                  "native SPHSloshing"])
def test_every_fmu_has_the_rules(request, name, fmi):
    kind, _, model = name.rpartition(" ")
    fmus = request.getfixturevalue("native")[fmi] if kind else request.getfixturevalue("fmus" if fmi == 2 else "fmus3")
    host = Host(fmus[model], fmi)
    if fmi == 2:
        host.s.setupExperiment(startTime=0.0)
    assert host.call("enter") == (0, []) and host.call("exit") == (0, [])
    assert host.call("step", 0.0, 0.0) == (ERROR, [f"{host.p}DoStep: communication step size must be > 0 but was 0"])


COSIM = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimSlave import CosimLocalSlave
from libcosimpy._internal import get_last_error_message
log_output_level(CosimLogLevel.ERROR)
ex = CosimExecution.from_step_size(step_size=10_000_000)  # 0.01 s
idx = ex.add_local_slave(CosimLocalSlave(fmu_path=sys.argv[1], instance_name="tank"))
vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
override = CosimManipulator.create_override()
ex.add_manipulator(override)
print(ex.step(2))
override.slave_real_values(idx, [vr["tank_length"]], [3.0])
print(ex.step(1), get_last_error_message())
"""


@pytest.mark.integration
@pytest.mark.parametrize("kind", ["python", "native"])
def test_libcosim_is_refused_a_fixed_parameter_mid_run(request, kind):
    """A C++ host (libcosim) that overrides a fixed parameter in step mode gets
    fmi2Error with the rule's line, and stops the run (its policy on an error)."""
    pytest.importorskip("libcosimpy")
    fmus = request.getfixturevalue("fmus") if kind == "python" else request.getfixturevalue("native")[2]
    r = subprocess.run([sys.executable, "-c", COSIM, str(fmus["ModalSloshing"])], capture_output=True, text=True,
                       timeout=300, env={**os.environ, "SLOSH_FMU_ECHO": "0"})
    lines = r.stdout.splitlines()  # libcosim writes its own log lines there too
    refused = [line for line in lines if line.startswith("False ")]
    assert "True" in lines and len(refused) == 1, r.stdout + r.stderr[-1000:]
    assert "fmi2SetReal: variable tank_length (value reference 0) is a fixed parameter" in refused[0]

"""The native SPHSloshing FMU (fmus/native/sph_proxy.c): its SPH runs in a
child Python beside the host. A C host with no Python in its process gets
the in-process FMU's signals bit for bit; a dead child is fmi2Error with a
log line, never a hung or crashed host; a killed host leaves no process;
a missing Python or package is one line at instantiation; FMU states go
through the child."""

import os
import signal
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

from cosim.master import cosimulate
from fmus.parameters import sensor_columns, sph_values
from scene import load_scene

pytestmark = pytest.mark.integration
SETS = ["run.solvers=['sph']", "sph.resolution=4", "run.t_end=0.5", "run.coupling='jacobi'"]  # issue 45's case
SENSORS = "sensors.pressure=[{name='wall', x=1.175, y=0.01}, {name='bottom', x=0.6, y=0.0}]"


def children(pid: int) -> list:
    """Pids of the processes whose parent is pid that run the SPH child (Linux /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
                cmd = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid and b"sph_child.py" in cmd:
                out.append(int(entry.name))
    return out


def alive(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


class Proxy:
    """One instance of the native SPHSloshing in this process (fmpy), its log lines kept."""

    def __init__(self, fmu, name="sph", folder=None):
        self.md = read_model_description(str(fmu))
        self.lines = []
        self.cb = fmi2CallbackFunctions()
        self.cb.logger = fmi2CallbackLoggerTYPE(lambda e, i, st, c, m: self.lines.append((st, m.decode())))
        self.refs = {v.name: v for v in self.md.modelVariables}
        self.s = FMU2Slave(guid=self.md.guid, unzipDirectory=folder or extract(str(fmu)),
                           modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.s.instantiate(callbacks=self.cb)

    def start(self, values):
        for k, v in values.items():
            r = self.refs[k]
            {"Real": self.s.setReal, "Integer": self.s.setInteger, "String": self.s.setString,
             "Boolean": self.s.setBoolean}[r.type]([r.valueReference], [v])
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()
        return self

    def get(self, *names):
        return self.s.getReal([self.refs[n].valueReference for n in names])


@pytest.fixture(scope="module")
def sph(native):
    return native[2]["SPHSloshing"]


def _lr1():
    return sph_values(load_scene("lr1", SETS))


def test_a_c_host_without_python_gets_the_in_process_sph_bit_for_bit(fmus, native, tmp_path):
    """fmi2_host (no libpython in its process) runs native TankMotion -> SPHSloshing in its child; the fmpy
    master runs the same TankMotion -> the pythonfmu SPHSloshing in its own process: every signal is equal."""
    from cosim.c_host import run_c_host

    scene = load_scene("lr1", SETS + [SENSORS])
    inside = cosimulate(scene, {**native[2], "SPHSloshing": fmus["SPHSloshing"]})
    got = run_c_host(scene, native[2], tmp_path)
    assert got["stdout"].endswith("no libpython in the process")
    labels = {f"sph.{k}": f"sph.{v}" for k, v in sensor_columns(scene).items()}  # p_1 -> p_wall, as the master's
    got = {labels.get(c, c): v for c, v in got.items()}
    compared = [c for c in inside.columns if c in got and c != "time"]
    assert len(compared) >= 20 and {"sph.eta_100", "sph.p_wall", "sph.p_bottom_peak", "sph.mach"} <= set(compared)
    assert np.min(got["sph.p_wall"]) > 0.0  # the wall sensor is under water
    assert [c for c in compared if not np.array_equal(got[c], inside.signal(c))] == []
    assert np.max(np.abs(inside.signal("sph.eta_100"))) > 1e-4  # the liquid moves


def test_the_proxy_in_fmpy_equals_the_in_process_fmu_in_fmi3(fmus3, native):
    """FMI 3.0 (the profile array included) through the child equals pythonfmu3's in-process FMU."""
    scene = load_scene("lr1", SETS)
    inside = cosimulate(scene, {**native[3], "SPHSloshing": fmus3["SPHSloshing"]})
    beside = cosimulate(scene, native[3])
    assert [c for c in inside.columns if not np.array_equal(inside.signal(c), beside.signal(c))] == []


def test_a_killed_child_is_an_error_with_its_end_within_a_second(sph):
    p = Proxy(sph).start(_lr1())
    p.s.doStep(0.0, 0.01)
    (child,) = children(os.getpid())
    os.kill(child, signal.SIGKILL)
    began = time.perf_counter()
    with pytest.raises(Exception, match="status 3"):
        p.s.doStep(0.01, 0.01)
    assert time.perf_counter() - began < 1.0
    assert any(st == 3 and f"(pid {child}) was killed by signal 9" in m for st, m in p.lines), p.lines
    with pytest.raises(Exception, match="status 3"):  # and stays refused, naming why
        p.s.doStep(0.01, 0.01)
    assert "the SPH child process is gone" in p.lines[-1][1]
    p.s.freeInstance()
    assert not alive(child)


def test_the_child_writes_the_snapshots(sph, tmp_path):
    p = Proxy(sph).start({**_lr1(), "snapshot_interval": 0.01, "snapshot_dir": str(tmp_path)})
    for k in range(2):
        p.s.doStep(0.01 * k, 0.01)
    p.s.freeInstance()
    assert sorted(f.name for f in tmp_path.glob("*.vtk")) == ["sph_00000.vtk", "sph_00001.vtk", "sph_00002.vtk"]


def test_two_instances_run_two_children_and_free_them(sph):
    a, b = Proxy(sph, "a").start(_lr1()), Proxy(sph, "b").start(_lr1())
    pids = children(os.getpid())
    assert len(pids) == 2
    for k in range(3):
        a.s.doStep(0.01 * k, 0.01)
        b.s.doStep(0.01 * k, 0.01)
    assert a.get("eta_100", "force_x") == b.get("eta_100", "force_x")
    a.s.freeInstance()
    b.s.freeInstance()
    assert not any(alive(p) for p in pids)
    assert any("the exchange" in m for _, m in a.lines)  # the free logs the exchange's cost


HOST = textwrap.dedent("""
    import sys
    sys.path[:0] = [{tests!r}]
    from test_sph_child import Proxy, _lr1
    p = Proxy(sys.argv[1]).start(_lr1())
    print("stepping", flush=True)
    k = 0
    while True:
        p.s.doStep(0.01 * k, 0.01)
        k += 1
""")


def test_a_killed_host_leaves_no_process(sph, tmp_path):
    host = subprocess.Popen([sys.executable, "-c", HOST.format(tests=str(Path(__file__).parent)), str(sph)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert host.stdout.readline().strip() == "stepping", host.stderr.read()[-2000:]
        (child,) = children(host.pid)
        time.sleep(0.3)  # mid-step
        host.kill()
        host.wait(timeout=10)
        deadline = time.time() + 2.0  # the child's watcher polls its parent every 0.2 s
        while alive(child) and time.time() < deadline:
            time.sleep(0.05)
        assert not alive(child)
    finally:
        host.kill()


def _instantiate(sph, env, tmp_path):
    """(the instance or None, its log lines) of the native SPHSloshing under these variables."""
    old = {k: os.environ.get(k) for k in env}
    os.environ.update({k: v for k, v in env.items() if v is not None})
    for k in [k for k, v in env.items() if v is None]:
        os.environ.pop(k, None)
    try:
        before = set(children(os.getpid()))
        p = Proxy.__new__(Proxy)
        try:
            Proxy.__init__(p, sph, folder=extract(str(sph), str(tmp_path / "fmu")))
            ok = True
        except Exception:
            ok = False
        assert set(children(os.getpid())) == before  # nothing left running
        return ok, [m for st, m in p.lines if st >= 3]
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def test_a_python_that_does_not_exist_is_one_line_naming_the_variable(sph, tmp_path):
    ok, lines = _instantiate(sph, {"SLOSH_PYTHON": "/nonexistent/python3"}, tmp_path)
    assert not ok and lines == [
        "SLOSH_PYTHON: '/nonexistent/python3' does not exist; set SLOSH_PYTHON to a Python 3.11 with numpy, numba "
        "and scipy (python -m pip install -r <the FMU's resources>/requirements.txt)"]


def test_a_python_that_is_not_executable_is_one_line(sph, tmp_path):
    script = tmp_path / "python"
    script.write_text("#!/bin/sh\n")
    ok, lines = _instantiate(sph, {"SLOSH_PYTHON": str(script)}, tmp_path)
    assert not ok and len(lines) == 1 and f"'{script}' is not an executable file" in lines[0]


def test_a_python_without_numba_names_what_to_install(sph, tmp_path):
    """A bare virtual environment (no numpy, numba or scipy): the child's first reply names them."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(tmp_path / "bare")], check=True)
    ok, lines = _instantiate(sph, {"SLOSH_PYTHON": str(tmp_path / "bare" / "bin" / "python")}, tmp_path)
    assert not ok and len(lines) == 1, lines
    assert lines[0].startswith(f"the SPH child process ({tmp_path / 'bare' / 'bin' / 'python'}) cannot load")
    assert "needs the Python package(s)" in lines[0] and "numba" in lines[0] and "pip install" in lines[0]
    assert lines[0].endswith("(python -m pip install -r <the FMU's resources>/requirements.txt)")


def test_a_state_serialized_mid_run_continues_in_a_fresh_instance(sph):
    """The child's state (fmus.archive bytes) crosses into a fresh instance, whose child rebuilds the solver
    from the state's parameters, and the run continues bit for bit."""
    runs = []
    for fresh in (False, True):
        p = Proxy(sph).start(_lr1())
        for k in range(5):
            p.s.doStep(0.01 * k, 0.01)
        data = p.s.serializeFMUstate(p.s.getFMUstate())
        if fresh:
            p.s.freeInstance()
            p = Proxy(sph, "fresh")
            p.s.setFMUstate(p.s.deSerializeFMUstate(data))
        for k in range(5, 10):
            p.s.doStep(0.01 * k, 0.01)
        runs.append(p.get("eta_100", "force_x", "moment", "steps"))
        p.s.freeInstance()
    assert runs[0] == runs[1] and runs[0][3] > 0


def test_the_fmu_carries_its_python_code_and_says_it_needs_a_tool(sph):
    with zipfile.ZipFile(sph) as z:
        names = set(z.namelist())
        md = z.read("modelDescription.xml").decode()
    assert {"resources/sph_child.py", "resources/requirements.txt", "resources/python.txt",
            "sources/sph_proxy.c", "sources/child.c"} <= names
    assert 'needsExecutionTool="true"' in md

"""Native FMUs (fmus/native, issue 44): TankMotion, ModalSloshing and ShipRoll
in C equal the pythonfmu ones, in fmpy, in a C host with no Python in its
process, in libcosim and in ecos; they refuse bad parameters at
exitInitializationMode; their sources build again through fmpy; the
binaries of the other platforms export every function of the API."""

import csv
import os
import shutil
import sys
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim.compare import largest_difference
from cosim.master import cosimulate
from scene import load_scene

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))
import native_equality  # noqa: E402  (benchmarks/native_equality.py: the scenes compared)

pytestmark = pytest.mark.integration
TOL = 1e-10  # of each signal's largest value: the same arithmetic in another language (issue 44)
CHAINS = native_equality.CHAINS  # the scenes of docs/fmus.md's table


# every scene under FMI 2.0 and Gauss-Seidel; the other coupling and version where they change what is exchanged
# (benchmarks/native_equality.py runs the whole matrix for docs/fmus.md)
CASES = ([(c, "gauss-seidel", 2) for c in CHAINS] + [(CHAINS[k], "jacobi", 2) for k in (0, 3, 4)]
         + [(CHAINS[k], "jacobi", 3) for k in (0, 4)])


@pytest.mark.parametrize("chain, coupling, fmi", CASES, ids=[f"{c[0][0]}-{c[1]}-fmi{c[2]}" for c in CASES])
def test_the_native_chain_equals_the_python_chain(fmus, fmus3, native, chain, coupling, fmi):
    name, sets = chain
    scene = load_scene(name.split()[0], sets + [f"run.coupling='{coupling}'"])
    python = cosimulate(scene, fmus if fmi == 2 else fmus3)
    ours = cosimulate(scene, native[fmi])
    diff = largest_difference(python, ours)
    moving = [c for c in diff if np.max(np.abs(python.signal(c))) > 0 and c != "time"]
    assert len(moving) >= 4  # probes or roll, loads: the chain moves
    assert max(diff.values()) <= TOL, {c: d for c, d in diff.items() if d > TOL}


def test_the_modal_state_leaves_its_range_at_the_same_step_in_both_kinds(fmus, native):
    """INSEAN's breaking wave: `valid` falls at the same communication point, and the master stops the solver
    there with the same line (run.on_invalid = "stop")."""
    scene = load_scene("insean", ["run.solvers=['modal']", "run.t_end=10"])
    runs = [cosimulate(scene, kind) for kind in (fmus, native[2])]
    assert [[(f.solver, f.time, f.reason, f.action) for f in r.flags] for r in runs] == [
        [(f.solver, f.time, f.reason, f.action) for f in runs[0].flags]] * 2
    assert runs[0].flags and runs[0].flags[0].time < 10 and len(runs[0].rows) == len(runs[1].rows)


@pytest.mark.parametrize("name, sets", [CHAINS[0], CHAINS[3], CHAINS[4]], ids=["lr1", "antiroll", "antiroll_sea"])
def test_a_c_host_without_python_runs_the_native_fmus_as_slosh_run_does(fmus, native, name, sets, tmp_path):
    """cosim/c_host's fmi2_host (dlopen, no libpython in /proc/self/maps, no PYTHON* variables) couples
    TankMotion -> ModalSloshing and ShipRoll <-> ModalSloshing as the master does."""
    from cosim.c_host import run_c_host

    scene = load_scene(name, sets)
    python = cosimulate(scene, fmus)
    got = run_c_host(scene, native[2], tmp_path)
    assert got["stdout"].endswith("no libpython in the process")
    compared = [c for c in python.columns if c in got and c != "time"]
    assert len(compared) >= 9
    for c in compared:
        want = python.signal(c)
        assert np.max(np.abs(got[c] - want)) <= TOL * max(np.max(np.abs(want)), 1e-300), c


def _slave(fmu, logs, name="x"):
    md = read_model_description(fmu)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate()
    return s, {v.name: v for v in md.modelVariables}


def _exit_with(fmu, values, tmp_path):
    """(status of fmi2ExitInitializationMode, the log lines) of a native FMU given these parameters."""
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    md = read_model_description(fmu)
    lines = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: lines.append((status, msg.decode())))
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu, str(tmp_path / "x")),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    s.instantiate(callbacks=cb)
    refs = {v.name: v for v in md.modelVariables}
    for name, value in values.items():
        v = refs[name]
        {"Real": s.setReal, "Integer": s.setInteger, "String": s.setString}[v.type]([v.valueReference], [value])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    try:
        s.exitInitializationMode()
        status = 0
    except Exception as exc:  # fmpy raises on a status above warning
        status = int(str(exc).split("status ")[1].split()[0])
    s.freeInstance()
    return status, [m for st, m in lines if st >= 3]


BAD = [
    ("ModalSloshing", {"fluid_depth": -0.01}, "parameter fluid_depth: fluid.depth: = -0.01 is out of range: "
                                              "allowed in (0, tank.height = 0.3) m"),
    ("ModalSloshing", {"modes": 0}, "parameter modes: modal.modes: = 0 is out of range: allowed in [1, 512]"),
    ("ModalSloshing", {"input_mode": "sometimes"}, "parameter input_mode: run.inputs: input_mode must be one of "
                                                   "['hold', 'interpolate', 'extrapolate'], got 'sometimes'"),
    ("TankMotion", {"motion_table": "/nonexistent/motion.csv"},
     "parameter motion_table: motion.table: file not found: /nonexistent/motion.csv"),
    ("TankMotion", {"motion_table": "{decreasing}"},
     "parameter motion_table: motion.table: time column must be strictly increasing"),
    ("ShipRoll", {"roll_inertia": 0.0}, "parameter roll_inertia: ship.roll_inertia: = 0 is out of range: allowed "
                                        "in (0, inf) kg m^2"),
    ("ShipRoll", {"wave_kind": "storm"}, "parameter wave_kind: ship.wave_moment.spectrum: wave_kind must be one "
                                         "of ['harmonic', 'jonswap', 'table'], got 'storm'"),
]


@pytest.mark.parametrize("fmu, values, line", BAD, ids=[f"{b[0]}-{next(iter(b[1]))}" for b in BAD])
def test_a_bad_parameter_is_error_at_exit_initialization_naming_it(native, fmu, values, line, tmp_path):
    table = tmp_path / "decreasing.csv"
    table.write_text("t,x,y,theta\n0,0,0,0\n1,0,0,0\n0.5,0,0,0\n2,0,0,0\n")
    values = {k: str(table) if v == "{decreasing}" else v for k, v in values.items()}
    status, errors = _exit_with(str(native[2][fmu]), values, tmp_path)
    assert status == 3 and errors == [line]


def test_a_motion_table_is_the_python_fmus_spline(fmus, native, tmp_path):
    """TankMotion with a motion table (not-a-knot cubic spline, scipy's) equals the Python FMU."""
    t = np.linspace(0.0, 4.0, 41)
    table = tmp_path / "motion.csv"
    np.savetxt(table, np.column_stack([t, 0.01 * np.sin(2 * t), 0.002 * np.cos(3 * t), 0.02 * np.sin(t)]),
               delimiter=",", header="t,x_T,y_T,theta", comments="# ")
    scene = load_scene("general2d", ["run.solvers=['modal']", "run.t_end=4"])
    from dataclasses import replace

    scene = replace(scene, motion=replace(scene.motion, sway=None, heave=None, roll=None, table=str(table)))
    diff = largest_difference(cosimulate(scene, fmus), cosimulate(scene, native[2]))
    assert max(diff.values()) <= TOL


def test_a_state_serialized_mid_run_continues_in_a_fresh_instance(native):
    """A ShipRoll in a JONSWAP sea: its state's bytes, deserialized into an instance that was never
    initialized, rebuild the sea and continue bit for bit."""
    from fmus.parameters import ship_values

    fmu = str(native[2]["ShipRoll"])
    params = ship_values(load_scene("antiroll_sea"))
    runs = []
    for fresh in (False, True):
        s, refs = _slave(fmu, [])
        for k, v in params.items():
            {"Real": s.setReal, "Integer": s.setInteger, "String": s.setString}[refs[k].type]([refs[k].valueReference], [v])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        for k in range(100):
            s.doStep(k * 0.01, 0.01)
        data = s.serializeFMUstate(s.getFMUstate())
        if fresh:
            s.freeInstance()
            s, refs = _slave(fmu, [], "fresh")
            s.setFMUstate(s.deSerializeFMUstate(data))
        for k in range(100, 200):
            s.doStep(k * 0.01, 0.01)
        runs.append(s.getReal([refs[n].valueReference for n in ("roll", "roll_rate", "roll_acc")]))
        s.freeInstance()
    assert runs[0] == runs[1] and runs[0][0] != 0.0


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_validates_the_native_fmus(native, fmi):
    from fmpy.validation import validate_fmu

    for name, path in native[fmi].items():
        assert validate_fmu(str(path)) == [], name


def test_the_sources_inside_build_the_binary_again(native, tmp_path):
    """fmpy builds the FMU from its sources (CMake) and that binary gives the shipped one's output."""
    pytest.importorskip("cmake")
    from fmpy.build import build_platform_binary

    import sys

    scene = load_scene("lr1", ["run.solvers=['modal']", "run.t_end=5"])
    os.environ["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"  # the cmake wheel's
    rebuilt = {}
    for name in ("TankMotion", "ModalSloshing"):
        folder = tmp_path / name
        with zipfile.ZipFile(native[2][name]) as z:
            z.extractall(folder)
        shutil.rmtree(folder / "binaries")
        (tmp_path / f"build-{name}").mkdir()
        build_platform_binary(folder, build_dir=tmp_path / f"build-{name}")
        assert (folder / "binaries" / "linux64" / f"{name}.so").is_file()
        rebuilt[name] = tmp_path / f"{name}.fmu"
        with zipfile.ZipFile(rebuilt[name], "w") as z:
            for f in sorted(folder.rglob("*")):
                if f.is_file():
                    z.write(f, f.relative_to(folder).as_posix())
    diff = largest_difference(cosimulate(scene, native[2]), cosimulate(scene, rebuilt))
    assert max(diff.values()) <= TOL


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_cross_compiled_binaries_export_every_function(fmi, tmp_path):
    """zig cc builds ModalSloshing for the other platforms (not run here); each library's export table
    lists every function of the FMI version (fmus.native.exports)."""
    pytest.importorskip("ziglang")
    from fmus.native import TARGETS, build_native
    from fmus.native.exports import api_functions, exported

    fmu = build_native(tmp_path, ["ModalSloshing"], fmi)["ModalSloshing"]
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path / "x")
        libs = sorted(n for n in z.namelist() if n.startswith("binaries/"))
    want = {f"binaries/{t[1 if fmi == 2 else 2]}/ModalSloshing{t[3]}" for t in TARGETS.values() if t[1 if fmi == 2 else 2]}
    assert set(libs) == want
    for lib in libs:
        assert set(api_functions(fmi)) <= exported(tmp_path / "x" / lib), lib


ECOS_CASES = {  # solvers -> (settings, the FMU and its model file, the signals compared)
    "modal": (["run.t_end=2.0"], ("ModalSloshing", "modal_sloshing.c"),
              ("modal.eta_100", "modal.force_x", "motion.sway")),
    "sph": (["run.solvers=['sph']", "sph.resolution=4", "run.t_end=0.5"], ("SPHSloshing", "sph_proxy.c"),
            ("sph.eta_100", "sph.force_x", "motion.sway")),
}


@pytest.mark.parametrize("solver", ECOS_CASES)
def test_the_ecos_command_line_runs_the_native_archive_without_host_env(fmus, solver, tmp_path):
    """`slosh ssp` builds native FMUs for ecos (run.fmu_kind auto), and the ecos command line runs them with no
    libpython, PYTHONHOME or PYTHONPATH (only ecos's own libtbb on LD_LIBRARY_PATH): slosh's Jacobi run. The
    SPH runs in its child Python (fmus/native/sph_proxy.c), which is gone when ecos has exited."""
    from cosim.host_env import HostEnvError, ecos_binary, ecos_library_path
    from cosim.master import jacobi
    from slosh.api import ssp

    try:
        ecos = ecos_binary()
    except HostEnvError as exc:
        pytest.skip(f"no ecos here: {exc}")
    sets, (fmu, source), compared = ECOS_CASES[solver]
    scene = load_scene("lr1", sets)
    archive = ssp(scene, tmp_path / "lr1.ssp")
    with zipfile.ZipFile(archive) as z:
        with z.open(f"resources/{fmu}.fmu") as f:
            inner = zipfile.ZipFile(f)
            assert f"sources/{source}" in inner.namelist()
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k != "LD_PRELOAD"}
    env.update(TMPDIR=str(tmp_path), LD_LIBRARY_PATH=ecos_library_path())
    t_end = f"{scene.run.t_end:g}"
    r = subprocess.run([str(ecos), "simulate", "--path", str(archive), "--parameterSet", "lr1", "--stopTime", t_end,
                        "--stepSize", "0.01", "-l", "warn"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300, env=env)
    assert r.returncode == 0, r.stdout[-1000:] + r.stderr[-2000:]
    left = [d for d in Path("/proc").iterdir() if d.name.isdigit() and str(tmp_path).encode() in _cmdline(d)]
    assert left == []  # no child Python outlives ecos
    rows = list(csv.reader(open(tmp_path / "lr1.csv"), skipinitialspace=True))
    col = {h.split("[")[0].replace("::", "."): i for i, h in enumerate(rows[0])}
    ref = cosimulate(jacobi(scene), fmus)
    n = round(scene.run.t_end / 0.01)
    assert len(rows) - 1 == n
    for name in compared:
        got = np.array([float(row[col[name]]) for row in rows[1:]])
        assert np.abs(got).max() > 0 and np.max(np.abs(got - ref.signal(name)[:n])) <= 5e-7, name  # ecos's "%f"


def _cmdline(proc: Path) -> bytes:
    try:
        return (proc / "cmdline").read_bytes()
    except OSError:
        return b""


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_native_fmus_declare_the_python_fmus_variables(fmus, fmus3, native, fmi):
    """Names, value references, types, causalities, variabilities, units, start values and descriptions
    (docs/fmu-variables.md holds for both kinds)."""
    from cosim.variables import table

    python = fmus if fmi == 2 else fmus3
    for name in native[fmi]:
        assert table({name: native[fmi][name]}) == table({name: python[name]}), name

"""FMUs that carry their own code (fmus.bundle): they run in an interpreter
without slosh, with the same signals as `slosh run` bit for bit; a missing
package is named with its install command; the bundled code wins over an
installed slosh. The bare interpreter is benchmarks/bare_env.py: the
installed files of numpy, numba, scipy and fmpy (with their dependencies)
linked into one folder, run in isolated mode."""

import ast
import json
import os
import shutil
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmus.build import MODELS
from fmus.bundle import ROOT, BundleError, closure, prepare

sys.path.insert(0, str(ROOT / "benchmarks"))
from bare_env import bare_python, make_site  # noqa: E402

REQUIREMENTS = ["numpy", "numba", "scipy"]


def _bundled(tmp_path, fmu, fmi=2):
    entry, (pkg, req), package = prepare(*MODELS[fmu], fmu, tmp_path / f"{fmu}{fmi}", fmi)
    modules = {str(p.relative_to(pkg)) for p in pkg.rglob("*.py")}
    return entry, pkg, req.read_text().split(), package, modules


def test_each_fmu_carries_what_it_imports_and_no_more(tmp_path):
    _, _, req, _, motion = _bundled(tmp_path, "TankMotion")
    _, _, _, _, modal = _bundled(tmp_path, "ModalSloshing")
    _, pkg, _, _, sph = _bundled(tmp_path, "SPHSloshing")
    _, _, req3, _, sph3 = _bundled(tmp_path, "SPHSloshing", fmi=3)
    assert "motion/ramp.py" in motion and "scene/parse.py" in motion
    assert not any(m.startswith(("modal_core/", "sph_core/", "slosh/")) for m in motion)
    assert "modal_core/solver.py" in modal and not any(m.startswith("sph_core/") for m in modal)
    assert "sph_core/solver.py" in sph and not any(m.startswith("modal_core/") for m in sph)
    assert "scene/solvers.py" not in motion | modal | sph  # the CLI's bridge to the solver configs
    assert "fmus/fmi2_api.py" in sph and "fmus/fmi3_api.py" not in sph  # one FMI version each
    assert "fmus/fmi3_api.py" in sph3 and "fmus/fmi2_api.py" not in sph3 and req3 == req
    assert (pkg / "scene" / "builtin" / "lr1.toml").is_file()  # default parameters come from lr1
    # the ranges are those slosh declares (pyproject.toml dependencies)
    assert sorted(r.split("<")[0].split(">")[0] for r in req) == sorted(REQUIREMENTS)
    assert all("<" in r and ">=" in r for r in req)


def test_every_project_import_is_rewritten(tmp_path):
    entry, pkg, _, package, _ = _bundled(tmp_path, "SPHSloshing")
    for path in [entry, *pkg.rglob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 0:
                assert node.module.split(".")[0] not in ("motion", "modal_core", "sph_core", "scene", "fmus", "slosh"), \
                    f"{path}:{node.lineno} imports {node.module}"
    assert entry.read_text().count(f"import {package}  #") == 1


def test_a_module_that_imports_the_cli_is_refused(tmp_path):
    script = tmp_path / "bad_fmu.py"
    script.write_text("from slosh.cli import main\n")
    with pytest.raises(BundleError, match="imports slosh.cli, which an FMU may not carry"):
        closure(script)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    return make_site(tmp_path_factory.mktemp("bare_site"), REQUIREMENTS)


@pytest.mark.integration
@pytest.mark.parametrize("solver, overrides", [
    ("modal", ["run.t_end=2.0"]),
    ("sph", ["run.t_end=0.3", "sph.resolution=4", "run.solvers=['sph']"]),
])
def test_bare_interpreter_runs_the_fmus_bitwise_as_slosh_run(fmus, site, tmp_path, solver, overrides):
    from cosim.master import SOLVER_FMUS
    from fmus.parameters import motion_values
    from scene import load_scene

    scene = load_scene("lr1", overrides)
    fmu_name, values = SOLVER_FMUS[solver]
    job = {"motion": str(fmus["TankMotion"]), "solver": str(fmus[fmu_name]), "solver_name": solver,
           "motion_parameters": motion_values(scene), "solver_parameters": values(scene, ""),
           "t_end": scene.run.t_end, "dt": scene.run.comm_step}
    (tmp_path / "job.json").write_text(json.dumps(job))
    # Both runs compared are fresh processes that load the FMU's kernels from numba's cache, which a first run fills:
    # numba makes other last bits of a parallel fastmath kernel when it compiles it than when it loads it (numba
    # issue 8085, tests/conftest.py), and this test process may hold kernels it compiled in an earlier test.
    (tmp_path / "host.json").write_text(json.dumps({"overrides": overrides, "csv": str(tmp_path / "signals.csv"),
                                                    "fmus": {k: str(v) for k, v in fmus.items()}}))
    host = ("import json, sys; from pathlib import Path; from cosim.master import cosimulate; "
            "from scene import load_scene; a = json.load(open(sys.argv[1])); "
            "cosimulate(load_scene('lr1', a['overrides']), {k: Path(v) for k, v in a['fmus'].items()}, "
            "signals_csv=a['csv'])")
    for out in ("warm.csv", "bare.csv"):
        r = bare_python(site, "run", tmp_path / "job.json", tmp_path / out)
        assert r.returncode == 0, r.stderr[-2000:]
    r = subprocess.run([sys.executable, "-c", host, tmp_path / "host.json"], cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    bare, ref = (tmp_path / "bare.csv").read_text(), (tmp_path / "signals.csv").read_text()
    assert bare.count("\n") == ref.count("\n") > 10
    assert bare == ref  # every value written as repr: identical text is identical bits


@pytest.mark.integration
def test_a_missing_package_is_named_with_its_install_command(fmus, tmp_path):
    site = make_site(tmp_path / "site", ["numpy", "scipy"])  # no numba
    r = bare_python(site, "simulate", fmus["ModalSloshing"], 0.1)
    assert r.returncode != 0
    log = [line for line in r.stdout.splitlines() if "ModalSloshing FMU needs" in line]
    assert len(log) == 1, r.stdout
    assert "numba" in log[0] and 'python -m pip install "numba' in log[0] and "requirements.txt" in log[0]
    assert "No module named" not in r.stdout


TAMPERED = """
import sys
from cosim.slave import Slave
import motion.ramp as installed
slave = Slave(sys.argv[1], "motion")
slave.initialize(0.0, 2.0, {"sway_amplitude": 0.01, "sway_omega": 5.0, "ramp_duration": 10.0})
slave.step(0.0, 1.0)
bundled = [m for m in sys.modules if m.endswith(".motion.ramp") and m != "motion.ramp"]
print(slave.get(["sway"])[0], installed.ramp(1.0, 0.0, 10.0)[0], sys.modules["motion.ramp"] is installed, bundled)
"""


@pytest.mark.integration
def test_the_bundled_code_wins_over_the_installed_slosh(fmus, tmp_path):
    """An FMU whose bundled ramp differs from the installed one (no ramp at
    all) runs its own ramp in a process that has imported the installed one."""
    tampered = tmp_path / "TankMotion.fmu"
    with zipfile.ZipFile(fmus["TankMotion"]) as src, zipfile.ZipFile(tampered, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename.endswith("/motion/ramp.py"):
                data = data.replace(b"if duration <= 0.0:", b"if True:  # tampered")
                assert b"tampered" in data
            dst.writestr(item, data)
    env = {"SLOSH_FMU_CODE_DIR": str(tmp_path / "code")}  # a fresh cache: the tampered copy is used
    r = subprocess.run([sys.executable, "-c", TAMPERED, str(tampered)], capture_output=True, text=True,
                       timeout=300, env={**os.environ, **env})
    assert r.returncode == 0, r.stderr[-2000:]
    sway, installed_ramp, same_module, bundled = r.stdout.split(maxsplit=3)
    import math
    assert float(sway) == pytest.approx(0.01 * math.sin(5.0 * 1.0), rel=1e-12)  # unramped: the FMU's code
    assert 0.0 < float(installed_ramp) < 0.01  # the host's ramp still ramps (r(0.1) = 0.00856)
    assert same_module == "True" and "_slosh_" in bundled


MANY = """
import sys
from cosim.slave import Slave
for i in range(12):
    Slave(sys.argv[1], f"motion{i}").close()
print("12 instances")
"""


@pytest.mark.integration
def test_an_fmu_is_instantiated_many_times_in_one_process(fmus):
    """pythonfmu 0.7 drops a reference to the FMU script's namespace at every
    instantiation (fmus.bundle.KEEP_NAMESPACE); without the compensation the
    second instance failed with "module has no attribute 'TankMotion'"."""
    r = subprocess.run([sys.executable, "-c", MANY, str(fmus["TankMotion"])], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "12 instances", r.stderr[-1500:]


FREED = """
import sys
from cosim.slave import Slave
Slave(sys.argv[1], "motion").close()
"""


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind (apt install valgrind)")
def test_a_python_host_exits_without_touching_freed_memory(fmus):
    """pythonfmu 0.7 empties its interpreter state (a namespace-scope
    shared_ptr) in its library destructor after the C++ static destructor has
    freed it: a count decremented in freed memory at every exit of a host
    that freed its instances. Where that memory had been reused, glibc aborted
    the exit ("corrupted double-linked list", 7 of 8 exits of a Python host
    whose numba compiled the SPH kernels). The strict layer empties that state
    when the last instance is freed (fmus/strict/strict_common.h,
    instance_freed). valgrind sees the use of freed memory whether or not it
    corrupts: none may come from pythonfmu's finalizer."""
    r = subprocess.run(["valgrind", "--undef-value-errors=no", "--num-callers=6", sys.executable, "-c", FREED,
                        str(fmus["TankMotion"])], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-1500:]
    assert "finalizePythonInterpreter" not in r.stderr, r.stderr[-3000:]  # valgrind names it only in an error


STEP = """
import sys
from cosim.slave import Slave
slave = Slave(sys.argv[1], "motion")
slave.initialize(0.0, 2.0, {"sway_amplitude": 0.01, "sway_omega": 5.0, "ramp_duration": 0.0})
slave.step(0.0, 1.0)
print(slave.get(["sway"])[0])
slave.close()
"""


def _load_tank_motion(fmu, code_dir):
    r = subprocess.run([sys.executable, "-c", STEP, str(fmu)], capture_output=True, text=True, timeout=300,
                       env={**os.environ, "SLOSH_FMU_CODE_DIR": str(code_dir)})
    assert r.returncode == 0, r.stderr[-2000:]
    assert float(r.stdout.split()[-1]) == pytest.approx(0.01 * np.sin(5.0), rel=1e-12)
    return r.stderr


@pytest.mark.integration
def test_a_line_planted_in_the_code_cache_does_not_run(fmus, tmp_path):
    """fmus.boot.settle checks the cached copy against the bundle's manifest of
    file hashes: a line added to a cached model file (which ran, before the
    check) is found, the copy replaced, and the FMU runs what it carries. The
    cache folders are created private to the user (mode 0o700)."""
    code = tmp_path / "code"
    assert "slosh FMU" not in _load_tank_motion(fmus["TankMotion"], code)
    bundle = next(code.glob("_slosh_*"))
    assert stat.S_IMODE(code.stat().st_mode) == 0o700 and stat.S_IMODE(bundle.stat().st_mode) == 0o700
    model = bundle / "fmus" / "tank_motion.py"
    marker = tmp_path / "planted"
    clean = model.read_text()
    model.write_text(clean + f"\nopen({str(marker)!r}, 'w').write('ran')\n")
    err = _load_tank_motion(fmus["TankMotion"], code)
    assert not marker.exists()
    assert f"the cached copy {bundle} differs from the FMU's code; replaced" in err
    assert model.read_text() == clean
    assert "slosh FMU" not in _load_tank_motion(fmus["TankMotion"], code)  # the replaced copy is used


@pytest.mark.integration
def test_a_code_cache_that_others_can_write_is_not_used(fmus, tmp_path):
    code = tmp_path / "shared"
    code.mkdir()
    os.chmod(code, 0o777)
    err = _load_tank_motion(fmus["TankMotion"], code)
    assert f"code cache not used: {code} is writable by group or others (mode 777)" in err
    assert not list(code.iterdir())  # nothing written there: the FMU ran from its unpacked files

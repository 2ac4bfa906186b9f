"""SSP 1.0 archives (cosim/ssp.py) and C++ hosts: the ecos command line runs
`slosh ssp` archives with the environment of `slosh host-env` and gives the
signals of `slosh run --coupling jacobi`; fmpy's SSP support runs them too.

Tolerances: the ecos CLI writes its CSV with std::to_string (six decimals,
%f), so its values are compared as text with the reference printed the same
way (equal text: |difference| <= 5e-7 in SI units); the same engine through
its C API (ecospy, libecosc) and fmpy give doubles, compared to 1e-9 (the
issue's bound; both are the same arithmetic, so the difference is zero)."""

import csv
import json
import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from cosim.ssp import NS, system_structure, write_ssp
from scene import load_scene

SCENE = ["run.t_end=2.0", "run.coupling='jacobi'", "motion.sway.amplitude=0.005"]  # not the FMUs' defaults
COMPARED = ["motion.sway", "motion.sway_acc", "modal.eta_095", "modal.eta_099", "modal.eta_100",
            "modal.force_x", "modal.force_y", "modal.moment"]


def test_the_system_structure_holds_the_scene():
    from xml.etree import ElementTree as ET

    from cosim.master import instances
    from fmus.parameters import KINEMATICS

    scene = load_scene("lr1", SCENE + ["run.solvers=['modal', 'sph']"])
    root = ET.fromstring(system_structure(scene))
    q = lambda tag: tag.replace("ssd:", f"{{{NS['ssd']}}}").replace("ssv:", f"{{{NS['ssv']}}}")  # noqa: E731
    comps = {c.get("name"): c for c in root.iter(q("ssd:Component"))}
    assert {n: c.get("source") for n, c in comps.items()} == {
        "motion": "resources/TankMotion.fmu", "modal": "resources/ModalSloshing.fmu", "sph": "resources/SPHSloshing.fmu"}
    conns = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in root.iter(q("ssd:Connection"))]
    assert sorted(conns) == sorted(("motion", k, s, k) for s in ("modal", "sph") for k in KINEMATICS)
    for name, _, values in instances(scene):
        pset = comps[name].find(f"{q('ssd:ParameterBindings')}/{q('ssd:ParameterBinding')}/"
                                f"{q('ssd:ParameterValues')}/{q('ssv:ParameterSet')}")
        assert pset.get("name") == "lr1"
        got = {p.get("name"): p[0].get("value") for p in pset.iter(q("ssv:Parameter"))}
        assert got == {k: v if isinstance(v, str) else repr(v) for k, v in values.items()}
    assert root.find(q("ssd:DefaultExperiment")).get("stopTime") == "2.0"


@pytest.fixture(scope="module")
def reference(fmus, tmp_path_factory):
    """The scene's archive and `slosh run --coupling jacobi` signals (modal)."""
    from cosim.master import cosimulate

    tmp = tmp_path_factory.mktemp("ssp")
    scene = load_scene("lr1", SCENE)
    cosimulate(scene, fmus, signals_csv=tmp / "signals.csv")
    rows = list(csv.DictReader(open(tmp / "signals.csv")))
    return write_ssp(scene, tmp / "lr1.ssp", fmus), {k: [r[k] for r in rows] for k in rows[0]}


def _host_env_or_skip():
    from cosim.host_env import HostEnvError, ecos_binary, host_environment

    try:
        return host_environment(), ecos_binary()
    except HostEnvError as exc:
        pytest.skip(f"no C host here: {exc}")


def _ecos_tmp(env, tmp_path) -> dict:
    """env with TMPDIR in the test's folder: ecos unpacks the archive and its
    FMUs into ecos_* folders there and leaves them (the CLI its ecos_ssp_*,
    and ECOSPY below exits before ecos cleans up)."""
    return {**env, "TMPDIR": str(tmp_path)}


@pytest.mark.integration
def test_the_ecos_command_line_runs_the_archive_like_slosh_jacobi(reference, tmp_path):
    ssp, ref = reference
    _host_env_or_skip()
    r = subprocess.run([sys.executable, "-m", "slosh.cli", "host-env", "ecos", "simulate", "--path", str(ssp),
                        "--parameterSet", "lr1", "--stopTime", "2", "--stepSize", "0.01", "-l", "warn"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300, env=_ecos_tmp(os.environ, tmp_path))
    assert r.returncode == 0, r.stdout[-1000:] + r.stderr[-2000:]  # no crash at exit either
    rows = list(csv.reader(open(tmp_path / "lr1.csv"), skipinitialspace=True))
    col = {h.split("[")[0].replace("::", "."): i for i, h in enumerate(rows[0])}
    data = rows[1:]
    assert len(data) == 200 and data[-1][1] == "1.99"
    for name in COMPARED:
        got = [row[col[name]] for row in data]
        want = ["%f" % float(x) for x in ref[name][:len(data)]]
        assert got == want, name
    assert float(data[100][col["motion.sway_amplitude"]]) == 0.005  # the parameter set was applied


# The script ends with os._exit: ecospy in a Python host aborts at exit now and
# then ("corrupted double-linked list", after the results are complete: 1 of 6
# runs here, once in CI), in the teardown of pythonfmu's embedded state when
# ecos unloads the FMU libraries inside a Python process (docs/fmus.md). The
# numbers compared are printed before; the C++ host's exit is asserted above.
ECOSPY = """
import ctypes, json, os, sys
from ecospy import EcosSimulation
names = json.loads(sys.argv[2])
sim = EcosSimulation(step_size=0.01, ssp_path=sys.argv[1])
sim.init(parameter_set="lr1")
out = [[sim.get_real(n.replace(".", "::")) for n in names]]
for _ in range(200):
    sim.step(1)
    out.append([sim.get_real(n.replace(".", "::")) for n in names])
sim.terminate()
print(json.dumps(out), flush=True)
os._exit(0)
"""


@pytest.mark.integration
def test_the_ecos_engine_through_its_c_api_agrees_to_1e_9(reference, tmp_path):
    ssp, ref = reference
    env, _ = _host_env_or_skip()
    r = subprocess.run([sys.executable, "-c", ECOSPY, str(ssp), json.dumps(COMPARED)], capture_output=True,
                       text=True, timeout=300,
                       env=_ecos_tmp({**os.environ, "LD_LIBRARY_PATH": env.get("LD_LIBRARY_PATH", "")}, tmp_path))
    assert r.returncode == 0, r.stderr[-2000:]
    got = np.array(json.loads(r.stdout.splitlines()[-1]))
    want = np.array([[float(x) for x in ref[n]] for n in COMPARED]).T
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) <= 1e-9


@pytest.mark.integration
def test_fmpy_runs_the_archive_of_the_default_scene(fmus, tmp_path):
    """fmpy applies no parameter set of the archive (only one passed to
    simulate_ssp) and labels each row with the start of its step: its row k
    holds the outputs at t_{k+1}. On the default scene (the FMUs' defaults)
    that is slosh's Jacobi run one row on."""
    from fmpy.ssp.simulation import simulate_ssp

    from cosim.master import cosimulate

    scene = load_scene("lr1", ["run.t_end=2.0", "run.coupling='jacobi'"])
    ssp = write_ssp(scene, tmp_path / "lr1.ssp", fmus)
    with zipfile.ZipFile(ssp) as z:
        assert sorted(z.namelist()) == ["SystemStructure.ssd", "resources/ModalSloshing.fmu",
                                        "resources/TankMotion.fmu"]
    res = simulate_ssp(str(ssp), stop_time=2.0, step_size=0.01)
    ref = cosimulate(scene, fmus)
    for name in COMPARED:
        assert np.max(np.abs(res[name] - ref.signal(name)[1:len(res) + 1])) <= 1e-9, name

"""A scene through the C host (cosim/c_host/fmi2_host.c): a process with no
Python in it that runs FMI 2.0 FMUs in the master's order and exchange
(cosim.master: the same instances, parameters and connections), for native
FMUs in a host of the kind ship-dynamics tools are. `run_c_host` compiles the
host with the system's C compiler, writes its plan, runs it without any
PYTHON* variable in its environment, and returns the recorded signals."""

import csv
import os
import subprocess
import zipfile
from pathlib import Path

import numpy as np

HOST_SOURCE = Path(__file__).parent / "c_host" / "fmi2_host.c"


def compile_host(out_dir) -> Path:
    """The host's executable in out_dir (the system's cc, fmpy's FMI 2.0 headers)."""
    import fmpy
    from fmus.strict import compiler

    exe = Path(out_dir) / "fmi2_host"
    cmd = [compiler(), "-std=c99", "-Wall", "-Wextra", "-O2", f"-I{Path(fmpy.__file__).parent / 'c-code'}",
           "-o", str(exe), str(HOST_SOURCE), "-ldl"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or r.stderr.strip():
        raise RuntimeError(f"compiling fmi2_host.c: {r.stderr[-2000:]}")
    return exe


def plan(scene, fmu_paths: dict, work: Path) -> str:
    """The host's plan of a scene (fmi2_host.c's header): each FMU unzipped into work, its parameters, the
    connections, every Real output recorded as <instance>.<variable>."""
    from fmpy import read_model_description

    from cosim.master import connections, instances

    n_steps = int(np.ceil(scene.run.t_end / scene.run.comm_step - 1e-9))
    lines = [f"steps {n_steps}", f"step {scene.run.comm_step!r}", f"coupling {scene.run.coupling}"]
    refs, records = {}, []
    for name, fmu, values in instances(scene):
        folder = work / name
        with zipfile.ZipFile(fmu_paths[fmu]) as z:
            z.extractall(folder)
        md = read_model_description(str(fmu_paths[fmu]))
        ident = md.coSimulation.modelIdentifier
        lines.append(f"fmu {name} {folder} {folder / 'binaries' / 'linux64' / (ident + '.so')} {md.guid}")
        refs[name] = {v.name: v for v in md.modelVariables}
        for key, value in values.items():
            v = refs[name][key]
            kind = {"Real": "real", "Integer": "int", "String": "string"}[v.type]
            lines.append(f"{kind} {name} {v.valueReference} {value!r}" if kind != "string" else
                         f"string {name} {v.valueReference} {value}")
        records += [f"record {name} {v.valueReference} {name}.{v.name}" for v in md.modelVariables
                    if v.causality == "output" and v.type == "Real"]
    for src, out, dst, inp in connections(scene):
        lines.append(f"link {src} {refs[src][out].valueReference} {dst} {refs[dst][inp].valueReference}")
    return "\n".join(lines + records) + "\n"


def run_c_host(scene, fmu_paths: dict, work) -> dict:
    """{"time": [s], "<instance>.<variable>": samples, "stdout": the host's last line} of the scene in the C host."""
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    exe = compile_host(work)
    (work / "plan.txt").write_text(plan(scene, fmu_paths, work))
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k != "LD_PRELOAD"}
    r = subprocess.run([str(exe), str(work / "plan.txt"), str(work / "signals.csv")], capture_output=True, text=True,
                       env=env, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"fmi2_host failed ({r.returncode}): {r.stderr[-2000:]}")
    with open(work / "signals.csv", newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {**{c: data[:, j] for j, c in enumerate(rows[0])}, "stdout": r.stdout.strip()}

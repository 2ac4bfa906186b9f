"""Start times of the self-contained FMUs in an interpreter without slosh
(bare_env): TankMotion -> solver FMU for one communication step, as a fresh
process each time, first with an empty code cache (numba compiles the
bundle's kernels) and then again (numba's cache is found, though fmpy
unpacks the FMU to a new temporary folder each time).

    python benchmarks/fmu_start.py      -> benchmarks/results/fmu_start.json
"""

import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bare_env import bare_python, make_site  # noqa: E402
from common import write_results  # noqa: E402

from fmus.build import build_fmus  # noqa: E402
from cosim.master import SOLVER_FMUS  # noqa: E402
from fmus.parameters import motion_values  # noqa: E402
from scene import load_scene  # noqa: E402

SOLVERS = {"modal": [], "sph": ["sph.resolution=10", "run.solvers=['sph']"]}


def main():
    out = {"what": "process wall time [s] of a bare interpreter (numpy, numba, scipy, fmpy; no slosh) "
                   "that loads TankMotion and a solver FMU, initializes them and takes one 0.01 s step",
           "starts": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmus = build_fmus(tmp / "fmus")
        site = make_site(tmp / "site", ["numpy", "numba", "scipy"])
        env = {"SLOSH_FMU_CODE_DIR": str(tmp / "code")}  # empty at the first start
        for solver, overrides in SOLVERS.items():
            scene = load_scene("lr1", overrides)
            name, values = SOLVER_FMUS[solver]
            job = {"motion": str(fmus["TankMotion"]), "solver": str(fmus[name]), "solver_name": solver,
                   "motion_parameters": motion_values(scene), "solver_parameters": values(scene, ""),
                   "t_end": scene.run.comm_step, "dt": scene.run.comm_step}
            (tmp / "job.json").write_text(json.dumps(job))
            runs = []
            for label in ("cold", "cached", "cached_again"):
                t0 = time.perf_counter()
                r = bare_python(site, "run", tmp / "job.json", tmp / "out.csv", env=env)
                if r.returncode != 0:
                    sys.exit(r.stderr[-2000:])
                runs.append({"start": label, "process_s": round(time.perf_counter() - t0, 2),
                             **{k: round(v, 3) for k, v in json.loads(r.stdout.splitlines()[-1]).items()}})
                print(solver, runs[-1])
            out["starts"][solver] = runs
    write_results("fmu_start", out)


if __name__ == "__main__":
    main()
